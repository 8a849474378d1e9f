/* test_stiff.c - the stiff and extreme cases of issue 6, over every builder.
 *
 * TCase "cases": every variant of every case in stiff_cases[] (stiff_cases.c says
 * what each expects), built by every builder in stiff_builders[], traced closest
 * hit and any hit with both triangle tests, each answer compared with brute force;
 * brute force itself is judged against the double-precision reference (brute_judge:
 * no answer may be wrong, with either test). One line per variant is printed: rays, depths, nodes visited, and
 * Moller-Trumbore's misses of rays that must hit (the watertight test must have none).
 * TCase "loading": non-finite values are refused at load with FILE:LINE, through
 * mesh_load and through a .scene file; also lesson 04's bin index at its bounds.
 * TCase "known_bugs": the bugs these cases found, one triangle and one ray each:
 * all fixed, each now a regression test, judged against the double reference.
 * TCase "fuzz_regressions": every input saved in tests/fuzz/regressions/ (inputs
 * that once crashed or hung a loader under the fuzzer) loads or is refused cleanly.
 * Run under the sanitizers with `make test SANITIZE=1`, under valgrind with
 * `make valgrind`. */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "stiff.h"
#include "common/brute.h"
#include "common/rng.h"
#include "common/scene.h"
#include "lessons/04_binning/binning.h"
#include "test_util.h"

#ifndef PBVH_ROOT
#define PBVH_ROOT "."
#endif

/* --- cases x builders x tests ------------------------------------------------------- */

typedef struct { int c, v; } job;
static job jobs[512];
static int njobs;

typedef struct { char text[6000]; size_t used; int n; } problems;

static void add_problem(problems *p, const char *fmt, const char *a, const char *b)
{
    p->n++;
    if (p->used + 2 >= sizeof p->text) return;
    int n = snprintf(p->text + p->used, sizeof p->text - p->used, fmt, a, b);
    if (n > 0) p->used += (size_t)n < sizeof p->text - p->used ? (size_t)n : sizeof p->text - p->used - 1;
}

START_TEST(test_case)
{
    const stiff_case *c = &stiff_cases[jobs[_i].c];
    stiff_input in;
    memset(&in, 0, sizeof in);
    ck_assert_msg(c->make(&in, jobs[_i].v) == 0, "%s: out of memory making variant %d", c->name, jobs[_i].v);
    hit *brute[2] = { NULL, NULL };
    for (int t = 0; t < 2 && !in.refuse; t++) {
        brute[t] = malloc((in.nrays ? in.nrays : 1) * sizeof *brute[t]);
        ck_assert_ptr_nonnull(brute[t]);
        stiff_brute(&in, (tri_test)t, brute[t]);
    }
    problems p;
    p.used = 0; p.n = 0; p.text[0] = '\0';
    /* Brute force itself, judged against the double-precision reference: a float test
     * that goes wrong the same way in brute force and in traversal passes every
     * comparison below. */
    uint64_t wrong[2] = { 0, 0 };
    char first_wrong[2][300] = { "", "" };
    for (uint32_t i = 0; i < in.nrays && !in.refuse; i++) {
        const stiff_ray *sr = &in.rays[i];
        double od[3] = { sr->o.x, sr->o.y, sr->o.z }, dd[3] = { sr->d.x, sr->d.y, sr->d.z };
        hit_d ref = brute_intersect_double(&in.m, od, dd, INFINITY);
        for (int t = 0; t < 2; t++) {
            const hit *e = &brute[t][i];
            if (brute_judge(&in.m, od, dd, e, ref) != JUDGE_WRONG) continue;
            if (wrong[t]++ == 0)
                snprintf(first_wrong[t], sizeof first_wrong[t], "ray %u: prim %u t %a, double reference prim %u t %a",
                         i, e->prim, e->t, ref.prim, ref.t);
        }
    }
    for (int t = 0; t < 2; t++)
        if (wrong[t]) {
            char head[160];
            snprintf(head, sizeof head, "brute force with %s: %llu answers wrong against the double reference",
                     tri_test_name((tri_test)t), (unsigned long long)wrong[t]);
            add_problem(&p, "%s (brute_judge)\n  first: %s\n", head, first_wrong[t]);
        }
    uint32_t dmin = UINT32_MAX, dmax = 0, built = 0, refused = 0;
    uint64_t mt_leaks = 0, visited = 0, nodes = 0, must_hit = 0, off[2] = { 0, 0 }, uv[2] = { 0, 0 };
    for (uint32_t i = 0; i < in.nrays; i++) must_hit += (in.rays[i].flags & STIFF_MUST_HIT) != 0;
    for (const stiff_builder *B = stiff_builders; B->name; B++) {
        if (!stiff_case_uses(c, B)) continue;
        bvh b;
        char msg[1024];
        int r = stiff_build_checked(&in, B, &b, msg, sizeof msg);
        if (r < 0) { add_problem(&p, "%s%s\n", msg, ""); continue; }
        if (r > 0) { refused++; continue; }
        built++;
        if (b.depth < dmin) dmin = b.depth;
        if (b.depth > dmax) dmax = b.depth;
        if (b.nodes_used > nodes) nodes = b.nodes_used;
        if (c->check_tree && c->check_tree(&in, B, &b, msg, sizeof msg) != 0) add_problem(&p, "%s: %s\n", B->name, msg);
        for (int t = 0; t < 2; t++) {
            stiff_tally tl;
            uint64_t bad = stiff_check_rays(&in, &b, (tri_test)t, brute[t], &tl);
            if (t == TRI_MOLLER) mt_leaks += tl.leaks;
            off[t] += tl.off_triangle;
            uv[t] += tl.bad_uv;
            if (tl.max_visited > visited) visited = tl.max_visited;
            if (bad) {
                char head[400];
                snprintf(head, sizeof head, "%s, %s: %llu differ, %llu watertight leaks, %llu must-miss hit, "
                         "%llu zero-area hit, %llu twins differ, %llu over the visit bound, %llu off-triangle, "
                         "%llu NaN u/v", B->name,
                         tri_test_name((tri_test)t), (unsigned long long)tl.differ,
                         (unsigned long long)(t == TRI_WATERTIGHT ? tl.leaks : 0), (unsigned long long)tl.must_miss_hit,
                         (unsigned long long)tl.never_hit_hit, (unsigned long long)tl.twin_differ,
                         (unsigned long long)tl.visit_over, (unsigned long long)tl.off_triangle,
                         (unsigned long long)tl.bad_uv);
                add_problem(&p, "%s\n  first: %s\n", head, tl.first);
            }
        }
        bvh_free(&b);
    }
    if (in.min_depth && built && dmax < in.min_depth) {
        char d[64];
        snprintf(d, sizeof d, "%u, expected at least %u", dmax, in.min_depth);
        add_problem(&p, "%s: the deepest tree is only %s levels deep\n", in.label, d);
    }
    if (in.refuse)
        printf("stiff %s (%s): refused by %u builders\n", c->name, in.label, refused);
    else
        printf("stiff %s (%s): %u triangles, %u rays (%llu must hit); %u built, %u refused; depth %u..%u; "
               "at most %llu of %llu nodes visited; Moller-Trumbore missed %llu of the must-hit rays over the "
               "trees\n", c->name, in.label, in.m.count, in.nrays, (unsigned long long)must_hit, built, refused,
               built ? dmin : 0, dmax, (unsigned long long)visited, (unsigned long long)nodes,
               (unsigned long long)mt_leaks);
    for (int t = 0; t < 2; t++)
        if (off[t] || uv[t])
            printf("stiff %s (%s): %s: %llu answers differ from brute force because a hit is off its triangle, "
                   "%llu hits have a NaN or infinite u or v (common/ray.c)\n", c->name, in.label,
                   tri_test_name((tri_test)t), (unsigned long long)off[t], (unsigned long long)uv[t]);
    free(brute[0]);
    free(brute[1]);
    char label[64];
    snprintf(label, sizeof label, "%s", in.label);
    stiff_input_free(&in);
    ck_assert_msg(p.n == 0, "%s (%s): %d problems:\n%s", c->name, label, p.n, p.text);
}
END_TEST

/* --- non-finite values at load ------------------------------------------------------------- */

/* Load path (mesh_load, or scene_load for a .scene) and expect a refusal whose
 * message starts with "where:line:", and an empty result. */
static void refused_at(const char *path, const char *where, int line, int is_scene)
{
    char err[512] = "", want[600];
    int rc;
    if (is_scene) {
        scene s;
        rc = scene_load(path, &s, err, sizeof err);
        ck_assert(s.mesh.count == 0 && s.mesh.tris == NULL);
    } else {
        mesh m;
        rc = mesh_load(path, &m, err, sizeof err);
        ck_assert(m.count == 0 && m.tris == NULL);
    }
    snprintf(want, sizeof want, "%s:%d:", where, line);
    ck_assert_msg(rc == -1 && strncmp(err, want, strlen(want)) == 0, "%s: rc %d, message '%s', expected it to start with '%s'",
                  path, rc, err, want);
}

/* The loaders' own suites refuse NaN and inf in each format (test_common_loaders.c);
 * here every spelling of a non-finite value, in every coordinate position of a
 * triangle of each format, and the same files through a .scene record, which
 * must pass on the mesh file's own FILE:LINE. */
START_TEST(test_nonfinite_files)
{
    static const char *bad[] = { "nan", "NaN", "-nan", "inf", "-inf", "+INF", "infinity", "-Infinity", "1e39",
                                 "-3.5e38", "1e999", "0x1p128" };
    char text[512], path[512], scene_text[600];
    for (size_t b = 0; b < sizeof bad / sizeof *bad; b++)
        for (int pos = 0; pos < 9; pos++) {
            char c[9][16];
            for (int k = 0; k < 9; k++) snprintf(c[k], sizeof c[k], "%s", k == pos ? bad[b] : k % 4 ? "0.5" : "1");
            /* .tri: the bad triangle on line 3. */
            snprintf(text, sizeof text, "# a comment\n0 0 0 1 0 0 0 1 0\n%s %s %s %s %s %s %s %s %s\n0 0 1 1 0 1 0 1 1\n",
                     c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8]);
            snprintf(path, sizeof path, "%s", write_temp_text("bad.tri", text));
            refused_at(path, path, 3, 0);
            snprintf(scene_text, sizeof scene_text, "# scene\n\nmesh bad.tri\n");
            refused_at(write_temp_text("bad_tri.scene", scene_text), path, 3, 1);
            /* .obj: vertex pos / 3 + 1 of the face is on line 2 + pos / 3. */
            snprintf(text, sizeof text, "o t\nv %s %s %s\nv %s %s %s\nv %s %s %s\nf 1 2 3\n", c[0], c[1], c[2], c[3],
                     c[4], c[5], c[6], c[7], c[8]);
            snprintf(path, sizeof path, "%s", write_temp_text("bad.obj", text));
            refused_at(path, path, 2 + pos / 3, 0);
            refused_at(write_temp_text("bad_obj.scene", "mesh bad.obj\n"), path, 2 + pos / 3, 1);
            /* .off: vertices on lines 3..5. */
            snprintf(text, sizeof text, "OFF\n3 1 0\n%s %s %s\n%s %s %s\n%s %s %s\n3 0 1 2\n", c[0], c[1], c[2], c[3],
                     c[4], c[5], c[6], c[7], c[8]);
            snprintf(path, sizeof path, "%s", write_temp_text("bad.off", text));
            refused_at(path, path, 3 + pos / 3, 0);
            refused_at(write_temp_text("bad_off.scene", "mesh bad.off\n"), path, 3 + pos / 3, 1);
        }
}
END_TEST

/* The largest finite float loads (the loaders accept every finite float), and a
 * triangle of three such vertices keeps a finite centroid: mesh_update_centroids
 * halves its box in double. The case "binning" (variant "centroid overflows")
 * builds such a mesh in code; here it comes from a file, and every builder must
 * refuse it with a message or build a valid tree. */
START_TEST(test_flt_max_file)
{
    const char *path = write_temp_text("max.tri", "0 0 0 1 0 0 0 1 0\n"
                                       "3.4028234e38 0 0 3.4028234e38 1 0 3.4028234e38 0 1\n");
    stiff_input in;
    char err[256];
    memset(&in, 0, sizeof in);
    ck_assert_msg(mesh_load(path, &in.m, err, sizeof err) == 0, "%s", err);
    ck_assert(in.m.centroids[1].x == 3.4028234e38f);
    in.may_refuse = 1;
    snprintf(in.label, sizeof in.label, "max.tri");
    for (const stiff_builder *B = stiff_builders; B->name; B++) {
        bvh b;
        char msg[512];
        int r = stiff_build_checked(&in, B, &b, msg, sizeof msg);
        ck_assert_msg(r >= 0, "%s", msg);
        printf("stiff max.tri, centroid inf: %s %s%s\n", B->name, r ? "refuses: " : "builds a valid tree", r ? msg : "");
        if (r == 0) bvh_free(&b);
    }
    stiff_input_free(&in);
}
END_TEST

/* --- fuzz regressions -------------------------------------------------------------------------- */

/* Load the file src as a FORMAT file (copied under that extension: saved inputs are
 * named by their hashes). Returns 0 when it loaded, -1 when it was refused, checking
 * that a refusal has a message and leaves nothing behind; the message in err. */
static int load_as(const char *src, const char *format, char *err, size_t errlen)
{
    static char buf[1 << 20];
    char name[64];
    FILE *in = fopen(src, "rb");
    ck_assert_msg(in != NULL, "cannot open %s", src);
    size_t len = fread(buf, 1, sizeof buf, in);
    fclose(in);
    snprintf(name, sizeof name, "input.%s", format);
    const char *path = write_temp_file(name, buf, len);
    int rc;
    err[0] = '\0';
    if (strcmp(format, "scene") == 0) {
        scene s;
        rc = scene_load(path, &s, err, errlen);
        if (rc == 0) scene_free(&s);
        else ck_assert(s.mesh.count == 0 && s.mesh.tris == NULL);
    } else {
        mesh m;
        rc = mesh_load(path, &m, err, errlen);
        if (rc == 0) mesh_free(&m);
        else ck_assert(m.count == 0 && m.tris == NULL);
    }
    ck_assert_msg(rc == 0 || (rc == -1 && err[0]), "%s: rc %d, message '%s'", src, rc, err);
    return rc;
}

/* Every file of tests/fuzz/DIR/FORMAT/ through load_as; with seeds, a file named
 * bad_* must be refused and any other must load. Returns how many there were. */
static int load_dir(const char *dir, int seeds)
{
    static const char *formats[] = { "obj", "off", "tri", "scene", "ply" };
    int n = 0;
    for (size_t f = 0; f < sizeof formats / sizeof *formats; f++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/tests/fuzz/%s/%s", PBVH_ROOT, dir, formats[f]);
        DIR *d = opendir(path);
        if (!d) continue;
        struct dirent *e;
        while ((e = readdir(d))) {
            if (e->d_name[0] == '.') continue;
            char src[2048], err[512];
            snprintf(src, sizeof src, "%s/%s", path, e->d_name);
            int rc = load_as(src, formats[f], err, sizeof err);
            if (seeds) {
                int bad = strncmp(e->d_name, "bad_", 4) == 0;
                ck_assert_msg(bad ? rc != 0 : rc == 0, "seed %s/%s: %s", formats[f], e->d_name, rc ? err : "loaded");
            } else {
                printf("stiff fuzz regression %s/%s: %s\n", formats[f], e->d_name, rc == 0 ? "loads" : err);
            }
            n++;
        }
        closedir(d);
    }
    return n;
}

/* tests/fuzz/regressions/FORMAT/: inputs that once crashed, hung or upset a
 * sanitizer under `make fuzz`; each must now load or be refused with a message,
 * leaving nothing behind. tests/fuzz/corpus/FORMAT/: the fuzzer's seeds, valid
 * files that must load and bad_* files that must be refused. */
START_TEST(test_fuzz_regressions)
{
    int n = load_dir("regressions", 0);
    int seeds = load_dir("corpus", 1);
    printf("stiff fuzz: %d regression inputs, %d seeds as expected\n", n, seeds);
    ck_assert_int_gt(seeds, 0);
}
END_TEST

/* --- lesson 04: the bin index at its boundaries ------------------------------------------------
 * Case 12 through bin_axis_make and bin_index themselves: for centroid ranges of
 * every kind (ordinary, one ulp wide, subnormal, reaching +-FLT_MAX, wider than
 * FLT_MAX) and every K, the minimum goes to bin 0, the maximum to bin K-1 (the
 * subnormal ranges too, since binning.h's pre-scale), and a larger centroid never to
 * a smaller bin. */
START_TEST(test_bin_index_bounds)
{
    rng g = rng_seed(1212);
    static const int ks[] = { BINS_MIN, 3, 4, 16, 64, 100, BINS_MAX };
    int last_hits = 0, n = 0;
    for (int i = 0; i < 200000; i++) {
        float lo, hi;
        int kind = i % 6;
        float a = rng_range(&g, -1, 1), b = rng_range(&g, -1, 1);
        if (kind == 0) { lo = a; hi = a + fabsf(b) * 0.5f + 1e-3f; }
        else if (kind == 1) { lo = a * 1e6f; hi = nextafterf(lo, INFINITY); }
        else if (kind == 2) { lo = a * 0x1p-140f; hi = lo + fabsf(b) * 0x1p-140f + 0x1p-149f; }
        else if (kind == 3) { lo = -FLT_MAX * fabsf(a); hi = FLT_MAX * fabsf(b); }
        else if (kind == 4) { lo = -FLT_MAX; hi = FLT_MAX; }
        else { lo = a * 1e30f; hi = lo * (1.0f + fabsf(b)) + 1e30f; }
        if (!(hi > lo)) continue;
        int k = ks[i % (int)(sizeof ks / sizeof *ks)];
        bin_axis ax = bin_axis_make(lo, hi, k);
        int b_lo = bin_index(ax, lo), b_hi = bin_index(ax, hi);
        float mid = lo + (hi - lo) * rng_float(&g);
        if (!isfinite(mid)) mid = lo * 0.5f + hi * 0.5f;
        if (mid < lo) mid = lo;
        if (mid > hi) mid = hi;
        int b_mid = bin_index(ax, mid);
        n++;
        last_hits += b_hi == k - 1;
        ck_assert_msg(b_lo == 0 && b_hi == k - 1 && b_mid >= b_lo && b_mid <= b_hi,
                      "K=%d range [%a, %a]: bins %d, %d (mid %a), %d", k, lo, hi, b_lo, b_mid, mid, b_hi);
    }
    printf("stiff bin_index: %d ranges, the maximum in the last bin in %d\n", n, last_hits);
}
END_TEST

/* --- bugs of common/ray.c, now regression tests ----------------------------------------------
 * Found by the cases above, cut down to one triangle and one ray each (the values
 * the failing case printed in hex floats), and fixed in ray.c by commits a2f2bd2
 * (non-finite barycentrics reject; the watertight test decides in double when its
 * edge functions overflow) and 14c6f58 (a hit must lie on its triangle). Each
 * asserts what must hold (the cases count the same symptoms as off_triangle and
 * bad_uv, stiff.h). */
typedef struct {
    const char *what;
    tri_test test;
    float tri[9], o[3], d[3];
} known_bug;

static const known_bug known_bugs[] = {
    /* From huge_tiny (scale 1e18): det and u*det overflow to inf; inf <= inf passes the
     * edge tests, u = v = inf * 0 = NaN, and t from the plane gives a point 1e17 off
     * the triangle. The double reference misses. The BVH's box test misses too:
     * traversal and brute force disagree. */
    { "Moller-Trumbore accepts a hit when det overflows (coordinates 1e18, d not normalised)", TRI_MOLLER,
      { -0x1.8f90e8p+57f, -0x1.9a48fp+59f, 0x1.12fa4cp+58f, -0x1.e0adcp+57f, -0x1.9a48fp+59f, 0x1.e0adcp+57f,
        -0x1.ea1882p+56f, -0x1.b38e6p+59f, 0x1.ea1882p+56f },
      { -0x1.c3b01p+57f, 0x1.864d98p+61f, 0x1.e07338p+57f }, { 0x1.a3ebp+58f, -0x1.37cc68p+61f, -0x1.a2c308p+59f } },
    /* From deep (sizes 2^-k): det = 2^-150-ish is a subnormal or 0 after rounding, 1/|det|
     * is inf, and the barycentrics are NaN; the point is off the triangle. */
    { "Moller-Trumbore accepts a hit when det underflows (a triangle of size 2^-50)", TRI_MOLLER,
      { 0x1p-50f, 0, 0, 0x1p-49f, 0x1p-50f, 0, 0x1.8p-50f, 0, 0x1p-50f },
      { 0x1.681e98p-49f, 0x1.5966dp-56f, -0x1.236956p-50f }, { -0x1.0547c4p-49f, 0x1.a2f7b2p-53f, 0x1.3b3b7ep-50f } },
    /* From far (offset 1e7), a ray from the origin: the edge tests' cancellation accepts
     * a point 31 units outside a triangle 0.5 units across (float spacing there: 1).
     * Finite u, v; the double reference misses; so does the box test. */
    { "Moller-Trumbore accepts a hit 31 units off a triangle 1e7 from the ray origin", TRI_MOLLER,
      { 0x1.312d48p+23f, 0x1.312b8ep+22f, -0x1.312d18p+23f, 0x1.312d26p+23f, 0x1.312b78p+22f, -0x1.312d06p+23f,
        0x1.312d26p+23f, 0x1.312b78p+22f, -0x1.312d0cp+23f },
      { 0, 0, 0 }, { 0x1.312d0ep+23f, 0x1.312b76p+22f, -0x1.312d16p+23f } },
    /* From deep (sizes 2^-k): a real hit (the double reference agrees, t = 1) reported
     * with u = inf, v = NaN: 1/|det| overflows. */
    { "Moller-Trumbore reports u = inf, v = NaN for a real hit on a triangle of size 2^-44", TRI_MOLLER,
      { 0x1p-44f, 0, 0, 0x1p-43f, 0x1p-44f, 0, 0x1.8p-44f, 0, 0x1p-44f },
      { 0x1.5070eap-43f, 0x1.1636aep-44f, -0x1.472828p-42f }, { -0x1.41c3a8p-45f, -0x1.636aep-48f, 0x1.472828p-42f } },
    /* From binning (extents near FLT_MAX): the sheared edge functions overflow (products
     * of 1e38s), det = inf, and w * (1/det) = inf * 0 = NaN. */
    { "watertight reports v = NaN when its edge functions overflow (coordinates 1e38)", TRI_WATERTIGHT,
      { 0x1.13979p+123f, -0x1.0e8c46p+125f, -0x1.758cdp+123f, 0x1.daeb2p+123f, -0x1.e99c34p+124f, -0x1.1e3ea8p+123f,
        0x1.3fcde4p+121f, -0x1.dda608p+124f, -0x1.b15f4ep+123f },
      { 0x1.29f22cp+121f, -0x1.16956p+125f, -0x1.33029cp+124f }, { 0x1.5dbb8p+117f, 0x1.3e12ep+122f, 0x1.694bd4p+122f } },
};

/* A known bug's one-triangle mesh, its triangle, and its ray. */
static void known_bug_input(const known_bug *k, stiff_input *in, tri *t, vec3 *o, vec3 *d)
{
    memset(in, 0, sizeof *in);
    ck_assert_int_eq(mesh_alloc(&in->m, 1), 0);
    tri q = { v3(k->tri[0], k->tri[1], k->tri[2]), v3(k->tri[3], k->tri[4], k->tri[5]), v3(k->tri[6], k->tri[7], k->tri[8]) };
    *t = in->m.tris[0] = q;
    mesh_update_centroids(&in->m);
    *o = v3(k->o[0], k->o[1], k->o[2]);
    *d = v3(k->d[0], k->d[1], k->d[2]);
}

/* What should hold for every hit of every test: finite barycentrics in [0, 1], a
 * point on the triangle (up to t's rounding), and the same answer through a BVH as
 * by brute force. */
START_TEST(test_known_bug)
{
    const known_bug *k = &known_bugs[_i];
    stiff_input in;
    tri t;
    vec3 o, d;
    known_bug_input(k, &in, &t, &o, &d);
    ray r = ray_make(o, d);
    hit h = hit_none(INFINITY), hb = hit_none(INFINITY);
    tri_intersect(k->test, &r, &t, 0, &h);
    bvh b;
    char msg[512];
    ck_assert_msg(stiff_build_checked(&in, stiff_best_builder(), &b, msg, sizeof msg) == 0, "%s", msg);
    bvh_intersect(&b, &in.m, &r, k->test, &hb, NULL);
    bvh_free(&b);
    int uv_ok = h.prim == NO_HIT || (h.u >= 0 && h.u <= 1 && h.v >= 0 && h.v <= 1 && h.u + h.v <= 1.0f + 0x1p-23f);
    int on_tri = !stiff_off_triangle(&in.m, o, d, &h);
    int same = h.prim == hb.prim && (h.prim == NO_HIT || h.t == hb.t);
    /* Against the double reference (Moller-Trumbore in double): where it hits, the
     * watertight test hits at the same t, and a Moller-Trumbore hit is at that t too
     * (Moller-Trumbore may drop it: its documented limit). Where the reference misses,
     * a hit must still lie on the triangle (on_tri above): at 1e38 the watertight
     * test hits a ray the reference misses, and that hit passes the on-triangle
     * check, so a reference miss is not taken as proof. */
    const double od[3] = { o.x, o.y, o.z }, dd[3] = { d.x, d.y, d.z };
    hit_d ref = brute_intersect_double(&in.m, od, dd, INFINITY);
    hit hw = hit_none(INFINITY);
    tri_intersect(TRI_WATERTIGHT, &r, &t, 0, &hw);
    stiff_input_free(&in);
    if (ref.prim != NO_HIT) {
        ck_assert_msg(hw.prim == 0 && fabs(hw.t - ref.t) <= 1e-6 * ref.t, "%s: reference hits at %a, watertight %u at %a",
                      k->what, ref.t, hw.prim, (double)hw.t);
        ck_assert_msg(h.prim == NO_HIT || fabs(h.t - ref.t) <= 1e-6 * ref.t, "%s: hit at %a, the reference at %a",
                      k->what, (double)h.t, ref.t);
    }
    ck_assert_msg(uv_ok, "%s: u %a v %a", k->what, h.u, h.v);
    ck_assert_msg(on_tri, "%s: the hit at t %a is off the triangle", k->what, h.t);
    ck_assert_msg(same, "%s: brute force hits %u at %a, the BVH %u at %a", k->what, h.prim, h.t, hb.prim, hb.t);
}
END_TEST

/* Hits that both triangle tests missed, found by a randomized search with
 * brute_judge (a sliver or an origin near the plane, where the float sign of t
 * cancels away; products of 2^44 and of 2^60 x 2^70 that overflow in float while
 * det does not), fixed in ray.c (t's sign is left to finish_hit's double t; an
 * overflow goes to double). Each is a clear hit: both tests and the BVH must find it,
 * judged RIGHT against the double reference. */
static const known_bug missed_hits[] = {
    { "a sliver seen from 29 float units off its plane (scale 1)", TRI_WATERTIGHT,
      { 0x1.ac7f3ap-1f, -0x1.2f2ddep-1f, -0x1.fd5688p-4f, -0x1.db46f8p-2f, -0x1.997c08p-1f, 0x1.3e0cf2p-3f,
        0x1.9814fcp-1f, -0x1.326fa8p-1f, -0x1.da3a7cp-4f },
      { 0x1.485054p-2f, -0x1.595cdcp-1f, -0x1.b66376p-7f }, { 0x1.b7c3e4p-1f, -0x1.c10f18p+0f, 0x1.b8c1ecp-2f } },
    { "a sliver seen from just off its plane, an axis ray (scale 1)", TRI_MOLLER,
      { 0x1.17158ap-2f, 0x1.29847cp-3f, -0x1.7953cp-1f, -0x1.b253aap-2f, -0x1.a75946p-3f, -0x1.cef68p-1f,
        0x1.6c2ceap-4f, 0x1.ae6a6p-5f, -0x1.8fe24ep-1f },
      { 0x1.d67af8p-5f, 0x1.2be35ap-5f, -0x1.93c3b6p-1f }, { 0, -1, -0.0f } },
    { "the scaled distance overflows (coordinates 2^44, an axis ray)", TRI_WATERTIGHT,
      { -0x1.94ddb2p+40f, 0x1.2e6dfap+44f, 0x1.a71114p+44f, -0x1.df7316p+43f, -0x1.8728dap+44f, 0x1.8224d6p+44f,
        0x1.5f2006p+42f, -0x1.f5486p+43f, 0x1.a7c09ep+44f },
      { -0x1.306c3p+42f, -0x1.3c3238p+42f, 0x1.99d8fep+44f }, { 0, -0.0f, 1 } },
    { "s x e1 overflows though det does not (a triangle 2^61 across, 2^70 away)", TRI_MOLLER,
      { -0x1p60f, -0x1p60f, 0, 0x1p60f, -0x1p60f, 0, 0, 0x1p60f, 0 }, { 0, 0, 0x1p70f }, { 0, 0, -1 } },
};

START_TEST(test_missed_hit)
{
    const known_bug *k = &missed_hits[_i];
    stiff_input in;
    tri t;
    vec3 o, d;
    known_bug_input(k, &in, &t, &o, &d);
    const double od[3] = { o.x, o.y, o.z }, dd[3] = { d.x, d.y, d.z };
    hit_d ref = brute_intersect_double(&in.m, od, dd, INFINITY);
    ck_assert_msg(ref.prim == 0, "%s: the double reference misses", k->what);
    ray r = ray_make(o, d);
    bvh b;
    char msg[512];
    ck_assert_msg(stiff_build_checked(&in, stiff_best_builder(), &b, msg, sizeof msg) == 0, "%s", msg);
    for (int test = 0; test < 2; test++) {
        hit h = hit_none(INFINITY), hb = hit_none(INFINITY);
        tri_intersect((tri_test)test, &r, &t, 0, &h);
        bvh_intersect(&b, &in.m, &r, (tri_test)test, &hb, NULL);
        ck_assert_msg(brute_judge(&in.m, od, dd, &h, ref) == JUDGE_RIGHT, "%s, %s: prim %u t %a, the reference at %a",
                      k->what, tri_test_name((tri_test)test), h.prim, (double)h.t, ref.t);
        ck_assert_msg(hb.prim == h.prim && hb.t == h.t, "%s, %s: the BVH hits %u at %a", k->what,
                      tri_test_name((tri_test)test), hb.prim, (double)hb.t);
    }
    bvh_free(&b);
    stiff_input_free(&in);
}
END_TEST

/* Two triangles an ulp apart at x = 2^-121, hit at t = 2^-141, a subnormal: the
 * closest hit is a tie in float, which the lower index wins, and the farther
 * triangle's box is entered an ulp of 2^-149 after t. A relative margin on t rounded
 * away there, and every tree that put the two in different leaves answered the
 * other triangle (ray.h, SLAB_TMAX_TINY). */
START_TEST(test_subnormal_tie)
{
    stiff_input in;
    memset(&in, 0, sizeof in);
    ck_assert_int_eq(mesh_alloc(&in.m, 2), 0);
    const float x[2] = { 0x1.e27268p-121f, 0x1.e27266p-121f };
    for (int i = 0; i < 2; i++) {
        tri t = { v3(x[i], -1, -1), v3(x[i], 1, -1), v3(x[i], -1, 1) };
        in.m.tris[i] = t;
    }
    mesh_update_centroids(&in.m);
    ray r = ray_make(v3(0, 0, 0), v3(0x1.76d46cp+20f, 0, 0));
    for (int test = 0; test < 2; test++) {
        hit hb = hit_none(INFINITY);
        brute_intersect(&in.m, &r, (tri_test)test, &hb);
        ck_assert_msg(hb.prim == 0, "%s: brute force hits %u at %a", tri_test_name((tri_test)test), hb.prim, hb.t);
        for (const stiff_builder *B = stiff_builders; B->name; B++) {
            bvh b;
            char msg[512];
            ck_assert_msg(stiff_build_checked(&in, B, &b, msg, sizeof msg) == 0, "%s", msg);
            hit h = hit_none(INFINITY);
            bvh_intersect(&b, &in.m, &r, (tri_test)test, &h, NULL);
            bvh_free(&b);
            ck_assert_msg(h.prim == hb.prim && h.t == hb.t, "%s, %s: the BVH hits %u at %a, brute force %u at %a", B->name,
                          tri_test_name((tri_test)test), h.prim, h.t, hb.prim, hb.t);
        }
    }
    stiff_input_free(&in);
}
END_TEST

/* Rays through the shared edge of two coplanar triangles, where the watertight
 * test's rounding picks the triangle that the exact ray just misses. It must still
 * hit one of the two, by brute force and through every tree, also where the two
 * lie in different leaves: traversal grows every box by a margin beyond
 * finish_hit's (box_pad in common/bvh.c). Without it the first ray missed both
 * through lesson 02's sweep tree, whose leaves part the two.
 *  - From a review: the edge on the line y = 0, z = 6, the ray 3e-8 inside B. It
 *    picks A, whose box the exact ray misses; a check that every hit lies in its own
 *    triangle's box (tried once, to make brute force and traversal agree by
 *    construction) rejected A, and neither was hit.
 *  - From a search of rays within 8 ulps of shared axis-aligned edges: it picks B,
 *    3.8e-6 off B along x, where finish_hit allowed 4 ulps of that axis's own
 *    magnitudes (3.3e-6); the margin is now 8 ulps of the largest on any axis. */
static const struct { const char *what; float tri[2][9]; float o[3], d[3]; } edge_rays[] = {
    { "edge y = 0, z = 6; the ray 3e-8 inside B",
      { { 0, 0, 6, 15, 0, 6, 29, 14, 13 }, { 15, 0, 6, 0, 0, 6, 4, -12, 0 } },
      { 0x1.ae34ap+2f, 0x1.cb0f5ap-6f, 0x1.7de8b6p+2f }, { -0x1.734p-5f, -0x1.cb0f88p-6f, 0x1.0ba5p-5f } },
    { "edge x = -4, y = 14; 3.8e-6 beyond B's box",
      { { -4, 14, -0.5f, -4, 14, 13, -2, 13, 12 }, { -4, 14, 13, -4, 14, -0.5f, -10.5f, 17.25f, 8 } },
      { 0x1.bf27e4p+3f, 0x1.a9c8a6p+0f, -0x1.f1d0cep+3f }, { -0x1.1f93fp+4f, 0x1.8ac6eap+3f, 0x1.76cebep+4f } },
};

START_TEST(test_shared_edge_ray)
{
    const float *v = edge_rays[_i].tri[0], *w = edge_rays[_i].tri[1];
    stiff_input in;
    memset(&in, 0, sizeof in);
    ck_assert_int_eq(mesh_alloc(&in.m, 2), 0);
    in.m.tris[0] = (tri){ v3(v[0], v[1], v[2]), v3(v[3], v[4], v[5]), v3(v[6], v[7], v[8]) };
    in.m.tris[1] = (tri){ v3(w[0], w[1], w[2]), v3(w[3], w[4], w[5]), v3(w[6], w[7], w[8]) };
    mesh_update_centroids(&in.m);
    const float *o = edge_rays[_i].o, *d = edge_rays[_i].d;
    ray r = ray_make(v3(o[0], o[1], o[2]), v3(d[0], d[1], d[2]));
    const double od[3] = { o[0], o[1], o[2] }, dd[3] = { d[0], d[1], d[2] };
    hit_d ref = brute_intersect_double(&in.m, od, dd, INFINITY);
    ck_assert(ref.prim != NO_HIT);
    hit hb = hit_none(INFINITY);
    brute_intersect(&in.m, &r, TRI_WATERTIGHT, &hb);
    ck_assert_msg(hb.prim != NO_HIT && fabs(hb.t - ref.t) < 1e-6 * ref.t, "%s: brute force %u at %a, the reference at %a",
                  edge_rays[_i].what, hb.prim, (double)hb.t, ref.t);
    for (const stiff_builder *B = stiff_builders; B->name; B++) {
        bvh b;
        char msg[512];
        ck_assert_msg(stiff_build_checked(&in, B, &b, msg, sizeof msg) == 0, "%s", msg);
        hit h = hit_none(INFINITY);
        bvh_intersect(&b, &in.m, &r, TRI_WATERTIGHT, &h, NULL);
        bvh_free(&b);
        ck_assert_msg(h.prim == hb.prim && h.t == hb.t, "%s, %s: the BVH hits %u at %a", edge_rays[_i].what, B->name,
                          h.prim, (double)h.t);
    }
    stiff_input_free(&in);
}
END_TEST

/* Once a bug of lesson 04 (lessons/04_binning/binning.h, half_area), now a
 * regression test: the extents were subtracted in float, so a box wider than FLT_MAX
 * (coordinates of both signs beyond 1.7e38; the loaders accept them) had an infinite
 * area, every split cost inf/inf = NaN, and the root of case binning's "extents near
 * FLT_MAX" (400 triangles; lesson 03's sweep splits it into 657 nodes) stayed one
 * leaf. */
START_TEST(test_binned_area_of_huge_box)
{
    box4 wide = { { -3e38f, -1.0f, -1.0f, 0.0f }, { 3e38f, 1.0f, 1.0f, 0.0f } };
    double area = half_area(&wide);
    const stiff_case *c = stiff_find_case("binning");
    stiff_input in;
    memset(&in, 0, sizeof in);
    ck_assert_int_eq(c->make(&in, 1), 0);
    uint32_t worst = UINT32_MAX;
    const char *who = "";
    for (const stiff_builder *B = stiff_builders; B->name; B++) {
        if (!(B->flags & STIFF_BINNED)) continue;
        bvh b;
        char msg[512];
        ck_assert_msg(stiff_build_checked(&in, B, &b, msg, sizeof msg) == 0, "%s", msg);
        if (b.nodes_used < worst) { worst = b.nodes_used; who = B->name; }
        bvh_free(&b);
    }
    uint32_t ntris = in.m.count;
    stiff_input_free(&in);
    ck_assert_msg(isfinite(area), "half_area of a box 6e38 wide: %g", area);
    ck_assert_msg(worst > 1, "%s: the root of %u triangles stays a leaf", who, ntris);
}
END_TEST

int main(void)
{
    for (int c = 0; stiff_cases[c].name; c++)
        for (int v = 0; v < stiff_cases[c].variants && njobs < (int)(sizeof jobs / sizeof *jobs); v++) {
            jobs[njobs].c = c;
            jobs[njobs++].v = v;
        }
    Suite *s = suite_create("stiff");
    TCase *tc = tcase_create("cases");
    tcase_set_timeout(tc, 600);   /* under valgrind; a normal run takes seconds */
    tcase_add_loop_test(tc, test_case, 0, njobs);
    suite_add_tcase(s, tc);
    TCase *tl = tcase_create("loading");
    tcase_set_timeout(tl, 120);
    tcase_add_test(tl, test_nonfinite_files);
    tcase_add_test(tl, test_flt_max_file);
    tcase_add_test(tl, test_bin_index_bounds);
    suite_add_tcase(s, tl);
    TCase *tk = tcase_create("known_bugs");
    tcase_add_loop_test(tk, test_known_bug, 0, (int)(sizeof known_bugs / sizeof *known_bugs));
    tcase_add_loop_test(tk, test_missed_hit, 0, (int)(sizeof missed_hits / sizeof *missed_hits));
    tcase_add_test(tk, test_subnormal_tie);
    tcase_add_loop_test(tk, test_shared_edge_ray, 0, (int)(sizeof edge_rays / sizeof *edge_rays));
    tcase_add_test(tk, test_binned_area_of_huge_box);
    suite_add_tcase(s, tk);
    TCase *tf = tcase_create("fuzz_regressions");
    tcase_set_timeout(tf, 120);
    tcase_add_test(tf, test_fuzz_regressions);
    suite_add_tcase(s, tf);
    return run_suite(s);
}
