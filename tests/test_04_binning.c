/* test_04_binning.c - lesson 04: the bin function stays in range on any centroid set
 * (c == max, tiny and huge extents, far from the origin), where the naive reciprocal
 * does not; the chosen split is the best of the binned planes and the partition
 * gives exactly the bins that were scored; with a bin per centroid the cost is the
 * full sweep's; trees are valid with hits equal to brute force on every kind of
 * scene, degenerate ones included; threads give the same tree byte for byte; the
 * lesson picks the fewest bins within its bar on every scene (pick.h).
 * Clean under `make test LESSON=04 SANITIZE=1` (ASan, UBSan, float-divide-by-zero,
 * float-cast-overflow). */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "common/rng.h"
#include "common/scene.h"
#include "lessons/02_sah/sah.h"
#include "lessons/04_binning/binning.h"
#include "lessons/04_binning/pick.h"
#include "test_util.h"

static const int ks[] = { 2, 3, 4, 7, 8, 16, 32, 100, 128, 255, 256 };
#define NKS (int)(sizeof ks / sizeof ks[0])

/* --- Step 3: the bin function ------------------------------------------------- */

/* Bins of sorted centroids: all in range, c == min in bin 0, c == max in bin K-1
 * (whenever min < max), never decreasing. */
static void check_bins(const float *c, int n, int k)
{
    float lo = c[0], hi = c[0];
    for (int i = 1; i < n; i++) { lo = c[i] < lo ? c[i] : lo; hi = c[i] > hi ? c[i] : hi; }
    bin_axis ax = bin_axis_make(lo, hi, k);
    int prev = -1;
    float prev_c = -INFINITY;
    for (int i = 0; i < n; i++) {
        int b = bin_index(ax, c[i]);
        ck_assert_msg(b >= 0 && b < k, "K=%d: centroid %.9g in [%.9g, %.9g] got bin %d", k, c[i], lo, hi, b);
        if (c[i] >= prev_c) ck_assert_msg(b >= prev, "K=%d: bins decrease at %.9g", k, c[i]);
        /* Step 6's form (bin_left_of) gives the same side for planes around the bin. */
        for (int last = b - 1; last <= b; last++)
            if (last >= 0 && last <= k - 2)
                ck_assert_msg(bin_left_of(ax, c[i], (float)(last + 1)) == (b <= last),
                              "K=%d: centroid %a in bin %d, plane after bin %d: sides differ", k, c[i], b, last);
        prev = b;
        prev_c = c[i];
    }
    ck_assert_int_eq(bin_index(ax, lo), 0);
    /* Subnormal extents included (binning.h's pre-scale): the largest reaches the top. */
    if (hi > lo) ck_assert_msg(bin_index(ax, hi) == k - 1, "K=%d: max %a of [%a, %a] in bin %d", k, hi, lo, hi,
                               bin_index(ax, hi));
}

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* n centroids in [base, base + extent], sorted, including both ends. */
static void centroid_set(float *c, int n, double base, double extent, rng *r)
{
    for (int i = 0; i < n; i++) c[i] = (float)(base + extent * rng_float(r));
    c[0] = (float)base;
    c[n - 1] = (float)(base + extent);
    qsort(c, (size_t)n, sizeof *c, cmp_float);
}

START_TEST(test_bin_index_in_range)
{
    static const struct { double base, extent; } sets[] = {
        { 0, 1 }, { -1, 2 }, { 0.1, 1e-7 }, { 1, 1e-6 }, { 0, 1e-30 }, { 1e-30, 1e-30 }, { -5e29, 1e30 },
        { 0, 1e30 }, { 1e7, 1 }, { 1e7, 1e-3 }, { -1e7, 3 }, { 1e7, 1e7 }, { 0, 1e-38 }, { 0, 1e-44 },
        { -3e38, 6e38 }, { 3.0e38, 4e37 }, { 123.456, 0.001 },
    };
    rng r = rng_seed(41);
    float c[257];
    for (size_t s = 0; s < sizeof sets / sizeof sets[0]; s++)
        for (int q = 0; q < NKS; q++)
            for (int rep = 0; rep < 20; rep++) {
                int n = 2 + (int)(rng_u32(&r) % 256);
                centroid_set(c, n, sets[s].base, sets[s].extent, &r);
                check_bins(c, n, ks[q]);
            }
    /* Two centroids one float apart, anywhere: the smallest extents there are. */
    for (int rep = 0; rep < 2000; rep++) {
        double mant = rng_float(&r) - 0.5, scale = pow(10.0, (double)(rng_u32(&r) % 60) - 30.0);
        float a = (float)(mant * scale);
        float pair[2] = { a, nextafterf(a, INFINITY) };
        check_bins(pair, 2, ks[rep % NKS]);
    }
}
END_TEST

/* One centroid c, every plane: bin_left_of against bin_index <= last. c is never
 * below ax.cmin, as in the build (below it, bin_index would convert a number under
 * INT_MIN: undefined). */
static void check_sides(bin_axis ax, int k, float c, const char *what)
{
    for (int last = 0; last <= k - 2; last++)
        ck_assert_msg(bin_left_of(ax, c, (float)(last + 1)) == (bin_index(ax, c) <= last),
                      "%s, K=%d: c = %a, plane after bin %d: sides differ", what, k, c, last);
}

/* bin_left_of against bin_index <= last on every plane: at the coordinate last + 1
 * itself and the float below it, where the clamp is taken (past the top), on inf
 * (an extent beyond FLT_MAX) and on NaN (never a centroid here: the build refuses
 * them, but the rule holds). */
START_TEST(test_partition_side_is_bin_index_side)
{
    rng r = rng_seed(43);
    for (int q = 0; q < NKS; q++) {
        int k = ks[q];
        /* Axes made by hand on which the coordinate is c itself (the second through
         * the pre-scale), so that c = last + 1 is exactly on the boundary. */
        bin_axis unit[2] = { { 0.0f, 1.0f, 1.0f, (float)(k - 1) }, { 0.0f, 0x1p100f, 0x1p-100f, (float)(k - 1) } };
        for (int x = 0; x < 2; x++) {
            float fixed[] = { 0.0f, -0.0f, 0.5f, (float)(k - 1), (float)k - 0.5f, (float)k, 3e38f, INFINITY, NAN };
            for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++) check_sides(unit[x], k, fixed[i], "unit axis");
            for (int b = 1; b <= k - 1; b++) {
                check_sides(unit[x], k, (float)b, "unit axis");
                check_sides(unit[x], k, nextafterf((float)b, 0.0f), "unit axis");
            }
        }
        /* Axes as binning makes them, tiny (the pre-scale), huge and far out
         * included. For each plane, the two neighbouring floats between which the
         * coordinate reaches last + 1 (bisection: the coordinate grows with c). */
        const float ranges[][2] = { { 0.0f, 1.0f }, { -3e38f, 3e38f }, { 1e7f, 1e7f + 1.0f }, { 0.0f, 1e-40f },
                                    { -1.0f, 3.0f } };
        for (size_t x = 0; x < sizeof ranges / sizeof ranges[0]; x++) {
            float lo = ranges[x][0], hi = ranges[x][1];
            bin_axis ax = bin_axis_make(lo, hi, k);
            float probes[] = { lo, nextafterf(lo, INFINITY), rng_range(&r, lo, hi), hi, 3e38f, INFINITY, NAN };
            for (size_t i = 0; i < sizeof probes / sizeof probes[0]; i++) check_sides(ax, k, probes[i], "made axis");
            for (int last = 0; last <= k - 2; last++) {
                float a = lo, b = hi;                   /* coordinate below last + 1 at a, not at b */
                while (nextafterf(a, b) != b) {
                    float mid = (float)((double)a + ((double)b - (double)a) / 2);
                    if (mid <= a || mid >= b) mid = nextafterf(a, b);
                    if (bin_coord(ax, mid) < (float)(last + 1)) a = mid;
                    else b = mid;
                }
                check_sides(ax, k, a, "made axis, below a plane");
                check_sides(ax, k, b, "made axis, at a plane");
            }
        }
    }
}
END_TEST

START_TEST(test_naive_reciprocal_goes_out_of_range)
{
    /* The naive form (int)((c - cmin) * (K / (cmax - cmin))) in float, at c == cmax,
     * against ours, on random ranges: the naive one is out of range often (88%
     * here, printed below), ours never. */
    rng r = rng_seed(7);
    int naive_out = 0, ours_out = 0, n = 100000;
    for (int i = 0; i < n; i++) {
        int k = ks[i % NKS];
        float lo = rng_range(&r, -100.0f, 100.0f), hi = lo + rng_range(&r, 1e-3f, 100.0f);
        float recip = (float)k / (hi - lo);
        float naive = (hi - lo) * recip;
        naive_out += naive >= (float)k;
        ours_out += bin_index(bin_axis_make(lo, hi, k), hi) >= k;
    }
    printf("naive reciprocal: %d of %d maximal centroids out of range (%.1f%%); bin_index: %d\n", naive_out, n,
           100.0 * naive_out / n, ours_out);
    ck_assert_int_gt(naive_out, n / 4);
    ck_assert_int_eq(ours_out, 0);
}
END_TEST

/* --- Steps 4 to 6 against a reference written out plainly ----------------------- */

static double box_half_area(const float lo[3], const float hi[3])
{
    double ex = (double)hi[0] - lo[0], ey = (double)hi[1] - lo[1], ez = (double)hi[2] - lo[2];
    return ex * ey + ey * ez + ez * ex;
}

typedef struct { int axis, bin; uint32_t left; double sum; } ref_split;

/* Every plane between two occupied bins of every live axis, each side's box grown
 * triangle by triangle: the definition of the binned SAH, with no cleverness. */
static ref_split reference_split(const prim_ref *refs, uint32_t n, const box4 *cb, int k)
{
    ref_split best = { -1, -1, 0, INFINITY };
    for (int a = 0; a < 3; a++) {
        bin_axis ax = bin_axis_make(cb->lo[a], cb->hi[a], k);
        for (int plane = 0; plane < k - 1; plane++) {
            float llo[3] = { FLT_MAX, FLT_MAX, FLT_MAX }, lhi[3] = { -FLT_MAX, -FLT_MAX, -FLT_MAX };
            float rlo[3] = { FLT_MAX, FLT_MAX, FLT_MAX }, rhi[3] = { -FLT_MAX, -FLT_MAX, -FLT_MAX };
            uint32_t nl = 0, in_plane_bin = 0;
            for (uint32_t i = 0; i < n; i++) {
                int b = bin_index(ax, refs[i].c[a]);
                int left = b <= plane;
                in_plane_bin += b == plane;
                float *lo = left ? llo : rlo, *hi = left ? lhi : rhi;
                for (int d = 0; d < 3; d++) {
                    lo[d] = refs[i].box.lo[d] < lo[d] ? refs[i].box.lo[d] : lo[d];
                    hi[d] = refs[i].box.hi[d] > hi[d] ? refs[i].box.hi[d] : hi[d];
                }
                nl += (uint32_t)left;
            }
            /* A plane after an empty bin repeats the one before it: the builder
             * skips it, and so do we (it could only tie). */
            if (nl == 0 || nl == n || in_plane_bin == 0) continue;
            double sum = box_half_area(llo, lhi) * nl + box_half_area(rlo, rhi) * (n - nl);
            if (sum < best.sum) { best.axis = a; best.bin = plane; best.left = nl; best.sum = sum; }
        }
    }
    return best;
}

/* n prim_refs from a built-in scene, and their centroid bounds. */
static prim_ref *refs_of(const char *spec, uint32_t *n, uint32_t **idx, box4 *bounds, box4 *cb, mesh *keep)
{
    scene s;
    char err[256];
    ck_assert_msg(scene_load(spec, &s, err, sizeof err) == 0, "%s", err);
    *n = s.mesh.count;
    prim_ref *refs = malloc((*n + 1) * sizeof *refs);
    *idx = malloc((*n + 1) * sizeof **idx);
    ck_assert(refs && *idx);
    refs_make(&s.mesh, refs, *idx, 0, *n, bounds, cb);
    *keep = s.mesh;       /* the scene's mesh, freed by the caller */
    return refs;
}

START_TEST(test_split_is_best_binned_plane_and_partition_matches)
{
    static const char *const specs[] = { "random:2:3", "random:3:4", "random:5:5", "random:9:6", "random:40:7",
                                         "random:300:8", "torus:400", "terrain:600:2", "coplanar:200:3",
                                         "random:3000:9" };
    static bin_set bins;
    bin_set_clear(&bins);
    for (size_t s = 0; s < sizeof specs / sizeof specs[0]; s++)
        for (int q = 0; q < NKS; q++) {
            int k = ks[q];
            uint32_t n, *idx;
            box4 bounds, cb;
            mesh m;
            prim_ref *refs = refs_of(specs[s], &n, &idx, &bounds, &cb, &m);
            binned_split got = binned_best_split(refs, n, half_area(&bounds), &cb, k, SAH_DEFAULT, &bins);
            ref_split want = reference_split(refs, n, &cb, k);
            ck_assert_msg(got.s.axis == want.axis && got.bin == want.bin && got.s.left_count == want.left,
                          "%s K=%d: got axis %d bin %d left %u, want axis %d bin %d left %u", specs[s], k,
                          got.s.axis, got.bin, got.s.left_count, want.axis, want.bin, want.left);
            if (want.axis < 0) {          /* nothing to split: nothing to partition */
                free(refs);
                free(idx);
                mesh_free(&m);
                continue;
            }
            double cost = 1.0 + want.sum / half_area(&bounds);
            ck_assert_msg(fabs(got.s.cost - cost) <= 1e-12 * cost, "%s K=%d: cost %.17g, want %.17g", specs[s], k,
                          got.s.cost, cost);
            /* The bins are left empty for the next node. */
            for (int a = 0; a < 3; a++)
                for (int j = 0; j < BINS_MAX; j++) ck_assert_uint_eq(bins.count[a][j], 0);
            /* Partition: the left part is exactly the triangles of bins 0..bin. */
            box4 lcb, rcb;
            uint32_t left = binned_partition(refs, idx, n, &got, &lcb, &rcb);
            ck_assert_uint_eq(left, got.s.left_count);
            bin_axis ax = bin_axis_make(cb.lo[got.s.axis], cb.hi[got.s.axis], k);
            box4 lbox = box4_empty(), rbox = box4_empty(), lc = box4_empty(), rc = box4_empty();
            for (uint32_t i = 0; i < n; i++) {
                int b = bin_index(ax, refs[i].c[got.s.axis]);
                ck_assert_msg((i < left) == (b <= got.bin), "%s K=%d: triangle at %u in bin %d", specs[s], k, i, b);
                /* refs and tri_idx moved together. */
                ck_assert(refs[i].c[0] == m.centroids[idx[i]].x && refs[i].c[1] == m.centroids[idx[i]].y);
                if (i < left) { lbox = box4_union(lbox, &refs[i].box); lc = box4_add_point(lc, refs[i].c); }
                else { rbox = box4_union(rbox, &refs[i].box); rc = box4_add_point(rc, refs[i].c); }
            }
            /* The children's boxes from the bins, and their centroid bounds, are exact. */
            ck_assert(memcmp(lbox.lo, got.left.lo, 12) == 0 && memcmp(lbox.hi, got.left.hi, 12) == 0);
            ck_assert(memcmp(rbox.lo, got.right.lo, 12) == 0 && memcmp(rbox.hi, got.right.hi, 12) == 0);
            ck_assert(memcmp(lc.lo, lcb.lo, 12) == 0 && memcmp(lc.hi, lcb.hi, 12) == 0);
            ck_assert(memcmp(rc.lo, rcb.lo, 12) == 0 && memcmp(rc.hi, rcb.hi, 12) == 0);
            free(refs);
            free(idx);
            mesh_free(&m);
        }
}
END_TEST

/* --- With a bin per centroid, the full sweep's answer ---------------------------- */

/* The SAH cost of lesson 04's tree over m (k bins, adaptive or not) and of lesson
 * 02's full sweep, both terminated by lesson 03's rule. */
static void binned_and_sweep_sah(const mesh *m, int k, int adaptive, double *binned, double *sweep)
{
    bvh a, b;
    char err[256];
    binned_options bo = { SAH_DEFAULT, k, 1, adaptive };
    sweep_options so = { SAH_DEFAULT, 0, leaf_rule_sah, NULL };
    ck_assert_msg(build_binned(&a, m, &bo, err, sizeof err) == 0, "%s", err);
    ck_assert_msg(build_sweep(&b, m, &so, err, sizeof err) == 0, "%s", err);
    *binned = bvh_sah_cost(&a, SAH_DEFAULT);
    *sweep = bvh_sah_cost(&b, SAH_DEFAULT);
    bvh_free(&a);
    bvh_free(&b);
}

/* n triangles whose centroids lie at distinct integers on every axis (three
 * random permutations of 0..n-1), of random small shapes. The centroid is the box
 * centre (mesh.c), so each triangle's box is made [c - h, c + h] exactly, with h a
 * multiple of 1/8 (c +- h exact in float), and its third corner inside. With K >= n bins the bin
 * width of a node is at most (n-1)/K < 1, so two neighbouring centroids are always
 * in different bins and every plane the sweep tries, the bins try too. (K at least
 * the number of centroids is not enough in general: two centroids closer than a bin
 * width share a bin however many there are.) */
static void make_grid_centroids(mesh *m, uint32_t n, uint64_t seed)
{
    ck_assert_int_eq(mesh_alloc(m, n), 0);
    rng r = rng_seed(seed);
    uint32_t *perm[3];
    for (int a = 0; a < 3; a++) {
        perm[a] = malloc(n * sizeof *perm[a]);
        for (uint32_t i = 0; i < n; i++) perm[a][i] = i;
        for (uint32_t i = n - 1; i > 0; i--) {
            uint32_t j = rng_u32(&r) % (i + 1), t = perm[a][i];
            perm[a][i] = perm[a][j];
            perm[a][j] = t;
        }
    }
    for (uint32_t i = 0; i < n; i++) {
        vec3 c = v3((float)perm[0][i], (float)perm[1][i], (float)perm[2][i]);
        float hz = (float)(1 + rng_u32(&r) % 15) / 8, hy = (float)(1 + rng_u32(&r) % 15) / 8;
        float hx = (float)(1 + rng_u32(&r) % 15) / 8;
        float uz = rng_range(&r, -hz, hz), uy = rng_range(&r, -hy, hy), ux = rng_range(&r, -hx, hx);
        m->tris[i].v0 = v3(c.x - hx, c.y - hy, c.z - hz);
        m->tris[i].v1 = v3(c.x + hx, c.y + hy, c.z + hz);
        m->tris[i].v2 = v3(c.x + ux, c.y + uy, c.z + uz);
    }
    mesh_update_centroids(m);
    for (uint32_t i = 0; i < n; i++)        /* the premise above */
        ck_assert(m->centroids[i].x == (float)perm[0][i] && m->centroids[i].y == (float)perm[1][i] &&
                  m->centroids[i].z == (float)perm[2][i]);
    for (int a = 0; a < 3; a++) free(perm[a]);
}

START_TEST(test_enough_bins_equal_the_sweep)
{
    static const uint32_t sizes[] = { 2, 3, 10, 60, 200 };
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++)
        for (uint64_t seed = 1; seed <= 4; seed++)
            for (int kk = 0; kk < 2; kk++) {
                mesh m;
                make_grid_centroids(&m, sizes[s], seed);
                int k = kk == 0 ? (int)sizes[s] : BINS_MAX;   /* as many bins as centroids, then 256 */
                /* The root's split: the same cost as lesson 02's. */
                sah_split sweep = sah_best_split_root(&m, SAH_DEFAULT, 0);
                uint32_t n = m.count, *idx = malloc(n * sizeof *idx);
                prim_ref *refs = malloc(n * sizeof *refs);
                box4 bounds, cb;
                static bin_set bins;
                bin_set_clear(&bins);
                refs_make(&m, refs, idx, 0, n, &bounds, &cb);
                binned_split got = binned_best_split(refs, n, half_area(&bounds), &cb, k, SAH_DEFAULT, &bins);
                ck_assert_int_ge(got.s.axis, 0);
                ck_assert_msg(fabs(got.s.cost - sweep.cost) <= 1e-6 * sweep.cost,
                              "n=%u seed=%llu K=%d: binned %.9g, sweep %.9g", n, (unsigned long long)seed, k,
                              got.s.cost, sweep.cost);
                /* And the whole tree, both terminated by lesson 03's rule. */
                double sa, sb;
                binned_and_sweep_sah(&m, k, 0, &sa, &sb);
                ck_assert_msg(fabs(sa - sb) <= 1e-6 * sb, "n=%u, K=%d: tree SAH binned %.9g, sweep %.9g", n, k, sa, sb);
                free(refs);
                free(idx);
                mesh_free(&m);
            }
    /* Small built-in scenes, whose centroids are not on a lattice: at 256 bins their
     * trees cost what the sweep's do too. Not a law (see make_grid_centroids), but
     * what these scenes give, and a change to the bins that loses a plane shows. */
    static const char *const small[] = { "random:10", "random:40", "random:100", "sphere:64", "torus:64",
                                         "terrain:50", "coplanar:40" };
    for (size_t q = 0; q < sizeof small / sizeof *small; q++) {
        scene sc;
        char err[256];
        ck_assert_msg(scene_load(small[q], &sc, err, sizeof err) == 0, "%s", err);
        double sa, sb;
        binned_and_sweep_sah(&sc.mesh, BINS_MAX, 0, &sa, &sb);
        ck_assert_msg(fabs(sa - sb) <= 1e-6 * sb, "%s: tree SAH binned %.9g, sweep %.9g", small[q], sa, sb);
        scene_free(&sc);
    }
}
END_TEST

/* --- Whole trees on every kind of scene ----------------------------------------- */

typedef enum { LINE, POINT, SLIVERS, ZERO_AREA, SCALED } made;

/* LINE: every vertex on the x axis (boxes are segments, the root's too).
 * POINT: every triangle collapsed to one point. SLIVERS: needle triangles along
 * parallel lines (boxes almost segments, the root flat). ZERO_AREA: half the
 * triangles degenerate (three collinear vertices), mixed with ordinary ones.
 * SCALED: random triangles scaled by `scale` and moved by `offset`. */
static void make_scene(mesh *m, made kind, uint32_t n, uint64_t seed, float scale, float offset)
{
    ck_assert_int_eq(gen_random(m, n, seed), 0);
    for (uint32_t i = 0; i < n; i++) {
        tri *t = &m->tris[i];
        vec3 *v[3] = { &t->v0, &t->v1, &t->v2 };
        for (int q = 0; q < 3; q++) {
            if (kind == LINE) { v[q]->y = 0.0f; v[q]->z = 0.0f; }
            else if (kind == POINT) *v[q] = v3(0.25f, -0.5f, 0.75f);
            else if (kind == SLIVERS) { v[q]->y = (float)(i % 16) / 16.0f + 1e-6f * (float)q; v[q]->z = 0.5f; }
            else if (kind == ZERO_AREA && i % 2) *v[q] = v3_add(t->v0, v3_scale(v3(1, 2, 3), 0.01f * (float)q));
            else if (kind == SCALED) *v[q] = v3_add(v3_scale(*v[q], scale), v3(offset, offset, offset));
        }
    }
    mesh_update_centroids(m);
}

static void check_tree(const mesh *m, const char *what, int k, int threads, int adaptive)
{
    bvh b;
    char err[256];
    binned_options o = { SAH_DEFAULT, k, threads, adaptive };
    ck_assert_msg(build_binned(&b, m, &o, err, sizeof err) == 0, "%s: %s", what, err);
    bvh_finish(&b, m);
    const char *a = adaptive ? " adaptive" : "";
    ck_assert_msg(bvh_validate(&b, m, err, sizeof err) == 0, "%s K=%d%s: %s", what, k, a, err);
    unsigned long dw = bvh_differ_from_brute(&b, m, TRI_WATERTIGHT, 600, 5);
    unsigned long dm = bvh_differ_from_brute(&b, m, TRI_MOLLER, 200, 6);
    ck_assert_msg(dw == 0 && dm == 0, "%s K=%d%s: %lu watertight and %lu Moller hits differ", what, k, a, dw, dm);
    bvh_free(&b);
}

static const char *const builtin_specs[] = { "random:3000:1", "sphere:2000", "terrain:2000:2", "torus:1500",
                                             "single", "empty", "identical:100", "coplanar:1000:4" };
#define NBUILTIN (int)(sizeof builtin_specs / sizeof builtin_specs[0])

START_TEST(test_builtin_scenes)
{
    scene s;
    char err[256];
    ck_assert_msg(scene_load(builtin_specs[_i], &s, err, sizeof err) == 0, "%s", err);
    check_tree(&s.mesh, builtin_specs[_i], 2, 1, 0);
    check_tree(&s.mesh, builtin_specs[_i], BINS_DEFAULT, 1, 0);
    check_tree(&s.mesh, builtin_specs[_i], BINS_DEFAULT, 1, 1);
    check_tree(&s.mesh, builtin_specs[_i], 256, 1, 0);
    scene_free(&s);
}
END_TEST

START_TEST(test_made_scenes)
{
    static const struct { made kind; uint32_t n; float scale, offset; const char *what; } cases[] = {
        { LINE, 500, 1, 0, "line-like" }, { POINT, 300, 1, 0, "point" }, { SLIVERS, 800, 1, 0, "slivers" },
        { ZERO_AREA, 1000, 1, 0, "zero-area" }, { SCALED, 1000, 1e-30f, 0, "scale 1e-30" },
        { SCALED, 1000, 1e30f, 0, "scale 1e30" }, { SCALED, 1000, 1, 1e7f, "offset 1e7" },
        { SCALED, 1000, 1e-3f, 1e7f, "small, at 1e7" },
    };
    mesh m;
    make_scene(&m, cases[_i].kind, cases[_i].n, 3 + _i, cases[_i].scale, cases[_i].offset);
    for (int q = 0; q < NKS; q += 3) check_tree(&m, cases[_i].what, ks[q], 1, 0);
    check_tree(&m, cases[_i].what, BINS_DEFAULT, 1, 1);
    /* A tree over points or a line has no area to split by: one leaf. */
    if (cases[_i].kind == LINE || cases[_i].kind == POINT) {
        bvh b;
        char err[256];
        binned_options o = { SAH_DEFAULT, 16, 1, 0 };
        ck_assert_int_eq(build_binned(&b, &m, &o, err, sizeof err), 0);
        ck_assert_uint_eq(b.nodes_used, 1);
        bvh_free(&b);
    }
    mesh_free(&m);
}
END_TEST

/* n triangles in the plane z = 0 whose boxes are squares nested around the origin,
 * of sizes 1..n in shuffled order (n not a multiple of 7919): one box centre for all. */
static void make_nested_squares(mesh *m, uint32_t n)
{
    ck_assert_int_eq(mesh_alloc(m, n), 0);
    for (uint32_t i = 0; i < n; i++) {
        float s = 1.0f + (float)((i * 7919u) % n), up = i % 2 ? s : -s;
        m->tris[i].v0 = v3(-s, -up, 0.0f);
        m->tris[i].v1 = v3(s, -up, 0.0f);
        m->tris[i].v2 = v3(0.0f, up, 0.0f);
    }
    mesh_update_centroids(m);
}

START_TEST(test_threads_same_tree)
{
    /* Large enough for the pool to share tasks (the build uses threads from 8192
     * triangles on), with several thread counts; 4 and 256 bins too (256: the
     * occupied bins' masks of several words), and nested squares, whose one
     * centroid sends every node to the corner keys (binning.h). */
    static const char *const specs[] = { "random:60000:2", "terrain:40000:3", "torus:30000", "nested squares" };
    static const int ks_threaded[] = { 4, BINS_DEFAULT, BINS_MAX };
    for (size_t s = 0; s < sizeof specs / sizeof specs[0]; s++) {
        scene sc;
        char err[256];
        if (s < 3) ck_assert_msg(scene_load(specs[s], &sc, err, sizeof err) == 0, "%s", err);
        else make_nested_squares(&sc.mesh, 20000);
        for (int q = 0; q < 6; q++) {
            int k = ks_threaded[q / 2], adaptive = q % 2;
            bvh one;
            binned_options o = { SAH_DEFAULT, k, 1, adaptive };
            ck_assert_int_eq(build_binned(&one, &sc.mesh, &o, err, sizeof err), 0);
            for (int t = 2; t <= (k == BINS_DEFAULT ? 4 : 2); t++) {
                bvh many;
                o.threads = t;
                ck_assert_int_eq(build_binned(&many, &sc.mesh, &o, err, sizeof err), 0);
                ck_assert_uint_eq(many.nodes_used, one.nodes_used);
                ck_assert_msg(memcmp(many.nodes, one.nodes, one.nodes_used * sizeof *one.nodes) == 0,
                              "%s: K=%d, %d threads (adaptive %d), nodes differ", specs[s], k, t, adaptive);
                ck_assert_msg(memcmp(many.tri_idx, one.tri_idx, one.tri_count * sizeof *one.tri_idx) == 0,
                              "%s: K=%d, %d threads (adaptive %d), tri_idx differs", specs[s], k, t, adaptive);
                ck_assert_uint_eq(many.depth, one.depth);        /* from the threads' tasks */
                bvh_free(&many);
            }
            bvh_finish(&one, &sc.mesh);
            ck_assert_msg(bvh_validate(&one, &sc.mesh, err, sizeof err) == 0, "%s", err);
            bvh_free(&one);
        }
        scene_free(&sc);
    }
}
END_TEST

/* The adaptive bin count: K bins from 5(K-4) triangles up, 4 + n/5 below, and the
 * same K everywhere without it. */
START_TEST(test_node_bins)
{
    ck_assert_int_eq(node_bins(32, 0, 3), 32);
    ck_assert_int_eq(node_bins(32, 1, 0), 4);
    ck_assert_int_eq(node_bins(32, 1, 3), 4);
    ck_assert_int_eq(node_bins(32, 1, 20), 8);
    ck_assert_int_eq(node_bins(32, 1, 100), 24);
    ck_assert_int_eq(node_bins(32, 1, 139), 31);
    ck_assert_int_eq(node_bins(32, 1, 140), 32);
    ck_assert_int_eq(node_bins(32, 1, 4000000000u), 32);
    ck_assert_int_eq(node_bins(2, 1, 3), 2);           /* never more than K */
    ck_assert_int_eq(node_bins(BINS_MAX, 1, 1000), 204);
}
END_TEST

/* Walk the first `levels` levels of two trees side by side: the same boxes and
 * triangle counts. */
static int same_top(const bvh *a, const bvh *b, uint32_t na, uint32_t nb, int levels)
{
    const bvh_node *x = &a->nodes[na], *y = &b->nodes[nb];
    if (memcmp(x->bmin, y->bmin, sizeof x->bmin) || memcmp(x->bmax, y->bmax, sizeof x->bmax)) return 0;
    if (x->tri_count != y->tri_count) return 0;
    if (levels == 0 || x->tri_count) return 1;
    return same_top(a, b, x->left_first, y->left_first, levels - 1) &&
           same_top(a, b, x->left_first + 1, y->left_first + 1, levels - 1);
}

START_TEST(test_adaptive_changes_only_small_nodes)
{
    /* With adaptive bins the tree is another one, a little worse by the SAH, but
     * nodes of at least 5(K-4) triangles split as with K bins: on 20000 triangles the
     * first four levels (nodes of about 1250 and more) are the same. With K <= 4
     * node_bins is K at every size, and the trees are equal. */
    scene s;
    char err[256];
    ck_assert_int_eq(scene_load("random:20000:5", &s, err, sizeof err), 0);
    bvh fixed, adapt;
    binned_options o = { SAH_DEFAULT, BINS_DEFAULT, 1, 0 };
    ck_assert_int_eq(build_binned(&fixed, &s.mesh, &o, err, sizeof err), 0);
    o.adaptive = 1;
    ck_assert_int_eq(build_binned(&adapt, &s.mesh, &o, err, sizeof err), 0);
    ck_assert(!bvh_equal(&fixed, &adapt));
    ck_assert(same_top(&fixed, &adapt, 0, 0, 4));
    double sf = bvh_sah_cost(&fixed, SAH_DEFAULT), sa = bvh_sah_cost(&adapt, SAH_DEFAULT);
    ck_assert_msg(sa >= sf * 0.99 && sa <= sf * 1.03, "SAH fixed %g, adaptive %g", sf, sa);
    bvh_free(&fixed);
    bvh_free(&adapt);
    for (int k = 2; k <= 4; k += 2) {
        o.bins = k;
        o.adaptive = 0;
        ck_assert_int_eq(build_binned(&fixed, &s.mesh, &o, err, sizeof err), 0);
        o.adaptive = 1;
        ck_assert_int_eq(build_binned(&adapt, &s.mesh, &o, err, sizeof err), 0);
        ck_assert_msg(bvh_equal(&fixed, &adapt), "K=%d: adaptive changed the tree", k);
        bvh_free(&fixed);
        bvh_free(&adapt);
    }
    scene_free(&s);
}
END_TEST

START_TEST(test_deterministic_and_sah_terminated)
{
    scene s;
    bvh a, b;
    char err[256];
    ck_assert_int_eq(scene_load("random:5000:3", &s, err, sizeof err), 0);
    binned_options o = { SAH_DEFAULT, 8, 1, 0 };
    ck_assert_int_eq(build_binned(&a, &s.mesh, &o, err, sizeof err), 0);
    ck_assert_int_eq(build_binned(&b, &s.mesh, &o, err, sizeof err), 0);
    ck_assert_uint_eq(a.nodes_used, b.nodes_used);
    ck_assert(memcmp(a.nodes, b.nodes, a.nodes_used * sizeof *a.nodes) == 0);
    ck_assert(memcmp(a.tri_idx, b.tri_idx, a.tri_count * sizeof *a.tri_idx) == 0);
    /* Lesson 03's rule: every split made costs less than the leaf it replaced. */
    uint32_t *cnt = malloc(a.nodes_used * sizeof *cnt);
    for (uint32_t i = a.nodes_used; i-- > 0;) {
        const bvh_node *n = &a.nodes[i];
        cnt[i] = n->tri_count ? n->tri_count : cnt[n->left_first] + cnt[n->left_first + 1];
        if (n->tri_count) continue;
        const bvh_node *l = &a.nodes[n->left_first], *r = l + 1;
        double cost = sah_split_cost(SAH_DEFAULT, aabb_area(node_box(l)), cnt[n->left_first],
                                     aabb_area(node_box(r)), cnt[n->left_first + 1], aabb_area(node_box(n)));
        ck_assert_msg(cost < sah_leaf_cost(SAH_DEFAULT, cnt[i]) * (1 + 1e-6), "node %u", i);
    }
    free(cnt);
    bvh_free(&a);
    bvh_free(&b);
    scene_free(&s);
}
END_TEST

/* A sphere scaled down into the subnormals (1e-40), or to just above them, must
 * get as good a tree as the full sweep gets for the same triangles: the bins'
 * scale must not overflow there (binning.h). With the scale clamped to FLT_MAX,
 * every centroid of the 1e-40 sphere fell into bin 0 and the root stayed one leaf
 * (SAH +6314% over the sweep; +21% at 2e-38). */
START_TEST(test_tiny_scales_bin_as_well_as_the_sweep)
{
    static const float scales[] = { 1e-40f, 2e-38f, 1e-30f, 1.0f };
    for (size_t q = 0; q < sizeof scales / sizeof *scales; q++) {
        scene s;
        char err[256];
        ck_assert_int_eq(scene_load("sphere:1600", &s, err, sizeof err), 0);
        mesh *m = &s.mesh;
        for (uint32_t i = 0; i < m->count; i++) {
            m->tris[i].v0 = v3_scale(m->tris[i].v0, scales[q]);
            m->tris[i].v1 = v3_scale(m->tris[i].v1, scales[q]);
            m->tris[i].v2 = v3_scale(m->tris[i].v2, scales[q]);
        }
        mesh_update_centroids(m);
        double sa, sb;
        binned_and_sweep_sah(m, BINS_DEFAULT, 1, &sa, &sb);
        /* +0.045% at every scale here (the README); 0.5% leaves room for a change
         * of rounding, and none for a bin scale that fails at some scale. */
        ck_assert_msg(sa <= 1.005 * sb, "scale %g: binned SAH %.6g, sweep %.6g", (double)scales[q], sa, sb);
        check_tree(m, "tiny sphere", BINS_DEFAULT, 1, 1);
        scene_free(&s);
    }
}
END_TEST

/* Triangles with one box centre and boxes of every size (squares nested around the
 * origin, each holding one triangle) have no centroid extent on any axis, so no
 * centroid plane; the lower corners tell them apart (binning.h). Before that
 * fallback the root stayed one leaf of all 2000 triangles: SAH 2000, where the
 * sweep, which can split between equal centroids only in index order, gets 1907,
 * and the corners 706. */
START_TEST(test_common_centroid_split_by_corners)
{
    mesh m;
    uint32_t n = 2000;
    make_nested_squares(&m, n);
    double sa, sb;
    binned_and_sweep_sah(&m, BINS_DEFAULT, 1, &sa, &sb);
    /* One leaf would cost its n triangles (C_isect = 1). */
    ck_assert_msg(sa < 0.5 * n && sa <= sb, "binned SAH %.6g (one leaf: %u), sweep %.6g", sa, n, sb);
    for (int q = 0; q < NKS; q += 5) check_tree(&m, "common centroid", ks[q], 1, 0);
    check_tree(&m, "common centroid", BINS_DEFAULT, 1, 1);
    mesh_free(&m);
}
END_TEST

/* The depth the builder records (from its tasks) is the tree's: bvh_finish no
 * longer walks the tree for it, and traversal sizes its stack from it. Checked
 * against a walk of the finished tree, on ordinary scenes and a chain of nested
 * triangles (the bins peel off a few per level: 36 levels for 100). */
START_TEST(test_recorded_depth_is_the_trees)
{
    static const char *const specs[] = { "random:3000:5", "sphere:2000", "identical:50", "single", "empty" };
    char err[256];
    for (size_t s = 0; s <= sizeof specs / sizeof specs[0]; s++) {
        scene sc;
        mesh *m = &sc.mesh;
        if (s < sizeof specs / sizeof specs[0]) {
            ck_assert_msg(scene_load(specs[s], &sc, err, sizeof err) == 0, "%s", err);
        } else {
            /* Triangle i spans [0, 2^-i] on every axis: each split peels off one. */
            ck_assert_int_eq(mesh_alloc(m, 100), 0);
            for (uint32_t i = 0; i < 100; i++) {
                float e = ldexpf(1.0f, -(int)i);
                m->tris[i] = (tri){ v3(0, 0, 0), v3(e, 0, e), v3(0, e, e) };
            }
            mesh_update_centroids(m);
        }
        for (int threads = 1; threads <= 2; threads++) {
            bvh b;
            binned_options o = { SAH_DEFAULT, BINS_DEFAULT, threads, 1 };
            ck_assert_int_eq(build_binned(&b, m, &o, err, sizeof err), 0);
            uint32_t recorded = b.depth;
            b.depth = 0;                                 /* now bvh_finish walks the tree */
            bvh_finish(&b, m);
            ck_assert_msg(recorded == b.depth, "scene %zu: recorded %u, walked %u", s, recorded, b.depth);
            if (s == sizeof specs / sizeof specs[0]) ck_assert_uint_ge(b.depth, 30);   /* a deep one */
            b.depth = recorded + 1;
            if (m->count > 0) ck_assert_int_ne(bvh_validate(&b, m, err, sizeof err), 0);   /* validate checks it */
            b.depth = recorded;
            ck_assert_msg(bvh_validate(&b, m, err, sizeof err) == 0, "%s", err);
            bvh_free(&b);
        }
        if (s < sizeof specs / sizeof specs[0]) scene_free(&sc);
        else mesh_free(m);
    }
}
END_TEST

/* binned_split_task decides a node of two triangles without bins: the one split
 * there is, or a leaf. Over two-triangle meshes that touch, overlap, lie apart,
 * coincide or share a centroid, the build must decide as binned_best_split and
 * lesson 03's rule do, with the children binned_best_split gives. */
START_TEST(test_two_triangle_nodes_decided_as_the_bins_would)
{
    static bin_set bins;
    bin_set_clear(&bins);
    rng g = rng_seed(2024);
    int splits = 0, leaves = 0;
    for (int i = 0; i < 2000; i++) {
        mesh m;
        ck_assert_int_eq(mesh_alloc(&m, 2), 0);
        float gap = i % 4 == 0 ? 0.0f : rng_range(&g, -1.0f, 3.0f);   /* apart when > 0 */
        for (int t = 0; t < 2; t++) {
            vec3 *v = &m.tris[t].v0;
            for (int c = 0; c < 3; c++)
                v[c] = v3(rng_range(&g, 0, 1) + (float)t * gap, rng_range(&g, 0, 1), rng_range(&g, 0, 1));
        }
        if (i % 50 == 1) m.tris[1] = m.tris[0];                         /* the same triangle twice */
        if (i % 50 == 2) { m.tris[1] = m.tris[0]; m.tris[1].v1 = m.tris[0].v2; m.tris[1].v2 = m.tris[0].v1; }
        mesh_update_centroids(&m);
        uint32_t idx[2];
        prim_ref refs[2];
        box4 bounds, cb;
        refs_make(&m, refs, idx, 0, 2, &bounds, &cb);
        binned_split want = binned_best_split(refs, 2, half_area(&bounds), &cb, 4, SAH_DEFAULT, &bins);
        int split = half_area(&bounds) > 0.0 && sah_split_worth_it(SAH_DEFAULT, &want.s, 2);
        binned_options o = { SAH_DEFAULT, 32, 1, 1 };
        bvh b;
        char err[256];
        ck_assert_int_eq(build_binned(&b, &m, &o, err, sizeof err), 0);
        ck_assert_msg((b.nodes[0].tri_count == 0) == split, "mesh %d: split %d, the bins say %d", i,
                      b.nodes[0].tri_count == 0, split);
        if (split) {
            const bvh_node *l = &b.nodes[b.nodes[0].left_first];
            ck_assert(memcmp(l[0].bmin, want.left.lo, 12) == 0 && memcmp(l[0].bmax, want.left.hi, 12) == 0);
            ck_assert(memcmp(l[1].bmin, want.right.lo, 12) == 0 && memcmp(l[1].bmax, want.right.hi, 12) == 0);
        }
        splits += split;
        leaves += !split;
        bvh_free(&b);
        mesh_free(&m);
    }
    /* Both answers must have come up often enough to mean something. */
    ck_assert_msg(splits > 200 && leaves > 200, "splits %d, leaves %d", splits, leaves);
}
END_TEST

START_TEST(test_refuses_bad_input)
{
    mesh m;
    bvh b;
    char err[256];
    binned_options o = { SAH_DEFAULT, 16, 1, 0 };
    ck_assert_int_eq(gen_random(&m, 10, 1), 0);
    m.tris[4].v2.z = NAN;
    err[0] = '\0';
    ck_assert_int_eq(build_binned(&b, &m, &o, err, sizeof err), -1);
    ck_assert_ptr_nonnull(strstr(err, "triangle 4"));
    m.tris[4].v2.z = 0.5f;
    o.bins = 1;
    err[0] = '\0';
    ck_assert_int_eq(build_binned(&b, &m, &o, err, sizeof err), -1);
    ck_assert_ptr_nonnull(strstr(err, "bins"));
    o.bins = BINS_MAX + 1;
    err[0] = '\0';
    ck_assert_int_eq(build_binned(&b, &m, &o, err, sizeof err), -1);
    ck_assert_ptr_nonnull(strstr(err, "bins"));
    mesh_free(&m);
}
END_TEST

/* --- The lesson's pick of K (pick.h) ------------------------------------------- */

/* Tallies of K = 8, 16, 32, 64 over three scenes, with the shape of the curve that
 * `build/04_binning --all` measured (the dragon worst up to K = 32). K = 16's mean
 * is within the bar and its worst is not: the pick is K = 32. */
START_TEST(test_pick_fewest_bins_within_bar_on_every_scene)
{
    static const char *const scene[3] = { "bunny", "dragon", "torus" };
    static const double excess[4][3] = {
        { 1.90, 3.59, 1.20 }, { 0.40, 1.59, 0.50 }, { 0.20, 0.80, 0.30 }, { 0.10, 0.35, 0.47 } };
    k_tally t[5];
    memset(t, 0, sizeof t);            /* t[4] stays empty */
    for (int q = 0; q < 4; q++)
        for (int i = 0; i < 3; i++) k_tally_add(&t[q], scene[i], excess[q][i], 1.0 + 0.1 * q);
    ck_assert_double_le(k_tally_mean_excess(&t[1]), 1.0);
    ck_assert_double_eq_tol(t[1].worst, 1.59, 1e-12);
    ck_assert_str_eq(t[1].worst_scene, "dragon");
    ck_assert_str_eq(t[3].worst_scene, "torus");
    ck_assert_double_eq_tol(k_tally_mean_excess(&t[2]), (0.20 + 0.80 + 0.30) / 3.0, 1e-12);
    ck_assert_double_eq_tol(k_tally_mean_time(&t[2]), 1.2, 1e-12);
    ck_assert_int_eq(t[2].n, 3);
    ck_assert_int_eq(k_pick(t, 5, 1.0), 2);
    ck_assert_int_eq(k_pick(t, 5, 1.59), 1);       /* the bar itself is within */
    ck_assert_int_eq(k_pick(t, 5, 0.2), -1);
    /* A K without scenes is passed over, even ahead of the rest; its means are 0. */
    ck_assert_int_eq(k_pick(t + 4, 1, 100.0), -1);
    ck_assert_double_eq(k_tally_mean_excess(&t[4]), 0.0);
    k_tally u[2];
    memset(u, 0, sizeof u);
    k_tally_add(&u[1], "sphere", 0.1, 1.0);
    ck_assert_int_eq(k_pick(u, 2, 1.0), 1);
}
END_TEST

/* The first scene sets the worst excess even when it is negative (a binned tree can
 * beat the greedy sweep); a tie keeps the first scene; a long name is cut, not
 * overrun. */
START_TEST(test_pick_tally_worst)
{
    k_tally t;
    memset(&t, 0, sizeof t);
    k_tally_add(&t, "first", -0.5, 1.0);
    ck_assert_double_eq(t.worst, -0.5);
    k_tally_add(&t, "second", -0.7, 1.0);
    k_tally_add(&t, "third", -0.5, 1.0);
    ck_assert_double_eq(t.worst, -0.5);
    ck_assert_str_eq(t.worst_scene, "first");
    char name[200];
    memset(name, 'x', sizeof name - 1);
    name[sizeof name - 1] = '\0';
    k_tally_add(&t, name, 2.0, 1.0);
    ck_assert_uint_eq(strlen(t.worst_scene), sizeof t.worst_scene - 1);
    ck_assert_int_eq(t.n, 4);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("04_binning");
    TCase *tc = tcase_create("binning");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_bin_index_in_range);
    tcase_add_test(tc, test_partition_side_is_bin_index_side);
    tcase_add_test(tc, test_naive_reciprocal_goes_out_of_range);
    tcase_add_test(tc, test_split_is_best_binned_plane_and_partition_matches);
    tcase_add_test(tc, test_enough_bins_equal_the_sweep);
    tcase_add_loop_test(tc, test_builtin_scenes, 0, NBUILTIN);
    tcase_add_loop_test(tc, test_made_scenes, 0, 8);
    tcase_add_test(tc, test_threads_same_tree);
    tcase_add_test(tc, test_node_bins);
    tcase_add_test(tc, test_adaptive_changes_only_small_nodes);
    tcase_add_test(tc, test_deterministic_and_sah_terminated);
    tcase_add_test(tc, test_two_triangle_nodes_decided_as_the_bins_would);
    tcase_add_test(tc, test_tiny_scales_bin_as_well_as_the_sweep);
    tcase_add_test(tc, test_common_centroid_split_by_corners);
    tcase_add_test(tc, test_recorded_depth_is_the_trees);
    tcase_add_test(tc, test_refuses_bad_input);
    tcase_add_test(tc, test_pick_fewest_bins_within_bar_on_every_scene);
    tcase_add_test(tc, test_pick_tally_worst);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
