/* brute.h - the reference: closest hit by testing every triangle, no BVH involved.
 * The float version uses the same triangle test as traversal, so a correct BVH
 * must agree with it exactly (same triangle, same t). The double version is an
 * independent Moller-Trumbore in double precision, for measuring float error, and
 * brute_judge says whether a float answer that differs from it is wrong. */
#ifndef PBVH_BRUTE_H
#define PBVH_BRUTE_H

#include "mesh.h"
#include "ray.h"

void brute_intersect(const mesh *m, const ray *r, tri_test test, hit *h);

typedef struct { double t; uint32_t prim; } hit_d;
/* Ray given in double precision; closest hit in (0, tmax]. Edges are inclusive. */
hit_d brute_intersect_double(const mesh *m, const double o[3], const double d[3], double tmax);

/* A float answer against the double-precision closest hit `ref` of the same ray:
 *  - JUDGE_WRONG: a hit at a distance that is not a positive finite number, on a
 *    triangle without area, on a point off its triangle by more than JUDGE_GRAZE
 *    float units or off its plane by more than that (plus an ulp of t) and 1e-5 of
 *    t, a miss of a clear hit, or a hit behind a clear hit on another triangle;
 *  - JUDGE_GRAZING: unlike the reference, but only where a float test may go either
 *    way: within JUDGE_GRAZE units of an edge, a ray in the triangle's plane, or
 *    an origin that close to the plane; a reference hit beyond FLT_MAX is none;
 *  - JUDGE_RIGHT otherwise.
 * A float unit is 2^-24 times the largest coordinate magnitude of the origin and the
 * triangle (the rounding of v - o), so the verdict does not depend on the scene's
 * scale or its distance from the origin. */
enum { JUDGE_RIGHT, JUDGE_GRAZING, JUDGE_WRONG };
#define JUDGE_GRAZE 4.0
int brute_judge(const mesh *m, const double o[3], const double d[3], const hit *h, hit_d ref);

#endif
