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

/* Heapsort of idx[0..n-1] by centroid: O(n log n) whatever the order, the fallback
 * below. */
static void sift_down(uint32_t *idx, const mesh *m, int axis, size_t root, size_t n)
{
    for (size_t child; (child = 2 * root + 1) < n; root = child) {
        if (child + 1 < n && centroid_less(m, axis, idx[child], idx[child + 1])) child++;
        if (!centroid_less(m, axis, idx[root], idx[child])) return;
        swap_idx(&idx[root], &idx[child]);
    }
}
static void heap_sort(uint32_t *idx, const mesh *m, int axis, size_t n)
{
    for (size_t i = n / 2; i-- > 0;) sift_down(idx, m, axis, i, n);
    for (size_t end = n; end-- > 1;) {
        swap_idx(&idx[0], &idx[end]);
        sift_down(idx, m, axis, 0, end);
    }
}

uint32_t select_by_centroid(uint32_t *idx, const mesh *m, int axis, uint32_t count, uint32_t k)
{
    /* Quickselect is O(count) on most orders but O(count^2) on some: triangles around
     * a ring, whose centroids rise and then fall along the axis (an "organ pipe"),
     * took 1,158 rounds for 20,000 (measured). After 4 log2(count) + 8 rounds, the
     * rest is sorted instead (introselect, Musser 1997). centroid_less is a total
     * order, so either way the same triangles end up on each side. */
    uint32_t budget = 8, rounds = 0;
    for (uint32_t c = count; c > 1; c >>= 1) budget += 4;
    uint32_t lo = 0, hi = count - 1;
    while (hi > lo) {
        if (++rounds > budget) {
            heap_sort(idx + lo, m, axis, (size_t)hi - lo + 1);
            return rounds;
        }
        /* Median of three as the pivot, moved to hi. */
        uint32_t mid = lo + (hi - lo) / 2;
        if (centroid_less(m, axis, idx[mid], idx[lo])) swap_idx(&idx[mid], &idx[lo]);
        if (centroid_less(m, axis, idx[hi], idx[lo])) swap_idx(&idx[hi], &idx[lo]);
        if (centroid_less(m, axis, idx[mid], idx[hi])) swap_idx(&idx[mid], &idx[hi]);
        uint32_t pivot = idx[hi], store = lo;
        for (uint32_t i = lo; i < hi; i++)
            if (centroid_less(m, axis, idx[i], pivot)) swap_idx(&idx[i], &idx[store++]);
        swap_idx(&idx[store], &idx[hi]);
        if (store == k) return rounds;
        if (store < k) lo = store + 1; else hi = store - 1;
    }
    return rounds;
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
    static const median_options defaults = { SPLIT_MIDPOINT, MEDIAN_MAX_LEAF_DEFAULT };
    const median_options *o = opts ? opts : &defaults;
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
            left = partition_below(idx, m, axis, median_midpoint(lo, hi), count);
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
