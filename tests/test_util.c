/* test_util.c - suite runner and temporary files for the check suites. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "test_util.h"

int run_suite(Suite *s)
{
    SRunner *sr = srunner_create(s);
    srunner_run_all(sr, CK_ENV);
    int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? 0 : 1;
}

static char temp_dir[256];

/* Remove the folder and what the tests wrote into it when the (forked) test exits. */
static void remove_temp_dir(void)
{
    char cmd[300];
    if (!temp_dir[0] || strchr(temp_dir, '\'')) return;
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", temp_dir);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", temp_dir);
}

const char *write_temp_file(const char *name, const char *data, size_t len)
{
    static char path[512];
    if (!temp_dir[0]) {
        const char *base = getenv("TMPDIR");
        snprintf(temp_dir, sizeof temp_dir, "%s/pbvh-test-XXXXXX", base && *base ? base : "/tmp");
        if (!mkdtemp(temp_dir)) { perror("mkdtemp"); abort(); }
        atexit(remove_temp_dir);
    }
    snprintf(path, sizeof path, "%s/%s", temp_dir, name);
    FILE *f = fopen(path, "wb");
    if (!f) { perror(path); abort(); }
    if (len && fwrite(data, 1, len, f) != len) { perror(path); abort(); }
    fclose(f);
    return path;
}

const char *write_temp_text(const char *name, const char *text)
{
    return write_temp_file(name, text, strlen(text));
}

#include <math.h>
#include "common/brute.h"
#include "common/camera.h"
#include "common/rng.h"

static vec3 random_direction(rng *g)
{
    for (;;) {
        float z = rng_range(g, -1, 1), y = rng_range(g, -1, 1), x = rng_range(g, -1, 1);
        vec3 d = v3(x, y, z);
        float l = v3_dot(d, d);
        if (l > 1e-4f && l <= 1.0f) return v3_scale(d, 1.0f / sqrtf(l));
    }
}

static int same_hit(const hit *a, const hit *b)
{
    return a->prim == b->prim && (a->prim == NO_HIT || a->t == b->t);
}

unsigned long ray_unlike_brute(const bvh *b, const mesh *m, tri_test test, ray r)
{
    hit hb = hit_none(INFINITY), hr = hit_none(INFINITY);
    bvh_intersect(b, m, &r, test, &hb, NULL);
    brute_intersect(m, &r, test, &hr);
    unsigned long bad = !same_hit(&hb, &hr);
    /* Any hit: occluded within the brute-force distance exactly when it hit. */
    int occ = bvh_occluded(b, m, &r, test, hr.prim == NO_HIT ? INFINITY : hr.t, NULL);
    if (occ != (hr.prim != NO_HIT)) bad++;
    return bad;
}

void split_halves(bvh *b, const mesh *m, uint32_t max_leaf)
{
    for (uint32_t i = 0; i < b->nodes_used; i++)
        if (b->nodes[i].tri_count > max_leaf) bvh_split_node(b, m, i, b->nodes[i].tri_count / 2);
}

unsigned long bvh_differ_from_brute(const bvh *b, const mesh *m, tri_test test, int nrays, unsigned seed)
{
    rng g = rng_seed(seed);
    aabb box = mesh_bounds(m);
    if (aabb_is_empty(box)) box.min = box.max = v3(0, 0, 0);
    vec3 ext = aabb_extent(box), lo = v3_sub(box.min, v3_scale(ext, 0.5f));
    if (!(v3_length(ext) > 0)) ext = v3(1, 1, 1);
    unsigned long bad = 0;
    for (int i = 0; i < nrays; i++) {
        float z = rng_float(&g), y = rng_float(&g), x = rng_float(&g);
        vec3 o = v3_add(lo, v3_mul(v3(x, y, z), v3_scale(ext, 2.0f)));
        vec3 d = random_direction(&g);
        if (m->count > 0 && i % 4 == 0) {
            vec3 target = m->centroids[rng_u32(&g) % m->count];
            vec3 to = v3_sub(target, o);
            if (v3_length(to) > 0) d = v3_normalize(to);
        }
        bad += ray_unlike_brute(b, m, test, ray_make(o, d));
    }
    camera c = camera_frame(box);
    camera_basis cb = camera_basis_make(&c, 32, 24);
    for (int y = 0; y < 24; y++)
        for (int x = 0; x < 32; x++) bad += ray_unlike_brute(b, m, test, camera_ray(&cb, x, y));
    return bad;
}

static float box_centre(float a, float b, float c)
{
    double lo = a, hi = a;
    if (b < lo) lo = b;
    if (c < lo) lo = c;
    if (b > hi) hi = b;
    if (c > hi) hi = c;
    return (float)((lo + hi) / 2.0);
}

vec3 expected_centroid(const tri *t)
{
    return v3(box_centre(t->v0.x, t->v1.x, t->v2.x), box_centre(t->v0.y, t->v1.y, t->v2.y),
              box_centre(t->v0.z, t->v1.z, t->v2.z));
}

int copies_of_one_triangle(mesh *m, uint32_t n)
{
    if (mesh_alloc(m, n) != 0) return -1;
    for (uint32_t i = 0; i < n; i++)
        m->tris[i] = (tri){ v3(3.04f, 8.7f, 2.18f), v3(1.29f, 3.43f, 6.74f), v3(8.9f, 2.48f, 1.9f) };
    mesh_update_centroids(m);
    return 0;
}

void subtree_range(const bvh *b, uint32_t node, uint32_t *first, uint32_t *count)
{
    const bvh_node *n = &b->nodes[node];
    if (n->tri_count > 0) { *first = n->left_first; *count = n->tri_count; return; }
    uint32_t f0, c0, f1, c1;
    subtree_range(b, n->left_first, &f0, &c0);
    subtree_range(b, n->left_first + 1, &f1, &c1);
    ck_assert_uint_eq(f1, f0 + c0);
    *first = f0;
    *count = c0 + c1;
}
