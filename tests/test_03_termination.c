/* test_03_termination.c - lesson 03: with SAH termination every split pays and every
 * leaf is a leaf because no split would; identical triangles make one leaf; flat,
 * line-like and point-like scenes build under every rule without dividing by zero
 * (run under -fsanitize=float-divide-by-zero with `make test SANITIZE=1 LESSON=03`);
 * the fixed leaf size holds; every tree is valid with hits equal to brute force. */
#include <stdlib.h>
#include <string.h>
#include "common/scene.h"
#include "lessons/03_termination/termination.h"
#include "test_util.h"

static const uint32_t four = 4;

/* --- Scenes made here: degenerate on purpose ---------------------------------- */

typedef enum { FLAT, LINE, POINT, SEGMENTS } degenerate;

/* FLAT: random triangles in the plane y = 0.25 (not z = 0 like the built-in).
 * LINE: triangles whose three vertices lie on the x axis: every box is a segment.
 * POINT: triangles collapsed to one point: every box, and the root, is a point.
 * SEGMENTS: degenerate triangles on parallel lines y = k/8, z = 0: each box is a
 *   segment, the root's box is flat and has area. */
static void make_degenerate(mesh *m, degenerate kind, uint32_t n, uint64_t seed)
{
    ck_assert_int_eq(gen_random(m, n, seed), 0);
    for (uint32_t i = 0; i < n; i++) {
        tri *t = &m->tris[i];
        vec3 *v[3] = { &t->v0, &t->v1, &t->v2 };
        for (int k = 0; k < 3; k++) {
            if (kind == FLAT) v[k]->y = 0.25f;
            else if (kind == LINE) { v[k]->y = 0.0f; v[k]->z = 0.0f; }
            else if (kind == POINT) *v[k] = v3(0.5f, 0.5f, 0.5f);
            else { v[k]->y = (float)(i % 8) / 8.0f; v[k]->z = 0.0f; }
        }
    }
    mesh_update_centroids(m);
}

/* --- Checks -------------------------------------------------------------------- */

/* Triangles under every node (children come after their parent, so walk back). */
static uint32_t *subtree_counts(const bvh *b)
{
    uint32_t *c = malloc(b->nodes_used * sizeof *c);
    ck_assert_ptr_nonnull(c);
    for (uint32_t i = b->nodes_used; i-- > 0;) {
        const bvh_node *n = &b->nodes[i];
        c[i] = n->tri_count > 0 || b->tri_count == 0 ? n->tri_count : c[n->left_first] + c[n->left_first + 1];
    }
    return c;
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

/* Slide 13 both ways: every interior node's split costs less than a leaf would,
 * and no leaf of two or more triangles has a split that costs less. */
static void check_sah_termination(const bvh *b, const mesh *m, sah_params p)
{
    if (b->tri_count == 0) return;
    uint32_t *count = subtree_counts(b);
    for (uint32_t i = 0; i < b->nodes_used; i++) {
        const bvh_node *n = &b->nodes[i];
        if (n->tri_count == 0) {
            const bvh_node *l = &b->nodes[n->left_first], *r = l + 1;
            double a = aabb_area(node_box(n));
            ck_assert_msg(a > 0, "interior node %u has zero area", i);
            double cost = sah_split_cost(p, aabb_area(node_box(l)), count[n->left_first],
                                         aabb_area(node_box(r)), count[n->left_first + 1], a);
            ck_assert_msg(cost < sah_leaf_cost(p, count[i]), "node %u: split %.9g >= leaf %.9g", i, cost,
                          sah_leaf_cost(p, count[i]));
        } else if (n->tri_count >= 2) {
            /* The leaf's triangles as a mesh of their own, in their original order
             * (so that equal centroids tie the same way), and its best split. */
            mesh sub;
            uint32_t k = n->tri_count, *ids = malloc(k * sizeof *ids);
            ck_assert_ptr_nonnull(ids);
            memcpy(ids, b->tri_idx + n->left_first, k * sizeof *ids);
            qsort(ids, k, sizeof *ids, cmp_u32);
            ck_assert_int_eq(mesh_alloc(&sub, k), 0);
            for (uint32_t j = 0; j < k; j++) sub.tris[j] = m->tris[ids[j]];
            mesh_update_centroids(&sub);
            sah_split s = sah_best_split_root(&sub, p, 0);
            ck_assert_msg(!sah_split_worth_it(p, &s, k), "leaf %u of %u: a split costing %.9g would pay", i, k, s.cost);
            mesh_free(&sub);
            free(ids);
        }
    }
    free(count);
}

static void build(bvh *b, const mesh *m, sah_params p, leaf_rule stop, const void *ctx)
{
    char err[512];
    sweep_options o = { p, 0, stop, ctx };
    ck_assert_msg(build_sweep(b, m, &o, err, sizeof err) == 0, "%s", err);
    bvh_finish(b, m);
    ck_assert_msg(bvh_validate(b, m, err, sizeof err) == 0, "%s", err);
}

static void check_hits(const bvh *b, const mesh *m, unsigned seed)
{
    ck_assert_uint_eq(bvh_differ_from_brute(b, m, TRI_WATERTIGHT, 600, seed), 0);
    ck_assert_uint_eq(bvh_differ_from_brute(b, m, TRI_MOLLER, 200, seed + 1), 0);
}

/* Every rule on one mesh: valid trees, hits equal brute force, the rule's promise. */
static void check_all_rules(const mesh *m, const char *what)
{
    static const sah_params ps[] = { { 1.0f, 1.0f }, { 0.5f, 1.0f }, { 1.0f, 4.0f }, { 0.0f, 1.0f } };
    bvh b;
    build(&b, m, SAH_DEFAULT, NULL, NULL);
    if (m->count > 0) ck_assert_msg(bvh_compute_metrics(&b, SAH_DEFAULT).max_leaf == 1, "%s", what);
    check_hits(&b, m, 11);
    bvh_free(&b);
    build(&b, m, SAH_DEFAULT, leaf_rule_max_leaf, &four);
    ck_assert_msg(bvh_compute_metrics(&b, SAH_DEFAULT).max_leaf <= 4, "%s", what);
    check_hits(&b, m, 12);
    bvh_free(&b);
    for (int k = 0; k < 4; k++) {
        build(&b, m, ps[k], leaf_rule_sah, NULL);
        check_sah_termination(&b, m, ps[k]);
        if (k == 0) check_hits(&b, m, 13);
        bvh_free(&b);
    }
}

/* --- Tests ---------------------------------------------------------------------- */

static const char *const scenes[] = {
    "random:3000:1", "sphere:2000", "terrain:2000:2", "torus:1500", "coplanar:1000:4",
    "single", "empty", "identical:100", PBVH_ROOT "/scenes/bad_artist.scene",
};
#define NSCENES (int)(sizeof scenes / sizeof scenes[0])

START_TEST(test_scenes)
{
    scene s; char err[512];
    ck_assert_msg(scene_load(scenes[_i], &s, err, sizeof err) == 0, "%s", err);
    check_all_rules(&s.mesh, scenes[_i]);
    scene_free(&s);
}
END_TEST

START_TEST(test_degenerate_scenes)
{
    /* Flat, line-like and point-like meshes: no rule may divide by a zero area. */
    static const char *const names[] = { "flat", "line", "point", "segments" };
    mesh m;
    make_degenerate(&m, (degenerate)_i, 400, 7 + (uint64_t)_i);
    check_all_rules(&m, names[_i]);
    mesh_free(&m);
}
END_TEST

START_TEST(test_zero_area_root_is_one_leaf)
{
    /* A point or a segment has no area: no split can pay, so SAH termination makes
     * one leaf; the forced rules still split it (at the median, never dividing). */
    for (int kind = LINE; kind <= POINT; kind++) {
        mesh m; bvh b;
        make_degenerate(&m, (degenerate)kind, 300, 3);
        build(&b, &m, SAH_DEFAULT, leaf_rule_sah, NULL);
        ck_assert_uint_eq(b.nodes_used, 1);
        bvh_free(&b);
        build(&b, &m, SAH_DEFAULT, leaf_rule_max_leaf, &four);
        ck_assert_uint_le(b.depth, 7);   /* balanced: 300 -> ... -> at most 4 in 7 levels */
        bvh_free(&b);
        mesh_free(&m);
    }
}
END_TEST

START_TEST(test_identical_triangles_one_leaf)
{
    /* With C_trav = 0 a split of copies costs exactly the leaf's C_isect * N, which
     * is no gain: still a leaf. The second mesh's area times a count rounds; before
     * sah_split_cost gave such cuts one exact cost, C_trav = 0 split its 100 copies
     * into 4 leaves of one box. */
    static const sah_params ps[] = { { 1.0f, 1.0f }, { 0.5f, 1.0f }, { 0.0f, 1.0f } };
    scene s; bvh b; char err[256];
    ck_assert_int_eq(scene_load("identical:100", &s, err, sizeof err), 0);
    mesh copies;
    ck_assert_int_eq(copies_of_one_triangle(&copies, 100), 0);
    const mesh *meshes[2] = { &s.mesh, &copies };
    for (int q = 0; q < 2; q++)
        for (int k = 0; k < 3; k++) {
            build(&b, meshes[q], ps[k], leaf_rule_sah, NULL);
            ck_assert_msg(b.nodes_used == 1, "mesh %d, C_trav %g: %u nodes", q, (double)ps[k].c_trav, b.nodes_used);
            ck_assert_uint_eq(b.nodes[0].tri_count, 100);
            bvh_free(&b);
        }
    mesh_free(&copies);
    scene_free(&s);
}
END_TEST

START_TEST(test_max_leaf_bounds)
{
    /* Forced splits: the bound holds even where no split pays (the duplicates). */
    static const uint32_t maxes[] = { 1, 2, 3, 7, 80 };
    static const char *const specs[] = { "identical:100", PBVH_ROOT "/scenes/bad_artist.scene", "random:2000:5" };
    for (int j = 0; j < 3; j++) {
        scene s; bvh b; char err[512];
        ck_assert_msg(scene_load(specs[j], &s, err, sizeof err) == 0, "%s", err);
        for (int k = 0; k < 5; k++) {
            build(&b, &s.mesh, SAH_DEFAULT, leaf_rule_max_leaf, &maxes[k]);
            ck_assert_uint_le(bvh_compute_metrics(&b, SAH_DEFAULT).max_leaf, maxes[k]);
            bvh_free(&b);
        }
        scene_free(&s);
    }
}
END_TEST

/* A poster triangle of the bad artist's scene: all three corners at z = -1.3
 * (scenes/bad_artist.sh; nothing else lies in that plane). */
static int is_poster(const tri *t) { return t->v0.z == -1.3f && t->v1.z == -1.3f && t->v2.z == -1.3f; }

/* The smallest subtree holding every poster triangle and nothing else: the node
 * whose range is exactly them, or UINT32_MAX. */
static uint32_t poster_subtree(const bvh *b, const mesh *m, uint32_t posters)
{
    for (uint32_t node = 0; node < b->nodes_used; node++) {
        uint32_t first, count, in = 0;
        subtree_range(b, node, &first, &count);
        if (count != posters) continue;
        for (uint32_t i = 0; i < count; i++) in += is_poster(&m->tris[b->tri_idx[first + i]]);
        if (in == posters) return node;
    }
    return UINT32_MAX;
}

/* Interior nodes, and leaves by size (of_size[k]: leaves of k triangles, k < 5). */
static void count_subtree(const bvh *b, uint32_t node, uint32_t *interior, uint32_t of_size[5])
{
    uint32_t n = b->nodes[node].tri_count;
    if (n > 0) { of_size[n < 5 ? n : 0]++; return; }
    (*interior)++;
    count_subtree(b, b->nodes[node].left_first, interior, of_size);
    count_subtree(b, b->nodes[node].left_first + 1, interior, of_size);
}

START_TEST(test_bad_artist_poster_is_one_leaf)
{
    /* The 80 poster triangles share one box: SAH termination keeps them together,
     * in one leaf of just them; leaves of at most 4 force them into 32 leaves (16
     * of 2 and 16 of 3) under 31 interior nodes, as termination.c says. */
    scene s; bvh b; char err[512];
    ck_assert_msg(scene_load(PBVH_ROOT "/scenes/bad_artist.scene", &s, err, sizeof err) == 0, "%s", err);
    uint32_t posters = 0;
    for (uint32_t i = 0; i < s.mesh.count; i++) posters += is_poster(&s.mesh.tris[i]);
    ck_assert_uint_eq(posters, 80);
    build(&b, &s.mesh, SAH_DEFAULT, leaf_rule_sah, NULL);
    bvh_metrics mt = bvh_compute_metrics(&b, SAH_DEFAULT);
    ck_assert_uint_eq(mt.max_leaf, 80);
    ck_assert_uint_eq(mt.leaf_hist[16], 1);
    uint32_t node = poster_subtree(&b, &s.mesh, posters);
    ck_assert_msg(node != UINT32_MAX && b.nodes[node].tri_count == 80, "the posters are not one leaf");
    bvh_free(&b);
    build(&b, &s.mesh, SAH_DEFAULT, leaf_rule_max_leaf, &four);
    node = poster_subtree(&b, &s.mesh, posters);
    ck_assert_msg(node != UINT32_MAX, "no subtree holds just the posters");
    uint32_t interior = 0, of_size[5] = { 0 };
    count_subtree(&b, node, &interior, of_size);
    ck_assert_uint_eq(interior, 31);
    ck_assert_msg(of_size[2] == 16 && of_size[3] == 16 && of_size[0] + of_size[1] + of_size[4] == 0,
                  "leaves of 1-4: %u %u %u %u, other %u", of_size[1], of_size[2], of_size[3], of_size[4], of_size[0]);
    bvh_free(&b);
    scene_free(&s);
}
END_TEST

START_TEST(test_rules)
{
    sah_split none = { -1, 0, 0.0 }, cheap = { 0, 1, 1.5 }, dear = { 0, 1, 2.0 };
    uint32_t zero = 0;
    ck_assert(!sah_split_worth_it(SAH_DEFAULT, &none, 5));
    ck_assert(sah_split_worth_it(SAH_DEFAULT, &cheap, 2));
    ck_assert(!sah_split_worth_it(SAH_DEFAULT, &dear, 2));      /* equal cost: not worth it */
    ck_assert(leaf_rule_sah(&dear, 2, SAH_DEFAULT, NULL));
    ck_assert(leaf_rule_max_leaf(&cheap, 4, SAH_DEFAULT, &four));
    ck_assert(!leaf_rule_max_leaf(&dear, 5, SAH_DEFAULT, &four));
    ck_assert(leaf_rule_max_leaf(&cheap, 1, SAH_DEFAULT, NULL));
    ck_assert(!leaf_rule_max_leaf(&cheap, 2, SAH_DEFAULT, &zero));
}
END_TEST

START_TEST(test_deterministic)
{
    scene s; bvh a, b; char err[512];
    ck_assert_msg(scene_load(PBVH_ROOT "/scenes/bad_artist.scene", &s, err, sizeof err) == 0, "%s", err);
    build(&a, &s.mesh, SAH_DEFAULT, leaf_rule_sah, NULL);
    build(&b, &s.mesh, SAH_DEFAULT, leaf_rule_sah, NULL);
    ck_assert_uint_eq(a.nodes_used, b.nodes_used);
    ck_assert(memcmp(a.nodes, b.nodes, a.nodes_used * sizeof *a.nodes) == 0);
    ck_assert(memcmp(a.tri_idx, b.tri_idx, a.tri_count * sizeof *a.tri_idx) == 0);
    bvh_free(&a); bvh_free(&b);
    scene_free(&s);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("03_termination");
    TCase *tc = tcase_create("termination");
    tcase_set_timeout(tc, 120);
    tcase_add_loop_test(tc, test_scenes, 0, NSCENES);
    tcase_add_loop_test(tc, test_degenerate_scenes, 0, 4);
    tcase_add_test(tc, test_zero_area_root_is_one_leaf);
    tcase_add_test(tc, test_identical_triangles_one_leaf);
    tcase_add_test(tc, test_max_leaf_bounds);
    tcase_add_test(tc, test_bad_artist_poster_is_one_leaf);
    tcase_add_test(tc, test_rules);
    tcase_add_test(tc, test_deterministic);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
