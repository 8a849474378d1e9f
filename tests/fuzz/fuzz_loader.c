/* fuzz_loader.c - a libFuzzer harness for the mesh and scene loaders (issue 6).
 *
 * Built once per format by `make fuzz` (tests/fuzz/fuzz.mk) with FUZZ_FORMAT one of
 * 0 = OBJ, 1 = OFF, 2 = .tri, 3 = .scene, 4 = PLY, and -fsanitize=fuzzer,address,undefined.
 * Each input is written to a file of this process's own in a RAM-backed folder and
 * loaded through the public entry point, as a user's file would be: mesh_load (which
 * picks the loader by the extension) or scene_load. What must hold for every input:
 * no crash, no sanitizer report, no hang (libFuzzer's -timeout); the loader returns 0
 * with a mesh whose triangles are all finite, or -1 with a message and an empty mesh.
 * A failed check aborts, which libFuzzer reports as a crash with the input saved.
 *
 * One deliberate limit: a .scene may name a built-in ("mesh sphere", "mesh
 * random:1000000000", up to 2^30 triangles), which the generator then allocates and
 * fills, as asked: milliseconds to minutes and up to 48 GB per input. That is a
 * request, not a bug, and it would make a million runs take days, so inputs whose
 * mesh record asks for a built-in of more than 2,000 triangles are skipped here
 * (the generators have their own tests). */
#include <ctype.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "common/mesh.h"
#include "common/scene.h"

#ifndef FUZZ_FORMAT
#define FUZZ_FORMAT 0
#endif

static const char *const EXT[5] = { "obj", "off", "tri", "scene", "ply" };
static char path[256];

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc; (void)argv;
    const char *dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    snprintf(path, sizeof path, "%s/pbvh-fuzz-%ld.%s", dir, (long)getpid(), EXT[FUZZ_FORMAT]);
    /* No cached real meshes: the run must not depend on what `make scenes` fetched. */
    setenv("PBVH_CACHE", "/nonexistent-pbvh-cache", 1);
    return 0;
}

/* Does a "mesh" record ask for a built-in of more than 2,000 triangles? Lines and
 * tokens are split as scene.c splits them ('#' comments, isspace). */
static int asks_for_big_builtin(const uint8_t *d, size_t n)
{
    size_t i = 0;
    while (i < n) {
        size_t end = i;
        while (end < n && d[end] != '\n') end++;
        size_t len = end - i;
        char *line = malloc(len + 1);
        if (!line) abort();
        memcpy(line, d + i, len);
        line[len] = '\0';
        int big = 0;
        char *hash = strchr(line, '#');
        if (hash) *hash = '\0';
        char *p = line;
        while (*p && isspace((unsigned char)*p)) p++;
        if (strncmp(p, "mesh", 4) == 0 && isspace((unsigned char)p[4])) {
            p += 4;
            while (*p && isspace((unsigned char)*p)) p++;
            char name[64];
            size_t k = 0;
            while (p[k] && p[k] != ':' && !isspace((unsigned char)p[k]) && k < sizeof name - 1) { name[k] = p[k]; k++; }
            name[k] = '\0';
            const builtin_scene *b = builtin_find(name);
            if (b) {
                uint64_t count = b->default_count;
                if (p[k] == ':') {
                    count = 0;
                    for (size_t j = k + 1; isdigit((unsigned char)p[j]) && count <= 2000; j++) count = count * 10 + (uint64_t)(p[j] - '0');
                }
                big = count > 2000;
            }
        }
        free(line);
        if (big) return 1;
        i = end + 1;
    }
    return 0;
}

static void check_mesh(const mesh *m, int rc, const char *err)
{
    if (rc == 0) {
        if (m->count > 0 && (!m->tris || !m->centroids)) abort();
        if (mesh_find_nonfinite(m) >= 0) abort();          /* the loaders refuse NaN and inf */
    } else {
        if (rc != -1 || m->count != 0 || m->tris || m->centroids) abort();   /* nothing half-loaded */
        if (!err[0]) abort();                               /* and a message */
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (FUZZ_FORMAT == 3 && asks_for_big_builtin(data, size)) return 0;
    FILE *f = fopen(path, "wb");
    if (!f) { perror(path); abort(); }
    if (size && fwrite(data, 1, size, f) != size) { perror(path); abort(); }
    fclose(f);
    char err[512];
    err[0] = '\0';
    if (FUZZ_FORMAT == 3) {
        scene s;
        int rc = scene_load(path, &s, err, sizeof err);
        check_mesh(&s.mesh, rc, err);
        if (rc == 0) scene_free(&s);
    } else {
        mesh m;
        int rc = mesh_load(path, &m, err, sizeof err);
        check_mesh(&m, rc, err);
        if (rc == 0) mesh_free(&m);
    }
    return 0;
}
