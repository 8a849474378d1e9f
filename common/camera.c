/* camera.c - pinhole camera, primary rays, shading and heat maps. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "brute.h"
#include "camera.h"

/* The unit normal of a triangle, formed in double: in float, the cross product of a
 * triangle 1e-37 across underflows to zero, and shading showed it black. */
static vec3 tri_normal(const tri *t)
{
    double a[3], b[3];
    for (int k = 0; k < 3; k++) {
        a[k] = (double)v3_axis(t->v1, k) - v3_axis(t->v0, k);
        b[k] = (double)v3_axis(t->v2, k) - v3_axis(t->v0, k);
    }
    double n[3] = { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0.0)) return v3(0.0f, 0.0f, 0.0f);
    return v3((float)(n[0] / len), (float)(n[1] / len), (float)(n[2] / len));
}

camera camera_frame(aabb bounds)
{
    camera c;
    c.fov_deg = 45.0f;
    c.up = v3(0.0f, 1.0f, 0.0f);
    if (aabb_is_empty(bounds)) bounds.min = bounds.max = v3(0.0f, 0.0f, 0.0f);
    /* In double: the centre, size and eye of a scene near FLT_MAX overflow in float,
     * and the size of one near 1e-36 underflows. */
    double centre[3], e2 = 0.0;
    for (int k = 0; k < 3; k++) {
        double lo = v3_axis(bounds.min, k), hi = v3_axis(bounds.max, k);
        centre[k] = 0.5 * lo + 0.5 * hi;
        e2 += (hi - lo) * (hi - lo);
    }
    double radius = 0.5 * sqrt(e2);
    if (!(radius > 0.0)) radius = 1.0;
    /* Distance at which a sphere of this radius just fits the vertical field of view. */
    double half_fov = 0.5 * c.fov_deg * 3.14159265358979 / 180.0;
    double dist = radius / sin(half_fov);
    const double dlen = sqrt(0.35 * 0.35 + 0.3 * 0.3 + 1.0);
    const double dir[3] = { 0.35 / dlen, 0.3 / dlen, 1.0 / dlen };
    /* The eye must be a float, with room for the differences the rays make: within
     * FLT_MAX / 4 per axis. On an axis where stepping back would leave that range,
     * the eye steps the other way (towards 0) if that gives more room. A scene too
     * large for either is seen from closer, with the field of view widened to keep
     * its bounding sphere in sight, up to 150 degrees; beyond that the eye is inside
     * the sphere and sees only part of the scene. */
    const double limit = 0.25 * FLT_MAX;
    double step[3], room = INFINITY;
    for (int k = 0; k < 3; k++) {
        double ahead = (limit - centre[k]) / dir[k], back = (limit + centre[k]) / dir[k];
        step[k] = ahead >= dist || ahead >= back ? dir[k] : -dir[k];
        double r = step[k] > 0.0 ? ahead : back;
        if (r < room) room = r > 0.0 ? r : 0.0;
    }
    if (dist > room) {
        dist = room;
        double fov = radius < dist ? 2.0 * asin(radius / dist) * 180.0 / 3.14159265358979 : 150.0;
        c.fov_deg = (float)(fov < 150.0 ? fov : 150.0);
    }
    c.target = v3((float)centre[0], (float)centre[1], (float)centre[2]);
    c.eye = v3((float)(centre[0] + step[0] * dist), (float)(centre[1] + step[1] * dist), (float)(centre[2] + step[2] * dist));
    return c;
}

camera_basis camera_basis_make(const camera *c, int w, int h)
{
    camera_basis cb;
    vec3 fwd = v3_normalize(v3_sub(c->target, c->eye));
    vec3 right = v3_normalize(v3_cross(fwd, c->up));
    vec3 up = v3_cross(right, fwd);
    float half_h = tanf(0.5f * c->fov_deg * 3.14159265f / 180.0f);
    float half_w = half_h * (float)w / (float)h;
    cb.eye = c->eye;
    cb.du = v3_scale(right, 2.0f * half_w / (float)w);
    cb.dv = v3_scale(up, -2.0f * half_h / (float)h);
    cb.corner = v3_add(fwd, v3_sub(v3_scale(up, half_h), v3_scale(right, half_w)));
    float far = 0.0f;
    for (int k = 0; k < 3; k++) {
        far = f_max(far, fabsf(v3_axis(c->eye, k)));
        far = f_max(far, fabsf(v3_axis(c->target, k)));
    }
    cb.len = far >= 0x1p120f ? 4.0f : 1.0f;
    return cb;
}

int frame_alloc(frame *f, int w, int h)
{
    size_t n = (size_t)w * h;
    f->w = w; f->h = h;
    f->hits = malloc(n * sizeof *f->hits);
    f->nodes = malloc(n * sizeof *f->nodes);
    f->tris = malloc(n * sizeof *f->tris);
    if (!f->hits || !f->nodes || !f->tris) { frame_free(f); return -1; }
    return 0;
}

void frame_free(frame *f)
{
    free(f->hits); free(f->nodes); free(f->tris);
    memset(f, 0, sizeof *f);
}

void render_frame(const bvh *b, const mesh *m, const camera *c, tri_test test, frame *f)
{
    camera_basis cb = camera_basis_make(c, f->w, f->h);
    for (int y = 0; y < f->h; y++)
        for (int x = 0; x < f->w; x++) {
            size_t i = (size_t)y * f->w + x;
            ray r = camera_ray(&cb, x, y);
            trav_stats st = { 0, 0 };
            hit h = hit_none(INFINITY);
            bvh_intersect(b, m, &r, test, &h, &st);
            f->hits[i] = h;
            f->nodes[i] = (uint32_t)st.nodes_visited;
            f->tris[i] = (uint32_t)st.tris_tested;
        }
}

void render_frame_brute(const mesh *m, const camera *c, tri_test test, frame *f)
{
    camera_basis cb = camera_basis_make(c, f->w, f->h);
    for (int y = 0; y < f->h; y++)
        for (int x = 0; x < f->w; x++) {
            size_t i = (size_t)y * f->w + x;
            ray r = camera_ray(&cb, x, y);
            hit h = hit_none(INFINITY);
            brute_intersect(m, &r, test, &h);
            f->hits[i] = h;
            f->nodes[i] = 0;
            f->tris[i] = m->count;
        }
}

static uint8_t to_byte(float v) { return (uint8_t)(v <= 0.0f ? 0 : v >= 1.0f ? 255 : v * 255.0f + 0.5f); }

void shade_frame(const frame *f, const mesh *m, const camera *c, image *out)
{
    camera_basis cb = camera_basis_make(c, f->w, f->h);
    for (int y = 0; y < f->h; y++)
        for (int x = 0; x < f->w; x++) {
            const hit *h = &f->hits[(size_t)y * f->w + x];
            if (h->prim == NO_HIT) {
                float g = 0.15f + 0.15f * (float)y / (float)f->h;
                image_set(out, x, y, to_byte(0.4f * g), to_byte(0.5f * g), to_byte(g + 0.1f));
                continue;
            }
            const tri *t = &m->tris[h->prim];
            vec3 n = tri_normal(t);
            vec3 d = v3_normalize(v3_add(cb.corner, v3_add(v3_scale(cb.du, x + 0.5f), v3_scale(cb.dv, y + 0.5f))));
            /* A headlight: brightness is |N.D|, so both sides of a triangle light up. */
            float s = 0.15f + 0.85f * fabsf(v3_dot(n, d));
            image_set(out, x, y, to_byte(s * 0.95f), to_byte(s * 0.85f), to_byte(s * 0.7f));
        }
}

/* Black -> red -> yellow -> white as v goes 0 -> 1. */
static void heat_colour(float v, uint8_t rgb[3])
{
    v = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;      /* NaN goes to 0 too */
    rgb[0] = to_byte(3.0f * v);
    rgb[1] = to_byte(3.0f * v - 1.0f);
    rgb[2] = to_byte(3.0f * v - 2.0f);
}

void heat_frame(const frame *f, uint32_t scale_max, image *out)
{
    float inv = scale_max > 0 ? 1.0f / (float)scale_max : 0.0f;
    /* Rows at the bottom showing the scale, left to right: it needs two columns (one
     * column made the legend's x / (w - 1) a 0 / 0). */
    int legend = f->h >= 64 && f->w >= 2 ? 8 : 0;
    uint8_t rgb[3];
    for (int y = 0; y < f->h; y++)
        for (int x = 0; x < f->w; x++) {
            float v = y >= f->h - legend ? (float)x / (float)(f->w - 1)
                                         : (float)f->nodes[(size_t)y * f->w + x] * inv;
            heat_colour(v, rgb);
            image_set(out, x, y, rgb[0], rgb[1], rgb[2]);
        }
}

uint32_t frame_max_nodes(const frame *f)
{
    uint32_t mx = 0;
    for (size_t i = 0; i < (size_t)f->w * f->h; i++) if (f->nodes[i] > mx) mx = f->nodes[i];
    return mx;
}
