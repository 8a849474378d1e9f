/* BENCH 04 - the binned build against Intel Embree 3 (or 4), on one thread and on two, and
 * traversal of the tree against Embree's, from one run on one machine.
 *
 * Prints, per mesh (the four real meshes; the largest of them, the elephant, subdivided
 * twice to 1.42M triangles, the "subdivided scene of at least 1M triangles";
 * and 1M random triangles, its "random" one, the harder of the two):
 *   1. build: ours on one thread (K = BINS_DEFAULT, adaptive: fewer bins at small
 *      nodes, binning.h's node_bins, as Embree's builder does) and Embree's rtcCommitScene
 *      (device "threads=1", RTC_BUILD_QUALITY_MEDIUM), in ms and Mtri/s; the SAH
 *      cost of our tree and of the binary tree Embree's builder makes through
 *      rtcBuildBVH (same quality, same costs), by the same formula; our two-thread
 *      build, its speed-up over the one-thread build on the fastest CPU, and whether
 *      its tree is byte for byte the one-thread one;
 *      the peak memory of our build per triangle;
 *   2. traversal, one thread, closest hit: bvh_intersect over our best binned tree
 *      (K = BINS_DEFAULT at every node and C_trav = 2: traced_build; built once
 *      more, untimed; watertight and Moller-Trumbore tests) and rtcIntersect1 over
 *      Embree's scene, on the same rays: 1024x1024 primary rays (in 8x8 tiles), and
 *      1M random rays (origins in the scene's box, uniform directions); Mrays/s, the ratio to
 *      Embree, and how many answers are wrong against the double-precision
 *      reference (see count_wrong). Embree runs
 *      twice: as it comes, with the kernels it picks for the processor (with AVX2 or
 *      AVX-512, 8 boxes per node: --embree-verbose prints the choice),
 *      and held to SSE2 ("isa=sse2", 4 boxes per node), the instruction set of our
 *      2-box test.
 * Everything on one thread runs on one CPU (harness_pin_bench: BENCH_CPU, else the lowest
 * this process may use; printed at the top): on the benchmark machine the two CPUs
 * are slowed unequally by the host's other work (harness.h), and our primary rays
 * once ran at 0.57x Embree on the one and 0.48x on the other, Embree's 3.5% apart.
 * The two-thread builds get every CPU back for their run.
 * Timings are medians of REPS rounds after a warm-up (the clock of harness.h), and in
 * each round ours and Embree's run back to back, so that a slow spell of the shared
 * machine slows both: ratios are the medians of the rounds' ratios. Every timed tree
 * is checked with bvh_validate. Without Embree (libembree-dev, built with
 * -DHAVE_EMBREE=3 and -lembree3, or -DHAVE_EMBREE=4 and -lembree4: Debian 12 has
 * Embree 3, Debian 13 Embree 4; .ci/embree-flags finds which) the Embree columns say
 * so and the rest still runs. The two differ here only in rtcIntersect1, which lost
 * its context argument in Embree 4.
 * After the traversal table it lists, for every traced row below its bar, each round's
 * Mrays/s of ours and Embree's (note_rounds). At the end it tallies the issue's
 * targets over the scenes of the run: which scenes meet each, and the figures of
 * those that do not.
 * Run:     make bench (which installs libembree-dev where it can, fetches the real
 *          meshes and then builds), or
 *          build/bench_04_binning SCENE... for other scenes (any scene name or file);
 *          --embree-verbose lets Embree print the kernels it picks (verbose=2)
 * Slides:  28-32 (binning, its speed). */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "common/brute.h"
#include "common/camera.h"
#include "common/harness.h"
#include "common/report.h"
#include "common/rng.h"
#include "common/scene.h"
#include "lessons/04_binning/binning.h"
#ifdef HAVE_EMBREE
#if HAVE_EMBREE == 4
#include <embree4/rtcore.h>
#else
#include <embree3/rtcore.h>
#endif
#endif

#define REPS 7
static const char *const default_scenes[] = { "bunny", "armadillo", "elephant", "dragon", "elephant:1000000",
                                              "random:1000000" };
#define MAX_SCENES 16

/* --- Builds, timed ---------------------------------------------------------- */

/* faults: the page faults the timed part took (thread_page_faults), -1 where unknown. */
typedef struct { double wall, cpu, faults; } build_time;

/* The timed build: BINS_DEFAULT bins, fewer at small nodes. The adaptive count
 * builds about 6% faster than the fixed one, at +0.3-0.5% SAH (node_bins gives the
 * figures; build/04_binning's curve has it as "K32a"). */
static const binned_options timed_build = BINNED_OPTIONS_DEFAULT;
/* The tree traversal runs on: the best one for it, K bins at every node and
 * C_trav = 2 (lesson 03's rule with a node step priced at two triangle tests:
 * fewer, larger leaves). Against C_trav = 1, in a throwaway loop of the same
 * traversal (CPU 0, 2 alternating pairs, the same answers): random rays +1% to +2%
 * on bunny, armadillo, elephant and dragon, 0% to +2.5% on the cow, elk, pig, homer
 * and lion, +11% on 1M random triangles (0.264-0.274 against 0.241-0.246 Mrays/s);
 * primary rays 0% to +5% on the four, -3% to +2% on the five small ones, the same
 * on 1M random triangles. C_trav 1.5, 2.5 and 3 were no better (docs/measurements.md, tenth session). */
static const binned_options traced_build = { { 2.0f, 1.0f }, BINS_DEFAULT, 1, 0 };

/* The first column of the tables: scene_tag's short name, cut to 16 characters
 * (elephant_1000000 whole). */
#define TAG_WIDTH 16

static int pinned_cpu = -1;   /* harness_pin's answer in main: the CPU, or -1 */

/* One build of ours, the way an application that rebuilds would run it: build and
 * bvh_finish (timed: Embree's commit also lays out its leaves), then check the tree
 * (bvh_validate, and byte for byte *ref when given) and free it (not timed), so each
 * run reuses the memory of the one before. Without ref, the tree is kept in *keep.
 * A build on more than one thread gets every CPU back for its run (pinned_cpu).
 * Returns 0, or -1 when the build or a check fails. */
static int build_ours_once(const mesh *m, int threads, build_time *t, const bvh *ref, bvh *keep)
{
    if (threads > 1) harness_unpin();
    binned_options o = timed_build;
    o.threads = threads;
    char err[256];
    bvh b;
    long f0 = thread_page_faults();
    double w0 = now_ms(), c0 = thread_cpu_ms();
    if (build_binned(&b, m, &o, err, sizeof err) != 0) { fprintf(stderr, "build failed: %s\n", err); return -1; }
    bvh_finish(&b, m);
    double c1 = thread_cpu_ms(), w1 = now_ms();
    long f1 = thread_page_faults();
    t->wall = w1 - w0;
    t->cpu = c1 - c0;
    t->faults = f0 >= 0 && f1 >= 0 ? (double)(f1 - f0) : -1.0;
    int rc = 0;
    if (bvh_validate(&b, m, err, sizeof err) != 0) { fprintf(stderr, "invalid tree: %s\n", err); rc = -1; }
    if (ref && !bvh_equal(&b, ref)) { fprintf(stderr, "the builds differ (%d threads)\n", threads); rc = -1; }
    if (ref) bvh_free(&b);
    else *keep = b;
    if (threads > 1 && pinned_cpu >= 0) harness_pin_to(pinned_cpu);
    return rc;
}

/* REPS rounds after a warm-up one; in each, ours on one thread, ours on two and
 * Embree's commit run back to back (each after an untimed run of its own), so that
 * a slow spell of the shared machine touches all three alike. The figures are medians over the rounds, the ratios the
 * medians of the rounds' ratios. */
typedef struct { build_time one, two, theirs; double ratio_wall, ratio_cpu, speedup; } build_rounds;
typedef int (*other_build)(void *ctx, build_time *t);

static int time_builds(const mesh *m, bvh *keep, other_build theirs, void *ctx, build_rounds *out)
{
    double w1[REPS], c1[REPS], w2[REPS], c2[REPS], we[REPS], ce[REPS], rw[REPS], rc[REPS], sp[REPS];
    double f1[REPS], fe[REPS];
    build_time t1, t2, te = { 0, 0, -1.0 };
    int cpus[4], ncpus = harness_cpus(cpus, 4);      /* the first 4: each costs builds per round */
    int bad = build_ours_once(m, 1, &t1, NULL, keep);
    if (bad) return -1;
    bad |= build_ours_once(m, 2, &t2, keep, NULL);
    if (theirs) bad |= theirs(ctx, &te);
    for (int k = 0; k < REPS && !bad; k++) {
        /* Each timed build right after an untimed one of the same kind: otherwise the
         * other builder's allocations in between make glibc hand back memory, and the
         * next build pays its page faults again (elephant: 50 ms instead of 32). Both
         * are timed as an application that rebuilds would see them. */
        build_time warm;
        bad |= build_ours_once(m, 1, &warm, keep, NULL);
        bad |= build_ours_once(m, 1, &t1, keep, NULL);
        bad |= build_ours_once(m, 2, &t2, keep, NULL);
        if (theirs) bad |= theirs(ctx, &warm) | theirs(ctx, &te);
        /* The speed-up is over the fastest CPU's one-thread build: the two CPUs of
         * the benchmark machine are slowed unequally (harness.h), and over the pinned
         * one alone, two threads came out up to 2.5 times faster than one on a day
         * when CPU 0 ran at half the speed of CPU 1. */
        double fastest = t1.wall;
        for (int c = 0; c < ncpus && pinned_cpu >= 0 && !bad; c++) {
            if (cpus[c] == pinned_cpu || harness_pin_to(cpus[c]) < 0) continue;
            build_time other;
            bad |= build_ours_once(m, 1, &warm, keep, NULL);
            bad |= build_ours_once(m, 1, &other, keep, NULL);
            if (other.wall < fastest) fastest = other.wall;
            harness_pin_to(pinned_cpu);
        }
        f1[k] = t1.faults; fe[k] = te.faults;
        w1[k] = t1.wall; c1[k] = t1.cpu; w2[k] = t2.wall; c2[k] = t2.cpu; we[k] = te.wall; ce[k] = te.cpu;
        rw[k] = theirs ? t1.wall / te.wall : 0.0;
        rc[k] = theirs ? t1.cpu / te.cpu : 0.0;
        sp[k] = fastest / t2.wall;
    }
    if (bad) return -1;
    out->one.wall = harness_median(w1, REPS); out->one.cpu = harness_median(c1, REPS);
    out->two.wall = harness_median(w2, REPS); out->two.cpu = harness_median(c2, REPS);
    out->theirs.wall = harness_median(we, REPS); out->theirs.cpu = harness_median(ce, REPS);
    out->one.faults = harness_median(f1, REPS); out->theirs.faults = harness_median(fe, REPS);
    out->ratio_wall = harness_median(rw, REPS);
    out->ratio_cpu = harness_median(rc, REPS);
    out->speedup = harness_median(sp, REPS);
    return 0;
}

/* "ours/theirs" page faults for the table, "-" for an unknown count. */
static void fault_pair(char *out, size_t len, double ours, double theirs)
{
    char a[16] = "-", b[16] = "-";
    if (ours >= 0) snprintf(a, sizeof a, "%.0f", ours);
    if (theirs >= 0) snprintf(b, sizeof b, "%.0f", theirs);
    snprintf(out, len, "%s/%s", a, b);
}

/* --- Rays --------------------------------------------------------------------- */

typedef struct { vec3 o, d; } ray_in;

/* The camera's rays in the order a renderer traces them: tile by tile, 8 x 8 pixels
 * as in Embree's tutorials (TILE_SIZE_X and _Y in tutorial_device.h), the tiles in
 * rows and the pixels of a tile in rows. A ray's neighbours in the order then visit
 * mostly the same nodes. Ours and Embree's trace the same array. Against whole rows
 * of the image, on the 1M random triangles: ours 1.56 against 1.30 Mrays/s and
 * Embree's 3.24 against 2.96, so 0.48x instead of 0.44x (2 runs each); on the four
 * real meshes ours moved by -3% to +4%, Embree's by +0.3% to +2%, and no ratio by
 * more than 0.03 (docs/measurements.md, eleventh session). */
#define TILE 8
static ray_in *primary_rays(const mesh *m, int w, int h)
{
    ray_in *r = malloc((size_t)w * h * sizeof *r);
    if (!r) return NULL;
    camera cam = camera_frame(mesh_bounds(m));
    camera_basis cb = camera_basis_make(&cam, w, h);
    size_t i = 0;
    for (int ty = 0; ty < h; ty += TILE)
        for (int tx = 0; tx < w; tx += TILE)
            for (int y = ty; y < ty + TILE && y < h; y++)
                for (int x = tx; x < tx + TILE && x < w; x++, i++) {
                    ray q = camera_ray(&cb, x, y);
                    r[i].o = q.o;
                    r[i].d = q.d;
                }
    return r;
}

/* Origins uniform in the scene's box, directions uniform on the sphere. */
static ray_in *random_rays(const mesh *m, size_t n, uint64_t seed)
{
    ray_in *r = malloc(n * sizeof *r);
    if (!r) return NULL;
    aabb b = mesh_bounds(m);
    rng g = rng_seed(seed);
    for (size_t i = 0; i < n; i++) {
        /* One draw per statement, z first (the order gcc gave the earlier one-call form,
         * which C leaves open): the same rays with every compiler. */
        float oz = rng_range(&g, b.min.z, b.max.z), oy = rng_range(&g, b.min.y, b.max.y);
        float ox = rng_range(&g, b.min.x, b.max.x);
        r[i].o = v3(ox, oy, oz);
        float z = rng_range(&g, -1.0f, 1.0f), phi = rng_range(&g, 0.0f, 6.2831853f), s = sqrtf(1.0f - z * z);
        r[i].d = v3(s * cosf(phi), s * sinf(phi), z);
    }
    return r;
}

typedef struct { const bvh *b; const mesh *m; const ray_in *rays; size_t n; tri_test test; hit *hits; } our_trace;

static void run_our_trace(void *ctx)
{
    our_trace *t = ctx;
    for (size_t i = 0; i < t->n; i++) {
        ray r = ray_make(t->rays[i].o, t->rays[i].d);
        hit h = hit_none(INFINITY);
        bvh_intersect(t->b, t->m, &r, t->test, &h, NULL);
        t->hits[i] = h;
    }
}

/* --- Embree --------------------------------------------------------------------- */

#ifdef HAVE_EMBREE
static RTCScene embree_scene(RTCDevice dev, const mesh *m)
{
    RTCScene s = rtcNewScene(dev);
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_MEDIUM);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    /* Copied into Embree's own (padded) buffers: three vertices per triangle, as
     * our mesh stores them, and the index buffer 0, 1, 2, ... */
    float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                       3 * (size_t)m->count);
    unsigned *idx = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                            m->count);
    memcpy(v, m->tris, (size_t)m->count * sizeof *m->tris);
    for (size_t i = 0; i < 3 * (size_t)m->count; i++) idx[i] = (unsigned)i;
    rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_MEDIUM);
    rtcCommitGeometry(g);
    rtcAttachGeometry(s, g);
    rtcReleaseGeometry(g);
    return s;
}

/* Embree's build the same way: a fresh scene each run, made and filled (not timed),
 * committed (timed), released (not timed). With "threads=1" Embree builds on the
 * calling thread, so its CPU time is this thread's. */
typedef struct { RTCDevice dev; const mesh *m; } embree_build;

static int build_embree_once(void *ctx, build_time *t)
{
    embree_build *e = ctx;
    RTCScene s = embree_scene(e->dev, e->m);
    long f0 = thread_page_faults();
    double w0 = now_ms(), c0 = thread_cpu_ms();
    rtcCommitScene(s);
    double c1 = thread_cpu_ms(), w1 = now_ms();
    long f1 = thread_page_faults();
    rtcReleaseScene(s);
    t->wall = w1 - w0;
    t->cpu = c1 - c0;
    t->faults = f0 >= 0 && f1 >= 0 ? (double)(f1 - f0) : -1.0;
    return rtcGetDeviceError(e->dev) == RTC_ERROR_NONE ? 0 : -1;
}

/* Embree's binary tree, through rtcBuildBVH's callbacks, for its SAH cost. */
typedef struct enode enode;
struct enode {
    int leaf;
    uint32_t count;            /* leaf: triangles */
    float lo[3], hi[3];        /* its box */
    enode *child[2];
};

static void *e_create_node(RTCThreadLocalAllocator a, unsigned int n, void *user)
{
    (void)n; (void)user;
    enode *e = rtcThreadLocalAlloc(a, sizeof *e, 16);
    memset(e, 0, sizeof *e);
    return e;
}
static void e_set_children(void *node, void **child, unsigned int n, void *user)
{
    (void)user;
    enode *e = node;
    for (unsigned i = 0; i < n && i < 2; i++) e->child[i] = child[i];
}
static void e_set_bounds(void *node, const struct RTCBounds **b, unsigned int n, void *user)
{
    (void)node; (void)b; (void)n; (void)user;   /* boxes are taken from the leaves, below */
}
static void *e_create_leaf(RTCThreadLocalAllocator a, const struct RTCBuildPrimitive *p, size_t n, void *user)
{
    (void)user;
    enode *e = rtcThreadLocalAlloc(a, sizeof *e, 16);
    memset(e, 0, sizeof *e);
    e->leaf = 1;
    e->count = (uint32_t)n;
    for (int d = 0; d < 3; d++) { e->lo[d] = FLT_MAX; e->hi[d] = -FLT_MAX; }
    for (size_t i = 0; i < n; i++) {
        const float lo[3] = { p[i].lower_x, p[i].lower_y, p[i].lower_z }, hi[3] = { p[i].upper_x, p[i].upper_y, p[i].upper_z };
        for (int d = 0; d < 3; d++) { e->lo[d] = f_min(e->lo[d], lo[d]); e->hi[d] = f_max(e->hi[d], hi[d]); }
    }
    return e;
}

static double box_area(const float lo[3], const float hi[3])
{
    double ex = (double)hi[0] - lo[0], ey = (double)hi[1] - lo[1], ez = (double)hi[2] - lo[2];
    return 2.0 * (ex * ey + ey * ez + ez * ex);
}

/* Fill in inner boxes from the children, and sum the SAH terms (C_trav = C_isect
 * = 1, as bvh_sah_cost): interior nodes' areas plus leaves' N times area. */
static void e_walk(enode *e, double *sum, uint32_t *leaves)
{
    if (e->leaf) { *sum += e->count * box_area(e->lo, e->hi); (*leaves)++; return; }
    for (int d = 0; d < 3; d++) { e->lo[d] = FLT_MAX; e->hi[d] = -FLT_MAX; }
    for (int c = 0; c < 2; c++) {
        if (!e->child[c]) continue;
        e_walk(e->child[c], sum, leaves);
        for (int d = 0; d < 3; d++) {
            e->lo[d] = f_min(e->lo[d], e->child[c]->lo[d]);
            e->hi[d] = f_max(e->hi[d], e->child[c]->hi[d]);
        }
    }
    *sum += box_area(e->lo, e->hi);
}

static double embree_sah(RTCDevice dev, const mesh *m)
{
    struct RTCBuildPrimitive *prims = malloc(((size_t)m->count + 1) * sizeof *prims);
    for (uint32_t i = 0; i < m->count; i++) {
        aabb b = tri_bounds(&m->tris[i]);
        struct RTCBuildPrimitive p = { b.min.x, b.min.y, b.min.z, 0, b.max.x, b.max.y, b.max.z, i };
        prims[i] = p;
    }
    RTCBVH bvh = rtcNewBVH(dev);
    struct RTCBuildArguments a = rtcDefaultBuildArguments();
    a.byteSize = sizeof a;
    a.buildQuality = RTC_BUILD_QUALITY_MEDIUM;
    a.maxBranchingFactor = 2;
    a.maxDepth = 64;
    a.sahBlockSize = 1;
    a.minLeafSize = 1;
    a.maxLeafSize = RTC_BUILD_MAX_PRIMITIVES_PER_LEAF;
    a.traversalCost = 1.0f;
    a.intersectionCost = 1.0f;
    a.bvh = bvh;
    a.primitives = prims;
    a.primitiveCount = m->count;
    a.primitiveArrayCapacity = m->count;
    a.createNode = e_create_node;
    a.setNodeChildren = e_set_children;
    a.setNodeBounds = e_set_bounds;
    a.createLeaf = e_create_leaf;
    enode *root = rtcBuildBVH(&a);
    double sum = 0.0;
    uint32_t leaves = 0;
    e_walk(root, &sum, &leaves);
    /* bvh_sah_cost counts the root as an interior node too: the same formula. */
    double sah = sum / box_area(root->lo, root->hi);
    rtcReleaseBVH(bvh);
    free(prims);
    return sah;
}

typedef struct { RTCScene s; const ray_in *rays; size_t n; hit *hits; } embree_trace;

static void run_embree_trace(void *ctx)
{
    embree_trace *t = ctx;
    /* Both set the flag for incoherent rays, which both versions take by default. */
#if RTC_VERSION_MAJOR < 4
    struct RTCIntersectContext ic;
    rtcInitIntersectContext(&ic);
#else
    struct RTCIntersectArguments args;
    rtcInitIntersectArguments(&args);
#endif
    for (size_t i = 0; i < t->n; i++) {
        struct RTCRayHit rh;
        rh.ray.org_x = t->rays[i].o.x; rh.ray.org_y = t->rays[i].o.y; rh.ray.org_z = t->rays[i].o.z;
        rh.ray.dir_x = t->rays[i].d.x; rh.ray.dir_y = t->rays[i].d.y; rh.ray.dir_z = t->rays[i].d.z;
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = INFINITY;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.ray.time = 0.0f;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
#if RTC_VERSION_MAJOR < 4
        rtcIntersect1(t->s, &ic, &rh);
#else
        rtcIntersect1(t->s, &rh, &args);
#endif
        t->hits[i] = hit_none(INFINITY);
        if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) { t->hits[i].t = rh.ray.tfar; t->hits[i].prim = rh.hit.primID; }
    }
}
#endif

/* --- Who is right -------------------------------------------------------------- */

/* Two answers are the same when both miss or both hit at the same t. */
static int same_answer(const hit *a, const hit *b)
{
    if (a->prim == NO_HIT || b->prim == NO_HIT) return a->prim == NO_HIT && b->prim == NO_HIT;
    return fabs((double)a->t - b->t) <= 1e-5 * fabs((double)b->t);   /* relative: any scale */
}

/* The reference costs N triangle tests per ray, far too many for every ray (1M
 * rays x 75k triangles), and it is only needed where the answers differ: where ours
 * and Embree's agree, both are right or both wrong the same way. So we check every
 * ray where ours (either test) and Embree's disagree, plus a fixed sample of about
 * AGREE_SAMPLE rays where they agree, to see that "both wrong" does not happen.
 * Without Embree (emb NULL), the rays where our two tests disagree, and the sample.
 * wrong[] and graze[]: ours watertight, ours Moller, Embree's. Returns the number of
 * rays checked. */
#define AGREE_SAMPLE 500
static size_t count_wrong(const mesh *m, const ray_in *rays, size_t n, const hit *wt, const hit *mt,
                          const hit *emb, size_t *disagree, size_t wrong[3], size_t graze[3])
{
    size_t checked = 0, every = n / AGREE_SAMPLE + 1;
    *disagree = 0;
    for (int k = 0; k < 3; k++) wrong[k] = graze[k] = 0;
    for (size_t i = 0; i < n; i++) {
        const hit *other = emb ? &emb[i] : &mt[i];
        int differ = !same_answer(&wt[i], other) || !same_answer(&mt[i], other);
        *disagree += (size_t)!same_answer(&wt[i], other);
        if (!differ && i % every != 0) continue;
        double o[3] = { rays[i].o.x, rays[i].o.y, rays[i].o.z }, d[3] = { rays[i].d.x, rays[i].d.y, rays[i].d.z };
        hit_d ref = brute_intersect_double(m, o, d, INFINITY);
        const hit *answers[3] = { &wt[i], &mt[i], other };
        for (int k = 0; k < (emb ? 3 : 2); k++) {
            int j = brute_judge(m, o, d, answers[k], ref);
            wrong[k] += (size_t)(j == JUDGE_WRONG);
            graze[k] += (size_t)(j == JUDGE_GRAZING);
        }
        checked++;
    }
    return checked;
}

/* --- The report ------------------------------------------------------------------ */

/* Node visits and triangle tests per ray, in a separate pass: counting slows the
 * timed runs. */
static void per_ray_counts(const bvh *b, const mesh *m, const ray_in *rays, size_t n, double *nodes, double *tris)
{
    trav_stats st = { 0, 0 };
    for (size_t i = 0; i < n; i++) {
        ray r = ray_make(rays[i].o, rays[i].d);
        hit h = hit_none(INFINITY);
        bvh_intersect(b, m, &r, TRI_WATERTIGHT, &h, &st);
    }
    *nodes = (double)st.nodes_visited / (double)n;
    *tris = (double)st.tris_tested / (double)n;
}

/* Timed traversal rounds: in each, our two tests and Embree's (both devices, when
 * there) run back to back on the same rays, so that a slow spell of the shared
 * machine hits them all alike. Ratios are the median of the per-round ratios. */
#define TRACE_ROUNDS 5
/* The medians, and each round's times (ms) of ours and Embree's default device. */
typedef struct {
    double ours_wt, ours_mt, theirs, wt_ratio, mt_ratio, theirs_sse2, wt_ratio_sse2;
    double round_wt[TRACE_ROUNDS], round_mt[TRACE_ROUNDS], round_theirs[TRACE_ROUNDS];
} trace_times;

static double time_ms(void (*fn)(void *), void *ctx)
{
    double t0 = now_ms();
    fn(ctx);
    return now_ms() - t0;
}

/* emb runs Embree's trace on ectx (its default device) and on ectx2 (SSE2 only,
 * NULL when that device could not be made); emb NULL leaves Embree out. */
static trace_times time_traces(our_trace *tw, our_trace *tm, void (*emb)(void *), void *ectx, void *ectx2)
{
    double w[TRACE_ROUNDS], mo[TRACE_ROUNDS], e[TRACE_ROUNDS], rw[TRACE_ROUNDS], rm[TRACE_ROUNDS];
    double e2[TRACE_ROUNDS], rw2[TRACE_ROUNDS];
    run_our_trace(tw);                               /* warm-up */
    run_our_trace(tm);
    if (emb) emb(ectx);
    if (emb && ectx2) emb(ectx2);
    for (int k = 0; k < TRACE_ROUNDS; k++) {
        w[k] = time_ms(run_our_trace, tw);
        mo[k] = time_ms(run_our_trace, tm);
        e[k] = emb ? time_ms(emb, ectx) : 0.0;
        e2[k] = emb && ectx2 ? time_ms(emb, ectx2) : 0.0;
        rw[k] = e[k] / w[k];
        rm[k] = e[k] / mo[k];
        rw2[k] = e2[k] / w[k];
    }
    trace_times t = { harness_median(w, TRACE_ROUNDS), harness_median(mo, TRACE_ROUNDS), harness_median(e, TRACE_ROUNDS),
                      harness_median(rw, TRACE_ROUNDS), harness_median(rm, TRACE_ROUNDS),
                      harness_median(e2, TRACE_ROUNDS), harness_median(rw2, TRACE_ROUNDS), { 0 }, { 0 }, { 0 } };
    memcpy(t.round_wt, w, sizeof w);
    memcpy(t.round_mt, mo, sizeof mo);
    memcpy(t.round_theirs, e, sizeof e);
    return t;
}

/* The rounds of each traced row below its bar, printed after the table: the medians
 * hide whether a slow spell struck some rounds, or one kind of trace (the bunny's
 * watertight rounds alone ran a third slower in one whole run of 2026-12-24). */
#define ROUND_NOTES (2 * MAX_SCENES)
static char round_notes[ROUND_NOTES][200];
static int n_round_notes;

static void note_rounds(const char *scene, const char *what, size_t n, const trace_times *t)
{
    if (n_round_notes >= ROUND_NOTES) return;
    char *line = round_notes[n_round_notes++];
    size_t len = sizeof round_notes[0], used = 0;
    used += (size_t)snprintf(line + used, len - used, "  %-*s %-8s", TAG_WIDTH, scene, what);
    const char *names[3] = { "wt", "mt", "embree" };
    const double *ms[3] = { t->round_wt, t->round_mt, t->round_theirs };
    for (int k = 0; k < 3 && used < len; k++) {
        used += (size_t)snprintf(line + used, len - used, "  %s", names[k]);
        for (int q = 0; q < TRACE_ROUNDS && used < len; q++)
            used += (size_t)snprintf(line + used, len - used, " %.2f", mrays_per_s((double)n, ms[k][q]));
    }
}

/* Prints one row; tallies our speed against Embree's in *speed (bar: at least
 * `bar` times Embree's rays per second) and adds our wrong answers to *wrong_wt
 * (any makes the bench fail). */
static void trace_report(const char *scene, const char *what, const bvh *b, const mesh *m, const ray_in *rays,
                         size_t n, const void *emb, const void *emb_sse2, report_target *speed, double bar,
                         size_t *wrong_wt)
{
    double nodes, tris;
    per_ray_counts(b, m, rays, n, &nodes, &tris);
    hit *ours = malloc(n * sizeof *ours), *moller = malloc(n * sizeof *moller);
    our_trace tw = { b, m, rays, n, TRI_WATERTIGHT, ours }, tm = { b, m, rays, n, TRI_MOLLER, moller };
    hit *theirs = NULL, *theirs_sse2 = NULL;
#ifdef HAVE_EMBREE
    theirs = malloc(n * sizeof *theirs);
    embree_trace te = { *(const RTCScene *)emb, rays, n, theirs }, te2 = te;
    if (emb_sse2) {
        theirs_sse2 = malloc(n * sizeof *theirs_sse2);
        te2.s = *(const RTCScene *)emb_sse2;
        te2.hits = theirs_sse2;
    }
    trace_times t = time_traces(&tw, &tm, run_embree_trace, &te, emb_sse2 ? &te2 : NULL);
#else
    (void)emb;
    (void)emb_sse2;
    trace_times t = time_traces(&tw, &tm, NULL, NULL, NULL);
#endif
    size_t disagree, wrong[3], graze[3];
    size_t checked = count_wrong(m, rays, n, ours, moller, theirs, &disagree, wrong, graze);
    printf("%-*s %-8s %8zu %6.1f %6.1f %8.2f %8.2f ", TAG_WIDTH, scene, what, n, nodes, tris,
           mrays_per_s((double)n, t.ours_wt), mrays_per_s((double)n, t.ours_mt));
    if (theirs) printf("%8.2f %7.2f %7.2f ", mrays_per_s((double)n, t.theirs), t.wt_ratio, t.mt_ratio);
    else printf("%8s %7s %7s ", "-", "-", "-");
    if (theirs_sse2) printf("%8.2f %7.2f ", mrays_per_s((double)n, t.theirs_sse2), t.wt_ratio_sse2);
    else printf("%8s %7s ", "-", "-");
    printf("%8zu %8zu %5zu/%-4zu %5zu/%-4zu ", disagree, checked, wrong[0], graze[0], wrong[1], graze[1]);
    if (theirs) printf("%5zu/%-4zu\n", wrong[2], graze[2]);
    else printf("%10s\n", "-");
    *wrong_wt += wrong[0];
    if (theirs) report_target_add(speed, scene, t.wt_ratio, t.wt_ratio >= bar);
    if (theirs && t.wt_ratio < bar) note_rounds(scene, what, n, &t);
    free(theirs);
    free(theirs_sse2);
    free(ours);
    free(moller);
}

int main(int argc, char **argv)
{
    int fail = 0;
    /* Scenes named on the command line replace the default set. */
    const char *scenes[MAX_SCENES];
    int NSCENES = 0;
    int embree_verbose = 0;     /* --embree-verbose: Embree prints the kernels it picked */
    for (int i = 1; i < argc && NSCENES < MAX_SCENES; i++) {
        if (strcmp(argv[i], "--embree-verbose") == 0) embree_verbose = 1;
        else scenes[NSCENES++] = argv[i];
    }
    int named = NSCENES > 0;    /* a scene asked for by name must load; a default may be missing */
    if (NSCENES == 0)
        for (size_t i = 0; i < sizeof default_scenes / sizeof default_scenes[0]; i++) scenes[NSCENES++] = default_scenes[i];
    pinned_cpu = harness_pin_bench("bench_04_binning");
    if (pinned_cpu == -2) return 2;
#ifdef HAVE_EMBREE
    /* Embree picks its kernels at run time from what the processor has; the second
     * device is held to SSE2, the instruction set of our traversal (pair_entry). An
     * Embree without SSE2 kernels (not built for x86) leaves that column out. */
    RTCDevice dev = rtcNewDevice(embree_verbose ? "threads=1,verbose=2" : "threads=1");
    RTCDevice dev_sse2 = rtcNewDevice(embree_verbose ? "threads=1,isa=sse2,verbose=2" : "threads=1,isa=sse2");
    if (!dev) { fprintf(stderr, "rtcNewDevice failed\n"); return 1; }
    printf("Embree %s: device threads=1, RTC_BUILD_QUALITY_MEDIUM", RTC_VERSION_STRING);
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
    printf("; processor: AVX2 %s, AVX-512 %s", __builtin_cpu_supports("avx2") ? "yes" : "no",
           __builtin_cpu_supports("avx512f") ? "yes" : "no");
#endif
    printf("%s\n", dev_sse2 ? "" : "; no SSE2-only device (isa=sse2 refused)");
#else
    (void)embree_verbose;
    printf("Embree: not available (build with -DHAVE_EMBREE=3 and -lembree3, or =4 and -lembree4; see the header); ours only, and\n"
           "\"disagree\" compares our two triangle tests with each other\n");
#endif
    printf("binned build: K = %d bins, adaptive (min(K, 4 + N/5) at a node of N), SAH termination (lesson 03),\n"
           "C_trav = C_isect = 1; median of %d rounds after a warm-up; in each round ours on one thread, ours on two\n"
           "and Embree's run back to back; the ratios are the medians of the rounds' ratios\n\n", BINS_DEFAULT, REPS);
    printf("%-*s %8s %8s %7s %8s %7s %8s %8s %8s %8s %8s %8s %7s %5s %5s %11s\n", TAG_WIDTH, "scene", "tris", "ours ms", "Mtri/s",
           "embree", "Mtri/s", "ours/emb", "cpu o/e", "SAH", "embSAH", "SAH o/e", "2thr ms", "x", "same", "B/tri",
           "faults o/e");
    report_target build_speed = { "one-thread build at least as fast as Embree's (ours/emb <= 1)", 0, 0, "" };
    report_target build_sah = { "SAH within 2% of Embree's binary tree (SAH o/e <= 1.02)", 0, 0, "" };
    report_target primary_speed = { "primary rays at least 0.6x Embree's (wt/emb >= 0.6)", 0, 0, "" };
    report_target random_speed = { "random rays at least 0.4x Embree's (wt/emb >= 0.4)", 0, 0, "" };
    size_t wrong_wt = 0;
    struct { scene s; bvh tree; int ok; } all[MAX_SCENES];
    for (int si = 0; si < NSCENES; si++) {
        char err[512];
        all[si].ok = 0;
        if (scene_load(scenes[si], &all[si].s, err, sizeof err) != 0) {
            /* The real meshes are there only after `make scenes`: without them the
             * default set still runs. A scene named on the command line fails. */
            printf("%-10s skipped: %s\n", scenes[si], err);
            if (named) fail = 2;
            continue;
        }
        const mesh *m = &all[si].s.mesh;
        build_rounds t;
#ifdef HAVE_EMBREE
        embree_build eb = { dev, m };
        int bad = time_builds(m, &all[si].tree, build_embree_once, &eb, &t);
#else
        int bad = time_builds(m, &all[si].tree, NULL, NULL, &t);
#endif
        if (bad) {
            fail = 1;
            bvh_free(&all[si].tree);
            continue;
        }
        all[si].ok = 1;
        double sah = bvh_sah_cost(&all[si].tree, SAH_DEFAULT);
        /* An empty mesh has no bytes per triangle and no SAH ratio: "-". */
        char per_tri[16] = "-";
        if (m->count > 0) snprintf(per_tri, sizeof per_tri, "%.1f", (double)build_binned_peak_bytes(m->count, 1) / m->count);
        double ours_mtri = m->count / (t.one.wall * 1e3);
        char tag[TAG_WIDTH + 1];
        scene_tag(scenes[si], tag, sizeof tag);
        char faults[32];
        fault_pair(faults, sizeof faults, t.one.faults, t.theirs.faults);
#ifdef HAVE_EMBREE
        double esah = embree_sah(dev, m);
        char sah_ratio[16] = "-";
        if (esah > 0.0) snprintf(sah_ratio, sizeof sah_ratio, "%.3f", sah / esah);
        printf("%-*s %8u %8.2f %7.2f %8.2f %7.2f %8.2f %8.2f %8.3f %8.3f %8s %8.2f %7.2f %5s %5s %11s\n", TAG_WIDTH, tag,
               m->count, t.one.wall, ours_mtri, t.theirs.wall, m->count / (t.theirs.wall * 1e3), t.ratio_wall,
               t.ratio_cpu, sah, esah, sah_ratio, t.two.wall, t.speedup, "yes", per_tri, faults);
        report_target_add(&build_speed, tag, t.ratio_wall, t.ratio_wall <= 1.0);
        if (esah > 0.0) report_target_add(&build_sah, tag, sah / esah, sah / esah <= 1.02);
#else
        printf("%-*s %8u %8.2f %7.2f %8s %7s %8s %8s %8.3f %8s %8s %8.2f %7.2f %5s %5s %11s\n", TAG_WIDTH, tag, m->count,
               t.one.wall, ours_mtri, "-", "-", "-", "-", sah, "-", "-", t.two.wall, t.speedup, "yes", per_tri, faults);
#endif
        fflush(stdout);
        /* Traversal runs on the fixed-K tree (traced_build), checked like the others. */
        bvh_free(&all[si].tree);
        int traced = build_binned(&all[si].tree, m, &traced_build, err, sizeof err);
        if (traced == 0) {
            bvh_finish(&all[si].tree, m);
            traced = bvh_validate(&all[si].tree, m, err, sizeof err);
        }
        if (traced != 0) {
            fprintf(stderr, "%s: the tree for traversal: %s\n", tag, err);
            bvh_free(&all[si].tree);
            scene_free(&all[si].s);
            all[si].ok = 0;
            fail = 1;
        }
    }
    printf("ours/emb: build time ratio, wall clock (below 1: ours faster); cpu o/e: the same ratio of the threads'\n"
           "CPU times, which leaves out waiting for a core on a busy machine. SAH o/e: SAH of our tree over Embree's\n"
           "binary tree (rtcBuildBVH, MEDIUM, 2 children, same costs). 2thr: our build on 2 threads (wall clock), x\n"
           "its speed-up over the one-thread build on the fastest CPU (of the first 4, each timed in every round),\n"
           "same: the tree is byte for byte the one-thread tree (in every round; otherwise the bench fails).\n"
           "B/tri: peak bytes per triangle, counted from the build's allocations (nodes 2N x 32 B, tri_idx\n"
           "4 B, prim_refs %zu B, each block of 2 MB or more rounded up to whole 2 MB pages; %zu B of bins), mesh\n"
           "excluded; bvh_finish's leaf-order copy of the triangles (%zu B) is made after the prim_refs are freed,\n"
           "and does not raise the peak. faults o/e: page faults in a timed one-thread build, ours / Embree's\n"
           "(medians; - where unknown). Each costs about 9 us on the benchmark machine (a VM): where glibc hands a\n"
           "build's freed memory back to the system, the next build faults it in again (elk: 40 faults, 1.2 ms\n"
           "instead of 0.8); which builds it happens to depends on the allocator's state, not on the builder.\n\n",
           sizeof(prim_ref), sizeof(bin_set), sizeof(tri));

    printf("traversal, one thread, closest hit, over our tree with K = %d at every node and C_trav = %g, C_isect = %g\n"
           "(Mrays/s: median of %d rounds after a warm-up; in each round ours (wt, mt) and Embree's run back to back;\n"
           "wt/emb, mt/emb: the median of the rounds' speed ratios; emb-sse2, wt/sse2: Embree held to SSE2 (device\n"
           "\"threads=1,isa=sse2\"), our instruction set):\n",
           traced_build.bins, traced_build.sah.c_trav, traced_build.sah.c_isect, TRACE_ROUNDS);
    printf("%-*s %-8s %8s %6s %6s %8s %8s %8s %7s %7s %8s %7s %8s %8s %10s %10s %10s\n", TAG_WIDTH, "scene", "rays", "n", "node/r",
           "tri/r", "ours-wt", "ours-mt", "embree", "wt/emb", "mt/emb", "emb-sse2", "wt/sse2", "disagree", "checked",
           "wt wr/gr", "mt wr/gr", "emb wr/gr");
    for (int si = 0; si < NSCENES; si++) {
        if (!all[si].ok) continue;
        const mesh *m = &all[si].s.mesh;
        char tag[TAG_WIDTH + 1];
        scene_tag(scenes[si], tag, sizeof tag);
        ray_in *prim = primary_rays(m, 1024, 1024), *rnd = random_rays(m, 1000000, 99);
        if (!prim || !rnd) {
            fprintf(stderr, "bench: out of memory for the rays of %s\n", tag);
            return 2;
        }
        const void *emb = NULL, *emb_sse2 = NULL;
#ifdef HAVE_EMBREE
        RTCScene s = embree_scene(dev, m), s2 = dev_sse2 ? embree_scene(dev_sse2, m) : NULL;
        rtcCommitScene(s);
        if (s2) rtcCommitScene(s2);
        emb = &s;
        emb_sse2 = s2 ? &s2 : NULL;
#endif
        trace_report(tag, "primary", &all[si].tree, m, prim, (size_t)1024 * 1024, emb, emb_sse2, &primary_speed,
                     0.6, &wrong_wt);
        trace_report(tag, "random", &all[si].tree, m, rnd, 1000000, emb, emb_sse2, &random_speed, 0.4, &wrong_wt);
#ifdef HAVE_EMBREE
        rtcReleaseScene(s);
        if (s2) rtcReleaseScene(s2);
#endif
        free(prim);
        free(rnd);
        fflush(stdout);
    }
    printf("node/r, tri/r: our nodes visited and triangles tested per ray. wt, mt: our tree with the watertight\n"
           "and the Moller-Trumbore test. disagree: rays where ours (wt) and\n"
           "%s answers differ (hit or miss, or t beyond 1e-5 relative); checked: every ray where %s\n"
           "differ, plus a sample of about %d where they agree, each against brute_intersect_double\n"
           "(double precision, all triangles). wr/gr: answers (ours wt, ours mt, Embree's) that are wrong (a hit off\n"
           "its triangle or at the wrong t, or a clear hit in front missed) / that differ from the reference only on a\n"
           "ray within %g float units of an edge (seen along the ray; a unit is 2^-24 times the largest coordinate\n"
           "magnitude of origin and triangle), where float and double may judge either way.\n",
#ifdef HAVE_EMBREE
           "Embree's", "ours (wt or mt) and Embree's",
#else
           "our mt's", "our wt and mt",
#endif
           AGREE_SAMPLE, JUDGE_GRAZE);
    if (n_round_notes > 0) {
        printf("\nrows below their bar, each round's Mrays/s in the order run (ours wt, ours mt, Embree's):\n");
        for (int i = 0; i < n_round_notes; i++) printf("%s\n", round_notes[i]);
    }
    /* The verdicts, from this run's figures above. The speed ratios are medians of
     * rounds and still move between runs on this shared machine: the elephant's build
     * read 1.01 and 1.08 in two whole runs of 2026-12-23 with the same code, and 0.91,
     * 0.91 and 0.83 in three after the partition's change of 2026-12-24. */
    printf("\nthe issue's targets, in this run (scenes that meet each, of the scenes measured):\n");
    /* A target no scene was measured for says why: no scene loaded, no Embree, or
     * (the SAH ratio) only empty meshes, which have none. */
    int measured = 0;
    for (int si = 0; si < NSCENES; si++) measured += all[si].ok;
    const char *none = measured ? "(no Embree to compare with)" : "(no scene measured)", *no_sah = none;
#ifdef HAVE_EMBREE
    if (measured) no_sah = "(only empty meshes: no SAH to compare)";
#endif
    report_target_print(&build_speed, none, stdout);
    report_target_print(&build_sah, no_sah, stdout);
    report_target_print(&primary_speed, none, stdout);
    report_target_print(&random_speed, none, stdout);
    printf("  %-62s %2zu\n", "wrong answers of ours (wt; must be 0)", wrong_wt);
    if (wrong_wt > 0) fail = 1;
    for (int si = 0; si < NSCENES; si++)
        if (all[si].ok) { bvh_free(&all[si].tree); scene_free(&all[si].s); }
#ifdef HAVE_EMBREE
    rtcReleaseDevice(dev);
    if (dev_sse2) rtcReleaseDevice(dev_sse2);
#endif
    return fail;
}
