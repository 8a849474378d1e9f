/* binning.h - lesson 04's builder: binned SAH (Wald 2007), on one thread or several.
 *
 * Instead of sorting the centroids and trying all 3(N-1) planes (lesson 02), each
 * axis of a node is cut into K equal intervals ("bins") between its smallest and
 * largest centroid; the triangles are counted into the bins in one pass, and the
 * SAH is evaluated only at the K-1 planes between bins. Lesson 03's rule decides
 * whether the best of them is worth a split. The steps of slide 31 are functions
 * here, so that a test (or a student) can run them one at a time on one node. */
#ifndef PBVH_LESSON04_BINNING_H
#define PBVH_LESSON04_BINNING_H

#include <float.h>
#include <stddef.h>
#include <stdint.h>
#include "common/bvh.h"
#include "lessons/03_termination/termination.h"

#define BINS_MIN 2
#define BINS_MAX 256
/* The default bin count. build/04_binning --all prints the curve and the pick of
 * its rule: the fewest bins whose tree is within 1% of the full sweep's SAH on every
 * scene it sums over, those of at least 1000 triangles that some K splits (main.c
 * says why 1%). On 2026-12-24 (`taskset -c 0 build/04_binning --all`; box centres
 * as centroids: mesh.c) the worst of those scenes was 3.6% above the sweep with 8
 * bins, 1.6% with 16, 0.8% with 32 and 0.5% with 64 (the means 1.8, 0.9, 0.5 and
 * 0.2%), at 1.16x, 1.22x, 1.24x and 1.30x the build time of the fastest K: the
 * rule picks 32. The times move from run to run on this shared machine (reviews on
 * the other CPU read 1.16x-1.55x); the excesses do not. Against the bench's bar of
 * 2% from Embree's tree: on 15 real meshes (the bench's four and 11 more from
 * scenes/cache) the adaptive count (node_bins) from 32 gave 0.988-1.011 of Embree's
 * SAH, and from 16 up to 1.015 (0.3-1.4% worse per mesh), for a build about 2%
 * faster. */
#define BINS_DEFAULT 32
#define THREADS_MAX 16
/* Meshes smaller than this build on one thread whatever is asked: starting threads
 * costs more than it saves. With threads, subtrees of at least SHARE_MIN triangles
 * are offered to the other threads (binning_threads.c). */
#define THREADS_MIN_TRIS 8192u
#define SHARE_MIN 1024u

typedef struct {
    sah_params sah;
    int bins;        /* K, BINS_MIN..BINS_MAX */
    int threads;     /* 1: the plain build; 2..THREADS_MAX: subtrees as tasks */
    int adaptive;    /* 0: K bins at every node; 1: fewer at small nodes (node_bins) */
} binned_options;
/* The options build_binned takes for NULL: K = BINS_DEFAULT, adaptive, one thread,
 * C_trav = C_isect = 1 (an initializer, for static options too). */
#define BINNED_OPTIONS_DEFAULT { { 1.0f, 1.0f }, BINS_DEFAULT, 1, 1 }

/* The bins used at a node of n triangles. Fixed: K. Adaptive: min(K, 4 + n/5), so
 * that a node of 100 triangles gets 24 and one of 20 gets 8. The sweep, the clearing
 * and the children's boxes cost per occupied bin, and at a small node nearly every
 * bin is occupied; the binning and the partition cost per triangle whatever K is.
 * Embree's binned builder has the same idea with min(K, 4 + n/20) (BinMapping in
 * its heuristic_binning.h). Measured here against fixed K = 32 (build time: the
 * median of 4 alternating runs of best-of-15 builds, on the bunny and the elephant;
 * SAH on the four real meshes): 4 + n/20 builds 12% faster, at +1.6% to +2.3% SAH;
 * 4 + n/5 (this one) 6-7% faster, at +0.3% to +0.5%; 8 + n/4 2% faster, at +0.1%
 * (bunny and dragon). These were measured with the vertices' mean as centroids, the
 * rule before 2026-12-18 (mesh.c). */
static inline int node_bins(int k, int adaptive, uint32_t n)
{
    uint32_t a = 4 + n / 5;
    return adaptive && a < (uint32_t)k ? (int)a : k;
}

/* Builder for the lesson driver: opts points to a binned_options. The tree does not
 * depend on the thread count: it is the same, byte for byte. */
int build_binned(bvh *b, const mesh *m, const void *opts, char *err, size_t errlen);
/* The most memory build_binned has allocated at once for n triangles, counted from
 * its allocations: the nodes (room for 2n-1), tri_idx and the prim_refs (each as
 * bvh_alloc_large takes it), each thread's bins, and the threads' task pool. The
 * mesh is not counted. */
size_t build_binned_peak_bytes(uint32_t n, int threads);

/* --- Step 3: the intervals, efficiently and accurately ---------------------
 *
 * The bin of a centroid coordinate c in [cmin, cmax] is
 * floor(K (c - cmin) / (cmax - cmin)). A division per triangle and axis is slow, so
 * we multiply by a scale computed once per node and axis. The naive scale
 * K / (cmax - cmin) does NOT stay in range: at c == cmax the product is
 * (cmax - cmin) * fl(K / (cmax - cmin)), which in exact arithmetic is K itself, one
 * past the last bin (the formula's interval is half open, and cmax is its end).
 * Only when rounding takes the quotient or the product below K does the floor
 * land in bin K-1; otherwise it is K. In float, K is what most maximal centroids
 * get (88% of the random ranges of test_04_binning, which prints the figure).
 * Wald's remedy is a slightly smaller scale, K (1 - eps) /
 * (cmax - cmin); we take eps = 2^-20, far above float's rounding error (a few
 * 2^-24), so every finite product stays below K. The clamp below, which inf needs
 * anyway, would keep the index in range without it; eps stays as Wald's form, and
 * the lesson's figures were measured with it. It has a price: every boundary moves
 * by 2^-20 of a bin, so a centroid exactly on one (frequent where the extent is a
 * power of two or a few ulps wide) goes to the bin below. Without eps, trees' SAH
 * moved by at most 0.06% on 8 scenes (a reviewer's throwaway build, 2026-12-24).
 *
 * The scale is computed in double: in float, K / extent overflows to inf for
 * extents below about 1e-37 (subnormal centroids), and then 0 * inf is NaN. Even
 * in double the scale would not fit in a float there, so below 2^-60 the
 * difference c - cmin is first multiplied by pre = 2^100, which is exact (a power
 * of two, and no overflow: c - cmin is below 2^40 then), and the scale is taken for
 * the extent times 2^100. Clamping the scale to FLT_MAX instead, as this code did
 * before 2026-12-18, put every centroid of such a node into bin 0: no axis could
 * be split, and a sphere of radius 1e-40 became one leaf of 1600 triangles.
 * The product below is never NaN; it can be inf (c - cmin overflows when the extent
 * passes FLT_MAX, coordinates near 1.7e38). Converting inf or NaN to int is
 * undefined behaviour, so the clamp to K-1 comes BEFORE the conversion, as a
 * comparison (one minss) that also catches them. Rounding is monotone, so a larger
 * c never gets a smaller bin, and c == cmin always gets bin 0.
 *
 * Binning and partitioning both start from bin_coord (the partition through
 * bin_left_of, below), so a triangle always goes to the side of the bin it was
 * counted in: the children are exactly the ones scored. */
typedef struct { float cmin, pre, scale, last; } bin_axis;

static inline bin_axis bin_axis_make(float cmin, float cmax, int k)
{
    bin_axis a = { cmin, 1.0f, 0.0f, (float)(k - 1) };
    double extent = (double)cmax - (double)cmin;
    if (extent > 0.0) {
        if (extent < 0x1p-60) a.pre = 0x1p100f;
        /* At most K / 2^-60 (or K / (2^-149 * 2^100)): well inside float. */
        a.scale = (float)((double)k * (1.0 - 0x1p-20) / (extent * a.pre));
    }
    return a;       /* extent 0: every centroid goes to bin 0 */
}
/* The bin coordinate before its floor: what both questions below are asked of. */
static inline float bin_coord(bin_axis a, float c)
{
    return (c - a.cmin) * a.pre * a.scale;
}
static inline int bin_index(bin_axis a, float c)
{
    float b = bin_coord(a, c);
    return (int)(b < a.last ? b : a.last);
}
/* Step 6 asks, of each centroid, whether it lies left of the plane after bin `last`
 * (0 <= last <= K-2): bin_index(a, c) <= last. For the same coordinate b that is
 * b < last + 1. The build's b is never below 0 (c >= cmin), and for b >= 0 the
 * floor of b is at most `last` exactly when b is below last + 1; a b that the clamp
 * takes to K-1, inf and NaN among them, fails both tests, since last + 1 <= K-1.
 * So this is the same answer without the clamp and the conversion; the partition
 * passes last + 1 as a float (exact: at most 255). gcc 12 compiled the clamp there
 * into a branch: with the comparison the elephant's build took 20.9 ms instead of
 * 23.0, the cow's 1.11 instead of 1.25 (the same trees; docs/measurements.md, tenth session).
 * test_04_binning checks that the two forms agree on every plane: exactly on it and
 * one float below, past the top, on inf and on NaN. */
static inline int bin_left_of(bin_axis a, float c, float last_plus_one)
{
    return bin_coord(a, c) < last_plus_one;
}

/* The index of the lowest set bit of u (u != 0): the sweep walks a node's occupied
 * bins through a bit mask (binning.c). */
static inline int lowest_bit(uint64_t u)
{
#if defined(__GNUC__)
    return __builtin_ctzll(u);
#else
    int i = 0;
    while (!(u & 1)) { u >>= 1; i++; }
    return i;
#endif
}

/* --- Boxes -------------------------------------------------------------------
 *
 * A box with a fourth lane that nothing reads (0 in the boxes we fill): growing
 * one is then a loop of four min and four max that gcc -O2 turns into one minps and
 * one maxps, in plain C99. The helpers take and return boxes by value: an
 * accumulator then stays in registers, where one reached through a pointer makes
 * every step wait for the store of the step before. f_min, f_max: vec.h. */
typedef struct { float lo[4], hi[4]; } box4;

static inline box4 box4_empty(void)
{
    box4 b;
    for (int a = 0; a < 4; a++) { b.lo[a] = FLT_MAX; b.hi[a] = -FLT_MAX; }
    return b;
}
static inline box4 box4_union(box4 b, const box4 *x)
{
    for (int a = 0; a < 4; a++) { b.lo[a] = f_min(b.lo[a], x->lo[a]); b.hi[a] = f_max(b.hi[a], x->hi[a]); }
    return b;
}
/* b grown by the point p[0..3]. */
static inline box4 box4_add_point(box4 b, const float *p)
{
    for (int a = 0; a < 4; a++) { b.lo[a] = f_min(b.lo[a], p[a]); b.hi[a] = f_max(b.hi[a], p[a]); }
    return b;
}
/* Half the surface area, in double: an extent of a box from -3e38 to 3e38 overflows
 * float, and 1e20 * 1e20 would too. The SAH only needs ratios of areas. */
static inline double half_area(const box4 *b)
{
    double ex = (double)b->hi[0] - b->lo[0], ey = (double)b->hi[1] - b->lo[1], ez = (double)b->hi[2] - b->lo[2];
    return ex * ey + ey * ez + ez * ex;
}

/* --- The data of one build ---------------------------------------------------- */

/* What the builder works on: one record per triangle, copied out of the mesh once
 * so that every pass streams through memory instead of chasing indices. The
 * records are partitioned in place together with tri_idx, which keeps the same
 * order: refs[i] describes triangle tri_idx[i]. */
typedef struct {
    box4 box;             /* the triangle's bounds */
    float c[4];           /* the point it is binned by, c[3] = 0: its centroid (the mesh's,
                           * its box's centre), or below a node whose centroids
                           * coincide, its lower corner (refs_key_corners) */
} prim_ref;

/* The bins of all three axes of one node. */
typedef struct {
    box4 box[3][BINS_MAX];          /* union of the boxes of the bin's triangles */
    uint32_t count[3][BINS_MAX];
} bin_set;

typedef struct {
    sah_split s;          /* axis (-1: no plane separates anything), left_count, cost */
    int bin;              /* the plane lies after this bin: left = bins 0..bin */
    bin_axis ax;          /* that axis's bins, which the partition reuses as they are */
    box4 left, right;     /* the children's boxes */
} binned_split;

/* --- The steps, for one node ---------------------------------------------------- */

/* Steps 1 and 2 for the root (binning_refs.c): the prim_refs of triangles from..to-1 of m (and
 * idx[i] = i), the bounds of their boxes and the bounds of their centroids. */
void refs_make(const mesh *m, prim_ref *refs, uint32_t *idx, uint32_t from, uint32_t to, box4 *bounds,
               box4 *cbounds);
/* Steps 3 to 5: the best of the 3(K-1) binned planes of a node of half area
 * `area` (> 0) whose centroids lie in cb. The bins must be empty on entry
 * (bin_set_clear once) and are left empty: clearing only the bins a node used keeps
 * small nodes cheap. */
void bin_set_clear(bin_set *bins);
/* A node whose centroids all coincide while its boxes do not (squares nested around
 * one centre) has no centroid plane: binned_split_task then bins it by the boxes'
 * lower corners instead. refs_key_corners puts each lower corner in place of the
 * centroid and gives their bounds in kb; it returns 0, changing nothing, when
 * the corners coincide too (then the boxes differ at most by the rounding of their
 * centres, and the node stays a leaf). The corners stay: every node below has the
 * same common centroid, so it comes here again (binning_refs.c). */
int refs_key_corners(prim_ref *refs, uint32_t count, box4 *kb);
binned_split binned_best_split(const prim_ref *refs, uint32_t count, double area, const box4 *cb, int k,
                               sah_params p, bin_set *bins);
/* Step 6: move the triangles of bins 0..s->bin of axis s->s.axis (binned by s->ax)
 * to the front (refs and idx alike) and return how many there are (always
 * s->s.left_count); also the children's centroid bounds, for their step 2. */
uint32_t binned_partition(prim_ref *refs, uint32_t *idx, uint32_t count, const binned_split *s, box4 *left_cb,
                          box4 *right_cb);

/* --- Nodes as tasks (binning.c builds them one after another, binning_threads.c
 * on several threads) -------------------------------------------------------------- */

typedef struct {
    uint32_t node;              /* its slot; its box, first and count are in the node */
    uint32_t desc;              /* threaded layout: the first slot reserved for its descendants */
    uint32_t depth;             /* its level below the root: the tree's depth comes from these */
    box4 cb;                    /* step 2: bounds of its centroids, from its parent's partition */
} binned_task;

typedef struct binned_build binned_build;
struct binned_build {
    bvh *b;
    prim_ref *refs;             /* in the order of b->tri_idx */
    int k, adaptive;            /* binned_options' bins and adaptive */
    sah_params p;
    /* NULL: children take the next free slots (b->nodes_used), one task after the
     * other. Otherwise children go to reserved slots, and a task large enough to be
     * worth it is handed to share() instead of being built here. */
    void (*share)(binned_build *B, binned_task t);
    void *pool;
};

/* Split the node of task t, or leave it a leaf (return 0). On a split, kids[0] is
 * the child to build first (fewer triangles, left on a tie) and kids[1] the other. */
int binned_split_task(binned_build *B, const binned_task *t, bin_set *bins, binned_task kids[2]);
/* Build everything below task t, depth first; return the deepest level of the
 * nodes it made (t's own when it stays a leaf; tasks handed to share() not counted). */
uint32_t binned_build_subtree(binned_build *B, binned_task t, bin_set *bins);
/* build_binned with threads > 1 uses these two (binning_threads.c): refs_make with
 * the triangles shared out among the threads, and binned_build_subtree of the root
 * with subtrees as tasks. B has everything but share and pool. */
void refs_make_threads(const mesh *m, prim_ref *refs, uint32_t *idx, int threads, box4 *bounds, box4 *cbounds);
uint32_t binned_build_threads(binned_build *B, binned_task root, int threads);

#endif
