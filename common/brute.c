/* brute.c - closest hit over every triangle: the reference that owes nothing to a BVH,
 * and the judge of float answers against it. */
#include <float.h>
#include <math.h>
#include "brute.h"

void brute_intersect(const mesh *m, const ray *r, tri_test test, hit *h)
{
    for (uint32_t i = 0; i < m->count; i++) tri_intersect(test, r, &m->tris[i], i, h);
}

/* a - b, a float vertex less a double point (an origin given in double). */
static void sub_d(double out[3], vec3 a, const double b[3])
{
    out[0] = (double)a.x - b[0]; out[1] = (double)a.y - b[1]; out[2] = (double)a.z - b[2];
}

hit_d brute_intersect_double(const mesh *m, const double o[3], const double d[3], double tmax)
{
    hit_d best = { tmax, NO_HIT };
    for (uint32_t i = 0; i < m->count; i++) {
        const tri *t = &m->tris[i];
        double v0[3] = { t->v0.x, t->v0.y, t->v0.z };
        double e1[3], e2[3], s[3], p[3], q[3];
        d3_sub(e1, t->v1, t->v0);
        d3_sub(e2, t->v2, t->v0);
        d3_cross(p, d, e2);
        double det = d3_dot(e1, p);
        if (det == 0.0) continue;
        double inv = 1.0 / det;
        s[0] = o[0] - v0[0]; s[1] = o[1] - v0[1]; s[2] = o[2] - v0[2];
        double u = d3_dot(s, p) * inv;
        if (!(u >= 0.0 && u <= 1.0)) continue;
        d3_cross(q, s, e1);
        double v = d3_dot(d, q) * inv;
        if (!(v >= 0.0 && u + v <= 1.0)) continue;
        double tt = d3_dot(e2, q) * inv;
        if (tt > 0.0 && (tt < best.t || (tt == best.t && i < best.prim))) { best.t = tt; best.prim = i; }
    }
    return best;
}

/* --- Judging a float answer ------------------------------------------------------ */

/* The rounding a float test starts from (see brute.h). A float test's errors scale
 * with it, whatever the triangle's size, slope or distance; a fixed barycentric
 * tolerance does not (on 100k random triangles 0.007 across, seen from 4 units
 * away, one unit is 3.5e-5 in barycentric weight). */
static double float_unit(const tri *tr, const double o[3])
{
    const vec3 *v[3] = { &tr->v0, &tr->v1, &tr->v2 };
    double scale = fmax(fabs(o[0]), fmax(fabs(o[1]), fabs(o[2])));
    for (int i = 0; i < 3; i++)
        scale = fmax(scale, fmax(fabs((double)v[i]->x), fmax(fabs((double)v[i]->y), fabs((double)v[i]->z))));
    return scale > 0.0 ? 0x1p-24 * scale : DBL_MIN;
}

/* The ray against the triangle's plane: the distance *t, and how far the point at
 * distance t_at lies from the plane (*off, in float units). Returns 1; 0 when the ray
 * is parallel to the plane; -1 when the triangle has no area (n == 0 in double: exact
 * while the vertices' differences multiply exactly, as finish_hit in ray.c says). */
static int plane_double(const tri *tr, const double o[3], const double d[3], double t_at, double *t, double *off)
{
    double v0[3] = { tr->v0.x, tr->v0.y, tr->v0.z }, e1[3], e2[3], n[3], w[3];
    d3_sub(e1, tr->v1, tr->v0);
    d3_sub(e2, tr->v2, tr->v0);
    d3_cross(n, e1, e2);
    if (n[0] == 0.0 && n[1] == 0.0 && n[2] == 0.0) return -1;
    double nd = d3_dot(n, d);
    if (nd == 0.0) return 0;
    w[0] = v0[0] - o[0]; w[1] = v0[1] - o[1]; w[2] = v0[2] - o[2];
    *t = d3_dot(n, w) / nd;
    *off = fabs((t_at - *t) * nd) / sqrt(d3_dot(n, n)) / float_unit(tr, o);
    return 1;
}

/* How far inside its triangle the ray passes, seen along the ray: the triangle
 * projected onto the plane through the origin perpendicular to d, and the distance
 * of the origin from its nearest edge there (negative: outside), in float units. NaN
 * when the projection has no area (the ray in the triangle's plane). */
static double edge_margin(const tri *tr, const double o[3], const double d[3])
{
    /* An orthonormal pair (x, y) perpendicular to d. */
    double len = sqrt(d3_dot(d, d)), z[3] = { d[0] / len, d[1] / len, d[2] / len };
    double a[3] = { fabs(z[0]) < 0.6 ? 1.0 : 0.0, fabs(z[0]) < 0.6 ? 0.0 : 1.0, 0.0 }, x[3], y[3];
    d3_cross(x, a, z);
    double xl = sqrt(d3_dot(x, x));
    for (int k = 0; k < 3; k++) x[k] /= xl;
    d3_cross(y, z, x);
    const vec3 *v[3] = { &tr->v0, &tr->v1, &tr->v2 };
    double px[3], py[3];
    for (int i = 0; i < 3; i++) {
        double w[3];
        sub_d(w, *v[i], o);
        px[i] = d3_dot(w, x);
        py[i] = d3_dot(w, y);
    }
    double area = (px[1] - px[0]) * (py[2] - py[0]) - (py[1] - py[0]) * (px[2] - px[0]);
    if (!(area != 0.0)) return NAN;                 /* also a NaN area */
    double margin = INFINITY;
    for (int i = 0; i < 3; i++) {
        int j = (i + 1) % 3;
        double ex = px[j] - px[i], ey = py[j] - py[i];
        /* Signed distance of the projected origin from edge i -> j, positive on the
         * triangle's side; a NaN one makes the margin NaN. */
        double dist = (ey * px[i] - ex * py[i]) / sqrt(ex * ex + ey * ey);
        if (area < 0.0) dist = -dist;
        if (!(dist >= margin)) margin = dist;
    }
    return margin / float_unit(tr, o);
}

/* JUDGE_GRAZE = 4 units: the answers that the bench's old fixed tolerances (1e-4 in
 * barycentric weight, 1e-5 relative in t) called wrong, ours and Embree's, came
 * within 1.1 units of an edge, and Embree's t on hits close to the origin within
 * 1.9 units of the plane along the ray. */
int brute_judge(const mesh *m, const double o[3], const double d[3], const hit *h, hit_d ref)
{
    double t, off, tr = INFINITY, wr = INFINITY;
    /* A float t cannot be beyond FLT_MAX: such a hit is no hit in float. */
    if (ref.prim != NO_HIT && !(ref.t <= FLT_MAX)) ref.prim = NO_HIT;
    if (ref.prim != NO_HIT) { tr = ref.t; wr = edge_margin(&m->tris[ref.prim], o, d); }
    /* Clear: GRAZE units inside the edges (not so for NaN: a ray in the plane), and
     * an origin GRAZE units off the plane (a float test sees an origin closer than
     * that as lying on the triangle, and may answer t = 0, a miss). */
    int ref_clear = ref.prim != NO_HIT && wr >= JUDGE_GRAZE &&
                    !(plane_double(&m->tris[ref.prim], o, d, 0.0, &t, &off) > 0 && off <= JUDGE_GRAZE);
    /* A t below half the smallest subnormal rounds to 0, which no float test accepts. */
    if (ref.prim != NO_HIT && (float)ref.t == 0.0f) ref_clear = 0;
    if (h->prim == NO_HIT) return ref.prim == NO_HIT ? JUDGE_RIGHT : ref_clear ? JUDGE_WRONG : JUDGE_GRAZING;
    if (h->prim >= m->count || !(h->t > 0.0f && h->t <= FLT_MAX)) return JUDGE_WRONG;   /* NaN, behind, inf */
    int plane = plane_double(&m->tris[h->prim], o, d, h->t, &t, &off);
    if (plane < 0) return JUDGE_WRONG;
    if (plane == 0) return JUDGE_GRAZING;                               /* the ray in the plane */
    /* A float t is off by up to an ulp of its own: for a subnormal t (a scene near
     * 2^-140) that is far more than the scene's float units. */
    double t_len = ((double)nextafterf(h->t, INFINITY) - h->t) * sqrt(d3_dot(d, d));   /* an ulp of t, along d */
    if (fabs(t - h->t) > 1e-5 * fabs(t) && off > JUDGE_GRAZE + t_len / float_unit(&m->tris[h->prim], o))
        return JUDGE_WRONG;
    double w = edge_margin(&m->tris[h->prim], o, d);
    if (w < -JUDGE_GRAZE) return JUDGE_WRONG;
    /* A clear hit on another triangle in front, unless it is in front by no more
     * than float precision (two triangles that cross there). */
    if (ref.prim != NO_HIT && ref.prim != h->prim && tr < h->t * (1.0 - 1e-5)) {
        double tr2, off_ref;
        int near_plane = plane_double(&m->tris[ref.prim], o, d, h->t, &tr2, &off_ref) > 0 &&
                         off_ref <= JUDGE_GRAZE + t_len / float_unit(&m->tris[ref.prim], o);
        return ref_clear && !near_plane ? JUDGE_WRONG : JUDGE_GRAZING;
    }
    /* A hit the reference does not have is at best grazing (the origin on the plane,
     * or the reference's own rounding at an edge). */
    int other_tri = ref.prim == NO_HIT || (ref.prim != h->prim && fabs(tr - h->t) > 1e-5 * tr);
    return !(w >= 0.0) || other_tri ? JUDGE_GRAZING : JUDGE_RIGHT;
}
