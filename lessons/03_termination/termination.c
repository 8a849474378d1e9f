/* termination.c - LESSON 03: stop splitting when a split does not pay (slide 13).
 *
 * What it shows: lesson 02 splits every node down to one triangle. But a split
 * costs something too: a ray that reaches the node now tests two boxes before any
 * triangle. The SAH prices both choices on one scale (MacDonald & Booth 1990):
 *     split: C_trav + C_isect * (A_L*N_L + A_R*N_R) / A_P
 *     leaf:  C_isect * N_P
 * and a split is "not worth it" when it costs at least the leaf (slide 13, which
 * states it without C_trav and C_isect: the rule here with C_trav = 0). Making
 * a leaf there is the natural termination criterion: it adapts to the geometry,
 * where a fixed maximum leaf size cannot. Two rules to compare, both plugged into
 * lesson 02's sweep through sweep_options.stop:
 *   - leaf_rule_sah:      a leaf unless the best split is cheaper than the leaf;
 *   - leaf_rule_max_leaf: a leaf at max triangles or fewer, and above that a split,
 *                         even one that costs more than the leaf would (the best
 *                         one is taken: forced).
 * The bad artist (scenes/bad_artist.scene) shows the difference: a poster pasted
 * 40 times at the same spot, 80 triangles with one and the same box. No cut makes
 * a smaller child, so SAH termination keeps them in one leaf; leaves of at most 4
 * force them into 32 leaves under 31 interior nodes (80 -> 40 -> ... -> 5 -> 2 + 3),
 * all with that box, which every ray through the poster tests on top of the same
 * 80 triangles.
 * What the SAH does not see: a ray stops at its first hit. Move the 40 copies
 * 0.0005 apart in z (`sh scenes/bad_artist.sh out/spread.tri 0.0005; sed
 * s/bad_artist.tri/spread.tri/ scenes/bad_artist.scene > out/spread.scene`, then
 * `build/03_termination out/spread.scene`) and the forced subtree becomes a
 * stack of thin slabs in depth order; nearest-first traversal then skips the slabs
 * behind the first hit, and leaves of at most 4 rendered that scene faster than SAH
 * termination (3.33 against 2.10 Mrays/s, a run of 2026-12-24) at nearly the same
 * SAH cost (2.180 against 2.160). The cost model prices rays that pass through
 * everything.
 * A node of zero area (a point or a segment) reports a split costing
 * C_trav + C_isect*N (lesson 02, "Zero area"): never worth it, so SAH termination
 * makes it a leaf, and nothing divides by its area.
 * Lecture: slide 13 (SAH and termination).
 * The driver is main.c; run `build/03_termination --help`. */
#include "termination.h"

int leaf_rule_sah(const sah_split *best, uint32_t count, sah_params p, const void *ctx)
{
    (void)ctx;
    return !sah_split_worth_it(p, best, count);
}

int leaf_rule_max_leaf(const sah_split *best, uint32_t count, sah_params p, const void *ctx)
{
    const uint32_t *max = ctx;
    (void)best; (void)p;
    return count <= (max && *max > 0 ? *max : 1);
}
