/* test_01_median.c - lesson 01: both median builders give valid trees whose hits
 * equal brute force, with small leaves, on every kind of scene. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "common/brute.h"
#include "common/scene.h"
#include "lessons/01_median/median.h"
#include "test_util.h"

static const median_options midpoint = { SPLIT_MIDPOINT, MEDIAN_MAX_LEAF_DEFAULT };
static const median_options median = { SPLIT_MEDIAN, MEDIAN_MAX_LEAF_DEFAULT };

typedef struct { const char *spec; } scene_case;
static const scene_case scenes[] = {
    { "random:3000:1" }, { "sphere:2000" }, { "terrain:2000:2" }, { "torus:1500" },
    { "single" }, { "empty" }, { "identical:100" }, { "coplanar:1000:4" },
};
#define NSCENES (int)(sizeof scenes / sizeof scenes[0])

static void check_builder(const median_options *o, const char *spec)
{
    scene s; bvh b; char err[512];
    ck_assert_msg(scene_load(spec, &s, err, sizeof err) == 0, "%s", err);
    ck_assert_msg(build_median(&b, &s.mesh, o, err, sizeof err) == 0, "%s", err);
    bvh_finish(&b, &s.mesh);
    ck_assert_msg(bvh_validate(&b, &s.mesh, err, sizeof err) == 0, "%s: %s", spec, err);
    bvh_metrics mt = bvh_compute_metrics(&b, SAH_DEFAULT);
    /* Leaves never exceed the bound, whatever the scene (identical triangles too). */
    ck_assert_msg(mt.max_leaf <= o->max_leaf, "%s: leaf of %u", spec, mt.max_leaf);
    ck_assert_uint_eq(bvh_differ_from_brute(&b, &s.mesh, TRI_WATERTIGHT, 1500, 5), 0);
    ck_assert_uint_eq(bvh_differ_from_brute(&b, &s.mesh, TRI_MOLLER, 500, 6), 0);
    bvh_free(&b);
    scene_free(&s);
}

START_TEST(test_midpoint_scenes) { check_builder(&midpoint, scenes[_i].spec); }
END_TEST
START_TEST(test_median_scenes) { check_builder(&median, scenes[_i].spec); }
END_TEST

START_TEST(test_median_is_balanced)
{
    /* The object median halves every node: depth is ceil(log2(N / max_leaf)). */
    scene s; bvh b; char err[512];
    ck_assert_int_eq(scene_load("random:4096:9", &s, err, sizeof err), 0);
    ck_assert_int_eq(build_median(&b, &s.mesh, &median, err, sizeof err), 0);
    bvh_finish(&b, &s.mesh);
    ck_assert_uint_eq(b.depth, 10);               /* 4096 / 2^10 = 4 per leaf */
    ck_assert_uint_eq(b.nodes_used, 2 * 1024 - 1);
    bvh_free(&b);
    scene_free(&s);
}
END_TEST

START_TEST(test_identical_triangles_still_split)
{
    /* All centroids equal: the midpoint has nothing to cut, so it falls back to the
     * object median and still gives leaves of at most max_leaf. */
    scene s; bvh b; char err[512];
    ck_assert_int_eq(scene_load("identical:64", &s, err, sizeof err), 0);
    ck_assert_int_eq(build_median(&b, &s.mesh, &midpoint, err, sizeof err), 0);
    bvh_finish(&b, &s.mesh);
    ck_assert_uint_eq(b.depth, 4);
    ck_assert_uint_eq(bvh_compute_metrics(&b, SAH_DEFAULT).max_leaf, 4);
    bvh_free(&b);
    scene_free(&s);
}
END_TEST

START_TEST(test_deterministic)
{
    /* The same input gives the same tree, node for node. */
    scene s; bvh a, b; char err[512];
    ck_assert_int_eq(scene_load("random:2000:3", &s, err, sizeof err), 0);
    for (int k = 0; k < 2; k++) {
        const median_options *o = k ? &median : &midpoint;
        ck_assert_int_eq(build_median(&a, &s.mesh, o, err, sizeof err), 0);
        ck_assert_int_eq(build_median(&b, &s.mesh, o, err, sizeof err), 0);
        ck_assert_uint_eq(a.nodes_used, b.nodes_used);
        ck_assert(memcmp(a.nodes, b.nodes, a.nodes_used * sizeof *a.nodes) == 0);
        ck_assert(memcmp(a.tri_idx, b.tri_idx, a.tri_count * sizeof *a.tri_idx) == 0);
        bvh_free(&a); bvh_free(&b);
    }
    scene_free(&s);
}
END_TEST

START_TEST(test_select_by_centroid)
{
    /* k-th smallest in place, ties broken by index: on random triangles, and with
     * every centroid repeated (triangles i and i + 150 the same), where only the
     * index orders equal centroids. */
    scene s; char err[512];
    ck_assert_int_eq(scene_load("random:301:8", &s, err, sizeof err), 0);
    uint32_t idx[301];
    for (int dup = 0; dup < 2; dup++) {
        if (dup) {
            for (uint32_t i = 150; i < 300; i++) s.mesh.tris[i] = s.mesh.tris[i - 150];
            mesh_update_centroids(&s.mesh);
        }
        for (uint32_t k = 0; k < 301; k += 25) {
            for (uint32_t i = 0; i < 301; i++) idx[i] = 300 - i;
            select_by_centroid(idx, &s.mesh, 1, 301, k);
            for (uint32_t i = 0; i < k; i++)
                ck_assert_msg(centroid_less(&s.mesh, 1, idx[i], idx[k]), "dup %d, k %u: %u before %u", dup, k, idx[i], idx[k]);
            for (uint32_t i = k + 1; i < 301; i++)
                ck_assert_msg(centroid_less(&s.mesh, 1, idx[k], idx[i]), "dup %d, k %u: %u after %u", dup, k, idx[i], idx[k]);
        }
    }
    scene_free(&s);
}
END_TEST

/* The midpoint's cut, written out apart from median.h's median_midpoint: half the
 * range past lo, or, where the range's width overflows a float, half of each end. */
static float expected_midpoint(float lo, float hi)
{
    float width = hi - lo;
    return isinf(width) ? lo / 2 + hi / 2 : lo + width / 2;
}

/* Every interior node splits as the lesson says: on the longest axis of its
 * centroids' bounds, the midpoint builder at the range's middle (the left child
 * holds exactly the centroids below it), falling back to the object median when
 * one side would be empty; the median builder at count / 2, every left centroid
 * at most every right one. Checked from the finished tree, on scenes of every
 * kind and on four triangles spread over -3e38..3e38, whose range overflows a float. */
START_TEST(test_split_rule_at_every_node)
{
    static const char *const specs[] = { "random:3000:1", "sphere:2000", "terrain:2000:2", "coplanar:1000:4",
                                         "identical:100", "huge" };
    for (size_t q = 0; q < sizeof specs / sizeof *specs; q++) {
        scene s; char err[512];
        if (strcmp(specs[q], "huge") != 0) {
            ck_assert_msg(scene_load(specs[q], &s, err, sizeof err) == 0, "%s", err);
        } else {
            static const float xs[4] = { -3e38f, 1e38f, 2e38f, 3e38f };
            ck_assert_int_eq(mesh_alloc(&s.mesh, 4), 0);
            for (int i = 0; i < 4; i++)
                s.mesh.tris[i] = (tri){ v3(xs[i], 0, 0), v3(xs[i], 1, 0), v3(xs[i], 0, 1) };
            mesh_update_centroids(&s.mesh);
        }
        const mesh *m = &s.mesh;
        for (int mode = 0; mode < 2; mode++) {
            median_options o = { mode ? SPLIT_MEDIAN : SPLIT_MIDPOINT, 1 };
            bvh b;
            ck_assert_int_eq(build_median(&b, m, &o, err, sizeof err), 0);
            for (uint32_t node = 0; node < b.nodes_used; node++) {
                if (b.nodes[node].tri_count > 0) continue;
                uint32_t first, count, lfirst, lcount;
                subtree_range(&b, node, &first, &count);
                subtree_range(&b, b.nodes[node].left_first, &lfirst, &lcount);
                aabb cb = aabb_empty();
                for (uint32_t i = 0; i < count; i++) cb = aabb_grow(cb, m->centroids[b.tri_idx[first + i]]);
                int axis = aabb_longest_axis(cb);
                float left_max = -INFINITY, right_min = INFINITY;
                for (uint32_t i = 0; i < count; i++) {
                    float c = v3_axis(m->centroids[b.tri_idx[first + i]], axis);
                    if (i < lcount) left_max = c > left_max ? c : left_max;
                    else right_min = c < right_min ? c : right_min;
                }
                ck_assert_msg(left_max <= right_min, "%s mode %d node %u: left %g > right %g", specs[q], mode, node,
                              (double)left_max, (double)right_min);
                float mid = expected_midpoint(v3_axis(cb.min, axis), v3_axis(cb.max, axis));
                uint32_t below = 0;
                for (uint32_t i = 0; i < count; i++) below += v3_axis(m->centroids[b.tri_idx[first + i]], axis) < mid;
                uint32_t want = mode == 0 && below > 0 && below < count ? below : count / 2;
                ck_assert_msg(lcount == want, "%s mode %d node %u: %u of %u left, not %u", specs[q], mode, node, lcount,
                              count, want);
            }
            bvh_free(&b);
        }
        scene_free(&s);
    }
}
END_TEST

/* Triangles around a ring, in order: their centroids rise along x and then fall (an
 * "organ pipe"). Plain median-of-three quickselect took 1,158 rounds for the median
 * of 20,000 of them; the selection stays within its bound of 4 log2(n) + 9 rounds
 * (introselect), and still finds the median. The object-median build over them
 * makes a valid tree. */
START_TEST(test_select_bounded_on_organ_pipe)
{
    const uint32_t n = 20000;
    mesh m;
    ck_assert_int_eq(mesh_alloc(&m, n), 0);
    for (uint32_t i = 0; i < n; i++) {
        float x = (float)(i < n / 2 ? i : n - i);
        m.tris[i].v0 = v3(x, 0.0f, 0.0f); m.tris[i].v1 = v3(x + 0.5f, 0.0f, 0.0f); m.tris[i].v2 = v3(x, 0.5f, 0.0f);
    }
    mesh_update_centroids(&m);
    uint32_t *idx = malloc(n * sizeof *idx);
    ck_assert_ptr_nonnull(idx);
    for (uint32_t i = 0; i < n; i++) idx[i] = i;
    uint32_t rounds = select_by_centroid(idx, &m, 0, n, n / 2);
    ck_assert_msg(rounds <= 4 * 14 + 9, "%u rounds", rounds);     /* log2(20000) = 14.3 */
    for (uint32_t i = 0; i < n; i++)
        ck_assert(i < n / 2 ? !centroid_less(&m, 0, idx[n / 2], idx[i]) : !centroid_less(&m, 0, idx[i], idx[n / 2]));
    free(idx);
    bvh b;
    char err[256];
    ck_assert_int_eq(build_median(&b, &m, &median, err, sizeof err), 0);
    ck_assert_msg(bvh_validate(&b, &m, err, sizeof err) == 0, "%s", err);
    bvh_free(&b);
    mesh_free(&m);
}
END_TEST

/* A tree may be traced before bvh_finish (through tri_idx, its depth not known yet:
 * 0). Triangles of sizes 0.49^k make the midpoint build a chain deeper than the
 * traversal's local stack (63 levels): its stack must then come from the node count
 * (a review's case: it overflowed the local one, a crash). The same hits before and
 * after bvh_finish, and as brute force. NULL options are the defaults. */
START_TEST(test_deep_tree_traced_before_finish)
{
    const uint32_t n = 140;
    mesh m;
    ck_assert_int_eq(mesh_alloc(&m, n), 0);
    float s = 1.0f;
    for (uint32_t i = 0; i < n; i++, s *= 0.49f) {
        m.tris[i].v0 = v3(0.0f, 0.0f, 0.0f); m.tris[i].v1 = v3(s, 0.0f, 0.0f); m.tris[i].v2 = v3(0.0f, s, s);
    }
    mesh_update_centroids(&m);
    bvh b;
    char err[256];
    ck_assert_int_eq(build_median(&b, &m, NULL, err, sizeof err), 0);
    ck_assert_uint_eq(b.depth, 0);
    ray rays[3] = { ray_make(v3(-1.0f, 1e-38f, 1e-38f), v3(1.0f, 0.0f, 0.0f)),
                    ray_make(v3(1e-30f, 1e-30f, -1.0f), v3(0.0f, 0.0f, 1.0f)),
                    ray_make(v3(0.1f, 0.1f, -1.0f), v3(0.0f, 0.0f, 1.0f)) };
    hit before[3];
    for (int k = 0; k < 3; k++) {
        hit want = hit_none(INFINITY);
        brute_intersect(&m, &rays[k], TRI_WATERTIGHT, &want);
        before[k] = hit_none(INFINITY);
        bvh_intersect(&b, &m, &rays[k], TRI_WATERTIGHT, &before[k], NULL);
        ck_assert_msg(before[k].prim == want.prim && before[k].t == want.t, "ray %d: prim %u, brute force %u", k,
                      before[k].prim, want.prim);
    }
    bvh_finish(&b, &m);
    ck_assert_uint_gt(b.depth, 63);
    for (int k = 0; k < 3; k++) {
        hit h = hit_none(INFINITY);
        bvh_intersect(&b, &m, &rays[k], TRI_WATERTIGHT, &h, NULL);
        ck_assert(h.prim == before[k].prim && h.t == before[k].t);
    }
    bvh_free(&b);
    mesh_free(&m);
}
END_TEST

START_TEST(test_builder_refuses_nan)
{
    mesh m; bvh b; char err[256];
    ck_assert_int_eq(gen_random(&m, 10, 1), 0);
    m.tris[4].v2.z = NAN;
    ck_assert_int_eq(build_median(&b, &m, &median, err, sizeof err), -1);
    mesh_free(&m);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("01_median");
    TCase *tc = tcase_create("median");
    tcase_set_timeout(tc, 60);
    tcase_add_loop_test(tc, test_midpoint_scenes, 0, NSCENES);
    tcase_add_loop_test(tc, test_median_scenes, 0, NSCENES);
    tcase_add_test(tc, test_median_is_balanced);
    tcase_add_test(tc, test_identical_triangles_still_split);
    tcase_add_test(tc, test_deterministic);
    tcase_add_test(tc, test_select_by_centroid);
    tcase_add_test(tc, test_split_rule_at_every_node);
    tcase_add_test(tc, test_select_bounded_on_organ_pipe);
    tcase_add_test(tc, test_deep_tree_traced_before_finish);
    tcase_add_test(tc, test_builder_refuses_nan);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
