/* binning.c - LESSON 04: binned SAH construction (Wald 2007).
 *
 * What it shows: lesson 02 finds the best SAH plane exactly, by sorting; here each
 * node's centroid range is cut into K equal bins per axis, every triangle is counted
 * into its bin in one pass over the node, and only the K-1 planes between bins are
 * scored. No sort is needed (lesson 02 sorts once, O(N log N), and then walks each
 * node's sorted lists); a node costs O(N + K), and the tree loses little:
 * main.c measures how little, against K. Lesson 03's sah_split_worth_it ends the
 * recursion. The six steps of slide 31 are marked "Step n" below. A node whose
 * centroids are all one point has its boxes' lower corners binned instead.
 * What bins cannot do: separate triangles whose centroids are equal. A sphere of
 * 20,000 triangles moved to 1e7, where floats are 1 apart, snaps to three values
 * per axis: 19,952 slivers of zero area, whose centroids take 26 points. No centroid
 * plane parts equal centroids, however many bins (K = 4 to 256 all give SAH
 * 1106.8); the sweep, which also cuts runs of equal centroids in index order, peels
 * the slivers into leaves of their own, of no cost (SAH 36.3). A ray tests all
 * 20,000 triangles in both trees. (Measured with a throwaway program: sphere:20000
 * plus 1e7 on every axis, and 64 x 48 camera rays.)
 *
 * What makes it fast:
 * - the triangles' boxes and centroids are copied once into prim_refs, which are
 *   partitioned in place along with tri_idx, so every pass streams through memory;
 * - the three axes are binned in the same pass, with 4-lane boxes (box4);
 * - a node is read to bin it, to partition it and (each child's half) for the
 *   children's centroid bounds, and never re-fitted: the children's boxes come
 *   out of the bins;
 * - only the bins a node occupies are swept and cleared, so that the many small
 *   nodes near the leaves cost little even with many bins;
 * - the partition has no data-dependent branch (it asks bin_left_of, which has no
 *   clamp to compile into one);
 * - a node of two triangles, which has one split only, becomes a leaf without
 *   bins when that split is not worth it (most of them do);
 * - optionally (binned_options.adaptive), a small node gets fewer bins than K
 *   (node_bins in binning.h): its sweep then costs less, for a slightly worse tree.
 * binning_refs.c makes the prim_refs (and the root's steps 1 and 2) and swaps in
 * the corner keys; binning_threads.c builds the same tree on several threads.
 * Lecture: slides 28-32. The driver is main.c, the benchmark bench.c. */
#include <assert.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "binning.h"

/* Keep the plane if it beats the best so far (ties: the first one stays). */
static inline void consider(binned_split *best, double *best_sum, double sum, int axis, uint32_t left, int bin)
{
    if (sum < *best_sum) { *best_sum = sum; best->s.axis = axis; best->s.left_count = left; best->bin = bin; }
}

/* Step 5 for axis a, over its m occupied bins occ[0..m-1] in order. An empty bin
 * adds nothing, and the plane after it makes the same partition as the plane before
 * it, so empty bins are left out. From the right: the area and count of everything
 * right of each plane; from the left: the cost of each plane. */
static void sweep_bins(const bin_set *bins, const int *occ, int m, int a, binned_split *best, double *best_sum)
{
    double right_area[BINS_MAX];
    uint32_t right_count[BINS_MAX], n = 0;
    box4 side = box4_empty();
    for (int q = m - 1; q >= 1; q--) {          /* q: the plane just left of occupied bin q */
        n += bins->count[a][occ[q]];
        side = box4_union(side, &bins->box[a][occ[q]]);
        right_area[q] = half_area(&side);
        right_count[q] = n;
    }
    n = 0;
    side = box4_empty();
    for (int q = 1; q < m; q++) {
        n += bins->count[a][occ[q - 1]];
        side = box4_union(side, &bins->box[a][occ[q - 1]]);
        consider(best, best_sum, half_area(&side) * n + right_area[q] * right_count[q], a, n, occ[q - 1]);
    }
}

/* Step 4: populate the bins of all three axes in one pass over the node, and note
 * the occupied bins in a bit mask per axis, `words` 64-bit words each (used[a *
 * words + w]): the scan of all K bins of every node was the hottest line of the
 * build's profile (perf, dragon), paid in full by the many small nodes. Inlined
 * with words = 1 for K <= 64, so that those pay nothing for the wider masks.
 * Above 64 bins the occupied ones were found by scanning all K counts: with 256
 * bins at every node the bunny built in 41 ms, and with these masks in 26. */
typedef char bins_max_is_whole_words[BINS_MAX % 64 == 0 ? 1 : -1];
#if defined(__GNUC__)
#define FILL_INLINE static inline __attribute__((always_inline))
#else
#define FILL_INLINE static inline
#endif
FILL_INLINE void fill_bins(const prim_ref *refs, uint32_t count, const bin_axis ax[3], bin_set *bins,
                           uint64_t *used, int words)
{
    for (uint32_t i = 0; i < count; i++) {
        const prim_ref *r = &refs[i];
        int bx = bin_index(ax[0], r->c[0]), by = bin_index(ax[1], r->c[1]), bz = bin_index(ax[2], r->c[2]);
        bins->count[0][bx]++; bins->box[0][bx] = box4_union(bins->box[0][bx], &r->box);
        bins->count[1][by]++; bins->box[1][by] = box4_union(bins->box[1][by], &r->box);
        bins->count[2][bz]++; bins->box[2][bz] = box4_union(bins->box[2][bz], &r->box);
        used[(words > 1 ? bx >> 6 : 0)] |= (uint64_t)1 << (bx & 63);
        used[words + (words > 1 ? by >> 6 : 0)] |= (uint64_t)1 << (by & 63);
        used[2 * words + (words > 1 ? bz >> 6 : 0)] |= (uint64_t)1 << (bz & 63);
    }
}

binned_split binned_best_split(const prim_ref *refs, uint32_t count, double area, const box4 *cb, int k,
                               sah_params p, bin_set *bins)
{
    binned_split best;
    memset(&best, 0, sizeof best);
    best.s.axis = -1;
    best.s.cost = INFINITY;
    double best_sum = INFINITY;
    /* Step 3: the intervals, one per axis. An axis is live when its largest
     * centroid is not in bin 0, the smallest one's: otherwise (all centroids equal
     * on it) no plane separates anything, and the axis is skipped. */
    bin_axis ax[3];
    int live = 0;
    for (int a = 0; a < 3; a++) {
        ax[a] = bin_axis_make(cb->lo[a], cb->hi[a], k);
        live |= (bin_index(ax[a], cb->hi[a]) > 0) << a;
    }
    if (!live) return best;
    best.left = best.right = box4_empty();
    if (count == 2) {
        /* Two triangles (a third of all nodes): on every live axis the smaller
         * centroid is in bin 0 and the larger in a later one, so the one plane is the
         * one between them, and the first live axis wins the tie. That is what the
         * bins would give, without filling and sweeping them. */
        int a = (live & 1) ? 0 : (live & 2) ? 1 : 2, lo = refs[1].c[a] < refs[0].c[a];
        best.left = refs[lo].box;
        best.right = refs[1 - lo].box;
        best.s.axis = a;
        best.s.left_count = 1;
        best.bin = 0;
        best.ax = ax[a];
        best_sum = half_area(&best.left) + half_area(&best.right);
    } else {
        /* Step 4 (fill_bins). */
        uint64_t used[3 * (BINS_MAX / 64)];
        const int words = (k + 63) >> 6;
        if (words == 1) {
            used[0] = used[1] = used[2] = 0;
            fill_bins(refs, count, ax, bins, used, 1);
        } else {
            memset(used, 0, sizeof used);
            fill_bins(refs, count, ax, bins, used, words);
        }
        /* Step 5: sweep the occupied bins of each axis, keeping the cheapest plane. */
        int occ[3][BINS_MAX], nocc[3];
        for (int a = 0; a < 3; a++) {
            int m = 0;
            if (live >> a & 1) {
                if (words == 1) {
                    for (uint64_t u = used[a]; u; u &= u - 1) occ[a][m++] = lowest_bit(u);
                } else {
                    for (int w = 0; w < words; w++)
                        for (uint64_t u = used[a * words + w]; u; u &= u - 1) occ[a][m++] = 64 * w + lowest_bit(u);
                }
                sweep_bins(bins, occ[a], m, a, &best, &best_sum);
            } else {
                occ[a][m++] = 0;                /* everything went to bin 0 */
            }
            nocc[a] = m;
        }
        /* The children's boxes are the unions of the best axis's bins on either
         * side (the plane lies after an occupied bin with another one after it, so
         * the first loop stops inside occ). Then leave the bins empty for the next
         * node: only the occupied ones need it. Two plain loops for the boxes, not a
         * test per bin inside the clearing: 1-2% faster on the cow, elk and bull. */
        if (best.s.axis >= 0) {
            int a = best.s.axis, q = 0;
            for (; occ[a][q] <= best.bin; q++) best.left = box4_union(best.left, &bins->box[a][occ[a][q]]);
            for (; q < nocc[a]; q++) best.right = box4_union(best.right, &bins->box[a][occ[a][q]]);
        }
        const box4 empty = box4_empty();
        for (int a = 0; a < 3; a++)
            for (int q = 0; q < nocc[a]; q++) {
                bins->box[a][occ[a][q]] = empty;
                bins->count[a][occ[a][q]] = 0;
            }
        if (best.s.axis < 0) return best;
        best.ax = ax[best.s.axis];
    }
    /* cost = C_trav + C_isect (A_L N_L + A_R N_R) / A_P: lesson 02's formula. */
    best.s.cost = sah_cost_of_sum(p, best_sum, area);
    return best;
}

uint32_t binned_partition(prim_ref *refs, uint32_t *idx, uint32_t count, const binned_split *s, box4 *left_cb,
                          box4 *right_cb)
{
    /* Step 6: use the best position, through the same bins as the binning (the same
     * bin_axis and bin coordinate, not ones made again: bin_left_of in binning.h),
     * never a comparison with a plane's position in space: a plane computed in
     * floating point can disagree with the bins about a centroid right next to it,
     * and the children would not be the ones scored (test_04_binning checks that
     * they are). */
    int a = s->s.axis;
    bin_axis ax = s->ax;
    assert(s->bin >= 0 && s->bin < (int)ax.last);          /* some bin lies right of the plane */
    const float last_plus_one = (float)(s->bin + 1);
    /* Lomuto's scheme without a branch: every triangle is swapped to the end of the
     * left part, which only grows when the triangle belongs there. Which side a
     * triangle goes to is hard to predict, and a mispredicted branch costs more than
     * the copy. */
    uint32_t j = 0;
    for (uint32_t i = 0; i < count; i++) {
        int go_left = bin_left_of(ax, refs[i].c[a], last_plus_one);
        prim_ref t = refs[i];
        uint32_t ti = idx[i];
        refs[i] = refs[j]; idx[i] = idx[j];
        refs[j] = t;       idx[j] = ti;
        j += (uint32_t)go_left;
    }
    /* The children's centroid bounds, for their step 2. */
    box4 lcb = box4_empty(), rcb = box4_empty();
    for (uint32_t i = 0; i < j; i++) lcb = box4_add_point(lcb, refs[i].c);
    for (uint32_t i = j; i < count; i++) rcb = box4_add_point(rcb, refs[i].c);
    *left_cb = lcb;
    *right_cb = rcb;
    return j;
}

int binned_split_task(binned_build *B, const binned_task *t, bin_set *bins, binned_task kids[2])
{
    bvh_node *n = &B->b->nodes[t->node];
    uint32_t first = n->left_first, count = n->tri_count;
    if (count < 2) return 0;
    /* Step 1: the spatial bounds are the node's box, set when its parent split.
     * A box of zero area (all its triangles on one line, or one point) is one no ray
     * can tell from its children: a leaf, and no division by zero below. */
    box4 box = { { n->bmin[0], n->bmin[1], n->bmin[2], 0.0f }, { n->bmax[0], n->bmax[1], n->bmax[2], 0.0f } };
    double area = half_area(&box);
    if (!(area > 0.0)) return 0;
    /* Two triangles allow one split only, one triangle per side, whose cost needs no
     * bins (binned_best_split finds that same sum). Most such nodes stay leaves
     * (98% on the cow): when the split is not worth it, stop before steps 3 to 5. */
    prim_ref *refs = B->refs + first;
    if (count == 2) {
        sah_split only = { 0, 1, sah_split_cost(B->p, half_area(&refs[0].box), 1, half_area(&refs[1].box), 1, area) };
        if (!sah_split_worth_it(B->p, &only, count)) return 0;
    }
    /* Step 2: the centroid bounds came with the task. Steps 3 to 5: */
    int k = node_bins(B->k, B->adaptive, count);
    binned_split s = binned_best_split(refs, count, area, &t->cb, k, B->p, bins);
    /* No centroid extent on any axis: bin the lower corners instead (binning.h), in
     * the same steps 3 to 6. The children's centroids are still the one point. */
    box4 key = t->cb;
    int corners = s.s.axis < 0 && refs_key_corners(refs, count, &key);
    if (corners) s = binned_best_split(refs, count, area, &key, k, B->p, bins);
    if (!sah_split_worth_it(B->p, &s.s, count)) return 0;         /* lesson 03's rule */
    binned_task l, r;
    uint32_t left = binned_partition(refs, B->b->tri_idx + first, count, &s, &l.cb, &r.cb);
    if (corners) l.cb = r.cb = t->cb;
    assert(left == s.s.left_count);
    /* With consistent bins neither side can be empty; never make an empty child. */
    if (left == 0 || left == count) return 0;
    uint32_t slot = t->desc;
    if (!B->share) { slot = B->b->nodes_used; B->b->nodes_used += 2; }
    bvh_node *L = &B->b->nodes[slot], *R = L + 1;
    memcpy(L->bmin, s.left.lo, sizeof L->bmin); memcpy(L->bmax, s.left.hi, sizeof L->bmax);
    memcpy(R->bmin, s.right.lo, sizeof R->bmin); memcpy(R->bmax, s.right.hi, sizeof R->bmax);
    L->left_first = first;        L->tri_count = left;
    R->left_first = first + left; R->tri_count = count - left;
    n->left_first = slot;
    n->tri_count = 0;
    l.node = slot;
    r.node = slot + 1;
    int right_first = count - left < left;
    kids[0] = right_first ? r : l;
    kids[1] = right_first ? l : r;
    /* Reserved slots (binning_threads.c): a subtree of n triangles has at most 2n-2
     * descendants. This pair took the first two; then come kids[0]'s, then kids[1]'s. */
    kids[0].depth = kids[1].depth = t->depth + 1;
    kids[0].desc = t->desc + 2;
    kids[1].desc = t->desc + 2 + 2 * ((right_first ? count - left : left) - 1);
    return 1;
}

uint32_t binned_build_subtree(binned_build *B, binned_task t, bin_set *bins)
{
    /* Depth first, the smaller child first while the other waits on the stack. Each
     * waiting task stands beside a node at most half its parent's size, so the
     * stack never holds more than log2(N) < 31 of them, however deep the tree. */
    binned_task stack[32];
    int sp = 0;
    uint32_t deepest = t.depth;
    for (;;) {
        binned_task kids[2];
        if (t.depth > deepest) deepest = t.depth;
        if (binned_split_task(B, &t, bins, kids)) {
            if (B->share && B->b->nodes[kids[1].node].tri_count >= SHARE_MIN) B->share(B, kids[1]);
            else stack[sp++] = kids[1];
            t = kids[0];
            continue;
        }
        if (sp == 0) return deepest;
        t = stack[--sp];
    }
}

int build_binned(bvh *b, const mesh *m, const void *opts, char *err, size_t errlen)
{
    static const binned_options defaults = BINNED_OPTIONS_DEFAULT;
    const binned_options *o = opts ? opts : &defaults;
    uint32_t n = m->count;
    memset(b, 0, sizeof *b);
    if (o->bins < BINS_MIN || o->bins > BINS_MAX || o->threads < 1 || o->threads > THREADS_MAX) {
        snprintf(err, errlen, "bins must be %d..%d and threads 1..%d", BINS_MIN, BINS_MAX, THREADS_MAX);
        return -1;
    }
    /* bvh_init without its two passes over the triangles: ours follow. (Blocks of
     * 2 MB and more go on huge pages: see bvh_alloc_large.) */
    if (bvh_prepare(b, m, err, errlen) != 0) return -1;
    prim_ref *refs = bvh_alloc_large((size_t)(n > 0 ? n : 1) * sizeof *refs);
    if (!refs) {
        bvh_free(b);
        snprintf(err, errlen, "out of memory for a BVH over %u triangles", n);
        return -1;
    }
    int threads = n >= THREADS_MIN_TRIS ? o->threads : 1;
    box4 bounds;
    binned_task root = { 0, 1, 0, { { 0 }, { 0 } } };
    if (threads > 1) refs_make_threads(m, refs, b->tri_idx, threads, &bounds, &root.cb);
    else refs_make(m, refs, b->tri_idx, 0, n, &bounds, &root.cb);
    for (int a = 0; a < 3; a++)
        /* Box centres of finite vertices are finite: only centroids left over from
         * other vertices (no mesh_update_centroids after a change) can fail here. */
        if (n > 0 && !(isfinite(root.cb.lo[a]) && isfinite(root.cb.hi[a]))) {
            bvh_free(b);
            free(refs);
            snprintf(err, errlen, "a triangle's centroid is not finite (out of date: see mesh_update_centroids)");
            return -1;
        }
    bvh_node *r = &b->nodes[0];
    memcpy(r->bmin, bounds.lo, sizeof r->bmin);
    memcpy(r->bmax, bounds.hi, sizeof r->bmax);
    r->left_first = 0;
    r->tri_count = n;
    b->tri_count = n;
    b->nodes_used = 1;
    binned_build B = { b, refs, o->bins, o->adaptive != 0, o->sah, NULL, NULL };
    /* The depth, known from the tasks, spares bvh_finish its walk of the tree
     * (3.8% of the elephant's build and finish in perf; 27.7 -> 27.1 ms). */
    if (threads > 1) {
        b->depth = binned_build_threads(&B, root, threads);
    } else {
        bin_set bins;                /* 28 KB */
        bin_set_clear(&bins);
        b->depth = binned_build_subtree(&B, root, &bins);
    }
    free(refs);
    return 0;
}
