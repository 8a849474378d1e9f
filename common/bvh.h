/* bvh.h - the BVH every lesson builds: 32-byte nodes over an index array.
 *
 * A node is an AABB plus two integers (Bikker's layout, also tinybvh's):
 *   interior (tri_count == 0): children are nodes[left_first] and nodes[left_first + 1];
 *   leaf     (tri_count >  0): triangles tri_idx[left_first .. left_first + tri_count - 1].
 * The root is node 0, and children are always allocated after their parent, so a
 * parent's index is smaller than its children's (a refit in reverse node order, slides
 * 22-26 and not written yet, would rely on it).
 * Builders partition tri_idx in place; the mesh itself is never reordered, but
 * bvh_finish keeps a copy of its triangles in leaf order for traversal. */
#ifndef PBVH_BVH_H
#define PBVH_BVH_H

#include <stdint.h>
#include "vec.h"
#include "mesh.h"
#include "ray.h"

typedef struct {
    float bmin[3]; uint32_t left_first;
    float bmax[3]; uint32_t tri_count;
} bvh_node;

typedef struct {
    bvh_node *nodes;
    uint32_t nodes_used, nodes_cap;
    uint32_t *tri_idx;
    uint32_t tri_count;
    uint32_t depth;          /* levels below the root: set by the builder, or (when it left 0) by
                              * bvh_finish; bvh_validate checks it */
    /* The mesh's triangles copied in tri_idx order by bvh_finish, so that a leaf's
     * triangles lie side by side in memory: tris[i] is m->tris[tri_idx[i]].
     * Traversal reads these when present (NULL: through tri_idx). */
    tri *tris;
} bvh;

/* Per-ray counters, summed by the caller. NULL means "don't count". nodes_visited
 * counts the root and every node whose box was tested. */
typedef struct { uint64_t nodes_visited, tris_tested; } trav_stats;

/* Cost constants of the SAH; the defaults are tinybvh's. */
typedef struct { float c_trav, c_isect; } sah_params;
#define SAH_DEFAULT ((sah_params){ 1.0f, 1.0f })

/* --- Building blocks for builders --------------------------------------- */

/* Room for a tree over n triangles, contents undefined: nodes for the worst case
 * (2N-1), every sibling pair in one cache line, and tri_idx. Returns -1 when out of
 * memory. bvh_free releases it. */
int bvh_alloc(bvh *b, uint32_t n);
/* A block for a build's big arrays: cache-line aligned, and on 2 MB (huge) pages
 * from 2 MB up. Released with free(). NULL when out of memory. */
void *bvh_alloc_large(size_t bytes);
/* The bytes bvh_alloc_large takes for a block of `bytes`: from 2 MB up, rounded up
 * to whole 2 MB pages. */
size_t bvh_large_bytes(size_t bytes);

/* What every builder starts with: refuse a mesh with NaN or inf (returns -1, the
 * triangle named in err), then bvh_alloc for its triangles (-1 and a message when
 * out of memory). */
int bvh_prepare(bvh *b, const mesh *m, char *err, size_t errlen);
/* bvh_prepare, then fill tri_idx with 0..N-1 and make
 * node 0 a leaf over all triangles with its bounds. An empty mesh gives an empty
 * root leaf. Refuses (returns -1, message in err) a mesh with NaN or inf. */
int bvh_init(bvh *b, const mesh *m, char *err, size_t errlen);
void bvh_free(bvh *b);
/* Set a node's box to the bounds of its triangles (it must be a leaf). */
void bvh_fit_leaf(bvh *b, const mesh *m, uint32_t node);
/* Turn leaf `node` into an interior node whose left child holds its first
 * `left_count` triangles and right child the rest; fit both and return the
 * left child's index. */
uint32_t bvh_split_node(bvh *b, const mesh *m, uint32_t node, uint32_t left_count);
/* The same, for a builder that already knows the children's boxes (a sweep or the
 * bins computed them): no second pass over the triangles. */
uint32_t bvh_split_node_boxes(bvh *b, uint32_t node, uint32_t left_count, aabb left_box, aabb right_box);
/* Call when the build is done: compute depth (unless the builder set it) and copy
 * the triangles into leaf order (bvh.tris). A mesh whose vertices change afterwards
 * needs bvh_finish again.
 * Without memory for the copy, traversal goes through tri_idx. */
void bvh_finish(bvh *b, const mesh *m);

static inline aabb node_box(const bvh_node *n)
{
    aabb a = { { n->bmin[0], n->bmin[1], n->bmin[2] }, { n->bmax[0], n->bmax[1], n->bmax[2] } };
    return a;
}
static inline void node_set_box(bvh_node *n, aabb a)
{
    n->bmin[0] = a.min.x; n->bmin[1] = a.min.y; n->bmin[2] = a.min.z;
    n->bmax[0] = a.max.x; n->bmax[1] = a.max.y; n->bmax[2] = a.max.z;
}

/* --- Traversal ----------------------------------------------------------- */

/* Closest hit along r within (RAY_TMIN, h->t]: nearest child first, iterative, with
 * a stack sized from the depth (before bvh_finish, with depth still 0, from the node
 * count: slower, but any valid tree traces); two levels at a step where both children are
 * interior (their four children are tested, not their own boxes); every box grown by
 * a small pad (bvh.c, box_pad), so that a hit the triangle test accepts just outside
 * its box is not culled with the box. Updates h; stats may be NULL. */
void bvh_intersect(const bvh *b, const mesh *m, const ray *r, tri_test test, hit *h, trav_stats *stats);
/* ray_box_entry_pad on both boxes of the sibling pair pair[0], pair[1], as traversal
 * computes it (4-lane SSE2 where available): d[0], d[1] are bit for bit
 * ray_box_entry_pad's answers, at slab_limit(tmax). */
void bvh_pair_entry(const ray *r, const bvh_node *pair, float tmax, float pad, float d[2]);
/* Any hit within (RAY_TMIN, tmax]: returns 1 at the first one found. */
int bvh_occluded(const bvh *b, const mesh *m, const ray *r, tri_test test, float tmax, trav_stats *stats);

/* --- Checks and metrics -------------------------------------------------- */

/* Structural check: every triangle referenced exactly once, every node's box contains
 * its children's boxes and its triangles, child indices and counts in range, no
 * node reachable twice, the leaf-order copy (when made) equal to the mesh. Returns 0, or -1 with the first problem in err. */
int bvh_validate(const bvh *b, const mesh *m, char *err, size_t errlen);

typedef struct {
    uint32_t nodes, leaves, depth;
    uint32_t max_leaf;           /* largest leaf */
    double sah;                  /* whole-tree SAH cost, see bvh_sah_cost */
    uint64_t memory_bytes;       /* nodes in use + index array + leaf-order triangles */
    /* leaf_hist[i]: leaves holding i triangles for i < 16; the last bin counts
     * leaves of 16 or more. */
    uint32_t leaf_hist[17];
} bvh_metrics;

/* 1 when two trees are byte for byte the same: nodes in use and index array. */
int bvh_equal(const bvh *a, const bvh *b);

/* Whole-tree SAH cost (Aila, Karras and Laine 2013), normalised by the root's area:
 * (c_trav * sum over interior nodes of A + c_isect * sum over leaves of N*A) / A_root.
 * A root of zero area (a single point, or an empty mesh) gives c_isect * N. */
double bvh_sah_cost(const bvh *b, sah_params p);
bvh_metrics bvh_compute_metrics(const bvh *b, sah_params p);

#endif
