/* median.c - LESSON 01: the baseline BVH, split in the middle.
 *
 * What it shows: the simplest top-down build. Every node is cut in two on the
 * longest axis of its centroids' bounds, either
 *   - at the spatial midpoint of that axis (pbrt's SplitMethod::Middle), or
 *   - at the object median: half the triangles on each side (pbrt's EqualCounts),
 * until a node holds at most max_leaf triangles. Neither looks at how large the
 * children's boxes are; lesson 02 does (the SAH).
 * Lecture: slides 5-7 (what a good BVH minimises) and 16 (median split).
 * The driver is main.c; run `build/01_median --help`. */
#include <stdlib.h>
#include "median.h"

static inline void swap_idx(uint32_t *a, uint32_t *b) { uint32_t t = *a; *a = *b; *b = t; }

void select_by_centroid(uint32_t *idx, const mesh *m, int axis, uint32_t count, uint32_t k)
{
    uint32_t lo = 0, hi = count - 1;
    while (hi > lo) {
        /* Median of three as the pivot, moved to hi. */
        uint32_t mid = lo + (hi - lo) / 2;
        if (centroid_less(m, axis, idx[mid], idx[lo])) swap_idx(&idx[mid], &idx[lo]);
        if (centroid_less(m, axis, idx[hi], idx[lo])) swap_idx(&idx[hi], &idx[lo]);
        if (centroid_less(m, axis, idx[mid], idx[hi])) swap_idx(&idx[mid], &idx[hi]);
        uint32_t pivot = idx[hi], store = lo;
        for (uint32_t i = lo; i < hi; i++)
            if (centroid_less(m, axis, idx[i], pivot)) swap_idx(&idx[i], &idx[store++]);
        swap_idx(&idx[store], &idx[hi]);
        if (store == k) return;
        if (store < k) lo = store + 1; else hi = store - 1;
    }
}

/* Move triangles whose centroid lies below `split` on `axis` to the front of the
 * node's range; return how many there are. */
static uint32_t partition_below(uint32_t *idx, const mesh *m, int axis, float split, uint32_t count)
{
    uint32_t i = 0, j = count;
    while (i < j) {
        if (v3_axis(m->centroids[idx[i]], axis) < split) i++;
        else swap_idx(&idx[i], &idx[--j]);
    }
    return i;
}

int build_median(bvh *b, const mesh *m, const void *opts, char *err, size_t errlen)
{
    const median_options *o = opts;
    uint32_t max_leaf = o->max_leaf > 0 ? o->max_leaf : 1;
    if (bvh_init(b, m, err, errlen) != 0) return -1;
    if (m->count == 0) return 0;
    /* Nodes still to split. Children come after their parent, so a list of the
     * nodes made so far, walked in order, is the work queue: no recursion, and no
     * C-stack overflow however deep the tree gets. */
    for (uint32_t node = 0; node < b->nodes_used; node++) {
        bvh_node *n = &b->nodes[node];
        uint32_t first = n->left_first, count = n->tri_count;
        if (count <= max_leaf) continue;
        uint32_t *idx = b->tri_idx + first;

        /* Compute the bounds of the node's centroids and pick their longest axis. */
        aabb cb = aabb_empty();
        for (uint32_t i = 0; i < count; i++) cb = aabb_grow(cb, m->centroids[idx[i]]);
        int axis = aabb_longest_axis(cb);

        uint32_t left = 0;
        if (o->split == SPLIT_MIDPOINT) {
            float lo = v3_axis(cb.min, axis), hi = v3_axis(cb.max, axis);
            /* Halve the range; in float, lo + (hi - lo) / 2 stays inside [lo, hi]. */
            left = partition_below(idx, m, axis, lo + 0.5f * (hi - lo), count);
        }
        /* The object median, and the fallback when the midpoint leaves a side empty
         * (all centroids equal, or lo and hi one float apart): half on each side. */
        if (left == 0 || left == count) {
            left = count / 2;
            select_by_centroid(idx, m, axis, count, left);
        }
        bvh_split_node(b, m, node, left);
    }
    return 0;
}
