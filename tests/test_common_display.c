/* test_common_display.c - the display: a picture read back exactly, the projection
 * against camera_ray, the box overlay, the rasterised reference against the ray
 * tracer, and the window (under Xvfb when DISPLAY is set, and its refusal without).
 * Trees are built by hand from bvh.h's building blocks: no lesson is involved. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "common/display.h"
#include "common/scene.h"
#include "common/plot.h"
#include "test_common.h"

static display *offscreen(int w, int h)
{
    char err[256];
    display *d = display_open_offscreen(w, h, err, sizeof err);
    ck_assert_msg(d != NULL, "%s", err);
    return d;
}

/* A picture whose every pixel is different, with 0 and 255 in it. */
static void pattern(image *img, int w, int h)
{
    ck_assert_int_eq(image_alloc(img, w, h), 0);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            image_set(img, x, y, (uint8_t)(x * 255 / (w - 1)), (uint8_t)(y * 255 / (h - 1)), (uint8_t)(17 * (x + w * y)));
}

static void assert_same_image(const image *a, const image *b)
{
    ck_assert_int_eq(a->w, b->w);
    ck_assert_int_eq(a->h, b->h);
    for (int i = 0; i < 3 * a->w * a->h; i++)
        ck_assert_msg(a->rgb[i] == b->rgb[i], "pixel (%d, %d) channel %d: %u, expected %u", (i / 3) % a->w,
                      (i / 3) / a->w, i % 3, b->rgb[i], a->rgb[i]);
}

/* 4x4, and 5x3, whose RGB rows are not a multiple of 4 bytes long. */
START_TEST(test_picture_read_back_exactly)
{
    static const int sizes[2][2] = { { 4, 4 }, { 5, 3 } };
    for (int s = 0; s < 2; s++) {
        int w = sizes[s][0], h = sizes[s][1];
        display *d = offscreen(w, h);
        image pic, back;
        pattern(&pic, w, h);
        display_frame f = { &pic, NULL, NULL, 0, 0 };
        ck_assert_int_eq(display_draw(d, &f), 0);
        ck_assert_int_eq(display_read(d, &back), 0);
        assert_same_image(&pic, &back);
        image_free(&pic); image_free(&back);
        display_close(d);
    }
}
END_TEST

static void apply(const double m[16], const double p[4], double out[4])
{
    for (int r = 0; r < 4; r++) out[r] = m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r] * p[3];
}

/* A point on the ray through a pixel's centre lands on that pixel's centre. */
START_TEST(test_projection_matches_camera_ray)
{
    camera c = { v3(1.5f, 0.7f, 3.0f), v3(-0.2f, 0.1f, 0.0f), v3(0.1f, 1.0f, 0.0f), 50.0f };
    const int w = 160, h = 90;
    double proj[16], view[16];
    display_projection(&c, w, h, 0.1, 100.0, proj, view);
    camera_basis cb = camera_basis_make(&c, w, h);
    static const int px[][2] = { { 0, 0 }, { 159, 89 }, { 80, 45 }, { 3, 70 }, { 120, 7 } };
    for (int i = 0; i < 5; i++) {
        ray r = camera_ray(&cb, px[i][0], px[i][1]);
        for (double t = 0.5; t < 50; t *= 3) {
            double p[4] = { r.o.x + t * r.d.x, r.o.y + t * r.d.y, r.o.z + t * r.d.z, 1.0 }, e[4], clip[4];
            apply(view, p, e);
            apply(proj, e, clip);
            ck_assert(clip[3] > 0);
            /* NDC to GL window coordinates; GL's row 0 is the picture's bottom row. */
            double wx = (clip[0] / clip[3] + 1) * 0.5 * w, wy = (clip[1] / clip[3] + 1) * 0.5 * h;
            ck_assert_double_eq_tol(wx, px[i][0] + 0.5, 1e-3);
            ck_assert_double_eq_tol(h - wy, px[i][1] + 0.5, 1e-3);
            double z = clip[2] / clip[3];
            ck_assert(z > -1 && z < 1);
        }
    }
}
END_TEST

/* Eight small triangles at the corners of a cube, split by hand into a tree of
 * depth 2: the root, 2 children, 4 grandchildren with two triangles each. */
static void corner_mesh(mesh *m)
{
    ck_assert_int_eq(mesh_alloc(m, 8), 0);
    for (int i = 0; i < 8; i++) {
        vec3 o = v3((i & 4) ? 1.0f : -1.0f, (i & 2) ? 1.0f : -1.0f, (i & 1) ? 1.0f : -1.0f);
        tri t = { o, v3_add(o, v3(0.2f, 0, 0)), v3_add(o, v3(0, 0.2f, 0)) };
        m->tris[i] = t;
    }
    mesh_update_centroids(m);
}

static void corner_tree(bvh *b, const mesh *m)
{
    char err[256];
    ck_assert_int_eq(bvh_init(b, m, err, sizeof err), 0);
    uint32_t left = bvh_split_node(b, m, 0, 4);         /* x < 0 | x > 0 */
    bvh_split_node(b, m, left, 2);                       /* and by y */
    bvh_split_node(b, m, left + 1, 2);
    bvh_finish(b, m);
    ck_assert_msg(bvh_validate(b, m, err, sizeof err) == 0, "%s", err);
    ck_assert_uint_eq(b->depth, 2);
}

static int pixels_changed(const image *a, const image *b)
{
    int n = 0;
    for (int i = 0; i < a->w * a->h; i++) n += memcmp(a->rgb + 3 * i, b->rgb + 3 * i, 3) != 0;
    return n;
}

START_TEST(test_box_overlay_counts_and_lines_up)
{
    mesh m; bvh b;
    corner_mesh(&m);
    corner_tree(&b, &m);
    const int w = 128, h = 96;
    camera c = camera_frame(mesh_bounds(&m));
    display *d = offscreen(w, h);
    image pic, plain, boxes;
    ck_assert_int_eq(image_alloc(&pic, w, h), 0);            /* a black picture */
    display_frame f = { &pic, NULL, &c, 0, 0 };
    ck_assert_int_eq(display_draw(d, &f), 0);
    ck_assert_int_eq(display_read(d, &plain), 0);
    f.tree = &b;
    static const int levels[][3] = { { 0, 0, 1 }, { 1, 1, 2 }, { 2, 2, 4 }, { 0, 2, 7 }, { 1, 2, 6 }, { 3, 5, 0 } };
    for (int i = 0; i < 6; i++) {
        f.level_lo = levels[i][0]; f.level_hi = levels[i][1];
        ck_assert_int_eq(display_draw(d, &f), levels[i][2]);
    }
    /* The root's box: lines drawn, and through the projected midpoints of its edges. */
    f.level_lo = f.level_hi = 0;
    ck_assert_int_eq(display_draw(d, &f), 1);
    ck_assert_int_eq(display_read(d, &boxes), 0);
    ck_assert_int_gt(pixels_changed(&plain, &boxes), 4 * (w + h) / 4);
    aabb root = node_box(&b.nodes[0]);
    double proj[16], view[16];
    display_projection(&c, w, h, 0.01, 100, proj, view);
    for (int k = 0; k < 4; k++) {
        /* Midpoint of an edge along x: it must be on a lit pixel or next to one. */
        double p[4] = { 0.5 * (root.min.x + root.max.x), (k & 1) ? root.max.y : root.min.y,
                        (k & 2) ? root.max.z : root.min.z, 1 }, e[4], q[4];
        apply(view, p, e);
        apply(proj, e, q);
        int x = (int)((q[0] / q[3] + 1) * 0.5 * w), y = h - 1 - (int)((q[1] / q[3] + 1) * 0.5 * h);
        int lit = 0;
        for (int dy = -1; dy <= 1; dy++)
            for (int dx = -1; dx <= 1; dx++) {
                int xx = x + dx, yy = y + dy;
                if (xx >= 0 && yy >= 0 && xx < w && yy < h) lit |= boxes.rgb[3 * (yy * w + xx)] > 0;
            }
        ck_assert_msg(lit, "edge %d of the root box is not drawn near pixel (%d, %d)", k, x, y);
    }
    /* An empty mesh's tree draws no box. */
    mesh e; bvh eb; char err[256];
    ck_assert_int_eq(mesh_alloc(&e, 0), 0);
    ck_assert_int_eq(bvh_init(&eb, &e, err, sizeof err), 0);
    bvh_finish(&eb, &e);
    f.tree = &eb;
    ck_assert_int_eq(display_draw(d, &f), 0);
    bvh_free(&eb); mesh_free(&e);
    image_free(&pic); image_free(&plain); image_free(&boxes);
    display_close(d);
    bvh_free(&b); mesh_free(&m);
}
END_TEST

/* A tree for the ray tracer from the building blocks alone: split each node at the
 * midpoint of its centroids' longest axis, or in half by count when that fails to
 * separate them, down to leaves of at most 8. */
static void split_down(bvh *b, const mesh *m, uint32_t node)
{
    bvh_node *n = &b->nodes[node];
    uint32_t first = n->left_first, count = n->tri_count;
    if (count <= 8) return;
    aabb cb = aabb_empty();
    for (uint32_t i = 0; i < count; i++) cb = aabb_grow(cb, m->centroids[b->tri_idx[first + i]]);
    int axis = aabb_longest_axis(cb);
    float mid = 0.5f * (v3_axis(cb.min, axis) + v3_axis(cb.max, axis));
    uint32_t i = first, j = first + count;
    while (i < j) {
        if (v3_axis(m->centroids[b->tri_idx[i]], axis) < mid) i++;
        else { uint32_t t = b->tri_idx[i]; b->tri_idx[i] = b->tri_idx[--j]; b->tri_idx[j] = t; }
    }
    uint32_t left_count = i - first;
    if (left_count == 0 || left_count == count) left_count = count / 2;
    uint32_t left = bvh_split_node(b, m, node, left_count);
    split_down(b, m, left);
    split_down(b, m, left + 1);
}

/* Scenes, and the sphere again scaled into the subnormals, near FLT_MAX, and moved
 * (100 times larger) 1e7 from the origin: GL's float pipeline got 82%, 0% and 88%
 * of those right before display_raster_ids did the view transform in double. */
static const struct { const char *spec; float scale, offset; } raster_scenes[] = {
    { "sphere", 1.0f, 0.0f }, { "torus", 1.0f, 0.0f }, { "terrain", 1.0f, 0.0f }, { "random", 1.0f, 0.0f },
    { "sphere", 1e-40f, 0.0f }, { "sphere", 1e38f, 0.0f }, { "sphere", 100.0f, 1e7f },
};

/* The ray tracer's closest hits against OpenGL's rasterised IDs at 160x120: at
 * least RASTER_AGREE_MIN percent agree; and a camera 1% off in its field of view
 * does not. */
START_TEST(test_raster_agrees_with_ray_tracer)
{
    scene s; bvh b; frame f; char err[512];
    const int w = 160, h = 120;
    ck_assert_msg(scene_load(raster_scenes[_i].spec, &s, err, sizeof err) == 0, "%s", err);
    const float sc = raster_scenes[_i].scale, off3 = raster_scenes[_i].offset;
    for (uint32_t i = 0; i < s.mesh.count; i++) {
        vec3 *v = &s.mesh.tris[i].v0;
        for (int k = 0; k < 3; k++) v[k] = v3_add(v3_scale(v[k], sc), v3(off3, off3, off3));
    }
    mesh_update_centroids(&s.mesh);
    ck_assert_int_eq(bvh_init(&b, &s.mesh, err, sizeof err), 0);
    split_down(&b, &s.mesh, 0);
    bvh_finish(&b, &s.mesh);
    ck_assert_msg(bvh_validate(&b, &s.mesh, err, sizeof err) == 0, "%s", err);
    camera c = s.has_camera ? s.cam : camera_frame(mesh_bounds(&s.mesh));
    ck_assert_int_eq(frame_alloc(&f, w, h), 0);
    render_frame(&b, &s.mesh, &c, TRI_WATERTIGHT, &f);
    display *d = offscreen(w, h);
    uint32_t *ids = malloc((size_t)w * h * sizeof *ids);
    ck_assert_ptr_nonnull(ids);
    ck_assert_msg(display_raster_ids(d, &s.mesh, &c, ids, err, sizeof err) == 0, "%s", err);
    raster_agreement a = raster_compare(&f, &s.mesh, ids, NULL);
    ck_assert_uint_eq(a.pixels, (uint64_t)w * h);
    ck_assert_uint_eq(a.agree + a.silhouette + a.neighbour + a.other, a.pixels);
    ck_assert_msg(raster_agree_percent(a) >= RASTER_AGREE_MIN, "%s x %g + %g: %.2f%% agree (%llu silhouette, %llu"
                  " neighbour, %llu other)", raster_scenes[_i].spec, (double)sc, (double)off3, raster_agree_percent(a), (unsigned long long)a.silhouette,
                  (unsigned long long)a.neighbour, (unsigned long long)a.other);
    camera off = c;
    off.fov_deg *= 1.01f;
    ck_assert_int_eq(display_raster_ids(d, &s.mesh, &off, ids, err, sizeof err), 0);
    a = raster_compare(&f, &s.mesh, ids, NULL);
    ck_assert_msg(raster_agree_percent(a) < RASTER_AGREE_MIN, "%s x %g + %g: a wrong camera still agrees on %.2f%%",
                  raster_scenes[_i].spec, (double)sc, (double)off3, raster_agree_percent(a));
    free(ids);
    display_close(d);
    frame_free(&f); bvh_free(&b); scene_free(&s);
}
END_TEST

/* The cube [-h, h]^3 as 12 triangles, two per face. */
static void make_cube(mesh *m, float h)
{
    static const int quad[6][4] = { { 0, 1, 3, 2 }, { 4, 6, 7, 5 }, { 0, 4, 5, 1 },
                                    { 2, 3, 7, 6 }, { 0, 2, 6, 4 }, { 1, 5, 7, 3 } };
    vec3 v[8];
    for (int k = 0; k < 8; k++) v[k] = v3(k & 4 ? h : -h, k & 2 ? h : -h, k & 1 ? h : -h);
    ck_assert_int_eq(mesh_alloc(m, 12), 0);
    for (int f = 0; f < 6; f++) {
        m->tris[2 * f] = (tri){ v[quad[f][0]], v[quad[f][1]], v[quad[f][2]] };
        m->tris[2 * f + 1] = (tri){ v[quad[f][0]], v[quad[f][2]], v[quad[f][3]] };
    }
    mesh_update_centroids(m);
}

/* The raster check from inside a box: the far walls lie near the far plane, where
 * 24-bit depths rounded to the cleared 1.0 and lost GL_LESS (44% agreed). */
START_TEST(test_raster_from_inside_a_box)
{
    mesh m;
    make_cube(&m, 1.0f);
    const int w = 160, h = 120;
    camera c = { v3(0.25f, 0.5f, 0.0f), v3(0.25f, 0.5f, -1.0f), v3(0, 1, 0), 90.0f };
    frame f;
    ck_assert_int_eq(frame_alloc(&f, w, h), 0);
    render_frame_brute(&m, &c, TRI_WATERTIGHT, &f);
    display *d = offscreen(w, h);
    uint32_t *ids = malloc((size_t)w * h * sizeof *ids);
    char err[256];
    ck_assert_ptr_nonnull(ids);
    ck_assert_msg(display_raster_ids(d, &m, &c, ids, err, sizeof err) == 0, "%s", err);
    raster_agreement a = raster_compare(&f, &m, ids, NULL);
    ck_assert_msg(raster_agree_percent(a) >= RASTER_AGREE_MIN, "%.2f%% agree", raster_agree_percent(a));
    free(ids);
    display_close(d);
    frame_free(&f);
    mesh_free(&m);
}
END_TEST

/* Heat maps of every size: the legend (bottom 8 rows from a height of 64) runs
 * black to white left to right; a picture one column wide has none (its x / (w - 1)
 * was 0 / 0, a NaN turned into a byte: undefined, flagged by UBSan). */
START_TEST(test_heat_frame_sizes)
{
    static const int sizes[][2] = { { 1, 64 }, { 1, 1 }, { 2, 64 }, { 64, 1 }, { 7, 70 } };
    for (size_t q = 0; q < sizeof sizes / sizeof *sizes; q++) {
        int w = sizes[q][0], h = sizes[q][1];
        frame f;
        image img;
        ck_assert_int_eq(frame_alloc(&f, w, h), 0);
        for (int i = 0; i < w * h; i++) f.nodes[i] = 10;
        ck_assert_int_eq(image_alloc(&img, w, h), 0);
        heat_frame(&f, 10, &img);
        const uint8_t *last = img.rgb + 3 * ((size_t)(h - 1) * w + (w - 1));
        if (h >= 64 && w >= 2) {
            ck_assert(img.rgb[3 * (size_t)(h - 1) * w] == 0);              /* legend: black at the left */
            ck_assert(last[0] == 255 && last[1] == 255 && last[2] == 255);  /* white at the right */
        } else {
            ck_assert(last[0] == 255 && last[1] == 255 && last[2] == 255);  /* 10 of 10: white */
        }
        image_free(&img);
        frame_free(&f);
    }
}
END_TEST

/* Triangle IDs past 8 bits: colours carry all 24. */
START_TEST(test_raster_ids_use_all_channels)
{
    mesh m;
    const uint32_t n = 70000;                    /* a row of thin triangles across the view */
    ck_assert_int_eq(mesh_alloc(&m, n), 0);
    for (uint32_t i = 0; i < n; i++) {
        /* Only the last one is large and in front: its ID is 69999 = 0x01116F. */
        float z = i == n - 1 ? 0.5f : 0.0f, s = i == n - 1 ? 1.0f : 1e-4f;
        tri t = { v3(-s, -s, z), v3(s, -s, z), v3(0, s, z) };
        m.tris[i] = t;
    }
    mesh_update_centroids(&m);
    camera c = { v3(0, 0, 5), v3(0, 0, 0), v3(0, 1, 0), 30.0f };
    display *d = offscreen(32, 32);
    uint32_t ids[32 * 32];
    char err[256];
    ck_assert_int_eq(display_raster_ids(d, &m, &c, ids, err, sizeof err), 0);
    ck_assert_uint_eq(ids[16 * 32 + 16], n - 1);
    ck_assert_uint_eq(ids[0], NO_HIT);
    display_close(d);
    mesh_free(&m);
}
END_TEST

static int have_display(void)
{
    const char *dpy = getenv("DISPLAY");
    return dpy && *dpy;
}

/* Under a display (CI runs the suites under xvfb-run): a window opens, shows the
 * same picture as the offscreen context, and the viewer draws a frame and closes. */
START_TEST(test_window_draws_and_closes)
{
    if (!have_display()) {
        fprintf(stderr, "note: DISPLAY is not set; the window test is skipped (run the suite under xvfb-run)\n");
        return;
    }
    char err[256];
    display *d = display_open_window(16, 12, "test_common_display", err, sizeof err);
    ck_assert_msg(d != NULL, "%s", err);
    int w, h;
    display_size(d, &w, &h);
    image pic, back;
    pattern(&pic, w, h);
    display_frame f = { &pic, NULL, NULL, 0, 0 };
    display_draw(d, &f);
    ck_assert_int_eq(display_read(d, &back), 0);
    assert_same_image(&pic, &back);
    image_free(&pic); image_free(&back);
    display_close(d);

    mesh m; bvh b;
    corner_mesh(&m);
    corner_tree(&b, &m);
    const bvh *trees[1] = { &b };
    const char *names[1] = { "by hand" };
    double build_ms[1] = { 0.0 };
    display_viewer v;
    memset(&v, 0, sizeof v);
    v.id = "test"; v.scene = "corners"; v.mesh = &m; v.cam = camera_frame(mesh_bounds(&m));
    v.width = 64; v.height = 48; v.test = TRI_WATERTIGHT;
    v.ntrees = 1; v.trees = trees; v.names = names; v.build_ms = build_ms;
    v.heat_scale[VIEW_HEAT_NODES] = v.heat_scale[VIEW_HEAT_TRIS] = 8;
    v.boxes_on = 1; v.level_lo = 0; v.level_hi = 2; v.max_frames = 1; v.out_dir = "/nonexistent";
    ck_assert_msg(display_viewer_run(&v, err, sizeof err) == 0, "%s", err);
    bvh_free(&b); mesh_free(&m);
}
END_TEST

/* Without a display, a window is refused with the message and status 2. */
START_TEST(test_window_refused_without_display)
{
    char err[256] = "";
    unsetenv("DISPLAY");
    unsetenv("WAYLAND_DISPLAY");
    ck_assert_int_eq(display_window_available(err, sizeof err), 0);
    ck_assert_msg(strncmp(err, "no display: ", 12) == 0, "%s", err);
    ck_assert_ptr_nonnull(strstr(err, "run without --window"));
    ck_assert_ptr_null(display_open_window(64, 48, "x", err, sizeof err));
    ck_assert_msg(strncmp(err, "no display: ", 12) == 0, "%s", err);
    mesh m;
    corner_mesh(&m);
    bvh b;
    corner_tree(&b, &m);
    const bvh *trees[1] = { &b };
    const char *names[1] = { "by hand" };
    double build_ms[1] = { 0.0 };
    display_viewer v;
    memset(&v, 0, sizeof v);
    v.id = "test"; v.scene = "corners"; v.mesh = &m; v.cam = camera_frame(mesh_bounds(&m));
    v.width = 64; v.height = 48; v.ntrees = 1; v.trees = trees; v.names = names; v.build_ms = build_ms;
    v.max_frames = 1; v.out_dir = "/nonexistent";
    ck_assert_int_eq(display_viewer_run(&v, err, sizeof err), 2);
    ck_assert_msg(strncmp(err, "no display: ", 12) == 0, "%s", err);
    bvh_free(&b); mesh_free(&m);
}
END_TEST

START_TEST(test_views)
{
    /* A 2x1 frame: one hit, one miss; counters 3 and 5. */
    frame f; mesh m;
    corner_mesh(&m);
    ck_assert_int_eq(frame_alloc(&f, 2, 1), 0);
    f.hits[0] = hit_none(1.0f); f.hits[0].prim = 0;
    f.hits[1] = hit_none(INFINITY);
    f.nodes[0] = 3; f.nodes[1] = 1; f.tris[0] = 5; f.tris[1] = 0;
    ck_assert_uint_eq(view_max(&f, VIEW_SHADED), 0);
    ck_assert_uint_eq(view_max(&f, VIEW_HEAT_NODES), 3);
    ck_assert_uint_eq(view_max(&f, VIEW_HEAT_TRIS), 5);
    image a, b;
    ck_assert_int_eq(image_alloc(&a, 2, 1), 0);
    ck_assert_int_eq(image_alloc(&b, 2, 1), 0);
    camera c = camera_frame(mesh_bounds(&m));
    view_picture(&f, &m, &c, VIEW_HEAT_TRIS, 5, &a);
    ck_assert(a.rgb[0] == 255 && a.rgb[1] == 255 && a.rgb[2] == 255);   /* 5 of 5: white */
    ck_assert(a.rgb[3] == 0 && a.rgb[4] == 0 && a.rgb[5] == 0);         /* 0: black */
    view_picture(&f, &m, &c, VIEW_HEAT_NODES, 3, &b);
    ck_assert(b.rgb[0] == 255 && b.rgb[1] == 255 && b.rgb[2] == 255);
    ck_assert(b.rgb[3] > 0 && b.rgb[4] == 0);                           /* 1 of 3: dark red */
    ck_assert_str_eq(display_view_name(VIEW_SHADED), "shaded");
    image_free(&a); image_free(&b);
    frame_free(&f); mesh_free(&m);
}
END_TEST

/* Plots: the data file holds every point, and an axis whose points all have one
 * value gets a range of its own (gnuplot would print a warning and pick one). */
static char *read_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    ck_assert_msg(f != NULL, "cannot open %s", path);
    static char buf[8192];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

/* camera_frame on scenes from 1e-36 to near FLT_MAX: the eye is a finite float and
 * the scene is in view (the picture of either end used to be empty: the size
 * underflowed or overflowed in float), and primary rays hit a mesh there like brute
 * force does. */
START_TEST(test_camera_frames_tiny_and_huge)
{
    const float scales[] = { 1.0f, 1e-36f, 1e30f, 1.5e38f, 1.5e38f };
    int unit_hits = 0;
    for (int i = 0; i < 5; i++) {
        float s = scales[i];
        /* The last one off the origin: its centre, 1.2e38, is already past FLT_MAX / 4. */
        vec3 shift = i == 4 ? v3(0.8f * s, 0.8f * s, 0.8f * s) : v3(0, 0, 0);
        aabb box = { v3(-s, -0.5f * s, -s), v3(s, 0.5f * s, s) };
        if (i == 4) box = (aabb){ v3(0.3f * s, 0.3f * s, 0.3f * s), v3(1.3f * s, 1.3f * s, 1.3f * s) };
        camera c = camera_frame(box);
        ck_assert_msg(isfinite(c.eye.x) && isfinite(c.eye.y) && isfinite(c.eye.z), "scale %g", s);
        ck_assert_msg(c.fov_deg > 0.0f && c.fov_deg <= 150.0f, "scale %g: fov %g", s, c.fov_deg);
        ck_assert_msg(c.fov_deg == 45.0f || s > 1e37f, "scale %g: fov %g", s, c.fov_deg);
        camera_basis cb = camera_basis_make(&c, 64, 48);
        ray r = camera_ray(&cb, 32, 24);
        const float lo[3] = { box.min.x, box.min.y, box.min.z }, hi[3] = { box.max.x, box.max.y, box.max.z };
        ck_assert_msg(ray_box_entry(&r, lo, hi, INFINITY) < INFINITY, "scale %g: the centre ray misses", s);
        /* A mesh at that scale: some primary rays hit, all as brute force says. */
        mesh m;
        ck_assert_int_eq(gen_random(&m, 200, 4), 0);
        for (uint32_t k = 0; k < m.count; k++) {
            m.tris[k].v0 = v3_add(v3_scale(m.tris[k].v0, 0.5f * s), shift);
            m.tris[k].v1 = v3_add(v3_scale(m.tris[k].v1, 0.5f * s), shift);
            m.tris[k].v2 = v3_add(v3_scale(m.tris[k].v2, 0.5f * s), shift);
        }
        mesh_update_centroids(&m);
        c = camera_frame(mesh_bounds(&m));
        frame f;
        ck_assert_int_eq(frame_alloc(&f, 32, 24), 0);
        render_frame_brute(&m, &c, TRI_WATERTIGHT, &f);
        int hits = 0;
        for (int p = 0; p < 32 * 24; p++) hits += f.hits[p].prim != NO_HIT;
        if (i == 0) unit_hits = hits;
        /* About the view at scale 1 (rounding may move an edge pixel). At 1.5e38 the
         * eye is moved in and the view widened (and off the origin it looks from
         * another side): some hits (17 and 18 of 768; the old camera had none). */
        int enough = s > 1e37f ? 1 : unit_hits * 3 / 4;
        ck_assert_msg(hits > 0 && hits >= enough, "scale %g: %d pixels hit, %d at scale 1", s, hits, unit_hits);
        frame_free(&f);
        mesh_free(&m);
    }
}
END_TEST

/* A cube of +-h from 2e38 to FLT_MAX is seen from inside: every primary ray must
 * hit a wall. The far walls lie more than FLT_MAX away along a unit direction, and
 * before camera_basis's ray length the +-3.4e38 cube came out empty (0 of 768
 * pixels; 90% at +-3e38). The rays must also stay the ones of len = 1 but for t. */
START_TEST(test_camera_reaches_the_far_walls_near_flt_max)
{
    const float hs[] = { 1.0f, 1e30f, 2e38f, 3e38f, FLT_MAX };
    for (int i = 0; i < 5; i++) {
        float h = hs[i];
        mesh m;
        make_cube(&m, h);
        camera c = camera_frame(mesh_bounds(&m));
        camera_basis cb = camera_basis_make(&c, 32, 24);
        ck_assert(cb.len == (h > 1e37f ? 4.0f : 1.0f));
        frame f;
        ck_assert_int_eq(frame_alloc(&f, 32, 24), 0);
        render_frame_brute(&m, &c, TRI_WATERTIGHT, &f);
        int hits = 0;
        for (int p = 0; p < 32 * 24; p++) hits += f.hits[p].prim != NO_HIT;
        /* From 2e38 up the eye is inside (camera_frame keeps it within FLT_MAX / 4);
         * smaller cubes are seen from outside, and only partly fill the view. */
        int want = h > 1e37f ? 32 * 24 : 1;
        ck_assert_msg(hits >= want, "cube of +-%g: %d of %d pixels hit", (double)h, hits, 32 * 24);
        frame_free(&f);
        mesh_free(&m);
    }
}
END_TEST

/* The y range a flat log axis gets around v: a factor of 10 wide, v inside it, and
 * one power of ten inside it for gnuplot to label. */
static void check_log_range(const char *gp, double v)
{
    const char *r = strstr(gp, "set yrange [");
    ck_assert_ptr_nonnull(r);
    double a = 0, b = 0;
    ck_assert_int_eq(sscanf(r, "set yrange [%lf:%lf]", &a, &b), 2);
    ck_assert_msg(a < v && v < b && fabs(b / a - 10.0) < 1e-6, "[%g:%g] around %g", a, b, v);
    ck_assert_msg(floor(log10(b)) - floor(log10(a)) == 1.0, "[%g:%g]: no power of ten inside", a, b);
}

START_TEST(test_plot_files_and_flat_ranges)
{
    char base[1100];
    /* The suite's private temporary folder: where write_temp_text puts a file. */
    snprintf(base, sizeof base, "%s", write_temp_text("plot.keep", ""));
    *strrchr(base, '/') = '\0';
    strcat(base, "/flat");
    plot p;
    plot_init(&p, "t", "x", "y");
    plot_series *a = plot_add_series(&p, "a"), *b = plot_add_series(&p, "b");
    plot_add_point(a, 1.0, 2.0, "K1");
    plot_add_point(a, 3.0, 2.0, "K2");
    plot_add_point(b, 5.0, 2.0, NULL);
    int rc = plot_write(&p, base);
    ck_assert_msg(rc == 0 || rc == 1, "plot_write returned %d", rc);    /* 1: no gnuplot */
    char path[1200];
    snprintf(path, sizeof path, "%s.dat", base);
    const char *dat = read_text(path);
    ck_assert_ptr_nonnull(strstr(dat, "# a\n1 2 \"K1\"\n3 2 \"K2\"\n\n\n# b\n5 2 \"\"\n"));
    snprintf(path, sizeof path, "%s.gp", base);
    const char *gp = read_text(path);
    ck_assert_ptr_nonnull(strstr(gp, "set yrange [1.9:2.1]\n"));
    ck_assert_ptr_null(strstr(gp, "set xrange"));
    /* Spread on both axes: no range set. */
    plot_add_point(b, 7.0, 3.0, NULL);
    p.logx = 1;
    strcat(base, "2");
    plot_write(&p, base);
    snprintf(path, sizeof path, "%s.gp", base);
    gp = read_text(path);
    ck_assert_ptr_null(strstr(gp, "range"));
    plot q;
    plot_init(&q, "t", "x", "y");
    q.logy = 1;
    plot_add_point(plot_add_series(&q, "c"), 0.0, 10.0, "");
    strcat(base, "3");
    plot_write(&q, base);
    snprintf(path, sizeof path, "%s.gp", base);
    gp = read_text(path);
    ck_assert_ptr_nonnull(strstr(gp, "set xrange [-1:1]\n"));
    check_log_range(gp, 10.0);            /* a flat log axis: sqrt(10) either side */
    plot l;
    plot_init(&l, "t", "x", "y");
    l.logy = 1;
    plot_series *e = plot_add_series(&l, "e");
    plot_add_point(e, 1.0, 0.308, "");
    plot_add_point(e, 2.0, 0.308, "");
    strcat(base, "l");
    plot_write(&l, base);
    snprintf(path, sizeof path, "%s.gp", base);
    gp = read_text(path);
    check_log_range(gp, 0.308);
    /* An inf (an SAH ratio over a best of 0) is dropped from the picture by gnuplot,
     * so the finite points alone decide whether the range is flat. */
    plot r;
    plot_init(&r, "t", "x", "y");
    plot_series *d = plot_add_series(&r, "d");
    plot_add_point(d, 1.0, 1.0, "best");
    plot_add_point(d, 2.0, INFINITY, "worse");
    strcat(base, "4");
    plot_write(&r, base);
    snprintf(path, sizeof path, "%s.gp", base);
    gp = read_text(path);
    ck_assert_ptr_nonnull(strstr(gp, "set yrange [0.95:1.05]\n"));
}
END_TEST

TCase *tcase_display(void)
{
    TCase *tc = tcase_create("display");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_picture_read_back_exactly);
    tcase_add_test(tc, test_plot_files_and_flat_ranges);
    tcase_add_test(tc, test_camera_frames_tiny_and_huge);
    tcase_add_test(tc, test_camera_reaches_the_far_walls_near_flt_max);
    tcase_add_test(tc, test_projection_matches_camera_ray);
    tcase_add_test(tc, test_views);
    tcase_add_test(tc, test_box_overlay_counts_and_lines_up);
    tcase_add_loop_test(tc, test_raster_agrees_with_ray_tracer, 0,
                        (int)(sizeof raster_scenes / sizeof raster_scenes[0]));
    tcase_add_test(tc, test_raster_ids_use_all_channels);
    tcase_add_test(tc, test_raster_from_inside_a_box);
    tcase_add_test(tc, test_heat_frame_sizes);
    tcase_add_test(tc, test_window_draws_and_closes);
    tcase_add_test(tc, test_window_refused_without_display);
    return tc;
}
