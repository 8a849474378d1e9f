/* test_common.c - the suite for common/: vector and box math here, the other parts
 * in test_common_*.c (see test_common.h). */
/* sched_getaffinity and the CPU_ macros, for the pinning test (Linux, glibc). */
#define _GNU_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef __linux__
#include <sched.h>
#endif
#include "common/driver.h"
#include "common/harness.h"
#include "common/report.h"
#include "common/vec.h"
#include "test_common.h"

START_TEST(test_vec_basics)
{
    vec3 a = v3(1, 2, 3), b = v3(4, -5, 6);
    vec3 c = v3_cross(a, b);
    ck_assert_float_eq(v3_dot(a, b), 1 * 4 - 2 * 5 + 3 * 6);
    ck_assert_float_eq(c.x, 2 * 6 - 3 * -5);
    ck_assert_float_eq(c.y, 3 * 4 - 1 * 6);
    ck_assert_float_eq(c.z, 1 * -5 - 2 * 4);
    ck_assert_float_eq(v3_dot(c, a), 0);
    ck_assert_float_eq_tol(v3_length(v3_normalize(b)), 1.0f, 1e-6f);
    vec3 z = v3_normalize(v3(0, 0, 0));          /* no NaN from the zero vector */
    ck_assert(z.x == 0 && z.y == 0 && z.z == 0);
}
END_TEST

START_TEST(test_minmax_drop_nan)
{
    /* A NaN first operand is dropped; a NaN second operand comes back (vec.h). */
    ck_assert_float_eq(f_min(NAN, 2.0f), 2.0f);
    ck_assert_float_eq(f_max(NAN, 2.0f), 2.0f);
    ck_assert(isnan(f_min(2.0f, NAN)) && isnan(f_max(2.0f, NAN)));
    ck_assert_float_eq(f_min(1.0f, 2.0f), 1.0f);
    ck_assert_float_eq(f_max(1.0f, 2.0f), 2.0f);
}
END_TEST

START_TEST(test_aabb_grow_union_area)
{
    aabb e = aabb_empty();
    ck_assert(aabb_is_empty(e));
    ck_assert(aabb_area(e) == 0.0);
    aabb p = aabb_grow(e, v3(1, 2, 3));
    ck_assert(!aabb_is_empty(p));
    ck_assert(aabb_area(p) == 0.0);                       /* a point */
    aabb b = aabb_grow(p, v3(3, 5, 7));                  /* 2 x 3 x 4 */
    ck_assert(aabb_area(b) == 2.0 * (2 * 3 + 3 * 4 + 4 * 2));
    ck_assert(aabb_area(aabb_union(b, e)) == aabb_area(b));
    ck_assert(aabb_contains(b, p) && aabb_contains(b, e) && !aabb_contains(p, b));
    vec3 c = aabb_centroid(b);
    ck_assert(c.x == 2 && c.y == 3.5f && c.z == 5);
    ck_assert_int_eq(aabb_longest_axis(b), 2);
    aabb flat = aabb_grow(aabb_grow(e, v3(0, 0, 0)), v3(2, 0, 1));
    ck_assert(aabb_area(flat) == 2.0 * 2 * 1);            /* a flat box has area */
    /* Huge boxes: area in double does not overflow. */
    aabb huge = aabb_grow(aabb_grow(e, v3(-1e30f, -1e30f, -1e30f)), v3(1e30f, 1e30f, 1e30f));
    ck_assert(isfinite(aabb_area(huge)) && aabb_area(huge) > 1e60);
}
END_TEST

/* The harness's median: odd and even counts, any order in; min, median and max of a
 * run agree with it. */
static int ticks;
static void count_tick(void *ctx) { (void)ctx; ticks++; }
START_TEST(test_harness_median)
{
    double odd[] = { 5, 1, 4, 2, 3 }, even[] = { 8, 2, 6, 4 }, one[] = { 7 };
    ck_assert(harness_median(odd, 5) == 3.0);
    ck_assert(harness_median(even, 4) == 5.0);
    ck_assert(harness_median(one, 1) == 7.0);
    ticks = 0;
    timing t = harness_run(count_tick, NULL, 2, 5);
    ck_assert_int_eq(ticks, 7);
    ck_assert(t.min_ms <= t.median_ms && t.median_ms <= t.max_ms && t.reps == 5);
}
END_TEST

/* The page-fault count the benchmark prints per build: memory never touched before
 * faults in when first written, and the count only grows. */
START_TEST(test_harness_page_faults)
{
    long before = thread_page_faults();
#ifdef __linux__
    ck_assert(before >= 0);
#else
    if (before < 0) return;
#endif
    size_t bytes = (size_t)8 << 20;
    /* Above glibc's mmap threshold: new pages. Written through a volatile pointer, or
     * clang -O2 drops the block and its stores altogether (nothing reads them). */
    unsigned char *block = malloc(bytes);
    ck_assert_ptr_nonnull(block);
    volatile unsigned char *fresh = block;
    for (size_t i = 0; i < bytes; i += 4096) fresh[i] = (unsigned char)i;
    long after = thread_page_faults();
    ck_assert_int_gt(after, before);
    ck_assert_int_ge(thread_page_faults(), after);
    free(block);
}
END_TEST

/* harness_pin: to the lowest allowed CPU, or to the one BENCH_CPU names; refused,
 * and nothing changed, for a CPU not allowed or not a number; harness_unpin gives
 * the old set back. */
START_TEST(test_harness_pin)
{
#ifdef __linux__
    cpu_set_t before, now;
    ck_assert_int_eq(sched_getaffinity(0, sizeof before, &before), 0);
    int lowest = -1, highest = -1;
    for (int c = 0; c < CPU_SETSIZE; c++)
        if (CPU_ISSET(c, &before)) { if (lowest < 0) lowest = c; highest = c; }
    unsetenv("BENCH_CPU");
    ck_assert_int_eq(harness_pin(), lowest);
    ck_assert_int_eq(sched_getaffinity(0, sizeof now, &now), 0);
    ck_assert_int_eq(CPU_COUNT(&now), 1);
    ck_assert(CPU_ISSET(lowest, &now));
    harness_unpin();
    ck_assert_int_eq(sched_getaffinity(0, sizeof now, &now), 0);
    ck_assert(CPU_EQUAL(&now, &before));

    char name[16];
    snprintf(name, sizeof name, "%d", highest);
    setenv("BENCH_CPU", name, 1);
    ck_assert_int_eq(harness_pin(), highest);
    harness_unpin();
    static const char *const bad[] = { "99999", "-1", "1x", "cpu" };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        setenv("BENCH_CPU", bad[i], 1);
        ck_assert_int_eq(harness_pin(), -1);
        ck_assert_int_eq(sched_getaffinity(0, sizeof now, &now), 0);
        ck_assert(CPU_EQUAL(&now, &before));
    }
    /* The benchmarks' start stops them (-2) on a bad BENCH_CPU, and pins otherwise. */
    ck_assert_int_eq(harness_pin_bench("test_harness_pin"), -2);
    ck_assert_int_eq(sched_getaffinity(0, sizeof now, &now), 0);
    ck_assert(CPU_EQUAL(&now, &before));
    unsetenv("BENCH_CPU");
    ck_assert_int_eq(harness_pin_bench("test_harness_pin"), lowest);
    /* harness_cpus lists the CPUs from before the pinning, and harness_pin_to moves
     * the thread to any of them (and to no other), which harness_unpin undoes. */
    int cpus[CPU_SETSIZE];
    int n = harness_cpus(cpus, CPU_SETSIZE);
    ck_assert_int_eq(n, CPU_COUNT(&before));
    ck_assert_int_eq(cpus[0], lowest);
    ck_assert_int_eq(cpus[n - 1], highest);
    ck_assert_int_eq(harness_pin_to(highest), highest);
    ck_assert_int_eq(sched_getaffinity(0, sizeof now, &now), 0);
    ck_assert(CPU_COUNT(&now) == 1 && CPU_ISSET(highest, &now));
    ck_assert_int_eq(harness_pin_to(-1), -1);
    ck_assert_int_eq(harness_pin_to(CPU_SETSIZE), -1);
    ck_assert(CPU_ISSET(highest, &now));
    /* harness_pin from there goes back to the lowest (BENCH_CPU is unset). */
    ck_assert_int_eq(harness_pin(), lowest);
    ck_assert_int_eq(sched_getaffinity(0, sizeof now, &now), 0);
    ck_assert(CPU_COUNT(&now) == 1 && CPU_ISSET(lowest, &now));
    harness_unpin();
    ck_assert_int_eq(sched_getaffinity(0, sizeof now, &now), 0);
    ck_assert(CPU_EQUAL(&now, &before));
#else
    ck_assert_int_eq(harness_pin(), -1);
#endif
}
END_TEST

/* What a lesson's after_scene reads from the driver's results: a builder by name,
 * its speed from the fastest run, and a ratio against a slide's claim. */
/* driver_int_option, which every lesson's own integer options go through: 0 for
 * another option, 1 with the value and *i past it, -1 for a missing, partial or
 * out-of-range value. */
START_TEST(test_driver_int_option)
{
    char *argv[] = { "lesson", "--max-leaf", "8", "--bins", "300", "--x", "--bins", "4a", "--bins", "", "--bins" };
    int argc = (int)(sizeof argv / sizeof *argv), i = 1;
    long v = -7;
    ck_assert_int_eq(driver_int_option(argc, argv, &i, "--bins", 2, 256, &v), 0);
    ck_assert(i == 1 && v == -7);
    ck_assert_int_eq(driver_int_option(argc, argv, &i, "--max-leaf", 1, 1000000, &v), 1);
    ck_assert(i == 2 && v == 8);
    i = 3;
    ck_assert_int_eq(driver_int_option(argc, argv, &i, "--bins", 2, 256, &v), -1);     /* 300 > 256 */
    i = 6;
    ck_assert_int_eq(driver_int_option(argc, argv, &i, "--bins", 2, 256, &v), -1);     /* "4a" */
    i = 8;
    ck_assert_int_eq(driver_int_option(argc, argv, &i, "--bins", 0, 256, &v), -1);     /* "" is not 0 */
    i = 10;
    ck_assert_int_eq(driver_int_option(argc, argv, &i, "--bins", 2, 256, &v), -1);     /* no value */
    ck_assert(v == 8);
}
END_TEST

START_TEST(test_driver_result_helpers)
{
    variant_result r[2];
    memset(r, 0, sizeof r);
    r[0].builder = "sweep";
    r[1].builder = "median";
    r[1].mrays = 10.0;
    r[1].render.median_ms = 4.0;
    r[1].render.min_ms = 2.0;
    ck_assert_ptr_eq(variant_find(r, 2, "median"), &r[1]);
    ck_assert_ptr_null(variant_find(r, 2, "sah"));
    ck_assert_ptr_null(variant_find(r, 1, "median"));   /* only the first n are looked at */
    ck_assert(variant_fast_mrays(&r[1]) == 20.0);          /* the rays of a 4 ms median in 2 ms */
    ck_assert(variant_fast_mrays(&r[0]) == 0.0);           /* not rendered: no speed */
    ck_assert_str_eq(against_claim(2.1, 2.0, 1), "as claimed");
    ck_assert_str_eq(against_claim(3.0, 2.0, 1), "better than claimed");
    ck_assert_str_eq(against_claim(3.0, 2.0, 0), "short of the claim");
    ck_assert_str_eq(against_claim(1.0, 2.0, 0), "better than claimed");
}
END_TEST

/* What report_target_print writes, read back. */
static const char *target_line(const report_target *t, const char *none)
{
    static char line[512];
    FILE *f = tmpfile();
    ck_assert_ptr_nonnull(f);
    report_target_print(t, none, f);
    rewind(f);
    if (!fgets(line, sizeof line, f)) line[0] = '\0';
    fclose(f);
    return line;
}

/* The benchmark's verdicts: met and missed counted, each miss named with its figure
 * in the order added, a long list cut short with "..." inside its buffer, and a
 * target nothing measured says so. */
START_TEST(test_report_target_tally)
{
    report_target t = { "speed at least 0.6x", 0, 0, "" };
    char want[128];
    snprintf(want, sizeof want, "  %-62s  - (no peer)\n", "speed at least 0.6x");    /* the name in 62 columns */
    ck_assert_str_eq(target_line(&t, "(no peer)"), want);
    report_target_add(&t, "bunny", 0.71, 1);
    report_target_add(&t, "random", 0.4449, 0);
    report_target_add(&t, "dragon", 0.69, 1);
    report_target_add(&t, "cow", 0.5, 0);
    ck_assert_int_eq(t.met, 2);
    ck_assert_int_eq(t.runs, 4);
    ck_assert_str_eq(t.missed, "random 0.445, cow 0.500");
    const char *line = target_line(&t, "(no peer)");
    ck_assert_msg(strstr(line, " 2 of 4  (not: random 0.445, cow 0.500)\n") != NULL, "%s", line);
    ck_assert(strncmp(line, "  speed at least 0.6x ", 22) == 0);
    report_target all = { "all met", 0, 0, "" };
    report_target_add(&all, "a", 1.0, 1);
    ck_assert_msg(strstr(target_line(&all, "-"), " 1 of 1\n") != NULL, "%s", target_line(&all, "-"));
    /* 100 misses of 20-character names: the list stops inside its buffer, after the
     * last whole entry that fits, marked; every figure listed is whole. */
    report_target many = { "many", 0, 0, "" };
    for (int i = 0; i < 100; i++) {
        char name[32];
        snprintf(name, sizeof name, "scene_number_%07d", i);
        report_target_add(&many, name, 1.5, 0);
        ck_assert(strlen(many.missed) < sizeof many.missed);
    }
    ck_assert_int_eq(many.runs, 100);
    ck_assert_int_eq(many.met, 0);
    size_t len = strlen(many.missed);
    ck_assert_str_eq(many.missed + len - 5, ", ...");
    int listed = 0;
    for (const char *p = many.missed; strncmp(p, "...", 3) != 0; listed++) {
        char want[40];
        snprintf(want, sizeof want, "scene_number_%07d 1.500, ", listed);
        ck_assert_msg(strncmp(p, want, strlen(want)) == 0, "entry %d: '%.30s'", listed, p);
        p += strlen(want);
    }
    ck_assert_int_eq(listed, 9);                /* 9 entries of 26 + ", ..." in 255 */
    /* At the edge: an entry is kept when it leaves room for the mark (", ...") and
     * the NUL, else dropped whole and the mark written. A 240-character name gives an
     * entry of 246 ("NAME 1.000"), which leaves 10 bytes. */
    char name[256];
    memset(name, 'n', 240);
    name[240] = '\0';
    report_target fits = { "fits", 0, 0, "" }, over = { "over", 0, 0, "" };
    report_target_add(&fits, name, 1.0, 0);
    report_target_add(&over, name, 1.0, 0);
    ck_assert_uint_eq(strlen(fits.missed), 246);
    memset(name, 'n', 251);
    name[251] = '\0';
    report_target_add(&over, name, 0.5, 0);                  /* does not fit: the mark */
    ck_assert_str_eq(over.missed + 246, ", ...");
    report_target_add(&over, "b", 0.5, 0);                   /* after the mark: nothing more */
    ck_assert_str_eq(over.missed + 246, ", ...");
    ck_assert_int_eq(over.runs, 3);
    /* a first entry that does not fit leaves the mark alone */
    report_target first = { "first", 0, 0, "" };
    report_target_add(&first, name, 0.5, 0);
    ck_assert_str_eq(first.missed, "...");
    ck_assert_str_eq(target_line(&first, "-") + 65, " 0 of 1  (not: ...)\n");
}
END_TEST

TCase *tcase_math(void)
{
    TCase *tc = tcase_create("math");
    tcase_add_test(tc, test_vec_basics);
    tcase_add_test(tc, test_minmax_drop_nan);
    tcase_add_test(tc, test_aabb_grow_union_area);
    tcase_add_test(tc, test_harness_median);
    tcase_add_test(tc, test_harness_page_faults);
    tcase_add_test(tc, test_harness_pin);
    tcase_add_test(tc, test_driver_result_helpers);
    tcase_add_test(tc, test_driver_int_option);
    tcase_add_test(tc, test_report_target_tally);
    return tc;
}

int main(void)
{
    Suite *s = suite_create("common");
    suite_add_tcase(s, tcase_math());
    suite_add_tcase(s, tcase_loaders());
    suite_add_tcase(s, tcase_scene());
    suite_add_tcase(s, tcase_intersect());
    suite_add_tcase(s, tcase_bvh());
    suite_add_tcase(s, tcase_display());
    suite_add_tcase(s, tcase_driver());
    return run_suite(s);
}
