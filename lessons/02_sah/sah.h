/* sah.h - lesson 02's builder: the greedy top-down surface area heuristic with a
 * full sweep over every candidate split (MacDonald & Booth 1990), in O(N log N).
 * Lessons 03 (termination) and 04 (binning) build on these names. */
#ifndef PBVH_LESSON02_SAH_H
#define PBVH_LESSON02_SAH_H

#include <stddef.h>
#include <stdint.h>
#include "common/bvh.h"

/* Best split found for a node: the first left_count triangles of the node, in the
 * order of their centroids along `axis` (ties by triangle index), go left.
 * axis = -1 when there is none (fewer than 2 triangles). */
typedef struct { int axis; uint32_t left_count; double cost; } sah_split;

/* The cost below from the sum A_L*N_L + A_R*N_R, for a builder that keeps the sum
 * (lesson 04's bins). */
static inline double sah_cost_of_sum(sah_params p, double sum, double a_parent)
{
    return (double)p.c_trav + (double)p.c_isect * (sum / a_parent);
}
/* cost = C_trav + C_isect * (A_L*N_L + A_R*N_R) / A_P  (MacDonald & Booth 1990; slides 9-11).
 * The areas make A_L/A_P the chance that a ray through the parent hits the left
 * child. a_parent must be > 0; the builder never calls this for a node of zero area.
 * Where both children's boxes are the parent's (identical triangles), both chances
 * are 1 and the cost is C_trav + C_isect * N exactly, for every cut. Formed as a sum
 * of rounded products and divided, it came out an ulp apart from cut to cut, so that
 * rounding chose the cut instead of the balance rule below (100 copies of one
 * triangle: depth 9, not 7), and with C_trav = 0 it could fall below the leaf cost
 * C_isect * N and split copies that no ray can tell apart (a review, 2026-12-24). */
static inline double sah_split_cost(sah_params p, double a_left, uint32_t n_left,
                                    double a_right, uint32_t n_right, double a_parent)
{
    if (a_left == a_parent && a_right == a_parent)
        return (double)p.c_trav + (double)p.c_isect * ((double)n_left + (double)n_right);
    return sah_cost_of_sum(p, a_left * n_left + a_right * n_right, a_parent);
}

/* Is split a better than split b of the same node of n triangles? Lower cost wins;
 * equal costs go to the lower axis, then to the more balanced cut (|n - 2k| smaller),
 * then to the lower position. Costs are only equal in degenerate nodes (identical
 * boxes), where "lowest position" alone would peel off one triangle at a time and
 * give a chain N deep; the balance rule keeps such subtrees log2(N) deep. */
static inline int sah_split_better(const sah_split *a, const sah_split *b, uint32_t n)
{
    if (a->cost != b->cost) return a->cost < b->cost;
    if (a->axis != b->axis) return a->axis < b->axis;
    int64_t da = (int64_t)n - 2 * (int64_t)a->left_count, db = (int64_t)n - 2 * (int64_t)b->left_count;
    if (da < 0) da = -da;
    if (db < 0) db = -db;
    if (da != db) return da < db;
    return a->left_count < b->left_count;
}

/* A rule deciding whether a node becomes a leaf, given its best split. Return 1 for
 * leaf. ctx is the rule's own data (e.g. max leaf size). Lesson 03 has the rules. */
typedef int (*leaf_rule)(const sah_split *best, uint32_t count, sah_params p, const void *ctx);

typedef struct {
    sah_params sah;        /* default SAH_DEFAULT */
    int naive;             /* 1: score each candidate by looping over all triangles (slow foil) */
    leaf_rule stop;        /* NULL: split down to one triangle per leaf */
    const void *stop_ctx;
} sweep_options;

/* Builder for the lesson driver: opts points to a sweep_options (NULL: the defaults,
 * split to one triangle per leaf). Both scorings give the same tree, byte for byte. */
int build_sweep(bvh *b, const mesh *m, const void *opts, char *err, size_t errlen);

/* The split build_sweep would choose for the root (all of m's triangles), found by
 * the sweep; with naive = 1 by the O(N^2) scoring. For tests. A mesh of fewer than
 * 2 triangles, or no memory, gives axis = -1. */
sah_split sah_best_split_root(const mesh *m, sah_params p, int naive);

#endif
