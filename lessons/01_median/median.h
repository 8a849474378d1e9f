/* median.h - lesson 01's builders: split at the spatial midpoint or the object median. */
#ifndef PBVH_LESSON01_MEDIAN_H
#define PBVH_LESSON01_MEDIAN_H

#include <stddef.h>
#include "common/bvh.h"

typedef enum { SPLIT_MIDPOINT, SPLIT_MEDIAN } median_split;

typedef struct {
    median_split split;
    uint32_t max_leaf;     /* a node with at most this many triangles becomes a leaf */
} median_options;

#define MEDIAN_MAX_LEAF_DEFAULT 4

/* Builder for the lesson driver: opts points to a median_options. */
int build_median(bvh *b, const mesh *m, const void *opts, char *err, size_t errlen);

/* The middle of [lo, hi], the spatial midpoint's cut: lo + (hi - lo) / 2 stays
 * inside [lo, hi] in float, except where hi - lo overflows (a range wider than
 * FLT_MAX, centroids near +-3e38): there the halves are added instead, which cannot
 * overflow. (With inf the cut had left every centroid below it, and the object
 * median had taken over without a word.) */
static inline float median_midpoint(float lo, float hi)
{
    float extent = hi - lo;
    return extent <= FLT_MAX ? lo + 0.5f * extent : 0.5f * lo + 0.5f * hi;
}

/* The order the builders split by: triangle a before b along `axis` when its
 * centroid is smaller; ties go to the lower index, so the result never depends on
 * the order the index array happens to be in. (Lesson 02's naive sweep uses it.) */
static inline int centroid_less(const mesh *m, int axis, uint32_t a, uint32_t b)
{
    float ca = v3_axis(m->centroids[a], axis), cb = v3_axis(m->centroids[b], axis);
    return ca < cb || (ca == cb && a < b);
}

/* Reorder tri_idx[first .. first+count-1] so that the k-th position holds the triangle
 * of k-th smallest centroid on `axis` (ties: lower triangle index first), smaller
 * ones before it and larger after it. O(count) on most orders and O(count log count)
 * at worst. Returns the partition rounds it took (at most 4 log2(count) + 9), for
 * the tests. */
uint32_t select_by_centroid(uint32_t *tri_idx, const mesh *m, int axis, uint32_t count, uint32_t k);

#endif
