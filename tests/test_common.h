/* test_common.h - the test cases of the test_common suite, one per part of common/. */
#ifndef PBVH_TEST_COMMON_H
#define PBVH_TEST_COMMON_H

#include "test_util.h"

TCase *tcase_math(void);        /* test_common.c: vec3 and aabb */
TCase *tcase_loaders(void);     /* test_common_loaders.c: OBJ, OFF, .tri, bad input */
TCase *tcase_scene(void);       /* test_common_scene.c: scene files, built-ins */
TCase *tcase_intersect(void);   /* test_common_intersect.c: triangle and slab tests */
TCase *tcase_bvh(void);         /* test_common_bvh.c: validate, metrics, traversal */
TCase *tcase_display(void);     /* test_common_display.c: OpenGL offscreen and window, raster check */
TCase *tcase_driver(void);      /* test_common_driver.c: lesson_main end to end */

#endif
