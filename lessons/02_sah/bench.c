/* BENCH 02 - how fast is the full-sweep SAH build, and how does it scale?
 *
 * Prints two tables, from one run, on one thread:
 *   1. build time of the full sweep on 100k, 1M and 4M random triangles, against
 *      lesson 01's object-median build (both split to one triangle per leaf, so the
 *      trees have the same size), with both trees' SAH cost;
 *   2. the naive O(N^2)-per-node scoring against the O(N log N) sweep as N doubles
 *      (250 .. 8000 triangles): the naive time should grow about 4x per doubling,
 *      the sweep's about 2x, and both must build the same tree.
 * Every timed tree is checked with bvh_validate, and all repetitions of a build must
 * give the same tree, byte for byte.
 * All of it runs on one CPU (harness_pin_bench: BENCH_CPU, else the lowest this
 * process may use), printed at the top; harness.h says why.
 * Run:     make bench     (or build/bench_02_sah after make)
 * Slides:  12 (3(N-1) candidates), 14 (greedy SAH), 28 (3N log N evaluations). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "common/harness.h"
#include "common/scene.h"
#include "lessons/01_median/median.h"
#include "lessons/02_sah/sah.h"

#define MAX_RUNS 8

/* One builder on one mesh; every run's tree is kept, to be checked afterwards. */
typedef struct {
    int (*build)(bvh *b, const mesh *m, const void *opts, char *err, size_t errlen);
    const void *opts;
    const mesh *m;
    bvh trees[MAX_RUNS];
    int ntrees, failed;
    char err[256];
} timed_build;

static void run_build(void *ctx)
{
    timed_build *t = ctx;
    if (t->failed || t->ntrees == MAX_RUNS) { t->failed = 1; return; }
    bvh *b = &t->trees[t->ntrees];
    if (t->build(b, t->m, t->opts, t->err, sizeof t->err) != 0) { t->failed = 1; return; }
    bvh_finish(b, t->m);
    t->ntrees++;
}

/* Time a build; check every tree (valid, all identical). Returns 0 or -1. */
static int time_build(timed_build *t, const char *what, int warmup, int reps, timing *out)
{
    char err[256];
    t->ntrees = t->failed = 0;
    *out = harness_run(run_build, t, warmup, reps);
    if (t->failed) { fprintf(stderr, "%s: build failed: %s\n", what, t->err); return -1; }
    for (int k = 0; k < t->ntrees; k++) {
        if (bvh_validate(&t->trees[k], t->m, err, sizeof err) != 0) {
            fprintf(stderr, "%s: invalid tree: %s\n", what, err);
            return -1;
        }
        if (!bvh_equal(&t->trees[k], &t->trees[0])) {
            fprintf(stderr, "%s: run %d built a different tree\n", what, k);
            return -1;
        }
    }
    return 0;
}

static void free_trees(timed_build *t, int keep_first)
{
    for (int k = keep_first ? 1 : 0; k < t->ntrees; k++) bvh_free(&t->trees[k]);
}

int main(void)
{
    if (harness_pin_bench("bench_02_sah") == -2) return 2;
    static const median_options median = { SPLIT_MEDIAN, 1 };
    static const sweep_options sweep = { { 1.0f, 1.0f }, 0, NULL, NULL };
    static const sweep_options naive = { { 1.0f, 1.0f }, 1, NULL, NULL };

    /* --- 1. Build time on large scenes ---------------------------------------- */
    static const struct { uint32_t n; int warmup, reps; } big[] = {
        { 100000, 1, 5 }, { 1000000, 1, 3 }, { 4000000, 0, 2 },
    };
    printf("bench_02_sah: full-sweep SAH build time, random triangles (gen_random, seed 1), one thread\n");
    printf("median of the timed runs; median = lesson 01's object median, also split to 1 per leaf\n\n");
    printf("%10s %6s %12s %12s %9s %12s %11s %11s\n", "triangles", "runs", "median ms", "sweep ms",
           "sweep/med", "sweep ns/tri", "median SAH", "sweep SAH");
    for (size_t i = 0; i < sizeof big / sizeof big[0]; i++) {
        mesh m;
        if (gen_random(&m, big[i].n, 1) != 0) { fprintf(stderr, "out of memory\n"); return 1; }
        timed_build med = { build_median, &median, &m, { { 0 } }, 0, 0, "" };
        timed_build swp = { build_sweep, &sweep, &m, { { 0 } }, 0, 0, "" };
        timing tm, ts;
        if (time_build(&med, "median", big[i].warmup, big[i].reps, &tm) != 0) return 1;
        free_trees(&med, 1);
        if (time_build(&swp, "sweep", big[i].warmup, big[i].reps, &ts) != 0) return 1;
        free_trees(&swp, 1);
        printf("%10u %6d %12.1f %12.1f %9.2f %12.1f %11.3f %11.3f\n", m.count, big[i].reps, tm.median_ms,
               ts.median_ms, ts.median_ms / tm.median_ms, ts.median_ms * 1e6 / m.count,
               bvh_sah_cost(&med.trees[0], SAH_DEFAULT), bvh_sah_cost(&swp.trees[0], SAH_DEFAULT));
        fflush(stdout);
        bvh_free(&med.trees[0]);
        bvh_free(&swp.trees[0]);
        mesh_free(&m);
    }

    /* --- 2. Naive against sweep as N doubles ---------------------------------- */
    printf("\nnaive scoring (loop over the node's triangles per cut) against the sweep, as N doubles\n");
    printf("(random triangles, seed 2; median of 3 runs after 1 warm-up; x prev = time / time at N/2)\n\n");
    printf("%10s %12s %8s %12s %8s %12s %10s\n", "triangles", "naive ms", "x prev", "sweep ms", "x prev",
           "naive/sweep", "same tree");
    double prev_naive = 0, prev_sweep = 0;
    for (uint32_t n = 250; n <= 8000; n *= 2) {
        mesh m;
        if (gen_random(&m, n, 2) != 0) { fprintf(stderr, "out of memory\n"); return 1; }
        timed_build nv = { build_sweep, &naive, &m, { { 0 } }, 0, 0, "" };
        timed_build sw = { build_sweep, &sweep, &m, { { 0 } }, 0, 0, "" };
        timing tn, ts;
        if (time_build(&nv, "naive", 1, 3, &tn) != 0 || time_build(&sw, "sweep", 1, 3, &ts) != 0) return 1;
        int same = bvh_equal(&nv.trees[0], &sw.trees[0]);
        char gn[16] = "", gs[16] = "";
        if (prev_naive > 0) snprintf(gn, sizeof gn, "%.2f", tn.median_ms / prev_naive);
        if (prev_sweep > 0) snprintf(gs, sizeof gs, "%.2f", ts.median_ms / prev_sweep);
        printf("%10u %12.2f %8s %12.3f %8s %12.0f %10s\n", n, tn.median_ms, gn, ts.median_ms, gs,
               tn.median_ms / ts.median_ms, same ? "yes" : "NO");
        prev_naive = tn.median_ms;
        prev_sweep = ts.median_ms;
        free_trees(&nv, 0);
        free_trees(&sw, 0);
        mesh_free(&m);
        if (!same) { fprintf(stderr, "naive and sweep built different trees at N = %u\n", n); return 1; }
    }
    return 0;
}
