/* sah.c - LESSON 02: the surface area heuristic, every candidate, O(N log N).
 *
 * What it shows: a top-down build that cuts each node where the expected cost of a
 * ray through it is lowest (MacDonald & Booth 1990):
 *     cost = C_trav + C_isect * (A_L*N_L + A_R*N_R) / A_P.
 * The cost only changes where a centroid crosses the plane, so the candidates are
 * the N-1 cuts between consecutive centroids on each of x, y and z (slide 12). All
 * 3(N-1) are scored at every node, in O(N) per node, so the build is O(N log N) for
 * a tree of logarithmic depth (O(N * depth) in general):
 *   1. sort the triangles by centroid along each axis ONCE, for the root;
 *   2. per node and axis, sweep the bounds right to left (the right child of every
 *      cut) and then left to right (the left child), scoring each cut on the way;
 *   3. split the three sorted lists stably into the children, so no node sorts again.
 * The naive foil (sweep_options.naive) scores each cut by looping over all of the
 * node's triangles instead: O(N^2) per node, and the same tree. (Slide 15's
 * "naive" is another thing: the median split of lesson 01, which the SAH is
 * compared with. Here the word names the slow way to score the same cuts.)
 * Lecture: slides 9-12 (the cost), 14 (greedy), 15-17 (SAH against median).
 * The driver is main.c; run `build/02_sah --help`.
 *
 * Decisions worth knowing:
 * - Equal centroids. The sorted order breaks ties by triangle index, so a "cut"
 *   between two equal centroids still splits the list in two, and we score it like
 *   any other (it is still a valid object partition; the two triangles may differ in
 *   size, and separating them can pay). So a node of n triangles always has n-1
 *   candidates per axis, even when its centroids all coincide.
 * - Zero area. A node whose box is a point or a segment (a flat box still has area)
 *   has A_P = 0: no ray hits it, the SAH cannot rank its cuts, and dividing by A_P
 *   would be 0/0. We never divide: such a node gets the median cut of its longest
 *   axis with cost C_trav + C_isect*N (as if both children were as large as the
 *   parent), which a forced split can use and which never beats a leaf (lesson 03).
 * - Ties between equal costs: see sah_split_better in sah.h. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "sah.h"
#include "lessons/01_median/median.h"   /* centroid_less */

/* A triangle as the sweep sees it: its bounds (computed once) and its index. The
 * sweeps read these in order, so a node's range streams through the cache. */
typedef struct { aabb box; uint32_t tri; } tri_ref;

/* Scratch for one build, allocated once: no malloc per node. */
typedef struct {
    tri_ref *sorted[3];    /* the triangles by centroid along x, y, z; a node owns a range of each */
    tri_ref *tmp;          /* the right part while partitioning */
    double *right_area;    /* right_area[i]: area of the node's triangles i..n-1 on this axis */
    uint8_t *go_right;     /* per triangle: which child it goes to in the split being made */
} sweep_scratch;

/* --- Step 1: sort the centroids along each axis once ---------------------- */

/* A float as an unsigned key in the same order: flip all bits of negatives, the
 * sign bit of the rest. -0 is made +0 first, so that it ties with +0 exactly as
 * the comparison a < b treats them. (bvh_init has refused NaN and inf.) */
static uint32_t float_key(float f)
{
    uint32_t u;
    if (f == 0.0f) f = 0.0f;
    memcpy(&u, &f, sizeof u);
    return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

/* Sort by centroid along one axis, ties by index: a stable LSD radix sort of
 * (key << 32 | index) on the key's four bytes. Stability keeps equal keys in index
 * order, so no comparison of indices is needed. Four passes swap the buffers an
 * even number of times: the result ends in a. */
static void sort_axis(const mesh *m, int axis, tri_ref *out, uint64_t *a, uint64_t *b)
{
    uint32_t n = m->count;
    for (uint32_t i = 0; i < n; i++) a[i] = (uint64_t)float_key(v3_axis(m->centroids[i], axis)) << 32 | i;
    for (int shift = 32; shift < 64; shift += 8) {
        uint32_t start[257] = { 0 };
        for (uint32_t i = 0; i < n; i++) start[((a[i] >> shift) & 255u) + 1]++;
        for (int d = 0; d < 256; d++) start[d + 1] += start[d];
        for (uint32_t i = 0; i < n; i++) b[start[(a[i] >> shift) & 255u]++] = a[i];
        uint64_t *t = a; a = b; b = t;
    }
    for (uint32_t i = 0; i < n; i++) {
        out[i].tri = (uint32_t)a[i];
        out[i].box = tri_bounds(&m->tris[out[i].tri]);
    }
}


static void scratch_free(sweep_scratch *s)
{
    for (int a = 0; a < 3; a++) free(s->sorted[a]);
    free(s->tmp); free(s->right_area); free(s->go_right);
    memset(s, 0, sizeof *s);
}

static int scratch_init(sweep_scratch *s, const mesh *m)
{
    size_t n = m->count;
    memset(s, 0, sizeof *s);
    for (int a = 0; a < 3; a++) s->sorted[a] = malloc(n * sizeof(tri_ref));
    s->tmp = malloc(n * sizeof *s->tmp);
    s->right_area = malloc(n * sizeof *s->right_area);
    s->go_right = malloc(n);
    uint64_t *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b);
    int ok = s->sorted[0] && s->sorted[1] && s->sorted[2] && s->tmp && s->right_area && s->go_right && a && b;
    if (ok)
        for (int axis = 0; axis < 3; axis++) sort_axis(m, axis, s->sorted[axis], a, b);
    free(a); free(b);
    if (!ok) scratch_free(s);
    return ok ? 0 : -1;
}

/* --- Step 2: score every cut of a node ------------------------------------- */

/* A node of zero area (a point or a segment): the median of its longest axis, at a
 * cost that never beats a leaf. See "Zero area" at the top. */
static sah_split zero_area_split(aabb box, uint32_t n, sah_params p)
{
    sah_split s = { aabb_longest_axis(box), n / 2, (double)p.c_trav + (double)p.c_isect * n };
    return s;
}

/* The sweep: for each axis, two passes over the node's sorted range. */
static sah_split best_split_sweep(sweep_scratch *s, uint32_t first, uint32_t n, aabb node, sah_params p)
{
    sah_split best = { -1, 0, INFINITY };
    double a_parent = aabb_area(node);
    if (n < 2) return best;
    if (!(a_parent > 0.0)) return zero_area_split(node, n, p);
    for (int axis = 0; axis < 3; axis++) {
        const tri_ref *r = s->sorted[axis] + first;
        /* Right to left: the bounds of triangles i..n-1, for every cut i. */
        aabb right = aabb_empty();
        for (uint32_t i = n - 1; i > 0; i--) {
            right = aabb_union(right, r[i].box);
            s->right_area[i] = aabb_area(right);
        }
        /* Left to right: the bounds of triangles 0..i-1, and the cost of cutting at i. */
        aabb left = aabb_empty();
        for (uint32_t i = 1; i < n; i++) {
            left = aabb_union(left, r[i - 1].box);
            sah_split c = { axis, i, sah_split_cost(p, aabb_area(left), i, s->right_area[i], n - i, a_parent) };
            if (sah_split_better(&c, &best, n)) best = c;
        }
    }
    return best;
}

/* The foil: the same cuts, each scored from scratch by looping over every triangle
 * of the node (here in x order, but any order would do) and asking which side of
 * the cut it is on. O(n) per cut, O(n^2) per node. The boxes are unions of the
 * same triangle boxes, so the areas, and hence the costs, are bit for bit the
 * sweep's, and so is the tree. */
static sah_split best_split_naive(const mesh *m, sweep_scratch *s, uint32_t first, uint32_t n,
                                  aabb node, sah_params p)
{
    sah_split best = { -1, 0, INFINITY };
    double a_parent = aabb_area(node);
    const tri_ref *all = s->sorted[0] + first;
    if (n < 2) return best;
    if (!(a_parent > 0.0)) return zero_area_split(node, n, p);
    for (int axis = 0; axis < 3; axis++) {
        for (uint32_t k = 1; k < n; k++) {
            uint32_t cut = s->sorted[axis][first + k].tri;   /* the first triangle right of cut k */
            aabb left = aabb_empty(), right = aabb_empty();
            uint32_t n_left = 0;
            for (uint32_t i = 0; i < n; i++) {
                if (centroid_less(m, axis, all[i].tri, cut)) { left = aabb_union(left, all[i].box); n_left++; }
                else right = aabb_union(right, all[i].box);
            }
            sah_split c = { axis, n_left, sah_split_cost(p, aabb_area(left), n_left, aabb_area(right), n - n_left, a_parent) };
            if (sah_split_better(&c, &best, n)) best = c;
        }
    }
    return best;
}

/* --- Step 3: split the three sorted lists stably into the children --------- */

/* The chosen axis's range is already in order: its first k go left. Flag every
 * triangle with its side, then walk the other two ranges in order, keeping the left
 * ones in place and collecting the right ones behind them. Each child's range of
 * each list is then still sorted on its axis. */
static void partition_lists(sweep_scratch *s, int axis, uint32_t first, uint32_t n, uint32_t k)
{
    const tri_ref *chosen = s->sorted[axis] + first;
    for (uint32_t i = 0; i < n; i++) s->go_right[chosen[i].tri] = i >= k;
    for (int a = 0; a < 3; a++) {
        if (a == axis) continue;
        tri_ref *r = s->sorted[a] + first;
        uint32_t n_left = 0, n_right = 0;
        for (uint32_t i = 0; i < n; i++) {
            if (s->go_right[r[i].tri]) s->tmp[n_right++] = r[i];
            else r[n_left++] = r[i];
        }
        memcpy(r + n_left, s->tmp, n_right * sizeof *r);
    }
}

/* --- The build -------------------------------------------------------------- */

/* Split with the children's boxes from the sorted list: the unions of the chosen
 * range's two parts, read in order. Refitting them from the mesh (bvh_split_node)
 * costs a scattered read per triangle per level instead: on 1M random triangles the
 * build took 4.3 s that way against 2.0 s this way (measured). */
static void split_node(bvh *b, uint32_t node, const tri_ref *r, uint32_t k)
{
    uint32_t count = b->nodes[node].tri_count;
    aabb left = aabb_empty(), right = aabb_empty();
    for (uint32_t i = 0; i < k; i++) left = aabb_union(left, r[i].box);
    for (uint32_t i = k; i < count; i++) right = aabb_union(right, r[i].box);
    bvh_split_node_boxes(b, node, k, left, right);
}

int build_sweep(bvh *b, const mesh *m, const void *opts, char *err, size_t errlen)
{
    static const sweep_options defaults = { { 1.0f, 1.0f }, 0, NULL, NULL };
    const sweep_options *o = opts ? opts : &defaults;
    sweep_scratch s;
    if (bvh_init(b, m, err, errlen) != 0) return -1;
    if (m->count < 2) return 0;
    if (scratch_init(&s, m) != 0) {
        bvh_free(b);
        snprintf(err, errlen, "out of memory for the sweep's scratch (%u triangles)", m->count);
        return -1;
    }
    /* Children come after their parent, so the list of nodes made so far, walked in
     * order, is the work queue (as in lesson 01): no recursion. */
    for (uint32_t node = 0; node < b->nodes_used; node++) {
        bvh_node *nd = &b->nodes[node];
        uint32_t first = nd->left_first, count = nd->tri_count;
        if (count < 2) continue;
        sah_split best = o->naive ? best_split_naive(m, &s, first, count, node_box(nd), o->sah)
                                  : best_split_sweep(&s, first, count, node_box(nd), o->sah);
        if (o->stop && o->stop(&best, count, o->sah, o->stop_ctx)) continue;
        /* No cut scored below infinity: possible only with costs that overflow (the
         * drivers refuse those), but then the node stays a leaf, not a crash. */
        if (best.axis < 0) continue;
        partition_lists(&s, best.axis, first, count, best.left_count);
        /* The node's tri_idx range takes the chosen axis's order; the children's ranges
         * are then the first left_count and the rest. */
        const tri_ref *r = s.sorted[best.axis] + first;
        for (uint32_t i = 0; i < count; i++) b->tri_idx[first + i] = r[i].tri;
        split_node(b, node, r, best.left_count);
    }
    scratch_free(&s);
    return 0;
}

sah_split sah_best_split_root(const mesh *m, sah_params p, int naive)
{
    sah_split none = { -1, 0, INFINITY };
    sweep_scratch s;
    if (m->count < 2 || scratch_init(&s, m) != 0) return none;
    aabb root = aabb_empty();
    for (uint32_t i = 0; i < m->count; i++) root = aabb_union(root, s.sorted[0][i].box);
    sah_split best = naive ? best_split_naive(m, &s, 0, m->count, root, p)
                           : best_split_sweep(&s, 0, m->count, root, p);
    scratch_free(&s);
    return best;
}
