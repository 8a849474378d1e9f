/* bvh_check.c - is a tree valid, and how good is it? */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "bvh.h"

#define FAIL(...) do { snprintf(err, errlen, __VA_ARGS__); goto out; } while (0)

int bvh_validate(const bvh *b, const mesh *m, char *err, size_t errlen)
{
    int rc = -1;
    uint8_t *seen_node = NULL, *seen_tri = NULL;
    uint32_t *stack = NULL, *level = NULL;
    if (b->tri_count != m->count) {
        snprintf(err, errlen, "tree has %u triangles, mesh has %u", b->tri_count, m->count);
        return -1;
    }
    if (b->nodes_used < 1 || b->nodes_used > b->nodes_cap) {
        snprintf(err, errlen, "nodes_used %u outside [1, %u]", b->nodes_used, b->nodes_cap);
        return -1;
    }
    if (m->count == 0) {
        if (b->nodes_used != 1 || b->nodes[0].tri_count != 0 || !aabb_is_empty(node_box(&b->nodes[0]))) {
            snprintf(err, errlen, "empty mesh: expected one root with the empty box");
            return -1;
        }
        return 0;
    }
    seen_node = calloc(b->nodes_used, 1);
    seen_tri = calloc(m->count, 1);
    stack = malloc((size_t)b->nodes_used * sizeof *stack);
    level = calloc(b->nodes_used, sizeof *level);
    if (!seen_node || !seen_tri || !stack || !level) FAIL("out of memory");

    /* Walk from the root: every node reachable once, every triangle referenced once. */
    uint32_t sp = 0, reached = 0, tris_seen = 0, deepest = 0;
    stack[sp++] = 0;
    while (sp > 0) {
        uint32_t i = stack[--sp];
        const bvh_node *n = &b->nodes[i];
        if (seen_node[i]) FAIL("node %u is reachable twice", i);
        seen_node[i] = 1;
        reached++;
        if (level[i] > deepest) deepest = level[i];
        aabb box = node_box(n);
        if (n->tri_count > 0) {
            if ((uint64_t)n->left_first + n->tri_count > b->tri_count)
                FAIL("leaf %u: triangles %u..%u out of range", i, n->left_first, n->left_first + n->tri_count - 1);
            for (uint32_t k = 0; k < n->tri_count; k++) {
                uint32_t t = b->tri_idx[n->left_first + k];
                if (t >= m->count) FAIL("leaf %u references triangle %u of %u", i, t, m->count);
                if (seen_tri[t]) FAIL("triangle %u is referenced twice", t);
                seen_tri[t] = 1;
                tris_seen++;
                if (!aabb_contains(box, tri_bounds(&m->tris[t])))
                    FAIL("leaf %u does not contain triangle %u", i, t);
                if (b->tris && memcmp(&b->tris[n->left_first + k], &m->tris[t], sizeof(tri)) != 0)
                    FAIL("leaf %u: the leaf-order copy of triangle %u differs from the mesh (call bvh_finish again)", i, t);
            }
        } else {
            uint32_t l = n->left_first;
            if (l <= i || (uint64_t)l + 1 >= b->nodes_used)
                FAIL("interior node %u: children %u, %u out of range (must follow the parent)", i, l, l + 1);
            for (int c = 0; c < 2; c++)
                if (!aabb_contains(box, node_box(&b->nodes[l + c])))
                    FAIL("node %u does not contain its child %u", i, l + c);
            stack[sp++] = l;
            stack[sp++] = l + 1;
            level[l] = level[l + 1] = level[i] + 1;
        }
    }
    if (tris_seen != m->count) FAIL("%u of %u triangles are in no leaf", m->count - tris_seen, m->count);
    if (reached != b->nodes_used) FAIL("%u of %u nodes are unreachable", b->nodes_used - reached, b->nodes_used);
    /* Traversal sizes its stack from depth: one too small overruns it. (0: not
     * known yet, before bvh_finish.) */
    if (b->depth != 0 && b->depth != deepest)
        FAIL("depth is %u, but the tree has %u levels below the root", b->depth, deepest);
    rc = 0;
out:
    free(seen_node);
    free(seen_tri);
    free(stack);
    free(level);
    return rc;
}

static double sah_sum(const bvh *b, sah_params p, bvh_metrics *mt)
{
    const bvh_node *nodes = b->nodes;
    double root_area = aabb_area(node_box(&nodes[0]));
    double sum = 0.0;
    for (uint32_t i = 0; i < b->nodes_used; i++) {
        const bvh_node *n = &nodes[i];
        /* A zero-area root (all triangles at one point or on one line) leaves no
         * area to weigh by: count every node as if hit by every ray. */
        double rel = root_area > 0.0 ? aabb_area(node_box(n)) / root_area : 1.0;
        if (n->tri_count > 0) {
            sum += p.c_isect * n->tri_count * rel;
            if (mt) {
                mt->leaves++;
                if (n->tri_count > mt->max_leaf) mt->max_leaf = n->tri_count;
                mt->leaf_hist[n->tri_count < 16 ? n->tri_count : 16]++;
            }
        } else {
            sum += p.c_trav * rel;
        }
    }
    return sum;
}

double bvh_sah_cost(const bvh *b, sah_params p)
{
    if (b->tri_count == 0) return 0.0;
    return sah_sum(b, p, NULL);
}

int bvh_equal(const bvh *a, const bvh *b)
{
    return a->nodes_used == b->nodes_used && a->tri_count == b->tri_count &&
           memcmp(a->nodes, b->nodes, a->nodes_used * sizeof *a->nodes) == 0 &&
           memcmp(a->tri_idx, b->tri_idx, a->tri_count * sizeof *a->tri_idx) == 0;
}

bvh_metrics bvh_compute_metrics(const bvh *b, sah_params p)
{
    bvh_metrics mt;
    memset(&mt, 0, sizeof mt);
    mt.nodes = b->nodes_used;
    mt.depth = b->depth;
    mt.memory_bytes = (uint64_t)b->nodes_used * sizeof(bvh_node) + (uint64_t)b->tri_count * sizeof(uint32_t);
    if (b->tris) mt.memory_bytes += (uint64_t)b->tri_count * sizeof(tri);
    if (b->tri_count == 0) { mt.leaves = 1; mt.leaf_hist[0] = 1; return mt; }
    mt.sah = sah_sum(b, p, &mt);
    return mt;
}
