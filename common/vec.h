/* vec.h - float 3-vectors and axis-aligned bounding boxes (AABBs).
 * Everything is static inline: these run in the innermost loops of builders. */
#ifndef PBVH_VEC_H
#define PBVH_VEC_H

#include <float.h>
#include <math.h>

/* The error bounds of the box and triangle tests (ray.c) count one float rounding
 * per operation, and the slab test relies on NaN and infinity behaving as IEEE 754
 * says. Arithmetic carried in a wider format (x87, FLT_EVAL_METHOD 2) rounds twice
 * and leaks rays; -ffast-math drops NaNs and reorders sums. Refuse to build on
 * either rather than trace wrong pictures without a word. (16, from half-precision
 * extensions in GNU modes, evaluates float as float, as 0 does.) */
#if !defined(FLT_EVAL_METHOD) || (FLT_EVAL_METHOD != 0 && FLT_EVAL_METHOD != 16)
#error "float arithmetic must round to float at every operation (FLT_EVAL_METHOD 0): the Makefile asks for -msse2 -mfpmath=sse where the compiler defaults to x87, so CFLAGS must not ask for x87; outside the Makefile, add those two flags"
#endif
/* -ffast-math and the parts of it that gcc and clang name in macros of their own:
 * finite math only (NaN and inf assumed away: NaN coordinates then loaded), and
 * reassociation, reciprocals and signed zeros (the slab test's -0 and the bounds). */
#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__) || \
    defined(__ASSOCIATIVE_MATH__) || defined(__RECIPROCAL_MATH__) || defined(__NO_SIGNED_ZEROS__)
#error "-ffast-math (or -ffinite-math-only, -funsafe-math-optimizations, -fno-signed-zeros) breaks the NaN handling and the error bounds of the ray tests: build without it"
#endif

typedef struct { float x, y, z; } vec3;

static inline vec3 v3(float x, float y, float z) { vec3 r = { x, y, z }; return r; }
static inline vec3 v3_add(vec3 a, vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline vec3 v3_sub(vec3 a, vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline vec3 v3_mul(vec3 a, vec3 b) { return v3(a.x * b.x, a.y * b.y, a.z * b.z); }
static inline vec3 v3_abs(vec3 a) { return v3(fabsf(a.x), fabsf(a.y), fabsf(a.z)); }
static inline vec3 v3_scale(vec3 a, float s) { return v3(a.x * s, a.y * s, a.z * s); }
static inline float v3_dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline vec3 v3_cross(vec3 a, vec3 b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
/* Length and direction. A float dot product overflows from about 1e19 and loses
 * digits below about 1e-19, and a camera built on it framed nothing for scenes at
 * 1e38 or 1e-36 (the pictures came out empty): outside the normal float range the
 * length is taken in double. A length past FLT_MAX is inf. */
static inline double v3_length_d(vec3 a)
{
    double x = a.x, y = a.y, z = a.z;
    return sqrt(x * x + y * y + z * z);
}
/* Double 3-vectors, for the exact-ish paths (triangle tests at extreme scales, the
 * double-precision reference): the difference of two floats is exact in double when
 * their exponents are within 29 of each other. */
static inline void d3_sub(double out[3], vec3 a, vec3 b)
{
    out[0] = (double)a.x - b.x; out[1] = (double)a.y - b.y; out[2] = (double)a.z - b.z;
}
static inline void d3_cross(double out[3], const double a[3], const double b[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}
static inline double d3_dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline int v3_dot_in_range(float dd) { return dd >= FLT_MIN && dd <= FLT_MAX; }
static inline float v3_length(vec3 a)
{
    float dd = v3_dot(a, a);
    return v3_dot_in_range(dd) ? sqrtf(dd) : (float)v3_length_d(a);
}
static inline vec3 v3_normalize(vec3 a)
{
    float dd = v3_dot(a, a);
    if (v3_dot_in_range(dd)) return v3_scale(a, 1.0f / sqrtf(dd));
    double len = v3_length_d(a);
    return len > 0.0 ? v3((float)(a.x / len), (float)(a.y / len), (float)(a.z / len)) : a;
}
/* Component-wise min and max written as comparisons (one minss or maxss at -O2,
 * where fminf is a call). A NaN in a drops it: b comes back; a NaN in b comes back
 * itself (fminf would drop either). Builders never see a NaN: meshes are checked
 * for them first. */
static inline float f_min(float a, float b) { return a < b ? a : b; }
static inline float f_max(float a, float b) { return a > b ? a : b; }
static inline vec3 v3_min(vec3 a, vec3 b) { return v3(f_min(a.x, b.x), f_min(a.y, b.y), f_min(a.z, b.z)); }
static inline vec3 v3_max(vec3 a, vec3 b) { return v3(f_max(a.x, b.x), f_max(a.y, b.y), f_max(a.z, b.z)); }
/* Axis 0, 1, 2 = x, y, z. */
static inline float v3_axis(vec3 a, int axis) { return axis == 0 ? a.x : axis == 1 ? a.y : a.z; }
static inline int v3_is_finite(vec3 a) { return isfinite(a.x) && isfinite(a.y) && isfinite(a.z); }

/* An AABB. The empty box has min = +FLT_MAX and max = -FLT_MAX, so growing it
 * by any point gives that point's box, and its area is 0. */
typedef struct { vec3 min, max; } aabb;

static inline aabb aabb_empty(void)
{
    aabb b = { { FLT_MAX, FLT_MAX, FLT_MAX }, { -FLT_MAX, -FLT_MAX, -FLT_MAX } };
    return b;
}
static inline int aabb_is_empty(aabb b) { return b.min.x > b.max.x || b.min.y > b.max.y || b.min.z > b.max.z; }
static inline aabb aabb_grow(aabb b, vec3 p) { b.min = v3_min(b.min, p); b.max = v3_max(b.max, p); return b; }
static inline aabb aabb_union(aabb a, aabb b) { a.min = v3_min(a.min, b.min); a.max = v3_max(a.max, b.max); return a; }
static inline vec3 aabb_extent(aabb b) { return v3_sub(b.max, b.min); }
static inline vec3 aabb_centroid(aabb b) { return v3_scale(v3_add(b.min, b.max), 0.5f); }
/* Half the surface area is enough for the SAH, where only ratios of areas count,
 * but we return the full area so printed numbers mean what they say.
 * The empty box has area 0. The products are formed in double: a box of extent
 * 1e20 would overflow float. */
static inline double aabb_area(aabb b)
{
    if (aabb_is_empty(b)) return 0.0;
    double ex = (double)b.max.x - b.min.x, ey = (double)b.max.y - b.min.y, ez = (double)b.max.z - b.min.z;
    return 2.0 * (ex * ey + ey * ez + ez * ex);
}
/* Does a contain b? The empty box is contained in every box. */
static inline int aabb_contains(aabb a, aabb b)
{
    if (aabb_is_empty(b)) return 1;
    return a.min.x <= b.min.x && a.min.y <= b.min.y && a.min.z <= b.min.z &&
           a.max.x >= b.max.x && a.max.y >= b.max.y && a.max.z >= b.max.z;
}
/* The longest axis of a box (ties go to the lower axis). */
static inline int aabb_longest_axis(aabb b)
{
    vec3 e = aabb_extent(b);
    return (e.x >= e.y && e.x >= e.z) ? 0 : (e.y >= e.z ? 1 : 2);
}

#endif
