/* driver.c - the lesson driver: one command line and one report for every lesson. */
#include <ctype.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "brute.h"
#include "camera.h"
#include "display.h"
#include "driver.h"
#include "harness.h"
#include "image.h"
#include "plot.h"
#include "report.h"
#include "scene.h"

/* Named fields: a field added to the struct cannot shift the others' values. */
driver_options driver_opts = { .width = 512, .height = 384, .warmup = 1, .reps = 5, .verify = 0,
                               .test = TRI_WATERTIGHT, .sah = { 1.0f, 1.0f }, .out_dir = "out", .images = 1,
                               .plots = 1, .window = 0, .frames = 0, .verify_raster = 0,
                               .level_lo = DISPLAY_LEVEL_DEFAULT, .level_hi = DISPLAY_LEVEL_DEFAULT };

static void usage(const lesson *L, FILE *f)
{
    fprintf(f,
        "usage: %s [SCENE...] [options]\n"
        "%s\n\n"
        "SCENE is a mesh file (.obj .off .ply .tri), a .scene file, a built-in NAME[:COUNT[:SEED]]\n"
        "or a cached real mesh (bunny armadillo elephant dragon; `make scenes`), NAME:COUNT subdivided\n"
        "to at least COUNT triangles. Default: %s.\n"
        "Built-ins:",
        L->id, L->title, L->default_scene);
    for (const builtin_scene *b = builtin_scenes; b->name; b++) fprintf(f, " %s", b->name);
    fprintf(f,
        "\n\noptions:\n"
        "  --all            every built-in scene (at its default size) and every cached real mesh\n"
        "  --width W        image width (default %d)\n"
        "  --height H       image height (default %d)\n"
        "  --out DIR        output folder for PNG and CSV (default %s)\n"
        "  --verify         check every primary ray against brute force; exit 1 if any differ\n"
        "  --test T         triangle test: watertight (default) or moller\n"
        "  --reps K         timed repetitions of each build and render (default %d)\n"
        "  --warmup K       untimed runs before them (default %d)\n"
        "  --ctrav C        SAH traversal cost, 0 to 1e9 (default 1)\n"
        "  --cisect C       SAH intersection cost, 1e-9 to 1e9 (default 1)\n"
        "  --offscreen      write the pictures, drawn by OpenGL offscreen (OSMesa), into the\n"
        "                   out folder (the default unless --window is given): %s_shaded.png;\n"
        "                   and, every builder side by side, %s_heat.png (nodes visited),\n"
        "                   %s_heat_tris.png (triangles tested), %s_boxes.png (BVH boxes)\n"
        "  --window         show each scene in an interactive window (keys below)\n"
        "  --frames N       with --window: close it after drawing N frames\n"
        "  --no-images      write no pictures and no plots, only the table and the CSV (OpenGL\n"
        "                   then starts only for --verify-raster)\n"
        "  --level L[:M]    boxes of the nodes at depth L (to M) over the picture (default %d)\n"
        "  --verify-raster  compare the closest hits with OpenGL's own rasterisation of the mesh;\n"
        "                   writes %s_raster_diff.png; exit 1 below %.0f%% agreement\n"
        "  --help           this text\n",
        driver_opts.width, driver_opts.height, driver_opts.out_dir, driver_opts.reps, driver_opts.warmup,
        L->id, L->id, L->id, L->id, DISPLAY_LEVEL_DEFAULT, L->id, RASTER_AGREE_MIN);
    if (L->help) fprintf(f, "%s", L->help);
    fprintf(f, "\n%s", DISPLAY_KEYS_HELP);
}

static int parse_int(const char *s, int lo, int hi, int *out)
{
    char *end;
    long v = strtol(s, &end, 10);
    if (end == s || *end || v < lo || v > hi) return -1;
    *out = (int)v;
    return 0;
}

/* An SAH cost constant: a number in [lo, 1e9]. Above that the costs of a large
 * scene's splits overflow (1e39 became inf in float, and lesson 02 crashed on a node
 * where every cut cost inf); a C_isect of 0 or one that underflows (1e-50) makes
 * every leaf free, and the SAH column meaningless. */
static int parse_cost(const char *s, double lo, float *out)
{
    char *end;
    double v = strtod(s, &end);
    if (end == s || *end || !(v >= lo && v <= 1e9)) return -1;
    *out = (float)v;
    return 0;
}

/* "L" or "L:M" with 0 <= L <= M. */
static int parse_levels(const char *s, int *lo, int *hi)
{
    char *end;
    long a = strtol(s, &end, 10), b = a;
    if (end == s) return -1;
    if (*end == ':') { const char *t = end + 1; b = strtol(t, &end, 10); if (end == t) return -1; }
    if (*end || a < 0 || b < a || b > 1000) return -1;
    *lo = (int)a; *hi = (int)b;
    return 0;
}

/* --- one builder on one scene ------------------------------------------- */

typedef struct {
    const lesson_variant *v;
    const mesh *m;
    bvh tree;            /* the last build is kept */
    int failed;
    char err[256];
} build_job;

static void build_once(void *ctx)
{
    build_job *j = ctx;
    if (j->failed) return;
    bvh_free(&j->tree);
    if (j->v->build(&j->tree, j->m, j->v->opts, j->err, sizeof j->err) != 0) { j->failed = 1; return; }
    bvh_finish(&j->tree, j->m);
}

typedef struct { const bvh *b; const mesh *m; const camera *c; frame *f; } render_job;

static void render_once(void *ctx)
{
    render_job *j = ctx;
    render_frame(j->b, j->m, j->c, driver_opts.test, j->f);
}

/* Pixels whose hit differs from the reference (triangle or t). Only pixels whose
 * reference is known (ref_mask) count. */
static uint64_t count_differ(const frame *f, const frame *ref, const uint8_t *ref_mask, uint64_t *checked)
{
    uint64_t d = 0, n = 0;
    for (size_t i = 0; i < (size_t)f->w * f->h; i++) {
        if (ref_mask && !ref_mask[i]) continue;
        n++;
        if (f->hits[i].prim != ref->hits[i].prim || (f->hits[i].prim != NO_HIT && f->hits[i].t != ref->hits[i].t)) d++;
    }
    *checked = n;
    return d;
}

/* The brute-force reference for a frame: every pixel with --verify, otherwise a
 * regular sample of about 4096 pixels (brute force costs N tests per ray). Rows are
 * shared out among the cores: the reference is by far the slowest part of --verify. */
typedef struct {
    const mesh *m; const camera_basis *cb; frame *ref; uint8_t *mask;
    int stride, thread, nthreads;
} reference_job;

static void *reference_rows(void *ctx)
{
    reference_job *j = ctx;
    for (int y = 0; y < j->ref->h; y++) {
        if ((y / j->stride) % j->nthreads != j->thread) continue;
        for (int x = 0; x < j->ref->w; x++) {
            size_t i = (size_t)y * j->ref->w + x;
            j->mask[i] = (x % j->stride == 0 && y % j->stride == 0);
            j->ref->hits[i] = hit_none(INFINITY);
            if (!j->mask[i]) continue;
            ray r = camera_ray(j->cb, x, y);
            brute_intersect(j->m, &r, driver_opts.test, &j->ref->hits[i]);
        }
    }
    return NULL;
}

static void reference_frame(const mesh *m, const camera *c, frame *ref, uint8_t *mask)
{
    camera_basis cb = camera_basis_make(c, ref->w, ref->h);
    size_t n = (size_t)ref->w * ref->h;
    int stride = 1;
    if (!driver_opts.verify) while (n / ((size_t)stride * stride) > 4096) stride++;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    int nthreads = cores < 1 ? 1 : cores > 16 ? 16 : (int)cores;
    pthread_t tid[16];
    int started[16] = { 0 };
    reference_job jobs[16];
    /* Bands of `stride` rows go to the threads in turn. */
    for (int t = 0; t < nthreads; t++) {
        reference_job j = { m, &cb, ref, mask, stride, t, nthreads };
        jobs[t] = j;
    }
    for (int t = 1; t < nthreads; t++)
        started[t] = pthread_create(&tid[t], NULL, reference_rows, &jobs[t]) == 0;
    reference_rows(&jobs[0]);
    for (int t = 1; t < nthreads; t++) {
        if (started[t]) pthread_join(tid[t], NULL);
        else reference_rows(&jobs[t]);
    }
}

/* --- pictures -------------------------------------------------------------- */

/* One offscreen display serves every scene (they share the picture size); it is
 * made on first use, so a run that writes no picture starts no OpenGL. */
static display *offscreen;

static display *get_offscreen(void)
{
    char err[256];
    if (!offscreen && !(offscreen = display_open_offscreen(driver_opts.width, driver_opts.height, err, sizeof err)))
        fprintf(stderr, "%s\n", err);
    return offscreen;
}

/* Draw one panel per builder with display_draw and put them side by side; write
 * the PNG. The picture of builder k is view v of frames[k]; with boxes, its tree's
 * boxes over it. */
static int write_panels(const char *path, const mesh *m, const camera *c, frame *frames, const bvh *const *trees,
                        int n, display_view v, uint32_t scale)
{
    display *d = get_offscreen();
    int W = frames[0].w, H = frames[0].h, rc = 0;
    image pic, shot, all;
    if (!d) return -1;
    if (image_alloc(&pic, W, H) != 0 || image_alloc(&all, W * n, H) != 0) {
        image_free(&pic);
        return -1;
    }
    for (int k = 0; k < n && rc == 0; k++) {
        view_picture(&frames[k], m, c, v, scale, &pic);
        display_frame df = { &pic, trees ? trees[k] : NULL, c, driver_opts.level_lo, driver_opts.level_hi };
        display_draw(d, &df);
        if (display_read(d, &shot) != 0) { rc = -1; break; }
        image_blit(&all, &shot, k * W, 0);
        image_free(&shot);
    }
    if (rc == 0) rc = image_write_png(&all, path);
    image_free(&pic);
    image_free(&all);
    return rc;
}

static int write_images(const lesson *L, const char *tag, int tag_files, const mesh *m, const camera *c,
                        frame *frames, const bvh *const *trees, int nframes)
{
    char base[1024], shaded[1100], heat[1100], tris[1100], boxes[1100];
    int rc = 0;
    snprintf(base, sizeof base, "%s/%s%s%s", driver_opts.out_dir, L->id, tag_files ? "_" : "", tag_files ? tag : "");
    snprintf(shaded, sizeof shaded, "%s_shaded.png", base);
    snprintf(heat, sizeof heat, "%s_heat.png", base);
    snprintf(tris, sizeof tris, "%s_heat_tris.png", base);
    snprintf(boxes, sizeof boxes, "%s_boxes.png", base);
    if (make_dirs(driver_opts.out_dir) != 0) return -1;
    /* The heat maps of all builders side by side, on one scale. */
    uint32_t node_scale = 1, tri_scale = 1;
    for (int k = 0; k < nframes; k++) {
        uint32_t a = view_max(&frames[k], VIEW_HEAT_NODES), b = view_max(&frames[k], VIEW_HEAT_TRIS);
        if (a > node_scale) node_scale = a;
        if (b > tri_scale) tri_scale = b;
    }
    rc |= write_panels(shaded, m, c, frames, NULL, 1, VIEW_SHADED, 0);
    rc |= write_panels(heat, m, c, frames, NULL, nframes, VIEW_HEAT_NODES, node_scale);
    rc |= write_panels(tris, m, c, frames, NULL, nframes, VIEW_HEAT_TRIS, tri_scale);
    rc |= write_panels(boxes, m, c, frames, trees, nframes, VIEW_SHADED, 0);
    if (rc != 0) return -1;
    printf("wrote %s, %s (nodes visited per ray, black 0 .. white %u), %s (triangles tested per ray,"
           " 0 .. %u) and %s (boxes at depth %d", shaded, heat, node_scale, tris, tri_scale, boxes,
           driver_opts.level_lo);
    if (driver_opts.level_hi > driver_opts.level_lo) printf("..%d", driver_opts.level_hi);
    printf("); left to right:");
    for (int k = 0; k < nframes; k++) printf(" %s", L->variants[k].name);
    printf("\n");
    return 0;
}

/* --verify-raster: OpenGL rasterises the mesh with triangle IDs as colours; every
 * builder's closest hits are compared with that, pixel by pixel. Returns 0, 1 when
 * a builder agrees less than RASTER_AGREE_MIN, 2 when it cannot run. */
static int verify_raster(const lesson *L, const char *spec, const char *tag, int tag_files, const mesh *m,
                         const camera *c, const frame *frames, int nframes)
{
    display *d = get_offscreen();
    char err[256], path[1024];
    int rc = 0;
    if (!d) return 2;
    uint32_t *ids = malloc((size_t)frames[0].w * frames[0].h * sizeof *ids);
    if (!ids) { fprintf(stderr, "out of memory\n"); return 2; }
    if (display_raster_ids(d, m, c, ids, err, sizeof err) != 0) {
        fprintf(stderr, "verify-raster: %s: %s\n", spec, err);
        free(ids);
        return 2;
    }
    image diff = { 0, 0, NULL };          /* of the first builder */
    for (int k = 0; k < nframes; k++) {
        raster_agreement a = raster_compare(&frames[k], m, ids, k == 0 ? &diff : NULL);
        double pct = raster_agree_percent(a);
        printf("verify-raster: %.2f%% of %llu pixels agree (%s, %s; differ: %llu silhouette, %llu neighbour,"
               " %llu other; need %.0f%%)\n", pct, (unsigned long long)a.pixels, spec, L->variants[k].name,
               (unsigned long long)a.silhouette, (unsigned long long)a.neighbour, (unsigned long long)a.other,
               RASTER_AGREE_MIN);
        if (pct < RASTER_AGREE_MIN) {
            fprintf(stderr, "verify-raster: %s: %s agrees with OpenGL on %.2f%% of the pixels, below %.0f%%\n",
                    spec, L->variants[k].name, pct, RASTER_AGREE_MIN);
            rc = 1;
        }
    }
    snprintf(path, sizeof path, "%s/%s%s%s_raster_diff.png", driver_opts.out_dir, L->id, tag_files ? "_" : "",
             tag_files ? tag : "");
    if (diff.rgb && make_dirs(driver_opts.out_dir) == 0 && image_write_png(&diff, path) == 0)
        printf("wrote %s (%s's pixels: grey or black agree, red silhouette, yellow neighbour,"
               " magenta other)\n", path, L->variants[0].name);
    else rc = 2;
    image_free(&diff);
    free(ids);
    return rc;
}

/* Build, check, time and render every builder on one scene; add its rows. */
static int run_scene(const lesson *L, const char *spec, const char *tag, int tag_files, report *rep,
                     plot *pl, int *verify_failed)
{
    scene s;
    char err[512];
    if (scene_load(spec, &s, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    const mesh *m = &s.mesh;
    /* Leave out the builders that are too slow for this scene (a naive foil), and
     * say so; from here on the lesson is the builders that run. */
    lesson_variant *runs = malloc((size_t)L->nvariants * sizeof *runs);
    lesson applicable = *L;
    int nrun = 0;
    if (!runs) { fprintf(stderr, "out of memory\n"); exit(2); }
    for (int k = 0; k < L->nvariants; k++) {
        const lesson_variant *v = &L->variants[k];
        if (v->max_tris && m->count > v->max_tris)
            printf("note: %s skipped on %s: %u triangles, more than its limit of %u\n", v->name, spec, m->count, v->max_tris);
        else
            runs[nrun++] = *v;
    }
    if (nrun == 0) {                /* every builder skipped: nothing to compare */
        printf("note: no builder runs on %s\n", spec);
        free(runs);
        scene_free(&s);
        return 0;
    }
    applicable.variants = runs;
    applicable.nvariants = nrun;
    L = &applicable;
    camera cam = s.has_camera ? s.cam : camera_frame(mesh_bounds(m));
    int W = driver_opts.width, H = driver_opts.height, nv = L->nvariants;
    size_t npix = (size_t)W * H;
    frame ref, *frames = calloc((size_t)nv, sizeof *frames);
    uint8_t *mask = malloc(npix);
    double *sah = calloc((size_t)nv, sizeof *sah), *sah_rel = calloc((size_t)nv, sizeof *sah_rel);
    int rc = 0;
    if (!frames || !mask || !sah || !sah_rel || frame_alloc(&ref, W, H) != 0) {
        fprintf(stderr, "out of memory for a %dx%d frame\n", W, H);
        exit(2);
    }
    printf("scene %s: %u triangles, %dx%d rays, %s test\n", spec, m->count, W, H, tri_test_name(driver_opts.test));
    fflush(stdout);
    reference_frame(m, &cam, &ref, mask);

    build_job *jobs = calloc((size_t)nv, sizeof *jobs);
    timing *bt = calloc((size_t)nv, sizeof *bt), *rt = calloc((size_t)nv, sizeof *rt);
    variant_result *results = calloc((size_t)nv, sizeof *results);
    double best_sah = INFINITY;
    for (int k = 0; k < nv; k++) {
        build_job *j = &jobs[k];
        j->v = &L->variants[k];
        j->m = m;
        bt[k] = harness_run(build_once, j, driver_opts.warmup, driver_opts.reps);
        if (j->failed) {
            fprintf(stderr, "%s: %s: build failed: %s\n", spec, j->v->name, j->err);
            rc = 2;
            goto out;
        }
        if (bvh_validate(&j->tree, m, err, sizeof err) != 0) {
            fprintf(stderr, "%s: %s: invalid tree: %s\n", spec, j->v->name, err);
            rc = 1;
            goto out;
        }
        sah[k] = bvh_sah_cost(&j->tree, driver_opts.sah);
        if (sah[k] < best_sah) best_sah = sah[k];
    }
    /* Each tree's SAH over the best one's. The best can be 0: an empty scene, or
     * (with --ctrav 0) leaves without area under a root with one. A tree that costs
     * 0 too is as good as the best (1); any other is infinitely worse. */
    for (int k = 0; k < nv; k++) sah_rel[k] = best_sah > 0 ? sah[k] / best_sah : sah[k] > 0 ? INFINITY : 1.0;
    /* Quality lost against time spent: one line per scene, one point per builder. */
    plot_series *ps = plot_add_series(pl, tag);
    for (int k = 0; k < nv; k++)
        plot_add_point(ps, bt[k].median_ms, sah_rel[k], L->variants[k].name);
    for (int k = 0; k < nv; k++) {
        build_job *j = &jobs[k];
        if (frame_alloc(&frames[k], W, H) != 0) { fprintf(stderr, "out of memory\n"); exit(2); }
        render_job rj = { &j->tree, m, &cam, &frames[k] };
        rt[k] = harness_run(render_once, &rj, driver_opts.warmup, driver_opts.reps);
        uint64_t nodes = 0, tris = 0, checked = 0;
        for (size_t i = 0; i < npix; i++) { nodes += frames[k].nodes[i]; tris += frames[k].tris[i]; }
        uint64_t differ = count_differ(&frames[k], &ref, mask, &checked);
        bvh_metrics mt = bvh_compute_metrics(&j->tree, driver_opts.sah);
        if (driver_opts.verify) {
            printf("verify: %llu rays, %llu differ (%s, %s)\n", (unsigned long long)checked,
                   (unsigned long long)differ, j->v->name, spec);
            if (differ) *verify_failed = 1;
        } else if (differ) {
            fprintf(stderr, "%s: %s: %llu of %llu sampled hits differ from brute force\n", spec, j->v->name,
                    (unsigned long long)differ, (unsigned long long)checked);
            *verify_failed = 1;
        }
        variant_result *res = &results[k];
        res->builder = j->v->name;
        res->build = bt[k];
        res->render = rt[k];
        res->metrics = mt;
        res->sah_rel = sah_rel[k];
        res->mrays = mrays_per_s((double)npix, rt[k].median_ms);
        res->nodes_per_ray = (double)nodes / (double)npix;
        res->tris_per_ray = (double)tris / (double)npix;
        res->rays_checked = checked;
        res->differ = differ;
        res->tree = &j->tree;
        report_cell(rep, "%s", tag);
        report_cell(rep, "%s", j->v->name);
        report_cell(rep, "%u", m->count);
        report_cell(rep, "%.2f", bt[k].median_ms);
        report_cell(rep, "%u", mt.nodes);
        report_cell(rep, "%u", mt.depth);
        report_cell(rep, "%u", mt.max_leaf);
        report_cell(rep, "%.1f", (double)mt.memory_bytes / 1024.0);
        report_cell(rep, "%.3f", sah[k]);
        report_cell(rep, "%.3f", sah_rel[k]);
        report_cell(rep, "%.2f", rt[k].median_ms);
        report_cell(rep, "%.2f", mrays_per_s((double)npix, rt[k].median_ms));
        report_cell(rep, "%.1f", (double)nodes / (double)npix);
        report_cell(rep, "%.1f", (double)tris / (double)npix);
        report_cell(rep, "%llu/%llu", (unsigned long long)differ, (unsigned long long)checked);
    }
    const bvh **trees = calloc((size_t)nv, sizeof *trees);
    double *build_ms = calloc((size_t)nv, sizeof *build_ms);
    const char **names = calloc((size_t)nv, sizeof *names);
    if (!trees || !build_ms || !names) { fprintf(stderr, "out of memory\n"); exit(2); }
    for (int k = 0; k < nv; k++) {
        trees[k] = &jobs[k].tree;
        build_ms[k] = bt[k].median_ms;
        names[k] = L->variants[k].name;
    }
    if (driver_opts.images && write_images(L, tag, tag_files, m, &cam, frames, trees, nv) != 0) rc = 2;
    if (driver_opts.verify_raster) {
        int r = verify_raster(L, spec, tag, tag_files, m, &cam, frames, nv);
        if (r == 1) *verify_failed = 1;
        else if (r == 2) rc = 2;
    }
    if (L->after_scene) L->after_scene(L, tag, m, results, nv);
    if (driver_opts.window && rc == 0) {
        display_viewer v;
        memset(&v, 0, sizeof v);
        v.id = L->id; v.scene = tag; v.mesh = m; v.cam = cam;
        v.width = W; v.height = H; v.test = driver_opts.test;
        v.ntrees = nv; v.trees = trees; v.names = names; v.build_ms = build_ms;
        for (int k = 0; k < nv; k++)
            for (int view = 0; view < VIEW_COUNT; view++) {
                uint32_t mx = view_max(&frames[k], (display_view)view);
                if (mx > v.heat_scale[view]) v.heat_scale[view] = mx;
            }
        v.boxes_on = 1; v.level_lo = driver_opts.level_lo; v.level_hi = driver_opts.level_hi;
        v.max_frames = driver_opts.frames;
        v.out_dir = driver_opts.out_dir;
        if (display_viewer_run(&v, err, sizeof err) != 0) {
            fprintf(stderr, "%s: %s\n", L->id, err);
            rc = 2;
        }
    }
    free(trees); free(build_ms); free(names);
out:
    for (int k = 0; k < nv; k++) { bvh_free(&jobs[k].tree); frame_free(&frames[k]); }
    frame_free(&ref);
    free(frames); free(mask); free(sah); free(sah_rel); free(jobs); free(bt); free(rt); free(results); free(runs);
    scene_free(&s);
    return rc;
}

const variant_result *variant_find(const variant_result *r, int n, const char *name)
{
    for (int k = 0; k < n; k++)
        if (strcmp(r[k].builder, name) == 0) return &r[k];
    return NULL;
}

double variant_fast_mrays(const variant_result *r)
{
    return r->render.min_ms > 0 ? r->mrays * r->render.median_ms / r->render.min_ms : 0.0;
}

const char *against_claim(double measured, double claimed, int higher_is_better)
{
    double q = measured / claimed;
    if (q >= 0.9 && q <= 1.1) return "as claimed";
    return (q > 1.1) == (higher_is_better != 0) ? "better than claimed" : "short of the claim";
}

int driver_int_option(int argc, char **argv, int *i, const char *name, long lo, long hi, long *out)
{
    if (strcmp(argv[*i], name) != 0) return 0;
    if (*i + 1 >= argc) return -1;
    char *end;
    const char *s = argv[++*i];
    long v = strtol(s, &end, 10);
    if (end == s || *end || v < lo || v > hi) return -1;
    *out = v;
    return 1;
}

int driver_option_takes_value(const char *a)
{
    static const char *const with_value[] = { "--frames", "--level", "--width", "--height", "--reps", "--warmup",
                                              "--out", "--ctrav", "--cisect", "--test", NULL };
    for (const char *const *o = with_value; *o; o++)
        if (!strcmp(a, *o)) return 1;
    return 0;
}

/* lesson_main's way out before any scene ran: the scene list goes first. */
static int leave(const char **specs, int rc)
{
    free(specs);
    return rc;
}

/* The names the output of scene s goes under, in tags[s]: its scene_tag, or, when
 * an earlier scene already has that (d1/x.obj and d2/x.obj), the tag with the
 * scene's place on the command line after it, counted on while even that is taken
 * (random:200 twice, then random:200:2), so that no scene's rows and pictures
 * replace another's. */
static void unique_tags(const char *const *specs, int n, char (*tags)[64])
{
    for (int s = 0; s < n; s++) {
        char base[64];
        scene_tag(specs[s], base, sizeof base);
        strcpy(tags[s], base);
        for (int num = s + 1, e = 0; e < s; e++)
            if (strcmp(tags[s], tags[e]) == 0) {
                snprintf(tags[s], sizeof tags[s], "%.48s_%d", base, num++);    /* room for the number */
                e = -1;                          /* compare the new tag with all again */
            }
    }
}

int lesson_main(const lesson *L, int argc, char **argv)
{
    const char **specs = calloc((size_t)argc + 64, sizeof *specs);
    if (!specs) { fprintf(stderr, "%s: out of memory\n", L->id); return 2; }
    int nspecs = 0, all = 0, offscreen_asked = 0, no_images = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        int bad = 0;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(L, stdout); return leave(specs, 0); }
        else if (!strcmp(a, "--all")) all = 1;
        else if (!strcmp(a, "--verify")) driver_opts.verify = 1;
        else if (!strcmp(a, "--verify-raster")) driver_opts.verify_raster = 1;
        else if (!strcmp(a, "--window")) driver_opts.window = 1;
        else if (!strcmp(a, "--offscreen")) offscreen_asked = 1;
        else if (!strcmp(a, "--no-images")) no_images = 1;
        else if (!strcmp(a, "--frames")) { bad = !val || parse_int(val, 1, 1000000, &driver_opts.frames); i++; }
        else if (!strcmp(a, "--level")) { bad = !val || parse_levels(val, &driver_opts.level_lo, &driver_opts.level_hi); i++; }
        else if (!strcmp(a, "--width")) { bad = !val || parse_int(val, 1, 16384, &driver_opts.width); i++; }
        else if (!strcmp(a, "--height")) { bad = !val || parse_int(val, 1, 16384, &driver_opts.height); i++; }
        else if (!strcmp(a, "--reps")) { bad = !val || parse_int(val, 1, 1000, &driver_opts.reps); i++; }
        else if (!strcmp(a, "--warmup")) { bad = !val || parse_int(val, 0, 1000, &driver_opts.warmup); i++; }
        else if (!strcmp(a, "--out")) { bad = !val || !*val; driver_opts.out_dir = val; i++; }
        else if (!strcmp(a, "--ctrav")) { bad = !val || parse_cost(val, 0.0, &driver_opts.sah.c_trav); i++; }
        else if (!strcmp(a, "--cisect")) { bad = !val || parse_cost(val, 1e-9, &driver_opts.sah.c_isect); i++; }
        else if (!strcmp(a, "--test")) {
            bad = !val;
            if (val && !strcmp(val, "watertight")) driver_opts.test = TRI_WATERTIGHT;
            else if (val && !strcmp(val, "moller")) driver_opts.test = TRI_MOLLER;
            else bad = 1;
            i++;
        } else if (a[0] == '-' && a[1]) {
            int taken = L->parse_option ? L->parse_option(argc, argv, &i) : 0;
            if (taken == 0) { fprintf(stderr, "%s: unknown option %s (see --help)\n", L->id, a); return leave(specs, 2); }
            bad = taken < 0;
        } else specs[nspecs++] = a;
        if (bad) { fprintf(stderr, "%s: bad or missing value for %s (see --help)\n", L->id, a); return leave(specs, 2); }
    }
    if (no_images && offscreen_asked) {
        fprintf(stderr, "%s: --no-images contradicts --offscreen\n", L->id);
        return leave(specs, 2);
    }
    if (driver_opts.frames && !driver_opts.window) {
        fprintf(stderr, "%s: --frames needs --window\n", L->id);
        return leave(specs, 2);
    }
    /* Offscreen pictures unless a window shows them (or none are wanted). */
    driver_opts.images = offscreen_asked || (!driver_opts.window && !no_images);
    driver_opts.plots = !no_images;
    if (driver_opts.window) {
        char err[256];
        if (!display_window_available(err, sizeof err)) {
            fprintf(stderr, "%s: %s\n", L->id, err);
            return leave(specs, 2);
        }
    }
    if (all) {
        for (const builtin_scene *b = builtin_scenes; b->name; b++) specs[nspecs++] = b->name;
        char path[1024];
        for (const cached_mesh *c = cached_meshes; c->name; c++) {
            snprintf(path, sizeof path, "%s/%s", scene_cache_dir(), c->file);
            FILE *f = fopen(path, "rb");
            if (f) { fclose(f); specs[nspecs++] = c->name; }
            else printf("note: real mesh %s is not cached (run 'make scenes')\n", c->name);
        }
    }
    if (nspecs == 0) specs[nspecs++] = L->default_scene;
    char (*tags)[64] = malloc((size_t)nspecs * sizeof *tags);
    if (!tags) { fprintf(stderr, "%s: out of memory\n", L->id); return leave(specs, 2); }
    unique_tags(specs, nspecs, tags);

    static const char *const cols[] = { "scene", "builder", "tris", "build ms", "nodes", "depth", "max leaf",
        "KiB", "SAH", "SAH/best", "render ms", "Mrays/s", "nodes/ray", "tris/ray", "differ" };
    report rep;
    static plot pl;
    char title[256];
    snprintf(title, sizeof title, "%s: %s (median of %d runs after %d warm-up)", L->id, L->title,
             driver_opts.reps, driver_opts.warmup);
    report_init(&rep, title, (int)(sizeof cols / sizeof cols[0]), cols);
    snprintf(title, sizeof title, "%s: SAH cost against build time (1 = best builder on that scene)", L->id);
    plot_init(&pl, title, "build time, ms (median)", "SAH cost / best SAH cost");
    pl.logx = 1;
    int rc = 0, verify_failed = 0;
    for (int s = 0; s < nspecs && rc != 2; s++) {
        /* With several scenes, output files carry the scene's name. */
        int r = run_scene(L, specs[s], tags[s], nspecs > 1, &rep, &pl, &verify_failed);
        if (r > rc) rc = r;
    }
    if (rep.nrows > 0) {
        char path[1024];
        printf("\n");
        report_print(&rep, stdout);
        printf("differ: hits (triangle or t) unlike brute force, of the rays checked (%s).\n",
               driver_opts.verify ? "every primary ray" : "a sample; --verify checks every ray");
        /* An output that cannot be written fails the run (exit 2), with the message
         * of the function that tried. */
        snprintf(path, sizeof path, "%s/%s.csv", driver_opts.out_dir, L->id);
        if (report_write_csv(&rep, path) == 0) printf("wrote %s\n", path);
        else if (rc < 2) rc = 2;
        snprintf(path, sizeof path, "%s/%s_sah_vs_build", driver_opts.out_dir, L->id);
        if (driver_opts.plots) {
            int w = plot_write(&pl, path);   /* 1: no gnuplot, said so; not a failure */
            if (w == 0) printf("wrote %s.png (data %s.dat, script %s.gp)\n", path, path, path);
            else if (w < 0 && rc < 2) rc = 2;
        }
    }
    report_free(&rep);
    free(tags);
    free(specs);
    display_close(offscreen);
    offscreen = NULL;
    if (rc == 0 && verify_failed) rc = 1;
    return rc;
}
