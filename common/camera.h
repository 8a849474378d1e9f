/* camera.h - a pinhole camera, primary rays, and the pictures a lesson writes:
 * a shaded image and a heat map of the nodes visited per pixel. */
#ifndef PBVH_CAMERA_H
#define PBVH_CAMERA_H

#include "vec.h"
#include "ray.h"
#include "bvh.h"
#include "image.h"

typedef struct {
    vec3 eye, target, up;
    float fov_deg;                  /* vertical field of view */
} camera;

/* Frame a box: look at its centre from the front (+z), a little above and to the
 * right, far enough that its bounding sphere fits the view. */
camera camera_frame(aabb bounds);
/* The primary ray through the centre of pixel (px, py) of a w x h image; row 0 is
 * the top row. Directions are unit vectors times len, which is 1 except where the
 * camera is 2^120 or more from the origin (camera_basis_make): there the far side of
 * a scene near FLT_MAX can lie more than FLT_MAX away, past any float t, and a cube
 * of +-3.4e38 seen from inside came out empty. With len = 4 every distance between
 * floats (at most 2 FLT_MAX sqrt(3)) gives a t in range; 4 is a power of two, so
 * the ray is the same and only t shrinks, exactly. */
typedef struct { vec3 eye, corner, du, dv; float len; } camera_basis;
camera_basis camera_basis_make(const camera *c, int w, int h);
static inline ray camera_ray(const camera_basis *cb, int px, int py)
{
    vec3 p = v3_add(cb->corner, v3_add(v3_scale(cb->du, px + 0.5f), v3_scale(cb->dv, py + 0.5f)));
    return ray_make(cb->eye, v3_scale(v3_normalize(p), cb->len));
}

/* One rendered frame: the closest hit and the counters of every pixel. */
typedef struct {
    int w, h;
    hit *hits;
    uint32_t *nodes;      /* nodes visited per pixel */
    uint32_t *tris;       /* triangles tested per pixel */
} frame;

int frame_alloc(frame *f, int w, int h);
void frame_free(frame *f);
/* Trace every primary ray through the BVH (closest hit), recording counters. */
void render_frame(const bvh *b, const mesh *m, const camera *c, tri_test test, frame *f);
/* The same rays by brute force over all triangles. */
void render_frame_brute(const mesh *m, const camera *c, tri_test test, frame *f);

/* Headlight shading: |N.D|, with misses dark blue. */
void shade_frame(const frame *f, const mesh *m, const camera *c, image *out);
/* Heat map of f->nodes on a fixed scale [0, scale_max] (black-red-yellow-white),
 * with a legend bar along the bottom rows (from a height of 64 and a width of 2). */
void heat_frame(const frame *f, uint32_t scale_max, image *out);
uint32_t frame_max_nodes(const frame *f);

#endif
