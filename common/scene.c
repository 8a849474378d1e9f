/* scene.c - resolving a scene SPEC (file, .scene file, built-in, cached real mesh)
 * and reading the .scene format. See scene.h for both.
 *
 * A SPEC is resolved in this order:
 *   1. an existing file (not a directory): .scene here, anything else by mesh_load;
 *   2. NAME[:COUNT[:SEED]] with NAME a built-in: generated (default count from
 *      builtin_scenes, default seed 1);
 *   3. NAME[:COUNT] with NAME a cached real mesh: loaded from scene_cache_dir(), and
 *      subdivided to at least COUNT triangles when a COUNT is given;
 *   4. otherwise an error listing what exists.
 * Whatever fails, *s is left empty and err holds one line saying why. */
#include <ctype.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "scene.h"
#include "mesh_load.h"

#ifndef PBVH_ROOT
#define PBVH_ROOT "."
#endif

#define DEFAULT_SEED 1u
#define PATH_CAP 4096

const cached_mesh cached_meshes[] = {
    { "bunny", "bunny00.off" },
    { "armadillo", "armadillo.off" },
    { "elephant", "refined_elephant.off" },
    { "dragon", "ChineseDragon-10kv.off" },
    { NULL, NULL }
};

const char *scene_cache_dir(void)
{
    const char *env = getenv("PBVH_CACHE");
    if (env && *env) return env;
    return PBVH_ROOT "/scenes/cache";
}

static void set_err(char *err, size_t errlen, const char *fmt, ...)
{
    if (!err || errlen == 0) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

/* Prefix an error already in err with "FILE:LINE: ". */
static void prefix_err(char *err, size_t errlen, const char *file, long line)
{
    if (!err || errlen == 0) return;
    char *old = malloc(errlen);
    if (!old) return;
    memcpy(old, err, errlen);
    old[errlen - 1] = '\0';
    set_err(err, errlen, "%s:%ld: %s", file, line, old);
    free(old);
}

static int is_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && !S_ISDIR(st.st_mode);
}

/* Does path end in ext (which starts with '.'), ignoring case? */
static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), e = strlen(ext);
    if (n < e) return 0;
    for (size_t i = 0; i < e; i++)
        if (tolower((unsigned char)path[n - e + i]) != tolower((unsigned char)ext[i])) return 0;
    return 1;
}

/* "random, sphere, ..." into buf. */
static const char *builtin_list(char *buf, size_t cap)
{
    size_t used = 0;
    buf[0] = '\0';
    for (const builtin_scene *b = builtin_scenes; b->name; b++) {
        int n = snprintf(buf + used, cap - used, "%s%s", used ? ", " : "", b->name);
        if (n < 0 || (size_t)n >= cap - used) break;
        used += (size_t)n;
    }
    return buf;
}

static const char *cached_list(char *buf, size_t cap)
{
    size_t used = 0;
    buf[0] = '\0';
    for (const cached_mesh *c = cached_meshes; c->name; c++) {
        int n = snprintf(buf + used, cap - used, "%s%s", used ? ", " : "", c->name);
        if (n < 0 || (size_t)n >= cap - used) break;
        used += (size_t)n;
    }
    return buf;
}

/* A non-negative decimal integer of len characters, digits only (no sign, no space),
 * at most max. */
static int parse_uint(const char *s, size_t len, uint64_t max, uint64_t *out)
{
    if (len == 0) return -1;
    uint64_t v = 0;
    for (size_t i = 0; i < len; i++) {
        if (s[i] < '0' || s[i] > '9') return -1;
        unsigned d = (unsigned)(s[i] - '0');
        if (v > (max - d) / 10) return -1;
        v = v * 10 + d;
    }
    *out = v;
    return 0;
}

/* The result of looking a SPEC up among the names (built-ins and cached meshes). */
enum {
    NAMED_NONE,          /* not a built-in or cached name */
    NAMED_OK,
    NAMED_ERROR,         /* our message, without a location */
    NAMED_LOADER_ERROR   /* mesh_load's message, which names its own FILE:LINE */
};

/* The COUNT field of spec, from cs up to end (NULL: to the end of the string). */
static int parse_count(const char *spec, const char *cs, const char *end, uint64_t *count,
                       char *err, size_t errlen)
{
    size_t clen = end ? (size_t)(end - cs) : strlen(cs);
    if (parse_uint(cs, clen, MESH_MAX_TRIS, count) == 0) return 0;
    set_err(err, errlen, "%s: bad triangle count '%.*s' (expected an integer from 0 to %u)",
            spec, (int)(clen > 64 ? 64 : clen), cs, (unsigned)MESH_MAX_TRIS);
    return -1;
}

/* Try NAME[:COUNT[:SEED]] and cached names. NAMED_NONE if NAME is neither. Errors
 * are written without a location; callers add theirs. */
static int load_named(const char *spec, mesh *m, char *err, size_t errlen)
{
    char name[64];
    const char *colon = strchr(spec, ':');
    size_t nlen = colon ? (size_t)(colon - spec) : strlen(spec);
    if (nlen == 0 || nlen >= sizeof name) return NAMED_NONE;
    memcpy(name, spec, nlen);
    name[nlen] = '\0';

    const builtin_scene *b = builtin_find(name);
    if (b) {
        uint64_t count = b->default_count, seed = DEFAULT_SEED;
        if (colon) {
            const char *colon2 = strchr(colon + 1, ':');
            if (parse_count(spec, colon + 1, colon2, &count, err, errlen) != 0) return NAMED_ERROR;
            if (colon2) {
                const char *ss = colon2 + 1;
                if (strchr(ss, ':')) {
                    set_err(err, errlen, "%s: too many fields (expected NAME[:COUNT[:SEED]])", spec);
                    return NAMED_ERROR;
                }
                if (parse_uint(ss, strlen(ss), UINT64_MAX, &seed) != 0) {
                    set_err(err, errlen, "%s: bad seed '%.64s' (expected an integer from 0 to %llu)",
                            spec, ss, (unsigned long long)UINT64_MAX);
                    return NAMED_ERROR;
                }
            }
        }
        if (b->gen(m, (uint32_t)count, seed) != 0) {
            memset(m, 0, sizeof *m);
            set_err(err, errlen, "%s: out of memory generating %llu triangles", spec,
                    (unsigned long long)count);
            return NAMED_ERROR;
        }
        return NAMED_OK;
    }

    for (const cached_mesh *c = cached_meshes; c->name; c++) {
        if (strcmp(c->name, name) != 0) continue;
        /* NAME:COUNT: the real mesh subdivided to at least COUNT triangles. */
        uint64_t count = 0;
        if (colon) {
            const char *colon2 = strchr(colon + 1, ':');
            if (colon2) {
                set_err(err, errlen, "%s: the cached mesh '%s' takes a COUNT but no SEED", spec, name);
                return NAMED_ERROR;
            }
            if (parse_count(spec, colon + 1, NULL, &count, err, errlen) != 0) return NAMED_ERROR;
        }
        char path[PATH_CAP];
        const char *dir = scene_cache_dir();
        int n = snprintf(path, sizeof path, "%s/%s", dir, c->file);
        if (n < 0 || (size_t)n >= sizeof path) {
            set_err(err, errlen, "%s: cache path too long", spec);
            return NAMED_ERROR;
        }
        if (!is_file(path)) {
            set_err(err, errlen, "%s: real mesh not cached (no %s); run `make scenes` to fetch it",
                    spec, path);
            return NAMED_ERROR;
        }
        if (mesh_load(path, m, err, errlen) != 0) return NAMED_LOADER_ERROR;
        uint32_t loaded = m->count;
        int why = mesh_subdivide(m, (uint32_t)count);
        if (why != 0) {
            set_err(err, errlen, "%s: cannot subdivide %s's %u triangles to %llu: %s", spec, name, loaded,
                    (unsigned long long)count,
                    why == MESH_SUBDIVIDE_EMPTY      ? "the mesh has none"
                    : why == MESH_SUBDIVIDE_TOO_MANY ? "past the 2^30 triangles a mesh may have"
                                                     : "out of memory");
            mesh_free(m);
            return NAMED_ERROR;
        }
        return NAMED_OK;
    }
    return NAMED_NONE;
}

static void no_such_scene(const char *spec, const char *path, char *err, size_t errlen)
{
    char bl[256], cl[128];
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        set_err(err, errlen, "%s: is a directory, not a mesh or scene file", spec);
        return;
    }
    set_err(err, errlen, "%s: no such file or built-in scene (built-ins: %s; after `make scenes`: %s)",
            spec, builtin_list(bl, sizeof bl), cached_list(cl, sizeof cl));
}

/* --- .scene files --------------------------------------------------------------- */

#define MAX_TOKENS 32

/* Split line (modified in place; its '#' comment already cut off by the reader)
 * into whitespace-separated tokens. Returns the number of tokens, or MAX_TOKENS + 1
 * when there are more. */
static int tokenize(char *line, char **tok)
{
    int n = 0;
    char *p = line;
    for (;;) {
        while (*p && isspace((unsigned char)*p)) p++;
        if (!*p) break;
        if (n == MAX_TOKENS) return MAX_TOKENS + 1;
        tok[n++] = p;
        while (*p && !isspace((unsigned char)*p)) p++;
        if (*p) *p++ = '\0';
    }
    return n;
}

static int parse_float(const char *s, float *out)
{
    char *end;
    errno = 0;
    float v = strtof(s, &end);
    if (end == s || *end != '\0' || !isfinite(v)) return -1;
    *out = v;
    return 0;
}

/* camera eye X Y Z target X Y Z [up X Y Z] [fov DEG]; tok[0] is "camera". */
static int parse_camera(char **tok, int n, camera *cam, char *why, size_t whylen)
{
    camera c;
    c.up = v3(0.0f, 1.0f, 0.0f);
    c.fov_deg = 45.0f;
    int have_up = 0, have_fov = 0;
    int i = 1;
    const char *want[2] = { "eye", "target" };
    vec3 *dst[2] = { &c.eye, &c.target };
    for (int k = 0; k < 2; k++) {
        if (i >= n) {
            snprintf(why, whylen, "camera: expected '%s', got the end of the line", want[k]);
            return -1;
        }
        if (strcmp(tok[i], want[k]) != 0) {
            snprintf(why, whylen, "camera: expected '%s', got '%s'", want[k], tok[i]);
            return -1;
        }
        i++;
        float xyz[3];
        for (int a = 0; a < 3; a++, i++) {
            if (i >= n) { snprintf(why, whylen, "camera: %s needs 3 numbers", want[k]); return -1; }
            if (parse_float(tok[i], &xyz[a]) != 0) {
                snprintf(why, whylen, "camera: %s: '%s' is not a finite number", want[k], tok[i]);
                return -1;
            }
        }
        *dst[k] = v3(xyz[0], xyz[1], xyz[2]);
    }
    while (i < n) {
        if (strcmp(tok[i], "up") == 0 && !have_up) {
            i++;
            float xyz[3];
            for (int a = 0; a < 3; a++, i++) {
                if (i >= n) { snprintf(why, whylen, "camera: up needs 3 numbers"); return -1; }
                if (parse_float(tok[i], &xyz[a]) != 0) {
                    snprintf(why, whylen, "camera: up: '%s' is not a finite number", tok[i]);
                    return -1;
                }
            }
            c.up = v3(xyz[0], xyz[1], xyz[2]);
            have_up = 1;
        } else if (strcmp(tok[i], "fov") == 0 && !have_fov) {
            i++;
            if (i >= n) { snprintf(why, whylen, "camera: fov needs a number"); return -1; }
            if (parse_float(tok[i], &c.fov_deg) != 0) {
                snprintf(why, whylen, "camera: fov: '%s' is not a finite number", tok[i]);
                return -1;
            }
            /* Below 1 degree a pixel's step in the ray direction nears float's
             * rounding of the direction itself (at 1e-30 every ray was the same). */
            if (!(c.fov_deg >= 1.0f && c.fov_deg <= 179.0f)) {
                snprintf(why, whylen, "camera: fov %s is not in [1, 179] degrees", tok[i]);
                return -1;
            }
            i++;
            have_fov = 1;
        } else {
            snprintf(why, whylen, "camera: unexpected '%s' (expected [up X Y Z] [fov DEG], each once)",
                     tok[i]);
            return -1;
        }
    }
    vec3 dir = v3_sub(c.target, c.eye);
    if (dir.x == 0.0f && dir.y == 0.0f && dir.z == 0.0f) {
        snprintf(why, whylen, "camera: eye and target are the same point");
        return -1;
    }
    if (!v3_is_finite(dir)) {
        snprintf(why, whylen, "camera: eye and target are too far apart");
        return -1;
    }
    vec3 side = v3_cross(v3_normalize(dir), v3_normalize(c.up));
    if (!(v3_dot(side, side) > 1e-12f)) {
        snprintf(why, whylen, "camera: up is zero or parallel to the view direction");
        return -1;
    }
    *cam = c;
    return 0;
}

/* Resolve the SPEC of a `mesh` record: a file relative to the scene file's folder,
 * else a built-in or cached name. */
static int load_scene_mesh(const char *file, long line, const char *spec, mesh *m,
                           char *err, size_t errlen)
{
    char path[PATH_CAP];
    const char *slash = strrchr(file, '/');
    if (spec[0] == '/' || !slash) {
        if (strlen(spec) >= sizeof path) {
            set_err(err, errlen, "%s:%ld: mesh path too long", file, line);
            return -1;
        }
        strcpy(path, spec);
    } else {
        int n = snprintf(path, sizeof path, "%.*s/%s", (int)(slash - file), file, spec);
        if (n < 0 || (size_t)n >= sizeof path) {
            set_err(err, errlen, "%s:%ld: mesh path too long", file, line);
            return -1;
        }
    }
    if (has_ext(spec, ".scene")) {
        set_err(err, errlen, "%s:%ld: mesh %s: a scene file cannot include another scene file",
                file, line, spec);
        return -1;
    }
    if (is_file(path)) {
        /* A loader's errors name their own FILE:LINE; a format none reads has no line
         * of its own, so it gets the scene file's. */
        if (mesh_load(path, m, err, errlen) == 0) return 0;
        if (!mesh_format_known(path)) prefix_err(err, errlen, file, line);
        return -1;
    }
    int r = load_named(spec, m, err, errlen);
    if (r == NAMED_OK) return 0;
    if (r == NAMED_NONE) no_such_scene(spec, path, err, errlen);
    if (r != NAMED_LOADER_ERROR) prefix_err(err, errlen, file, line);
    return -1;
}

/* Read a .scene file: check every record first, then load its mesh. */
static int load_scene_file(const char *file, scene *s, char *err, size_t errlen)
{
    /* Read as the mesh loaders read text: LF, CRLF or CR line ends, a BOM, and
     * binary data refused with its line. */
    reader r;
    char *line, *mesh_spec = NULL;
    long lineno, mesh_line = 0, camera_line = 0;
    int rc = -1;
    char why[256];
    if (load_open_text(&r, file, err, errlen) != 0) goto done;
    while ((line = load_next_content(&r))) {
        lineno = r.line;
        char *tok[MAX_TOKENS];
        int n = tokenize(line, tok);
        if (n == 0) continue;
        if (n > MAX_TOKENS) {
            set_err(err, errlen, "%s:%ld: too many tokens (more than %d)", file, lineno, MAX_TOKENS);
            goto done;
        }
        if (strcmp(tok[0], "mesh") == 0) {
            if (n == 1) {
                set_err(err, errlen, "%s:%ld: mesh: expected a SPEC (file or built-in)", file, lineno);
                goto done;
            }
            if (n > 2) {
                set_err(err, errlen, "%s:%ld: mesh: unexpected '%.64s' after the SPEC", file, lineno, tok[2]);
                goto done;
            }
            if (mesh_spec) {
                set_err(err, errlen, "%s:%ld: a second mesh record (the first is on line %ld)",
                        file, lineno, mesh_line);
                goto done;
            }
            mesh_spec = strdup(tok[1]);
            if (!mesh_spec) { set_err(err, errlen, "%s:%ld: out of memory", file, lineno); goto done; }
            mesh_line = lineno;
        } else if (strcmp(tok[0], "camera") == 0) {
            if (camera_line) {
                set_err(err, errlen, "%s:%ld: a second camera record (the first is on line %ld)",
                        file, lineno, camera_line);
                goto done;
            }
            if (parse_camera(tok, n, &s->cam, why, sizeof why) != 0) {
                set_err(err, errlen, "%s:%ld: %s", file, lineno, why);
                goto done;
            }
            s->has_camera = 1;
            camera_line = lineno;
        } else {
            set_err(err, errlen, "%s:%ld: unknown record '%.64s' (expected mesh or camera)",
                    file, lineno, tok[0]);
            goto done;
        }
    }
    if (!mesh_spec) {
        set_err(err, errlen, "%s: no mesh record", file);
        goto done;
    }
    rc = load_scene_mesh(file, mesh_line, mesh_spec, &s->mesh, err, errlen);
done:
    free(r.buf);
    free(mesh_spec);
    return rc;
}

int scene_load(const char *spec, scene *s, char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    if (err && errlen) err[0] = '\0';
    if (!spec || !*spec) {
        set_err(err, errlen, "empty scene SPEC (a mesh or .scene file, or a built-in such as sphere)");
        return -1;
    }
    snprintf(s->name, sizeof s->name, "%s", spec);
    int rc;
    if (is_file(spec)) {
        rc = has_ext(spec, ".scene") ? load_scene_file(spec, s, err, errlen)
                                     : mesh_load(spec, &s->mesh, err, errlen);
    } else {
        int r = load_named(spec, &s->mesh, err, errlen);
        if (r == NAMED_NONE) no_such_scene(spec, spec, err, errlen);
        rc = r == NAMED_OK ? 0 : -1;
    }
    if (rc != 0) scene_free(s);
    return rc;
}

void scene_free(scene *s)
{
    mesh_free(&s->mesh);
    memset(s, 0, sizeof *s);
}

void scene_tag(const char *spec, char *out, size_t n)
{
    const char *base = strrchr(spec, '/');
    base = base ? base + 1 : spec;
    size_t k = 0;
    for (; *base && *base != '.' && k + 1 < n; base++)
        out[k++] = (isalnum((unsigned char)*base) || *base == '-') ? *base : '_';
    out[k] = 0;
}
