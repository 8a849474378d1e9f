/* mesh_load_ply.c - the PLY loader, on the reader of mesh_load.h.
 *
 * PLY (ascii, binary_little_endian, binary_big_endian 1.0): the header's lines end
 * in LF or CRLF, and a binary body starts right after end_header's. The vertex
 * element needs scalar x, y, z (any type); the face element a list named
 * vertex_indices or vertex_index of an integer type, and so does a tristrips
 * element (triangle strips, -1 a restart); every other property and element is
 * skipped, and elements may come in any order (indices are checked
 * against the header's vertex count, which a body that reads to its end has).
 * A file without a vertex element is refused; one without faces is an empty mesh.
 * An ASCII body has one element per line (blank lines tolerated), and a value of
 * an integer type must be an integer that fits it. Anything after
 * the last element is an error, in binary too: it means the header is wrong.
 * Errors in a binary body, which has no lines, name the element, its number and
 * the byte where it starts ("FILE: face 17 of 200 (byte 1234): reason"). Binary
 * values are copied byte by byte in the file's order, whatever this machine's. */

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "mesh_load.h"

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

/* load_fail() in a PLY body. An ASCII body has lines; a binary one has none, so the
 * message names the element, its number and the byte where it starts. */
static int ply_fail(ply *p, const char *fmt, ...)
{
    char why[300];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, sizeof why, fmt, ap);
    va_end(ap);
    if (p->format == 'a') return load_fail(p->r, "%s", why);
    return load_fail(p->r, "%.40s %llu of %llu (byte %zu): %s", p->at->name, p->no, p->at->count, p->start, why);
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
            return u == 0 ? load_fail(r, "binary data (NUL byte) in the header, before any end_header line")
                          : load_fail(r, "binary data (control byte 0x%02x) in the header, before any end_header line", u);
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
    if (e->count == 0) return 0;        /* none of them to read: nothing is missing */
    reader *r = p->r;
    long here = r->line;
    r->line = e->line;
    if (e->kind == 'v')
        for (int k = PLY_X; k <= PLY_Z; k++)
            if (!(e->roles & 1u << k)) return load_fail(r, "the vertex element has no property '%c'", "xyz"[k - PLY_X]);
    if (e->kind && e->kind != 'v' && !(e->roles & 1u << PLY_INDICES))
        return load_fail(r, "the %s element has no vertex_indices (or vertex_index) list", e->name);
    r->line = here;
    return 0;
}

static int ply_element(ply *p, char *s)
{
    reader *r = p->r;
    if (ply_end_element(p)) return -1;
    char *name = ply_word(&s);
    long long n;
    if (!name) return load_fail(r, "missing element name");
    if (load_parse_int(r, &s, &n, "element count", 0)) return -1;
    if (*skip_blank(s)) return load_fail(r, "unexpected '%.*s' after the element count", tok_len(skip_blank(s)), skip_blank(s));
    if (n < 0) return load_fail(r, "negative count %lld of element '%.40s'", n, name);
    if (n > (long long)UINT32_MAX) return load_fail(r, "count %lld of element '%.40s' is too large", n, name);
    char kind = strcmp(name, "vertex") == 0 ? 'v' : strcmp(name, "face") == 0 ? 'f'
              : strcmp(name, "tristrips") == 0 ? 't' : 0;
    for (size_t i = 0; kind && i < p->elems.n; i++)
        if (((const ply_elem *)p->elems.data)[i].kind == kind) return load_fail(r, "a second %s element", name);
    /* Every face makes a triangle at least. */
    if (kind == 'f' && (unsigned long long)n > MESH_MAX_TRIS)
        return load_fail(r, "%lld faces: more than %u triangles", n, (unsigned)MESH_MAX_TRIS);
    ply_elem *e = load_array_push(r, &p->elems);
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
    if (!p->elems.n) return load_fail(r, "a property before any element");
    ply_elem *e = (ply_elem *)p->elems.data + p->elems.n - 1;
    char *word = ply_word(&s), *count = NULL;
    if (word && strcmp(word, "list") == 0) {
        count = ply_word(&s);
        word = ply_word(&s);
    }
    char *name = ply_word(&s), *extra = ply_word(&s);
    if (!word) return load_fail(r, "missing property type");
    if (!name) return load_fail(r, "missing property name");
    if (extra) return load_fail(r, "unexpected '%.40s' after property '%.40s'", extra, name);
    int type = ply_type_of(word), count_type = count ? ply_type_of(count) : 0;
    if (count && !count_type) return load_fail(r, "unknown type '%.40s'", count);
    if (!type) return load_fail(r, "unknown type '%.40s'", word);
    if (count && !ply_is_int(count_type))
        return load_fail(r, "list '%.40s' has a count of type '%s', not an integer type", name, count);
    int role = PLY_SKIP;
    if (e->kind == 'v' && name[0] >= 'x' && name[0] <= 'z' && !name[1]) {
        role = PLY_X + (name[0] - 'x');
        if (count) return load_fail(r, "vertex property '%s' is a list, not a number", name);
    } else if ((e->kind == 'f' || e->kind == 't') &&
               (strcmp(name, "vertex_indices") == 0 || strcmp(name, "vertex_index") == 0)) {
        role = PLY_INDICES;
        if (!count) return load_fail(r, "face property '%s' is a number, not a list of indices", name);
        if (!ply_is_int(type)) return load_fail(r, "vertex indices of type '%s', not an integer type", word);
    }
    if (role != PLY_SKIP && e->roles & 1u << role)
        return load_fail(r, role == PLY_INDICES ? "a second vertex index list '%s'" : "a second property '%s'", name);
    ply_prop *q = load_array_push(r, &p->props);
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
        if (!s) return load_fail_eof(r, "the header has no end_header line", 0, 0);
        if (!(key = ply_word(&s))) continue;   /* a blank line */
        if (strcmp(key, "comment") == 0 || strcmp(key, "obj_info") == 0) continue;
        if (strcmp(key, "format") == 0) {
            char *name = ply_word(&s), *version = ply_word(&s), *extra = ply_word(&s);
            if (p->format) return load_fail(r, "a second format line");
            if (!name) return load_fail(r, "missing format");
            if (strcmp(name, "ascii") == 0) p->format = 'a';
            else if (strcmp(name, "binary_little_endian") == 0) p->format = 'b', p->swap = !host_little_endian();
            else if (strcmp(name, "binary_big_endian") == 0) p->format = 'b', p->swap = host_little_endian();
            else return load_fail(r, "unknown format '%.40s'", name);
            if (!version) return load_fail(r, "missing format version");
            if (strcmp(version, "1.0") != 0) return load_fail(r, "unknown PLY version '%.40s' (1.0 is the only one)", version);
            if (extra) return load_fail(r, "unexpected '%.40s' after the format", extra);
        } else if (strcmp(key, "element") == 0) {
            if (ply_element(p, s)) return -1;
        } else if (strcmp(key, "property") == 0) {
            if (ply_property(p, s)) return -1;
        } else if (strcmp(key, "end_header") == 0) {
            if (*(s = skip_blank(s))) return load_fail(r, "unexpected '%.*s' after end_header", tok_len(s), s);
            if (ply_end_element(p)) return -1;
            if (!p->format) return load_fail(r, "the header has no format line");
            for (size_t i = 0; i < p->elems.n; i++)
                if (((const ply_elem *)p->elems.data)[i].kind == 'v') return 0;
            return load_fail(r, "the header declares no vertex element");
        } else {
            return load_fail(r, "unknown header line '%.40s'", key);
        }
    }
}

/* One face's (or strip's) list of n indices of the given type is about to be read. */
static int ply_face_start(ply *p, long long n, int type)
{
    if (p->at->kind == 't') {
        p->strip_len = 0;
        /* -1 in an unsigned type is its largest value (an ASCII body may write either),
         * so a strip of ushort indices cannot name vertex 65535, nor one of uchar
         * vertex 255: writers put -1 there, and it reads as a restart. */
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
        itri *t = load_array_push(p->r, &p->w->faces);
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
        itri *t = load_array_push(p->r, &p->w->faces);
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
    if (!*s) return load_fail(r, "missing value of property '%.40s'", prop);
    (void)strtod(s, &end);
    if (end == s || (*end && !is_blank((unsigned char)*end)))
        return load_fail(r, "bad value '%.*s' of property '%.40s'", tok_len(s), s, prop);
    *p = end;
    return 0;
}

/* An integer value of an ASCII body, which must fit its declared type; -1 too where
 * it may restart a strip (restart). */
static int ply_ascii_int(reader *r, char **s, const ply_prop *q, int type, const char *what, int restart,
                         long long *out)
{
    char *at = skip_blank(*s), *end;
    if (!*at) return load_fail(r, "missing %s of property '%.40s'", what, q->name);
    errno = 0;
    long long n = strtoll(at, &end, 10);
    if (end == at || (*end && !is_blank((unsigned char)*end)))
        return load_fail(r, "bad %s '%.*s' of property '%.40s'", what, tok_len(at), at, q->name);
    if (errno == ERANGE || ((n < PLY_TYPE[type].lo || n > PLY_TYPE[type].hi) && !(restart && n == -1)))
        return load_fail(r, "%s '%.*s' of property '%.40s' does not fit its type '%s'", what, tok_len(at), at, q->name,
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
    char *s = load_next_content(r);
    if (!s) return load_fail(r, "file ends before %.40s %llu of %llu", e->name, p->no, e->count);
    const ply_prop *q = (const ply_prop *)p->props.data + e->first;
    for (size_t j = 0; j < e->nprops; j++, q++) {
        if (!q->count_type) {
            long long n;
            float *c = q->role == PLY_X ? &v->x : q->role == PLY_Y ? &v->y : q->role == PLY_Z ? &v->z : NULL;
            if (ply_is_int(q->type)) {
                if (ply_ascii_int(r, &s, q, q->type, c ? "coordinate" : "value", 0, &n)) return -1;
                if (c) *c = (float)n;
            } else if (c ? load_parse_float(r, &s, c, "coordinate") : skip_number(r, &s, q->name)) {
                return -1;
            }
            continue;
        }
        long long n;
        if (load_parse_int(r, &s, &n, "list count", 0)) return -1;
        if (n < 0) return load_fail(r, "negative list count %lld", n);
        if (n > PLY_TYPE[q->count_type].hi)
            return load_fail(r, "list count %lld does not fit its type '%s'", n, PLY_TYPE[q->count_type].name);
        if (q->role == PLY_INDICES && ply_face_start(p, n, q->type)) return -1;
        for (long long k = 0; k < n; k++) {
            long long i;
            if (q->role == PLY_SKIP && !ply_is_int(q->type)) { if (skip_number(r, &s, q->name)) return -1; continue; }
            if (ply_ascii_int(r, &s, q, q->type, q->role == PLY_SKIP ? "value" : "vertex index", p->at->kind == 't', &i))
                return -1;
            if (q->role == PLY_INDICES && ply_face_index(p, i, k)) return -1;
        }
    }
    if (*(s = skip_blank(s))) return load_fail(r, "more values than the %.40s element has properties: '%.*s'",
                                          e->name, tok_len(s), s);
    return 0;
}

/* Are there n more bytes in the binary body? */
static int ply_need(ply *p, unsigned long long n)
{
    if (n <= (unsigned long long)(p->r->end - p->r->next)) return 0;
    return load_fail(p->r, "file ends inside %.40s %llu of %llu (byte %zu)", p->at->name, p->no, p->at->count, p->start);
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
                if (load_double_to_float(d, q->role == PLY_X ? &v->x : q->role == PLY_Y ? &v->y : &v->z))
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
        const char *bad = load_check_text(r, r->next, r->line + 1);
        if (bad)
            return *bad == 0 ? load_fail(r, "binary data (NUL byte) in an ASCII body")
                             : load_fail(r, "binary data (control byte 0x%02x) in an ASCII body", (unsigned char)*bad);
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
        if (e->kind == 'v' && load_array_reserve(r, &w->verts, e->count < most ? (size_t)e->count : most)) return -1;
        if (e->kind == 'f' && load_array_reserve(r, &w->faces, e->count < most ? (size_t)e->count : most)) return -1;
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
            if (e->kind == 'v' && !(v = load_array_push(r, &w->verts))) return -1;
            p->start = (size_t)(r->next - r->buf);
            if (p->format == 'a' ? ply_ascii_element(p, e, v) : ply_binary_element(p, e, v)) return -1;
        }
    }
    if (p->format == 'a' && load_next_content(r))
        return load_fail(r, "more data after the last element the header declares");
    /* Up to two bytes of line end or blanks after the binary data (a final LF or
     * CRLF that a tool or an editor added) are let through; more than that means
     * the header's counts or types do not match the data. */
    if (p->format == 'b' && r->next < r->end) {
        size_t extra = (size_t)(r->end - r->next), white = 0;
        while (white < extra && white < 2 && (r->next[white] == '\n' || is_blank((unsigned char)r->next[white])))
            white++;
        if (white < extra)
            return load_fail(r, "data after the last element (%zu bytes): the header's counts or types must be wrong",
                             extra);
    }
    return load_faces_to_tris(r, w);
}

int load_parse_ply(reader *r, work *w)
{
    ply p;
    memset(&p, 0, sizeof p);
    p.r = r; p.w = w;
    p.elems.elem = sizeof(ply_elem);
    p.props.elem = sizeof(ply_prop);
    /* The magic line: "ply", then LF or CRLF. The file must begin with those bytes,
     * so a byte order mark is refused (unlike in the text formats), but by name. */
    char *c = r->buf + 3, *cr = c;
    while (c < r->end && *c != '\n' && is_blank((unsigned char)*c)) c++;
    while (cr < r->end && *cr == '\r') cr++;       /* "ply\r\r\n" is CRLF with a CR added */
    r->line = 1;
    int rc;
    if (r->end - r->buf >= 3 && memcmp(r->buf, "\xEF\xBB\xBF", 3) == 0)
        rc = load_fail(r, "not a PLY file: a UTF-8 byte order mark comes before 'ply' (remove it)");
    else if (r->end - r->buf >= 5 && memcmp(r->buf, "ply\r", 4) == 0 && cr < r->end && *cr != '\n')
        rc = load_fail(r, "PLY header lines must end in LF or CRLF; this file's end in CR alone");
    else if (r->end - r->buf < 3 || memcmp(r->buf, "ply", 3) != 0 || (c < r->end && *c != '\n'))
        rc = load_fail(r, "not a PLY file (its first line must be 'ply')");
    else {
        r->next = c < r->end ? c + 1 : c;
        rc = ply_header(&p) || ply_body(&p) ? -1 : 0;
    }
    free(p.elems.data);
    free(p.props.data);
    return rc;
}
