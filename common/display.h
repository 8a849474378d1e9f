/* display.h - what a lesson shows, drawn by OpenGL, in a window or offscreen.
 *
 * One drawing function, display_draw, makes every picture: the ray-traced image
 * (shaded, or a heat map) as a texture on a full-screen quad, and optionally the
 * BVH's boxes over it as lines, seen through the same camera. It draws into
 * whichever context the display has:
 *   - offscreen (display_open_offscreen): OSMesa's software rasteriser, no display
 *     needed; display_read brings the pixels back with glReadPixels, and the lesson
 *     driver writes them as the PNG files in out/;
 *   - a window (display_open_window, GLFW): what the interactive viewer
 *     (display_viewer_run) shows.
 * So the files a grader reads are the pictures a student sees.
 *
 * An independent check of the ray tracer, owing nothing to the BVH:
 * display_raster_ids lets OpenGL rasterise the mesh itself with each triangle's
 * index as its flat colour; raster_compare counts the pixels where the ray tracer's
 * closest hit names the same triangle. See RASTER_AGREE_MIN for what to expect.
 *
 * None of this runs in a timed loop: the driver draws after it has measured. */
#ifndef PBVH_DISPLAY_H
#define PBVH_DISPLAY_H

#include <stddef.h>
#include <stdint.h>
#include "bvh.h"
#include "camera.h"
#include "image.h"
#include "mesh.h"

typedef struct display display;

/* --- Pictures of a ray-traced frame -------------------------------------- */

typedef enum { VIEW_SHADED = 0, VIEW_HEAT_NODES, VIEW_HEAT_TRIS, VIEW_COUNT } display_view;
const char *display_view_name(display_view v);    /* "shaded", "heat: nodes", ... */
/* The largest counter of a heat view over the frame (0 for VIEW_SHADED). */
uint32_t view_max(const frame *f, display_view v);
/* The picture of one view: shade_frame, or heat_frame of nodes visited or of
 * triangles tested on the scale [0, scale] (black-red-yellow-white). out must be
 * allocated at the frame's size. */
void view_picture(const frame *f, const mesh *m, const camera *c, display_view v, uint32_t scale, image *out);

/* --- Contexts ------------------------------------------------------------- */

/* An OSMesa context drawing into a w x h buffer in memory. NULL on failure, with
 * the reason in err. */
display *display_open_offscreen(int w, int h, char *err, size_t errlen);
/* A w x h GLFW window titled `title`. NULL on failure with the reason in err; when
 * there is no display at all (glfwInit fails: DISPLAY unset, no X server), err
 * starts with "no display: ". Implemented in display_window.c. */
display *display_open_window(int w, int h, const char *title, char *err, size_t errlen);
void display_close(display *d);
/* Can a window be opened at all? 1, or 0 with the "no display: ..." message in
 * err. Lets a program fail before its long work rather than after it. */
int display_window_available(char *err, size_t errlen);
void display_size(const display *d, int *w, int *h);

/* --- Drawing -------------------------------------------------------------- */

/* What one picture shows. */
typedef struct {
    const image *picture;        /* the ray-traced image, stretched over the whole frame */
    const bvh *tree;             /* NULL: no boxes */
    const camera *cam;           /* the picture's camera; the boxes are seen through it */
    int level_lo, level_hi;      /* draw the boxes of the nodes at these depths (root: 0) */
} display_frame;

/* Levels of boxes drawn when nothing else is asked for (the driver's --level). */
#define DISPLAY_LEVEL_DEFAULT 3

/* Draw f into the whole framebuffer. Returns the number of boxes drawn. */
int display_draw(display *d, const display_frame *f);
/* The framebuffer, top row first, into out (allocated here; image_free it).
 * 0, or -1 when out of memory. */
int display_read(display *d, image *out);

/* The projection of camera_ray: a world point lands in the GL pixel whose centre
 * the ray tracer's ray through that point passes, for a w x h picture. near and
 * far bound the depth range kept. Column-major, for glLoadMatrixd. Exposed for the
 * tests. */
void display_projection(const camera *c, int w, int h, double near_z, double far_z, double proj[16],
                        double view[16]);

/* --- The rasterised reference --------------------------------------------- */

/* Rasterise m through camera c at the display's size, each triangle flat-coloured
 * with its index + 1 as a 24-bit RGB number (0 is the background), depth test on,
 * no lighting, dithering or multisampling. ids[y * w + x] (row 0 at the top, like
 * frame.hits) receives the triangle index or NO_HIT. The near and far planes are
 * fitted to the mesh's bounds. 0, or -1 when the mesh has more triangles than 24
 * bits can name (message in err) or memory runs out. */
#define RASTER_MAX_TRIS 0xFFFFFEu
int display_raster_ids(display *d, const mesh *m, const camera *c, uint32_t *ids, char *err, size_t errlen);

/* How the ray tracer's primary hits compare with the rasterised IDs. */
typedef struct {
    uint64_t pixels, agree;
    uint64_t silhouette;         /* one saw a triangle, the other the background */
    uint64_t neighbour;          /* different triangles that share a vertex: an edge's pixel */
    uint64_t other;              /* different triangles that share nothing: depth order */
} raster_agreement;

/* The share of pixels on which the ray tracer and OpenGL must agree, in percent.
 *
 * They differ only where a pixel centre lies (almost) exactly on an edge, or where
 * two surfaces are (almost) at the same depth. The ray tracer decides in float from
 * the exact vertices; the rasteriser first snaps vertices to its sub-pixel grid
 * (1/256 pixel in Mesa's llvmpipe) and keeps 24 bits of depth, then applies its
 * top-left rule. So a pixel whose centre is within about 1/256 pixel of an edge
 * can land on the neighbouring triangle (counted as `neighbour`) or, on an outline,
 * on the background (`silhouette`). The more edge per pixel - many small triangles,
 * a small picture - the more such pixels. Measured on the built-in scenes at their
 * default sizes, 160x120 to 512x384, and on the real meshes: see the numbers in
 * display.c next to raster_compare. Below this share, something is wrong with the
 * camera, the projection or the hits. */
#define RASTER_AGREE_MIN 99.0

/* Compare f's hits with ids. When diff is not NULL it receives (allocated at the
 * frame's size here) a picture of the differences: agreeing pixels grey (hit) or
 * black (miss), differing ones red (silhouette), yellow (neighbour), magenta
 * (other). */
raster_agreement raster_compare(const frame *f, const mesh *m, const uint32_t *ids, image *diff);
static inline double raster_agree_percent(raster_agreement a)
{
    return a.pixels ? 100.0 * (double)a.agree / (double)a.pixels : 100.0;
}

/* --- The interactive viewer (display_window.c) ----------------------------- */

/* Keys, for --help and the lessons' header blocks. */
#define DISPLAY_KEYS_HELP \
    "window keys (--window):\n" \
    "  W A S D, R F     move forward, left, back, right, up, down\n" \
    "  arrows, drag     look around (left mouse button)\n" \
    "  B / Shift+B      next / previous builder\n" \
    "  V, 1 2 3         next view; shaded, heat of nodes visited, heat of triangles tested\n" \
    "  O                box overlay on/off\n" \
    "  ] / [            show deeper / shallower boxes; Shift: widen / narrow the range\n" \
    "  P                screenshot to the out folder\n" \
    "  Space, .         kept for pausing / stepping animations (later lessons)\n" \
    "  H                print these keys\n" \
    "  Esc, Q           close the window\n"

typedef struct {
    const char *id;              /* lesson id: window title and screenshot names */
    const char *scene;           /* the scene's short name */
    const mesh *mesh;
    camera cam;                  /* the starting camera */
    int width, height;           /* the ray-traced picture at rest (smaller while moving) */
    tri_test test;
    int ntrees;
    const bvh *const *trees;     /* one per builder, */
    const char *const *names;    /* its name, */
    const double *build_ms;      /* its build time as the driver measured it */
    uint32_t heat_scale[VIEW_COUNT];   /* fixed heat scales (index by view) */
    int boxes_on, level_lo, level_hi;
    int max_frames;              /* > 0: close after drawing this many frames */
    const char *out_dir;         /* screenshots */
} display_viewer;

/* Open a window and run until it is closed (or max_frames are drawn). Returns 0,
 * or 2 when no window could be opened, with the reason in err. */
int display_viewer_run(const display_viewer *v, char *err, size_t errlen);

#endif
