/* stiff.h - the stiff and extreme cases (issue 6): a registry of builders and a
 * registry of cases, shared by the check suite (test_stiff.c, `make test`) and the
 * table program (stiff_main.c, build/stiff).
 *
 * A case makes a mesh and a set of rays, and says what it expects: that every
 * builder refuses the mesh, that certain rays must hit (watertightness) or must
 * miss, that certain triangles are never hit, that a ray gives the same answer as
 * its twin (+0 against -0), bounds on depth and on the nodes a ray visits, and
 * checks of its own on each tree (check_tree). Every case is run against every
 * builder, closest hit and any hit, with both triangle tests, and every answer is
 * compared with brute force over all triangles using the same test.
 *
 * Adding a lesson's builder or case is one line in stiff_cases.c: an entry in
 * stiff_builders[] or stiff_cases[] (and the #include of the lesson's header). */
#ifndef PBVH_TESTS_STIFF_H
#define PBVH_TESTS_STIFF_H

#include <stddef.h>
#include <stdint.h>
#include "common/bvh.h"
#include "common/mesh.h"

/* --- Builders ------------------------------------------------------------------ */

/* The driver's lesson_variant with flags. build() fills b (bvh_init has NOT been
 * called) and returns 0, or -1 with a message in err. */
typedef struct {
    const char *name;
    int (*build)(bvh *b, const mesh *m, const void *opts, char *err, size_t errlen);
    const void *opts;
    unsigned flags;          /* STIFF_BINNED: a binned builder (lesson 04 and later) */
} stiff_builder;

#define STIFF_BINNED 1u

extern const stiff_builder stiff_builders[];    /* terminated by { NULL } */
/* The builder the table program times: lesson 03's SAH-terminated sweep. */
const stiff_builder *stiff_best_builder(void);

/* --- Cases ---------------------------------------------------------------------- */

/* What a ray must do, besides agreeing with brute force. */
#define STIFF_MUST_HIT   1u  /* with TRI_WATERTIGHT: hits (an exact shared edge, a closed mesh) */
#define STIFF_MUST_MISS  2u  /* with either test: hits nothing (a ray lying in the plane) */
#define STIFF_TWIN       4u  /* same answer as the ray before it (the same ray with -0 for +0) */

typedef struct { vec3 o, d; unsigned flags; } stiff_ray;

/* One variant of a case: what make() fills in. */
typedef struct {
    char label[64];          /* the variant, e.g. "offset 1e7" */
    mesh m;
    stiff_ray *rays;
    uint32_t nrays, cap;
    uint8_t *never_hit;      /* per triangle, or NULL: 1 = no ray may hit it (zero area) */
    int refuse;              /* every builder must refuse the mesh: -1, a message, nothing allocated */
    int may_refuse;          /* a builder may refuse it (the same way) or build a correct tree */
    uint32_t max_depth;      /* 0: no bound */
    uint32_t min_depth;      /* 0: none; else the deepest builder's tree is at least this deep */
    double max_visit_frac;   /* 0: none; else no ray visits more than this fraction of the nodes */
} stiff_input;

typedef struct stiff_case stiff_case;
struct stiff_case {
    const char *name;        /* a word, e.g. "identical" */
    const char *expect;      /* one line: the behaviour checked */
    int variants;            /* make() is called with variant = 0 .. variants-1 */
    unsigned builders;       /* 0: every builder; STIFF_BINNED: only binned ones */
    /* Fill in (zeroed on entry); 0, or -1 when out of memory. */
    int (*make)(stiff_input *in, int variant);
    /* Extra checks of one builder's tree of this input, NULL for none. Return 0, or
     * -1 with the first problem in msg. */
    int (*check_tree)(const stiff_input *in, const stiff_builder *B, const bvh *b, char *msg, size_t len);
};

extern const stiff_case stiff_cases[];          /* terminated by { NULL } */
int stiff_case_count(void);
const stiff_case *stiff_find_case(const char *name);

/* Append a ray; 0 or -1 (out of memory). */
int stiff_add_ray(stiff_input *in, vec3 o, vec3 d, unsigned flags);
void stiff_input_free(stiff_input *in);

/* --- Running -------------------------------------------------------------------- */

/* What one builder's tree did with one triangle test over an input's rays. */
typedef struct {
    uint64_t differ;         /* closest hit (prim or t) or any hit unlike brute force */
    uint64_t leaks;          /* STIFF_MUST_HIT rays that missed (counted for both tests) */
    uint64_t must_miss_hit;  /* STIFF_MUST_MISS rays that hit */
    uint64_t never_hit_hit;  /* hits on triangles marked never_hit */
    uint64_t twin_differ;    /* STIFF_TWIN rays unlike their twin */
    uint64_t max_visited;    /* most nodes one ray visited (closest or any hit) */
    uint64_t visit_over;     /* rays over the input's max_visit_frac */
    /* Triangle-test failures (common/ray.c had both until a2f2bd2 and 14c6f58),
     * counted apart from differ so that the cause shows: */
    uint64_t off_triangle;   /* differences explained by an accepted hit off its triangle */
    uint64_t bad_uv;         /* hits with a NaN or infinite barycentric */
    char first[768];         /* the first problem found, with the ray */
} stiff_tally;

/* Is hit h of ray (o, d) off its triangle: its point o + t d (in double) outside the
 * triangle's box on some axis k by more than 2^-22 |t d_k|, four times what the
 * rounding of t can explain? A float triangle test that accepts such a point has accepted a
 * ray that misses; the slab test, more accurate, then culls the box, and traversal
 * and brute force disagree. */
int stiff_off_triangle(const mesh *m, vec3 o, vec3 d, const hit *h);

/* Brute force with the same test for every ray: out[i], closest hit from tmax = inf. */
void stiff_brute(const stiff_input *in, tri_test test, hit *out);
/* Trace every ray through b (closest and any hit) and compare with brute (from
 * stiff_brute with the same test). Fills t; returns the number of problems: differ
 * + must_miss_hit + never_hit_hit + twin_differ + visit_over + (with TRI_WATERTIGHT)
 * leaks + off_triangle + bad_uv. Moller-Trumbore's leaks are counted, not failures. A difference from brute force where either answer is off its
 * triangle counts as off_triangle, not differ. */
uint64_t stiff_check_rays(const stiff_input *in, const bvh *b, tri_test test, const hit *brute, stiff_tally *t);
/* Build in with B and check the tree: validate, finite boxes and SAH, depth bound,
 * or for refuse inputs the refusal. Returns 0 when b holds a good tree, 1 when the
 * builder refused as the input requires or allows (b is empty, msg has its
 * message), or -1 with the problem in msg (b is freed). */
int stiff_build_checked(const stiff_input *in, const stiff_builder *B, bvh *b, char *msg, size_t len);
/* Does builder B take part in case c? */
int stiff_case_uses(const stiff_case *c, const stiff_builder *B);

#endif
