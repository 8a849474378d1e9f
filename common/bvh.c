/* bvh.c - node storage, the building blocks builders share, and traversal. */
/* madvise and MADV_HUGEPAGE (see bvh_alloc_large); the rest is C99 and POSIX. */
#define _DEFAULT_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <float.h>
#include <sys/mman.h>
#include "bvh.h"

/* Every first write to a 4 KB page costs a page fault, ~12 us each on the benchmark
 * machine (a VM; measured), and a build over 1M triangles writes 115 MB: without
 * huge pages a third of lesson 04's build time went to 28k faults. With 2 MB pages
 * there are 512 times fewer. Intel Embree does the same for its arena
 * (madvise(MADV_HUGEPAGE), seen with strace). From 2 MB up, not only from 32 MB:
 * glibc gives back the memory of a freed block once other allocations come between
 * two builds, and then the 13 MB of an 89k-triangle build cost 3,300 faults again
 * (measured: 51 ms instead of 32 when builds alternate with Embree's). Smaller
 * blocks are aligned to a cache line only.
 * A block is rounded up to whole 2 MB pages: the part of a block past its last
 * whole huge page would get 4 KB pages, and a fault each. On the bunny (75k
 * triangles: blocks of 4.8, 3.6 and 2.7 MB) a build took 468-654 faults before, and
 * 61-138 with this and subtree_depth's own stack (perf stat -e page-faults), and
 * 23.9-25.2 ms instead of 27.7-29.5 (best of 20 builds, 4 alternating pairs); the
 * elephant's build (89k) was ~4% slower in the same runs.
 * The price is up to 2 MB more memory per block (bvh_large_bytes gives the size
 * taken; a 2 MB page is backed in full once any byte of it is written, so the
 * nodes' unused capacity at the end of their block costs nothing). */
#define HUGE_PAGE ((size_t)2 << 20)
#define HUGE_MIN ((size_t)2 << 20)
size_t bvh_large_bytes(size_t bytes)
{
    return bytes >= HUGE_MIN && bytes <= SIZE_MAX - HUGE_PAGE ? (bytes + HUGE_PAGE - 1) / HUGE_PAGE * HUGE_PAGE : bytes;
}

void *bvh_alloc_large(size_t bytes)
{
    void *p = NULL;
    if (bytes >= HUGE_MIN) {
        bytes = bvh_large_bytes(bytes);
        if (posix_memalign(&p, HUGE_PAGE, bytes) != 0) return NULL;
#ifdef MADV_HUGEPAGE
        madvise(p, bytes, MADV_HUGEPAGE);    /* a hint: if refused, 4 KB pages */
#endif
        return p;
    }
    return posix_memalign(&p, 64, bytes) == 0 ? p : NULL;
}

int bvh_alloc(bvh *b, uint32_t n)
{
    memset(b, 0, sizeof *b);
    /* A binary tree with at most one triangle per leaf has at most 2N-1 nodes. */
    b->nodes_cap = n > 0 ? 2 * n - 1 : 1;
    /* Left children have odd indices (the root is 0; pairs are taken two at a time
     * after it). Starting the array 32 bytes into a cache line puts every sibling
     * pair, which traversal always reads together, into one 64-byte line: one miss
     * instead of two for a pair that straddles lines. */
    bvh_node *raw = bvh_alloc_large(((size_t)b->nodes_cap + 1) * sizeof *raw);
    b->nodes = raw ? raw + 1 : NULL;
    b->tri_idx = bvh_alloc_large((size_t)(n > 0 ? n : 1) * sizeof *b->tri_idx);
    if (!b->nodes || !b->tri_idx) {
        bvh_free(b);
        return -1;
    }
    return 0;
}

int bvh_prepare(bvh *b, const mesh *m, char *err, size_t errlen)
{
    memset(b, 0, sizeof *b);
    long bad = mesh_find_nonfinite(m);
    if (bad >= 0) {
        snprintf(err, errlen, "triangle %ld has a NaN or infinite coordinate", bad);
        return -1;
    }
    if (bvh_alloc(b, m->count) != 0) {
        snprintf(err, errlen, "out of memory for a BVH over %u triangles", m->count);
        return -1;
    }
    return 0;
}

int bvh_init(bvh *b, const mesh *m, char *err, size_t errlen)
{
    if (bvh_prepare(b, m, err, errlen) != 0) return -1;
    uint32_t n = m->count;
    for (uint32_t i = 0; i < n; i++) b->tri_idx[i] = i;
    b->tri_count = n;
    b->nodes_used = 1;
    b->nodes[0].left_first = 0;
    b->nodes[0].tri_count = n;
    bvh_fit_leaf(b, m, 0);
    /* An empty root still has a box, the empty one (traversal leaves an empty
     * tree at once: a leaf of 0 triangles would read as an interior node). */
    return 0;
}

void bvh_free(bvh *b)
{
    if (b->nodes) free(b->nodes - 1);      /* see bvh_alloc */
    free(b->tris);
    free(b->tri_idx);
    memset(b, 0, sizeof *b);
}

uint32_t bvh_split_node_boxes(bvh *b, uint32_t node, uint32_t left_count, aabb left_box, aabb right_box)
{
    bvh_node *n = &b->nodes[node];
    uint32_t first = n->left_first, count = n->tri_count;
    uint32_t left = b->nodes_used;
    b->nodes_used += 2;
    bvh_node *l = &b->nodes[left], *r = &b->nodes[left + 1];
    l->left_first = first;
    l->tri_count = left_count;
    r->left_first = first + left_count;
    r->tri_count = count - left_count;
    node_set_box(l, left_box);
    node_set_box(r, right_box);
    n->left_first = left;
    n->tri_count = 0;
    return left;
}

static aabb range_bounds(const bvh *b, const mesh *m, uint32_t first, uint32_t count)
{
    aabb box = aabb_empty();
    for (uint32_t i = 0; i < count; i++) box = aabb_union(box, tri_bounds(&m->tris[b->tri_idx[first + i]]));
    return box;
}

uint32_t bvh_split_node(bvh *b, const mesh *m, uint32_t node, uint32_t left_count)
{
    const bvh_node *n = &b->nodes[node];
    uint32_t first = n->left_first, count = n->tri_count;
    return bvh_split_node_boxes(b, node, left_count, range_bounds(b, m, first, left_count),
                                range_bounds(b, m, first + left_count, count - left_count));
}

void bvh_fit_leaf(bvh *b, const mesh *m, uint32_t node)
{
    bvh_node *n = &b->nodes[node];
    node_set_box(n, range_bounds(b, m, n->left_first, n->tri_count));
}

static uint32_t subtree_depth(const bvh *b)
{
    /* Depth first with a stack of its own, so a degenerate chain of a million nodes
     * does not blow the C stack. The left child goes next and the right one waits,
     * so the stack holds at most one node per level: a small array on the C stack,
     * moved to the heap only for a tree deeper than that. (Not a level per node: a
     * fresh block that size, 350 KB on the bunny, is 86 pages to fault in.) A child
     * is followed only to a larger index, as in every tree bvh_validate accepts, so
     * even a broken tree cannot make this loop. */
    typedef struct { uint32_t node, level; } item;
    item local[128], *stack = local;
    size_t cap = sizeof local / sizeof local[0], sp = 0;
    uint32_t depth = 0;
    if (b->nodes_used == 0) return 0;
    stack[sp++] = (item){ 0, 0 };
    while (sp > 0) {
        item it = stack[--sp];
        if (it.level > depth) depth = it.level;
        const bvh_node *n = &b->nodes[it.node];
        uint32_t c = n->left_first;
        if (n->tri_count > 0 || c <= it.node || c >= b->nodes_used - 1) continue;
        if (sp + 2 > cap) {
            item *bigger = malloc(2 * cap * sizeof *bigger);
            if (!bigger) { if (stack != local) free(stack); return UINT32_MAX; }
            memcpy(bigger, stack, sp * sizeof *stack);
            if (stack != local) free(stack);
            stack = bigger;
            cap *= 2;
        }
        stack[sp++] = (item){ c + 1, it.level + 1 };
        stack[sp++] = (item){ c, it.level + 1 };
    }
    if (stack != local) free(stack);
    return depth;
}

void bvh_finish(bvh *b, const mesh *m)
{
    if (b->depth == 0) b->depth = subtree_depth(b);     /* 0: the builder did not say */
    /* Triangles in leaf order: random rays spent most of a triangle test waiting for
     * m->tris[tri_idx[i]], a load from anywhere in the mesh; in order, a leaf's
     * triangles share cache lines and the prefetcher sees them coming. */
    free(b->tris);
    b->tris = bvh_alloc_large((size_t)(b->tri_count > 0 ? b->tri_count : 1) * sizeof *b->tris);
    if (b->tris)
        for (uint32_t i = 0; i < b->tri_count; i++) b->tris[i] = m->tris[b->tri_idx[i]];
}

/* Nearest-child-first traversal. A step pushes at most one node per level it goes
 * down (one of two children) or three per two levels (three of four grandchildren),
 * so the stack never holds more than 2 * depth + 2 entries: a tree of depth 63 or
 * less needs no allocation. */
#define LOCAL_STACK 128

static inline int visit_leaf(const bvh *b, const mesh *m, const bvh_node *n, const ray *r,
                             tri_test test, hit *h, trav_stats *stats)
{
    int found = 0;
    uint32_t first = n->left_first, count = n->tri_count;
    const tri *tris = b->tris ? b->tris + first : NULL;
    for (uint32_t i = 0; i < count; i++) {
        uint32_t p = b->tri_idx[first + i];
        found |= tri_intersect(test, r, tris ? &tris[i] : &m->tris[p], p, h);
    }
    if (stats) stats->tris_tested += count;
    return found;
}

/* A hint to start loading a cache line (gcc and clang); elsewhere nothing. */
#if defined(__GNUC__)
#define PREFETCH(p) __builtin_prefetch(p)
#else
#define PREFETCH(p) ((void)(p))
#endif

typedef struct { uint32_t node; float entry; } stack_entry;

/* A node waiting to be visited, entered at `entry`. */
static inline void push(stack_entry *stack, uint32_t *sp, uint32_t node, float entry)
{
    stack[*sp].node = node;
    stack[(*sp)++].entry = entry;
}

/* Put the nearer of a pair of entries (and its node) first. */
static inline void nearer_first(float d[2], uint32_t node[2])
{
    if (d[0] > d[1]) {
        float t = d[0]; d[0] = d[1]; d[1] = t;
        uint32_t k = node[0]; node[0] = node[1]; node[1] = k;
    }
}

/* Start loading what a child of the pair being tested leads to: its own pair of
 * children, or a leaf's first triangle in the leaf-order copy. */
static inline void prefetch_next(const bvh_node *nodes, const tri *tris, const bvh_node *c)
{
    PREFETCH(c->tri_count && tris ? (const void *)(tris + c->left_first) : (const void *)(nodes + c->left_first));
}

/* The slab test of ray_box_entry_pad on a sibling pair at once: traversal always
 * tests both children, and they share one cache line (bvh_alloc). With SSE2 (every
 * x86-64) the two boxes' three axes go through the same instructions in 4-lane
 * registers, in the order ray_box_entry_pad uses per axis, so the distances are bit
 * for bit its own (tested). Measured in 11 alternating pairs of runs of both versions on
 * the four real meshes: about 10% more random rays per second (pairs from -3% to
 * +24%), primary rays unchanged; a whole bench run does not resolve a gain that size
 * from its run-to-run spread. Elsewhere, ray_box_entry_pad twice. */
#ifdef __SSE2__
#include <emmintrin.h>
/* on, of: the origin (times hs) moved by the pad for the near and the far planes,
 * as ray_box_entry_pad moves it. rdf: rd times SLAB_FAR_PAD, once per ray. */
typedef struct { __m128 on, of, rd, rdf, rs, hs, ihs, sign, xyz; } pair_ray;
static inline pair_ray pair_ray_make(const ray *r, float pad)
{
    pair_ray p;
    __m128 o = _mm_setr_ps(r->o.x, r->o.y, r->o.z, 0.0f);
    p.rd = _mm_setr_ps(r->rd.x, r->rd.y, r->rd.z, 0.0f);
    p.rdf = _mm_mul_ps(p.rd, _mm_set1_ps(SLAB_FAR_PAD));
    p.rs = _mm_setr_ps(r->rs.x, r->rs.y, r->rs.z, 1.0f);
    p.hs = _mm_setr_ps(r->hs.x, r->hs.y, r->hs.z, 1.0f);
    p.ihs = _mm_setr_ps(r->ihs.x, r->ihs.y, r->ihs.z, 1.0f);
    p.sign = _mm_castsi128_ps(_mm_setr_epi32(-r->sign[0], -r->sign[1], -r->sign[2], 0));
    __m128 oh = _mm_mul_ps(o, p.hs);
    __m128 toward = _mm_setr_ps(r->sign[0] ? -pad : pad, r->sign[1] ? -pad : pad, r->sign[2] ? -pad : pad, 0.0f);
    __m128 step = _mm_mul_ps(toward, p.hs);
    p.on = _mm_add_ps(oh, step);
    p.of = _mm_sub_ps(oh, step);
    /* The fourth lane holds left_first or tri_count: cleared, it cannot be a
     * subnormal float, which would slow the arithmetic down on some processors. */
    p.xyz = _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0));
    return p;
}
/* scaled: the ray's slab scales rs and hs are not all 1 (ray.h); a constant at each
 * call, so the usual rays pay nothing for them. */
static inline void pair_entry(const pair_ray *r, const bvh_node *pair, float limit, float d[2], int scaled)
{
    __m128 a0 = _mm_loadu_ps(pair[0].bmin), a1 = _mm_loadu_ps(pair[0].bmax);
    __m128 b0 = _mm_loadu_ps(pair[1].bmin), b1 = _mm_loadu_ps(pair[1].bmax);
    /* Near and far plane per axis: min and max trade places where d < 0. */
    __m128 da = _mm_and_ps(_mm_xor_ps(a0, a1), r->sign), db = _mm_and_ps(_mm_xor_ps(b0, b1), r->sign);
    __m128 an = _mm_and_ps(_mm_xor_ps(a0, da), r->xyz), af = _mm_and_ps(_mm_xor_ps(a1, da), r->xyz);
    __m128 bn = _mm_and_ps(_mm_xor_ps(b0, db), r->xyz), bf = _mm_and_ps(_mm_xor_ps(b1, db), r->xyz);
    __m128 wna, wnb, wfa, wfb, tna, tnb, tfa, tfb;
    if (scaled) {
        wna = _mm_mul_ps(_mm_sub_ps(_mm_mul_ps(an, r->hs), r->on), r->rs);
        wnb = _mm_mul_ps(_mm_sub_ps(_mm_mul_ps(bn, r->hs), r->on), r->rs);
        wfa = _mm_mul_ps(_mm_sub_ps(_mm_mul_ps(af, r->hs), r->of), r->rs);
        wfb = _mm_mul_ps(_mm_sub_ps(_mm_mul_ps(bf, r->hs), r->of), r->rs);
        tna = _mm_mul_ps(_mm_mul_ps(wna, r->rd), r->ihs);
        tnb = _mm_mul_ps(_mm_mul_ps(wnb, r->rd), r->ihs);
        tfa = _mm_mul_ps(_mm_mul_ps(wfa, r->rdf), r->ihs);
        tfb = _mm_mul_ps(_mm_mul_ps(wfb, r->rdf), r->ihs);
    } else {
        wna = _mm_sub_ps(an, r->on); wnb = _mm_sub_ps(bn, r->on);
        wfa = _mm_sub_ps(af, r->of); wfb = _mm_sub_ps(bf, r->of);
        tna = _mm_mul_ps(wna, r->rd);
        tnb = _mm_mul_ps(wnb, r->rd);
        tfa = _mm_mul_ps(wfa, r->rdf);
        tfb = _mm_mul_ps(wfb, r->rdf);
    }
    /* Lanes 0 and 1 now carry box a and box b. Fold in x, then y, then z; max(new,
     * acc) keeps acc when new is NaN, as "tn > t0 ? tn : t0" does. */
    __m128 nlo = _mm_unpacklo_ps(tna, tnb), nhi = _mm_unpackhi_ps(tna, tnb);
    __m128 flo = _mm_unpacklo_ps(tfa, tfb), fhi = _mm_unpackhi_ps(tfa, tfb);
    __m128 t0 = _mm_max_ps(nlo, _mm_set1_ps(RAY_TMIN));
    t0 = _mm_max_ps(_mm_movehl_ps(nlo, nlo), t0);
    t0 = _mm_max_ps(nhi, t0);
    __m128 t1 = _mm_min_ps(flo, _mm_set1_ps(limit));
    t1 = _mm_min_ps(_mm_movehl_ps(flo, flo), t1);
    t1 = _mm_min_ps(fhi, t1);
    __m128 in = _mm_cmple_ps(t0, t1);
    __m128 e = _mm_or_ps(_mm_and_ps(in, t0), _mm_andnot_ps(in, _mm_set1_ps(INFINITY)));
    d[0] = _mm_cvtss_f32(e);
    d[1] = _mm_cvtss_f32(_mm_shuffle_ps(e, e, 1));
}
#else
typedef struct { const ray *r; float pad; } pair_ray;
static inline pair_ray pair_ray_make(const ray *r, float pad) { pair_ray p = { r, pad }; return p; }
static inline void pair_entry(const pair_ray *p, const bvh_node *pair, float limit, float d[2], int scaled)
{
    (void)scaled;
    d[0] = ray_box_entry_pad(p->r, pair[0].bmin, pair[0].bmax, limit, p->pad);
    d[1] = ray_box_entry_pad(p->r, pair[1].bmin, pair[1].bmax, limit, p->pad);
}
#endif

void bvh_pair_entry(const ray *r, const bvh_node *pair, float tmax, float pad, float d[2])
{
    pair_ray p = pair_ray_make(r, pad);
    pair_entry(&p, pair, slab_limit(tmax), d, r->scaled);
}

/* How far traversal grows every box: 2^-20 of the largest finite magnitude among
 * the ray's origin and the root's box. finish_hit accepts a hit up to 2^-21 of the
 * largest magnitude among the origin and the triangle (at most the root's) outside
 * the triangle's box; a box test of the exact box would cull such a hit, which
 * brute force keeps. A ray aimed within 8 ulps of an edge two triangles share
 * along an axis, with the triangles in two leaves, then missed both (322 of 1.56M
 * such rays, README). The pad leaves 2^-21 for the rounding of the moved origin
 * and of b - o (at most 2^-23 of the magnitude). Computed per ray, from the root's
 * box: a few operations against the tens of pair tests that follow. */
/* The smallest pad: in a scene below 2^-126 the relative pad underflows to 0, while
 * a box entered and left on one face there gets subnormal distances that round
 * apart by 2^-149 each, which the relative far pad cannot cover (a review: 153 of
 * 20,000 rays near the shared edges of a grid at 2^-140 missed). 8 of the smallest
 * subnormals in space; it changes nothing from 2^-126 up. */
#define BOX_PAD_MIN 0x1p-146f
static inline float box_pad(const bvh *b, const ray *r)
{
    const bvh_node *root = &b->nodes[0];
#ifdef __SSE2__
    /* The same maximum, four lanes at a time (the fourth lane of the root's loads
     * holds integers: masked off). Against the scalar loop below, elephant random rays
     * 2.48-2.55 Mrays/s instead of 2.40-2.41 and primary rays 10.05-10.43 instead of
     * 9.76-10.03 (a throwaway loop, 3 alternating pairs). */
    const __m128 abs = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff)), big = _mm_set1_ps(FLT_MAX);
    const __m128 xyz = _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0));
    __m128 o = _mm_and_ps(_mm_setr_ps(r->o.x, r->o.y, r->o.z, 0.0f), abs);
    __m128 lo = _mm_and_ps(_mm_loadu_ps(root->bmin), _mm_and_ps(abs, xyz));
    __m128 hi = _mm_and_ps(_mm_loadu_ps(root->bmax), _mm_and_ps(abs, xyz));
    o = _mm_and_ps(o, _mm_cmple_ps(o, big));                 /* NaN and inf left out */
    __m128 m = _mm_max_ps(o, _mm_max_ps(lo, hi));
    m = _mm_max_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(1, 0, 3, 2)));
    m = _mm_max_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(2, 3, 0, 1)));
    return f_max(0x1p-20f * _mm_cvtss_f32(m), BOX_PAD_MIN);
#else
    const float v[9] = { r->o.x, r->o.y, r->o.z, root->bmin[0], root->bmin[1], root->bmin[2],
                         root->bmax[0], root->bmax[1], root->bmax[2] };
    float m = 0.0f;
    for (int k = 0; k < 9; k++) {
        float a = fabsf(v[k]);
        m = a > m && a <= FLT_MAX ? a : m;    /* NaN and inf left out */
    }
    return f_max(0x1p-20f * m, BOX_PAD_MIN);
#endif
}

/* Inlined into traverse_plain and traverse_scaled, so that `scaled` is a constant
 * in each (gcc and clang); elsewhere an ordinary function. */
#if defined(__GNUC__)
#define TRAVERSE_INLINE static inline __attribute__((always_inline))
#else
#define TRAVERSE_INLINE static
#endif
TRAVERSE_INLINE int traverse(const bvh *b, const mesh *m, const ray *r, tri_test test, hit *h,
                             int any, trav_stats *stats, int scaled)
{
    /* The empty tree (and a bvh a refused build left zeroed) has nothing to visit;
     * its root counts as visited. */
    if (b->tri_count == 0) {
        if (stats) stats->nodes_visited += 1;
        return 0;
    }
    /* Before bvh_finish, depth 0 means "not known" in a tree of more than one node:
     * then the worst case, a chain, of depth (nodes_used - 1) / 2. */
    size_t need = b->depth > 0 || b->nodes_used <= 1 ? 2 * (size_t)b->depth + 2 : (size_t)b->nodes_used + 1;
    stack_entry local[LOCAL_STACK];
    stack_entry *stack = local;
    if (need > LOCAL_STACK) {
        stack = malloc(need * sizeof *stack);
        if (!stack) { fprintf(stderr, "out of memory for a traversal stack\n"); abort(); }
    }
    const bvh_node *nodes = b->nodes;
    const tri *tris = b->tris;
    const float pad = box_pad(b, r);
    const pair_ray pr = pair_ray_make(r, pad);
    float limit = slab_limit(h->t);   /* from h->t, kept in a register; renewed after each leaf */
    uint32_t sp = 0;
    int found = 0;
    uint64_t visited = 1;
    const bvh_node *n = &nodes[0];
    /* An interior root's own box is not tested: its children's boxes lie inside it,
     * so a ray that misses it misses them, and it costs one pair test either way (a
     * miss counts 3 nodes visited, or 5 where the two-level step below starts).
     * Measured with the prefetch of a leaf's triangles (below), in 4 alternating
     * runs of bench_04_binning on the bunny and the armadillo: random rays 0.33-0.35x Embree before, 0.35-0.36
     * without this test, 0.35-0.39 with both (8 runs); primary rays unchanged within
     * the runs' spread. A root leaf keeps the test, with the same pad as every
     * box: it has no children to cull for it, and may be large (identical
     * centroids make one of any size; without the test identical:20000 rendered at
     * half speed). (The empty mesh's root, of tri_count 0, which would read as an
     * interior node, was left above.) */
    if (n->tri_count > 0 && ray_box_entry_pad(r, n->bmin, n->bmax, limit, pad) == INFINITY) goto done;
    for (;;) {
        if (n->tri_count > 0) {
            found |= visit_leaf(b, m, n, r, test, h, stats);
            limit = slab_limit(h->t);
            if (any && found) break;
        } else {
            /* Both children lie in one cache line (bvh_alloc); while their boxes are
             * tested, the lines they lead to are already asked for (prefetch_next). */
            uint32_t left = n->left_first;
            const bvh_node *c = &nodes[left];
            if (c[0].tri_count == 0 && c[1].tri_count == 0) {
                /* Two levels in one step. Both children are interior: test their four
                 * children, two pairs in two lines, and not the children's own boxes,
                 * which contain them (a ray that misses a box misses what lies inside
                 * it, the same rounding included: the slab test is monotone in the
                 * planes). The two pair tests do not wait on each other, and the
                 * branches that pick the next node come once for two levels: the
                 * step's time goes to predicting them (docs/measurements.md, the
                 * fifth and eleventh sessions). The same
                 * answers bit for bit (7.08M rays, a throwaway differential program
                 * over every builder and scene kind). A throwaway loop, two sets of 2
                 * alternating pairs: random rays +10% to +21% on the four real
                 * meshes, the cow and random:200000; primary rays 0 to +10% on the
                 * bunny, armadillo and elephant, -2% to +6% on the dragon, -3% to -6%
                 * on the cow, +23% on random:200000. Doing the same where one child
                 * is a leaf (three boxes) was up to 4% slower than this. */
                uint32_t g0 = c[0].left_first, g1 = c[1].left_first;
                for (int k = 0; k < 2; k++) {
                    prefetch_next(nodes, tris, &nodes[g0 + k]);
                    prefetch_next(nodes, tris, &nodes[g1 + k]);
                }
                float e[2], f[2];
                pair_entry(&pr, &nodes[g0], limit, e, scaled);
                pair_entry(&pr, &nodes[g1], limit, f, scaled);
                visited += 4;
                /* Each pair nearer first, then the pair with the nearer entry first.
                 * (The one-level steps ordered the pairs by the children's own boxes,
                 * not tested here; the answer does not depend on the order, since
                 * take_hit breaks ties by index, only how soon closer hits cull.) */
                uint32_t en[2] = { g0, g0 + 1 }, fn[2] = { g1, g1 + 1 };
                nearer_first(e, en);
                nearer_first(f, fn);
                if (e[0] > f[0]) {
                    float t0 = e[0], t1 = e[1];
                    uint32_t u0 = en[0], u1 = en[1];
                    e[0] = f[0]; e[1] = f[1]; en[0] = fn[0]; en[1] = fn[1];
                    f[0] = t0; f[1] = t1; fn[0] = u0; fn[1] = u1;
                }
                if (f[1] != INFINITY) push(stack, &sp, fn[1], f[1]);
                if (f[0] != INFINITY) push(stack, &sp, fn[0], f[0]);
                if (e[0] != INFINITY) {
                    if (e[1] != INFINITY) push(stack, &sp, en[1], e[1]);
                    n = &nodes[en[0]];
                    continue;
                }
            } else {
                /* One level: the nearer child first; the farther one waits on the stack. */
                prefetch_next(nodes, tris, &c[0]);
                prefetch_next(nodes, tris, &c[1]);
                float d[2];
                pair_entry(&pr, c, limit, d, scaled);
                visited += 2;
                uint32_t cn[2] = { left, left + 1 };
                nearer_first(d, cn);
                if (d[0] != INFINITY) {
                    if (d[1] != INFINITY) push(stack, &sp, cn[1], d[1]);
                    n = &nodes[cn[0]];
                    continue;
                }
            }
        }
        /* Pop, skipping nodes that begin beyond the closest hit found since they were
         * pushed. Equal distance is still visited: a hit there may have a lower index. */
        for (;;) {
            if (sp == 0) goto done;
            sp--;
            if (stack[sp].entry <= limit) break;
        }
        n = &nodes[stack[sp].node];
    }
done:
    if (stats) stats->nodes_visited += visited;
    if (stack != local) free(stack);
    return found;
}

static int traverse_plain(const bvh *b, const mesh *m, const ray *r, tri_test test, hit *h, int any,
                          trav_stats *stats)
{
    return traverse(b, m, r, test, h, any, stats, 0);
}
static int traverse_scaled(const bvh *b, const mesh *m, const ray *r, tri_test test, hit *h, int any,
                           trav_stats *stats)
{
    return traverse(b, m, r, test, h, any, stats, 1);
}

void bvh_intersect(const bvh *b, const mesh *m, const ray *r, tri_test test, hit *h, trav_stats *stats)
{
    (r->scaled ? traverse_scaled : traverse_plain)(b, m, r, test, h, 0, stats);
}

int bvh_occluded(const bvh *b, const mesh *m, const ray *r, tri_test test, float tmax, trav_stats *stats)
{
    hit h = hit_none(tmax);
    return (r->scaled ? traverse_scaled : traverse_plain)(b, m, r, test, &h, 1, stats);
}
