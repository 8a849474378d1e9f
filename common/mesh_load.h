/* mesh_load.h - what the loaders share (mesh_load.c, mesh_load_ply.c, and scene.c
 * for .scene files): the reader over a whole file in memory, growing arrays, and the
 * number parsers, so that every format rejects bad input the same way and names
 * FILE:LINE alike. Private to the loaders; the rest of the program includes mesh.h. */
#ifndef PBVH_MESH_LOAD_H
#define PBVH_MESH_LOAD_H

#include <stddef.h>
#include <stdint.h>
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

/* Scratch space of one load, freed by load() whatever happens. */
typedef struct {
    array tris, verts, faces, fwd;
    int off_faces;            /* OFF: the vertices were read, the faces are next */
} work;
typedef struct { uint32_t v[3]; } itri;                     /* OBJ triangle, 0-based */
typedef struct { unsigned long long idx; long line; } fref; /* OBJ forward reference */

/* Write "FILE:LINE: " (or "FILE: " when r->line is 0) and the message to r->err;
 * returns -1. */
int load_fail(reader *r, const char *fmt, ...);
/* load_fail at the end of the file: the error belongs to its last line. */
int load_fail_eof(reader *r, const char *fmt, long long a, long long b);
/* Room for `want` items; -1 (with the message) when out of memory. */
int load_array_reserve(reader *r, array *a, size_t want);
/* Room for one more item; NULL (with the message) when out of memory. */
void *load_array_push(reader *r, array *a);
/* Make [from, r->end) text for the line parsers; the first control byte, or NULL. */
char *load_check_text(reader *r, char *from, long line);
/* A whole text file into *r (free r->buf afterwards, whatever the result): every
 * line end (LF, CRLF or CR) made an LF, a UTF-8 BOM skipped, binary data (NUL or
 * another control byte) refused with its line. */
int load_open_text(reader *r, const char *path, char *err, size_t errlen);
/* The next line that is not blank or a comment, from its first token; NULL at end. */
char *load_next_content(reader *r);
/* One finite float, a whole token, at *p; advances past it. */
int load_parse_float(reader *r, char **p, float *out, const char *what);
/* A double to float: 0 when finite in float (a value just above FLT_MAX rounds to it). */
int load_double_to_float(double d, float *out);
/* One integer at *p (slash: it may end at a '/', as in OBJ's v/vt/vn). */
int load_parse_int(reader *r, char **p, long long *out, const char *what, int slash);
/* The triangles of w->faces (indices checked) from w->verts, into w->tris. */
int load_faces_to_tris(reader *r, work *w);
/* The PLY parser (mesh_load_ply.c). */
int load_parse_ply(reader *r, work *w);

static inline int is_blank(int c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
static inline char *skip_blank(char *s) { while (is_blank((unsigned char)*s)) s++; return s; }
/* Length of the token at s, capped so a message quoting it stays short. */
static inline int tok_len(const char *s)
{
    int n = 0;
    while (s[n] && !is_blank((unsigned char)s[n]) && n < 40) n++;
    return n;
}

#endif
