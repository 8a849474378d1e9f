/* stiff_cases.c - the registries of stiff.h: builders, cases, and the checks that
 * run a case through a builder. Each case states what it expects in its comment;
 * stiff_check_rays and stiff_build_checked check it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "stiff.h"
#include "common/brute.h"
#include "common/rng.h"
#include "common/scene.h"
#include "lessons/01_median/median.h"
#include "lessons/02_sah/sah.h"
#include "lessons/03_termination/termination.h"
#include "lessons/04_binning/binning.h"

/* --- The builders ------------------------------------------------------------------ */

static const median_options opt_midpoint = { SPLIT_MIDPOINT, MEDIAN_MAX_LEAF_DEFAULT };
static const median_options opt_median = { SPLIT_MEDIAN, MEDIAN_MAX_LEAF_DEFAULT };
static const sweep_options opt_sweep = { { 1.0f, 1.0f }, 0, NULL, NULL };
static const sweep_options opt_sweep_sah = { { 1.0f, 1.0f }, 0, leaf_rule_sah, NULL };
static const uint32_t four = 4;
static const sweep_options opt_sweep_max4 = { { 1.0f, 1.0f }, 0, leaf_rule_max_leaf, &four };
static const binned_options opt_bin4 = { { 1.0f, 1.0f }, 4, 1, 0 };
static const binned_options opt_bin16 = { { 1.0f, 1.0f }, 16, 1, 0 };
static const binned_options opt_bin64 = { { 1.0f, 1.0f }, 64, 1, 0 };
static const binned_options opt_bin32a = { { 1.0f, 1.0f }, 32, 1, 1 };

const stiff_builder stiff_builders[] = {
    { "01 midpoint", build_median, &opt_midpoint, 0 },
    { "01 median", build_median, &opt_median, 0 },
    { "02 sweep", build_sweep, &opt_sweep, 0 },
    { "03 sweep, SAH stop", build_sweep, &opt_sweep_sah, 0 },
    { "03 sweep, max leaf 4", build_sweep, &opt_sweep_max4, 0 },
    { "04 binned K=4", build_binned, &opt_bin4, STIFF_BINNED },
    { "04 binned K=16", build_binned, &opt_bin16, STIFF_BINNED },
    { "04 binned K=64", build_binned, &opt_bin64, STIFF_BINNED },
    { "04 binned K=32a", build_binned, &opt_bin32a, STIFF_BINNED },
    { NULL, NULL, NULL, 0 }
};

const stiff_builder *stiff_best_builder(void) { return &stiff_builders[3]; }

int stiff_case_uses(const stiff_case *c, const stiff_builder *B)
{
    return (B->flags & c->builders) == c->builders;
}

/* --- Inputs --------------------------------------------------------------------------- */

int stiff_add_ray(stiff_input *in, vec3 o, vec3 d, unsigned flags)
{
    if (in->nrays == in->cap) {
        uint32_t cap = in->cap ? 2 * in->cap : 256;
        stiff_ray *r = realloc(in->rays, cap * sizeof *r);
        if (!r) return -1;
        in->rays = r;
        in->cap = cap;
    }
    stiff_ray r = { o, d, flags };
    in->rays[in->nrays++] = r;
    return 0;
}

void stiff_input_free(stiff_input *in)
{
    mesh_free(&in->m);
    free(in->rays);
    free(in->never_hit);
    memset(in, 0, sizeof *in);
}

/* A growing list of triangles that becomes the input's mesh. */
typedef struct { tri *t; uint32_t n, cap; int oom; } tri_list;

static void tl_push(tri_list *l, vec3 a, vec3 b, vec3 c)
{
    if (l->n == l->cap) {
        uint32_t cap = l->cap ? 2 * l->cap : 256;
        tri *t = realloc(l->t, cap * sizeof *t);
        if (!t) { l->oom = 1; return; }
        l->t = t;
        l->cap = cap;
    }
    tri t = { a, b, c };
    l->t[l->n++] = t;
}

/* Append the triangles of mesh src, each vertex mapped by p -> p * s + off. */
static void tl_add_mesh(tri_list *l, const mesh *src, float s, vec3 off)
{
    for (uint32_t i = 0; i < src->count; i++) {
        const tri *t = &src->tris[i];
        tl_push(l, v3_add(v3_scale(t->v0, s), off), v3_add(v3_scale(t->v1, s), off), v3_add(v3_scale(t->v2, s), off));
    }
}

static int tl_to_mesh(tri_list *l, mesh *m)
{
    int rc = -1;
    if (!l->oom && mesh_alloc(m, l->n) == 0) {
        if (l->n) memcpy(m->tris, l->t, l->n * sizeof *l->t);
        mesh_update_centroids(m);
        rc = 0;
    }
    free(l->t);
    memset(l, 0, sizeof *l);
    return rc;
}

/* Random values are drawn one per statement: the order of evaluation of function
 * arguments is unspecified, and the data must not depend on the compiler. */
static vec3 rnd_box(rng *g, vec3 lo, vec3 hi)
{
    float x = rng_range(g, lo.x, hi.x), y = rng_range(g, lo.y, hi.y), z = rng_range(g, lo.z, hi.z);
    return v3(x, y, z);
}

static vec3 rnd_unit(rng *g)
{
    for (;;) {
        vec3 p = rnd_box(g, v3(-1, -1, -1), v3(1, 1, 1));
        float l = v3_length(p);
        if (l > 0.1f && l <= 1.0f) return v3_scale(p, 1.0f / l);
    }
}

/* A point of triangle t: 0 a vertex, 1 an edge midpoint, 2 a random edge point,
 * 3 a random interior point. */
static vec3 tri_point(rng *g, const tri *t, int kind)
{
    const vec3 *v = &t->v0;
    int e = (int)(rng_u32(g) % 3);
    vec3 a = v[e], b = v[(e + 1) % 3];
    if (kind == 0) return a;
    if (kind == 1) return v3_scale(v3_add(a, b), 0.5f);
    if (kind == 2) return v3_add(a, v3_scale(v3_sub(b, a), rng_float(g)));
    float s = rng_float(g), q = rng_float(g) * (1.0f - s);
    return v3_add(t->v0, v3_add(v3_scale(v3_sub(t->v1, t->v0), s), v3_scale(v3_sub(t->v2, t->v0), q)));
}

/* A ray from a random point at distance dist from target, aimed at it. */
static int add_aimed(stiff_input *in, rng *g, vec3 target, float dist, unsigned flags)
{
    vec3 o = v3_add(target, v3_scale(rnd_unit(g), dist));
    vec3 d = v3_sub(target, o);
    if (!v3_is_finite(o) || !v3_is_finite(d) || !(d.x != 0 || d.y != 0 || d.z != 0)) return 0;
    return stiff_add_ray(in, o, d, flags);
}

/* A ray reaching target from the side n points to, at most about 50 degrees off -n:
 * it crosses the surface there, so a closed surface is hit. */
static int add_inward(stiff_input *in, rng *g, vec3 target, vec3 n, float dist, unsigned flags)
{
    vec3 w = v3_normalize(v3_add(v3_normalize(n), v3_scale(rnd_unit(g), 0.75f)));
    vec3 o = v3_add(target, v3_scale(w, dist));
    vec3 d = v3_sub(target, o);
    if (!(v3_dot(d, n) < 0.0f)) return 0;
    return stiff_add_ray(in, o, d, flags);
}

/* The rays of bvh_differ_from_brute (tests/test_util.c), which every case gets
 * some of: origins in the mesh's box grown by half its size each way, uniform
 * directions, every fourth aimed at a random triangle's centroid. */
static int add_generic(stiff_input *in, rng *g, int n)
{
    const mesh *m = &in->m;
    aabb box = mesh_bounds(m);
    if (aabb_is_empty(box)) box.min = box.max = v3(0, 0, 0);
    /* In double, clamped to the floats: extents near FLT_MAX would overflow. */
    double lo[3], ext[3];
    for (int k = 0; k < 3; k++) {
        ext[k] = (double)v3_axis(box.max, k) - v3_axis(box.min, k);
        lo[k] = v3_axis(box.min, k) - 0.5 * ext[k];
    }
    if (!(ext[0] > 0 || ext[1] > 0 || ext[2] > 0)) ext[0] = ext[1] = ext[2] = 1.0;
    for (int i = 0; i < n; i++) {
        float c[3];
        for (int k = 0; k < 3; k++) {
            double x = lo[k] + 2.0 * ext[k] * rng_float(g);
            c[k] = (float)(x < -FLT_MAX ? -FLT_MAX : x > FLT_MAX ? FLT_MAX : x);
        }
        vec3 o = v3(c[0], c[1], c[2]), d = rnd_unit(g);
        if (m->count > 0 && i % 4 == 0) {
            vec3 to = v3_sub(m->centroids[rng_u32(g) % m->count], o);
            if (v3_is_finite(to) && (to.x != 0 || to.y != 0 || to.z != 0)) d = to;
        }
        if (stiff_add_ray(in, o, d, 0)) return -1;
    }
    return 0;
}

/* The vector with component k = c and the next two (cyclically) = a, b. */
static vec3 perm(int k, float a, float b, float c)
{
    float p[3];
    p[k] = c; p[(k + 1) % 3] = a; p[(k + 2) % 3] = b;
    return v3(p[0], p[1], p[2]);
}

/* --- 1. N identical triangles --------------------------------------------------------
 * Expected: every builder terminates, the tree is at most 2 log2(N) + 2 deep (no
 * chain of N), and hits equal brute force: the lowest index wins every tie. */
static int make_identical(stiff_input *in, int variant)
{
    uint32_t n = variant ? 1000 : 1024;
    rng g = rng_seed(101);
    if (gen_identical(&in->m, n, 0)) return -1;
    snprintf(in->label, sizeof in->label, "%u copies", n);
    in->max_depth = 2 * 10 + 2;
    const tri *t = &in->m.tris[0];
    for (int i = 0; i < 400; i++) {
        float dist = rng_range(&g, 0.1f, 3.0f);
        if (add_aimed(in, &g, tri_point(&g, t, i % 4), dist, 0)) return -1;
    }
    return add_generic(in, &g, 200);
}

/* --- 2. All coplanar: a zero-extent axis ------------------------------------------------
 * Expected: builds without a division by zero (the SANITIZE build traps it), hits
 * equal brute force, and rays lying in the plane hit nothing. */
static int make_coplanar(stiff_input *in, int variant)
{
    static const float plane[3] = { 0.0f, 0.5f, -0.25f };
    int k = (variant + 2) % 3;          /* variant 0: z = 0, the built-in; then x, y */
    mesh src;
    rng g = rng_seed(202 + (uint64_t)variant);
    if (gen_coplanar(&src, 1500, 7)) return -1;
    tri_list l = { 0 };
    for (uint32_t i = 0; i < src.count; i++) {
        const tri *t = &src.tris[i];
        tl_push(&l, perm(k, t->v0.x, t->v0.y, plane[variant]), perm(k, t->v1.x, t->v1.y, plane[variant]),
                perm(k, t->v2.x, t->v2.y, plane[variant]));
    }
    mesh_free(&src);
    if (tl_to_mesh(&l, &in->m)) return -1;
    snprintf(in->label, sizeof in->label, "%c = %g", "xyz"[k], plane[variant]);
    for (uint32_t i = 0; i < 600; i++) {
        vec3 target = tri_point(&g, &in->m.tris[rng_u32(&g) % in->m.count], (int)(i % 4));
        if (add_aimed(in, &g, target, rng_range(&g, 0.05f, 3.0f), 0)) return -1;
    }
    for (int i = 0; i < 100; i++) {     /* in the plane: along it, through the triangles */
        float a = rng_range(&g, -1.5f, 1.5f), b = rng_range(&g, -1.5f, 1.5f);
        float da = rng_range(&g, -1, 1), db = rng_range(&g, -1, 1);
        if (stiff_add_ray(in, perm(k, a, b, plane[variant]), perm(k, da, db, i % 2 ? 0.0f : -0.0f), STIFF_MUST_MISS))
            return -1;
    }
    return add_generic(in, &g, 300);
}

/* --- 3. Zero-area triangles among normal ones --------------------------------------------
 * A point, three collinear points, and two equal vertices (in each position),
 * interleaved with random triangles. Expected: every build succeeds, hits equal
 * brute force, and no zero-area triangle is ever hit, even by rays aimed at its
 * vertices and midpoints. Variant 1: only zero-area triangles; nothing is hit. */
static int make_zero_area(stiff_input *in, int variant)
{
    mesh src;
    rng g = rng_seed(303);
    uint32_t n = 1200;
    if (gen_random(&src, n, 3)) return -1;
    tri_list l = { 0 };
    uint8_t *flag = calloc(n, 1);
    if (!flag) { mesh_free(&src); return -1; }
    for (uint32_t i = 0; i < n; i++) {
        tri t = src.tris[i];
        int kind = variant ? (int)(i % 5) : (int)(i % 8);
        vec3 a = t.v0, b = t.v1;
        switch (kind) {
        case 0: t.v1 = t.v2 = a; break;                                         /* a point */
        case 1: t.v2 = v3_add(a, v3_scale(v3_sub(b, a), 0.25f)); break;         /* collinear (about) */
        case 2: t.v1 = a; break;                                                /* two equal vertices */
        case 3: t.v2 = b; break;
        case 4: t.v2 = a; break;
        default: break;                                                         /* a normal triangle */
        }
        if (kind == 1) {   /* exactly collinear: on a line parallel to an axis */
            int k = (int)(i % 3);
            float x = v3_axis(a, (k + 1) % 3), y = v3_axis(a, (k + 2) % 3);
            t.v0 = perm(k, x, y, v3_axis(t.v0, k)); t.v1 = perm(k, x, y, v3_axis(t.v1, k));
            t.v2 = perm(k, x, y, v3_axis(t.v2, k));
        }
        flag[i] = kind < 5;
        tl_push(&l, t.v0, t.v1, t.v2);
    }
    mesh_free(&src);
    in->never_hit = flag;
    if (tl_to_mesh(&l, &in->m)) return -1;
    snprintf(in->label, sizeof in->label, variant ? "only zero-area" : "5 in 8 zero-area");
    for (uint32_t i = 0; i < 800; i++) {
        uint32_t p = rng_u32(&g) % n;
        if (!flag[p]) continue;
        const tri *t = &in->m.tris[p];
        vec3 target = i % 2 ? t->v0 : v3_scale(v3_add(t->v0, t->v2), 0.5f);
        if (add_aimed(in, &g, target, rng_range(&g, 0.01f, 2.0f), variant ? STIFF_MUST_MISS : 0)) return -1;
    }
    return add_generic(in, &g, 300);
}

/* --- 4. NaN or infinite vertices, made in code ---------------------------------------------
 * A NaN, +inf or -inf in one of the nine coordinates of one triangle (first,
 * middle or last) among finite ones. Expected: every builder refuses: -1, a
 * message, and nothing left allocated, so no NaN ever reaches a box. (Refused at
 * load: test_stiff.c, test_nonfinite_files.) */
static int make_nonfinite(stiff_input *in, int variant)
{
    static const char *names[3] = { "NaN", "+inf", "-inf" };
    const float bad[3] = { NAN, INFINITY, -INFINITY };
    int value = variant % 3, coord = (variant / 3) % 9, where = variant / 27;
    if (gen_random(&in->m, 100, 4)) return -1;
    uint32_t p = where == 0 ? 0 : where == 1 ? 50 : 99;
    float *c = &in->m.tris[p].v0.x;
    c[coord] = bad[value];
    mesh_update_centroids(&in->m);
    in->refuse = 1;
    snprintf(in->label, sizeof in->label, "%s in v%d.%c of triangle %u", names[value], coord / 3, "xyz"[coord % 3], p);
    return 0;
}

/* --- 5. Far from the origin ---------------------------------------------------------------
 * A sphere of radius 100 (1200 triangles) and random triangles around it, centred
 * at (1, 0.5, -1) * offset, seen from 300 away; offsets 1e6 (float spacing 1/16)
 * and 1e7 (spacing 1). Expected: no crash, hits equal the float brute force
 * exactly. The float error against the double reference is reported by
 * build/stiff; the checks only ask that t agrees with it to 1e-5 where both hit
 * the same triangle. */
static int make_far(stiff_input *in, int variant)
{
    float off = variant ? 1e7f : 1e6f;
    vec3 c = v3(off, 0.5f * off, -off);
    mesh s, r;
    rng g = rng_seed(505);
    if (gen_sphere(&s, 1200, 1)) return -1;
    if (gen_random(&r, 400, 5)) { mesh_free(&s); return -1; }
    tri_list l = { 0 };
    tl_add_mesh(&l, &s, 100.0f, c);
    tl_add_mesh(&l, &r, 250.0f, c);
    mesh_free(&s); mesh_free(&r);
    if (tl_to_mesh(&l, &in->m)) return -1;
    snprintf(in->label, sizeof in->label, "offset %g", off);
    for (uint32_t i = 0; i < 1200; i++) {
        vec3 target = tri_point(&g, &in->m.tris[rng_u32(&g) % in->m.count], (int)(i % 4));
        if (add_aimed(in, &g, target, 300.0f, 0)) return -1;
    }
    for (int i = 0; i < 100; i++)       /* from the origin, 1e6 or 1e7 away */
        if (stiff_add_ray(in, v3(0, 0, 0), v3_sub(in->m.centroids[rng_u32(&g) % in->m.count], v3(0, 0, 0)), 0))
            return -1;
    return add_generic(in, &g, 300);
}

/* --- 6. Huge and tiny coordinates -----------------------------------------------------------
 * The scene of case 5 (without the offset) scaled by 1e18 and by 1e-18, rays
 * scaled with it. Expected: every build succeeds with finite boxes and a finite
 * SAH cost, and hits equal brute force. At 1e-18 the triangle tests' products
 * underflow into subnormals; brute force and traversal must still agree. */
static int make_huge_tiny(stiff_input *in, int variant)
{
    float s = variant ? 1e-18f : 1e18f;
    mesh a, b;
    rng g = rng_seed(606);
    if (gen_sphere(&a, 1200, 1)) return -1;
    if (gen_random(&b, 400, 6)) { mesh_free(&a); return -1; }
    tri_list l = { 0 };
    tl_add_mesh(&l, &a, s, v3(0, 0, 0));
    tl_add_mesh(&l, &b, 2.5f * s, v3(0.3f * s, -0.2f * s, 0.1f * s));
    mesh_free(&a); mesh_free(&b);
    if (tl_to_mesh(&l, &in->m)) return -1;
    snprintf(in->label, sizeof in->label, "scale %g", s);
    for (uint32_t i = 0; i < 1000; i++) {
        vec3 target = tri_point(&g, &in->m.tris[rng_u32(&g) % in->m.count], (int)(i % 4));
        if (add_aimed(in, &g, target, 3.0f * s, 0)) return -1;
    }
    return add_generic(in, &g, 300);
}

/* --- 7. Scaling by 2^k, k = -20..20 (metamorphic) ----------------------------------------------
 * Scale the mesh and the ray origins by 2^k and keep the directions. Every float
 * operation of the build and of both triangle tests then sees its operands scaled
 * by powers of two, which is exact barring overflow and underflow (none here: the
 * values stay within 2^-40..2^40 and their products far from the subnormals), and
 * so is the double-precision t of finish_hit. Expected, for every builder and
 * both tests: the same tree (nodes, counts, index order; boxes scaled by 2^k
 * exactly), the same triangle hit with the same u and v, t == ldexpf(t_0, k)
 * bit for bit, and the same any-hit answers. */
static int make_scaling(stiff_input *in, int variant)
{
    (void)variant;
    mesh a, b;
    rng g = rng_seed(707);
    if (gen_sphere(&a, 500, 1)) return -1;
    if (gen_random(&b, 400, 7)) { mesh_free(&a); return -1; }
    tri_list l = { 0 };
    tl_add_mesh(&l, &a, 0.75f, v3(0.3f, -0.2f, 0.1f));
    tl_add_mesh(&l, &b, 1.0f, v3(0, 0, 0));
    mesh_free(&a); mesh_free(&b);
    if (tl_to_mesh(&l, &in->m)) return -1;
    snprintf(in->label, sizeof in->label, "k = -20..20");
    for (uint32_t i = 0; i < 300; i++) {
        vec3 target = tri_point(&g, &in->m.tris[rng_u32(&g) % in->m.count], (int)(i % 4));
        if (add_aimed(in, &g, target, rng_range(&g, 0.1f, 3.0f), 0)) return -1;
    }
    return add_generic(in, &g, 100);
}

/* The input scaled by 2^k. */
static int scale_input(const stiff_input *in, int k, stiff_input *out)
{
    memset(out, 0, sizeof *out);
    if (mesh_alloc(&out->m, in->m.count)) return -1;
    for (uint32_t i = 0; i < in->m.count; i++) {
        const tri *t = &in->m.tris[i];
        tri s = { v3(ldexpf(t->v0.x, k), ldexpf(t->v0.y, k), ldexpf(t->v0.z, k)),
                  v3(ldexpf(t->v1.x, k), ldexpf(t->v1.y, k), ldexpf(t->v1.z, k)),
                  v3(ldexpf(t->v2.x, k), ldexpf(t->v2.y, k), ldexpf(t->v2.z, k)) };
        out->m.tris[i] = s;
    }
    mesh_update_centroids(&out->m);
    for (uint32_t i = 0; i < in->nrays; i++) {
        vec3 o = in->rays[i].o;
        if (stiff_add_ray(out, v3(ldexpf(o.x, k), ldexpf(o.y, k), ldexpf(o.z, k)), in->rays[i].d, 0)) {
            stiff_input_free(out);
            return -1;
        }
    }
    return 0;
}

static int same_tree_scaled(const bvh *a, const bvh *b, int k, char *msg, size_t len)
{
    if (a->nodes_used != b->nodes_used || a->depth != b->depth) {
        snprintf(msg, len, "2^%d: %u nodes, depth %u; unscaled %u nodes, depth %u", k, b->nodes_used, b->depth,
                 a->nodes_used, a->depth);
        return -1;
    }
    for (uint32_t i = 0; i < a->nodes_used; i++) {
        const bvh_node *p = &a->nodes[i], *q = &b->nodes[i];
        int same = p->left_first == q->left_first && p->tri_count == q->tri_count;
        for (int j = 0; j < 3; j++)
            same &= q->bmin[j] == ldexpf(p->bmin[j], k) && q->bmax[j] == ldexpf(p->bmax[j], k);
        if (!same) {
            snprintf(msg, len, "2^%d: node %u differs from the unscaled tree's (first %u/%u, count %u/%u)", k, i,
                     q->left_first, p->left_first, q->tri_count, p->tri_count);
            return -1;
        }
    }
    for (uint32_t i = 0; i < a->tri_count; i++)
        if (a->tri_idx[i] != b->tri_idx[i]) {
            snprintf(msg, len, "2^%d: tri_idx[%u] = %u, unscaled %u", k, i, b->tri_idx[i], a->tri_idx[i]);
            return -1;
        }
    return 0;
}

static int check_scaling(const stiff_input *in, const stiff_builder *B, const bvh *b0, char *msg, size_t len)
{
    hit *h0 = malloc(2 * (size_t)in->nrays * sizeof *h0);
    int *o0 = malloc(2 * (size_t)in->nrays * sizeof *o0);
    int rc = 0;
    if (!h0 || !o0) { snprintf(msg, len, "out of memory"); free(h0); free(o0); return -1; }
    for (int test = 0; test < 2; test++)
        for (uint32_t i = 0; i < in->nrays; i++) {
            ray r = ray_make(in->rays[i].o, in->rays[i].d);
            h0[test * in->nrays + i] = hit_none(INFINITY);
            bvh_intersect(b0, &in->m, &r, (tri_test)test, &h0[test * in->nrays + i], NULL);
            o0[test * in->nrays + i] = bvh_occluded(b0, &in->m, &r, (tri_test)test, INFINITY, NULL);
        }
    for (int k = -20; k <= 20 && rc == 0; k++) {
        if (k == 0) continue;
        stiff_input s;
        bvh b;
        if (scale_input(in, k, &s)) { snprintf(msg, len, "out of memory"); rc = -1; break; }
        int built = stiff_build_checked(&s, B, &b, msg, len);
        if (built == 0) {
            rc = same_tree_scaled(b0, &b, k, msg, len);
            for (int test = 0; test < 2 && rc == 0; test++)
                for (uint32_t i = 0; i < s.nrays && rc == 0; i++) {
                    ray r = ray_make(s.rays[i].o, s.rays[i].d);
                    hit h = hit_none(INFINITY), hb = hit_none(INFINITY);
                    const hit *e = &h0[test * in->nrays + i];
                    bvh_intersect(&b, &s.m, &r, (tri_test)test, &h, NULL);
                    brute_intersect(&s.m, &r, (tri_test)test, &hb);
                    int occ = bvh_occluded(&b, &s.m, &r, (tri_test)test, INFINITY, NULL);
                    int ok = h.prim == e->prim && hb.prim == e->prim && occ == o0[test * in->nrays + i];
                    if (ok && e->prim != NO_HIT)
                        ok = h.t == ldexpf(e->t, k) && hb.t == h.t && h.u == e->u && h.v == e->v;
                    if (!ok) {
                        snprintf(msg, len, "%s, 2^%d, ray %u: prim %u t %a (brute %u %a), unscaled prim %u t %a; "
                                 "expected t %a", tri_test_name((tri_test)test), k, i, h.prim, h.t, hb.prim, hb.t,
                                 e->prim, e->t, ldexpf(e->t, k));
                        rc = -1;
                    }
                }
            bvh_free(&b);
        } else {
            if (built > 0) snprintf(msg, len, "%s refused the mesh scaled by 2^%d", B->name, k);
            rc = -1;
        }
        stiff_input_free(&s);
    }
    free(h0);
    free(o0);
    return rc;
}

/* --- 8. Axis-aligned rays, +0 and -0, origins on box planes, rays in face planes -------------
 * A 6 x 6 x 6 lattice of cubes of side 1/2 at the integers (2592 triangles), all
 * coordinates exact. Rays along each axis, both ways, with the other two
 * components +0 or -0 (all four sign pairs, as twins), from outside, from a face
 * plane and from inside a cube, at the lattice's face planes (along edges and in
 * faces), through cube middles and through the gaps; then oblique rays with one
 * zero component. Expected: hits equal brute force, the four twins give the same
 * answer, rays in a face's plane are consistent with brute force (the face
 * itself is never hit edge-on), and no ray visits more than 1/8 of the nodes. */
static int make_axis_rays(stiff_input *in, int variant)
{
    (void)variant;
    tri_list l = { 0 };
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++)
            for (int k = 0; k < 6; k++) {
                float lo[3] = { (float)i, (float)j, (float)k };
                for (int a = 0; a < 3; a++)        /* the two faces normal to axis a */
                    for (int side = 0; side < 2; side++) {
                        float c = lo[a] + 0.5f * (float)side, u = lo[(a + 1) % 3], v = lo[(a + 2) % 3];
                        vec3 p00 = perm(a, u, v, c), p10 = perm(a, u + 0.5f, v, c);
                        vec3 p01 = perm(a, u, v + 0.5f, c), p11 = perm(a, u + 0.5f, v + 0.5f, c);
                        tl_push(&l, p00, p10, p11);
                        tl_push(&l, p00, p11, p01);
                    }
            }
    if (tl_to_mesh(&l, &in->m)) return -1;
    snprintf(in->label, sizeof in->label, "6^3 cubes");
    in->max_visit_frac = 1.0 / 8.0;
    static const float across[] = { 2.0f, 2.5f, 2.25f, 2.75f, 0.0f, 5.5f, -0.5f };
    static const float start[] = { -1.0f, 3.0f, 3.25f, 6.5f };   /* outside, on a face plane, inside, outside */
    const float zero[2] = { 0.0f, -0.0f };
    for (int a = 0; a < 3; a++)
        for (int s = 0; s < 2; s++)
            for (size_t st = 0; st < sizeof start / sizeof *start; st++)
                for (size_t p = 0; p < sizeof across / sizeof *across; p++)
                    for (size_t q = 0; q < sizeof across / sizeof *across; q++) {
                        vec3 o = perm(a, across[p], across[q], s ? 6.5f - start[st] + 0.0f : start[st]);
                        for (int z = 0; z < 4; z++) {
                            vec3 d = perm(a, zero[z & 1], zero[z >> 1], s ? -1.0f : 1.0f);
                            if (stiff_add_ray(in, o, d, z ? STIFF_TWIN : 0)) return -1;
                        }
                    }
    rng g = rng_seed(808);
    for (int i = 0; i < 600; i++) {     /* oblique, one zero component, origin on a plane */
        int a = i % 3;
        float u = (float)(rng_u32(&g) % 14) * 0.5f - 0.5f, v = rng_range(&g, -1.0f, 7.0f), c = rng_range(&g, -1.0f, 7.0f);
        float du = rng_range(&g, -1, 1), dv = rng_range(&g, -1, 1);
        for (int z = 0; z < 2; z++)
            if (stiff_add_ray(in, perm(a, c, v, u), perm(a, du, dv, zero[z]), z ? STIFF_TWIN : 0)) return -1;
    }
    return add_generic(in, &g, 200);
}

/* --- 9. Shared edges and vertices of closed meshes and a grid -------------------------------------
 * gen_sphere and gen_torus (closed, every shared vertex bit-identical on both
 * sides) and gen_terrain (a height field), 1200 triangles each. Rays aimed at a
 * vertex, an edge midpoint and a random edge point of every triangle, crossing
 * the surface there (from outside, at most about 50 degrees off the normal; over
 * the terrain, from above its highest point, at interior points only). Expected:
 * with TRI_WATERTIGHT every one hits, through brute force and through every
 * builder's tree; Moller-Trumbore's misses are counted (build/stiff reports them). */
static int make_closed(stiff_input *in, int variant)
{
    static const char *names[3] = { "sphere", "torus", "terrain" };
    static const mesh_generator gens[3] = { gen_sphere, gen_torus, gen_terrain };
    rng g = rng_seed(909 + (uint64_t)variant);
    if (gens[variant](&in->m, 1200, 9)) return -1;
    snprintf(in->label, sizeof in->label, "%s", names[variant]);
    aabb box = mesh_bounds(&in->m);
    for (uint32_t i = 0; i < in->m.count; i++)
        for (int kind = 0; kind < 3; kind++) {
            vec3 p = tri_point(&g, &in->m.tris[i], kind);
            if (variant == 0) {
                if (add_inward(in, &g, p, p, rng_range(&g, 0.05f, 3.0f), STIFF_MUST_HIT)) return -1;
            } else if (variant == 1) {
                float rxz = sqrtf(p.x * p.x + p.z * p.z);
                vec3 n = v3_sub(p, v3(p.x / rxz, 0.0f, p.z / rxz));   /* from the tube's core circle */
                if (add_inward(in, &g, p, n, rng_range(&g, 0.02f, 0.3f), STIFF_MUST_HIT)) return -1;
            } else {
                const float lim = 0.95f;
                if (!(fabsf(p.x) < lim && fabsf(p.z) < lim)) continue;
                float ox = f_max(-lim, f_min(lim, p.x + rng_range(&g, -0.3f, 0.3f)));
                float oy = box.max.y + rng_range(&g, 0.1f, 2.0f);
                float oz = f_max(-lim, f_min(lim, p.z + rng_range(&g, -0.3f, 0.3f)));
                vec3 o = v3(ox, oy, oz);
                if (stiff_add_ray(in, o, v3_sub(p, o), STIFF_MUST_HIT)) return -1;
            }
        }
    return add_generic(in, &g, 200);
}

/* --- 10. Flat boxes and edge-aimed rays ---------------------------------------------------------------
 * A 24 x 24 grid of squares of side 1/8 (1152 triangles) in the plane z = 0, then
 * x = 0.75 and y = -1.5: every box of the tree is flat. Vertices, edge midpoints
 * and points at k/64 along interior edges are exact in float, and so are the ray
 * origins (target + an offset of 1/64 steps) and directions (the offset), so every
 * ray passes exactly through its edge point or vertex; some are perpendicular to
 * the plane (with +0 and -0), some graze it at a few degrees. Expected: with
 * TRI_WATERTIGHT every one hits through every tree (0 false misses); rays lying in
 * the plane hit nothing. */
static int make_flat(stiff_input *in, int variant)
{
    static const float plane[3] = { 0.0f, 0.75f, -1.5f };
    enum { G = 24 };
    int k = (variant + 2) % 3;
    rng g = rng_seed(1010 + (uint64_t)variant);
    tri_list l = { 0 };
    for (int i = 0; i < G; i++)
        for (int j = 0; j < G; j++) {
            float u0 = (float)(i - G / 2) / 8, u1 = (float)(i + 1 - G / 2) / 8;
            float v0 = (float)(j - G / 2) / 8, v1 = (float)(j + 1 - G / 2) / 8;
            vec3 p00 = perm(k, u0, v0, plane[variant]), p10 = perm(k, u1, v0, plane[variant]);
            vec3 p01 = perm(k, u0, v1, plane[variant]), p11 = perm(k, u1, v1, plane[variant]);
            if ((i + j) % 2) { tl_push(&l, p00, p10, p11); tl_push(&l, p00, p11, p01); }
            else { tl_push(&l, p00, p10, p01); tl_push(&l, p10, p11, p01); }
        }
    if (tl_to_mesh(&l, &in->m)) return -1;
    snprintf(in->label, sizeof in->label, "%c = %g", "xyz"[k], plane[variant]);
    const float zero[2] = { 0.0f, -0.0f };
    for (int i = 1; i < G; i++)
        for (int j = 1; j < G; j++) {
            float u = (float)(i - G / 2) / 8, v = (float)(j - G / 2) / 8;
            /* The vertex, a point on the edge to the right, one on the edge above. */
            float s1 = (float)(rng_u32(&g) % 7 + 1) / 64, s2 = (float)(rng_u32(&g) % 7 + 1) / 64;
            vec3 targets[3] = { perm(k, u, v, plane[variant]), perm(k, u + s1, v, plane[variant]),
                                perm(k, u, v + s2, plane[variant]) };
            for (int t = 0; t < 3; t++) {
                /* An offset of whole 1/64 steps: the origin and -offset are exact. */
                int ou = (int)(rng_u32(&g) % 257) - 128, ov = (int)(rng_u32(&g) % 257) - 128;
                int on = (int)(rng_u32(&g) % 128) + 1;
                if ((i * G + j + t) % 5 == 0) on = (int)(rng_u32(&g) % 4) + 1;   /* grazing */
                float side = rng_u32(&g) & 1 ? 1.0f : -1.0f;
                vec3 off = perm(k, (float)ou / 64, (float)ov / 64, side * (float)on / 64);
                if (stiff_add_ray(in, v3_add(targets[t], off), v3_scale(off, -1.0f), STIFF_MUST_HIT)) return -1;
                if ((i + j + t) % 4 == 0)        /* perpendicular, both zero signs */
                    for (int z = 0; z < 4; z++) {
                        vec3 o = v3_add(targets[t], perm(k, 0, 0, side));
                        vec3 d = perm(k, zero[z & 1], zero[z >> 1], -side);
                        if (stiff_add_ray(in, o, d, STIFF_MUST_HIT | (z ? STIFF_TWIN : 0))) return -1;
                    }
            }
        }
    for (int i = 0; i < 100; i++) {     /* in the plane */
        float a = rng_range(&g, -2, 2), b = rng_range(&g, -2, 2), da = rng_range(&g, -1, 1), db = rng_range(&g, -1, 1);
        if (stiff_add_ray(in, perm(k, a, b, plane[variant]), perm(k, da, db, zero[i & 1]), STIFF_MUST_MISS)) return -1;
    }
    return add_generic(in, &g, 200);
}

/* --- 11. Very deep trees ----------------------------------------------------------------------------------
 * Variant 0: 140 triangles of size 0.49^k, k = 0..139, each a little under half
 * the size of the one before and that much closer to the origin (the last ones
 * subnormal): the midpoint of their centroids peels off one triangle per level.
 * Variant 1: a chain of 123 triangles at x = 2.04^k (k = 0..122, up to 8e37) plus
 * 500 random ones in the unit cube. Rays at every triangle from a distance of its own size, and along the
 * chain. Expected: hits equal brute force; the deepest tree is over 100 levels,
 * far beyond the 64-entry local stack of traversal, which then allocates one (run
 * under SANITIZE, an overflow of it would be reported); depths are printed. */
static int make_deep(stiff_input *in, int variant)
{
    rng g = rng_seed(1111 + (uint64_t)variant);
    tri_list l = { 0 };
    if (variant == 0) {
        double s = 1.0;
        for (int k = 0; k < 140; k++, s *= 0.49) {
            float f = (float)s;
            tl_push(&l, v3(f, 0, 0), v3(2 * f, f, 0), v3(1.5f * f, 0, f));
        }
    } else {
        double x = 1.0;
        for (int k = 0; k <= 122; k++, x *= 2.04) {
            float f = (float)x;
            tl_push(&l, v3(f, -1, -1), v3(f, 1, -1), v3(f, 0, 1));
        }
        mesh r;
        if (gen_random(&r, 500, 11)) { free(l.t); return -1; }
        tl_add_mesh(&l, &r, 0.5f, v3(0.5f, 0.5f, 0.5f));
        mesh_free(&r);
    }
    if (tl_to_mesh(&l, &in->m)) return -1;
    snprintf(in->label, sizeof in->label, variant ? "chain at 2.04^k" : "sizes 0.49^k");
    in->min_depth = 100;
    for (uint32_t i = 0; i < in->m.count; i++) {
        const tri *t = &in->m.tris[i];
        float size = v3_length(v3_sub(t->v1, t->v0));
        for (int kind = 0; kind < 4; kind++) {
            float dist = size * rng_range(&g, 0.5f, 4.0f);
            if (add_aimed(in, &g, tri_point(&g, t, kind), dist, 0)) return -1;
        }
    }
    for (int i = 0; i < 50; i++) {      /* along the chain, through all of it */
        float z = rng_range(&g, -0.5f, 0.5f), y = rng_range(&g, -0.5f, 0.5f);
        vec3 o = v3(-1.0f, y, z);
        if (stiff_add_ray(in, o, v3(1, 0, i % 2 ? 0.0f : 1e-3f), 0)) return -1;
    }
    return add_generic(in, &g, 100);
}

/* --- 12. Binning boundaries -----------------------------------------------------------------------------
 * Variant 0: 600 random triangles in a box with arbitrary float bounds, plus 40
 * copies of a triangle whose centroid is the maximum on every axis and 40 that
 * share only its x: a binned builder's bin index at c == cmax must stay in range.
 * Variant 1: extents near the float limits: triangles with vertices of both signs
 * near +-3e38 (their boxes' extents overflow float; their centroids do not) among
 * triangles of size 1e37. Variant 2: centroids a few subnormal ulps apart, where
 * K / extent overflows float. Expected: every build succeeds with finite boxes and
 * SAH, hits equal brute force. Variant 3: triangles at x = FLT_MAX whose vertices
 * are finite (the loaders accept them) and whose sums overflow float (the centroid,
 * their box's centre, is halved in double, so it stays finite): a builder may
 * refuse (-1 and a message) or build a correct tree. Aimed at lesson 04's binning; every builder
 * runs it. */
static int make_binning(stiff_input *in, int variant)
{
    rng g = rng_seed(1212 + (uint64_t)variant);
    tri_list l = { 0 };
    if (variant == 0) {
        vec3 lo = v3(0.1f, -0.37f, 1.3f), hi = v3(0.7f, 0.11f, 2.9f);
        for (int i = 0; i < 600; i++) {
            vec3 c = rnd_box(&g, lo, hi);
            vec3 a = v3_add(c, v3_scale(rnd_unit(&g), 0.03f)), b = v3_add(c, v3_scale(rnd_unit(&g), 0.03f));
            tl_push(&l, c, a, b);
        }
        vec3 top = v3_add(hi, v3(0.05f, 0.05f, 0.05f));
        for (int i = 0; i < 80; i++) {
            vec3 s = v3(0, 0, 0);
            if (i >= 40) {
                float z = -rng_float(&g) * 1.5f, y = -rng_float(&g) * 0.4f;
                s = v3(0, y, z);
            }
            tl_push(&l, v3_add(top, v3_add(s, v3(-0.02f, 0, 0))), v3_add(top, v3_add(s, v3(0.01f, 0.03f, 0))),
                    v3_add(top, v3_add(s, v3(0.01f, -0.03f, 0.01f))));
        }
    } else if (variant == 1) {
        for (int i = 0; i < 300; i++) {
            vec3 c = rnd_box(&g, v3(-1e38f, -1e38f, -1e38f), v3(1e38f, 1e38f, 1e38f));
            vec3 a = v3_add(c, v3_scale(rnd_unit(&g), 1e37f)), b = v3_add(c, v3_scale(rnd_unit(&g), 1e37f));
            tl_push(&l, c, a, b);
        }
        for (int i = 0; i < 100; i++) {
            int k = i % 3;
            float big = rng_range(&g, 2e38f, 3.4e38f), y = rng_range(&g, -1e38f, 1e38f), z = rng_range(&g, -1e38f, 1e38f);
            tl_push(&l, perm(k, y, z, big), perm(k, -y, z, -big), perm(k, y, -z, rng_range(&g, -1e37f, 1e37f)));
        }
    } else if (variant == 3) {
        /* Finite vertices whose float sums overflow (the centroid is formed in double). */
        for (int i = 0; i < 100; i++) {
            vec3 c = rnd_box(&g, v3(-1, -1, -1), v3(1, 1, 1));
            tl_push(&l, c, v3_add(c, v3(0.1f, 0, 0)), v3_add(c, v3(0, 0.1f, 0.05f)));
        }
        for (int i = 0; i < 20; i++) {
            float x = FLT_MAX, y = rng_range(&g, 1e38f, 3e38f), z = rng_range(&g, -1, 1);
            tl_push(&l, v3(x, y, z), v3(x, 3.3e38f, z + 1), v3(0.9f * x, 3.2e38f, z - 1));
        }
        in->may_refuse = 1;
    } else {
        const float u = 0x1p-149f;       /* the smallest subnormal */
        for (int i = 0; i < 300; i++) {
            float z = u * (float)(rng_u32(&g) % 8), y = u * (float)(rng_u32(&g) % 8), x = u * (float)(rng_u32(&g) % 8);
            vec3 a = v3(x, y, z);
            vec3 b = v3_add(a, v3(u * (float)(rng_u32(&g) % 3), u, 0)), c = v3_add(a, v3(0, u * (float)(rng_u32(&g) % 3), u));
            tl_push(&l, a, b, c);
        }
        for (int i = 0; i < 100; i++) {   /* and normal ones beside them, so that some rays hit */
            vec3 c = rnd_box(&g, v3(-1, -1, -1), v3(1, 1, 1));
            tl_push(&l, c, v3_add(c, v3(0.1f, 0, 0)), v3_add(c, v3(0, 0.1f, 0.05f)));
        }
    }
    if (tl_to_mesh(&l, &in->m)) return -1;
    static const char *names[4] = { "centroids at the max", "extents near FLT_MAX", "subnormal extents",
                                    "centroid overflows" };
    snprintf(in->label, sizeof in->label, "%s", names[variant]);
    for (uint32_t i = 0; i < 800; i++) {
        const tri *t = &in->m.tris[rng_u32(&g) % in->m.count];
        float size = v3_length(v3_sub(t->v1, t->v0));
        if (!(size > 0) || !isfinite(size)) size = 1.0f;
        if (add_aimed(in, &g, tri_point(&g, t, (int)(i % 4)), variant == 1 ? 1e37f : size * 3.0f, 0)) return -1;
    }
    return add_generic(in, &g, 300);
}

/* --- 13. Mixed scales ------------------------------------------------------------------------------------
 * 1000 tiny triangles (about 1e-3 across) in the cube [-1,1]^3, one huge triangle
 * (1e5 across) cutting through them in the plane z = -0.25, and 60 slivers 4 long
 * and 1e-5 wide across the scene. Rays at the tiny ones, at the slivers (their
 * long edges), at the huge one near the tiny ones. Expected: hits equal brute
 * force (the huge triangle overlaps every box; the slivers every other). */
static int make_mixed(stiff_input *in, int variant)
{
    (void)variant;
    rng g = rng_seed(1313);
    tri_list l = { 0 };
    for (int i = 0; i < 1000; i++) {
        vec3 c = rnd_box(&g, v3(-1, -1, -1), v3(1, 1, 1));
        vec3 a = v3_add(c, v3_scale(rnd_unit(&g), 1e-3f)), b = v3_add(c, v3_scale(rnd_unit(&g), 1e-3f));
        tl_push(&l, c, a, b);
    }
    tl_push(&l, v3(-5e4f, -5e4f, -0.25f), v3(5e4f, -5e4f, -0.25f), v3(0, 5e4f, -0.25f));
    for (int i = 0; i < 60; i++) {
        vec3 a = rnd_box(&g, v3(-2, -2, -2), v3(2, 2, 2)), dir = v3_scale(rnd_unit(&g), 2.0f);
        vec3 w = v3_scale(v3_normalize(v3_cross(dir, rnd_unit(&g))), 1e-5f);
        tl_push(&l, v3_sub(a, dir), v3_add(a, dir), v3_add(v3_sub(a, dir), w));
    }
    if (tl_to_mesh(&l, &in->m)) return -1;
    snprintf(in->label, sizeof in->label, "tiny, huge, slivers");
    for (uint32_t i = 0; i < 1200; i++) {
        uint32_t p = i % 3 == 0 ? 1000 + 1 + rng_u32(&g) % 60 : rng_u32(&g) % 1000;
        const tri *t = &in->m.tris[p];
        float dist = p > 1000 ? rng_range(&g, 0.01f, 3.0f) : rng_range(&g, 2e-3f, 0.5f);
        if (add_aimed(in, &g, tri_point(&g, t, (int)(i % 4)), dist, 0)) return -1;
    }
    for (int i = 0; i < 200; i++) {
        vec3 target = v3_add(in->m.centroids[rng_u32(&g) % 1000], v3(0, 0, 0));
        target.z = -0.25f;
        if (add_aimed(in, &g, target, rng_range(&g, 0.01f, 2.0f), 0)) return -1;
    }
    return add_generic(in, &g, 300);
}

/* --- The cases ------------------------------------------------------------------------------------------- */

const stiff_case stiff_cases[] = {
    { "identical", "terminates, bounded depth, hits = brute force", 2, 0, make_identical, NULL },
    { "coplanar", "no division by zero, hits = brute force, in-plane rays miss", 3, 0, make_coplanar, NULL },
    { "zero_area", "builds; zero-area triangles never hit", 2, 0, make_zero_area, NULL },
    { "nonfinite", "every builder refuses with a message", 81, 0, make_nonfinite, NULL },
    { "far", "hits = float brute force; float error vs double reported", 2, 0, make_far, NULL },
    { "huge_tiny", "finite boxes and SAH, hits = brute force and the double reference", 2, 0, make_huge_tiny, NULL },
    { "scale_2k", "same tree, same hits, t scales by 2^k exactly", 1, 0, make_scaling, check_scaling },
    { "axis_rays", "+0/-0 twins agree, origin on planes, no ray visits 1/8 of the nodes", 1, 0, make_axis_rays, NULL },
    { "closed_edges", "watertight: 0 misses at shared edges and vertices", 3, 0, make_closed, NULL },
    { "flat_boxes", "watertight: 0 false misses through flat boxes", 3, 0, make_flat, NULL },
    { "deep", "depth > 100, traversal stack holds", 2, 0, make_deep, NULL },
    { "binning", "bin index at c == cmax, extents near FLT_MAX and subnormal", 4, 0, make_binning, NULL },
    { "mixed_scales", "tiny next to huge, slivers: hits = brute force", 1, 0, make_mixed, NULL },
    { NULL, NULL, 0, 0, NULL, NULL }
};

int stiff_case_count(void)
{
    int n = 0;
    while (stiff_cases[n].name) n++;
    return n;
}

const stiff_case *stiff_find_case(const char *name)
{
    for (const stiff_case *c = stiff_cases; c->name; c++)
        if (strcmp(c->name, name) == 0) return c;
    return NULL;
}

/* --- Running a case through a builder ------------------------------------------------------------------------ */

void stiff_brute(const stiff_input *in, tri_test test, hit *out)
{
    for (uint32_t i = 0; i < in->nrays; i++) {
        ray r = ray_make(in->rays[i].o, in->rays[i].d);
        out[i] = hit_none(INFINITY);
        brute_intersect(&in->m, &r, test, &out[i]);
    }
}

int stiff_off_triangle(const mesh *m, vec3 o, vec3 d, const hit *h)
{
    if (h->prim == NO_HIT) return 0;
    const tri *t = &m->tris[h->prim];
    for (int k = 0; k < 3; k++) {
        double a = v3_axis(t->v0, k), b = v3_axis(t->v1, k), c = v3_axis(t->v2, k);
        double lo = fmin(a, fmin(b, c)), hi = fmax(a, fmax(b, c));
        double step = (double)h->t * v3_axis(d, k), p = (double)v3_axis(o, k) + step;
        double tol = 0x1p-22 * fabs(step) + 4 * (double)0x1p-149f;
        if (p < lo - tol || p > hi + tol) return 1;
    }
    return 0;
}

/* The same answer: triangle and t, and u and v (a NaN equal to a NaN: bad_uv counts those). */
static int same_f(float a, float b) { return a == b || (isnan(a) && isnan(b)); }
static int same_hit(const hit *a, const hit *b)
{
    return a->prim == b->prim && (a->prim == NO_HIT || (a->t == b->t && same_f(a->u, b->u) && same_f(a->v, b->v)));
}
static int bad_uv(const hit *h) { return h->prim != NO_HIT && !(isfinite(h->u) && isfinite(h->v)); }

static void note(stiff_tally *t, const stiff_input *in, uint32_t i, const char *what, const hit *got, const hit *want)
{
    if (t->first[0]) return;
    const stiff_ray *r = &in->rays[i];
    snprintf(t->first, sizeof t->first, "ray %u: %s: got prim %u t %a u %a v %a, brute force prim %u t %a u %a v %a\n"
             "  o (%a, %a, %a) d (%a, %a, %a)", i, what, got->prim, got->t, got->u, got->v, want->prim, want->t,
             want->u, want->v, r->o.x, r->o.y, r->o.z, r->d.x, r->d.y, r->d.z);
}

uint64_t stiff_check_rays(const stiff_input *in, const bvh *b, tri_test test, const hit *brute, stiff_tally *t)
{
    memset(t, 0, sizeof *t);
    hit prev = hit_none(INFINITY);
    int prev_occ = 0;
    for (uint32_t i = 0; i < in->nrays; i++) {
        const stiff_ray *sr = &in->rays[i];
        ray r = ray_make(sr->o, sr->d);
        trav_stats s1 = { 0, 0 }, s2 = { 0, 0 };
        hit h = hit_none(INFINITY);
        const hit *e = &brute[i];
        bvh_intersect(b, &in->m, &r, test, &h, &s1);
        int occ = bvh_occluded(b, &in->m, &r, test, INFINITY, &s2);
        int bad = !same_hit(&h, e), off;
        bad += occ != (e->prim != NO_HIT);
        bad += e->prim != NO_HIT && !bvh_occluded(b, &in->m, &r, test, e->t, NULL);
        t->bad_uv += bad_uv(&h) + bad_uv(e);
        off = bad && (stiff_off_triangle(&in->m, sr->o, sr->d, &h) || stiff_off_triangle(&in->m, sr->o, sr->d, e));
        if (off) {
            t->off_triangle++;
        } else if (bad) {
            t->differ++;
            note(t, in, i, !same_hit(&h, e) ? "closest hit unlike brute force" : "any hit unlike brute force", &h, e);
        }
        if ((sr->flags & STIFF_MUST_HIT) && (h.prim == NO_HIT || e->prim == NO_HIT)) {
            t->leaks++;
            if (test == TRI_WATERTIGHT) note(t, in, i, "a watertight miss of a ray that must hit", &h, e);
        }
        if ((sr->flags & STIFF_MUST_MISS) && (h.prim != NO_HIT || e->prim != NO_HIT || occ)) {
            t->must_miss_hit++;
            note(t, in, i, "a hit of a ray that must miss", &h, e);
        }
        if (in->never_hit && ((h.prim != NO_HIT && in->never_hit[h.prim]) || (e->prim != NO_HIT && in->never_hit[e->prim]))) {
            t->never_hit_hit++;
            note(t, in, i, "a zero-area triangle was hit", &h, e);
        }
        if ((sr->flags & STIFF_TWIN) && (!same_hit(&h, &prev) || occ != prev_occ)) {
            t->twin_differ++;
            note(t, in, i, "unlike its twin (the ray before, with the other sign of zero)", &h, &prev);
        }
        uint64_t v = s1.nodes_visited > s2.nodes_visited ? s1.nodes_visited : s2.nodes_visited;
        if (v > t->max_visited) t->max_visited = v;
        if (in->max_visit_frac > 0 && (double)v > in->max_visit_frac * b->nodes_used) {
            t->visit_over++;
            if (!t->first[0])
                snprintf(t->first, sizeof t->first, "ray %u visits %llu of %u nodes", i, (unsigned long long)v,
                         b->nodes_used);
        }
        prev = h;
        prev_occ = occ;
    }
    return t->differ + t->must_miss_hit + t->never_hit_hit + t->twin_differ + t->visit_over +
           (test == TRI_WATERTIGHT ? t->leaks : 0) + t->off_triangle + t->bad_uv;
}

int stiff_build_checked(const stiff_input *in, const stiff_builder *B, bvh *b, char *msg, size_t len)
{
    char err[256] = "";
    memset(b, 0, sizeof *b);
    int rc = B->build(b, &in->m, B->opts, err, sizeof err);
    if (in->refuse || (in->may_refuse && rc != 0)) {
        if (rc == 0) {
            snprintf(msg, len, "%s built a tree of a mesh it must refuse (%s)", B->name, in->label);
            bvh_free(b);
            return -1;
        }
        if (!err[0]) { snprintf(msg, len, "%s refused %s without a message", B->name, in->label); return -1; }
        if (b->nodes || b->tri_idx) {
            snprintf(msg, len, "%s refused %s but left its arrays allocated", B->name, in->label);
            bvh_free(b);
            return -1;
        }
        snprintf(msg, len, "%s", err);
        return 1;
    }
    if (rc != 0) { snprintf(msg, len, "%s refused %s: %s", B->name, in->label, err); return -1; }
    bvh_finish(b, &in->m);
    if (bvh_validate(b, &in->m, err, sizeof err) != 0) {
        snprintf(msg, len, "%s on %s: invalid tree: %s", B->name, in->label, err);
        bvh_free(b);
        return -1;
    }
    for (uint32_t i = 0; i < b->nodes_used; i++) {
        const bvh_node *n = &b->nodes[i];
        for (int k = 0; k < 3; k++)
            if (!isfinite(n->bmin[k]) || !isfinite(n->bmax[k])) {
                snprintf(msg, len, "%s on %s: node %u has a box with %g..%g on axis %d", B->name, in->label, i,
                         n->bmin[k], n->bmax[k], k);
                bvh_free(b);
                return -1;
            }
    }
    double sah = bvh_sah_cost(b, SAH_DEFAULT);
    if (!isfinite(sah)) {
        snprintf(msg, len, "%s on %s: SAH cost %g", B->name, in->label, sah);
        bvh_free(b);
        return -1;
    }
    if (in->max_depth && b->depth > in->max_depth) {
        snprintf(msg, len, "%s on %s: depth %u, more than %u", B->name, in->label, b->depth, in->max_depth);
        bvh_free(b);
        return -1;
    }
    return 0;
}
