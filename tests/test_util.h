/* test_util.h - what every check suite shares. */
#ifndef PBVH_TEST_UTIL_H
#define PBVH_TEST_UTIL_H

#include <check.h>
#include <stddef.h>

/* Run a suite with the verbosity from CK_VERBOSITY (default: normal) and return
 * the process exit status: 0 when every test passed. */
int run_suite(Suite *s);
/* Write `len` bytes to a fresh file named `name` in a private temporary folder and
 * return its path (static storage, valid until the next call). */
const char *write_temp_file(const char *name, const char *data, size_t len);
/* The same for a NUL-terminated text. */
const char *write_temp_text(const char *name, const char *text);



#include "common/bvh.h"
#include "common/mesh.h"

/* Shoot `nrays` seeded random rays (origins in the mesh's box grown by half its size,
 * uniform directions; a quarter of them aimed at random triangles' centroids) plus a
 * 32x24 camera view through the tree and through brute force; return how many
 * closest hits differ (triangle or t), for the given triangle test. Any-hit queries
 * are checked too: bvh_occluded must agree with whether brute force hits. */
unsigned long bvh_differ_from_brute(const bvh *b, const mesh *m, tri_test test, int nrays, unsigned seed);
/* The same for one ray: 0 when the closest hit (triangle and t) and the any-hit
 * answer are brute force's, else how many of the two are not. */
unsigned long ray_unlike_brute(const bvh *b, const mesh *m, tri_test test, ray r);
/* A tree without a builder: every node of more than max_leaf triangles is split in
 * halves by index (bvh_split_node), children after their parent, so one pass in
 * node order reaches them all. b must come from bvh_init. */
void split_halves(bvh *b, const mesh *m, uint32_t max_leaf);
/* What mesh.centroids[i] must be, written out apart from mesh.c: the centre of the
 * triangle's bounding box, halved in double. */
vec3 expected_centroid(const tri *t);
/* n copies of one triangle whose box's area is not a power of two, so that areas
 * times counts round (unlike identical:N's): (3.04, 8.7, 2.18), (1.29, 3.43, 6.74),
 * (8.9, 2.48, 1.9), a case a review found. Returns what mesh_alloc returns. */
int copies_of_one_triangle(mesh *m, uint32_t n);
/* The triangles under a node, tri_idx[*first .. *first + *count - 1]: a leaf's
 * range, or its children's together (a split keeps the left child's triangles
 * first; checked). */
void subtree_range(const bvh *b, uint32_t node, uint32_t *first, uint32_t *count);
#endif
