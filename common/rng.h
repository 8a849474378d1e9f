/* rng.h - a small seeded generator (PCG32, O'Neill 2014), so every scene, test and
 * benchmark is the same on every run and every machine. And with every compiler, as
 * long as two draws are never arguments of one call or operands of one operator:
 * C leaves their order open (gcc and clang differ), so each draw is a statement or
 * a declarator of its own. */
#ifndef PBVH_RNG_H
#define PBVH_RNG_H

#include <stdint.h>

typedef struct { uint64_t state, inc; } rng;

static inline uint32_t rng_u32(rng *r)
{
    uint64_t old = r->state;
    r->state = old * 6364136223846793005ULL + r->inc;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
}
static inline rng rng_seed(uint64_t seed)
{
    rng r = { 0u, (seed << 1u) | 1u };
    rng_u32(&r);
    r.state += 0x853c49e6748fea9bULL ^ seed;
    rng_u32(&r);
    return r;
}
/* Uniform in [0, 1): 24 random bits, exactly representable in float. */
static inline float rng_float(rng *r) { return (float)(rng_u32(r) >> 8) * 0x1p-24f; }
static inline float rng_range(rng *r, float lo, float hi) { return lo + (hi - lo) * rng_float(r); }

#endif
