/* test_common_bvh.c - the node, the building blocks, validate, metrics and traversal,
 * on trees built by hand so that no lesson's builder is involved. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>
#include "common/brute.h"
#include "common/bvh.h"
#include "common/rng.h"
#include "common/scene.h"
#include "test_common.h"

/* Four unit triangles in a row along x, at x = 0, 2, 4, 6. */
static void row_mesh(mesh *m, int n)
{
    ck_assert_int_eq(mesh_alloc(m, (uint32_t)n), 0);
    for (int i = 0; i < n; i++) {
        float x = 2.0f * i;
        tri t = { v3(x, 0, 0), v3(x + 1, 0, 0), v3(x, 1, 0) };
        m->tris[i] = t;
    }
    mesh_update_centroids(m);
}

/* Root over {0,1} and {2,3}: three nodes. */
static void hand_tree(bvh *b, const mesh *m)
{
    char err[256];
    ck_assert_int_eq(bvh_init(b, m, err, sizeof err), 0);
    bvh_split_node(b, m, 0, 2);
    bvh_finish(b, m);
}

START_TEST(test_node_is_32_bytes)
{
    ck_assert_uint_eq(sizeof(bvh_node), 32);
}
END_TEST

START_TEST(test_hand_tree_valid_and_metrics)
{
    mesh m; bvh b; char err[256];
    row_mesh(&m, 4);
    hand_tree(&b, &m);
    ck_assert_msg(bvh_validate(&b, &m, err, sizeof err) == 0, "%s", err);
    ck_assert_uint_eq(b.nodes_used, 3);
    ck_assert_uint_eq(b.depth, 1);
    bvh_metrics mt = bvh_compute_metrics(&b, SAH_DEFAULT);
    ck_assert_uint_eq(mt.leaves, 2);
    ck_assert_uint_eq(mt.max_leaf, 2);
    ck_assert_uint_eq(mt.leaf_hist[2], 2);
    /* Flat boxes in z = 0: root 7 x 1, children 3 x 1: areas 14 and 6. */
    double expect = (1.0 * 14 + 1.0 * (2 * 6 + 2 * 6)) / 14.0;
    ck_assert_double_eq_tol(mt.sah, expect, 1e-12);
    sah_params p = { 0.5f, 2.0f };
    ck_assert_double_eq_tol(bvh_sah_cost(&b, p), (0.5 * 14 + 2.0 * 24) / 14.0, 1e-12);
    bvh_free(&b); mesh_free(&m);
}
END_TEST

START_TEST(test_validate_catches_corruption)
{
    mesh m; bvh b; char err[256];
    row_mesh(&m, 4);
    hand_tree(&b, &m);
    /* A leaf box that no longer holds its triangles. */
    b.nodes[2].bmax[0] -= 0.5f;
    ck_assert_int_eq(bvh_validate(&b, &m, err, sizeof err), -1);
    ck_assert_ptr_nonnull(strstr(err, "contain"));
    bvh_fit_leaf(&b, &m, 2);
    ck_assert_int_eq(bvh_validate(&b, &m, err, sizeof err), 0);
    /* A triangle referenced twice (and so another referenced never). */
    b.tri_idx[1] = b.tri_idx[0];
    ck_assert_int_eq(bvh_validate(&b, &m, err, sizeof err), -1);
    ck_assert_ptr_nonnull(strstr(err, "twice"));
    b.tri_idx[1] = 1;
    /* A child index that does not follow its parent. */
    b.nodes[0].left_first = 0;
    ck_assert_int_eq(bvh_validate(&b, &m, err, sizeof err), -1);
    b.nodes[0].left_first = 1;
    /* A leaf range past the end of the index array. */
    b.nodes[2].tri_count = 3;
    ck_assert_int_eq(bvh_validate(&b, &m, err, sizeof err), -1);
    b.nodes[2].tri_count = 2;
    /* A mesh changed after bvh_finish (here two vertices swapped, so the boxes still
     * hold): the leaf-order copy is stale. */
    ck_assert_int_eq(bvh_validate(&b, &m, err, sizeof err), 0);
    vec3 v = m.tris[3].v0; m.tris[3].v0 = m.tris[3].v1; m.tris[3].v1 = v;
    ck_assert_int_eq(bvh_validate(&b, &m, err, sizeof err), -1);
    ck_assert_ptr_nonnull(strstr(err, "bvh_finish"));
    bvh_free(&b); mesh_free(&m);
}
END_TEST

/* bvh_equal sees a change in a node and in the index array. */
START_TEST(test_bvh_equal)
{
    mesh m; bvh a, b;
    row_mesh(&m, 4);
    hand_tree(&a, &m);
    hand_tree(&b, &m);
    ck_assert(bvh_equal(&a, &b));
    b.nodes[2].bmax[1] += 1.0f;
    ck_assert(!bvh_equal(&a, &b));
    b.nodes[2].bmax[1] -= 1.0f;
    ck_assert(bvh_equal(&a, &b));
    uint32_t t = b.tri_idx[0]; b.tri_idx[0] = b.tri_idx[1]; b.tri_idx[1] = t;
    ck_assert(!bvh_equal(&a, &b));
    bvh_free(&a); bvh_free(&b); mesh_free(&m);
}
END_TEST

/* Traversal's two-box slab test answers what ray_box_entry_pad answers, bit for bit,
 * on random rays and boxes and on the stiff ones: +-0 direction components, origins
 * on a box's planes, flat and point boxes, tmax finite or not, large coordinates. */
static float pick(rng *g, const float *choices, int n) { return choices[rng_u32(g) % (uint32_t)n]; }
START_TEST(test_pair_entry_equals_slab)
{
    rng g = rng_seed(23);
    /* Subnormal directions take the slab scale (ray.h); with 1e30 coordinates their
     * scaled differences overflow to inf. Origins beyond 2^100 take the halving, and
     * +-2^127 and FLT_MAX make b - o overflow without it. */
    const float coords[] = { -1.0f, 0.0f, -0.0f, 0.5f, 1.0f, 2.0f, 1e-30f, 1e30f, -1e7f, 0x1p-140f,
                             0x1p127f, -0x1p127f, FLT_MAX, -0x1.8p126f };
    const int ncoords = (int)(sizeof coords / sizeof coords[0]);
    const float dirs[] = { 0.0f, -0.0f, 1.0f, -1.0f, 1e-30f, -3.5f, 1e20f, 0x1p-140f, -0x1p-149f, 0x1p-128f };
    const float tmaxes[] = { INFINITY, 1.0f, 0.5f, 0.0f, 1e-20f };
    bvh_node pair[2];
    for (int k = 0; k < 200000; k++) {
        int stiff = k % 2;
        for (int c = 0; c < 2; c++)
            for (int a = 0; a < 3; a++) {
                float x = stiff ? pick(&g, coords, ncoords) : rng_range(&g, -2, 2);
                float y = stiff ? pick(&g, coords, ncoords) : rng_range(&g, -2, 2);
                if (rng_u32(&g) % 4 == 0) y = x;                    /* flat */
                pair[c].bmin[a] = x < y ? x : y;
                pair[c].bmax[a] = x < y ? y : x;
            }
        pair[0].left_first = rng_u32(&g); pair[0].tri_count = rng_u32(&g);
        pair[1].left_first = 0x7fc00001u; pair[1].tri_count = 1;       /* NaN bits, a subnormal */
        float oz = stiff ? pair[1].bmax[2] : rng_range(&g, -3, 3);
        float oy = stiff ? pick(&g, coords, ncoords) : rng_range(&g, -3, 3);
        float ox = stiff ? pair[0].bmin[0] : rng_range(&g, -3, 3);
        float dz = stiff ? pick(&g, dirs, 10) : rng_range(&g, -1, 1);
        float dy = stiff ? pick(&g, dirs, 10) : rng_range(&g, -1, 1);
        float dx = stiff ? pick(&g, dirs, 10) : rng_range(&g, -1, 1);
        vec3 o = v3(ox, oy, oz), d = v3(dx, dy, dz);
        if (d.x == 0.0f && d.y == 0.0f && d.z == 0.0f) d.y = 1.0f;
        ray r = ray_make(o, d);
        float tmax = stiff ? pick(&g, tmaxes, 5) : rng_range(&g, 0, 4);
        const float pads[] = { 0.0f, 0x1p-20f, 1e-7f, 2.0f, 0x1p-20f * FLT_MAX };
        float pad = pads[rng_u32(&g) % 5], got[2];
        bvh_pair_entry(&r, pair, tmax, pad, got);
        for (int c = 0; c < 2; c++) {
            float want = ray_box_entry_pad(&r, pair[c].bmin, pair[c].bmax, slab_limit(tmax), pad);
            ck_assert_msg(memcmp(&got[c], &want, sizeof want) == 0, "case %d box %d: %a, slab test %a", k, c,
                          (double)got[c], (double)want);
        }
    }
}
END_TEST

/* bvh_finish lays the triangles out in leaf order, and sibling pairs share a cache
 * line; traversal answers the same with the copy as through tri_idx. */
START_TEST(test_finish_leaf_order_and_pairs)
{
    scene s; bvh b; char err[256];
    ck_assert_msg(scene_load("random:3000:5", &s, err, sizeof err) == 0, "%s", err);
    const mesh *m = &s.mesh;
    ck_assert_int_eq(bvh_init(&b, m, err, sizeof err), 0);
    split_halves(&b, m, 4);
    bvh_finish(&b, m);
    ck_assert_ptr_nonnull(b.tris);
    for (uint32_t i = 0; i < b.tri_count; i++)
        ck_assert(memcmp(&b.tris[i], &m->tris[b.tri_idx[i]], sizeof(tri)) == 0);
    for (uint32_t i = 1; i < b.nodes_used; i += 2)
        ck_assert_uint_eq(((uintptr_t)&b.nodes[i]) % 64, 0);
    tri *copy = b.tris;
    rng g = rng_seed(17);
    aabb box = mesh_bounds(m);
    for (int k = 0; k < 2000; k++) {
        float oz = rng_range(&g, box.min.z, box.max.z), oy = rng_range(&g, box.min.y, box.max.y);
        float ox = rng_range(&g, box.min.x, box.max.x);
        float dz = rng_range(&g, -1, 1), dy = rng_range(&g, -1, 1), dx = rng_range(&g, -1, 1);
        vec3 o = v3(ox, oy, oz), d = v3(dx, dy, dz);
        ray r = ray_make(o, d);
        hit with = hit_none(INFINITY), without = hit_none(INFINITY);
        bvh_intersect(&b, m, &r, TRI_WATERTIGHT, &with, NULL);
        b.tris = NULL;
        bvh_intersect(&b, m, &r, TRI_WATERTIGHT, &without, NULL);
        b.tris = copy;
        ck_assert_uint_eq(with.prim, without.prim);
        ck_assert(with.t == without.t);
    }
    bvh_free(&b);
    scene_free(&s);
}
END_TEST

START_TEST(test_init_refuses_nan)
{
    mesh m; bvh b; char err[256];
    row_mesh(&m, 4);
    m.tris[2].v1.y = NAN;
    ck_assert_int_eq(bvh_init(&b, &m, err, sizeof err), -1);
    ck_assert_ptr_nonnull(strstr(err, "triangle 2"));
    m.tris[2].v1.y = INFINITY;
    ck_assert_int_eq(bvh_init(&b, &m, err, sizeof err), -1);
    mesh_free(&m);
}
END_TEST

START_TEST(test_empty_mesh_tree)
{
    mesh m; bvh b; char err[256];
    ck_assert_int_eq(mesh_alloc(&m, 0), 0);
    ck_assert_int_eq(bvh_init(&b, &m, err, sizeof err), 0);
    bvh_finish(&b, &m);
    ck_assert_int_eq(bvh_validate(&b, &m, err, sizeof err), 0);
    ray r = ray_make(v3(0, 0, -1), v3(0, 0, 1));
    hit h = hit_none(INFINITY);
    bvh_intersect(&b, &m, &r, TRI_WATERTIGHT, &h, NULL);
    ck_assert_uint_eq(h.prim, NO_HIT);
    ck_assert_int_eq(bvh_occluded(&b, &m, &r, TRI_MOLLER, INFINITY, NULL), 0);
    ck_assert(bvh_sah_cost(&b, SAH_DEFAULT) == 0.0);
    /* Origins of NaN, on both the plain and the scaled traversal (2^100 and more):
     * nothing is read past the one node (the sanitized build checks). */
    const vec3 origins[] = { v3(NAN, 0, 0), v3(0x1p110f, NAN, 0), v3(0, 0, 0) };
    for (int k = 0; k < 3; k++) {
        ray q = ray_make(origins[k], v3(0, 0, 1));
        hit g = hit_none(INFINITY);
        trav_stats st = { 0, 0 };
        bvh_intersect(&b, &m, &q, TRI_MOLLER, &g, &st);
        ck_assert_uint_eq(g.prim, NO_HIT);
        ck_assert_uint_eq(st.tris_tested, 0);
    }
    bvh_free(&b); mesh_free(&m);
}
END_TEST

/* Every box traversal tests is grown by box_pad, beyond finish_hit's margin, which
 * grows with the origin's magnitude. Rays from origins near 2^100 at 300 coplanar
 * triangles (each its own leaf, a hand-made tree of halves by index), against
 * brute force with both triangle tests (ray_unlike_brute: the same triangle and t,
 * and the same any-hit answer, on every ray).
 * Without the pad, hits that finish_hit accepts a little outside their triangle's
 * box were culled with the box (a review's differential test: 9,600 of its rays of
 * this kind, 10,727 of all). */
START_TEST(test_far_origins_match_brute)
{
    mesh m;
    ck_assert_int_eq(gen_coplanar(&m, 300, 3), 0);
    bvh b;
    char err[256];
    ck_assert_int_eq(bvh_init(&b, &m, err, sizeof err), 0);
    split_halves(&b, &m, 1);
    bvh_finish(&b, &m);
    ck_assert_msg(bvh_validate(&b, &m, err, sizeof err) == 0, "%s", err);
    aabb box = mesh_bounds(&m);
    rng g = rng_seed(43);
    int differ = 0, hits = 0;
    for (int k = 0; k < 4000; k++) {
        float x = (rng_u32(&g) % 2 ? 1.0f : -1.0f) * rng_range(&g, 0x1p100f, 0x1p101f);
        vec3 o = v3(x, rng_range(&g, -1, 1), rng_range(&g, -1, 1));
        vec3 target = v3(rng_range(&g, box.min.x, box.max.x), rng_range(&g, box.min.y, box.max.y), 0.0f);
        ray r = ray_make(o, v3_sub(target, o));
        hit hb = hit_none(INFINITY);       /* (from this far only Moller-Trumbore hits) */
        brute_intersect(&m, &r, TRI_MOLLER, &hb);
        hits += hb.prim != NO_HIT;
        differ += (int)(ray_unlike_brute(&b, &m, TRI_WATERTIGHT, r) + ray_unlike_brute(&b, &m, TRI_MOLLER, r));
    }
    ck_assert_msg(hits > 500, "only %d hits", hits);
    ck_assert_msg(differ == 0, "%d answers unlike brute force", differ);
    bvh_free(&b); mesh_free(&m);
}
END_TEST

/* A scene below 2^-126, where the relative pad underflows to 0: a ray that crosses
 * the triangle's box on one face has subnormal entry and exit distances that round
 * apart, and was culled (from a review); BOX_PAD_MIN keeps it. */
START_TEST(test_subnormal_scene_box_not_culled)
{
    const float s = 0x1p-140f;
    mesh m;
    ck_assert_int_eq(mesh_alloc(&m, 1), 0);
    m.tris[0] = (tri){ v3(3 * s, 1 * s, 0), v3(4 * s, 2 * s, 0), v3(3 * s, 2 * s, 0) };
    mesh_update_centroids(&m);
    bvh b;
    char err[256];
    ck_assert_int_eq(bvh_init(&b, &m, err, sizeof err), 0);
    bvh_finish(&b, &m);
    ray r = ray_make(v3(0x1.08p-138f, 0x1.548p-140f, 0x1.508p-140f), v3(-0x1.6989dp-11f, 0x1.a5cb72p-13f, -0x1.a66c22p-11f));
    for (int t = 0; t < 2; t++) {
        tri_test test = t ? TRI_MOLLER : TRI_WATERTIGHT;
        hit hb = hit_none(INFINITY);
        brute_intersect(&m, &r, test, &hb);
        ck_assert_uint_eq(hb.prim, 0);
        ck_assert_msg(ray_unlike_brute(&b, &m, test, r) == 0, "%s: the BVH answers otherwise", tri_test_name(test));
    }
    bvh_free(&b); mesh_free(&m);
}
END_TEST

/* A root that is a leaf keeps its box test (interior roots do without: their
 * children's boxes cull): a ray that misses the box tries none of its triangles,
 * however many. 5000 identical triangles, all one leaf, as binning or the SAH
 * leave them. */
START_TEST(test_root_leaf_box_culls)
{
    mesh m; bvh b; char err[256];
    ck_assert_int_eq(gen_identical(&m, 5000, 1), 0);
    ck_assert_int_eq(bvh_init(&b, &m, err, sizeof err), 0);
    bvh_finish(&b, &m);
    aabb box = node_box(&b.nodes[0]);
    vec3 beside = v3(box.max.x + 1.0f, box.max.y + 1.0f, box.min.z - 1.0f);
    ray miss = ray_make(beside, v3(0, 0, 1));
    hit h = hit_none(INFINITY);
    trav_stats st = { 0, 0 };
    bvh_intersect(&b, &m, &miss, TRI_WATERTIGHT, &h, &st);
    ck_assert_uint_eq(h.prim, NO_HIT);
    ck_assert_uint_eq(st.tris_tested, 0);
    ck_assert_int_eq(bvh_occluded(&b, &m, &miss, TRI_MOLLER, INFINITY, &st), 0);
    ck_assert_uint_eq(st.tris_tested, 0);
    /* Through the triangle's middle along its normal: every copy is tried, and the
     * lowest index wins the tie. */
    const tri *t = &m.tris[0];
    vec3 mid = v3_scale(v3_add(v3_add(t->v0, t->v1), t->v2), 1.0f / 3.0f);
    vec3 nrm = v3_cross(v3_sub(t->v1, t->v0), v3_sub(t->v2, t->v0));
    ray through = ray_make(v3_sub(mid, nrm), nrm);
    bvh_intersect(&b, &m, &through, TRI_WATERTIGHT, &h, &st);
    ck_assert_uint_eq(st.tris_tested, 5000);
    ck_assert_uint_eq(h.prim, 0);
    bvh_free(&b); mesh_free(&m);
}
END_TEST

START_TEST(test_traversal_counts_and_order)
{
    mesh m; bvh b;
    row_mesh(&m, 4);
    hand_tree(&b, &m);
    /* Along +x through all four triangles' plane? No: they lie in z = 0; shoot down -z
     * at triangle 3 and count the work. */
    ray r = ray_make(v3(6.25f, 0.25f, 1), v3(0, 0, -1));
    hit h = hit_none(INFINITY);
    trav_stats st = { 0, 0 };
    bvh_intersect(&b, &m, &r, TRI_WATERTIGHT, &h, &st);
    ck_assert_uint_eq(h.prim, 3);
    ck_assert_float_eq(h.t, 1.0f);
    ck_assert_uint_eq(st.nodes_visited, 3);       /* the root, and both children tested */
    ck_assert_uint_eq(st.tris_tested, 2);         /* only the right leaf is entered */
    /* tmax shorter than the hit: nothing. */
    ck_assert_int_eq(bvh_occluded(&b, &m, &r, TRI_WATERTIGHT, 0.5f, NULL), 0);
    ck_assert_int_eq(bvh_occluded(&b, &m, &r, TRI_WATERTIGHT, 1.0f, NULL), 1);
    bvh_free(&b); mesh_free(&m);
}
END_TEST

START_TEST(test_deep_chain_traversal)
{
    /* A hand-made chain 3000 levels deep: each split peels one triangle off. The
     * traversal stack must grow past its local buffer without overflowing. */
    mesh m; bvh b; char err[256];
    const uint32_t n = 3000;
    ck_assert_int_eq(mesh_alloc(&m, n), 0);
    for (uint32_t i = 0; i < n; i++) {
        float s = ldexpf(1.0f, -(int)(i % 100));     /* sizes 2^0 .. 2^-99 */
        tri t = { v3(0, 0, (float)i), v3(s, 0, (float)i), v3(0, s, (float)i) };
        m.tris[i] = t;
    }
    mesh_update_centroids(&m);
    ck_assert_int_eq(bvh_init(&b, &m, err, sizeof err), 0);
    uint32_t node = 0;
    for (uint32_t i = 0; i + 1 < n; i++) node = bvh_split_node(&b, &m, node, b.nodes[node].tri_count - 1);
    bvh_finish(&b, &m);
    ck_assert_uint_eq(b.depth, n - 1);
    ck_assert_msg(bvh_validate(&b, &m, err, sizeof err) == 0, "%s", err);
    ck_assert_uint_eq(bvh_differ_from_brute(&b, &m, TRI_WATERTIGHT, 200, 7), 0);
    bvh_free(&b); mesh_free(&m);
}
END_TEST

/* A tree 200 levels deep in which both children of every node on the long path are
 * interior, over 301 identical triangles (every box the same): each two-level step
 * of traversal pushes three grandchildren, so a ray through the triangle holds 300
 * entries at the bottom, more than depth + 1 = 201 (the chain above never needs more
 * than depth). Per two levels, node P (k triangles) splits into A (k - 2) and B (2);
 * A into P' (k - 3) and a leaf, B into two leaves. Run under SANITIZE, a stack sized
 * too small is reported. */
/* A bvh that a refused build left zeroed (nodes NULL, no triangles) is traced as the
 * empty tree: no hit, the root counted as visited, and no read of a node (a review
 * found box_pad reading nodes[0] first: a NULL dereference). */
START_TEST(test_zeroed_bvh_traces_as_empty)
{
    bvh b;
    mesh m;
    memset(&b, 0, sizeof b);
    memset(&m, 0, sizeof m);
    ray r = ray_make(v3(0.0f, 0.0f, -1.0f), v3(0.0f, 0.0f, 1.0f));
    hit h = hit_none(INFINITY);
    trav_stats st = { 0, 0 };
    bvh_intersect(&b, &m, &r, TRI_WATERTIGHT, &h, &st);
    ck_assert_uint_eq(h.prim, NO_HIT);
    ck_assert_uint_eq(st.nodes_visited, 1);
    ck_assert_int_eq(bvh_occluded(&b, &m, &r, TRI_WATERTIGHT, INFINITY, NULL), 0);
}
END_TEST

START_TEST(test_deep_two_level_stack)
{
    mesh m; bvh b; char err[256];
    const uint32_t steps = 100, n = 3 * steps + 1;
    ck_assert_int_eq(gen_identical(&m, n, 1), 0);
    ck_assert_int_eq(bvh_init(&b, &m, err, sizeof err), 0);
    uint32_t p = 0;
    for (uint32_t s = 0; s < steps; s++) {
        uint32_t k = b.nodes[p].tri_count;
        uint32_t a = bvh_split_node(&b, &m, p, k - 2);
        bvh_split_node(&b, &m, a + 1, 1);
        p = bvh_split_node(&b, &m, a, k - 3);
    }
    bvh_finish(&b, &m);
    ck_assert_uint_eq(b.depth, 2 * steps);
    ck_assert_uint_eq(b.nodes[p].tri_count, 1);
    ck_assert_msg(bvh_validate(&b, &m, err, sizeof err) == 0, "%s", err);
    /* Rays through the triangle, from both sides, straight and oblique: every box
     * is entered, every leaf tested; the closest hit is the lowest index. */
    rng g = rng_seed(21);
    for (int i = 0; i < 400; i++) {
        const tri *t = &m.tris[0];
        float x = 0.9f * rng_float(&g), y = (0.9f - x) * rng_float(&g);
        vec3 at = v3_add(t->v0, v3_add(v3_scale(v3_sub(t->v1, t->v0), x), v3_scale(v3_sub(t->v2, t->v0), y)));
        vec3 from = v3(rng_range(&g, -2, 2), rng_range(&g, -2, 2), i % 2 ? 1.0f : -1.0f);
        if (i % 4 < 2) from = v3(at.x, at.y, from.z);              /* along z, two zero components */
        ray r = ray_make(from, v3_sub(at, from));
        ck_assert_uint_eq(ray_unlike_brute(&b, &m, TRI_WATERTIGHT, r), 0);
        ck_assert_uint_eq(ray_unlike_brute(&b, &m, TRI_MOLLER, r), 0);
        hit h = hit_none(INFINITY);
        trav_stats st = { 0, 0 };
        bvh_intersect(&b, &m, &r, TRI_WATERTIGHT, &h, &st);
        ck_assert_uint_eq(h.prim, 0);
        ck_assert_uint_eq(st.tris_tested, n);
    }
    ck_assert_uint_eq(bvh_differ_from_brute(&b, &m, TRI_WATERTIGHT, 500, 22), 0);
    bvh_free(&b); mesh_free(&m);
}
END_TEST

/* bvh_finish on a broken tree (a child that points back up, as a buggy builder
 * could leave it) returns, and bvh_validate says what is wrong. */
START_TEST(test_finish_on_a_cycle_returns)
{
    mesh m; bvh b; char err[256];
    ck_assert_int_eq(gen_random(&m, 64, 3), 0);
    ck_assert_int_eq(bvh_init(&b, &m, err, sizeof err), 0);
    uint32_t left = bvh_split_node(&b, &m, 0, 32);
    bvh_split_node(&b, &m, left, 16);
    b.nodes[left + 1].tri_count = 0;       /* the right child now "splits" ... */
    b.nodes[left + 1].left_first = left;   /* ... into its own parent's pair */
    bvh_finish(&b, &m);
    ck_assert_uint_eq(b.depth, 2);         /* the loop is not followed */
    ck_assert_int_ne(bvh_validate(&b, &m, err, sizeof err), 0);
    bvh_free(&b); mesh_free(&m);
}
END_TEST

/* Blocks from 2 MB up are taken in whole 2 MB pages; smaller ones as asked. */
START_TEST(test_large_blocks_whole_pages)
{
    const size_t M = (size_t)1 << 20;
    ck_assert_uint_eq(bvh_large_bytes(1), 1);
    ck_assert_uint_eq(bvh_large_bytes(2 * M - 1), 2 * M - 1);
    ck_assert_uint_eq(bvh_large_bytes(2 * M), 2 * M);
    ck_assert_uint_eq(bvh_large_bytes(2 * M + 1), 4 * M);
    ck_assert_uint_eq(bvh_large_bytes(4825856), 6 * M);          /* the bunny's nodes */
    ck_assert_uint_eq(bvh_large_bytes(SIZE_MAX), SIZE_MAX);      /* no wrap-around */
    unsigned char *p = bvh_alloc_large(2 * M + 1);
    ck_assert_ptr_nonnull(p);
    ck_assert_uint_eq((uintptr_t)p % (2 * M), 0);
    memset(p, 1, 2 * M + 1);
    free(p);
}
END_TEST

START_TEST(test_hand_tree_matches_brute)
{
    mesh m; bvh b; char err[256];
    ck_assert_int_eq(gen_random(&m, 500, 3), 0);
    ck_assert_int_eq(bvh_init(&b, &m, err, sizeof err), 0);
    /* Split every node in index order until leaves hold 8: a poor but valid tree. */
    split_halves(&b, &m, 8);
    bvh_finish(&b, &m);
    ck_assert_msg(bvh_validate(&b, &m, err, sizeof err) == 0, "%s", err);
    ck_assert_uint_eq(bvh_differ_from_brute(&b, &m, TRI_WATERTIGHT, 2000, 11), 0);
    ck_assert_uint_eq(bvh_differ_from_brute(&b, &m, TRI_MOLLER, 2000, 12), 0);
    bvh_free(&b); mesh_free(&m);
}
END_TEST

TCase *tcase_bvh(void)
{
    TCase *tc = tcase_create("bvh");
    tcase_set_timeout(tc, 60);                 /* the sanitized build is 10 times slower */
    tcase_add_test(tc, test_node_is_32_bytes);
    tcase_add_test(tc, test_hand_tree_valid_and_metrics);
    tcase_add_test(tc, test_validate_catches_corruption);
    tcase_add_test(tc, test_finish_leaf_order_and_pairs);
    tcase_add_test(tc, test_pair_entry_equals_slab);
    tcase_add_test(tc, test_bvh_equal);
    tcase_add_test(tc, test_init_refuses_nan);
    tcase_add_test(tc, test_empty_mesh_tree);
    tcase_add_test(tc, test_root_leaf_box_culls);
    tcase_add_test(tc, test_far_origins_match_brute);
    tcase_add_test(tc, test_subnormal_scene_box_not_culled);
    tcase_add_test(tc, test_traversal_counts_and_order);
    tcase_add_test(tc, test_deep_chain_traversal);
    tcase_add_test(tc, test_deep_two_level_stack);
    tcase_add_test(tc, test_zeroed_bvh_traces_as_empty);
    tcase_add_test(tc, test_finish_on_a_cycle_returns);
    tcase_add_test(tc, test_large_blocks_whole_pages);
    tcase_add_test(tc, test_hand_tree_matches_brute);
    return tc;
}
