/* mesh.h - a triangle soup with centroids, and its loaders.
 *
 * Loaders read Wavefront OBJ, OFF, PLY (ASCII or binary) and the plain .tri format
 * (nine floats per line: the three vertices of one triangle). They either load the
 * whole file or refuse it with a message "FILE:LINE: reason" (in a binary PLY body,
 * which has no lines, the element instead: "FILE: ELEMENT N of COUNT (byte B):
 * reason", "FILE: file ends inside ELEMENT N of COUNT (byte B)", or the number of
 * bytes left over after the last element); a half-loaded mesh is never returned. */
#ifndef PBVH_MESH_H
#define PBVH_MESH_H

#include <stddef.h>
#include <stdint.h>
#include "vec.h"

typedef struct { vec3 v0, v1, v2; } tri;

typedef struct {
    tri *tris;
    vec3 *centroids;   /* centroids[i]: the centre of tris[i]'s bounding box (mesh.c) */
    uint32_t count;
} mesh;

/* Largest mesh we accept: triangle indices must fit the 32-bit node fields. */
#define MESH_MAX_TRIS (1u << 30)

/* Space for n triangles (contents undefined). Returns 0, or -1 when out of memory. */
int mesh_alloc(mesh *m, uint32_t n);
void mesh_free(mesh *m);
/* Recompute every centroid from the vertices (after loading or deforming). */
void mesh_update_centroids(mesh *m);
/* Bounds of all vertices, and of all centroids. */
aabb mesh_bounds(const mesh *m);
aabb mesh_centroid_bounds(const mesh *m);
static inline aabb tri_bounds(const tri *t)
{
    aabb b = aabb_grow(aabb_grow(aabb_grow(aabb_empty(), t->v0), t->v1), t->v2);
    return b;
}
/* Split every triangle into four at its edges' midpoints, until the mesh has at least
 * `at_least` triangles (none when it has that many already): the way a benchmark makes
 * a real mesh as large as it needs, keeping its shape. A midpoint is computed from its
 * edge's two ends alone, the same for both triangles that share the edge, so a closed
 * mesh stays closed. (Far from the origin, rounds past the float resolution of the
 * coordinates round midpoints onto corners: such children have no area.) Returns 0,
 * or one of the reasons below: EMPTY and TOO_MANY (past MESH_MAX_TRIS) leave the mesh
 * as it was; NO_MEMORY leaves it as the last whole round made it, centroids
 * included. */
enum { MESH_SUBDIVIDE_EMPTY = -1, MESH_SUBDIVIDE_TOO_MANY = -2, MESH_SUBDIVIDE_NO_MEMORY = -3 };
int mesh_subdivide(mesh *m, uint32_t at_least);

/* Index of the first triangle with a NaN or infinite coordinate, or -1.
 * Builders call this: a NaN must never reach a box. */
long mesh_find_nonfinite(const mesh *m);

/* Load by extension (.obj, .off, .ply, .tri; case-insensitive). On failure returns -1,
 * leaves *m empty and writes "FILE:LINE: reason" (or "FILE: reason") into err. */
int mesh_load(const char *path, mesh *m, char *err, size_t errlen);
/* Does path's extension name a format mesh_load reads? */
int mesh_format_known(const char *path);
int mesh_load_obj(const char *path, mesh *m, char *err, size_t errlen);
int mesh_load_off(const char *path, mesh *m, char *err, size_t errlen);
int mesh_load_tri(const char *path, mesh *m, char *err, size_t errlen);
int mesh_load_ply(const char *path, mesh *m, char *err, size_t errlen);

#endif
