/* termination.h - lesson 03: when to stop splitting (slide 13). Rules for
 * sweep_options.stop (lessons/02_sah/sah.h). */
#ifndef PBVH_LESSON03_TERMINATION_H
#define PBVH_LESSON03_TERMINATION_H

#include "lessons/02_sah/sah.h"

/* The cost of not splitting a node of n triangles: every ray that reaches it tests
 * all of them. Slide 13 states the rule without constants: a split is not worth it
 * when A_L*N_L + A_R*N_R >= A*N. sah_split.cost is C_trav + C_isect times that sum
 * divided by A (lesson 02), so the leaf cost on the same scale is C_isect*N. With
 * C_trav = 0 (`--ctrav 0`) the comparison below is the slide's exactly; the
 * default C_trav = 1 also asks a split to pay for the two boxes it adds. */
static inline double sah_leaf_cost(sah_params p, uint32_t n) { return (double)p.c_isect * n; }

/* Slide 13: a split is not worth it when its cost is at least the leaf cost. */
static inline int sah_split_worth_it(sah_params p, const sah_split *s, uint32_t n)
{
    return s->axis >= 0 && s->cost < sah_leaf_cost(p, n);
}

/* SAH termination: a leaf unless the best split is worth it. ctx unused (NULL). */
int leaf_rule_sah(const sah_split *best, uint32_t count, sah_params p, const void *ctx);
/* Fixed maximum leaf size: a leaf when count <= *max (ctx: const uint32_t *max; NULL
 * or 0 means 1). Above it the node is split whatever its best split costs. */
int leaf_rule_max_leaf(const sah_split *best, uint32_t count, sah_params p, const void *ctx);

#endif
