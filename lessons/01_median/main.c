/* LESSON 01 - median split: the baseline every later lesson is measured against.
 *
 * Shows:   two top-down builds that ignore box sizes: the spatial midpoint of the
 *          centroids' longest axis, and the object median (half the triangles on
 *          each side). The idea is in median.c.
 * Slides:  5-7 (what a BVH should minimise), 16 (median split).
 * Run:     make && build/01_median [SCENE...] [--verify] [--max-leaf N] [--help]
 *          e.g. build/01_median bunny --verify   (after `make scenes`)
 *          build/01_median bunny --window        (look around; keys below)
 *          build/01_median bunny --verify-raster (hits against OpenGL's raster)
 * Prints:  one row per builder: build ms, nodes, depth, SAH cost, render ms,
 *          Mrays/s, nodes and triangles tested per ray, hits unlike brute force.
 * Writes:  drawn offscreen by OpenGL: out/01_median_shaded.png (the first builder's
 *          picture), and with both builders side by side (midpoint left)
 *          out/01_median_heat.png (nodes visited, one scale),
 *          out/01_median_heat_tris.png (triangles tested), out/01_median_boxes.png
 *          (boxes at depth 3; --level L[:M] for others); out/01_median.csv; with
 *          --verify-raster out/01_median_raster_diff.png. With several scenes the
 *          pictures carry the scene's name (out/01_median_bunny_heat.png).
 * Keys:    (--window) W A S D R F move, arrows or left-drag look, B / Shift+B next /
 *          previous builder, V or 1 2 3 view (shaded, heat of nodes, heat of
 *          triangles), O boxes on/off, ] [ deeper/shallower boxes (Shift: widen or
 *          narrow the range), P screenshot to out/, H list the keys, Esc or Q close. */
#include <stdlib.h>
#include <string.h>
#include "common/driver.h"
#include "median.h"

static median_options midpoint = { SPLIT_MIDPOINT, MEDIAN_MAX_LEAF_DEFAULT };
static median_options median = { SPLIT_MEDIAN, MEDIAN_MAX_LEAF_DEFAULT };

static int parse_option(int argc, char **argv, int *i)
{
    long v;
    int r = driver_int_option(argc, argv, i, "--max-leaf", 1, 1000000, &v);
    if (r == 1) midpoint.max_leaf = median.max_leaf = (uint32_t)v;
    return r;
}

int main(int argc, char **argv)
{
    static const lesson_variant variants[] = {
        { "midpoint", build_median, &midpoint, 0 },
        { "median", build_median, &median, 0 },
    };
    static const lesson L = {
        .id = "01_median",
        .title = "median split: spatial midpoint against object median",
        .default_scene = "sphere",
        .help = "  --max-leaf N     largest leaf (default 4)\n",
        .parse_option = parse_option,
        .variants = variants,
        .nvariants = 2,
    };
    return lesson_main(&L, argc, argv);
}
