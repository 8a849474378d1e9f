/* test_common_loaders.c - the OBJ, OFF and .tri loaders, on good and bad input.
 *
 * Every error case checks the whole contract: -1, an empty mesh (even when *m held
 * garbage before the call), and a message that starts with "FILE:LINE: " (or
 * "FILE: " when no line applies) and says what was wrong. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "test_util.h"
#include "common/mesh.h"

#define ERRLEN 512

static char last_path[600];

/* Write data to a temporary file, fill *m with garbage (the loader must not rely on
 * it) and load the file by its extension. */
static int load_data(const char *name, const char *data, size_t len, mesh *m, char *err)
{
    snprintf(last_path, sizeof last_path, "%s", write_temp_file(name, data, len));
    memset(m, 0xA5, sizeof *m);
    err[0] = '\0';
    return mesh_load(last_path, m, err, ERRLEN);
}

static int vec_eq(vec3 a, float x, float y, float z) { return a.x == x && a.y == y && a.z == z; }

static void check_centroids(const mesh *m)
{
    for (uint32_t i = 0; i < m->count; i++) {
        const tri *t = &m->tris[i];
        /* mesh_update_centroids sums in double (no overflow near FLT_MAX). */
        float cx = (float)(((double)t->v0.x + t->v1.x + t->v2.x) / 3.0);
        float cy = (float)(((double)t->v0.y + t->v1.y + t->v2.y) / 3.0);
        float cz = (float)(((double)t->v0.z + t->v1.z + t->v2.z) / 3.0);
        ck_assert_msg(vec_eq(m->centroids[i], cx, cy, cz), "centroid %u is wrong", i);
    }
}

/* Load text that must succeed with count triangles; the caller frees the mesh. */
static mesh load_ok(const char *name, const char *text, uint32_t count)
{
    mesh m;
    char err[ERRLEN];
    int rc = load_data(name, text, strlen(text), &m, err);
    ck_assert_msg(rc == 0, "%s should load, got: %s", name, err);
    ck_assert_uint_eq(m.count, count);
    if (count == 0) {
        ck_assert_ptr_null(m.tris);
        ck_assert_ptr_null(m.centroids);
    } else {
        ck_assert_ptr_nonnull(m.tris);
        ck_assert_ptr_nonnull(m.centroids);
    }
    check_centroids(&m);
    return m;
}

/* Load data that must fail. where is the text after the path (":3:" for line 3, ":"
 * for no line) and why a part of the reason. */
static void fail_data(const char *name, const char *data, size_t len, const char *where, const char *why)
{
    mesh m;
    char err[ERRLEN], expect[700];
    int rc = load_data(name, data, len, &m, err);
    ck_assert_msg(rc == -1, "%s should be refused", name);
    ck_assert_uint_eq(m.count, 0);
    ck_assert_ptr_null(m.tris);
    ck_assert_ptr_null(m.centroids);
    snprintf(expect, sizeof expect, "%s%s ", last_path, where);
    ck_assert_msg(strncmp(err, expect, strlen(expect)) == 0, "%s: message '%s' should start with '%s'",
                  name, err, expect);
    ck_assert_msg(strstr(err, why) != NULL, "%s: message '%s' should mention '%s'", name, err, why);
}

static void fail_text(const char *name, const char *text, const char *where, const char *why)
{
    fail_data(name, text, strlen(text), where, why);
}

#define TRI_VERTS "v 0 0 0\nv 1 0 0\nv 0 1 0\n"

/* ---- OBJ ---- */

START_TEST(obj_triangle)
{
    mesh m = load_ok("t.obj", TRI_VERTS "f 1 2 3\n", 1);
    ck_assert(vec_eq(m.tris[0].v0, 0, 0, 0) && vec_eq(m.tris[0].v1, 1, 0, 0) && vec_eq(m.tris[0].v2, 0, 1, 0));
    ck_assert(vec_eq(m.centroids[0], 1.0f / 3.0f, 1.0f / 3.0f, 0));
    mesh_free(&m);
}
END_TEST

START_TEST(obj_face_forms)
{
    mesh m = load_ok("forms.obj", TRI_VERTS "vt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
                     "f 1/1 2/2 3/3\nf 1//1 2//1 3//1\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 2//1 3\n", 4);
    for (int i = 0; i < 4; i++)
        ck_assert(vec_eq(m.tris[i].v0, 0, 0, 0) && vec_eq(m.tris[i].v1, 1, 0, 0) &&
                  vec_eq(m.tris[i].v2, 0, 1, 0));
    mesh_free(&m);
}
END_TEST

START_TEST(obj_negative_indices)
{
    mesh m = load_ok("neg.obj", "v 9 9 9\n" TRI_VERTS "f -3 -2 -1\nv 5 5 5\nf -1/-1/-1 -3//-2 -4\n", 2);
    ck_assert(vec_eq(m.tris[0].v0, 0, 0, 0) && vec_eq(m.tris[0].v1, 1, 0, 0) && vec_eq(m.tris[0].v2, 0, 1, 0));
    ck_assert(vec_eq(m.tris[1].v0, 5, 5, 5) && vec_eq(m.tris[1].v1, 1, 0, 0) && vec_eq(m.tris[1].v2, 0, 0, 0));
    mesh_free(&m);
}
END_TEST

START_TEST(obj_quad_and_pentagon_fans)
{
    mesh m = load_ok("fan.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 2 0\nf 1 2 3 4\nf 1 2 3 4 5\n", 5);
    /* Fans (v0, vi, vi+1): the quad gives (1,2,3) (1,3,4); the pentagon adds (1,4,5). */
    const float want[5][3][3] = {
        { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 } }, { { 0, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 } },
        { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 } }, { { 0, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 } },
        { { 0, 0, 0 }, { 0, 1, 0 }, { -1, 2, 0 } },
    };
    for (int i = 0; i < 5; i++) {
        const vec3 *v[3] = { &m.tris[i].v0, &m.tris[i].v1, &m.tris[i].v2 };
        for (int k = 0; k < 3; k++)
            ck_assert_msg(vec_eq(*v[k], want[i][k][0], want[i][k][1], want[i][k][2]), "tri %d vertex %d", i, k);
    }
    mesh_free(&m);
}
END_TEST

START_TEST(obj_comments_and_ignored_records)
{
    mesh m = load_ok("rec.obj",
                     "# a comment\nmtllib x.mtl\no thing\ng group\ns 1\nusemtl red\n"
                     "v 0 0 0 1.0   # w component\nv 1 0 0 0.5 0.5 0.5   # vertex colour\nv 0 1 0\n"
                     "vt 0.5 0.5\nvn 0 0 1\nvp 0.1 0.2\nl 1 2\np 1\ncstype bezier\n"
                     "   # indented comment\n\n   \nf 1 2 3 # trailing comment\n", 1);
    ck_assert(vec_eq(m.tris[0].v1, 1, 0, 0));
    mesh_free(&m);
}
END_TEST

START_TEST(obj_crlf_tabs_no_final_newline)
{
    mesh m = load_ok("crlf.obj", "v\t0 0 0\r\nv 1\t0 0\r\n\r\nv 0 1 0 \r\nf\t1 2\t3\r\nf 3 2 1", 2);
    ck_assert(vec_eq(m.tris[1].v0, 0, 1, 0) && vec_eq(m.tris[1].v2, 0, 0, 0));
    mesh_free(&m);
}
END_TEST

START_TEST(obj_empty_is_valid)
{
    mesh m = load_ok("empty.obj", "", 0);
    m = load_ok("comments.obj", "# nothing here\n\n", 0);
    m = load_ok("nofaces.obj", TRI_VERTS, 0);
    mesh_free(&m);
}
END_TEST

START_TEST(obj_forward_references)
{
    /* Faces before the vertices they use: resolved once the file has been read. */
    mesh m = load_ok("fwd.obj", "f 1 2 3\n" TRI_VERTS "f 3 2 1\n", 2);
    ck_assert(vec_eq(m.tris[0].v1, 1, 0, 0) && vec_eq(m.tris[1].v0, 0, 1, 0));
    mesh_free(&m);
}
END_TEST

START_TEST(obj_long_lines)
{
    /* A 100000-gon on one line and a 1 MB comment: no line buffer may truncate. */
    const int n = 100000;
    size_t cap = (size_t)n * 40 + 2000000;
    char *text = malloc(cap), *p = text;
    ck_assert_ptr_nonnull(text);
    p += sprintf(p, "#");
    memset(p, 'x', 1000000); p += 1000000;
    p += sprintf(p, "\n");
    for (int i = 0; i < n; i++) p += sprintf(p, "v %d %d 0\n", i, i % 7);
    p += sprintf(p, "f");
    for (int i = 1; i <= n; i++) p += sprintf(p, " %d", i);
    p += sprintf(p, "\n");
    mesh m = load_ok("long.obj", text, (uint32_t)n - 2);
    ck_assert(vec_eq(m.tris[n - 3].v0, 0, 0, 0) && vec_eq(m.tris[n - 3].v2, (float)(n - 1), (float)((n - 1) % 7), 0));
    mesh_free(&m);
    free(text);
}
END_TEST

START_TEST(obj_underflow_accepted)
{
    mesh m = load_ok("tiny.obj", "v 1e-50 0 0\nv 1 0 0\nv 0 1e-40 0\nf 1 2 3\n", 1);
    ck_assert(m.tris[0].v0.x == 0.0f && m.tris[0].v2.y >= 0.0f);
    mesh_free(&m);
}
END_TEST

START_TEST(obj_bad_coordinates)
{
    fail_text("nan.obj", "v 0 0 0\nv nan 0 0\n", ":2:", "not a finite");
    fail_text("inf.obj", "v 0 0 0\nv 0 0 0\nv 0 -inf 0\n", ":3:", "not a finite");
    fail_text("infinity.obj", "v 0 0 infinity\n", ":1:", "not a finite");
    fail_text("big.obj", "# x\nv 0 0 1e99\n", ":2:", "not a finite");
    fail_text("bigneg.obj", "v -1e39 0 0\n", ":1:", "not a finite");
    fail_text("abc.obj", "v 1 2 3\nv 1 2 abc\n", ":2:", "bad coordinate 'abc'");
    fail_text("missing.obj", "v 1 2 3\n\nv 1 2\n", ":3:", "missing coordinate");
    fail_text("trailing.obj", "v 1.0abc 2 3\n", ":1:", "bad coordinate '1.0abc'");
    fail_text("comma.obj", "v 1,5 2 3\n", ":1:", "bad coordinate");
}
END_TEST

START_TEST(obj_bad_indices)
{
    fail_text("zero.obj", TRI_VERTS "f 0 1 2\n", ":4:", "index 0 (OBJ indices start at 1)");
    fail_text("range.obj", TRI_VERTS "f 1 2 3\nf 1 2 4\n", ":5:", "out of range");
    /* Two bad faces: the message names the first one, not the worst one. */
    fail_text("range2.obj", TRI_VERTS "f 1 2 5\nf 1 2 9\nv 0 0 1\n", ":4:", "index 5");
    fail_text("range3.obj", TRI_VERTS "f 1 2 9\nf 1 2 5\nv 0 0 1\n", ":4:", "index 9");
    fail_text("negrange.obj", TRI_VERTS "f -1 -2 -4\n", ":4:", "out of range");
    fail_text("negfirst.obj", "f -1 -2 -3\n" TRI_VERTS, ":1:", "out of range");
    fail_text("huge.obj", TRI_VERTS "f 1 2 99999999999999999999\n", ":4:", "out of range");
    fail_text("huge2.obj", TRI_VERTS "f 1 2 99999999999\n", ":4:", "out of range");
    fail_text("x.obj", TRI_VERTS "f 1 2 x\n", ":4:", "bad vertex index 'x'");
    fail_text("3x.obj", TRI_VERTS "f 1 2 3x\n", ":4:", "bad vertex index '3x'");
    fail_text("slash.obj", TRI_VERTS "f 1 2 3/a\n", ":4:", "bad vertex reference '3/a'");
    fail_text("float.obj", TRI_VERTS "f 1 2 3.0\n", ":4:", "bad vertex index");
}
END_TEST

START_TEST(obj_short_faces)
{
    fail_text("two.obj", TRI_VERTS "f 1 2\n", ":4:", "2 vertices");
    fail_text("one.obj", TRI_VERTS "\n\nf 1//1\n", ":6:", "1 vertices");
    fail_text("none.obj", TRI_VERTS "f\n", ":4:", "0 vertices");
    fail_text("commented.obj", TRI_VERTS "f 1 2 # 3\n", ":4:", "2 vertices");
}
END_TEST

/* Lone CRs end lines too (classic Mac OS): otherwise such a file is one line, and
 * everything after its first statement is lost without a word. */
START_TEST(cr_only_line_ends)
{
    mesh m = load_ok("cr.obj", "v 0 0 0\rv 1 0 0\rv 0 1 0\rv 0 0 1\rf 1 2 3\rf 1 2 4\r", 2);
    ck_assert(vec_eq(m.tris[1].v2, 0, 0, 1));
    mesh_free(&m);
    m = load_ok("cr.off", "OFF\r3 1 0\r0 0 0\r1 0 0\r0 1 0\r3 0 1 2", 1);
    mesh_free(&m);
    m = load_ok("cr.tri", "0 0 0 1 0 0 0 1 0\r0 0 1 1 0 1 0 1 1\r", 2);
    mesh_free(&m);
    fail_text("crbad.obj", "v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 7\r", ":4:", "out of range");
    fail_text("mixed.obj", "v 0 0 0\r\nv 1 0 0\rv 0 1 0\nf 1 2 x\n", ":4:", "bad vertex index 'x'");
}
END_TEST

/* A run of CRs is one line end, with an LF after it ("\r\r\n", CRLF through a
 * transfer that added a CR) or without: error lines count it once. */
START_TEST(cr_runs_are_one_line_end)
{
    fail_text("crcrlf.obj", "v 0 0 0\r\r\nv 1 0 0\r\r\nv 0 1 0\r\r\nf 1 2 7\r\r\n", ":4:", "out of range");
    fail_text("crcr.obj", "v 0 0 0\r\rv 1 0 0\r\r\rv 0 1 0\r\rf 1 2 7\r\r", ":4:", "out of range");
    fail_text("crcr.off", "OFF\r\r\n3 1 0\r\r0 0 0\r\r\n1 0 0\r\n0 1 0\r\r\r\n3 0 1 x\r\r\n", ":6:", "bad vertex index 'x'");
    mesh m = load_ok("crcr.tri", "0 0 0 1 0 0 0 1 0\r\r\n0 0 1 1 0 1 0 1 1\r\r", 2);
    mesh_free(&m);
}
END_TEST

START_TEST(obj_crlf_error_lines)
{
    fail_text("crlfbad.obj", "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 7\r\n", ":4:", "out of range");
    fail_text("lastbad.obj", TRI_VERTS "f 1 2 3\nv 1 2", ":5:", "missing coordinate");
}
END_TEST

/* A backslash at the end of an OBJ line continues it on the next: the lines join
 * (CRLF too, a comment after the backslash goes), errors name the statement's first
 * line, and the lines after it keep their numbers. A backslash inside a comment, or
 * at the very end of the file, continues nothing. */
START_TEST(obj_line_continuation)
{
    mesh m = load_ok("cont.obj", "v 0 0 \\\n0\nv 1 \\\r\n0 0\r\nv 0 1 0\nf 1 \\ # more below\n 2 \\\n3\n", 1);
    ck_assert(vec_eq(m.tris[0].v0, 0, 0, 0) && vec_eq(m.tris[0].v1, 1, 0, 0) && vec_eq(m.tris[0].v2, 0, 1, 0));
    mesh_free(&m);
    m = load_ok("contend.obj", TRI_VERTS "f 1 2 3 \\", 1);
    mesh_free(&m);
    m = load_ok("contcomment.obj", TRI_VERTS "# not \\\nf 1 2 3\n", 1);
    mesh_free(&m);
    fail_text("contfwd.obj", TRI_VERTS "f 1 \\\n2 \\\n9\n", ":4:", "out of range");
    fail_text("contafter.obj", TRI_VERTS "f 1 \\\n2 \\\n3\nf 1 2 x\n", ":7:", "bad vertex index");
    fail_text("contshort.obj", TRI_VERTS "f 1 2 \\\n\n", ":4:", "2 vertices");
}
END_TEST

/* ---- OFF ---- */

#define TETRA_VERTS "0 0 0\n1 0 0\n0 1 0\n0 0 1\n"

START_TEST(off_counts_on_next_line)
{
    mesh m = load_ok("tet.off", "OFF\n4 4 6\n" TETRA_VERTS "3 0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3\n", 4);
    ck_assert(vec_eq(m.tris[3].v0, 1, 0, 0) && vec_eq(m.tris[3].v1, 0, 1, 0) && vec_eq(m.tris[3].v2, 0, 0, 1));
    ck_assert(vec_eq(m.centroids[0], 1.0f / 3.0f, 1.0f / 3.0f, 0));
    mesh_free(&m);
}
END_TEST

START_TEST(off_counts_on_header_line)
{
    mesh m = load_ok("hdr.off", "OFF 4 1 0\n" TETRA_VERTS "3 3 2 1\n", 1);
    ck_assert(vec_eq(m.tris[0].v0, 0, 0, 1) && vec_eq(m.tris[0].v2, 1, 0, 0));
    mesh_free(&m);
    m = load_ok("noedges.off", "OFF\n4 1\n" TETRA_VERTS "3 3 2 1\n", 1);
    mesh_free(&m);
}
END_TEST

START_TEST(off_comments_blank_lines)
{
    mesh m = load_ok("comm.off", "# made by hand\n\n# another\nOFF # the header\n\n# counts\n4 2 0\n"
                     "# vertices\n0 0 0\n\n1 0 0 # x\n0 1 0\n  0 0 1\n# faces\n\n3 0 1 2\n  3 0 1 3 # last\n\n# end\n", 2);
    ck_assert(vec_eq(m.tris[1].v2, 0, 0, 1));
    mesh_free(&m);
}
END_TEST

START_TEST(off_colour_variants)
{
    /* COFF: RGBA per vertex; faces with colours too. */
    mesh m = load_ok("c.off", "COFF\n4 2 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n"
                     "0 0 1 0.5 0.5 0.5 1\n3 0 1 2 255 0 0\n3 0 1 3 0.1 0.2 0.3 0.4\n", 2);
    ck_assert(vec_eq(m.tris[0].v1, 1, 0, 0) && vec_eq(m.tris[1].v2, 0, 0, 1));
    mesh_free(&m);
    m = load_ok("n.off", "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n", 1);
    mesh_free(&m);
    m = load_ok("cn.off", "CNOFF 3 1 0\n0 0 0 0 0 1 1 1 1\n1 0 0 0 0 1 1 1 1\n0 1 0 0 0 1 1 1 1\n3 0 1 2\n", 1);
    mesh_free(&m);
    m = load_ok("st.off", "STOFF\n3 1 0\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n", 1);
    ck_assert(vec_eq(m.tris[0].v2, 0, 1, 0));
    mesh_free(&m);
}
END_TEST

START_TEST(off_polygon_fans)
{
    mesh m = load_ok("poly.off", "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n-1 2 0\n4 0 1 2 3\n5 4 3 2 1 0\n", 5);
    ck_assert(vec_eq(m.tris[1].v0, 0, 0, 0) && vec_eq(m.tris[1].v1, 1, 1, 0) && vec_eq(m.tris[1].v2, 0, 1, 0));
    /* Pentagon 4 3 2 1 0: (4,3,2) (4,2,1) (4,1,0). */
    ck_assert(vec_eq(m.tris[2].v0, -1, 2, 0) && vec_eq(m.tris[2].v1, 0, 1, 0) && vec_eq(m.tris[2].v2, 1, 1, 0));
    ck_assert(vec_eq(m.tris[4].v0, -1, 2, 0) && vec_eq(m.tris[4].v1, 1, 0, 0) && vec_eq(m.tris[4].v2, 0, 0, 0));
    mesh_free(&m);
}
END_TEST

START_TEST(off_crlf_tabs_no_final_newline)
{
    mesh m = load_ok("crlf.off", "OFF\r\n3\t1\t0\r\n\t0 0 0\r\n1 0 0\r\n0\t1 0\r\n3 0 1 2", 1);
    ck_assert(vec_eq(m.tris[0].v2, 0, 1, 0));
    mesh_free(&m);
}
END_TEST

/* Geomview's OFF is free form, and its keyword optional; ModelNet's files glue the
 * counts to the keyword. */
START_TEST(off_keyword_glued_or_missing)
{
    mesh m = load_ok("glued.off", "OFF4 1 0\n" TETRA_VERTS "3 3 2 1\n", 1);
    ck_assert(vec_eq(m.tris[0].v0, 0, 0, 1) && vec_eq(m.tris[0].v2, 1, 0, 0));
    mesh_free(&m);
    m = load_ok("cglued.off", "COFF3 1\n0 0 0 1 1 1\n1 0 0 1 1 1\n0 1 0 1 1 1\n3 0 1 2\n", 1);
    mesh_free(&m);
    m = load_ok("nokeyword.off", "# counts first\n4 1 0\n" TETRA_VERTS "3 3 2 1\n", 1);
    ck_assert(vec_eq(m.tris[0].v1, 0, 1, 0));
    mesh_free(&m);
    fail_text("gluedx.off", "OFF4x 1 0\n", ":1:", "bad vertex count");
}
END_TEST

START_TEST(off_free_form)
{
    /* Two vertices per line, one split across lines, a face across lines (with its
     * colour after the last index). */
    mesh m = load_ok("free.off", "OFF\n5 2 0\n0 0 0 1 0 0\n0 1\n0\n0 0 1 9 9\n9\n3 0 1\n2\n3 4 3\n2 0.5 0.5 0.5\n", 2);
    ck_assert(vec_eq(m.tris[0].v1, 1, 0, 0) && vec_eq(m.tris[0].v2, 0, 1, 0));
    ck_assert(vec_eq(m.tris[1].v0, 9, 9, 9) && vec_eq(m.tris[1].v1, 0, 0, 1) && vec_eq(m.tris[1].v2, 0, 1, 0));
    mesh_free(&m);
    /* A file that reads one vertex per line keeps that reading: the fourth value on
     * each line is ignored, not taken for the next vertex. */
    m = load_ok("four.off", "OFF\n3 1 0\n0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n", 1);
    ck_assert(vec_eq(m.tris[0].v1, 1, 0, 0) && vec_eq(m.tris[0].v2, 0, 1, 0));
    mesh_free(&m);
    /* When neither layout reads, the error is the line layout's. */
    fail_text("neither.off", "OFF\n4 1 0\n0 0 0 1 0 0\n0 1 0\n", ":4:", "after 2 of 4 vertices");
    fail_text("leftover.off", "OFF\n2 1 0\n0 0 0 1 0 0 7\n3 0 1 1\n", ":4:", "after 0 of 1 faces");
    /* Free form is plain OFF only: a colour's length is not known. */
    fail_text("cfree.off", "COFF\n3 1 0\n0 0 0 1 0 0\n0 1 0\n3 0 1 2\n", ":5:", "after 0 of 1 faces");
}
END_TEST

START_TEST(off_empty_mesh)
{
    mesh m = load_ok("zero.off", "OFF\n0 0 0\n", 0);
    m = load_ok("nofaces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", 0);
    mesh_free(&m);
}
END_TEST

START_TEST(off_bad_header)
{
    fail_text("empty.off", "", ":1:", "missing OFF header");
    fail_text("onlycomments.off", "# x\n\n", ":2:", "missing OFF header");
    fail_text("ply.off", "ply\nformat ascii 1.0\n", ":1:", "not an OFF file");
    fail_text("offx.off", "# c\nOFFX\n3 1 0\n", ":2:", "not an OFF file");
    fail_text("4off.off", "4OFF\n3 1 0\n", ":1:", "unsupported");
    fail_text("noff.off", "nOFF\n3\n3 1 0\n", ":1:", "unsupported");
    fail_text("nocounts.off", "OFF\n\n", ":2:", "missing vertex and face counts");
    fail_text("onecount.off", "OFF\n3\n", ":2:", "missing face count");
    fail_text("badcount.off", "OFF\n3 x 0\n", ":2:", "bad face count 'x'");
    fail_text("negcount.off", "OFF\n-3 1 0\n", ":2:", "negative");
    fail_text("extra.off", "OFF\n3 1 0 7\n", ":2:", "unexpected '7'");
    fail_text("floatcount.off", "OFF 3.0 1 0\n", ":1:", "bad vertex count");
}
END_TEST

START_TEST(off_truncated)
{
    fail_text("shortv.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n", ":4:", "after 2 of 4 vertices");
    fail_text("shortv2.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n\n# gone\n", ":6:", "after 2 of 4 vertices");
    fail_text("shortf.off", "OFF\n4 3 0\n" TETRA_VERTS "3 0 1 2\n3 0 1 3", ":8:", "after 2 of 3 faces");
    fail_text("shortface.off", "OFF\n4 1 0\n" TETRA_VERTS "4 0 1 2\n", ":7:", "missing vertex index");
    fail_text("shortvertex.off", "OFF\n4 1 0\n0 0 0\n1 0\n", ":4:", "missing coordinate");
}
END_TEST

START_TEST(off_huge_counts)
{
    /* The header lies: this must fail at once, not allocate terabytes. */
    clock_t t0 = clock();
    fail_text("hugev.off", "OFF\n1000000000000 1 0\n0 0 0\n", ":2:", "too many vertices");
    fail_text("hugev2.off", "OFF\n4000000000 1 0\n0 0 0\n", ":3:", "after 1 of 4000000000 vertices");
    fail_text("hugef.off", "OFF\n3 1000000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", ":6:",
              "after 1 of 1000000000000 faces");
    fail_text("hugen.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2000000000 0 1 2\n", ":6:", "triangles");
    fail_text("overflow.off", "OFF\n99999999999999999999 1 0\n", ":2:", "out of range");
    ck_assert_msg((double)(clock() - t0) / CLOCKS_PER_SEC < 1.0, "huge headers took too long");
}
END_TEST

START_TEST(off_bad_faces)
{
    const char *h = "OFF\n4 1 0\n" TETRA_VERTS;
    char text[256];
#define OFF_FACE(face) (snprintf(text, sizeof text, "%s%s\n", h, face), text)
    fail_text("two.off", OFF_FACE("2 0 1"), ":7:", "2 vertices");
    fail_text("zero.off", OFF_FACE("0"), ":7:", "0 vertices");
    fail_text("range.off", OFF_FACE("3 0 1 4"), ":7:", "index 4 is out of range");
    fail_text("neg.off", OFF_FACE("3 0 -1 2"), ":7:", "index -1 is out of range");
    fail_text("x.off", OFF_FACE("3 0 1 x"), ":7:", "bad vertex index 'x'");
    fail_text("float.off", OFF_FACE("3 0 1 2.5"), ":7:", "bad vertex index");
    fail_text("size.off", OFF_FACE("3.0 0 1 2"), ":7:", "bad face size");
#undef OFF_FACE
    fail_text("more.off", "OFF\n4 1 0\n" TETRA_VERTS "3 0 1 2\n\n3 0 1 3\n", ":9:", "more data");
    fail_text("noverts.off", "OFF\n0 1 0\n3 0 1 2\n", ":3:", "out of range");
}
END_TEST

START_TEST(off_bad_vertices)
{
    fail_text("nan.off", "OFF\n3 1 0\n0 0 0\nNaN 0 0\n0 1 0\n3 0 1 2\n", ":4:", "not a finite");
    fail_text("inf.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 inf 0\n3 0 1 2\n", ":5:", "not a finite");
    fail_text("big.off", "OFF\n3 1 0\n1e99 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", ":3:", "not a finite");
    fail_text("abc.off", "OFF\n3 1 0\n0 0 0\n1 0 abc\n0 1 0\n3 0 1 2\n", ":4:", "bad coordinate 'abc'");
    fail_text("trail.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1.0abc 0\n3 0 1 2\n", ":5:", "bad coordinate '1.0abc'");
}
END_TEST

START_TEST(off_many_triangles)
{
    /* A 100 x 100 grid of quads: 20000 triangles, and a timing sanity check. */
    const int g = 101;
    size_t cap = (size_t)g * g * 40 + (size_t)(g - 1) * (g - 1) * 40 + 64;
    char *text = malloc(cap), *p = text;
    ck_assert_ptr_nonnull(text);
    p += sprintf(p, "OFF\n%d %d 0\n", g * g, (g - 1) * (g - 1));
    for (int y = 0; y < g; y++)
        for (int x = 0; x < g; x++) p += sprintf(p, "%d %d %g\n", x, y, 0.25 * x);
    for (int y = 0; y + 1 < g; y++)
        for (int x = 0; x + 1 < g; x++)
            p += sprintf(p, "4 %d %d %d %d\n", y * g + x, y * g + x + 1, (y + 1) * g + x + 1, (y + 1) * g + x);
    mesh m = load_ok("grid.off", text, 20000);
    ck_assert(vec_eq(m.tris[19999].v0, 99, 99, 24.75f) && vec_eq(m.tris[19999].v2, 99, 100, 24.75f));
    mesh_free(&m);
    free(text);
}
END_TEST

/* ---- .tri ---- */

START_TEST(tri_basic)
{
    mesh m = load_ok("basic.tri", "# two triangles\n0 0 0  1 0 0  0 1 0\n\n\t0 0 1 1 0 1 0 1 1 # top\r\n", 2);
    ck_assert(vec_eq(m.tris[0].v1, 1, 0, 0) && vec_eq(m.tris[1].v0, 0, 0, 1) && vec_eq(m.tris[1].v2, 0, 1, 1));
    ck_assert(vec_eq(m.centroids[1], 1.0f / 3.0f, 1.0f / 3.0f, 1));
    mesh_free(&m);
    m = load_ok("nonl.tri", "0 0 0 1 0 0 0 1 0", 1);
    mesh_free(&m);
    m = load_ok("empty.tri", "", 0);
    m = load_ok("comment.tri", "# nothing\n", 0);
}
END_TEST

START_TEST(tri_bad_lines)
{
    fail_text("eight.tri", "0 0 0 1 0 0 0 1 0\n0 0 0 1 0 0 0 1\n", ":2:", "expected 9 numbers, found 8");
    fail_text("ten.tri", "0 0 0 1 0 0 0 1 0 7\n", ":1:", "found more");
    fail_text("abc.tri", "\n0 0 0 1 0 0 0 1 abc\n", ":2:", "bad number 'abc'");
    fail_text("nan.tri", "0 0 0 1 0 0 0 1 nan\n", ":1:", "not a finite");
    fail_text("inf.tri", "# x\n# y\n0 0 0 1 0 0 0 -inf 0\n", ":3:", "not a finite");
    fail_text("big.tri", "0 0 0 1 0 0 0 1 1e99\n", ":1:", "not a finite");
    fail_text("trail.tri", "0 0 0 1 0 0 0 1 0abc\n", ":1:", "bad number '0abc'");
}
END_TEST

/* ---- all formats ---- */

START_TEST(binary_files)
{
    static const char nul_obj[] = "v 0 0 0\nv 1 0\0 0\nv 0 1 0\nf 1 2 3\n";
    fail_data("nul.obj", nul_obj, sizeof nul_obj - 1, ":2:", "NUL byte");
    static const char nul_off[] = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\0\0\0\n";
    fail_data("nul.off", nul_off, sizeof nul_off - 1, ":6:", "binary file");
    static const char nul_tri[] = "\0\0\0\x01";
    fail_data("nul.tri", nul_tri, sizeof nul_tri - 1, ":1:", "NUL byte");
    fail_text("ctrl.obj", "v 0 0 0\n\x01\x02\x03\n", ":2:", "binary file");
    fail_text("esc.off", "OFF\n\x1b[0m\n", ":2:", "binary file");
    /* Binary STL starts with an 80-byte header, then counts with NUL bytes. */
    char stl[134] = "solid binary stl header";
    fail_data("mesh.off", stl, sizeof stl, ":1:", "binary file");
}
END_TEST

START_TEST(missing_and_unreadable)
{
    mesh m;
    char err[ERRLEN];
    memset(&m, 0xA5, sizeof m);
    ck_assert_int_eq(mesh_load("/nonexistent/dir/x.obj", &m, err, sizeof err), -1);
    ck_assert_uint_eq(m.count, 0);
    ck_assert_ptr_null(m.tris);
    ck_assert_str_eq(err, "/nonexistent/dir/x.obj: cannot open: No such file or directory");
    memset(&m, 0xA5, sizeof m);
    ck_assert_int_eq(mesh_load_off("/nonexistent.off", &m, err, sizeof err), -1);
    ck_assert_ptr_null(m.tris);
    ck_assert(strncmp(err, "/nonexistent.off: cannot open", 29) == 0);
    memset(&m, 0xA5, sizeof m);   /* a directory opens but cannot be read */
    ck_assert_int_eq(mesh_load_tri("/", &m, err, sizeof err), -1);
    ck_assert_uint_eq(m.count, 0);
    ck_assert_msg(strncmp(err, "/: cannot read", 14) == 0, "got '%s'", err);
}
END_TEST

START_TEST(dispatch_by_extension)
{
    mesh m = load_ok("UPPER.OBJ", TRI_VERTS "f 1 2 3\n", 1);
    mesh_free(&m);
    m = load_ok("Mixed.Off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", 1);
    mesh_free(&m);
    m = load_ok("x.TRI", "0 0 0 1 0 0 0 1 0\n", 1);
    mesh_free(&m);
    fail_text("mesh.ply", "ply\n", ":", "unknown mesh format");
    fail_text("noext", TRI_VERTS, ":", "unknown mesh format");
    fail_text("obj", TRI_VERTS, ":", "unknown mesh format");
    fail_text("dir.obj.gz", TRI_VERTS, ":", "unknown mesh format");
    /* The per-format entry points ignore the extension. */
    snprintf(last_path, sizeof last_path, "%s", write_temp_text("tri_as.txt", TRI_VERTS "f 1 2 3\n"));
    char err[ERRLEN];
    ck_assert_int_eq(mesh_load_obj(last_path, &m, err, sizeof err), 0);
    ck_assert_uint_eq(m.count, 1);
    mesh_free(&m);
    ck_assert_int_eq(mesh_load_off(last_path, &m, err, sizeof err), -1);
    ck_assert_ptr_nonnull(strstr(err, ":1: not an OFF file"));
}
END_TEST

START_TEST(error_buffer_edge_cases)
{
    mesh m;
    const char *p = write_temp_text("bad.obj", "v 0 0 nan\n");
    ck_assert_int_eq(mesh_load(p, &m, NULL, 0), -1);
    ck_assert_ptr_null(m.tris);
    char small[8];
    memset(small, 'z', sizeof small);
    ck_assert_int_eq(mesh_load(p, &m, small, sizeof small), -1);
    ck_assert_uint_eq(strlen(small), sizeof small - 1);   /* truncated, terminated */
    char err[ERRLEN] = "stale";
    p = write_temp_text("good.obj", TRI_VERTS "f 1 2 3\n");
    ck_assert_int_eq(mesh_load(p, &m, err, sizeof err), 0);
    ck_assert_str_eq(err, "");   /* success clears the message */
    mesh_free(&m);
}
END_TEST

START_TEST(utf8_bom)
{
    mesh m = load_ok("bom.off", "\xEF\xBB\xBFOFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", 1);
    mesh_free(&m);
}
END_TEST

TCase *tcase_loaders(void)
{
    TCase *tc = tcase_create("loaders");
    tcase_add_test(tc, obj_triangle);
    tcase_add_test(tc, obj_face_forms);
    tcase_add_test(tc, obj_negative_indices);
    tcase_add_test(tc, obj_quad_and_pentagon_fans);
    tcase_add_test(tc, obj_comments_and_ignored_records);
    tcase_add_test(tc, obj_crlf_tabs_no_final_newline);
    tcase_add_test(tc, obj_empty_is_valid);
    tcase_add_test(tc, obj_forward_references);
    tcase_add_test(tc, obj_long_lines);
    tcase_add_test(tc, obj_underflow_accepted);
    tcase_add_test(tc, obj_bad_coordinates);
    tcase_add_test(tc, obj_bad_indices);
    tcase_add_test(tc, obj_short_faces);
    tcase_add_test(tc, obj_crlf_error_lines);
    tcase_add_test(tc, cr_only_line_ends);
    tcase_add_test(tc, cr_runs_are_one_line_end);
    tcase_add_test(tc, obj_line_continuation);
    tcase_add_test(tc, off_counts_on_next_line);
    tcase_add_test(tc, off_counts_on_header_line);
    tcase_add_test(tc, off_comments_blank_lines);
    tcase_add_test(tc, off_colour_variants);
    tcase_add_test(tc, off_polygon_fans);
    tcase_add_test(tc, off_crlf_tabs_no_final_newline);
    tcase_add_test(tc, off_keyword_glued_or_missing);
    tcase_add_test(tc, off_free_form);
    tcase_add_test(tc, off_empty_mesh);
    tcase_add_test(tc, off_bad_header);
    tcase_add_test(tc, off_truncated);
    tcase_add_test(tc, off_huge_counts);
    tcase_add_test(tc, off_bad_faces);
    tcase_add_test(tc, off_bad_vertices);
    tcase_add_test(tc, off_many_triangles);
    tcase_add_test(tc, tri_basic);
    tcase_add_test(tc, tri_bad_lines);
    tcase_add_test(tc, binary_files);
    tcase_add_test(tc, missing_and_unreadable);
    tcase_add_test(tc, dispatch_by_extension);
    tcase_add_test(tc, error_buffer_edge_cases);
    tcase_add_test(tc, utf8_bom);
    return tc;
}
