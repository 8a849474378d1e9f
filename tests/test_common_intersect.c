/* test_common_intersect.c - the two ray/triangle tests and the robust slab test.
 * Loop tests run once per triangle test: _i indexes TESTS. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "test_common.h"
#include "common/brute.h"
#include "common/bvh.h"
#include "common/rng.h"
#include "common/scene.h"

#define COUNT(a) (sizeof (a) / sizeof (a)[0])

static const tri_test TESTS[2] = { TRI_MOLLER, TRI_WATERTIGHT };

/* --- helpers --------------------------------------------------------------------- */

static tri mk_tri(vec3 a, vec3 b, vec3 c) { tri t = { a, b, c }; return t; }

/* The vector with component k = c and the next two (cyclically) = a, b. */
static vec3 perm(int k, float a, float b, float c)
{
    float p[3];
    p[k] = c; p[(k + 1) % 3] = a; p[(k + 2) % 3] = b;
    return v3(p[0], p[1], p[2]);
}

static int shoot(tri_test test, vec3 o, vec3 d, const tri *t, hit *h)
{
    ray r = ray_make(o, d);
    *h = hit_none(INFINITY);
    return tri_intersect(test, &r, t, 0, h);
}

static int judge_ray(const mesh *m, vec3 o, vec3 d, hit h);
static int same_hit(hit a, hit b) { return memcmp(&a, &b, sizeof a) == 0; }

/* Random values are drawn one per statement: the order of evaluation of function
 * arguments is unspecified, and the data must not depend on the compiler. */
static vec3 rand_box(rng *g, float lo, float hi)
{
    float x = rng_range(g, lo, hi), y = rng_range(g, lo, hi), z = rng_range(g, lo, hi);
    return v3(x, y, z);
}

static vec3 rand_unit(rng *g)
{
    for (;;) {
        vec3 p = rand_box(g, -1, 1);
        float l = v3_length(p);
        if (l > 0.1f && l <= 1.0f) return v3_scale(p, 1.0f / l);
    }
}

/* A random direction times a random length in [lo, hi). */
static vec3 rand_offset(rng *g, float lo, float hi)
{
    vec3 u = rand_unit(g);
    return v3_scale(u, rng_range(g, lo, hi));
}

/* Zero area, exactly: the float differences and their products are exact in double. */
static int zero_area(const tri *t)
{
    double e[3] = { (double)t->v1.x - t->v0.x, (double)t->v1.y - t->v0.y, (double)t->v1.z - t->v0.z };
    double f[3] = { (double)t->v2.x - t->v0.x, (double)t->v2.y - t->v0.y, (double)t->v2.z - t->v0.z };
    return e[1] * f[2] == e[2] * f[1] && e[2] * f[0] == e[0] * f[2] && e[0] * f[1] == e[1] * f[0];
}

/* In the plane k = 5s: v0, v1 = v0 + 4 e_a, v2 = v0 + 4 e_b. The point (1, 2) of
 * that plane has u = 1/4 (the weight of v1) and v = 1/2 (the weight of v2). */
static tri axis_tri(int k, float s) { return mk_tri(perm(k, 0, 0, 5 * s), perm(k, 4, 0, 5 * s), perm(k, 0, 4, 5 * s)); }

/* --- triangle tests: the contract --------------------------------------------------- */

START_TEST(test_tri_plain_hit)
{
    tri_test test = TESTS[_i];
    for (int k = 0; k < 3; k++)           /* every dominant axis, both directions */
        for (float s = -1; s <= 1; s += 2) {
            tri t = axis_tri(k, s);
            hit h;
            ck_assert_msg(shoot(test, perm(k, 1, 2, 0), perm(k, 0, 0, s), &t, &h), "%s k=%d s=%g", tri_test_name(test), k, s);
            ck_assert_uint_eq(h.prim, 0);
            ck_assert_float_eq(h.t, 5.0f);   /* every step is exact here */
            ck_assert_float_eq(h.u, 0.25f);
            ck_assert_float_eq(h.v, 0.5f);
            /* Oblique, not normalised: from (0, 2.5, 3s) along (0.5, -0.25, s) to (1, 2, 5s) at t = 2. */
            ck_assert(shoot(test, perm(k, 0, 2.5f, 3 * s), perm(k, 0.5f, -0.25f, s), &t, &h));
            ck_assert_float_eq_tol(h.t, 2.0f, 1e-6f);
            ck_assert_float_eq_tol(h.u, 0.25f, 1e-6f);
            ck_assert_float_eq_tol(h.v, 0.5f, 1e-6f);
        }
}
END_TEST

START_TEST(test_tri_miss_beside)
{
    tri_test test = TESTS[_i];
    const float pts[][2] = { { 3, 3 }, { -0.5f, 1 }, { 1, -0.5f }, { 2.01f, 2.01f }, { 10, 0 }, { -1e-3f, -1e-3f } };
    for (int k = 0; k < 3; k++)
        for (size_t p = 0; p < COUNT(pts); p++) {
            tri t = axis_tri(k, 1);
            hit h;
            ck_assert_msg(!shoot(test, perm(k, pts[p][0], pts[p][1], 0), perm(k, 0, 0, 1), &t, &h),
                          "%s k=%d point %zu", tri_test_name(test), k, p);
            ck_assert(same_hit(h, hit_none(INFINITY)));
        }
}
END_TEST

START_TEST(test_tri_back_side)
{
    tri_test test = TESTS[_i];
    tri t = axis_tri(2, 1), flipped = mk_tri(t.v0, t.v2, t.v1);
    hit h;
    ck_assert(shoot(test, v3(1, 2, 10), v3(0, 0, -1), &t, &h));   /* from above, going down */
    ck_assert(h.t == 5.0f && h.u == 0.25f && h.v == 0.5f);
    ck_assert(shoot(test, v3(1, 2, 0), v3(0, 0, 1), &flipped, &h));   /* other winding: u, v swap */
    ck_assert(h.t == 5.0f && h.u == 0.5f && h.v == 0.25f);
    ck_assert(shoot(test, v3(1, 2, 10), v3(0, 0, -1), &flipped, &h));
    ck_assert(h.t == 5.0f && h.u == 0.5f && h.v == 0.25f);
}
END_TEST

/* Accepted t is in (RAY_TMIN, h.t]: beyond h.t, behind the origin and at 0 reject. */
START_TEST(test_tri_t_range)
{
    tri_test test = TESTS[_i];
    tri t = axis_tri(2, 1);
    ray r = ray_make(v3(1, 2, 0), v3(0, 0, 1));
    const float shorter[] = { 4.999f, nextafterf(5.0f, 0.0f), 1.0f, 0.0f };
    for (size_t i = 0; i < COUNT(shorter); i++) {
        hit h = hit_none(shorter[i]);
        ck_assert_msg(!tri_intersect(test, &r, &t, 0, &h), "%s tmax %a", tri_test_name(test), shorter[i]);
        ck_assert(same_hit(h, hit_none(shorter[i])));
    }
    hit h = hit_none(5.0f);   /* t == h.t is accepted */
    ck_assert(tri_intersect(test, &r, &t, 0, &h) && h.t == 5.0f);
    ck_assert(!shoot(test, v3(1, 2, 10), v3(0, 0, 1), &t, &h));            /* t = -5 */
    ck_assert(!shoot(test, v3(1, 2, 5), v3(0, 0, 1), &t, &h));             /* t = 0: origin on it */
    ck_assert(!shoot(test, v3(1, 2, 5), v3(0.3f, -0.2f, -1), &t, &h));
    ck_assert(same_hit(h, hit_none(INFINITY)));
}
END_TEST

START_TEST(test_tri_tie_rule)
{
    tri_test test = TESTS[_i];
    tri a = axis_tri(2, 1);
    tri b = mk_tri(v3(-1, -1, 5), v3(5, -1, 5), v3(-1, 5, 5));   /* coplanar, other (u, v) */
    ray r = ray_make(v3(1, 2, 0), v3(0, 0, 1));
    hit h = hit_none(INFINITY);
    ck_assert(tri_intersect(test, &r, &a, 5, &h));
    ck_assert(!tri_intersect(test, &r, &a, 5, &h));   /* same prim, same t */
    ck_assert(!tri_intersect(test, &r, &b, 7, &h));   /* same t, higher index */
    ck_assert(h.prim == 5 && h.u == 0.25f);
    ck_assert(tri_intersect(test, &r, &b, 3, &h));    /* same t, lower index wins */
    ck_assert(h.prim == 3 && h.t == 5.0f);
    ck_assert_float_eq_tol(h.u, 1.0f / 3.0f, 1e-6f);
    ck_assert_float_eq_tol(h.v, 0.5f, 1e-6f);
}
END_TEST

START_TEST(test_tri_degenerate)
{
    tri_test test = TESTS[_i];
    const tri bad[] = {
        mk_tri(v3(1, 1, 5), v3(1, 1, 5), v3(1, 1, 5)),            /* a point */
        mk_tri(v3(0, 0, 5), v3(1, 1, 5), v3(2, 2, 5)),            /* collinear */
        mk_tri(v3(0, 0, 5), v3(2, 2, 5), v3(1, 1, 5)),
        mk_tri(v3(0, 0, 5), v3(2, 2, 7), v3(1, 1, 6)),            /* collinear, oblique */
        mk_tri(v3(0, 0, 5), v3(0, 0, 5), v3(2, 2, 5)),            /* two equal vertices */
        mk_tri(v3(2, 2, 5), v3(0, 0, 5), v3(2, 2, 5)),
    };
    const vec3 dirs[] = { v3(0, 0, 1), v3(0.25f, 0.25f, 1), v3(1, 0, 0.5f), v3(-1, 1, 2), v3(0, 1, 0) };
    for (size_t i = 0; i < COUNT(bad); i++)
        for (size_t j = 0; j < COUNT(dirs); j++) {
            vec3 aims[2] = { bad[i].v1, v3(1, 1, 5) };   /* an end point, the middle */
            for (int a = 0; a < 2; a++) {
                hit h;
                ck_assert_msg(!shoot(test, v3_sub(aims[a], v3_scale(dirs[j], 3)), dirs[j], &bad[i], &h),
                              "%s degenerate %zu dir %zu aim %d", tri_test_name(test), i, j, a);
                ck_assert(same_hit(h, hit_none(INFINITY)));
            }
        }
}
END_TEST

/* Random collinear triangles (three points of a line parallel to an axis), hit by
 * random rays aimed at a point of that line. */
START_TEST(test_tri_degenerate_random)
{
    tri_test test = TESTS[_i];
    rng g = rng_seed(31);
    int hits = 0;
    tri bad = axis_tri(0, 1);
    vec3 bo = v3(0, 0, 0), bd = v3(0, 0, 0);
    for (int i = 0; i < 20000; i++) {
        int k = i % 3;
        float x = rng_range(&g, -20, 20), y = rng_range(&g, -20, 20), c[3];   /* sequenced */
        for (int v = 0; v < 3; v++) c[v] = rng_range(&g, -20, 20);
        tri t = mk_tri(perm(k, x, y, c[0]), perm(k, x, y, c[1]), perm(k, x, y, c[2]));
        ck_assert(zero_area(&t));
        vec3 target = perm(k, x, y, f_min(c[0], c[1]) + (f_max(c[0], c[1]) - f_min(c[0], c[1])) * rng_float(&g));
        vec3 o = v3_add(target, rand_offset(&g, 0.1f, 50));
        hit h;
        if (shoot(test, o, v3_sub(target, o), &t, &h) && hits++ == 0) { bad = t; bo = o; bd = v3_sub(target, o); }
    }
    ck_assert_msg(hits == 0, "%s hit %d of 20000 collinear triangles; first:\n tri (%a %a %a) (%a %a %a) (%a %a %a)\n"
                  " o (%a %a %a) d (%a %a %a)", tri_test_name(test), hits, bad.v0.x, bad.v0.y, bad.v0.z,
                  bad.v1.x, bad.v1.y, bad.v1.z, bad.v2.x, bad.v2.y, bad.v2.z, bo.x, bo.y, bo.z, bd.x, bd.y, bd.z);
}
END_TEST

START_TEST(test_tri_in_plane)
{
    tri_test test = TESTS[_i];
    tri t = mk_tri(v3(0, 0, 0), v3(1, 0, 0), v3(0, 1, 0));
    /* Rays in its plane z = 0: through the inside, along edges, from a point inside. */
    const vec3 o[] = { v3(-1, 0.25f, 0), v3(-1, -1.25f, 0), v3(-1, 0, 0), v3(0, -1, 0), v3(2, -1, 0), v3(0.25f, 0.25f, 0) };
    const vec3 d[] = { v3(1, 0, 0), v3(1, 1, 0), v3(1, 0, 0), v3(0, 1, 0), v3(-1, 1, 0), v3(1, 0.5f, 0) };
    for (size_t i = 0; i < COUNT(o); i++) {
        hit h;
        ck_assert_msg(!shoot(test, o[i], d[i], &t, &h), "%s in-plane ray %zu", tri_test_name(test), i);
        ck_assert(same_hit(h, hit_none(INFINITY)));   /* in particular, no NaN */
    }
}
END_TEST

START_TEST(test_tri_nan_direction)
{
    tri_test test = TESTS[_i];
    tri t = axis_tri(2, 1);
    const vec3 d[] = { v3(NAN, 0, 1), v3(0, NAN, 1), v3(0, 0, NAN), v3(1, NAN, 0.5f), v3(NAN, 1, 0), v3(NAN, NAN, NAN) };
    const hit before = { 100.0f, 0.125f, 0.25f, 9 };
    for (size_t i = 0; i < COUNT(d); i++) {
        ray r = ray_make(v3(1, 2, 0), d[i]);
        hit h = before;
        ck_assert_msg(!tri_intersect(test, &r, &t, 0, &h), "%s NaN direction %zu", tri_test_name(test), i);
        ck_assert(same_hit(h, before));
    }
}
END_TEST

/* Scaling vertices and origin by s scales t by s: no absolute epsilon anywhere. */
START_TEST(test_tri_scale)
{
    tri_test test = TESTS[_i];
    tri t1 = mk_tri(v3(0.1f, 0.2f, 1.0f), v3(1.3f, 0.1f, 1.2f), v3(0.2f, 1.1f, 0.9f));
    const vec3 o1 = v3(0.3f, 0.3f, -1.0f), d = v3(0.05f, 0.02f, 1.0f);
    mesh m = { &t1, NULL, 1 };   /* brute_intersect_double reads only tris */
    const double od[3] = { o1.x, o1.y, o1.z }, dd[3] = { d.x, d.y, d.z };
    double tref = brute_intersect_double(&m, od, dd, INFINITY).t;
    const float scales[] = { 1e-36f, 1e-30f, 1e-25f, 1e-20f, 1e-17f, 1e-15f, 1e-12f, 1e-9f, 1e-6f, 1e-3f, 1.0f,
                             1e3f, 1e6f, 1e9f, 1e12f, 1e15f, 1e20f, 1e25f, 1e30f, 1e36f };
    char bad[512] = "";
    for (size_t i = 0; i < COUNT(scales); i++) {
        float s = scales[i];
        tri t = mk_tri(v3_scale(t1.v0, s), v3_scale(t1.v1, s), v3_scale(t1.v2, s));
        hit h;
        int got = shoot(test, v3_scale(o1, s), d, &t, &h);
        if (!got || !(fabs(h.t / ((double)s * tref) - 1.0) < 1e-5))
            snprintf(bad + strlen(bad), sizeof bad - strlen(bad), " %g (%s)", s, got ? "wrong t" : "missed");
    }
    ck_assert_msg(bad[0] == '\0', "%s fails at scales%s", tri_test_name(test), bad);
}
END_TEST

/* Grazing rays (0.001 rad from the plane) from 1000 away, aimed in double 5 to 60
 * float units outside an edge of a random triangle about 1 across. Rounding the
 * origin and direction to float moves the crossing by up to ~1000 units here, so the
 * float rays land on both sides of the edge (about a third cross inside, a quarter
 * stay 5 to 60 units outside); on every one of them, no answer may be one that
 * brute_judge calls wrong. Before Moller-Trumbore handed its near-edge decisions to
 * double (ray.c, MT_ERR), it gave 30 such answers on these 20,000 rays; the
 * watertight test none. */
START_TEST(test_tri_near_edge)
{
    tri_test test = TESTS[_i];
    rng g = rng_seed(11);
    int wrong = 0, rays = 0;
    while (rays < 20000) {
        vec3 c = rand_box(&g, -1, 1), a = rand_box(&g, -1, 1), b = rand_box(&g, -1, 1), e = rand_box(&g, -1, 1);
        tri t = mk_tri(v3_add(c, a), v3_add(c, b), v3_add(c, e));
        double e1[3], e2[3], n[3], out[3];
        d3_sub(e1, t.v1, t.v0);
        d3_sub(e2, t.v2, t.v0);
        d3_cross(n, e1, e2);
        double nl = sqrt(d3_dot(n, n)), l1 = sqrt(d3_dot(e1, e1));
        if (nl < 1e-3) continue;
        /* out: in the plane, across the edge v0 v1, away from v2. */
        d3_cross(out, e1, n);
        double ol = sqrt(d3_dot(out, out));
        if (d3_dot(out, e2) > 0) ol = -ol;
        double along = rng_range(&g, 0.05f, 0.95f), beyond = ldexp(rng_range(&g, 5, 60) * 1003.0, -24);
        double phi = rng_range(&g, 0, 6.2831853f), grazing = 0.001, p[3], dir[3], u[3], w[3];
        for (int k = 0; k < 3; k++) {
            p[k] = (double)v3_axis(t.v0, k) + along * e1[k] + beyond * out[k] / ol;
            u[k] = e1[k] / l1;
            n[k] /= nl;
        }
        d3_cross(w, n, u);
        for (int k = 0; k < 3; k++)
            dir[k] = cos(grazing) * (cos(phi) * u[k] + sin(phi) * w[k]) + sin(grazing) * n[k];
        vec3 o = v3((float)(p[0] - 1000 * dir[0]), (float)(p[1] - 1000 * dir[1]), (float)(p[2] - 1000 * dir[2]));
        vec3 d = v3((float)dir[0], (float)dir[1], (float)dir[2]);
        mesh m = { &t, NULL, 1 };
        hit h;
        shoot(test, o, d, &t, &h);
        wrong += judge_ray(&m, o, d, h) == JUDGE_WRONG;
        rays++;
    }
    ck_assert_msg(wrong == 0, "%s: %d of %d rays outside an edge judged wrong", tri_test_name(test), wrong, rays);
}
END_TEST

/* Needles (v2 within 1e-7 to 1e-2 of the size from v1) and slivers (v2 that close
 * to the edge v0 v1), 1e-3 to 1e3 across and up to 1e6 from the origin, with rays
 * from random directions, some grazing, aimed at points just inside an edge (some
 * near a vertex): 2 to 40 float units inside it. A refusal may be wrong there too: the float
 * barycentrics of a needle carry errors far larger than det, and Moller-Trumbore,
 * whose refusals stood without a check of their error bound, missed 283 of these
 * 100,000 rays (the watertight test none). brute_judge calls none wrong now. */
START_TEST(test_tri_needles_and_slivers)
{
    tri_test test = TESTS[_i];
    static const float sizes[] = { 1e-3f, 1.0f, 1e3f }, offsets[] = { 0.0f, 1e3f, 1e6f };
    rng g = rng_seed(23);
    int wrong = 0, rays = 0;
    while (rays < 100000) {
        float size = sizes[rng_u32(&g) % COUNT(sizes)], off = offsets[rng_u32(&g) % COUNT(offsets)];
        vec3 c = v3_scale(rand_unit(&g), off);
        vec3 a = v3_add(c, v3_scale(rand_box(&g, -1, 1), size)), b = v3_add(c, v3_scale(rand_box(&g, -1, 1), size));
        double eta = exp(rng_range(&g, (float)log(1e-7), (float)log(1e-2)));
        vec3 base = rng_u32(&g) & 1 ? b : v3_add(a, v3_scale(v3_sub(b, a), rng_range(&g, 0.1f, 0.9f)));
        tri t = mk_tri(a, b, v3_add(base, v3_scale(rand_box(&g, -1, 1), (float)(eta * size))));
        if (zero_area(&t)) continue;
        /* A point on one of the three edges, moved inside by a few float units. */
        const vec3 *v[3] = { &t.v0, &t.v1, &t.v2 };
        int i0 = (int)(rng_u32(&g) % 3);
        double p0[3], e[3], f[3], n[3], in[3], q[3];
        for (int k = 0; k < 3; k++) {
            p0[k] = v3_axis(*v[i0], k);
            e[k] = (double)v3_axis(*v[(i0 + 1) % 3], k) - p0[k];
            f[k] = (double)v3_axis(*v[(i0 + 2) % 3], k) - p0[k];
        }
        d3_cross(n, e, f);
        d3_cross(in, n, e);                      /* in the plane, across the edge, towards the third vertex */
        double inl = sqrt(d3_dot(in, in)), unit = ldexp(fmax(fabs((double)off), (double)size), -24);
        /* Along the edge: anywhere, or near either end (a vertex). */
        int where = (int)(rng_u32(&g) % 4);
        double near_end = exp(rng_range(&g, (float)log(1e-6), (float)log(1e-2)));
        double along = where == 0 ? near_end : where == 1 ? 1.0 - near_end : rng_range(&g, 0.05f, 0.95f);
        double inside = rng_range(&g, 2.0f, 40.0f) * unit;
        for (int k = 0; k < 3; k++) q[k] = p0[k] + along * e[k] + inside * in[k] / inl;
        vec3 d = rand_unit(&g);
        if (rng_u32(&g) % 2 == 0) {              /* grazing: 1e-4 to 0.3 radians off the plane */
            double nl = sqrt(d3_dot(n, n)), dn = v3_dot(d, v3((float)(n[0] / nl), (float)(n[1] / nl), (float)(n[2] / nl)));
            double tilt = exp(rng_range(&g, (float)log(1e-4), (float)log(0.3)));
            vec3 flat = v3_sub(d, v3_scale(v3((float)(n[0] / nl), (float)(n[1] / nl), (float)(n[2] / nl)), (float)dn));
            d = v3_add(v3_scale(flat, 1.0f / v3_length(flat)),
                       v3_scale(v3((float)(n[0] / nl), (float)(n[1] / nl), (float)(n[2] / nl)), (float)tilt));
        }
        float dist = size * rng_range(&g, 0.5f, 20.0f);
        vec3 o = v3((float)(q[0] - dist * d.x), (float)(q[1] - dist * d.y), (float)(q[2] - dist * d.z));
        mesh m = { &t, NULL, 1 };
        hit h;
        shoot(test, o, d, &t, &h);
        wrong += judge_ray(&m, o, d, h) == JUDGE_WRONG;
        rays++;
    }
    /* A review's triangle 1e-19 across, hit by a direction of magnitude 2^60: s x e1
     * is about 1e-42, in the subnormals, while det is not, and the relative bounds
     * alone called a refusal well inside the triangle certain. */
    {
        tri t = mk_tri(v3(-0x1.bb3318p-69f, 0x1.2b30f4p-67f, 0x1.75af3ep-68f),
                       v3(0x1.8d1d74p-68f, 0x1.5ec7e6p-68f, -0x1.6e06p-67f),
                       v3(0x1.90f1bep-68f, 0x1.5fa9ep-68f, -0x1.6d4bd2p-67f));
        vec3 o = v3(0x1.7c8498p-68f, 0x1.6221b4p-68f, -0x1.6f6fc6p-67f);
        vec3 d = v3(0x1.eed0e8p+59f, -0x1.8ee92cp+57f, 0x1.570e4p+57f);
        mesh m = { &t, NULL, 1 };
        hit h;
        shoot(test, o, d, &t, &h);
        ck_assert_msg(judge_ray(&m, o, d, h) != JUDGE_WRONG, "%s: the subnormal case judged wrong (prim %u)",
                      tri_test_name(test), h.prim);
        ck_assert_uint_eq(h.prim, 0);
    }
    ck_assert_msg(wrong == 0, "%s: %d of %d rays at needles and slivers judged wrong", tri_test_name(test), wrong, rays);
}
END_TEST

/* Moller-Trumbore's contract (common/ray.c): where a float decision lies within its
 * error bound, double precision decides. So on rays whose answer is certain in
 * double, the float test gives the double answer, also where float alone would
 * not: at points inside an edge by less than float's error, and on rays so nearly
 * parallel to the plane that det's float sign cannot be trusted. The reference is
 * Moller-Trumbore in double on the same float inputs, whose every difference and
 * product of floats is exact or rounds once; a ray on which one of its four signs
 * (det, u, v, 1 - u - v) or t's is within 2^-40 of that value's sum of magnitudes
 * is left out. Most of these rays lie within brute_judge's grazing band, where it
 * accepts either answer. The counts are printed: how many rays float alone got
 * wrong, which the bounds must send to double. */
typedef struct { int hit, certain; } mt_reference;

static mt_reference mt_double_reference(vec3 o, vec3 dv, const tri *t)
{
    double e1[3], e2[3], s[3], p[3], q[3], d[3] = { dv.x, dv.y, dv.z };
    d3_sub(e1, t->v1, t->v0);
    d3_sub(e2, t->v2, t->v0);
    d3_sub(s, o, t->v0);
    d3_cross(p, d, e2);
    d3_cross(q, s, e1);
    double pa[3], qa[3];
    for (int k = 0; k < 3; k++) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        pa[k] = fabs(d[a] * e2[b]) + fabs(d[b] * e2[a]);
        qa[k] = fabs(s[a] * e1[b]) + fabs(s[b] * e1[a]);
    }
    double det = d3_dot(e1, p), un = d3_dot(s, p), vn = d3_dot(d, q), tn = d3_dot(e2, q), wn = det - un - vn;
    double mdet = 0, mu = 0, mv = 0, mt = 0;
    for (int k = 0; k < 3; k++) {
        mdet += fabs(e1[k]) * pa[k]; mu += fabs(s[k]) * pa[k];
        mv += fabs(d[k]) * qa[k];    mt += fabs(e2[k]) * qa[k];
    }
    const double rel = 0x1p-40;
    mt_reference r;
    r.certain = fabs(det) > rel * mdet && fabs(un) > rel * mu && fabs(vn) > rel * mv &&
                fabs(wn) > rel * (mdet + mu + mv) && fabs(tn) > rel * mt;
    double sg = det < 0 ? -1.0 : 1.0;
    r.hit = sg * un > 0 && sg * vn > 0 && sg * wn > 0 && sg * tn > 0;
    return r;
}

START_TEST(test_moller_defers_within_bound)
{
    static const float sizes[] = { 1e-3f, 1.0f, 1e3f }, offsets[] = { 0.0f, 1e3f, 1e6f };
    rng g = rng_seed(31);
    int rays[2] = { 0, 0 }, hits[2] = { 0, 0 }, disagree[2] = { 0, 0 }, float_wrong[2] = { 0, 0 };
    for (int tries = 0; rays[0] + rays[1] < 60000 && tries < 200000; tries++) {
        int family = tries & 1;          /* 0: just inside an edge; 1: nearly parallel */
        float size = sizes[rng_u32(&g) % COUNT(sizes)], off = offsets[rng_u32(&g) % COUNT(offsets)];
        vec3 c = v3_scale(rand_unit(&g), off);
        vec3 a = v3_add(c, v3_scale(rand_box(&g, -1, 1), size)), b = v3_add(c, v3_scale(rand_box(&g, -1, 1), size));
        vec3 third = v3_add(c, v3_scale(rand_box(&g, -1, 1), size));
        if (rng_u32(&g) % 2) {            /* a needle or a sliver, as above */
            double eta = exp(rng_range(&g, (float)log(1e-6), (float)log(1e-2)));
            vec3 base = rng_u32(&g) & 1 ? b : v3_add(a, v3_scale(v3_sub(b, a), rng_range(&g, 0.1f, 0.9f)));
            third = v3_add(base, v3_scale(rand_box(&g, -1, 1), (float)(eta * size)));
        }
        tri t = mk_tri(a, b, third);
        /* Nearly parallel rays start near v0, placed at 0: there an origin's float
         * rounding is tiny against the triangle, and so is its height over the plane. */
        if (family == 1) t = mk_tri(v3(0, 0, 0), v3_sub(t.v1, t.v0), v3_sub(t.v2, t.v0));
        if (zero_area(&t)) continue;
        const vec3 *v[3] = { &t.v0, &t.v1, &t.v2 };
        double e1[3], e2[3], n[3];
        d3_sub(e1, t.v1, t.v0);
        d3_sub(e2, t.v2, t.v0);
        d3_cross(n, e1, e2);
        double nl = sqrt(d3_dot(n, n));
        vec3 d, o;
        if (family == 0) {
            /* A point inside one of the three edges by 2^-12 to 4 float units, and a
             * direction at least 0.2 (in cosine) off the plane. */
            int i0 = (int)(rng_u32(&g) % 3);
            double in[3], e[3], x[3];
            for (int k = 0; k < 3; k++) {
                x[k] = v3_axis(*v[i0], k);
                e[k] = (double)v3_axis(*v[(i0 + 1) % 3], k) - x[k];
            }
            d3_cross(in, n, e);
            double inl = sqrt(d3_dot(in, in)), unit = ldexp(fmax(fabs((double)off), (double)size), -24);
            double along = rng_range(&g, 0.02f, 0.98f), inside = ldexp(1.0, -12 + (int)(rng_u32(&g) % 15)) * unit;
            for (int k = 0; k < 3; k++) x[k] += along * e[k] + inside * in[k] / inl;
            d = rand_unit(&g);
            if (fabs(v3_dot(d, v3((float)(n[0] / nl), (float)(n[1] / nl), (float)(n[2] / nl)))) < 0.2) continue;
            float dist = size * rng_range(&g, 0.5f, 20.0f);
            o = v3((float)(x[0] - dist * d.x), (float)(x[1] - dist * d.y), (float)(x[2] - dist * d.z));
        } else {
            /* An origin near v0 and near the plane, and a direction in the plane but
             * for a tilt of 2^-30 to 2^-16 radians: det is then mostly within its
             * bound (about three rays in four, for seed 31). The
             * float roundings of o and d move where the ray crosses the plane, so some
             * of these rays hit and some miss, in float and in double alike. */
            double in[3], w = rng_range(&g, 0.1f, 0.8f);
            if (rng_u32(&g) % 2)        /* along the edge v0 v2 (u near 0): s . p's sign is in doubt too */
                w = exp(rng_range(&g, (float)log(1e-9), (float)log(1e-4)));
            for (int k = 0; k < 3; k++) in[k] = w * e1[k] + (1.0 - w) * e2[k];   /* towards the far edge */
            double inl = sqrt(d3_dot(in, in)), tilt = ldexp(1.0, -30 + (int)(rng_u32(&g) % 15));
            double side = rng_u32(&g) & 1 ? 1.0 : -1.0, start = exp(rng_range(&g, (float)log(1e-4), (float)log(0.05)));
            double dd[3];
            for (int k = 0; k < 3; k++) dd[k] = in[k] / inl - side * tilt * n[k] / nl;
            d = v3((float)dd[0], (float)dd[1], (float)dd[2]);
            /* Start a little way in from v0, as far off the plane as the tilt takes
             * back over 0.2 to 0.6 of `in`. */
            double h = side * tilt * inl * rng_range(&g, 0.2f, 0.6f);
            o = v3((float)(v3_axis(t.v0, 0) + start * in[0] + h * n[0] / nl),
                   (float)(v3_axis(t.v0, 1) + start * in[1] + h * n[1] / nl),
                   (float)(v3_axis(t.v0, 2) + start * in[2] + h * n[2] / nl));
        }
        mt_reference ref = mt_double_reference(o, d, &t);
        if (!ref.certain) continue;
        /* What float alone decides: every sign as computed, no bound. */
        {
            vec3 e1 = v3_sub(t.v1, t.v0), e2 = v3_sub(t.v2, t.v0), p = v3_cross(d, e2), s = v3_sub(o, t.v0);
            vec3 q = v3_cross(s, e1);
            float det = v3_dot(e1, p), sg = det < 0 ? -1.0f : 1.0f, us = sg * v3_dot(s, p), vs = sg * v3_dot(d, q);
            int inside = us >= 0 && vs >= 0 && us + vs <= sg * det && sg * v3_dot(e2, q) > 0;
            float_wrong[family] += inside != ref.hit;
        }
        hit h;
        int got = shoot(TRI_MOLLER, o, d, &t, &h);
        rays[family]++;
        hits[family] += ref.hit;
        if (got != ref.hit && disagree[0] + disagree[1] < 5)
            fprintf(stderr, "moller %s double: o (%a, %a, %a) d (%a, %a, %a) tri (%a, %a, %a) (%a, %a, %a) (%a, %a, %a)\n",
                    got ? "hits where" : "misses where", o.x, o.y, o.z, d.x, d.y, d.z, t.v0.x, t.v0.y, t.v0.z,
                    t.v1.x, t.v1.y, t.v1.z, t.v2.x, t.v2.y, t.v2.z);
        disagree[family] += got != ref.hit;
    }
    /* A review's two cases (helper-44): p = d x e2 is subnormal on the axis of e1,
     * which is 2^113 or 2^116 long, so det's rounding was beyond its relative bound, and
     * float refused a hit (u 0.9968, v 4.5e-9) and accepted a miss (w -2.1e-5). */
    {
        static const struct { vec3 o, d, v1, v2; int hit; } cases[2] = {
            { { 0x1.365846p-29f, 0x1.03df68p+14f, 0x1.bcc3c2p-29f }, { 0x1.b4p-142f, 1.0f, 0x1.dcp-142f },
              { 0, 0x1p+113f, 0 }, { 0x1.365846p+0f, 0x1.b9d628p-1f, 0x1.7ef488p+0f }, 1 },
            { { 0x1.2a78ccp-32f, 0x1.e3297p+26f, -0x1.133d0ep-27f }, { 0x1.458p-139f, 1.0f, 0x1.478p-139f },
              { 0, 0x1p+116f, 0 }, { 0x1.2a78ccp-1f, 0x1.11711cp-1f, 0x1.1c0602p-1f }, 0 } };
        for (int i = 0; i < 2; i++) {
            tri t = mk_tri(v3(0, 0, 0), cases[i].v1, cases[i].v2);
            mt_reference ref = mt_double_reference(cases[i].o, cases[i].d, &t);
            ck_assert_msg(ref.certain && ref.hit == cases[i].hit, "case %d: the reference itself is in doubt", i);
            hit h;
            ck_assert_msg(shoot(TRI_MOLLER, cases[i].o, cases[i].d, &t, &h) == cases[i].hit,
                          "moller: subnormal p, case %d: %s", i, cases[i].hit ? "hit refused" : "miss accepted");
        }
    }
    printf("moller within its bounds: near edges %d rays (%d hits), float alone wrong on %d; nearly parallel %d "
           "rays (%d hits), float alone wrong on %d\n", rays[0], hits[0], float_wrong[0], rays[1], hits[1], float_wrong[1]);
    ck_assert_int_ge(rays[0], 20000);
    ck_assert_int_ge(rays[1], 20000);
    ck_assert_int_ge(hits[1], 1000);
    ck_assert_int_ge(float_wrong[0], 1000);        /* the rays reach where the bounds matter */
    ck_assert_int_ge(float_wrong[1], 100);
    ck_assert_msg(disagree[0] == 0 && disagree[1] == 0, "moller differs from double on %d rays near edges and %d nearly parallel",
                  disagree[0], disagree[1]);
}
END_TEST

/* --- watertightness --------------------------------------------------------------- */

typedef struct { int rays, wt_miss, mt_miss; } leaks;

static void shoot_mesh(const mesh *m, vec3 o, vec3 target, leaks *c)
{
    ray r = ray_make(o, v3_sub(target, o));
    hit hw = hit_none(INFINITY), hm = hit_none(INFINITY);
    brute_intersect(m, &r, TRI_WATERTIGHT, &hw);
    brute_intersect(m, &r, TRI_MOLLER, &hm);
    c->rays++;
    c->wt_miss += hw.prim == NO_HIT;
    c->mt_miss += hm.prim == NO_HIT;
    ck_assert(hw.prim == NO_HIT || (hw.t > 0.0f && isfinite(hw.t)));
}

#define GRID 20
/* Dyadic values j * 2^-s, |j| <= k: sums and midpoints of them stay exact in float. */
static float dyadic(rng *g, int k, int s) { return ldexpf((float)((int)(rng_u32(g) % (2u * k + 1)) - k), -s); }
static vec3 rand_dyadic(rng *g, int k, int s)
{
    float x = dyadic(g, k, s), y = dyadic(g, k, s), z = dyadic(g, k, s);
    return v3(x, y, z);
}

/* A tilted, translated GRID x GRID grid of quads (two triangles each, every vertex
 * computed once); rays aimed at interior vertices and at midpoints and random points
 * of interior edges. _i = 0: random floats, aim points computed in float. _i = 1:
 * dyadic vertices, aim points and origins, so that every ray passes exactly through
 * its edge point or vertex (d = target - o is exact). */
START_TEST(test_watertight_grid)
{
    const int exact = _i;
    rng g = rng_seed(2013 + (uint64_t)_i);
    vec3 a, b, off;
    if (exact) {
        a = rand_dyadic(&g, 16, 6);
        b = rand_dyadic(&g, 16, 6);
        a.x = b.y = 0.25f;
        off = rand_dyadic(&g, 1024, 4);
    } else {
        vec3 n0 = rand_unit(&g);
        float cell = rng_range(&g, 0.1f, 2.0f);
        a = v3_normalize(v3_cross(n0, v3(0.3f, 1, 0.1f)));
        b = v3_scale(v3_cross(n0, a), cell);
        a = v3_scale(a, cell);
        off = rand_box(&g, -100, 100);
    }
    vec3 n = v3_normalize(v3_cross(a, b));
    static vec3 p[GRID + 1][GRID + 1];
    static tri t[2 * GRID * GRID];
    for (int i = 0; i <= GRID; i++)
        for (int j = 0; j <= GRID; j++) p[i][j] = v3_add(off, v3_add(v3_scale(a, (float)i), v3_scale(b, (float)j)));
    uint32_t nt = 0;
    for (int i = 0; i < GRID; i++)
        for (int j = 0; j < GRID; j++) {
            t[nt++] = mk_tri(p[i][j], p[i + 1][j], p[i + 1][j + 1]);
            t[nt++] = mk_tri(p[i][j], p[i + 1][j + 1], p[i][j + 1]);
        }
    mesh m = { t, NULL, nt };   /* brute_intersect reads only tris */
    leaks c = { 0, 0, 0 };
    for (int i = 0; i <= GRID; i++)
        for (int j = 0; j <= GRID; j++) {
            vec3 ends[3], targets[13];   /* interior edges from (i, j): right, up, diagonal */
            int ne = 0, nx = 0;
            if (i < GRID && j > 0 && j < GRID) ends[ne++] = p[i + 1][j];
            if (j < GRID && i > 0 && i < GRID) ends[ne++] = p[i][j + 1];
            if (i < GRID && j < GRID) ends[ne++] = p[i + 1][j + 1];
            if (i > 0 && i < GRID && j > 0 && j < GRID) targets[nx++] = p[i][j];
            for (int e = 0; e < ne; e++) {
                targets[nx++] = v3_scale(v3_add(p[i][j], ends[e]), 0.5f);
                for (int k = 0; k < 3; k++) {
                    float s = exact ? (float)(rng_u32(&g) % 63 + 1) / 64.0f : rng_float(&g);
                    targets[nx++] = v3_add(p[i][j], v3_scale(v3_sub(ends[e], p[i][j]), s));
                }
            }
            for (int k = 0; k < nx; k++)
                for (int rep = 0; rep < 8; rep++) {   /* from either side, up to 30 away */
                    vec3 o;
                    if (exact) {
                        vec3 e;
                        do e = rand_dyadic(&g, 480, 4);
                        while (!(fabsf(v3_dot(e, n)) > 0.2f * v3_length(e) && v3_length(e) > 0.5f));
                        o = v3_add(targets[k], e);
                    } else {
                        float side = (rng_u32(&g) & 1) ? 1.0f : -1.0f;
                        float h = side * rng_range(&g, 0.5f, 30), la = rng_range(&g, -5, 5), lb = rng_range(&g, -5, 5);
                        o = v3_add(v3_add(targets[k], v3_scale(n, h)), v3_add(v3_scale(a, la), v3_scale(b, lb)));
                    }
                    shoot_mesh(&m, o, targets[k], &c);
                }
        }
    printf("watertight grid (%s): %d rays, Moller-Trumbore misses %d, watertight misses %d\n",
           exact ? "dyadic, exact aim" : "float", c.rays, c.mt_miss, c.wt_miss);
    ck_assert_int_gt(c.rays, 10000);
    ck_assert_int_eq(c.wt_miss, 0);
}
END_TEST

/* Along +z from the origin the shear is the identity. The edge function of B, C is
 * 0 in float (cx*by and cy*bx round to the same value) but +6e-8 exactly: the ray
 * passes just outside edge BC of triangle ABC, so only the recompute in double gets
 * the miss right; the neighbour across BC must take the hit. */
START_TEST(test_watertight_exact_zero)
{
    const vec3 a = v3(-0x1.7ae10cp-1f, 0x1.7ae10cp-1f, 5), b = v3(-0x1.fffffp-1f, -0x1.7ffff8p+0f, 5);
    const vec3 c = v3(0x1.fffffap+0f, 0x1.8p+1f, 5), a2 = v3(0.75f, -0.75f, 5);
    float p1 = c.x * b.y, p2 = c.y * b.x;   /* separate statements: no contraction to fma */
    ck_assert(p1 - p2 == 0.0f && (double)c.x * b.y - (double)c.y * b.x > 0.0);
    tri t = mk_tri(a, b, c), n = mk_tri(a2, c, b);
    hit h;
    ck_assert(!shoot(TRI_WATERTIGHT, v3(0, 0, 0), v3(0, 0, 1), &t, &h));
    ck_assert(shoot(TRI_WATERTIGHT, v3(0, 0, 0), v3(0, 0, 1), &n, &h) && h.t == 5.0f);
}
END_TEST

/* The watertight test's set-up (ray_make), against its definition (Woop et al. 2013,
 * section 3): kz is the axis of largest |d|, kx and ky follow it cyclically, and swap
 * when d[kz] < 0. On a tie kz is the first of x, y, z (this code's rule; the paper
 * leaves it open). Every direction with components of magnitude 0, 1, 2 or 3 (so every
 * kind of tie) and every sign, -0 for a zero among them. A wrong swap would not show
 * in the hits: both windings pass the sign test alike. */
START_TEST(test_watertight_setup)
{
    static const float mags[] = { 0.0f, 1.0f, 2.0f, 3.0f };
    int checked = 0;
    for (int a = 0; a < 4; a++)
        for (int b = 0; b < 4; b++)
            for (int c = 0; c < 4; c++)
                for (int signs = 0; signs < 8; signs++) {
                    float dv[3] = { mags[a], mags[b], mags[c] };
                    if (dv[0] == 0.0f && dv[1] == 0.0f && dv[2] == 0.0f) continue;   /* no direction */
                    for (int k = 0; k < 3; k++)
                        if (signs >> k & 1) dv[k] = -dv[k];
                    ray r = ray_make(v3(0, 0, 0), v3(dv[0], dv[1], dv[2]));
                    int kz = 0;
                    for (int k = 1; k < 3; k++)
                        if (fabsf(dv[k]) > fabsf(dv[kz])) kz = k;
                    int kx = (kz + 1) % 3, ky = (kz + 2) % 3;
                    if (dv[kz] < 0.0f) { int t = kx; kx = ky; ky = t; }
                    ck_assert_msg(r.kz == kz && r.kx == kx && r.ky == ky,
                                  "d = (%g, %g, %g): k = (%d, %d, %d), expected (%d, %d, %d)", dv[0], dv[1], dv[2],
                                  r.kx, r.ky, r.kz, kx, ky, kz);
                    ck_assert(r.sz == 1.0f / dv[kz] && r.sx == dv[kx] / dv[kz] && r.sy == dv[ky] / dv[kz]);
                    checked++;
                }
    ck_assert_int_eq(checked, 63 * 8);
}
END_TEST

/* A closed octahedron, axis-aligned (_i = 0: exact vertices, many exact zeros) or
 * rotated (_i = 1); rays from outside, near the outward direction so that each one
 * enters, aimed at its vertices and at midpoints and random points of its edges. */
START_TEST(test_watertight_octahedron)
{
    rng g = rng_seed(8);
    vec3 c = v3(0.5f, -3.0f, 7.25f);
    vec3 ax[3] = { v3(1.5f, 0, 0), v3(0, 1.5f, 0), v3(0, 0, 1.5f) };
    if (_i) {
        ax[0] = v3_scale(rand_unit(&g), 1.5f);
        ax[1] = v3_scale(v3_normalize(v3_cross(ax[0], rand_unit(&g))), 1.5f);
        ax[2] = v3_scale(v3_normalize(v3_cross(ax[0], ax[1])), 1.5f);
    }
    vec3 v[6], pts[8 * 9];
    tri t[8];
    for (int k = 0; k < 3; k++) { v[2 * k] = v3_add(c, ax[k]); v[2 * k + 1] = v3_sub(c, ax[k]); }
    for (int f = 0; f < 8; f++) t[f] = mk_tri(v[f & 1], v[2 + ((f >> 1) & 1)], v[4 + ((f >> 2) & 1)]);
    mesh m = { t, NULL, 8 };
    leaks l = { 0, 0, 0 };
    for (int round = 0; round < 150; round++) {
        int np = 0;
        for (int f = 0; f < 8; f++)
            for (int e = 0; e < 3; e++) {
                vec3 p = (&t[f].v0)[e], q = (&t[f].v0)[(e + 1) % 3];
                pts[np++] = p;
                pts[np++] = v3_scale(v3_add(p, q), 0.5f);
                pts[np++] = v3_add(p, v3_scale(v3_sub(q, p), rng_float(&g)));
            }
        for (int i = 0; i < np; i++) {
            float dist = rng_range(&g, 0.5f, 20);   /* jitter below 15 degrees */
            vec3 jitter = v3_scale(rand_unit(&g), 0.25f * dist);
            vec3 o = v3_add(v3_add(pts[i], v3_scale(v3_normalize(v3_sub(pts[i], c)), dist)), jitter);
            shoot_mesh(&m, o, pts[i], &l);
        }
    }
    printf("octahedron (%s): %d rays, Moller-Trumbore misses %d\n", _i ? "rotated" : "axis-aligned", l.rays, l.mt_miss);
    ck_assert_int_eq(l.wt_miss, 0);
}
END_TEST

/* --- the slab test -------------------------------------------------------------------- */

static const float B0[3] = { 1, -1, -1 }, B1[3] = { 2, 1, 1 };   /* x in [1, 2] */
static const float C0[3] = { 0, 0, 0 }, C1[3] = { 4, 4, 4 };
static const float ZERO[2] = { 0.0f, -0.0f };

static float entry(vec3 o, vec3 d, const float *bmin, const float *bmax, float tmax)
{
    ray r = ray_make(o, d);
    return ray_box_entry(&r, bmin, bmax, tmax);
}

START_TEST(test_slab_basic)
{
    ck_assert(entry(v3(0, 0, 0), v3(1, 0, 0), B0, B1, INFINITY) == 1.0f);
    ck_assert(entry(v3(3, 0.5f, 0), v3(-1, 0, 0), B0, B1, INFINITY) == 1.0f);
    ck_assert(entry(v3(-1, -1, -1), v3(1, 0.5f, 0.25f), C0, C1, INFINITY) == 4.0f);
    ck_assert(entry(v3(5, 5, 5), v3(-1, -0.5f, -0.25f), C0, C1, INFINITY) == 4.0f);
    /* Misses are exactly +inf; a box behind the origin is a miss. */
    ck_assert(entry(v3(0, 5, 0), v3(1, 0, 0), B0, B1, INFINITY) == INFINITY);
    ck_assert(entry(v3(-1, -1, -1), v3(1, 0.1f, 5), C0, C1, INFINITY) == INFINITY);
    ck_assert(entry(v3(0, 0, 0), v3(-1, 0, 0), B0, B1, INFINITY) == INFINITY);
    ck_assert(entry(v3(3, 0, 0), v3(1, 0.1f, 0), B0, B1, INFINITY) == INFINITY);
    /* From inside: RAY_TMIN. */
    ck_assert(entry(v3(1.5f, 0, 0), v3(1, 0.3f, -0.2f), B0, B1, INFINITY) == RAY_TMIN);
    ck_assert(entry(v3(1.5f, 0, 0), v3(-1, 0, 0), B0, B1, 1e-3f) == RAY_TMIN);
    ck_assert(entry(v3(2, 0, 0), v3(1, 0, 0), B0, B1, INFINITY) == RAY_TMIN);    /* on a face, leaving */
    ck_assert(entry(v3(1, 1, 1), v3(-1, -1, -1), B0, B1, INFINITY) == RAY_TMIN);  /* a corner, leaving */
}
END_TEST

/* The interval end is tmax widened to slab_limit(tmax) (ray.h): a box entered just
 * beyond tmax, within that margin, is still visited; one clearly beyond is not. */
START_TEST(test_slab_tmax)
{
    const vec3 o = v3(0, 0, 0), d = v3(1, 0, 0);   /* entry 1 */
    ck_assert(entry(o, d, B0, B1, 0.5f) == INFINITY);
    ck_assert(entry(o, d, B0, B1, 0.999f) == INFINITY);
    ck_assert(entry(o, d, B0, B1, 0.0f) == INFINITY);
    float below = nextafterf(1.0f, 0.0f);
    ck_assert((entry(o, d, B0, B1, below) == INFINITY) == (slab_limit(below) < 1.0f));
    ck_assert(entry(o, d, B0, B1, 1.0f) == 1.0f);   /* entered at tmax */
    ck_assert(entry(o, d, B0, B1, 1.5f) == 1.0f);
    /* Found by test_slab_contains_hit: a triangle on the face z = lo = hi of a flat box,
     * once hit at t = 1 - 2^-24 (t interpolated in float) while the box's entry rounds
     * to 1. With t from the plane in double it is 1; either way the box is entered. */
    const float lo[3] = { -0x1.2897a8p+2f, -0x1.c02dep+2f, -0x1.5c54a8p+2f }, hi[3] = { -0x1.cc1734p+1f, -0x1.ffe3f4p+1f, lo[2] };
    tri t = mk_tri(v3(-0x1.1d4c38p+2f, -0x1.00f4a2p+2f, lo[2]), v3(-0x1.d2c87cp+1f, -0x1.2f6f4ep+2f, lo[2]),
                   v3(-0x1.df6c1p+1f, -0x1.655278p+2f, lo[2]));
    ray r = ray_make(v3(0x1.079cd6p+3f, 0x1.7e69b2p+2f, 0x1.4cf584p+5f), v3(-0x1.81496cp+3f, -0x1.6b3fc8p+3f, -0x1.788018p+5f));
    hit h = hit_none(INFINITY);
    ck_assert(tri_intersect(TRI_WATERTIGHT, &r, &t, 0, &h) && h.t <= 1.0f);
    ck_assert(ray_box_entry(&r, lo, hi, h.t) == 1.0f);
}
END_TEST

START_TEST(test_slab_signed_zero)
{
    for (int s = 0; s < 2; s++) {
        vec3 d = v3(1, ZERO[s], copysignf(0.0f, ZERO[s]));
        ray r = ray_make(v3(0, 0.5f, -0.5f), d);
        ck_assert(r.sign[1] == s && r.sign[2] == s);
        ck_assert(r.rd.y == (s ? -INFINITY : INFINITY) && r.rd.z == r.rd.y);
        ck_assert(ray_box_entry(&r, B0, B1, INFINITY) == 1.0f);              /* inside both slabs */
        ck_assert(entry(v3(0, 1.5f, 0), d, B0, B1, INFINITY) == INFINITY);   /* above the y slab */
        ck_assert(entry(v3(0, -1.5f, 0), d, B0, B1, INFINITY) == INFINITY);  /* below it */
        ck_assert(entry(v3(0, 0, 3), d, B0, B1, INFINITY) == INFINITY);
        ck_assert(entry(v3(0, 0, -3), d, B0, B1, 10.0f) == INFINITY);
    }
}
END_TEST

/* A direction with subnormal components, whose reciprocals overflow float: every box
 * used to come out missed (t = (b - o) * inf), and a BVH over tiny triangles missed
 * what brute force hit. With the slab scale (ray.h) the entry is (b - o) / d. */
START_TEST(test_slab_subnormal_direction)
{
    const float s = 0x1p-140f;                       /* subnormal */
    const float lo[3] = { 2 * s, -s, -s }, hi[3] = { 4 * s, s, s };
    ray r = ray_make(v3(0, 0, 0), v3(s, 0x1p-149f, -0x1p-149f));
    ck_assert(r.scaled && r.rs.x == 0x1p64f && isfinite(r.rd.x) && isfinite(r.rd.y));
    ck_assert_float_eq(ray_box_entry(&r, lo, hi, INFINITY), 2.0f);
    ck_assert(ray_box_entry(&r, lo, hi, 1.5f) == INFINITY);          /* beyond tmax */
    bvh_node pair[2];
    memset(pair, 0, sizeof pair);
    memcpy(pair[0].bmin, lo, sizeof lo); memcpy(pair[0].bmax, hi, sizeof hi);
    const float lo2[3] = { -4 * s, -s, -s }, hi2[3] = { -2 * s, s, s };   /* behind */
    memcpy(pair[1].bmin, lo2, sizeof lo2); memcpy(pair[1].bmax, hi2, sizeof hi2);
    float d[2];
    bvh_pair_entry(&r, pair, INFINITY, 0.0f, d);
    ck_assert(d[0] == 2.0f && d[1] == INFINITY);
    /* A normal direction is not scaled, and its reciprocals are as before. */
    ray q = ray_make(v3(0, 0, 0), v3(0x1p-126f, 1, 0));
    ck_assert(!q.scaled && q.rd.x == 0x1p126f && q.rd.z == INFINITY);
    /* A BVH over triangles at 2^-140, traced with directions of that size. */
    mesh m;
    ck_assert_int_eq(gen_random(&m, 300, 9), 0);
    for (uint32_t i = 0; i < m.count; i++) {
        m.tris[i].v0 = v3_scale(m.tris[i].v0, 0x1p-140f);
        m.tris[i].v1 = v3_scale(m.tris[i].v1, 0x1p-140f);
        m.tris[i].v2 = v3_scale(m.tris[i].v2, 0x1p-140f);
    }
    mesh_update_centroids(&m);
    bvh b;
    char err[256];
    ck_assert_int_eq(bvh_init(&b, &m, err, sizeof err), 0);       /* halves in index order */
    split_halves(&b, &m, 4);
    bvh_finish(&b, &m);
    ck_assert_msg(bvh_validate(&b, &m, err, sizeof err) == 0, "%s", err);
    rng g = rng_seed(5);
    int hits = 0, differ = 0;
    for (int i = 0; i < 400; i++) {
        uint32_t k = (uint32_t)(rng_range(&g, 0.0f, 0.999f) * (float)m.count);
        vec3 aim = v3_scale(v3_add(v3_add(m.tris[k].v0, m.tris[k].v1), m.tris[k].v2), 1.0f / 3.0f);
        vec3 o = v3_scale(v3(rng_range(&g, -2, 2), rng_range(&g, -2, 2), 2.5f), 0x1p-140f);
        ray q2 = ray_make(o, v3_sub(aim, o));
        hit hb = hit_none(INFINITY), hf = hit_none(INFINITY);
        bvh_intersect(&b, &m, &q2, TRI_WATERTIGHT, &hb, NULL);
        brute_intersect(&m, &q2, TRI_WATERTIGHT, &hf);
        hits += hf.prim != NO_HIT;
        differ += hb.prim != hf.prim || hb.t != hf.t;
    }
    ck_assert_int_gt(hits, 200);
    ck_assert_int_eq(differ, 0);
    bvh_free(&b);
    mesh_free(&m);
}
END_TEST

/* An origin near -2^127 and a box near +2^127 on the same axis: b - o is beyond
 * FLT_MAX, and the inf made every box look missed (1,435 of 40,000 such rays of a
 * randomized search, with directions long enough for t to be finite). The origin's
 * axis is halved first (ray.h, hs), exactly, so the entry is (b - o) / d again;
 * the scalar and the pair form agree bit for bit. */
START_TEST(test_slab_origin_huge)
{
    const float lo[3] = { 0x1p126f, -1, -1 }, hi[3] = { 0x1.8p127f, 1, 1 };
    const float far_lo[3] = { 0x1.fp127f, -1, -1 }, far_hi[3] = { FLT_MAX, 1, 1 };
    ray r = ray_make(v3(-0x1p127f, 0, 0), v3(0x1p60f, 0, 0));
    ck_assert(r.scaled && r.hs.x == 0.5f && r.hs.y == 1.0f && r.hs.z == 1.0f);
    /* (2^126 + 2^127) / 2^60 = 1.5 * 2^67, exact in float. */
    ck_assert(ray_box_entry(&r, lo, hi, INFINITY) == 0x1.8p67f);
    ck_assert(ray_box_entry(&r, lo, hi, 0x1p67f) == INFINITY);        /* beyond tmax */
    ck_assert(ray_box_entry(&r, far_lo, far_hi, INFINITY) == 0x1.78p68f);   /* (0x1.fp127 + 2^127) / 2^60 */
    bvh_node pair[2];
    memset(pair, 0, sizeof pair);
    memcpy(pair[0].bmin, lo, sizeof lo); memcpy(pair[0].bmax, hi, sizeof hi);
    memcpy(pair[1].bmin, far_lo, sizeof far_lo); memcpy(pair[1].bmax, far_hi, sizeof far_hi);
    float d[2];
    bvh_pair_entry(&r, pair, INFINITY, 0.0f, d);
    ck_assert(d[0] == 0x1.8p67f && d[1] == 0x1.78p68f);
    /* Pointing away: halved, and still a miss. */
    ray back = ray_make(v3(-0x1p127f, 0, 0), v3(-0x1p60f, 0, 0));
    ck_assert(back.hs.x == 0.5f && ray_box_entry(&back, lo, hi, INFINITY) == INFINITY);
    /* An origin just below 2^100 is not halved. */
    ray plain = ray_make(v3(0x1.fffffep99f, 0, 0), v3(1, 0, 0));
    ck_assert(!plain.scaled && plain.hs.x == 1.0f);
    /* A triangle in that box is hit through a BVH as by brute force. */
    mesh m;
    ck_assert_int_eq(mesh_alloc(&m, 1), 0);
    m.tris[0] = mk_tri(v3(0x1p127f, -1, -1), v3(0x1p127f, 1, -1), v3(0x1p127f, -1, 1));
    mesh_update_centroids(&m);
    bvh b;
    char err[256];
    ck_assert_int_eq(bvh_init(&b, &m, err, sizeof err), 0);
    bvh_finish(&b, &m);
    ray q = ray_make(v3(-0x1p127f, -0.5f, -0.5f), v3(0x1p60f, 0, 0));
    for (int i = 0; i < 2; i++) {
        hit hb = hit_none(INFINITY), hv = hit_none(INFINITY);
        brute_intersect(&m, &q, TESTS[i], &hb);
        bvh_intersect(&b, &m, &q, TESTS[i], &hv, NULL);
        ck_assert_msg(hb.prim == 0 && hb.t == 0x1p68f, "%s: brute force %u at %a", tri_test_name(TESTS[i]), hb.prim, hb.t);
        ck_assert_msg(hv.prim == 0 && hv.t == hb.t, "%s: the BVH %u at %a", tri_test_name(TESTS[i]), hv.prim, hv.t);
    }
    bvh_free(&b);
    mesh_free(&m);
}
END_TEST

/* Origin exactly on a slab plane with a zero direction on that axis: (b - o) * inf
 * is NaN. Observed and required: the comparisons drop it, so the plane counts as
 * inside the slab (a hit, entry from the other axes), for bmin and bmax, +0 and -0. */
START_TEST(test_slab_origin_on_plane)
{
    for (int s = 0; s < 2; s++)
        for (int side = 0; side < 2; side++) {
            float y = side ? B1[1] : B0[1], x = side ? B1[0] : B0[0];
            float e = entry(v3(0, y, 0), v3(1, ZERO[s], 0), B0, B1, INFINITY);
            ck_assert_msg(e == 1.0f, "y plane %d, zero sign %d: %g, expected a hit at 1", side, s, e);
            ck_assert(entry(v3(1.5f, y, 0), v3(1, ZERO[s], 0.5f), B0, B1, INFINITY) == RAY_TMIN);
            ck_assert(entry(v3(x, -3, 0), v3(ZERO[s], 1, ZERO[s]), B0, B1, INFINITY) == 2.0f);
            ck_assert(entry(v3(x, 3, 0), v3(ZERO[s], -1, 0), B0, B1, 1.5f) == INFINITY);   /* 2 > tmax */
            ck_assert(entry(v3(x, 3, 0), v3(ZERO[s], 1, 0), B0, B1, INFINITY) == INFINITY);  /* going away */
        }
}
END_TEST

START_TEST(test_slab_flat_box)
{
    const float f0[3] = { 1, -1, -1 }, f1[3] = { 1, 1, 1 };   /* x = 1 exactly */
    ck_assert(entry(v3(0, 0.3f, 0.2f), v3(1, 0.1f, 0.1f), f0, f1, INFINITY) == 1.0f);
    ck_assert(entry(v3(0, 0.3f, 0.2f), v3(3, 0.1f, 0.1f), f0, f1, INFINITY) != INFINITY);
    ck_assert(entry(v3(5, 0, 0), v3(-3, 0.7f, -0.1f), f0, f1, INFINITY) != INFINITY);
    ck_assert(entry(v3(0, 2, 0), v3(1, 0, 0), f0, f1, INFINITY) == INFINITY);
    /* In its plane, d.x = +-0. */
    ck_assert(entry(v3(1, -5, 0), v3(0, 1, 0), f0, f1, INFINITY) == 4.0f);
    ck_assert(entry(v3(1, -5, 0), v3(-0.0f, 1, 0.1f), f0, f1, INFINITY) == 4.0f);
    ck_assert(entry(v3(1, 0, 0), v3(0, 1, 0), f0, f1, INFINITY) == RAY_TMIN);
}
END_TEST

/* Rays through a point p of a closed box, exactly (o, d and p = o + d on a grid of
 * 2^-6, so o + 1*d == p with no rounding): p inside, on a face, an edge or a corner,
 * boxes often flat. The box is never missed, neither with tmax = inf nor tmax = 1. */
START_TEST(test_slab_exact_touch)
{
    rng g = rng_seed(77);
    for (int i = 0; i < 100000; i++) {
        float o[3], d[3], p[3], lo[3], hi[3];
        for (int k = 0; k < 3; k++) {
            o[k] = (float)((int)(rng_u32(&g) % 8192) - 4096) * 0x1p-6f;
            d[k] = (float)((int)(rng_u32(&g) % 4096) - 2048) * 0x1p-6f;
            if (rng_u32(&g) % 8 == 0) d[k] = ZERO[rng_u32(&g) & 1];
            p[k] = o[k] + d[k];
            uint32_t mode = rng_u32(&g) % 4;   /* p on lo, on hi, inside, or flat */
            lo[k] = mode == 0 || mode == 3 ? p[k] : p[k] - rng_range(&g, 0.01f, 10);
            hi[k] = mode == 1 || mode == 3 ? p[k] : p[k] + rng_range(&g, 0.01f, 10);
        }
        if (d[0] == 0 && d[1] == 0 && d[2] == 0) continue;
        ray r = ray_make(v3(o[0], o[1], o[2]), v3(d[0], d[1], d[2]));
        float e = ray_box_entry(&r, lo, hi, INFINITY);
        ck_assert_msg(e <= slab_limit(1.0f), "case %d: entry %a", i, e);
        ck_assert_msg(ray_box_entry(&r, lo, hi, 1.0f) == e, "case %d: missed with tmax = 1", i);
    }
}
END_TEST

/* Strictly inside a slab, the sign of a zero direction component changes nothing. */
START_TEST(test_slab_zero_sign_irrelevant)
{
    rng g = rng_seed(99);
    for (int i = 0; i < 20000; i++) {
        float lo[3], hi[3], o[3], d[3];
        int z = i % 3;
        for (int k = 0; k < 3; k++) {
            lo[k] = rng_range(&g, -10, 10); hi[k] = lo[k] + rng_range(&g, 0.01f, 5);
            o[k] = rng_range(&g, -20, 20); d[k] = rng_range(&g, -1, 1);
        }
        o[z] = lo[z] + (hi[z] - lo[z]) * rng_range(&g, 0.01f, 0.99f);
        if (!(o[z] > lo[z] && o[z] < hi[z])) continue;
        float tmax = (i & 1) ? INFINITY : rng_range(&g, 0, 40), e[2];
        for (int s = 0; s < 2; s++) {
            d[z] = ZERO[s];
            e[s] = entry(v3(o[0], o[1], o[2]), v3(d[0], d[1], d[2]), lo, hi, tmax);
        }
        ck_assert_msg(e[0] == e[1] && !isnan(e[0]), "case %d: +0 gives %g, -0 gives %g", i, e[0], e[1]);
    }
}
END_TEST

/* Along the four box edges parallel to x, with +-0 in y and z: a grazing hit at 1. */
START_TEST(test_slab_grazing_edge)
{
    const float c1[3] = { 1, 1, 1 };
    for (int e = 0; e < 16; e++) {
        float y = (float)(e & 1), z = (float)((e >> 1) & 1);
        vec3 d = v3(1, ZERO[(e >> 2) & 1], ZERO[(e >> 3) & 1]);
        ck_assert_msg(entry(v3(-1, y, z), d, C0, c1, INFINITY) == 1.0f, "edge y=%g z=%g signs %d", y, z, e >> 2);
        ck_assert(entry(v3(-1, y + (y ? 1e-6f : -1e-6f), z), d, C0, c1, INFINITY) == INFINITY);
    }
    /* Touching the edge x = y = 0 obliquely, at t = 1. */
    ck_assert(entry(v3(-1, 1, 0.5f), v3(1, -1, 0), C0, c1, INFINITY) == 1.0f);
    ck_assert(entry(v3(-1, 1, 0.5f), v3(1, -1, 0), C0, c1, 1.0f) == 1.0f);
}
END_TEST

/* --- the slab test against the triangle test ------------------------------------------- */

/* A triangle inside a box (often on a face, an edge or a corner of it) that the
 * watertight test hits at t: the box test with tmax = t must not cull the box, and
 * its entry must pass the traversal's pop test entry <= slab_limit(t). */
START_TEST(test_slab_contains_hit)
{
    rng g = rng_seed(4242);
    int hits = 0;
    double worst = 1.0;   /* largest entry / t seen */
    for (int i = 0; i < 100000; i++) {
        float lo[3], hi[3], c[3][3];
        for (int k = 0; k < 3; k++) {
            lo[k] = rng_range(&g, -20, 20);
            hi[k] = (i % 11 == k) ? lo[k] : lo[k] + rng_range(&g, 1e-3f, 8);
        }
        for (int v = 0; v < 3; v++)
            for (int k = 0; k < 3; k++) {
                uint32_t mode = rng_u32(&g) % 8;   /* on the low face, the high face, or inside */
                c[v][k] = mode == 0 ? lo[k] : mode == 1 ? hi[k] : f_min(lo[k] + (hi[k] - lo[k]) * rng_float(&g), hi[k]);
            }
        if (i % 2) {   /* the whole triangle on one face */
            int k = (i / 2) % 3;
            c[0][k] = c[1][k] = c[2][k] = (i / 6) % 2 ? hi[k] : lo[k];
        }
        tri t = mk_tri(v3(c[0][0], c[0][1], c[0][2]), v3(c[1][0], c[1][1], c[1][2]), v3(c[2][0], c[2][1], c[2][2]));
        float s = rng_float(&g), q = rng_float(&g) * (1 - s);
        vec3 target = (i % 5 == 0) ? t.v0 : v3_add(t.v0, v3_add(v3_scale(v3_sub(t.v1, t.v0), s), v3_scale(v3_sub(t.v2, t.v0), q)));
        vec3 away = rand_unit(&g);   /* 0.015 to 60 away, log-uniform: often close to a big triangle */
        away = v3_scale(away, 60.0f * exp2f(-12.0f * rng_float(&g)));
        if (i % 6 == 1) {   /* a face triangle seen at a grazing angle (under 6 degrees) */
            int k = (i / 2) % 3;
            away = perm(k, v3_axis(away, (k + 1) % 3), v3_axis(away, (k + 2) % 3), 0.1f * v3_axis(away, k));
        }
        vec3 o = v3_add(target, away), d = v3_sub(target, o);
        if (i % 7 == 0) {   /* a zero direction component */
            int k = i % 3;
            d = perm(k, v3_axis(d, (k + 1) % 3), v3_axis(d, (k + 2) % 3), 0);
            o = v3_sub(target, d);
        }
        ray r = ray_make(o, d);
        hit h = hit_none(INFINITY);
        /* Zero-area triangles are test_tri_degenerate_random's business. */
        if (zero_area(&t) || !tri_intersect(TRI_WATERTIGHT, &r, &t, 0, &h)) continue;
        hits++;
        float e0 = ray_box_entry(&r, lo, hi, INFINITY), e = ray_box_entry(&r, lo, hi, h.t);
        if ((double)e0 / h.t > worst) worst = (double)e0 / h.t;
        ck_assert_msg(e0 != INFINITY && e != INFINITY && e <= slab_limit(h.t),
                      "case %d: hit at t=%a but box entry %a (tmax = t)\n box [%a %a %a]-[%a %a %a]\n"
                      " o (%a %a %a) d (%a %a %a)\n tri (%a %a %a) (%a %a %a) (%a %a %a)",
                      i, h.t, e, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2], o.x, o.y, o.z, d.x, d.y, d.z,
                      t.v0.x, t.v0.y, t.v0.z, t.v1.x, t.v1.y, t.v1.z, t.v2.x, t.v2.y, t.v2.z);
    }
    printf("slab vs triangle: %d hits, largest entry/t - 1 = %.3g\n", hits, worst - 1.0);
    ck_assert_int_gt(hits, 50000);
}
END_TEST

/* --- brute_judge: who is right ---------------------------------------------------- */

/* The judge's scenes, one per configuration: a scale (a power of two, so that the
 * geometry is exact in float) and an offset of the whole scene, origin included. */
static const struct { float scale; vec3 offset; } JUDGE_CONFIGS[] = {
    { 1.0f, { 0, 0, 0 } }, { 0x1p-70f, { 0, 0, 0 } }, { 0x1p70f, { 0, 0, 0 } }, { 1.0f, { 1000, -2000, 3000 } },
};

/* Triangle 0 faces the origin at z = 5, triangle 1 is the same shape behind it at
 * z = 8, triangle 2 has no area (collinear), triangle 3 lies in triangle 0's plane
 * far to the side. */
static mesh judge_mesh(float s, vec3 c)
{
    static const float P[4][9] = {
        { -1, -1, 5, 1, -1, 5, 0, 1, 5 }, { -1, -1, 8, 1, -1, 8, 0, 1, 8 },
        { 0, 0, 3, 1, 1, 3, 2, 2, 3 }, { 10, 10, 5, 12, 10, 5, 11, 12, 5 },
    };
    mesh m;
    ck_assert_int_eq(mesh_alloc(&m, 4), 0);
    for (int i = 0; i < 4; i++) {
        const float *p = P[i];
        m.tris[i] = mk_tri(v3_add(c, v3(s * p[0], s * p[1], s * p[2])), v3_add(c, v3(s * p[3], s * p[4], s * p[5])),
                           v3_add(c, v3(s * p[6], s * p[7], s * p[8])));
    }
    mesh_update_centroids(&m);
    return m;
}

static int judge_ray(const mesh *m, vec3 o, vec3 d, hit h)
{
    double od[3] = { o.x, o.y, o.z }, dd[3] = { d.x, d.y, d.z };
    return brute_judge(m, od, dd, &h, brute_intersect_double(m, od, dd, INFINITY));
}

static hit mk_hit(float t, uint32_t prim) { hit h = { t, 0.25f, 0.25f, prim }; return h; }

START_TEST(test_judge_verdicts)
{
    const float s = JUDGE_CONFIGS[_i].scale;
    const vec3 c = JUDGE_CONFIGS[_i].offset;
    mesh m = judge_mesh(s, c);
    const vec3 o = c, up = v3(0, 0, 1);
    const float t0 = 5.0f * s;
    /* Our own answer along the axis: right, and so is the same hit one ulp on. */
    ray r = ray_make(o, up);
    hit own = hit_none(INFINITY);
    brute_intersect(&m, &r, TRI_WATERTIGHT, &own);
    ck_assert_uint_eq(own.prim, 0);
    ck_assert_int_eq(judge_ray(&m, o, up, own), JUDGE_RIGHT);
    ck_assert_int_eq(judge_ray(&m, o, up, mk_hit(nextafterf(own.t, INFINITY), 0)), JUDGE_RIGHT);
    /* Wrong: the hit missed, t off by 0.1%, t not a positive finite number, the
     * hit behind the first one, a triangle without area, a point far off the
     * triangle in its own plane, a prim that does not exist. */
    ck_assert_int_eq(judge_ray(&m, o, up, hit_none(INFINITY)), JUDGE_WRONG);
    ck_assert_int_eq(judge_ray(&m, o, up, mk_hit(t0 * 1.001f, 0)), JUDGE_WRONG);
    ck_assert_int_eq(judge_ray(&m, o, up, mk_hit(NAN, 0)), JUDGE_WRONG);
    ck_assert_int_eq(judge_ray(&m, o, up, mk_hit(-t0, 0)), JUDGE_WRONG);
    ck_assert_int_eq(judge_ray(&m, o, up, mk_hit(INFINITY, 0)), JUDGE_WRONG);
    ck_assert_int_eq(judge_ray(&m, o, up, mk_hit(8.0f * s, 1)), JUDGE_WRONG);
    ck_assert_int_eq(judge_ray(&m, o, up, mk_hit(3.0f * s, 2)), JUDGE_WRONG);
    ck_assert_int_eq(judge_ray(&m, o, up, mk_hit(t0, 3)), JUDGE_WRONG);
    ck_assert_int_eq(judge_ray(&m, o, up, mk_hit(t0, 4)), JUDGE_WRONG);
    /* A ray that misses everything, answered with a miss: right. */
    ck_assert_int_eq(judge_ray(&m, o, v3(0, 0, -1), hit_none(INFINITY)), JUDGE_RIGHT);
    /* An origin an ulp below triangle 0's plane (a unit or two): a miss is grazing;
     * 256 ulps below, a clear hit, and a miss is wrong. */
    vec3 near = v3(c.x, c.y, nextafterf(c.z + t0, -INFINITY));
    ck_assert_int_eq(judge_ray(&m, near, up, hit_none(INFINITY)), JUDGE_GRAZING);
    vec3 below = near;
    for (int i = 0; i < 255; i++) below.z = nextafterf(below.z, -INFINITY);
    ck_assert_int_eq(judge_ray(&m, below, up, hit_none(INFINITY)), JUDGE_WRONG);
    /* A ray in triangle 0's plane: either answer is grazing. */
    vec3 in_plane = v3_add(c, v3(-5.0f * s, 0, t0));
    ck_assert_int_eq(judge_ray(&m, in_plane, v3(1, 0, 0), mk_hit(4.0f * s, 0)), JUDGE_GRAZING);
    /* Rays passing k float units inside (k > 0) or outside triangle 0's edge
     * y = -1: a unit is 2^-24 times the largest coordinate magnitude, and the edge
     * runs at 5/sqrt(26) to the plane seen across the ray. */
    double big = fmax(fabs((double)c.z) + 5.0 * s, fmax(fabs((double)c.y), fabs((double)c.x)) + 1.0 * s);
    double unit = 0x1p-24 * big / s;     /* in the triangle's own units */
    const double ks[] = { 1.0, -1.0, 20.0, -20.0 };
    for (size_t i = 0; i < COUNT(ks); i++) {
        double e = ks[i] * unit * sqrt(26.0) / 5.0;
        vec3 d = v3(0, (float)(-1.0 + e) / 5.0f, 1.0f);
        hit_d ref = brute_intersect_double(&m, (double[3]){ o.x, o.y, o.z }, (double[3]){ d.x, d.y, d.z }, INFINITY);
        ck_assert_uint_eq(ref.prim, ks[i] > 0 ? 0 : NO_HIT);
        int miss = judge_ray(&m, o, d, hit_none(INFINITY)), hit0 = judge_ray(&m, o, d, mk_hit(t0, 0));
        if (ks[i] == 1.0) { ck_assert_int_eq(miss, JUDGE_GRAZING); ck_assert_int_eq(hit0, JUDGE_RIGHT); }
        if (ks[i] == -1.0) { ck_assert_int_eq(miss, JUDGE_RIGHT); ck_assert_int_eq(hit0, JUDGE_GRAZING); }
        if (ks[i] == 20.0) { ck_assert_int_eq(miss, JUDGE_WRONG); ck_assert_int_eq(hit0, JUDGE_RIGHT); }
        if (ks[i] == -20.0) { ck_assert_int_eq(miss, JUDGE_RIGHT); ck_assert_int_eq(hit0, JUDGE_WRONG); }
    }
    mesh_free(&m);
}
END_TEST

/* A subnormal t has few digits: the nearest float to the true t is right, and a
 * true t that rounds to 0 cannot be answered in float (a miss is then grazing). */
START_TEST(test_judge_subnormal_t)
{
    const float e = 0x1p-140f;
    tri t = mk_tri(v3(-e, -e, e), v3(e, -e, e), v3(0, e, e));
    mesh m = { &t, NULL, 1 };   /* brute_judge and the brute forces read only tris */
    for (int test = 0; test < 2; test++) {
        ray r = ray_make(v3(0, 0, 0), v3(0, 0, 3));
        hit h = hit_none(INFINITY);
        brute_intersect(&m, &r, TESTS[test], &h);
        ck_assert_msg(h.prim == 0 && h.t == 0x1.56p-142f, "%s: prim %u t %a", tri_test_name(TESTS[test]), h.prim, h.t);
        ck_assert_int_eq(judge_ray(&m, v3(0, 0, 0), v3(0, 0, 3), h), JUDGE_RIGHT);
    }
    ck_assert_int_eq(judge_ray(&m, v3(0, 0, 0), v3(0, 0, 0x1p20f), hit_none(INFINITY)), JUDGE_GRAZING);
    ck_assert_int_eq(judge_ray(&m, v3(0, 0, 0), v3(0, 0, 3), hit_none(INFINITY)), JUDGE_WRONG);
}
END_TEST

/* A ray from inside a closed torus to one of its vertices crosses the surface there,
 * unless the fan of triangles at the vertex folds over the ray (some face the ray,
 * some face away: a saddle the ray touches, where rounding may let it pass). Both
 * tests' hits end in finish_hit, which rejected the one triangle the watertight test
 * chose when the ray met its plane at a grazing angle (1 degree): the point moved
 * 5.1e-7 along the plane, past the 4.4e-7 allowed at p. The first ray below is that
 * one (a review, 2026-12-24); then every vertex from three points inside the tube,
 * on the torus and on the torus subdivided twice. Last, a ray 3e-6 degrees off a
 * plane, which crosses it 0.155 units off its triangle's box: the hit, accepted near
 * the box, must be reported there, or the BVH (which does not look at the crossing)
 * and brute force disagree (a second review). */
static int fan_folds(const mesh *m, vec3 vertex, vec3 d)
{
    int front = 0, back = 0;
    for (uint32_t j = 0; j < m->count; j++) {
        const tri *t = &m->tris[j];
        if (memcmp(&t->v0, &vertex, sizeof vertex) && memcmp(&t->v1, &vertex, sizeof vertex) &&
            memcmp(&t->v2, &vertex, sizeof vertex))
            continue;
        float nd = v3_dot(v3_cross(v3_sub(t->v1, t->v0), v3_sub(t->v2, t->v0)), d);
        front += nd < 0.0f;
        back += nd > 0.0f;
    }
    return front && back;
}

START_TEST(test_watertight_grazing_vertex)
{
    mesh m;
    ck_assert_int_eq(gen_torus(&m, 2000, 1), 0);
    ck_assert_int_eq(mesh_subdivide(&m, 16 * m.count), 0);
    double u = 0.4 + 1.57 * 3;
    vec3 in = v3((float)cos(u), 0.0f, (float)sin(u)), aim = m.tris[19628].v1;
    ray r = ray_make(in, v3_sub(aim, in));
    hit h = hit_none(INFINITY);
    brute_intersect(&m, &r, TRI_WATERTIGHT, &h);
    ck_assert_msg(h.prim != NO_HIT && h.t <= 1.0f + 1e-6f, "the grazing ray left the torus (prim %u, t %g)", h.prim, h.t);
    mesh_free(&m);

    const vec3 inside[] = { { 0.387f, 0.0f, -0.922f }, { 1.0f, 0.1f, 0.0f }, { -0.7f, -0.2f, 0.7f } };
    for (int rounds = 0; rounds <= 2; rounds += 2) {
        ck_assert_int_eq(gen_torus(&m, 2000, 1), 0);
        ck_assert_int_eq(mesh_subdivide(&m, rounds ? 16 * m.count : 0), 0);
        bvh b;                                   /* a tree, for speed: it answers as brute force */
        char err[256];
        ck_assert_msg(bvh_init(&b, &m, err, sizeof err) == 0, "%s", err);
        split_halves(&b, &m, 4);
        bvh_finish(&b, &m);
        uint32_t rays = 0, leaks = 0, folds = 0;
        for (size_t o = 0; o < sizeof inside / sizeof inside[0]; o++)
            for (uint32_t i = 0; i < m.count; i++) {
                vec3 d = v3_sub(m.tris[i].v1, inside[o]);
                ray q = ray_make(inside[o], d);
                hit g = hit_none(INFINITY);
                bvh_intersect(&b, &m, &q, TRI_WATERTIGHT, &g, NULL);
                rays++;
                if (g.t <= 1.0f + 1e-5f) continue;
                if (fan_folds(&m, m.tris[i].v1, d)) folds++;
                else leaks++;
            }
        /* Before the change: 0 and 17 such leaks, of 6,000 and 96,000 rays. */
        ck_assert_msg(leaks == 0, "%u of %u rays from inside left the torus (%d rounds)", leaks, rays, rounds);
        ck_assert_uint_lt(folds, rays / 500);           /* 4 of 6000 and 31 of 96,000 when written */
        bvh_free(&b);
        mesh_free(&m);
    }

    ck_assert_int_eq(gen_torus(&m, 2000, 1), 0);
    bvh b;
    char err[256];
    ck_assert_msg(bvh_init(&b, &m, err, sizeof err) == 0, "%s", err);
    split_halves(&b, &m, 4);
    bvh_finish(&b, &m);
    ray g = ray_make(v3(-0x1.87d03p+0f, -0x1.283ddap+0f, -0x1.a9caf6p-3f),
                     v3(0x1.6c76f4p-1f, 0x1.58ef76p-1f, -0x1.96873cp-3f));
    ck_assert_uint_eq(ray_unlike_brute(&b, &m, TRI_WATERTIGHT, g), 0);
    bvh_free(&b);
    mesh_free(&m);
}
END_TEST

TCase *tcase_intersect(void)
{
    TCase *tc = tcase_create("intersect");
    tcase_set_timeout(tc, 120);
    tcase_add_loop_test(tc, test_tri_plain_hit, 0, 2);
    tcase_add_loop_test(tc, test_tri_miss_beside, 0, 2);
    tcase_add_loop_test(tc, test_tri_back_side, 0, 2);
    tcase_add_loop_test(tc, test_tri_t_range, 0, 2);
    tcase_add_loop_test(tc, test_tri_tie_rule, 0, 2);
    tcase_add_loop_test(tc, test_tri_degenerate, 0, 2);
    tcase_add_loop_test(tc, test_tri_degenerate_random, 0, 2);
    tcase_add_loop_test(tc, test_tri_in_plane, 0, 2);
    tcase_add_loop_test(tc, test_tri_nan_direction, 0, 2);
    tcase_add_loop_test(tc, test_tri_scale, 0, 2);
    tcase_add_loop_test(tc, test_tri_near_edge, 0, 2);
    tcase_add_loop_test(tc, test_tri_needles_and_slivers, 0, 2);
    tcase_add_test(tc, test_moller_defers_within_bound);
    tcase_add_loop_test(tc, test_watertight_grid, 0, 2);
    tcase_add_test(tc, test_watertight_exact_zero);
    tcase_add_test(tc, test_watertight_grazing_vertex);
    tcase_add_test(tc, test_watertight_setup);
    tcase_add_loop_test(tc, test_watertight_octahedron, 0, 2);
    tcase_add_test(tc, test_slab_basic);
    tcase_add_test(tc, test_slab_tmax);
    tcase_add_test(tc, test_slab_signed_zero);
    tcase_add_test(tc, test_slab_origin_on_plane);
    tcase_add_test(tc, test_slab_subnormal_direction);
    tcase_add_test(tc, test_slab_origin_huge);
    tcase_add_test(tc, test_slab_flat_box);
    tcase_add_test(tc, test_slab_exact_touch);
    tcase_add_test(tc, test_slab_zero_sign_irrelevant);
    tcase_add_test(tc, test_slab_grazing_edge);
    tcase_add_test(tc, test_slab_contains_hit);
    tcase_add_loop_test(tc, test_judge_verdicts, 0, (int)COUNT(JUDGE_CONFIGS));
    tcase_add_test(tc, test_judge_subnormal_t);
    return tc;
}
