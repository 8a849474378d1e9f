/* ray.c - ray set-up and the two ray/triangle tests. */
#include <float.h>
#include <math.h>
#include <string.h>
#include "ray.h"

static float safe_recip(float x) { return x != 0.0f ? 1.0f / x : copysignf(INFINITY, x); }
/* The slab test's scale for one axis (see ray.h): 2^64 where 1/d could overflow. */
static float slab_scale(float x) { return x != 0.0f && fabsf(x) < 0x1p-127f ? 0x1p64f : 1.0f; }
/* The slab test's halving for one axis of the origin, and its inverse (see ray.h). */
static int origin_huge(float x) { return fabsf(x) >= 0x1p100f; }

ray ray_make(vec3 o, vec3 d)
{
    ray r;
    r.o = o;
    r.d = d;
    /* A zero component gets the reciprocal +-inf with the sign of the zero, which keeps
     * the slab test well defined (see ray_box_entry). It is set without dividing by
     * zero, so the build stays clean under -fsanitize=float-divide-by-zero. */
    r.rs = v3(slab_scale(d.x), slab_scale(d.y), slab_scale(d.z));
    r.rd = v3(safe_recip(d.x * r.rs.x), safe_recip(d.y * r.rs.y), safe_recip(d.z * r.rs.z));
    r.hs = v3(origin_huge(o.x) ? 0.5f : 1.0f, origin_huge(o.y) ? 0.5f : 1.0f, origin_huge(o.z) ? 0.5f : 1.0f);
    r.ihs = v3(origin_huge(o.x) ? 2.0f : 1.0f, origin_huge(o.y) ? 2.0f : 1.0f, origin_huge(o.z) ? 2.0f : 1.0f);
    r.scaled = r.rs.x != 1.0f || r.rs.y != 1.0f || r.rs.z != 1.0f || r.hs.x != 1.0f || r.hs.y != 1.0f || r.hs.z != 1.0f;
    r.sign[0] = signbit(d.x) != 0;
    r.sign[1] = signbit(d.y) != 0;
    r.sign[2] = signbit(d.z) != 0;

    /* Watertight set-up (Woop et al. 2013, section 3): kz is the dominant axis of d;
     * kx, ky follow it cyclically and swap when d[kz] < 0 to keep the winding. */
    float ax = fabsf(d.x), ay = fabsf(d.y), az = fabsf(d.z);
    r.kz = (ax >= ay && ax >= az) ? 0 : (ay >= az ? 1 : 2);
    r.kx = (r.kz + 1) % 3;
    r.ky = (r.kx + 1) % 3;
    if (v3_axis(d, r.kz) < 0.0f) { int k = r.kx; r.kx = r.ky; r.ky = k; }
    float dz = v3_axis(d, r.kz);
    if (dz != 0.0f) {
        r.sx = v3_axis(d, r.kx) / dz;
        r.sy = v3_axis(d, r.ky) / dz;
        r.sz = 1.0f / dz;
    } else {
        r.sx = r.sy = r.sz = 0.0f;   /* the zero vector: t is always 0, nothing is hit */
    }
    return r;
}

const char *tri_test_name(tri_test test)
{
    return test == TRI_WATERTIGHT ? "watertight" : "moller";
}

/* Keep the nearer hit; equal t goes to the lower prim index, so the answer does not
 * depend on the order triangles are visited in. */
static inline int take_hit(hit *h, float t, float u, float v, uint32_t prim)
{
    if (t < h->t || (t == h->t && prim < h->prim)) {
        h->t = t; h->u = u; h->v = v; h->prim = prim;
        return 1;
    }
    return 0;
}

/* Whether p + s d lies in the box [lo - tol, hi + tol] for some s in [-slack, slack]:
 * a slab test in double, from p. When it does, *s is the one such s nearest 0. */
static int ray_near_box(const double p[3], const double d[3], double slack, const double lo[3], const double hi[3],
                        double tol, double *s)
{
    double s0 = -slack, s1 = slack;
    for (int k = 0; k < 3; k++) {
        double a = lo[k] - tol - p[k], b = hi[k] + tol - p[k];
        if (d[k] == 0.0) {
            if (a > 0.0 || b < 0.0) return 0;
            continue;
        }
        double sa = a / d[k], sb = b / d[k];
        if (sa > sb) { double x = sa; sa = sb; sb = x; }
        if (sa > s0) s0 = sa;
        if (sb < s1) s1 = sb;
    }
    *s = s0 > 0.0 ? s0 : s1 < 0.0 ? s1 : 0.0;
    return s0 <= s1;
}

/* Both tests decide inside/outside their own way, then finish here, on the rare path
 * of a ray that passed the edge tests:
 *  - The normal is formed in double, so a triangle without area (a point, a segment,
 *    collinear vertices) gives n == 0 and is not hit, whatever the shear or det
 *    rounded to. That is exact as long as the products of the vertices' differences
 *    fit in double (differences of at most 26 significant bits, e.g. vertices within a
 *    factor 2 of each other on each axis); collinear vertices of widely different
 *    magnitudes may keep a tiny n and a plane of their own.
 *  - t is the distance to the triangle's plane, in double. Interpolating the vertex
 *    depths in float (as the watertight test's T/det does) loses digits when the
 *    origin is near a large triangle: 2e-5 relative error was measured, enough for a
 *    node's box entry to exceed the t of a triangle inside it. From the plane, t is
 *    within an ulp, which the slab test's margin (SLAB_TMAX_PAD) covers.
 *  - Barycentrics must be finite. */
static int finish_hit(const ray *r, const tri *tr, uint32_t prim, hit *h, float u, float v)
{
    /* Barycentrics that overflowed or are NaN (det past float range in
     * Moller-Trumbore) mean the edge tests decided nothing: no hit. */
    if (!(isfinite(u) && isfinite(v))) return 0;
    double e1[3], e2[3], n[3], w[3], d[3] = { r->d.x, r->d.y, r->d.z };
    d3_sub(e1, tr->v1, tr->v0);
    d3_sub(e2, tr->v2, tr->v0);
    d3_cross(n, e1, e2);
    if (n[0] == 0.0 && n[1] == 0.0 && n[2] == 0.0) return 0;
    double nd = d3_dot(n, d);
    if (nd == 0.0) return 0;                    /* the ray lies in the plane */
    d3_sub(w, tr->v0, r->o);
    double t = d3_dot(n, w) / nd;
    /* Accept-form tests; the range check first keeps the conversion to float defined.
     * Compare with h->t only after rounding: a t that rounds to h->t is that hit. */
    if (!(t > RAY_TMIN && t <= (double)FLT_MAX)) return 0;
    /* The point must lie on the triangle, up to the float precision of the numbers
     * the edge tests worked with. Moller-Trumbore far from the origin (1e7) was
     * measured accepting points 31 units off a triangle 0.5 across; such a "hit" is
     * also outside the triangle's box, where traversal never looks, so brute force
     * and the BVH would disagree. The margin is 8 ulps of the largest magnitude among
     * the triangle's and the origin's coordinates, on every axis: the shear mixes the
     * axes, so a legitimate edge hit is off by the rounding of v - o and of the shear
     * on all of them. (A margin of 4 ulps taken per axis made the watertight test
     * leak: a ray through a shared edge, 3.8e-6 off the one triangle it passed and
     * 3.3e-6 allowed on that axis; 221 of 1.56M rays aimed within 8 ulps of shared
     * axis-aligned edges from 0.03 to 64 units away, and none with this margin.) */
    const double p[3] = { r->o.x + t * r->d.x, r->o.y + t * r->d.y, r->o.z + t * r->d.z };
    double lo[3], hi[3], scale = 0.0;
    for (int k = 0; k < 3; k++) {
        double a = v3_axis(tr->v0, k), b = v3_axis(tr->v1, k), c = v3_axis(tr->v2, k);
        lo[k] = a < b ? (a < c ? a : c) : (b < c ? b : c);
        hi[k] = a > b ? (a > c ? a : c) : (b > c ? b : c);
        double m = fabs(lo[k]) > fabs(hi[k]) ? fabs(lo[k]) : fabs(hi[k]), ok = fabs((double)v3_axis(r->o, k));
        if (m > scale) scale = m;
        if (ok > scale) scale = ok;
    }
    const double tol = 0x1p-21 * scale;
    int inside = 1;
    for (int k = 0; k < 3; k++) inside &= p[k] >= lo[k] - tol && p[k] <= hi[k] + tol;
    /* Across the ray, not at p: where the ray meets the plane at a grazing angle, the
     * edge tests' rounding across the ray moves p along the plane by that much over
     * the sine of the angle. A ray from inside a torus to one of its vertices, 1
     * degree off the surface, crossed the plane of the triangle the edge tests chose
     * 5.1e-7 outside its box (tol: 4.4e-7), and of the six triangles at the vertex
     * none was hit (a review, 2026-12-24). So the ray passes when some point of it
     * lies within tol of the plane and of the box: a slab test of the stretch of the
     * ray within tol of the plane, |t' - t| <= tol |n| / |n.d|, against the box grown
     * by tol. The hit is then at that point (the one nearest the plane), not where
     * the ray crosses the plane, which may lie far outside the box, where traversal
     * does not look (a second review: a ray 3e-6 degrees off a plane crossed it 0.155
     * units off the box, and brute force and the BVH disagreed). Only for a p outside
     * the box; the usual hit does not come here. */
    if (!inside) {
        double s;
        if (!ray_near_box(p, d, tol * sqrt(d3_dot(n, n)) / fabs(nd), lo, hi, tol, &s)) return 0;
        t += s;
        if (!(t > RAY_TMIN && t <= (double)FLT_MAX)) return 0;
    }
    float tf = (float)t;
    if (!(tf > RAY_TMIN && tf <= h->t)) return 0;
    return take_hit(h, tf, u, v, prim);
}

/* det, the barycentrics' numerators and ts grow with the square and the cube of the
 * triangle's size: in float they underflow for triangles below about 1e-15 across and
 * overflow above 1e12 (measured: misses from 1e-17 down and from 1e15 up). Where
 * det is outside [MT_DET_MIN, FLT_MAX] the test runs in double (moller_double);
 * from MT_DET_MIN up, the numerators' final rounding near 0 (at worst 2^-149) is
 * 2^-49 of det or less. On slivers p or q may still be subnormal while det is not;
 * the bounds' absolute part (MT_TINY) covers their rounding there. */
#define MT_DET_MIN 0x1p-100f
/* The relative error bound of Moller-Trumbore's float decisions: about 7 roundings
 * of 2^-24 (see tri_intersect_moller), with a factor of 2 to spare. */
#define MT_ERR 0x1p-20f
/* The absolute part of those bounds, for values in the subnormals (see below): the
 * smallest normal float, where a few roundings of 2^-150 would do, because a
 * subnormal product in every test made Moller-Trumbore 20-27% slower (measured).
 * It sends to double only barycentrics below 2^-126 times 1 + |s| or 1 + |d|, and
 * dets below 2^-126 times 1 + |e1| (summed over the axes): the answers on primary
 * rays of the bunny, elephant and 1M random triangles and random rays of the bunny
 * and the dragon stayed the same by hash. (Without the 1 +, 2^-126 |e1| is itself
 * subnormal for edges below 1, and the bunny's primary rays ran 29% slower.) */
#define MT_TINY 0x1p-126f

/* Moller-Trumbore in double: the rare path for extreme scales. */
static int moller_double(const ray *r, const tri *tr, uint32_t prim, hit *h)
{
    double e1[3], e2[3], s[3], p[3], q[3], d[3] = { r->d.x, r->d.y, r->d.z };
    d3_sub(e1, tr->v1, tr->v0);
    d3_sub(e2, tr->v2, tr->v0);
    d3_cross(p, d, e2);
    double det = d3_dot(e1, p);
    if (det == 0.0) return 0;
    d3_sub(s, r->o, tr->v0);
    double u = d3_dot(s, p) / det;
    if (!(u >= 0.0 && u <= 1.0)) return 0;
    d3_cross(q, s, e1);
    double v = d3_dot(d, q) / det;
    if (!(v >= 0.0 && u + v <= 1.0)) return 0;
    if (d3_dot(e2, q) / det < 0.0) return 0;   /* behind the origin (in double: no over- or underflow) */
    return finish_hit(r, tr, prim, h, (float)u, (float)v);
}

int tri_intersect_moller(const ray *r, const tri *tr, uint32_t prim, hit *h)
{
    vec3 e1 = v3_sub(tr->v1, tr->v0), e2 = v3_sub(tr->v2, tr->v0);
    vec3 p = v3_cross(r->d, e2);
    float det = v3_dot(e1, p);
    /* No epsilon: an absolute one rejects every small triangle. det == 0, a ray
     * parallel to the plane (or a triangle without area), is refused in double. */
    float sign = det < 0.0f ? -1.0f : 1.0f, adet = fabsf(det);
    if (!(adet >= MT_DET_MIN && adet <= FLT_MAX)) return moller_double(r, tr, prim, h);
    /* Compare the barycentrics scaled by |det| and divide only for a hit: a division
     * per test would cost more than the rest. */
    vec3 s = v3_sub(r->o, tr->v0);
    float us = sign * v3_dot(s, p);
    /* Near an edge a float barycentric can have the wrong sign, either way: the bench
     * measured a hit 8.4 float units outside its triangle, on a primary ray of the 1M
     * random triangles, and on needles (two vertices close together) a ray was
     * refused that crossed the triangle well inside (20 of 696,190 trials of a
     * review's, 2026-12-24). Each value's rounding error is at most a few 2^-24 of
     * the same sum taken over absolute values (every difference, product and sum
     * rounds once: about 7 roundings for us), so where a barycentric (us, vs, or the
     * third, adet - us - vs) or det itself is within MT_ERR of that sum of its side,
     * double precision decides, for a refusal as for a hit; so does a det within its
     * bound, whose sign decides the others'. A rounding into the subnormals is up to
     * 2^-150 whatever the sums of magnitudes: MT_TINY, more than a few such
     * roundings carried through |s|, |d| or |e1|, is added to the bounds of us, vs
     * and det (a review's triangles 1e-19 across, hit by a direction of 2^60, were
     * refused well inside before; another's, with p subnormal on the axis of an
     * edge 2^113 long, got det wrong by more than its relative bound). The bounds of
     * us and det cost a few products on every test; the others are formed only for
     * a ray that passed the first edge. */
    vec3 ad = v3_abs(r->d), ae1 = v3_abs(e1), ae2 = v3_abs(e2), as = v3_abs(s);
    vec3 pa = v3(ad.y * ae2.z + ad.z * ae2.y, ad.z * ae2.x + ad.x * ae2.z, ad.x * ae2.y + ad.y * ae2.x);
    float eu = MT_ERR * v3_dot(as, pa) + MT_TINY * (1.0f + as.x + as.y + as.z);
    float edet = MT_ERR * v3_dot(ae1, pa) + MT_TINY * (1.0f + ae1.x + ae1.y + ae1.z);
    /* An origin far from a large triangle overflows s x p or s x e1 although det
     * does not (in s . p or in q = s x e1): inf or NaN decides nothing, so those go
     * to double too. A refusal stands only beyond the error bound. */
    if (!(us >= 0.0f && us <= adet))
        return isfinite(us) && adet > edet && (us < 0.0f ? us < -eu : us - adet > eu + edet)
                   ? 0 : moller_double(r, tr, prim, h);
    vec3 q = v3_cross(s, e1);
    float vs = sign * v3_dot(r->d, q);
    vec3 qa = v3(as.y * ae1.z + as.z * ae1.y, as.z * ae1.x + as.x * ae1.z, as.x * ae1.y + as.y * ae1.x);
    float ev = MT_ERR * v3_dot(ad, qa) + MT_TINY * (1.0f + ad.x + ad.y + ad.z), ew = edet + eu + ev + MT_ERR * adet;
    if (!(vs >= 0.0f && us + vs <= adet))
        return isfinite(vs) && adet > edet && (vs < 0.0f ? vs < -ev : us + vs - adet > ew)
                   ? 0 : moller_double(r, tr, prim, h);
    /* The ray passed all three edges in float; an acceptance, too, stands only
     * beyond the bounds. det needs no test of its own here: with us and vs at
     * least 0, adet >= adet - us - vs > ew >= edet. */
    if (!(us > eu && vs > ev && adet - us - vs > ew)) return moller_double(r, tr, prim, h);
    /* No test of t's sign here: in float it cancels away on slivers and on origins
     * near the plane, and over- or underflows with the cube of the size (each of
     * these measured missing hits in front of the origin). finish_hit forms t in
     * double and refuses t <= 0. */
    float inv = 1.0f / adet;
    return finish_hit(r, tr, prim, h, us * inv, vs * inv);
}

/* The watertight decision in double, from given sheared coordinates (x, y per
 * vertex) and depths. Products of floats are exact in double, so an edge function
 * that was 0 in float gets its true sign, and nothing overflows at 1e38. The scaled
 * distance is formed without over- or underflow here, and its sign still rejects a
 * hit behind the origin, unlike the float path's (see below): cancellation is rarer
 * by 2^29 in double, and on the stiff case "centroid overflows" (an origin at
 * FLT_MAX) this test is what keeps brute force and traversal agreeing, where
 * finish_hit's margin would accept a point outside the box. */
static int watertight_double(const ray *r, const tri *tr, uint32_t prim, hit *h, const double xy[6],
                             const double z[3])
{
    double u = xy[4] * xy[3] - xy[5] * xy[2];
    double v = xy[0] * xy[5] - xy[1] * xy[4];
    double w = xy[2] * xy[1] - xy[3] * xy[0];
    if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) return 0;
    double det = u + v + w;
    if (det == 0.0) return 0;
    double t_scaled = (double)r->sz * (u * z[0] + v * z[1] + w * z[2]);
    if (!(det < 0.0 ? t_scaled < 0.0 : t_scaled > 0.0)) return 0;
    return finish_hit(r, tr, prim, h, (float)(v / det), (float)(w / det));
}

#define WT_DET_MIN 0x1p-100f
#define SHEAR_TINY 0x1p-100f

/* The rare path of the watertight test (below): exact zeros, overflow and tiny
 * triangles, decided in double. xy and z are the float-sheared vertices. Kept out of
 * the common path, whose registers it would otherwise cost. */
static int watertight_rare(const ray *r, const tri *tr, uint32_t prim, hit *h, double xy[6], double z[3])
{
    const int kx = r->kx, ky = r->ky, kz = r->kz;
    /* The float shear, so that both triangles of an edge see the same coordinates
     * (Woop et al.'s fallback), except at a vertex where it cannot be trusted:
     * past float range, or within SHEAR_TINY of the origin on every axis, where
     * the shear's products fall into the subnormals and lose their digits
     * (triangles 2^-147 across were hit 1e6 float units off their edges). There
     * it is redone in double from the vertex. The choice is the vertex's own, so
     * two triangles that share it agree when both come here; one that stays on
     * the float path keeps the float shear (an origin within 2^-100 of a vertex
     * but not on it, in a triangle of normal size: contrived). */
    const vec3 *vert[3] = { &tr->v0, &tr->v1, &tr->v2 };
    for (int i = 0; i < 3; i++) {
        const float q[3] = { vert[i]->x - r->o.x, vert[i]->y - r->o.y, vert[i]->z - r->o.z };
        int finite = isfinite(xy[2 * i]) && isfinite(xy[2 * i + 1]) && isfinite(z[i]);
        int tiny = fabsf(q[0]) < SHEAR_TINY && fabsf(q[1]) < SHEAR_TINY && fabsf(q[2]) < SHEAR_TINY;
        if (finite && !tiny) continue;
        double qd[3] = { (double)vert[i]->x - r->o.x, (double)vert[i]->y - r->o.y, (double)vert[i]->z - r->o.z };
        z[i] = qd[kz];
        xy[2 * i] = qd[kx] - (double)r->sx * qd[kz];
        xy[2 * i + 1] = qd[ky] - (double)r->sy * qd[kz];
    }
    return watertight_double(r, tr, prim, h, xy, z);
}

/* Component k of a vector, at the byte offset k * sizeof(float) (vec3 has no padding):
 * a plain load, where v3_axis is a chain of selects and the arrays this test once
 * built on the stack cost a store and a reload each (2-4% of traversal's speed on
 * the bunny and the dragon, docs/measurements.md, seventh session). */
#define AXIS_AT(v, off) (*(const float *)((const char *)&(v) + (off)))
typedef char vec3_is_three_floats[sizeof(vec3) == 3 * sizeof(float) ? 1 : -1];

int tri_intersect_watertight(const ray *r, const tri *tr, uint32_t prim, hit *h)
{
    /* Vertices relative to the origin, then sheared so the ray runs along +z; the
     * permuted axes are read at their offsets, straight from the triangle. */
    const size_t ox = (size_t)r->kx * sizeof(float), oy = (size_t)r->ky * sizeof(float), oz = (size_t)r->kz * sizeof(float);
    const float o_x = AXIS_AT(r->o, ox), o_y = AXIS_AT(r->o, oy), o_z = AXIS_AT(r->o, oz);
    float az = AXIS_AT(tr->v0, oz) - o_z, bz = AXIS_AT(tr->v1, oz) - o_z, cz = AXIS_AT(tr->v2, oz) - o_z;
    float ax = (AXIS_AT(tr->v0, ox) - o_x) - r->sx * az, ay = (AXIS_AT(tr->v0, oy) - o_y) - r->sy * az;
    float bx = (AXIS_AT(tr->v1, ox) - o_x) - r->sx * bz, by = (AXIS_AT(tr->v1, oy) - o_y) - r->sy * bz;
    float cx = (AXIS_AT(tr->v2, ox) - o_x) - r->sx * cz, cy = (AXIS_AT(tr->v2, oy) - o_y) - r->sy * cz;
    /* Scaled barycentrics: 2D edge functions of the sheared triangle. */
    float u = cx * by - cy * bx;
    float v = ax * cy - ay * cx;
    float w = bx * ay - by * ax;
    float det = u + v + w;
    /* An exact 0 may be a rounding accident on an edge, and an overflow (coordinates
     * near 1e38) gives inf or NaN: decide those in double. So is a det below
     * WT_DET_MIN (triangles below about 1e-15 across): the edge functions' signs are
     * still right there, but their digits, and so the barycentrics, are not (they are
     * in or near the subnormals). The rare path. */
    if (u == 0.0f || v == 0.0f || w == 0.0f || !(fabsf(det) <= FLT_MAX && fabsf(det) >= WT_DET_MIN)) {
        double xy[6] = { ax, ay, bx, by, cx, cy }, z[3] = { az, bz, cz };
        return watertight_rare(r, tr, prim, h, xy, z);
    }
    /* Past the test above, u, v and w are finite and not 0 (an inf or NaN among them
     * makes det inf or NaN), so their sign bits alone say on which side of each edge
     * the ray passes: a hit when all three agree. Tested on the bits in one branch:
     * the comparisons each way made up to six branches, which rays that mostly miss
     * their triangles mispredict. A throwaway loop, two alternating pairs on one CPU,
     * the same answers: random rays +10% on the dragon (2.75 against 2.51 Mrays/s),
     * +6-7% on the bunny and the cow, +11% on the elk; primary rays +3% on the dragon,
     * +2% on the 1M random triangles. */
    uint32_t bu, bv, bw;
    memcpy(&bu, &u, sizeof bu);
    memcpy(&bv, &v, sizeof bv);
    memcpy(&bw, &w, sizeof bw);
    if (((bu ^ bv) | (bv ^ bw)) >> 31) return 0;
    /* No test of the sign of the scaled distance u*az + v*bz + w*cz here: in float it
     * cancels away on slivers and on origins near the plane, and over- or underflows
     * with the cube of the size (each of these measured missing hits in front of the
     * origin). finish_hit forms t in double and refuses t <= 0. */
    float inv = 1.0f / det;
    /* u weights v0, v weights v1, w weights v2; report v1's and v2's weights as
     * Moller-Trumbore does. */
    return finish_hit(r, tr, prim, h, v * inv, w * inv);
}
