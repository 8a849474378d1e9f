/* ray.h - rays, hits, the ray/triangle tests and the robust ray/box slab test.
 *
 * Two triangle tests, selectable per render:
 *  - Moller-Trumbore (1997), without an epsilon on the determinant: an absolute
 *    epsilon rejects every triangle at small scales. Comparisons are written in the
 *    "accept" form (!(t >= tmin)) so that a NaN rejects.
 *  - The watertight test of Woop, Benthin and Wald (JCGT 2013): no ray slips through
 *    the shared edge of two triangles, at the price of a per-ray shear set-up.
 * Both accept t in (RAY_TMIN, h->t] and report both sides of a triangle. */
#ifndef PBVH_RAY_H
#define PBVH_RAY_H

#include <stdint.h>
#include "vec.h"
#include "mesh.h"

#define RAY_TMIN 0.0f
#define NO_HIT UINT32_MAX

typedef enum { TRI_MOLLER = 0, TRI_WATERTIGHT = 1 } tri_test;

typedef struct {
    vec3 o, d;
    /* The slab test's reciprocals: rd = 1/(d * rs) per axis, with 1/(+-0) = +-inf.
     * rs is 1, or 2^64 on an axis where 1/d could overflow (0 < |d| < 2^-127, a
     * subnormal direction): the slab test then forms ((b - o) * rs) * rd, which is
     * (b - o) / d without the overflow that made every box look missed. scaled is
     * 1 when any rs is not 1. */
    vec3 rd, rs;
    /* hs is 1, or 1/2 on an axis where the origin's magnitude is 2^100 or more: there
     * b - o overflows for a box plane b and an origin o of opposite signs near 2^127
     * (b may be up to FLT_MAX), and the inf made every box look missed. The slab test
     * forms ((b hs - o hs) rs) rd ihs, with ihs = 1/hs: the same t, since halving
     * is exact (a subnormal b loses at most 2^-150, nothing beside o/2 >= 2^99). */
    vec3 hs, ihs;
    int scaled;
    int sign[3];        /* signbit(d) per axis: the slab test's near plane is max when set */
    /* Shear constants of the watertight test (set by ray_make). */
    int kx, ky, kz;
    float sx, sy, sz;
} ray;

typedef struct {
    float t, u, v;      /* distance and barycentrics of the closest hit so far */
    uint32_t prim;      /* triangle index, NO_HIT when nothing was hit */
} hit;

/* Fill rd, rs, scaled, sign and the shear constants from o and d. d need not be normalised,
 * but must not be the zero vector. */
ray ray_make(vec3 o, vec3 d);
static inline hit hit_none(float tmax) { hit h = { tmax, 0.0f, 0.0f, NO_HIT }; return h; }

/* Intersect one triangle; when it is hit at t <= h->t it replaces the hit, with
 * equal t broken towards the lower prim index so that every traversal order gives
 * the same answer. Returns 1 when h changed. */
int tri_intersect_moller(const ray *r, const tri *t, uint32_t prim, hit *h);
int tri_intersect_watertight(const ray *r, const tri *t, uint32_t prim, hit *h);
static inline int tri_intersect(tri_test test, const ray *r, const tri *t, uint32_t prim, hit *h)
{
    return test == TRI_WATERTIGHT ? tri_intersect_watertight(r, t, prim, h)
                                  : tri_intersect_moller(r, t, prim, h);
}
const char *tri_test_name(tri_test test);

/* 1 + 2*gamma(3) with gamma(n) = n*eps/(1 - n*eps), eps = 2^-24: Ize's padding of
 * the far distance that makes the float slab test conservative. The slab test
 * multiplies the reciprocal by it (rd * pad, once per ray in traversal) rather than
 * the distance: as many roundings either way, and one multiply less on the path
 * from a box's load to its answer (bunny and dragon, random and primary rays, 2-4%
 * faster in a throwaway loop, the same answers). rd * pad cannot overflow: |rd| is
 * at most 2^127 where it is finite (rs, above). Where |d| is 2^126 or more, rd is
 * subnormal, keeps fewer digits, and neither form keeps Ize's guarantee: of 200,000
 * rays with such directions through a box's centre, the unpadded test missed 446
 * boxes (676 with the distance multiplied by the pad). Traversal's box pad (bvh.c,
 * box_pad) covers that: no such miss in 3M rays (a review, 2026-12-18). */
#define SLAB_FAR_PAD (1.0f + 2.0f * (3.0f * 0x1p-24f) / (1.0f - 3.0f * 0x1p-24f))

/* The interval end given to the slab test is widened by this factor. A node's box
 * entry is computed with a few ulps of rounding, and the hit distance t of a
 * triangle inside it with about one (ray.c, finish_hit), so a triangle lying on a flat
 * box's face can have a t just below the box's computed entry. Without the margin,
 * a node holding a triangle at exactly the current hit distance (a shared edge, a
 * lower index that should win the tie) could be culled. 2^-16 is far above those
 * ulps and costs nothing measurable in nodes visited. */
#define SLAB_TMAX_PAD (1.0f + 0x1p-16f)
/* A relative margin rounds away for a subnormal t (a scene near 2^-140): a box
 * holding a tie at t, entered an ulp of 2^-149 later, was culled. 2^-140 added
 * covers that, and below t = 2^-115 only, so it changes nothing else. */
#define SLAB_TMAX_TINY 0x1p-140f
/* The end of the interval the slab test accepts, for the closest hit so far at tmax. */
static inline float slab_limit(float tmax) { return tmax * SLAB_TMAX_PAD + SLAB_TMAX_TINY; }

/* Robust slab test (Ize, JCGT 2013) on the box grown by pad on every side (traversal
 * pads, bvh.c box_pad; ray_box_entry_to does not). Returns the entry distance, or
 * +inf on a miss of [RAY_TMIN, limit]. Per axis the origin is moved by pad towards
 * the near plane's outside for the near distance and the other way for the far one,
 * which moves each plane out by pad. In the halved frame of hs (ray.h above) the move
 * is pad * hs, so that the moved origin stays finite near 2^127; b minus it may still
 * overflow, to an infinity on the side that only widens the interval. Zero direction
 * components give +-inf reciprocals; an origin on a slab plane then gives 0*inf = NaN,
 * which the comparisons drop. (x * 1 is x and x + 0 is x in value, so rs, hs and a
 * pad of 0 change nothing in what the usual rays get.) */
static inline float ray_box_entry_pad(const ray *r, const float bmin[3], const float bmax[3], float limit, float pad)
{
    const float o[3] = { r->o.x, r->o.y, r->o.z }, rd[3] = { r->rd.x, r->rd.y, r->rd.z };
    const float rs[3] = { r->rs.x, r->rs.y, r->rs.z }, hs[3] = { r->hs.x, r->hs.y, r->hs.z };
    const float ihs[3] = { r->ihs.x, r->ihs.y, r->ihs.z };
    float t0 = RAY_TMIN, t1 = limit;
    for (int k = 0; k < 3; k++) {
        float step = (r->sign[k] ? -pad : pad) * hs[k], oh = o[k] * hs[k];
        float on = oh + step, of = oh - step;
        float tn = ((r->sign[k] ? bmax[k] : bmin[k]) * hs[k] - on) * rs[k] * rd[k] * ihs[k];
        float tf = ((r->sign[k] ? bmin[k] : bmax[k]) * hs[k] - of) * rs[k] * (rd[k] * SLAB_FAR_PAD) * ihs[k];
        t0 = tn > t0 ? tn : t0;
        t1 = tf < t1 ? tf : t1;
    }
    return t0 <= t1 ? t0 : INFINITY;
}
/* The slab test of the box itself: the entry distance within [RAY_TMIN, limit], or
 * +inf. */
static inline float ray_box_entry_to(const ray *r, const float bmin[3], const float bmax[3], float limit)
{
    return ray_box_entry_pad(r, bmin, bmax, limit, 0.0f);
}
/* The same within [RAY_TMIN, slab_limit(tmax)]. */
static inline float ray_box_entry(const ray *r, const float bmin[3], const float bmax[3], float tmax)
{
    return ray_box_entry_to(r, bmin, bmax, slab_limit(tmax));
}

#endif
