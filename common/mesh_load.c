/* mesh_load.c - the OBJ, OFF, .tri and PLY loaders.
 *
 * Every loader reads the whole file into memory, refuses binary data before parsing
 * (PLY: in its header and an ASCII body), then walks it line by line (a binary PLY
 * body: value by value). All share one reader (lines, comments, error messages
 * "FILE:LINE: reason") and one number parser, so they reject bad input the same way.
 * Triangles go into a growing array that becomes the mesh only when the whole file
 * has parsed: on any error the caller gets nothing but the message.
 *
 * Decisions worth knowing:
 *  - '#' starts a comment anywhere on a line in OBJ, OFF and .tri (not in PLY).
 *    Lines end in LF, CRLF or a lone CR; CRs before an LF belong to its line end
 *    ("\r\r\n" is one).
 *  - Numbers are read with strtof (and strtoll) in the C locale (a program that calls setlocale
 *    with a comma-decimal locale would break every text mesh format anyway).
 *  - Coordinates must be finite floats: NaN, inf and overflow such as 1e99 are
 *    refused; underflow to a denormal or zero is accepted.
 *  - OBJ faces may reference vertices defined later in the file (positive indices),
 *    as several exporters write them; such forward references are checked against
 *    the final vertex count, and the error names the first face that is out of
 *    range. Negative indices are relative to the vertices defined so far.
 *  - An OBJ line that ends in a backslash goes on in the next line (the OBJ spec's
 *    continuation); errors in it name its first line.
 *  - OFF is read line by line (one vertex or face per line, as nearly every file
 *    does), and failing that in Geomview's free form (parse_off_layout). The
 *    keyword may be missing or glued to the counts. Text after the declared faces
 *    is an error because it means the header counts are wrong. Header counts are
 *    never trusted for allocation.
 *  - PLY (ascii, binary_little_endian, binary_big_endian 1.0): the header's lines end
 *    in LF or CRLF, and a binary body starts right after end_header's. The vertex
 *    element needs scalar x, y, z (any type); the face element a list named
 *    vertex_indices or vertex_index of an integer type, and so does a tristrips
 *    element (triangle strips, -1 a restart); every other property and element is
 *    skipped, and elements may come in any order (indices are checked
 *    against the header's vertex count, which a body that reads to its end has).
 *    A file without a vertex element is refused; one without faces is an empty mesh.
 *    An ASCII body has one element per line (blank lines tolerated), and a value of
 *    an integer type must be an integer that fits it. Anything after
 *    the last element is an error, in binary too: it means the header is wrong.
 *    Errors in a binary body, which has no lines, name the element, its number and
 *    the byte where it starts ("FILE: face 17 of 200 (byte 1234): reason"). Binary
 *    values are copied byte by byte in the file's order, whatever this machine's. */
#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "mesh.h"

typedef struct {
    const char *path;
    char *buf, *next, *end;  /* the whole file, NUL-terminated; next unread byte */
    long line;               /* number of the line last returned; 0 = no line applies */
    long joined;             /* lines an OBJ continuation added after it (obj_next_content) */
    int hash_is_data;        /* '#' starts no comment (PLY) */
    char *err;
    size_t errlen;
} reader;

/* A growing array of elem-sized items. */
typedef struct { void *data; size_t n, cap, elem; } array;

static int fail(reader *r, const char *fmt, ...)
{
    if (!r->err || r->errlen == 0) return -1;
    int n = r->line > 0 ? snprintf(r->err, r->errlen, "%s:%ld: ", r->path, r->line)
                        : snprintf(r->err, r->errlen, "%s: ", r->path);
    if (n >= 0 && (size_t)n < r->errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(r->err + n, r->errlen - (size_t)n, fmt, ap);
        va_end(ap);
    }
    return -1;
}

/* At end of file the error belongs to the last line (line 1 of an empty file). */
static int fail_eof(reader *r, const char *fmt, long long a, long long b)
{
    if (r->line == 0) r->line = 1;
    return fail(r, fmt, a, b);
}

static int array_reserve(reader *r, array *a, size_t want)
{
    if (want <= a->cap) return 0;
    if (want > SIZE_MAX / a->elem) return fail(r, "out of memory");
    void *p = realloc(a->data, want * a->elem);
    if (!p) return fail(r, "out of memory");
    a->data = p;
    a->cap = want;
    return 0;
}

/* Room for one more item (doubling, so pushes are amortised O(1)); NULL on failure. */
static void *array_push(reader *r, array *a)
{
    if (a->n == a->cap && array_reserve(r, a, a->cap ? a->cap * 2 : 256)) return NULL;
    return (char *)a->data + a->n++ * a->elem;
}

static int is_blank(int c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
static char *skip_blank(char *s) { while (is_blank((unsigned char)*s)) s++; return s; }
/* Length of the token at s, capped so a message quoting it stays short. */
static int tok_len(const char *s)
{
    int n = 0;
    while (s[n] && !is_blank((unsigned char)s[n]) && n < 40) n++;
    return n;
}

/* Read the whole file into r->buf, NUL-terminated. NUL bytes are data only in a file
 * that starts with binary_magic (a binary PLY body; NULL for the text formats): in
 * any other file the first chunk holding one ends the read, since the text check
 * refuses the file anyway (and /dev/zero would never end). */
static int read_file(reader *r, const char *path, char *err, size_t errlen, const char *binary_magic)
{
    memset(r, 0, sizeof *r);
    r->path = path; r->err = err; r->errlen = errlen;
    FILE *f = fopen(path, "rb");
    if (!f) return fail(r, "cannot open: %s", strerror(errno));
    size_t len = 0, cap = 0, magic = binary_magic ? strlen(binary_magic) : 0;
    int rc = 0;
    for (;;) {
        if (cap - len < 2) {   /* keep room for the terminating NUL */
            if (cap > SIZE_MAX / 4) { rc = fail(r, "file too large"); break; }
            size_t nc = cap ? cap * 2 : 65536;
            char *nb = realloc(r->buf, nc);
            if (!nb) { rc = fail(r, "out of memory"); break; }
            r->buf = nb; cap = nc;
        }
        size_t want = cap - len - 1, got = fread(r->buf + len, 1, want, f);
        int nul = memchr(r->buf + len, 0, got) != NULL;   /* stop early on /dev/zero */
        len += got;
        if (nul && !(magic && len >= magic && memcmp(r->buf, binary_magic, magic) == 0)) break;
        if (got < want) {
            if (ferror(f)) rc = fail(r, "cannot read: %s", strerror(errno));
            break;
        }
    }
    fclose(f);
    if (rc) return -1;
    r->buf[len] = '\0';
    r->next = r->buf;
    r->end = r->buf + len;
    return 0;
}

/* Make [from, r->end) text for the line parsers: every line end becomes an LF. from
 * starts line number `line`. Returns the first control byte (NUL or another byte
 * below 0x20 that is not a blank, or DEL), with r->line set to its line, or NULL. */
static char *check_text(reader *r, char *from, long line)
{
    for (char *c = from; c < r->end; c++) {
        if (*c == '\r') {
            /* CRs before an LF are blanks of that line end: "\r\r\n" (CRLF through a
             * transfer that added a CR) is one line end, not two. Any other CR ends a
             * line of its own (classic Mac OS files: read as one line, such a file
             * would lose everything after its first statement). */
            char *e = c;
            while (e[1] == '\r') e++;          /* *r->end is the terminating NUL */
            if (e[1] == '\n') {
                c = e;
            } else {                            /* the whole run at once: linear time */
                for (; c < e; c++) *c = '\n', line++;
                *c = '\n';
            }
        }
        unsigned char u = (unsigned char)*c;
        if (u == '\n') line++;
        else if ((u < 0x20 && !is_blank(u)) || u == 0x7f) { r->line = line; return c; }
    }
    return NULL;
}

/* Read a text mesh file whole and refuse binary data (NUL or other control bytes). */
static int open_reader(reader *r, const char *path, char *err, size_t errlen)
{
    if (read_file(r, path, err, errlen, NULL)) return -1;
    const char *bad = check_text(r, r->buf, 1);
    if (bad)
        return *bad == 0 ? fail(r, "binary file (NUL byte), not a text mesh")
                         : fail(r, "binary file (control byte 0x%02x), not a text mesh", (unsigned char)*bad);
    if (r->end - r->buf >= 3 && memcmp(r->buf, "\xEF\xBB\xBF", 3) == 0) r->next += 3;   /* UTF-8 BOM */
    return 0;
}

/* The next line without its comment and line end (any length), or NULL at end of file. */
static char *next_line(reader *r)
{
    if (r->next >= r->end) return NULL;
    char *s = r->next, *nl = memchr(s, '\n', (size_t)(r->end - s));
    if (nl) { *nl = '\0'; r->next = nl + 1; } else r->next = r->end;
    r->line += 1 + r->joined;
    r->joined = 0;
    char *hash = r->hash_is_data ? NULL : strchr(s, '#');
    if (hash) *hash = '\0';
    return s;
}

/* The next line that is not blank or a comment, from its first token; NULL at end. */
static char *next_content(reader *r)
{
    char *s;
    while ((s = next_line(r))) {
        s = skip_blank(s);
        if (*s) return s;
    }
    return NULL;
}

/* Parse one coordinate at *p and advance past it. It must be a whole token and a
 * finite float; strtod's ERANGE overflow gives HUGE_VAL, caught by the same test. */
/* strtof rounds the decimal to float once (strtod then a cast would round twice,
 * off by an ulp next to a midpoint), and gives inf past the float range: so the
 * 9-digit 3.40282347e+38, which rounds to FLT_MAX, is accepted, and 1e39 is not. */
static int parse_float(reader *r, char **p, float *out, const char *what)
{
    char *s = skip_blank(*p), *end;
    if (!*s) return fail(r, "missing %s", what);
    float f = strtof(s, &end);
    if (end == s || (*end && !is_blank((unsigned char)*end)))
        return fail(r, "bad %s '%.*s'", what, tok_len(s), s);
    if (!isfinite(f)) return fail(r, "%s '%.*s' is not a finite float", what, tok_len(s), s);
    *out = f;
    *p = end;
    return 0;
}

/* A double as the float it rounds to, or -1 when that is not finite (NaN, or at
 * least FLT_MAX + half its ulp). Values between FLT_MAX and that round to FLT_MAX;
 * they are set so rather than converted, being outside the range C defines the
 * conversion for. */
static int double_to_float(double d, float *out)
{
    if (!(fabs(d) < (double)FLT_MAX + 0x1p103)) return -1;
    *out = fabs(d) <= FLT_MAX ? (float)d : d < 0 ? -FLT_MAX : FLT_MAX;
    return 0;
}

/* Parse one integer at *p and advance past it. With slash, it may be followed by
 * '/' (the OBJ v/vt/vn forms); otherwise it must be a whole token. */
static int parse_int(reader *r, char **p, long long *out, const char *what, int slash)
{
    char *s = skip_blank(*p), *end;
    if (!*s) return fail(r, "missing %s", what);
    errno = 0;
    long long v = strtoll(s, &end, 10);
    if (end == s || (*end && !is_blank((unsigned char)*end) && !(slash && *end == '/')))
        return fail(r, "bad %s '%.*s'", what, tok_len(s), s);
    if (errno == ERANGE) return fail(r, "%s '%.*s' is out of range", what, tok_len(s), s);
    *out = v;
    *p = end;
    return 0;
}

static int parse_vec3(reader *r, char **p, vec3 *v)
{
    return parse_float(r, p, &v->x, "coordinate") || parse_float(r, p, &v->y, "coordinate") ||
           parse_float(r, p, &v->z, "coordinate");
}

/* One more triangle, refusing meshes beyond MESH_MAX_TRIS (extra counts the
 * triangles still to come on this line, so the check happens before any of them). */
static tri *push_tri(reader *r, array *tris, unsigned long long extra)
{
    if ((unsigned long long)tris->n + extra > MESH_MAX_TRIS)
        { fail(r, "more than %u triangles", (unsigned)MESH_MAX_TRIS); return NULL; }
    return array_push(r, tris);
}

/* Scratch space of one load, freed by load() whatever happens. */
typedef struct { array tris, verts, faces, fwd; } work;
typedef struct { uint32_t v[3]; } itri;                     /* OBJ triangle, 0-based */
typedef struct { unsigned long long idx; long line; } fref; /* OBJ forward reference */

/* The triangles of w->faces, whose indices have all been checked, from w->verts. */
static int faces_to_tris(reader *r, work *w)
{
    const vec3 *V = w->verts.data;
    const itri *F = w->faces.data;
    if (array_reserve(r, &w->tris, w->faces.n)) return -1;
    for (size_t i = 0; i < w->faces.n; i++) {
        tri *t = array_push(r, &w->tris);
        t->v0 = V[F[i].v[0]]; t->v1 = V[F[i].v[1]]; t->v2 = V[F[i].v[2]];
    }
    return 0;
}

static int obj_face(reader *r, char *s, work *w)
{
    size_t nv = w->verts.n;
    uint32_t first = 0, prev = 0;
    long long k = 0;
    for (s = skip_blank(s); *s; s = skip_blank(s), k++) {
        char *tok = s;
        long long i;
        if (parse_int(r, &s, &i, "vertex index", 1)) return -1;
        while (*s == '/' || isdigit((unsigned char)*s) || *s == '-' || *s == '+') s++;  /* vt, vn */
        if (*s && !is_blank((unsigned char)*s))
            return fail(r, "bad vertex reference '%.*s'", tok_len(tok), tok);
        unsigned long long v;   /* 0-based */
        if (i == 0) return fail(r, "vertex index 0 (OBJ indices start at 1)");
        if (i < 0) {
            if (i < -(long long)nv)
                return fail(r, "vertex index %lld is out of range (%zu vertices so far)", i, nv);
            v = nv - (unsigned long long)(-i);
        } else {
            if (i > (long long)UINT32_MAX) return fail(r, "vertex index %lld is out of range", i);
            v = (unsigned long long)i - 1;
            /* A forward reference: remember it if it is the largest so far. Only these
             * record-breakers can be the first out-of-range face, once nv is known. */
            fref *last = w->fwd.n ? (fref *)w->fwd.data + w->fwd.n - 1 : NULL;
            if (v >= nv && (!last || v > last->idx)) {
                fref *f = array_push(r, &w->fwd);
                if (!f) return -1;
                f->idx = v; f->line = r->line;
            }
        }
        if (k == 0) first = (uint32_t)v;
        if (k >= 2) {
            if ((unsigned long long)w->faces.n >= MESH_MAX_TRIS)
                return fail(r, "more than %u triangles", (unsigned)MESH_MAX_TRIS);
            itri *t = array_push(r, &w->faces);
            if (!t) return -1;
            t->v[0] = first; t->v[1] = prev; t->v[2] = (uint32_t)v;
        }
        prev = (uint32_t)v;
    }
    if (k < 3) return fail(r, "face with %lld vertices (need at least 3)", k);
    return 0;
}

/* next_content for OBJ, where a line ending in a backslash goes on in the next one.
 * The lines are joined in place: the backslash, any comment after it and the line
 * end become blanks. Errors name the statement's first line. */
static char *obj_next_content(reader *r)
{
    char *s = next_content(r), *last = s;     /* last: the physical line read last */
    long first = r->line;
    while (s) {
        char *e = last + strlen(last);
        while (e > last && is_blank((unsigned char)e[-1])) e--;
        if (e == last || e[-1] != '\\') break;
        char *stop = r->next;                             /* where the next line starts */
        for (char *c = e - 1; c < stop; c++) *c = ' ';
        if (!(last = next_line(r))) break;                /* a backslash at the end of the file */
    }
    if (s) { r->joined = r->line - first; r->line = first; }
    return s;
}

static int parse_obj(reader *r, work *w)
{
    char *s;
    while ((s = obj_next_content(r))) {
        if (s[0] == 'v' && (is_blank((unsigned char)s[1]) || !s[1])) {
            if (w->verts.n >= UINT32_MAX) return fail(r, "too many vertices");
            vec3 *v = array_push(r, &w->verts);
            s++;
            if (!v || parse_vec3(r, &s, v)) return -1;   /* w or colours ignored */
        } else if (s[0] == 'f' && (is_blank((unsigned char)s[1]) || !s[1])) {
            if (obj_face(r, s + 1, w)) return -1;
        }   /* vt, vn, g, o, s, usemtl, mtllib, l, p, ...: nothing we need */
    }
    /* Every face has been read: check forward references against the final count. */
    size_t nv = w->verts.n;
    for (size_t i = 0; i < w->fwd.n; i++) {
        const fref *f = (const fref *)w->fwd.data + i;
        if (f->idx >= nv) {
            r->line = f->line;
            return fail(r, "vertex index %llu is out of range (the file has %zu vertices)",
                        f->idx + 1, nv);
        }
    }
    return faces_to_tris(r, w);
}

/* OFF header keyword: [ST][C][N]OFF; the prefixes only add values to vertex lines.
 * *plain is set when there is no prefix: vertices are then three numbers each. */
static int off_keyword(reader *r, const char *s, size_t len, int *plain)
{
    if (len < 3 || memcmp(s + len - 3, "OFF", 3) != 0 || len > 8)
        return fail(r, "not an OFF file: expected an OFF header, found '%.*s'", tok_len(s), s);
    for (size_t i = 0; i + 3 < len; i++) {
        if (s[i] == '4' || s[i] == 'n')
            return fail(r, "unsupported OFF variant '%.*s' (only 3D OFF is read)", (int)len, s);
        if (!strchr("STCN", s[i]))
            return fail(r, "not an OFF file: bad header '%.*s'", (int)len, s);
    }
    *plain = len == 3;
    return 0;
}

/* The rest of the current line from its next token; in free form, when the line is
 * used up, the next line with content. NULL at the end of the file. */
static char *off_more(reader *r, char *s, int free_form)
{
    s = skip_blank(s);
    return *s || !free_form ? s : next_content(r);
}

/* OFF comes in two layouts. Nearly every file has one vertex or face per line, and a
 * vertex line may carry colours, normals or texture coordinates after x y z, which
 * are ignored. Geomview's definition is free form, though: plain OFF may put several
 * vertices on a line or split one across lines. free_form reads it that way: the
 * numbers of vertices and of a face's indices run on across lines (a face's colour
 * is still the rest of the line its last index is on). The counts stay on one line
 * (the keyword's or the next) in both layouts. */
static int parse_off_layout(reader *r, work *w, int free_form)
{
    char *s = next_content(r);
    if (!s) return fail_eof(r, "missing OFF header (empty file)", 0, 0);
    int plain = 1;
    /* The keyword is optional (Geomview); some files glue the counts to it
     * ("OFF1234 5678 0", as in ModelNet). */
    size_t len = 0, digits = 0;
    while (s[len] && !is_blank((unsigned char)s[len])) digits += isdigit((unsigned char)s[len++]) != 0;
    if (digits < len) {
        const char *off = strstr(s, "OFF");
        if (off && off + 3 < s + len && isdigit((unsigned char)off[3])) len = (size_t)(off - s) + 3;
        if (off_keyword(r, s, len, &plain)) return -1;
        s = skip_blank(s + len);
    }
    if (!plain && free_form) return fail(r, "a free-form layout needs plain OFF");
    if (!*s && !(s = next_content(r))) return fail_eof(r, "missing vertex and face counts", 0, 0);
    long long nv, nf, ne;
    if (parse_int(r, &s, &nv, "vertex count", 0) || parse_int(r, &s, &nf, "face count", 0)) return -1;
    if (*(s = skip_blank(s)) && parse_int(r, &s, &ne, "edge count", 0)) return -1;   /* optional */
    if (*(s = skip_blank(s))) return fail(r, "unexpected '%.*s' after the counts", tok_len(s), s);
    if (nv < 0 || nf < 0) return fail(r, "negative vertex or face count");
    if (nv > (long long)UINT32_MAX) return fail(r, "too many vertices (%lld)", nv);
    /* The header only hints at the sizes: a vertex takes at least 6 bytes, so a
     * lying header cannot make us allocate more than the file could hold. */
    size_t left = (size_t)(r->end - r->next);
    if (array_reserve(r, &w->verts, (size_t)nv < left / 6 ? (size_t)nv : left / 6 + 1)) return -1;
    if (array_reserve(r, &w->tris, (unsigned long long)nf < left / 8 ? (size_t)nf : left / 8 + 1))
        return -1;
    for (long long i = 0; i < nv; i++) {
        vec3 *v = array_push(r, &w->verts);
        if (!v) return -1;
        float *c[3] = { &v->x, &v->y, &v->z };
        for (int k = 0; k < 3; k++) {
            s = k == 0 && !free_form ? next_content(r) : off_more(r, s, free_form);
            if (!s) return fail_eof(r, "file ends after %lld of %lld vertices", i, nv);
            if (parse_float(r, &s, c[k], "coordinate")) return -1;
        }   /* line layout: colours, normals etc. ignored */
    }
    if (free_form && *skip_blank(s)) return fail(r, "more numbers after the %lld vertices", nv);
    const vec3 *V = w->verts.data;
    for (long long f = 0; f < nf; f++) {
        if (!(s = next_content(r)))
            return fail_eof(r, "file ends after %lld of %lld faces", f, nf);
        long long n, first = 0, prev = 0;
        if (parse_int(r, &s, &n, "face size", 0)) return -1;
        if (n < 3) return fail(r, "face with %lld vertices (need at least 3)", n);
        for (long long k = 0; k < n; k++) {
            long long i;
            if (!(s = off_more(r, s, free_form)))
                return fail_eof(r, "file ends inside face %lld of %lld", f + 1, nf);
            if (parse_int(r, &s, &i, "vertex index", 0)) return -1;
            if (i < 0 || i >= nv)
                return fail(r, "vertex index %lld is out of range (%lld vertices)", i, nv);
            if (k == 0) first = i;
            if (k >= 2) {
                tri *t = push_tri(r, &w->tris, (unsigned long long)(n - k));
                if (!t) return -1;
                t->v0 = V[first]; t->v1 = V[prev]; t->v2 = V[i];
            }
            prev = i;
        }   /* anything after the indices is a face colour: ignored */
    }
    if (next_content(r)) return fail(r, "more data after the %lld faces the header declares", nf);
    return 0;
}

static int parse_off_lines(reader *r, work *w) { return parse_off_layout(r, w, 0); }
static int parse_off_free(reader *r, work *w) { return parse_off_layout(r, w, 1); }

static int parse_tri(reader *r, work *w)
{
    char *s;
    while ((s = next_content(r))) {
        float f[9];
        for (int k = 0; k < 9; k++) {
            if (!*skip_blank(s)) return fail(r, "expected 9 numbers, found %d", k);
            if (parse_float(r, &s, &f[k], "number")) return -1;
        }
        if (*skip_blank(s)) return fail(r, "expected 9 numbers, found more");
        tri *t = push_tri(r, &w->tris, 1);
        if (!t) return -1;
        t->v0 = v3(f[0], f[1], f[2]); t->v1 = v3(f[3], f[4], f[5]); t->v2 = v3(f[6], f[7], f[8]);
    }
    return 0;
}

/* ---- PLY ---- */

enum { PLY_CHAR = 1, PLY_UCHAR, PLY_SHORT, PLY_USHORT, PLY_INT, PLY_UINT, PLY_FLOAT, PLY_DOUBLE };
static const struct { const char *name, *alias; unsigned size; long long lo, hi; } PLY_TYPE[] = {
    { "", "", 0, 0, 0 },
    { "char", "int8", 1, INT8_MIN, INT8_MAX },      { "uchar", "uint8", 1, 0, UINT8_MAX },
    { "short", "int16", 2, INT16_MIN, INT16_MAX },  { "ushort", "uint16", 2, 0, UINT16_MAX },
    { "int", "int32", 4, INT32_MIN, INT32_MAX },    { "uint", "uint32", 4, 0, UINT32_MAX },
    { "float", "float32", 4, 0, 0 },                { "double", "float64", 8, 0, 0 },
};
static int ply_is_int(int type) { return type < PLY_FLOAT; }

/* What a property is to us. */
enum { PLY_SKIP, PLY_X, PLY_Y, PLY_Z, PLY_INDICES };
typedef struct {
    const char *name;                 /* in the header, in r->buf */
    unsigned char type, count_type;   /* count_type 0: a scalar; else a list of type */
    unsigned char role;
} ply_prop;

typedef struct {
    const char *name;
    long line;                  /* its header line */
    unsigned long long count;
    size_t first, nprops;       /* its properties: props[first .. first + nprops) */
    unsigned long long size;    /* its smallest size in binary: a list's count, and for
                                 * the index list three indices (a face needs them) */
    size_t values;              /* the same in ASCII values */
    int lists;                  /* has a list: its size varies (else size is exact) */
    char kind;                  /* 'v' the vertices, 'f' the faces, 't' triangle strips, 0 skipped */
    unsigned char roles;        /* bit r: a property with role r was declared */
} ply_elem;

typedef struct {
    reader *r;
    work *w;
    array elems, props;
    int format;                 /* 0 none yet, 'a' ascii, 'b' binary */
    int swap;                   /* binary in the other byte order than this machine's */
    unsigned long long nv;      /* the vertex element's count */
    /* where the body is: element `at`'s number no (from 1), starting at byte `start` */
    const ply_elem *at;
    unsigned long long no;
    size_t start;
    /* the face being read: its first and previous index; the strip being read: its
     * last two indices, and how many it has had since it began or restarted */
    uint32_t first, prev;
    unsigned long long strip_len;
    long long restart;          /* the strip's restart index in its type: -1, or all ones unsigned */
} ply;

/* Is this machine little endian? Asked at run time: C99 has no way to say it. */
static int host_little_endian(void)
{
    const uint16_t one = 1;
    unsigned char first;
    memcpy(&first, &one, 1);
    return first == 1;
}

/* fail() in a PLY body. An ASCII body has lines; a binary one has none, so the
 * message names the element, its number and the byte where it starts. */
static int ply_fail(ply *p, const char *fmt, ...)
{
    char why[300];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, sizeof why, fmt, ap);
    va_end(ap);
    if (p->format == 'a') return fail(p->r, "%s", why);
    return fail(p->r, "%.40s %llu of %llu (byte %zu): %s", p->at->name, p->no, p->at->count, p->start, why);
}

static int ply_type_of(const char *s)
{
    for (int t = PLY_CHAR; t <= PLY_DOUBLE; t++)
        if (strcmp(s, PLY_TYPE[t].name) == 0 || strcmp(s, PLY_TYPE[t].alias) == 0) return t;
    return 0;
}

/* The next blank-separated word of a header line, NUL-terminated in place; NULL at
 * its end. */
static char *ply_word(char **s)
{
    char *w = skip_blank(*s), *e = w;
    if (!*w) return NULL;
    while (*e && !is_blank((unsigned char)*e)) e++;
    if (*e) *e++ = '\0';
    *s = e;
    return w;
}

/* The next header line into *line (NULL at the end of the file), checked as text.
 * Header lines end in LF or CRLF only: a binary body starts right after the line end
 * of end_header, so nothing after it may be read as text. */
static int ply_header_line(reader *r, char **line)
{
    *line = NULL;
    if (r->next >= r->end) return 0;
    char *s = r->next, *nl = memchr(s, '\n', (size_t)(r->end - s)), *e = nl ? nl : r->end;
    r->line++;
    for (char *c = s; c < e; c++) {
        unsigned char u = (unsigned char)*c;
        if ((u < 0x20 && !is_blank(u)) || u == 0x7f)
            return u == 0 ? fail(r, "binary data (NUL byte) in the header, before any end_header line")
                          : fail(r, "binary data (control byte 0x%02x) in the header, before any end_header line", u);
    }
    *e = '\0';   /* a CR before it is a blank to the words */
    r->next = nl ? nl + 1 : r->end;
    *line = s;
    return 0;
}

/* The element just declared is complete: does it have what we need? */
static int ply_end_element(ply *p)
{
    if (!p->elems.n) return 0;
    const ply_elem *e = (const ply_elem *)p->elems.data + p->elems.n - 1;
    reader *r = p->r;
    long here = r->line;
    r->line = e->line;
    if (e->kind == 'v')
        for (int k = PLY_X; k <= PLY_Z; k++)
            if (!(e->roles & 1u << k)) return fail(r, "the vertex element has no property '%c'", "xyz"[k - PLY_X]);
    if (e->kind && e->kind != 'v' && !(e->roles & 1u << PLY_INDICES))
        return fail(r, "the %s element has no vertex_indices (or vertex_index) list", e->name);
    r->line = here;
    return 0;
}

static int ply_element(ply *p, char *s)
{
    reader *r = p->r;
    if (ply_end_element(p)) return -1;
    char *name = ply_word(&s);
    long long n;
    if (!name) return fail(r, "missing element name");
    if (parse_int(r, &s, &n, "element count", 0)) return -1;
    if (*skip_blank(s)) return fail(r, "unexpected '%.*s' after the element count", tok_len(skip_blank(s)), skip_blank(s));
    if (n < 0) return fail(r, "negative count %lld of element '%.40s'", n, name);
    if (n > (long long)UINT32_MAX) return fail(r, "count %lld of element '%.40s' is too large", n, name);
    char kind = strcmp(name, "vertex") == 0 ? 'v' : strcmp(name, "face") == 0 ? 'f'
              : strcmp(name, "tristrips") == 0 ? 't' : 0;
    for (size_t i = 0; kind && i < p->elems.n; i++)
        if (((const ply_elem *)p->elems.data)[i].kind == kind) return fail(r, "a second %s element", name);
    /* Every face makes a triangle at least. */
    if (kind == 'f' && (unsigned long long)n > MESH_MAX_TRIS)
        return fail(r, "%lld faces: more than %u triangles", n, (unsigned)MESH_MAX_TRIS);
    ply_elem *e = array_push(r, &p->elems);
    if (!e) return -1;
    memset(e, 0, sizeof *e);
    e->name = name; e->line = r->line; e->count = (unsigned long long)n; e->kind = kind;
    e->first = p->props.n;
    if (kind == 'v') p->nv = e->count;
    return 0;
}

static int ply_property(ply *p, char *s)
{
    reader *r = p->r;
    if (!p->elems.n) return fail(r, "a property before any element");
    ply_elem *e = (ply_elem *)p->elems.data + p->elems.n - 1;
    char *word = ply_word(&s), *count = NULL;
    if (word && strcmp(word, "list") == 0) {
        count = ply_word(&s);
        word = ply_word(&s);
    }
    char *name = ply_word(&s), *extra = ply_word(&s);
    if (!word) return fail(r, "missing property type");
    if (!name) return fail(r, "missing property name");
    if (extra) return fail(r, "unexpected '%.40s' after property '%.40s'", extra, name);
    int type = ply_type_of(word), count_type = count ? ply_type_of(count) : 0;
    if (count && !count_type) return fail(r, "unknown type '%.40s'", count);
    if (!type) return fail(r, "unknown type '%.40s'", word);
    if (count && !ply_is_int(count_type))
        return fail(r, "list '%.40s' has a count of type '%s', not an integer type", name, count);
    int role = PLY_SKIP;
    if (e->kind == 'v' && name[0] >= 'x' && name[0] <= 'z' && !name[1]) {
        role = PLY_X + (name[0] - 'x');
        if (count) return fail(r, "vertex property '%s' is a list, not a number", name);
    } else if ((e->kind == 'f' || e->kind == 't') &&
               (strcmp(name, "vertex_indices") == 0 || strcmp(name, "vertex_index") == 0)) {
        role = PLY_INDICES;
        if (!count) return fail(r, "face property '%s' is a number, not a list of indices", name);
        if (!ply_is_int(type)) return fail(r, "vertex indices of type '%s', not an integer type", word);
    }
    if (role != PLY_SKIP && e->roles & 1u << role)
        return fail(r, role == PLY_INDICES ? "a second vertex index list '%s'" : "a second property '%s'", name);
    ply_prop *q = array_push(r, &p->props);
    if (!q) return -1;
    q->name = name; q->type = (unsigned char)type; q->count_type = (unsigned char)count_type;
    q->role = (unsigned char)role;
    e->roles |= (unsigned char)(1u << role);
    e->nprops++;
    e->size += PLY_TYPE[count ? count_type : type].size + (role == PLY_INDICES ? 3 * PLY_TYPE[type].size : 0);
    e->values += role == PLY_INDICES ? 4 : 1;
    e->lists |= count != NULL;
    return 0;
}

/* From the line after "ply" to the end of the end_header line. */
static int ply_header(ply *p)
{
    reader *r = p->r;
    for (;;) {
        char *s, *key;
        if (ply_header_line(r, &s)) return -1;
        if (!s) return fail_eof(r, "the header has no end_header line", 0, 0);
        if (!(key = ply_word(&s))) continue;   /* a blank line */
        if (strcmp(key, "comment") == 0 || strcmp(key, "obj_info") == 0) continue;
        if (strcmp(key, "format") == 0) {
            char *name = ply_word(&s), *version = ply_word(&s), *extra = ply_word(&s);
            if (p->format) return fail(r, "a second format line");
            if (!name) return fail(r, "missing format");
            if (strcmp(name, "ascii") == 0) p->format = 'a';
            else if (strcmp(name, "binary_little_endian") == 0) p->format = 'b', p->swap = !host_little_endian();
            else if (strcmp(name, "binary_big_endian") == 0) p->format = 'b', p->swap = host_little_endian();
            else return fail(r, "unknown format '%.40s'", name);
            if (!version) return fail(r, "missing format version");
            if (strcmp(version, "1.0") != 0) return fail(r, "unknown PLY version '%.40s' (1.0 is the only one)", version);
            if (extra) return fail(r, "unexpected '%.40s' after the format", extra);
        } else if (strcmp(key, "element") == 0) {
            if (ply_element(p, s)) return -1;
        } else if (strcmp(key, "property") == 0) {
            if (ply_property(p, s)) return -1;
        } else if (strcmp(key, "end_header") == 0) {
            if (*(s = skip_blank(s))) return fail(r, "unexpected '%.*s' after end_header", tok_len(s), s);
            if (ply_end_element(p)) return -1;
            if (!p->format) return fail(r, "the header has no format line");
            for (size_t i = 0; i < p->elems.n; i++)
                if (((const ply_elem *)p->elems.data)[i].kind == 'v') return 0;
            return fail(r, "the header declares no vertex element");
        } else {
            return fail(r, "unknown header line '%.40s'", key);
        }
    }
}

/* One face's (or strip's) list of n indices of the given type is about to be read. */
static int ply_face_start(ply *p, long long n, int type)
{
    if (p->at->kind == 't') {
        p->strip_len = 0;
        /* -1 in an unsigned type is its largest value (an ASCII body may write either). */
        p->restart = PLY_TYPE[type].lo < 0 ? -1 : PLY_TYPE[type].hi;
        return 0;
    }
    if (n < 3) return ply_fail(p, "face with %lld vertices (need at least 3)", n);
    if ((unsigned long long)p->w->faces.n + (unsigned long long)(n - 2) > MESH_MAX_TRIS)
        return ply_fail(p, "more than %u triangles", (unsigned)MESH_MAX_TRIS);
    return 0;
}

/* The next index of a triangle strip (element tristrips, as older scanners wrote
 * them): -1 restarts the strip (in an unsigned type, its largest value), and every
 * index after the first two makes a triangle with the two before it, every second
 * one in the other winding. Triangles with a repeated index, which strips use to
 * join, have no area and are left out. */
static int ply_strip_index(ply *p, long long i)
{
    if (i == -1 || i == p->restart) { p->strip_len = 0; return 0; }
    if (i < 0) return ply_fail(p, "vertex index %lld is negative (only -1, a restart, is allowed)", i);
    if ((unsigned long long)i >= p->nv)
        return ply_fail(p, "vertex index %lld is out of range (%llu vertices)", i, p->nv);
    uint32_t a = p->first, b = p->prev, c = (uint32_t)i;   /* the two before, and this one */
    if (p->strip_len >= 2 && a != b && b != c && a != c) {
        if (p->w->faces.n >= MESH_MAX_TRIS) return ply_fail(p, "more than %u triangles", (unsigned)MESH_MAX_TRIS);
        itri *t = array_push(p->r, &p->w->faces);
        if (!t) return -1;
        int odd = (p->strip_len - 2) % 2 != 0;
        t->v[0] = odd ? b : a; t->v[1] = odd ? a : b; t->v[2] = c;
    }
    p->first = b;
    p->prev = c;
    p->strip_len++;
    return 0;
}

/* Index k of the face: checked against the header's vertex count, which a body that
 * reads to its end has (faces may come before the vertices), and fanned out as in
 * OBJ and OFF: (first, previous, this one). */
static int ply_face_index(ply *p, long long i, long long k)
{
    if (p->at->kind == 't') return ply_strip_index(p, i);
    if (i < 0) return ply_fail(p, "vertex index %lld is negative", i);
    if ((unsigned long long)i >= p->nv)
        return ply_fail(p, "vertex index %lld is out of range (%llu vertices)", i, p->nv);
    if (k == 0) p->first = (uint32_t)i;
    if (k >= 2) {
        itri *t = array_push(p->r, &p->w->faces);
        if (!t) return -1;
        t->v[0] = p->first; t->v[1] = p->prev; t->v[2] = (uint32_t)i;
    }
    p->prev = (uint32_t)i;
    return 0;
}

/* A number token that is read over: it must be a number all the same. */
static int skip_number(reader *r, char **p, const char *prop)
{
    char *s = skip_blank(*p), *end;
    if (!*s) return fail(r, "missing value of property '%.40s'", prop);
    (void)strtod(s, &end);
    if (end == s || (*end && !is_blank((unsigned char)*end)))
        return fail(r, "bad value '%.*s' of property '%.40s'", tok_len(s), s, prop);
    *p = end;
    return 0;
}

/* An integer value of an ASCII body, which must fit its declared type; -1 too where
 * it may restart a strip (restart). */
static int ply_ascii_int(reader *r, char **s, const ply_prop *q, int type, const char *what, int restart,
                         long long *out)
{
    char *at = skip_blank(*s), *end;
    if (!*at) return fail(r, "missing %s of property '%.40s'", what, q->name);
    errno = 0;
    long long n = strtoll(at, &end, 10);
    if (end == at || (*end && !is_blank((unsigned char)*end)))
        return fail(r, "bad %s '%.*s' of property '%.40s'", what, tok_len(at), at, q->name);
    if (errno == ERANGE || ((n < PLY_TYPE[type].lo || n > PLY_TYPE[type].hi) && !(restart && n == -1)))
        return fail(r, "%s '%.*s' of property '%.40s' does not fit its type '%s'", what, tok_len(at), at, q->name,
                    PLY_TYPE[type].name);
    *out = n;
    *s = end;
    return 0;
}

/* One element of an ASCII body: one line (blank lines between them are tolerated).
 * A value of an integer type must be an integer that fits it. */
static int ply_ascii_element(ply *p, const ply_elem *e, vec3 *v)
{
    reader *r = p->r;
    char *s = next_content(r);
    if (!s) return fail(r, "file ends before %.40s %llu of %llu", e->name, p->no, e->count);
    const ply_prop *q = (const ply_prop *)p->props.data + e->first;
    for (size_t j = 0; j < e->nprops; j++, q++) {
        if (!q->count_type) {
            long long n;
            float *c = q->role == PLY_X ? &v->x : q->role == PLY_Y ? &v->y : q->role == PLY_Z ? &v->z : NULL;
            if (ply_is_int(q->type)) {
                if (ply_ascii_int(r, &s, q, q->type, c ? "coordinate" : "value", 0, &n)) return -1;
                if (c) *c = (float)n;
            } else if (c ? parse_float(r, &s, c, "coordinate") : skip_number(r, &s, q->name)) {
                return -1;
            }
            continue;
        }
        long long n;
        if (parse_int(r, &s, &n, "list count", 0)) return -1;
        if (n < 0) return fail(r, "negative list count %lld", n);
        if (n > PLY_TYPE[q->count_type].hi)
            return fail(r, "list count %lld does not fit its type '%s'", n, PLY_TYPE[q->count_type].name);
        if (q->role == PLY_INDICES && ply_face_start(p, n, q->type)) return -1;
        for (long long k = 0; k < n; k++) {
            long long i;
            if (q->role == PLY_SKIP && !ply_is_int(q->type)) { if (skip_number(r, &s, q->name)) return -1; continue; }
            if (ply_ascii_int(r, &s, q, q->type, q->role == PLY_SKIP ? "value" : "vertex index", p->at->kind == 't', &i))
                return -1;
            if (q->role == PLY_INDICES && ply_face_index(p, i, k)) return -1;
        }
    }
    if (*(s = skip_blank(s))) return fail(r, "more values than the %.40s element has properties: '%.*s'",
                                          e->name, tok_len(s), s);
    return 0;
}

/* Are there n more bytes in the binary body? */
static int ply_need(ply *p, unsigned long long n)
{
    if (n <= (unsigned long long)(p->r->end - p->r->next)) return 0;
    return fail(p->r, "file ends inside %.40s %llu of %llu (byte %zu)", p->at->name, p->no, p->at->count, p->start);
}

/* The value of type t at p, whose bytes are known to be there, in the file's byte
 * order: copied byte by byte (no unaligned or type-punned load). */
static long long ply_get_int(const char *p, int t, int swap)
{
    unsigned char b[8];
    unsigned n = PLY_TYPE[t].size;
    for (unsigned i = 0; i < n; i++) b[i] = (unsigned char)p[swap ? n - 1 - i : i];
    int8_t c; int16_t h; uint16_t uh; int32_t i32; uint32_t u32;
    switch (t) {
    case PLY_CHAR: memcpy(&c, b, 1); return c;
    case PLY_UCHAR: return b[0];
    case PLY_SHORT: memcpy(&h, b, 2); return h;
    case PLY_USHORT: memcpy(&uh, b, 2); return uh;
    case PLY_INT: memcpy(&i32, b, 4); return i32;
    default: memcpy(&u32, b, 4); return u32;
    }
}

static double ply_get_real(const char *p, int t, int swap)
{
    if (ply_is_int(t)) return (double)ply_get_int(p, t, swap);
    unsigned char b[8];
    unsigned n = PLY_TYPE[t].size;
    for (unsigned i = 0; i < n; i++) b[i] = (unsigned char)p[swap ? n - 1 - i : i];
    float f; double d;
    if (t == PLY_FLOAT) { memcpy(&f, b, 4); return f; }
    memcpy(&d, b, 8);
    return d;
}

static int ply_binary_element(ply *p, const ply_elem *e, vec3 *v)
{
    reader *r = p->r;
    const ply_prop *q = (const ply_prop *)p->props.data + e->first;
    for (size_t j = 0; j < e->nprops; j++, q++) {
        if (!q->count_type) {
            unsigned size = PLY_TYPE[q->type].size;
            if (ply_need(p, size)) return -1;
            if (q->role != PLY_SKIP) {
                double d = ply_get_real(r->next, q->type, p->swap);
                if (double_to_float(d, q->role == PLY_X ? &v->x : q->role == PLY_Y ? &v->y : &v->z))
                    return ply_fail(p, "coordinate %g is not a finite float", d);
            }
            r->next += size;
            continue;
        }
        unsigned size = PLY_TYPE[q->type].size;
        if (ply_need(p, PLY_TYPE[q->count_type].size)) return -1;
        long long n = ply_get_int(r->next, q->count_type, p->swap);
        r->next += PLY_TYPE[q->count_type].size;
        if (n < 0) return ply_fail(p, "negative list count %lld", n);
        if (ply_need(p, (unsigned long long)n * size)) return -1;   /* n < 2^32: no overflow */
        if (q->role == PLY_SKIP) { r->next += (size_t)n * size; continue; }
        if (ply_face_start(p, n, q->type)) return -1;
        for (long long k = 0; k < n; k++, r->next += size)
            if (ply_face_index(p, ply_get_int(r->next, q->type, p->swap), k)) return -1;
    }
    return 0;
}

static int ply_body(ply *p)
{
    reader *r = p->r;
    work *w = p->w;
    if (p->format == 'a') {
        r->hash_is_data = 1;   /* PLY has no comments in its body */
        const char *bad = check_text(r, r->next, r->line + 1);
        if (bad)
            return *bad == 0 ? fail(r, "binary data (NUL byte) in an ASCII body")
                             : fail(r, "binary data (control byte 0x%02x) in an ASCII body", (unsigned char)*bad);
    } else {
        r->line = 0;   /* no lines from here on */
    }
    for (size_t i = 0; i < p->elems.n; i++) {
        const ply_elem *e = (const ply_elem *)p->elems.data + i;
        p->at = e;
        if (e->nprops == 0 || e->count == 0) continue;   /* takes no bytes */
        /* The header only hints at the sizes: no reservation beyond what the bytes
         * left could hold (an ASCII value takes two bytes at least, with its blank). */
        size_t left = (size_t)(r->end - r->next);
        unsigned long long least = p->format == 'a' ? 2 * (unsigned long long)e->values : e->size;
        size_t most = (size_t)(left / least + 1);
        if (e->kind == 'v' && array_reserve(r, &w->verts, e->count < most ? (size_t)e->count : most)) return -1;
        if (e->kind == 'f' && array_reserve(r, &w->faces, e->count < most ? (size_t)e->count : most)) return -1;
        if (p->format == 'b' && !e->kind && !e->lists) {
            /* Skipped whole, being of a fixed size; the error names the first element
             * the bytes left cannot hold. */
            unsigned long long whole = left / e->size;
            if (e->count > whole) {
                p->no = whole + 1;
                r->next += (size_t)(whole * e->size);
                p->start = (size_t)(r->next - r->buf);
                return ply_need(p, e->size);
            }
            r->next += (size_t)(e->count * e->size);
            continue;
        }
        for (p->no = 1; p->no <= e->count; p->no++) {
            vec3 scratch, *v = &scratch;
            if (e->kind == 'v' && !(v = array_push(r, &w->verts))) return -1;
            p->start = (size_t)(r->next - r->buf);
            if (p->format == 'a' ? ply_ascii_element(p, e, v) : ply_binary_element(p, e, v)) return -1;
        }
    }
    if (p->format == 'a' && next_content(r))
        return fail(r, "more data after the last element the header declares");
    if (p->format == 'b' && r->next < r->end)
        return fail(r, "data after the last element (%zu bytes): the header's counts or types must be wrong",
                    (size_t)(r->end - r->next));
    return faces_to_tris(r, w);
}

static int parse_ply(reader *r, work *w)
{
    ply p;
    memset(&p, 0, sizeof p);
    p.r = r; p.w = w;
    p.elems.elem = sizeof(ply_elem);
    p.props.elem = sizeof(ply_prop);
    /* The magic line: "ply", then LF or CRLF. */
    char *c = r->buf + 3;
    while (c < r->end && *c != '\n' && is_blank((unsigned char)*c)) c++;
    r->line = 1;
    int rc;
    if (r->end - r->buf < 3 || memcmp(r->buf, "ply", 3) != 0 || (c < r->end && *c != '\n'))
        rc = fail(r, "not a PLY file (its first line must be 'ply')");
    else {
        r->next = c < r->end ? c + 1 : c;
        rc = ply_header(&p) || ply_body(&p) ? -1 : 0;
    }
    free(p.elems.data);
    free(p.props.data);
    return rc;
}

/* Read, parse, and only then hand the triangles over to *m. *parse_failed (when
 * given) tells whether it was the parse that failed, rather than reading the file.
 * binary: the file may have a binary body (PLY), which its parser checks itself. */
static int load(const char *path, mesh *m, char *err, size_t errlen, int (*parse)(reader *, work *),
                int *parse_failed, int binary)
{
    reader r;
    work w = { { NULL, 0, 0, sizeof(tri) }, { NULL, 0, 0, sizeof(vec3) },
               { NULL, 0, 0, sizeof(itri) }, { NULL, 0, 0, sizeof(fref) } };
    memset(m, 0, sizeof *m);
    if (err && errlen) err[0] = '\0';
    int rc = binary ? read_file(&r, path, err, errlen, "ply") : open_reader(&r, path, err, errlen);
    if (parse_failed) *parse_failed = 0;
    if (rc == 0 && (rc = parse(&r, &w)) != 0 && parse_failed) *parse_failed = 1;
    if (rc == 0 && w.tris.n > 0) {
        tri *t = realloc(w.tris.data, w.tris.n * sizeof *t);   /* give back the slack */
        if (t) w.tris.data = t;
        m->centroids = malloc(w.tris.n * sizeof *m->centroids);
        if (m->centroids) {
            m->tris = w.tris.data;
            m->count = (uint32_t)w.tris.n;
            w.tris.data = NULL;
            mesh_update_centroids(m);
        } else {
            r.line = 0;
            rc = fail(&r, "out of memory");
        }
    }
    free(r.buf);
    free(w.tris.data); free(w.verts.data); free(w.faces.data); free(w.fwd.data);
    return rc;
}

int mesh_load_obj(const char *path, mesh *m, char *err, size_t errlen) { return load(path, m, err, errlen, parse_obj, NULL, 0); }
/* One vertex or face per line first. When that layout does not parse, the free-form
 * one; if that fails too, the first attempt's error is reported (the free form's
 * own messages are never shown). The usual layout is far the likelier intent, and
 * its error names the line where a damaged line-layout file goes wrong, where the
 * free form may run on past it. */
int mesh_load_off(const char *path, mesh *m, char *err, size_t errlen)
{
    int parse_failed;
    if (load(path, m, err, errlen, parse_off_lines, &parse_failed, 0) == 0) return 0;
    if (!parse_failed || load(path, m, NULL, 0, parse_off_free, NULL, 0) != 0) return -1;
    if (err && errlen) err[0] = '\0';
    return 0;
}
int mesh_load_tri(const char *path, mesh *m, char *err, size_t errlen) { return load(path, m, err, errlen, parse_tri, NULL, 0); }
int mesh_load_ply(const char *path, mesh *m, char *err, size_t errlen) { return load(path, m, err, errlen, parse_ply, NULL, 1); }

/* Does path end in ".ext", ignoring case? */
static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), e = strlen(ext);
    if (n <= e || path[n - e - 1] != '.') return 0;
    for (size_t i = 0; i < e; i++)
        if (tolower((unsigned char)path[n - e + i]) != ext[i]) return 0;
    return 1;
}

int mesh_load(const char *path, mesh *m, char *err, size_t errlen)
{
    if (has_ext(path, "obj")) return mesh_load_obj(path, m, err, errlen);
    if (has_ext(path, "off")) return mesh_load_off(path, m, err, errlen);
    if (has_ext(path, "tri")) return mesh_load_tri(path, m, err, errlen);
    if (has_ext(path, "ply")) return mesh_load_ply(path, m, err, errlen);
    memset(m, 0, sizeof *m);
    if (err && errlen) snprintf(err, errlen, "%s: unknown mesh format (expected .obj, .off, .ply or .tri)", path);
    return -1;
}
