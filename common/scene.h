/* scene.h - what a lesson renders: a mesh (from a file or a built-in generator) and
 * an optional camera.
 *
 * A scene is named on the command line by a SPEC:
 *   a mesh file         path/to/mesh.obj | .off | .ply | .tri
 *   a scene file        path/to/name.scene (format below)
 *   a built-in          NAME[:COUNT[:SEED]], e.g. sphere, torus:200000, random:1000:7
 *   a cached real mesh  bunny, armadillo, elephant, dragon (after `make scenes`);
 *                       NAME:COUNT subdivides it to at least COUNT triangles
 *                       (mesh_subdivide), e.g. bunny:1000000 (1,206,528)
 *
 * The .scene format is one record per line; '#' starts a comment:
 *   mesh SPEC                        a mesh file (relative to the scene file) or a built-in
 *   camera eye X Y Z target X Y Z [up X Y Z] [fov DEG]
 * Unknown records are refused with FILE:LINE, so later lessons can add theirs
 * (instances, animation) without old files changing meaning. */
#ifndef PBVH_SCENE_H
#define PBVH_SCENE_H

#include <stddef.h>
#include <stdint.h>
#include "mesh.h"
#include "camera.h"

typedef struct {
    char name[256];        /* as given on the command line */
    mesh mesh;
    int has_camera;
    camera cam;            /* valid when has_camera */
} scene;

int scene_load(const char *spec, scene *s, char *err, size_t errlen);
void scene_free(scene *s);

/* The built-in generators; each is deterministic in (count, seed). They return 0, or
 * -1 when out of memory. `count` is the triangle count asked for; generators made of
 * a grid may round it (the actual count is m->count). */
typedef int (*mesh_generator)(mesh *m, uint32_t count, uint64_t seed);
typedef struct {
    const char *name;
    mesh_generator gen;
    uint32_t default_count;
    const char *what;
} builtin_scene;

/* All built-ins, terminated by a {NULL} entry. */
extern const builtin_scene builtin_scenes[];
const builtin_scene *builtin_find(const char *name);

int gen_random(mesh *m, uint32_t count, uint64_t seed);     /* random small triangles in [-1,1]^3 */
int gen_sphere(mesh *m, uint32_t count, uint64_t seed);     /* tessellated unit sphere */
int gen_torus(mesh *m, uint32_t count, uint64_t seed);      /* tessellated torus */
int gen_terrain(mesh *m, uint32_t count, uint64_t seed);    /* height field of random hills */
int gen_single(mesh *m, uint32_t count, uint64_t seed);     /* one triangle */
int gen_empty(mesh *m, uint32_t count, uint64_t seed);      /* no triangles */
int gen_identical(mesh *m, uint32_t count, uint64_t seed);  /* count copies of one triangle */
int gen_coplanar(mesh *m, uint32_t count, uint64_t seed);   /* random triangles all in z = 0 */

/* The real meshes `make scenes` brings, by short name. */
typedef struct { const char *name, *file; } cached_mesh;
extern const cached_mesh cached_meshes[];    /* terminated by {NULL} */
/* Where the cache is: $PBVH_CACHE, else scenes/cache under the source tree. */
const char *scene_cache_dir(void);
/* A short name for output files and tables, at most n-1 characters:
 * "scenes/bunny.scene" -> "bunny", "sphere:2000:3" -> "sphere_2000_3". */
void scene_tag(const char *spec, char *out, size_t n);

#endif
