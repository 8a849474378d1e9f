/* display.c - the drawing every picture shares, the offscreen backend (OSMesa), the
 * rasterised reference and its comparison with the ray tracer. The window backend
 * and the interactive viewer are in display_window.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <GL/osmesa.h>
#include "display_gl.h"

#ifdef __SANITIZE_ADDRESS__
/* make SANITIZE=1: OSMesa keeps the few hundred bytes of every framebuffer it was
 * made current on until the process ends. Those are Mesa's, not ours; the leak
 * checker would otherwise fail every run that draws. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:libOSMesa.so\nleak:libLLVM\n"; }
#endif

/* --- Pictures of a ray-traced frame -------------------------------------- */

const char *display_view_name(display_view v)
{
    switch (v) {
    case VIEW_SHADED: return "shaded";
    case VIEW_HEAT_NODES: return "heat: nodes visited";
    case VIEW_HEAT_TRIS: return "heat: triangles tested";
    default: return "?";
    }
}

/* heat_frame draws f->nodes. For the triangles-tested view we hand it a copy of
 * the frame whose `nodes` points at the triangle counters: the frame only holds
 * pointers, so nothing is copied but them. */
static frame counters_of(const frame *f, display_view v)
{
    frame g = *f;
    if (v == VIEW_HEAT_TRIS) g.nodes = f->tris;
    return g;
}

uint32_t view_max(const frame *f, display_view v)
{
    if (v == VIEW_SHADED) return 0;
    frame g = counters_of(f, v);
    return frame_max_nodes(&g);
}

void view_picture(const frame *f, const mesh *m, const camera *c, display_view v, uint32_t scale, image *out)
{
    if (v == VIEW_SHADED) {
        shade_frame(f, m, c, out);
        return;
    }
    frame g = counters_of(f, v);
    heat_frame(&g, scale, out);
}

/* --- The function table and the offscreen backend ------------------------ */

int display_gl_load(display_gl *gl, display_gl_proc (*get)(const char *name), char *err, size_t errlen)
{
#define DISPLAY_GL_LOAD(ret, name, args) \
    gl->name = (ret (GLAPIENTRY *) args)get("gl" #name); \
    if (!gl->name) { snprintf(err, errlen, "OpenGL function gl%s is missing", #name); return -1; }
    DISPLAY_GL_FUNCTIONS(DISPLAY_GL_LOAD)
#undef DISPLAY_GL_LOAD
    return 0;
}

static display_gl_proc osmesa_get(const char *name)
{
    return (display_gl_proc)OSMesaGetProcAddress(name);
}

void display_use(display *d)
{
    if (d->osmesa) OSMesaMakeCurrent(d->osmesa, d->buffer, GL_UNSIGNED_BYTE, d->w, d->h);
    else if (d->window) display_window_use(d);
}

display *display_open_offscreen(int w, int h, char *err, size_t errlen)
{
    display *d = calloc(1, sizeof *d);
    if (!d || w < 1 || h < 1) {
        snprintf(err, errlen, "offscreen display: %s", d ? "bad size" : "out of memory");
        free(d);
        return NULL;
    }
    d->w = w; d->h = h;
    /* RGBA, 24 depth bits, no stencil or accumulation buffer. */
    d->osmesa = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    d->buffer = malloc((size_t)w * h * 4);
    if (!d->osmesa || !d->buffer) {
        snprintf(err, errlen, "offscreen display: %s", d->buffer ? "OSMesaCreateContextExt failed" : "out of memory");
        display_close(d);
        return NULL;
    }
    if (!OSMesaMakeCurrent(d->osmesa, d->buffer, GL_UNSIGNED_BYTE, w, h)) {
        snprintf(err, errlen, "offscreen display: OSMesaMakeCurrent failed for %dx%d", w, h);
        display_close(d);
        return NULL;
    }
    if (display_gl_load(&d->gl, osmesa_get, err, errlen) != 0) {
        display_close(d);
        return NULL;
    }
    return d;
}

void display_close(display *d)
{
    if (!d) return;
    if (d->texture && (d->osmesa || d->window)) {
        display_use(d);
        d->gl.DeleteTextures(1, &d->texture);
    }
    if (d->window) display_window_close(d);
    if (d->osmesa) OSMesaDestroyContext(d->osmesa);
    free(d->buffer);
    free(d);
}

void display_set_size(display *d, int w, int h) { d->w = w; d->h = h; }

void display_size(const display *d, int *w, int *h) { *w = d->w; *h = d->h; }

/* --- The projection ------------------------------------------------------- */

/* camera_ray sends pixel (px, py)'s ray along corner + du*(px+0.5) + dv*(py+0.5).
 * Write a world point P as eye + z*(corner + du*a + dv*b): then the ray tracer sees
 * P in pixel (a - 0.5, b - 0.5), i.e. at picture coordinates (a, b) with (0, 0) the
 * top-left corner. (x, y, z) = M^-1 (P - eye) with M = [du dv corner] gives a = x/z,
 * b = y/z; z is the depth along the view direction, because du and dv are at right
 * angles to it and corner's component along it is 1.
 * The view matrix is that M^-1 and the translation by -eye. The projection then
 * maps a to NDC x = 2a/w - 1 and b to NDC y = 1 - 2b/h (GL's y goes up while
 * picture rows go down), each over w_clip = z, and the depth z to [-1, 1] over
 * [near, far]. GL then puts NDC x in pixel column (x + 1) * w/2, which is a, and
 * samples at pixel centres, as the ray tracer does. */
void display_projection(const camera *c, int w, int h, double near_z, double far_z, double proj[16],
                        double view[16])
{
    camera_basis cb = camera_basis_make(c, w, h);
    double du[3] = { cb.du.x, cb.du.y, cb.du.z }, dv[3] = { cb.dv.x, cb.dv.y, cb.dv.z };
    double co[3] = { cb.corner.x, cb.corner.y, cb.corner.z }, eye[3] = { cb.eye.x, cb.eye.y, cb.eye.z };
    /* The rows of the inverse of a 3x3 matrix with columns (a, b, c) are
     * b x c, c x a and a x b, over the determinant a . (b x c). */
    double r[3][3];
    const double *cols[3] = { du, dv, co };
    for (int i = 0; i < 3; i++) {
        const double *a = cols[(i + 1) % 3], *b = cols[(i + 2) % 3];
        r[i][0] = a[1] * b[2] - a[2] * b[1];
        r[i][1] = a[2] * b[0] - a[0] * b[2];
        r[i][2] = a[0] * b[1] - a[1] * b[0];
    }
    double det = du[0] * r[0][0] + du[1] * r[0][1] + du[2] * r[0][2];
    memset(view, 0, 16 * sizeof *view);
    for (int i = 0; i < 3; i++) {
        for (int k = 0; k < 3; k++) view[4 * k + i] = r[i][k] / det;          /* column-major */
        view[12 + i] = -(view[i] * eye[0] + view[4 + i] * eye[1] + view[8 + i] * eye[2]);
    }
    view[15] = 1.0;
    memset(proj, 0, 16 * sizeof *proj);
    proj[0] = 2.0 / w;   proj[8] = -1.0;                 /* x_clip = 2x/w - z */
    proj[5] = -2.0 / h;  proj[9] = 1.0;                  /* y_clip = z - 2y/h */
    proj[10] = (far_z + near_z) / (far_z - near_z);      /* z_clip: -z at near, +z at far */
    proj[14] = -2.0 * far_z * near_z / (far_z - near_z);
    proj[11] = 1.0;                                      /* w_clip = z */
}

/* The depth range [zmin, zmax] of a box's corners in the camera's view. */
static void box_depths(const camera *c, aabb b, double *zmin, double *zmax)
{
    vec3 f = v3_normalize(v3_sub(c->target, c->eye));
    *zmin = INFINITY; *zmax = -INFINITY;
    for (int k = 0; k < 8; k++) {
        vec3 p = v3((k & 1) ? b.max.x : b.min.x, (k & 2) ? b.max.y : b.min.y, (k & 4) ? b.max.z : b.min.z);
        double z = (double)f.x * ((double)p.x - c->eye.x) + (double)f.y * ((double)p.y - c->eye.y) +
                   (double)f.z * ((double)p.z - c->eye.z);
        if (z < *zmin) *zmin = z;
        if (z > *zmax) *zmax = z;
    }
}

/* The camera for GL, with the view transform left to eye_point: GL's float
 * pipeline flushes a scene of 1e-40 to zero, overflows on one near 3e38 and rounds
 * one 1e7 from the origin to its float spacing (the raster check agreed on 82%, 0%
 * and 88% of such spheres' pixels while the rays were right). So points go to GL
 * in eye space, formed in double from P - eye and scaled by a power of two that
 * brings the far depth to about 1; the near and far planes are scaled alike, which
 * gives the same clip coordinates up to that factor: the same picture. */
typedef struct { double view[16], eye[3], scale; } eye_space;

static eye_space load_camera(display *d, const camera *c, int w, int h, double near_z, double far_z)
{
    eye_space e;
    double proj[16];
    e.scale = ldexp(1.0, -ilogb(far_z));
    display_projection(c, w, h, near_z * e.scale, far_z * e.scale, proj, e.view);
    e.eye[0] = c->eye.x; e.eye[1] = c->eye.y; e.eye[2] = c->eye.z;
    d->gl.MatrixMode(GL_PROJECTION);
    d->gl.LoadMatrixd(proj);
    d->gl.MatrixMode(GL_MODELVIEW);
    d->gl.LoadIdentity();
    return e;
}

static void eye_point(const eye_space *e, float x, float y, float z, float out[3])
{
    const double rel[3] = { x - e->eye[0], y - e->eye[1], z - e->eye[2] };
    for (int a = 0; a < 3; a++)
        out[a] = (float)(e->scale * (e->view[a] * rel[0] + e->view[4 + a] * rel[1] + e->view[8 + a] * rel[2]));
}

/* --- Drawing -------------------------------------------------------------- */

/* State every picture starts from: nothing that could change a colour. */
static void plain_state(display *d)
{
    const display_gl *gl = &d->gl;
    gl->Viewport(0, 0, d->w, d->h);
    gl->Disable(GL_DEPTH_TEST);
    gl->Disable(GL_LIGHTING);
    gl->Disable(GL_BLEND);
    gl->Disable(GL_DITHER);
    gl->Disable(GL_CULL_FACE);
    gl->Disable(GL_TEXTURE_2D);
    gl->Disable(GL_SCISSOR_TEST);
    gl->ShadeModel(GL_FLAT);
    gl->MatrixMode(GL_PROJECTION);
    gl->LoadIdentity();
    gl->MatrixMode(GL_MODELVIEW);
    gl->LoadIdentity();
}

static void draw_picture(display *d, const image *img)
{
    const display_gl *gl = &d->gl;
    if (!d->texture) {
        gl->GenTextures(1, &d->texture);
        gl->BindTexture(GL_TEXTURE_2D, d->texture);
        /* One texel per pixel when the sizes match, and no blending of texels. */
        gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    }
    gl->BindTexture(GL_TEXTURE_2D, d->texture);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 1);             /* RGB rows are not padded */
    gl->TexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, img->w, img->h, 0, GL_RGB, GL_UNSIGNED_BYTE, img->rgb);
    gl->TexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
    gl->Enable(GL_TEXTURE_2D);
    /* The picture's row 0 is its top row and the texture's t = 0 row, so the quad's
     * top edge (NDC y = +1) takes t = 0. */
    gl->Begin(GL_QUADS);
    gl->TexCoord2f(0.0f, 1.0f); gl->Vertex2f(-1.0f, -1.0f);
    gl->TexCoord2f(1.0f, 1.0f); gl->Vertex2f(1.0f, -1.0f);
    gl->TexCoord2f(1.0f, 0.0f); gl->Vertex2f(1.0f, 1.0f);
    gl->TexCoord2f(0.0f, 0.0f); gl->Vertex2f(-1.0f, 1.0f);
    gl->End();
    gl->Disable(GL_TEXTURE_2D);
}

/* Colours of the levels: the root's, then its children's, ... repeating. */
static const GLubyte level_colours[8][3] = {
    { 255, 255, 255 }, { 255, 210, 0 }, { 0, 220, 255 }, { 255, 60, 200 },
    { 90, 255, 90 }, { 255, 120, 40 }, { 140, 140, 255 }, { 255, 255, 140 },
};

static void eye_vertex(const display_gl *gl, const eye_space *e, float x, float y, float z)
{
    float p[3];
    eye_point(e, x, y, z, p);
    gl->Vertex3f(p[0], p[1], p[2]);
}

static void box_lines(const display_gl *gl, const eye_space *e, const bvh_node *n)
{
    /* The 12 edges: 4 along x, 4 along y, 4 along z. */
    const float *lo = n->bmin, *hi = n->bmax;
    for (int k = 0; k < 4; k++) {
        float a = (k & 1) ? hi[1] : lo[1], b = (k & 2) ? hi[2] : lo[2];
        eye_vertex(gl, e, lo[0], a, b); eye_vertex(gl, e, hi[0], a, b);
        a = (k & 1) ? hi[0] : lo[0];
        eye_vertex(gl, e, a, lo[1], b); eye_vertex(gl, e, a, hi[1], b);
        b = (k & 2) ? hi[1] : lo[1];
        eye_vertex(gl, e, a, b, lo[2]); eye_vertex(gl, e, a, b, hi[2]);
    }
}

static int draw_boxes(display *d, const display_frame *f)
{
    const bvh *t = f->tree;
    if (!t->nodes_used || f->level_hi < f->level_lo || f->level_hi < 0) return 0;
    aabb root = node_box(&t->nodes[0]);
    if (aabb_is_empty(root)) return 0;
    /* Lines are not depth-tested (the picture is flat), so the near plane only has
     * to keep what lies in front of the eye; the far plane must keep the whole tree. */
    double zmin, zmax;
    box_depths(f->cam, root, &zmin, &zmax);
    if (!(zmax > 0)) return 0;
    double far_z = zmax * 1.01, near_z = far_z * 1e-6;
    eye_space e = load_camera(d, f->cam, f->picture ? f->picture->w : d->w, f->picture ? f->picture->h : d->h,
                              near_z, far_z);
    const display_gl *gl = &d->gl;
    gl->LineWidth(1.0f);
    /* Depth-first walk, stopping below the deepest level shown. The stack never
     * holds more than one sibling per level, plus the node being expanded. */
    size_t cap = 2 * (size_t)t->depth + 2;
    uint32_t *stack = malloc(cap * sizeof *stack);
    int *depth_of = malloc(cap * sizeof *depth_of), sp = 0, count = 0;
    if (!stack || !depth_of) { free(stack); free(depth_of); return 0; }
    stack[sp] = 0; depth_of[sp++] = 0;
    gl->Begin(GL_LINES);
    while (sp > 0) {
        sp--;
        const bvh_node *n = &t->nodes[stack[sp]];
        int depth = depth_of[sp];
        if (depth >= f->level_lo) {
            const GLubyte *c = level_colours[depth % 8];
            gl->Color3ub(c[0], c[1], c[2]);
            box_lines(gl, &e, n);
            count++;
        }
        if (n->tri_count == 0 && depth < f->level_hi && (size_t)sp + 2 <= cap) {
            stack[sp] = n->left_first + 1; depth_of[sp++] = depth + 1;
            stack[sp] = n->left_first; depth_of[sp++] = depth + 1;
        }
    }
    gl->End();
    free(stack); free(depth_of);
    return count;
}

int display_draw(display *d, const display_frame *f)
{
    display_use(d);
    plain_state(d);
    d->gl.ClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    d->gl.Clear(GL_COLOR_BUFFER_BIT);
    if (f->picture) draw_picture(d, f->picture);
    int boxes = f->tree && f->cam ? draw_boxes(d, f) : 0;
    d->gl.Finish();
    return boxes;
}

int display_read(display *d, image *out)
{
    display_use(d);
    size_t n = (size_t)d->w * d->h;
    uint8_t *rgba = malloc(n * 4);
    if (!rgba || image_alloc(out, d->w, d->h) != 0) { free(rgba); return -1; }
    d->gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
    d->gl.ReadPixels(0, 0, d->w, d->h, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    /* GL's row 0 is the bottom one. */
    for (int y = 0; y < d->h; y++) {
        const uint8_t *src = rgba + 4 * (size_t)(d->h - 1 - y) * d->w;
        for (int x = 0; x < d->w; x++) image_set(out, x, y, src[4 * x], src[4 * x + 1], src[4 * x + 2]);
    }
    free(rgba);
    return 0;
}

/* --- The rasterised reference --------------------------------------------- */

int display_raster_ids(display *d, const mesh *m, const camera *c, uint32_t *ids, char *err, size_t errlen)
{
    size_t n = (size_t)d->w * d->h;
    if (m->count > RASTER_MAX_TRIS) {
        snprintf(err, errlen, "%u triangles: more than 24-bit colours can name", m->count);
        return -1;
    }
    float *xyz = malloc((size_t)m->count * 9 * sizeof *xyz);
    GLubyte *rgb = malloc((size_t)m->count * 9);
    uint8_t *px = malloc(n * 4);
    if ((m->count && (!xyz || !rgb)) || !px) {
        free(xyz); free(rgb); free(px);
        snprintf(err, errlen, "out of memory for the rasterised reference");
        return -1;
    }
    display_use(d);
    plain_state(d);
    const display_gl *gl = &d->gl;
    gl->ClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    gl->ClearDepth(1.0);
    gl->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    double zmin, zmax;
    box_depths(c, mesh_bounds(m), &zmin, &zmax);
    if (m->count && zmax > 0) {
        /* Near and far planes hugging the mesh keep the 24 depth bits for the mesh.
         * The near plane may not cut anything in front of the eye, though: when
         * the eye is inside the bounds it goes close to the eye. */
        double far_z = zmax * (1.0 + 1e-4), near_z = zmin * (1.0 - 1e-4);
        if (near_z < far_z * 1e-5) {
            /* The far plane then goes back to 1.5 zmax: with near at 1e-5 far, 24-bit
             * depths within 0.3% of the far plane all round to 1.0, the cleared depth,
             * and GL_LESS dropped the far walls of a box seen from inside (the check
             * agreed on 44% of the pixels). At zmax the depth is now 1 - 3e-6. */
            far_z = zmax * 1.5;
            near_z = far_z * 1e-5;
        }
        eye_space e = load_camera(d, c, d->w, d->h, near_z, far_z);
        for (uint32_t i = 0; i < m->count; i++) {
            const tri *t = &m->tris[i];
            const vec3 v[3] = { t->v0, t->v1, t->v2 };
            uint32_t id = i + 1;                        /* 0 stays the background */
            for (int k = 0; k < 3; k++) {
                eye_point(&e, v[k].x, v[k].y, v[k].z, xyz + 9 * (size_t)i + 3 * k);
                GLubyte *q = rgb + 9 * (size_t)i + 3 * k;   /* the same colour on all three */
                q[0] = (GLubyte)(id >> 16); q[1] = (GLubyte)(id >> 8); q[2] = (GLubyte)id;
            }
        }
        gl->Enable(GL_DEPTH_TEST);
        gl->DepthFunc(GL_LESS);     /* at equal depth the first drawn, lowest index, wins */
        gl->EnableClientState(GL_VERTEX_ARRAY);
        gl->EnableClientState(GL_COLOR_ARRAY);
        gl->VertexPointer(3, GL_FLOAT, 0, xyz);
        gl->ColorPointer(3, GL_UNSIGNED_BYTE, 0, rgb);
        gl->DrawArrays(GL_TRIANGLES, 0, (GLsizei)(3 * m->count));
        gl->DisableClientState(GL_COLOR_ARRAY);
        gl->DisableClientState(GL_VERTEX_ARRAY);
        gl->Disable(GL_DEPTH_TEST);
    }
    gl->PixelStorei(GL_PACK_ALIGNMENT, 4);
    gl->ReadPixels(0, 0, d->w, d->h, GL_RGBA, GL_UNSIGNED_BYTE, px);
    for (int y = 0; y < d->h; y++)
        for (int x = 0; x < d->w; x++) {
            const uint8_t *p = px + 4 * ((size_t)(d->h - 1 - y) * d->w + x);
            uint32_t id = (uint32_t)p[0] << 16 | (uint32_t)p[1] << 8 | p[2];
            ids[(size_t)y * d->w + x] = id ? id - 1 : NO_HIT;
        }
    free(xyz); free(rgb); free(px);
    return 0;
}

static int share_vertex(const tri *a, const tri *b)
{
    const vec3 va[3] = { a->v0, a->v1, a->v2 }, vb[3] = { b->v0, b->v1, b->v2 };
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            if (va[i].x == vb[k].x && va[i].y == vb[k].y && va[i].z == vb[k].z) return 1;
    return 0;
}

/* What to expect (RASTER_AGREE_MIN is 99%). Measured with OSMesa 22.3 (llvmpipe)
 * through build/01_median SCENE --verify-raster --width W --height H, watertight
 * test; silhouette / neighbour / other pixels in brackets:
 *
 *   scene (triangles)     160x120: 19200 px            512x384: 196608 px
 *   sphere (80000)        99.88%  (0 / 23 / 0)         99.96%  (2 / 78 / 0)
 *   torus (80000)         99.89%  (0 / 22 / 0)         99.97%  (1 / 50 / 0)
 *   terrain (130000)      99.83%  (0 / 33 / 0)         99.95%  (1 / 94 / 0)
 *   random (100000)       99.77%  (28 / 0 / 17)        99.89%  (122 / 0 / 91)
 *   coplanar              99.94%  (10 / 0 / 2)         99.98%  (20 / 0 / 15)
 *   single, empty         100%                         100%
 *   bunny (75408)         99.90%  (0 / 20 / 0)         99.97%  (0 / 55 / 0)
 *   armadillo             99.90%  (0 / 19 / 0)         99.98%  (0 / 35 / 2)
 *   elephant              99.93%  (0 / 12 / 1)         99.98%  (0 / 36 / 0)
 *   dragon                99.94%  (0 / 11 / 0)         99.99%  (0 / 24 / 2)
 *
 * Closed meshes differ only along shared edges (neighbour), a few pixels in ten
 * thousand. Overlapping coplanar triangles tie in depth, and on an exact tie both
 * keep the lower index (GL_LESS keeps the first drawn), so they agree but for
 * rounding. The random scene's triangles are separate and cut through each
 * other, so its differences are outlines and the lines where two triangles
 * intersect, where float t and 24-bit depth order them differently (other). A projection
 * shifted by a tenth of a pixel gives 86-94% at 160x120, and a field of view 1%
 * off falls below 99% too (test_common_display.c checks that). */
raster_agreement raster_compare(const frame *f, const mesh *m, const uint32_t *ids, image *diff)
{
    raster_agreement a = { 0, 0, 0, 0, 0 };
    if (diff && image_alloc(diff, f->w, f->h) != 0) diff = NULL;
    for (int y = 0; y < f->h; y++)
        for (int x = 0; x < f->w; x++) {
            size_t i = (size_t)y * f->w + x;
            uint32_t rt = f->hits[i].prim, gl = ids[i];
            a.pixels++;
            uint8_t r = 0, g = 0, b = 0;
            if (rt == gl) {
                a.agree++;
                if (rt != NO_HIT) r = g = b = 70;
            } else if (rt == NO_HIT || gl == NO_HIT || rt >= m->count || gl >= m->count) {
                a.silhouette++;
                r = 255;
            } else if (share_vertex(&m->tris[rt], &m->tris[gl])) {
                a.neighbour++;
                r = g = 255;
            } else {
                a.other++;
                r = b = 255;
            }
            if (diff) image_set(diff, x, y, r, g, b);
        }
    return a;
}
