/* driver.h - what every lesson's binary shares: the command line, loading scenes,
 * timing builds and renders with the harness, checking hits against brute force,
 * the report table and CSV, and the pictures. A lesson's main() only lists the
 * builders it compares and calls lesson_main(). */
#ifndef PBVH_DRIVER_H
#define PBVH_DRIVER_H

#include <stddef.h>
#include "bvh.h"
#include "harness.h"
#include "mesh.h"
#include "ray.h"

/* One builder the lesson compares. build() fills b (bvh_init has NOT been called)
 * and returns 0, or -1 with a message in err. */
typedef struct {
    const char *name;
    int (*build)(bvh *b, const mesh *m, const void *opts, char *err, size_t errlen);
    const void *opts;
    uint32_t max_tris;           /* skipped on scenes with more triangles (a slow foil); 0: no limit */
} lesson_variant;

/* What the driver measured for one builder on one scene. */
typedef struct {
    const char *builder;
    timing build, render;        /* harness timings, ms */
    bvh_metrics metrics;         /* nodes, depth, leaves, SAH, memory, leaf histogram */
    double sah_rel;              /* SAH / best SAH on this scene */
    double mrays;                /* primary rays per second, millions (median render) */
    double nodes_per_ray, tris_per_ray;
    uint64_t rays_checked, differ;
    const bvh *tree;             /* the last tree built (valid during the callback) */
} variant_result;

typedef struct lesson lesson;
struct lesson {
    const char *id;              /* "01_median": names the binary's outputs */
    const char *title;           /* one line: what the lesson shows */
    const char *default_scene;
    const char *help;            /* extra lines for --help (lesson options), or NULL */
    /* Lesson-specific option at argv[*i]: return 1 when taken (advance *i past a
     * value), 0 when unknown, -1 when its value is bad. NULL: none. */
    int (*parse_option)(int argc, char **argv, int *i);
    const lesson_variant *variants;
    int nvariants;
    /* Called after each scene with every builder's results, for what a lesson prints
     * beyond the common table (e.g. a claim from the slides, checked). NULL: none. */
    void (*after_scene)(const lesson *L, const char *scene, const mesh *m, const variant_result *r, int n);
};

/* Options every lesson has; lessons may read them (e.g. the SAH constants). */
typedef struct {
    int width, height;
    int warmup, reps;
    int verify;                  /* --verify: every primary ray against brute force */
    tri_test test;
    sah_params sah;
    const char *out_dir;
    /* The display (common/display.h). */
    int images;                  /* PNG files in out_dir, drawn offscreen: 1 unless --window or --no-images */
    int plots;                   /* the plots (gnuplot: .dat, .gp, .png): 1 unless --no-images */
    int window;                  /* --window: the interactive viewer, scene by scene */
    int frames;                  /* --frames N: close the window after N frames (0: when closed) */
    int verify_raster;           /* --verify-raster: primary hits against OpenGL's rasterisation */
    int level_lo, level_hi;      /* --level L[:M]: depths of the boxes drawn over the picture */
} driver_options;
extern driver_options driver_opts;

/* For after_scene callbacks: the result of the builder called name (NULL when it
 * did not run on this scene). */
const variant_result *variant_find(const variant_result *r, int n, const char *name);
/* Render speed from the fastest of the timed runs, in Mrays/s: on a shared machine
 * other load only ever adds time, so the minimum is the steadier figure for a ratio. */
double variant_fast_mrays(const variant_result *r);
/* How a measured ratio compares with a slide's claim: within 10% is "as claimed". */
const char *against_claim(double measured, double claimed, int higher_is_better);

/* 1 when a is one of lesson_main's own options that take a value (--width W, ...).
 * A lesson that reads some of its options before lesson_main (to set up its
 * builders) skips their values with it, so that a value is never taken for an
 * option (--out --adaptive names a folder). */
int driver_option_takes_value(const char *a);
/* For a lesson's parse_option: when argv[*i] is `name`, read the integer after it
 * into *out (lo..hi) and step *i past it: 1, or -1 when the value is missing or bad;
 * 0 when argv[*i] is another option. */
int driver_int_option(int argc, char **argv, int *i, const char *name, long lo, long hi, long *out);

/* Runs the lesson; returns the process exit status: 0 fine, 1 a check failed
 * (invalid tree, hits that differ, or --verify-raster below RASTER_AGREE_MIN),
 * 2 bad usage or input, or no window could be opened. */
int lesson_main(const lesson *L, int argc, char **argv);

#endif
