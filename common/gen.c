/* gen.c - the built-in scenes: seeded, deterministic triangle generators.
 *
 * Every generator is a pure function of (count, seed): it uses only the PCG32 of
 * rng.h and does its arithmetic the same way on every run. `count` is the number of
 * triangles asked for. The surfaces made of a grid (sphere, torus, terrain) pick the
 * grid whose triangle count is nearest to it, with cells of a sensible shape; their
 * actual count is m->count. A count of 0 gives an empty mesh (except for `single`).
 *
 * The closed surfaces compute each grid vertex once into a table and build their
 * triangles from it, so the two triangles on either side of an edge hold bit-identical
 * copies of its end points: the surface is watertight for a watertight ray test. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "scene.h"
#include "rng.h"

static const double PI = 3.14159265358979323846;

const builtin_scene builtin_scenes[] = {
    { "random",    gen_random,    100000, "small random triangles scattered in the cube [-1,1]^3" },
    { "sphere",    gen_sphere,     80000, "closed, watertight tessellated unit sphere (lat-long grid)" },
    { "torus",     gen_torus,      80000, "closed, watertight torus, major radius 1, minor radius 0.35" },
    { "terrain",   gen_terrain,   130000, "height field of random smooth hills over [-1,1]^2 (x/z)" },
    { "single",    gen_single,         1, "one triangle" },
    { "empty",     gen_empty,          0, "no triangles at all" },
    { "identical", gen_identical,     64, "COUNT copies of one and the same triangle" },
    { "coplanar",  gen_coplanar,   10000, "random overlapping triangles all in the plane z = 0" },
    { NULL, NULL, 0, NULL }
};

const builtin_scene *builtin_find(const char *name)
{
    if (!name) return NULL;
    for (const builtin_scene *b = builtin_scenes; b->name; b++)
        if (strcmp(b->name, name) == 0) return b;
    return NULL;
}

static tri make_tri(vec3 a, vec3 b, vec3 c)
{
    tri t;
    t.v0 = a; t.v1 = b; t.v2 = c;
    return t;
}

static vec3 v3d(double x, double y, double z) { return v3((float)x, (float)y, (float)z); }

/* Twice the area of a triangle, in double (so that tiny triangles do not underflow). */
static double tri_area2(vec3 a, vec3 b, vec3 c)
{
    double ex = (double)b.x - a.x, ey = (double)b.y - a.y, ez = (double)b.z - a.z;
    double fx = (double)c.x - a.x, fy = (double)c.y - a.y, fz = (double)c.z - a.z;
    double cx = ey * fz - ez * fy, cy = ez * fx - ex * fz, cz = ex * fy - ey * fx;
    return sqrt(cx * cx + cy * cy + cz * cz);
}

/* --- Choosing a grid --------------------------------------------------------------
 * A grid surface has a rows and b columns of cells; it makes
 *     T = 2 * (a - a_off) * b
 * triangles (the sphere's two polar rows are fans of one triangle per column, hence
 * a_off = 1 there). We look for the (a, b) whose T is nearest to `count`, with
 * b / a in [ratio_lo, ratio_hi]; ties go to the shape closest to b / a = ratio_best.
 * T never exceeds MESH_MAX_TRIS. */
typedef struct {
    uint32_t a_min, b_min, a_off;
    double ratio_lo, ratio_hi, ratio_best;
} grid_rule;

static void pick_grid(uint64_t count, const grid_rule *g, uint32_t *pa, uint32_t *pb)
{
    uint64_t best_err = UINT64_MAX;
    double best_shape = 0.0;
    uint32_t best_a = g->a_min, best_b = g->b_min;
    for (uint64_t a = g->a_min; a <= (1u << 20); a++) {
        uint64_t rows = a - g->a_off;
        uint64_t lo = (uint64_t)ceil((double)a * g->ratio_lo);
        uint64_t hi = (uint64_t)floor((double)a * g->ratio_hi);
        if (lo < g->b_min) lo = g->b_min;
        if (hi < lo) hi = lo;
        uint64_t smallest = 2 * rows * lo;
        /* From here on every grid has more triangles than the best one has error. */
        if (smallest > count && smallest - count > best_err) break;
        if (smallest > MESH_MAX_TRIS) break;
        uint64_t b = (uint64_t)floor((double)count / (double)(2 * rows) + 0.5);
        if (b < lo) b = lo;
        if (b > hi) b = hi;
        uint64_t t = 2 * rows * b;
        while (t > MESH_MAX_TRIS && b > lo) { b--; t = 2 * rows * b; }
        if (t > MESH_MAX_TRIS) continue;
        uint64_t err = t > count ? t - count : count - t;
        double shape = fabs(log((double)b / ((double)a * g->ratio_best)));
        if (err < best_err || (err == best_err && shape < best_shape)) {
            best_err = err; best_shape = shape;
            best_a = (uint32_t)a; best_b = (uint32_t)b;
        }
    }
    *pa = best_a;
    *pb = best_b;
}

/* --- random ----------------------------------------------------------------------
 * Each triangle: a centre uniform in the cube, and three vertices uniform in a box of
 * half-size h = 0.6 * count^(-1/3) around it. The mean spacing of the centres is
 * 2 * count^(-1/3), so the triangles are about 0.6 of the spacing across: the cloud
 * has depth, you see through gaps to triangles behind. Centres are kept h away from
 * the faces so every vertex is inside [-1,1]^3. A triangle far thinner than its box
 * (so thin that it is nearly a segment) is drawn again, at most a few times. */
static float clamp1(float x) { return f_max(-1.0f, f_min(1.0f, x)); }

/* C leaves the order in which a call's arguments are evaluated open, so two draws
 * never share one call here: each has its own statement. The draws go z, y, x (and
 * a triangle's vertices v2, v1, v0), the order gcc gave the earlier form, so the
 * scenes, and the figures measured on them, stayed the same. */
static vec3 jitter(rng *r, vec3 c, float h)
{
    float z = clamp1(c.z + rng_range(r, -h, h));
    float y = clamp1(c.y + rng_range(r, -h, h));
    float x = clamp1(c.x + rng_range(r, -h, h));
    return v3(x, y, z);
}

/* A point uniform in the box [lo, hi] (draws z, y, x; see jitter). */
static vec3 uniform_in_box(rng *r, vec3 lo, vec3 hi)
{
    float z = rng_range(r, lo.z, hi.z);
    float y = rng_range(r, lo.y, hi.y);
    float x = rng_range(r, lo.x, hi.x);
    return v3(x, y, z);
}

int gen_random(mesh *m, uint32_t count, uint64_t seed)
{
    if (mesh_alloc(m, count) != 0) return -1;
    if (count == 0) return 0;
    rng r = rng_seed(seed);
    float h = (float)(0.6 * pow((double)count, -1.0 / 3.0));
    float lim = 1.0f - h;
    for (uint32_t i = 0; i < count; i++) {
        vec3 c = uniform_in_box(&r, v3(-lim, -lim, -lim), v3(lim, lim, lim));
        tri t;
        for (int attempt = 0; ; attempt++) {
            vec3 p2 = jitter(&r, c, h), p1 = jitter(&r, c, h), p0 = jitter(&r, c, h);
            t = make_tri(p0, p1, p2);
            if (tri_area2(t.v0, t.v1, t.v2) > 0.01 * (double)h * h || attempt == 8) break;
        }
        m->tris[i] = t;
    }
    mesh_update_centroids(m);
    return 0;
}

/* --- sphere ----------------------------------------------------------------------
 * S stacks from pole to pole and N segments around: S - 1 rings of N vertices plus
 * the two poles. The two polar stacks are fans (N triangles each), the S - 2 others
 * quads split in two: T = 2 N (S - 1). N is kept near 2 S so the cells are square
 * at the equator. Triangles are wound counter-clockwise seen from outside.
 * The sphere has no randomness: `seed` is ignored. */
int gen_sphere(mesh *m, uint32_t count, uint64_t seed)
{
    (void)seed;
    if (count == 0) return mesh_alloc(m, 0);
    static const grid_rule rule = { 2, 3, 1, 1.0, 4.0, 2.0 };
    uint32_t S, N;
    pick_grid(count, &rule, &S, &N);
    uint32_t rings = S - 1;
    size_t nv = (size_t)rings * N + 2;
    vec3 *v = malloc(nv * sizeof *v);
    if (!v) { memset(m, 0, sizeof *m); return -1; }
    /* v[0] = north pole, v[1 + (i-1) N + j] = ring i (1..S-1), column j, v[nv-1] = south pole */
    v[0] = v3(0.0f, 1.0f, 0.0f);
    v[nv - 1] = v3(0.0f, -1.0f, 0.0f);
    for (uint32_t i = 1; i <= rings; i++) {
        double theta = PI * (double)i / (double)S;
        double st = sin(theta), ct = cos(theta);
        for (uint32_t j = 0; j < N; j++) {
            double phi = 2.0 * PI * (double)j / (double)N;
            v[1 + (size_t)(i - 1) * N + j] = v3d(st * cos(phi), ct, st * sin(phi));
        }
    }
    if (mesh_alloc(m, 2 * N * rings) != 0) { free(v); return -1; }
#define RING(i, j) v[1 + (size_t)((i) - 1) * N + ((j) % N)]
    uint32_t k = 0;
    for (uint32_t j = 0; j < N; j++) {
        m->tris[k++] = make_tri(v[0], RING(1, j + 1), RING(1, j));
        m->tris[k++] = make_tri(RING(rings, j), RING(rings, j + 1), v[nv - 1]);
    }
    for (uint32_t i = 1; i < rings; i++) {
        for (uint32_t j = 0; j < N; j++) {
            vec3 a = RING(i, j), b = RING(i, j + 1), c = RING(i + 1, j), d = RING(i + 1, j + 1);
            m->tris[k++] = make_tri(a, b, d);
            m->tris[k++] = make_tri(a, d, c);
        }
    }
#undef RING
    free(v);
    mesh_update_centroids(m);
    return 0;
}

/* --- torus -----------------------------------------------------------------------
 * U segments around the main axis (y) and V around the tube: T = 2 U V, with U near
 * 3 V (about the ratio of the radii). Wound counter-clockwise seen from outside.
 * No randomness: `seed` is ignored. */
int gen_torus(mesh *m, uint32_t count, uint64_t seed)
{
    (void)seed;
    if (count == 0) return mesh_alloc(m, 0);
    static const grid_rule rule = { 3, 3, 0, 1.0, 6.0, 3.0 };
    const double R = 1.0, r = 0.35;
    uint32_t V, U;
    pick_grid(count, &rule, &V, &U);
    vec3 *v = malloc((size_t)U * V * sizeof *v);
    if (!v) { memset(m, 0, sizeof *m); return -1; }
    for (uint32_t i = 0; i < U; i++) {
        double u = 2.0 * PI * (double)i / (double)U;
        double cu = cos(u), su = sin(u);
        for (uint32_t j = 0; j < V; j++) {
            double w = 2.0 * PI * (double)j / (double)V;
            double rad = R + r * cos(w);
            v[(size_t)i * V + j] = v3d(rad * cu, r * sin(w), rad * su);
        }
    }
    if (mesh_alloc(m, 2 * U * V) != 0) { free(v); return -1; }
#define P(i, j) v[(size_t)((i) % U) * V + ((j) % V)]
    uint32_t k = 0;
    for (uint32_t i = 0; i < U; i++) {
        for (uint32_t j = 0; j < V; j++) {
            vec3 a = P(i, j), b = P(i + 1, j), c = P(i, j + 1), d = P(i + 1, j + 1);
            m->tris[k++] = make_tri(a, c, d);
            m->tris[k++] = make_tri(a, d, b);
        }
    }
#undef P
    free(v);
    mesh_update_centroids(m);
    return 0;
}

/* --- terrain ---------------------------------------------------------------------
 * A grid of GX x GZ cells over [-1,1]^2 in x/z, two triangles per cell (facing +y),
 * heights y = sum of HILLS Gaussian bumps with seeded centres, widths and heights
 * (a few of them negative: valleys). */
#define HILLS 8

int gen_terrain(mesh *m, uint32_t count, uint64_t seed)
{
    if (count == 0) return mesh_alloc(m, 0);
    static const grid_rule rule = { 1, 1, 0, 1.0, 1.5, 1.0 };
    uint32_t GX, GZ;
    pick_grid(count, &rule, &GX, &GZ);
    rng rg = rng_seed(seed);
    double hx[HILLS], hz[HILLS], hw[HILLS], hh[HILLS];
    for (int k = 0; k < HILLS; k++) {
        hx[k] = rng_range(&rg, -1.0f, 1.0f);
        hz[k] = rng_range(&rg, -1.0f, 1.0f);
        hw[k] = rng_range(&rg, 0.15f, 0.55f);
        hh[k] = rng_range(&rg, -0.12f, 0.4f);
    }
    size_t nx = (size_t)GX + 1, nz = (size_t)GZ + 1;
    vec3 *v = malloc(nx * nz * sizeof *v);
    if (!v) { memset(m, 0, sizeof *m); return -1; }
    for (size_t i = 0; i < nx; i++) {
        double x = -1.0 + 2.0 * (double)i / (double)GX;
        for (size_t j = 0; j < nz; j++) {
            double z = -1.0 + 2.0 * (double)j / (double)GZ, y = 0.0;
            for (int k = 0; k < HILLS; k++) {
                double dx = x - hx[k], dz = z - hz[k];
                y += hh[k] * exp(-(dx * dx + dz * dz) / (hw[k] * hw[k]));
            }
            v[i * nz + j] = v3d(x, y, z);
        }
    }
    if (mesh_alloc(m, 2 * GX * GZ) != 0) { free(v); return -1; }
    uint32_t k = 0;
    for (size_t i = 0; i < GX; i++) {
        for (size_t j = 0; j < GZ; j++) {
            vec3 p00 = v[i * nz + j], p10 = v[(i + 1) * nz + j];
            vec3 p01 = v[i * nz + j + 1], p11 = v[(i + 1) * nz + j + 1];
            m->tris[k++] = make_tri(p00, p01, p11);
            m->tris[k++] = make_tri(p00, p11, p10);
        }
    }
    free(v);
    mesh_update_centroids(m);
    return 0;
}

/* --- the degenerate cases of the tests -------------------------------------------- */

/* One triangle in z = 0, whatever count and seed. */
int gen_single(mesh *m, uint32_t count, uint64_t seed)
{
    (void)count; (void)seed;
    if (mesh_alloc(m, 1) != 0) return -1;
    m->tris[0] = make_tri(v3(-0.5f, -0.5f, 0.0f), v3(0.5f, -0.5f, 0.0f), v3(0.0f, 0.5f, 0.0f));
    mesh_update_centroids(m);
    return 0;
}

int gen_empty(mesh *m, uint32_t count, uint64_t seed)
{
    (void)count; (void)seed;
    return mesh_alloc(m, 0);
}

/* count copies of one fixed (slanted) triangle; seed is ignored. */
int gen_identical(mesh *m, uint32_t count, uint64_t seed)
{
    (void)seed;
    if (mesh_alloc(m, count) != 0) return -1;
    tri t = make_tri(v3(-0.5f, -0.4f, 0.1f), v3(0.6f, -0.3f, -0.2f), v3(0.0f, 0.7f, 0.3f));
    for (uint32_t i = 0; i < count; i++) m->tris[i] = t;
    mesh_update_centroids(m);
    return 0;
}

/* count random triangles in the square [-1,1]^2 of the plane z = 0 (exactly 0.0f),
 * about 0.8 of the mean spacing across, so they overlap. */
int gen_coplanar(mesh *m, uint32_t count, uint64_t seed)
{
    if (mesh_alloc(m, count) != 0) return -1;
    if (count == 0) return 0;
    rng r = rng_seed(seed);
    float h = (float)(0.8 * pow((double)count, -0.5));
    if (h > 0.8f) h = 0.8f;
    float lim = 1.0f - h;
    for (uint32_t i = 0; i < count; i++) {
        float cx = rng_range(&r, -lim, lim), cy = rng_range(&r, -lim, lim);
        tri t;
        for (int attempt = 0; ; attempt++) {
            vec3 p[3];
            for (int k = 0; k < 3; k++) {
                float y = clamp1(cy + rng_range(&r, -h, h));     /* y, then x: see jitter */
                float x = clamp1(cx + rng_range(&r, -h, h));
                p[k] = v3(x, y, 0.0f);
            }
            t = make_tri(p[0], p[1], p[2]);
            if (tri_area2(t.v0, t.v1, t.v2) > 0.01 * (double)h * h || attempt == 8) break;
        }
        m->tris[i] = t;
    }
    mesh_update_centroids(m);
    return 0;
}
