/* stiff_main.c - build/stiff: the error and the speed of the two triangle tests on
 * the stiff cases (tests/stiff_cases.c), as one table, plus out/stiff.csv.
 *
 *   build/stiff [--out DIR] [--reps N] [CASE...]
 *
 * For each variant of each case and each triangle test: the rays; how many of
 * the closest hits of EVERY builder's tree differ from brute force with the same
 * float test (must be 0: test_stiff checks it); how the float answers differ from
 * a brute force in double precision over the same float triangles and rays
 * (brute_intersect_double): a hit where it misses or the other way round, another
 * triangle, and the largest relative error of t on the same triangle; the rays
 * that must hit (shared edges, closed meshes) and missed; and the speed of
 * closest-hit traversal in the tree of lesson 03's SAH-terminated sweep. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "stiff.h"
#include "common/brute.h"
#include "common/harness.h"
#include "common/report.h"

typedef struct {
    const bvh *b;
    const mesh *m;
    const ray *rays;
    uint32_t n, inner;
    tri_test test;
    uint32_t sink;
} trace_job;

static void trace_all(void *ctx)
{
    trace_job *j = ctx;
    for (uint32_t k = 0; k < j->inner; k++)
        for (uint32_t i = 0; i < j->n; i++) {
            hit h = hit_none(INFINITY);
            bvh_intersect(j->b, j->m, &j->rays[i], j->test, &h, NULL);
            j->sink += h.prim;
        }
}

static void usage(void)
{
    fprintf(stderr, "usage: build/stiff [--out DIR] [--reps N] [CASE...]\ncases:");
    for (const stiff_case *c = stiff_cases; c->name; c++) fprintf(stderr, " %s", c->name);
    fprintf(stderr, "\n");
}

int main(int argc, char **argv)
{
    const char *out_dir = "out";
    int reps = 5;
    const char *only[64];
    int nonly = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--out") == 0 && i + 1 < argc) out_dir = argv[++i];
        else if (strcmp(argv[i], "--reps") == 0 && i + 1 < argc) reps = atoi(argv[++i]);
        else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) { usage(); return 0; }
        else if (stiff_find_case(argv[i]) && nonly < 64) only[nonly++] = argv[i];
        else { fprintf(stderr, "stiff: unknown argument '%s'\n", argv[i]); usage(); return 2; }
    }
    if (reps < 1) reps = 1;
    static const char *cols[] = { "case", "variant", "test", "rays", "unlike brute", "off-tri", "NaN u,v",
                                  "miss/extra vs double", "other tri", "wrong", "max rel t err", "must-hit missed", "Mrays/s" };
    report r;
    report_init(&r, "Stiff cases: the float triangle tests through the BVH, against brute force in float and in double",
                13, cols);
    const stiff_builder *best = stiff_best_builder();
    int status = 0, nbuilders = 0;
    while (stiff_builders[nbuilders].name) nbuilders++;
    for (const stiff_case *c = stiff_cases; c->name; c++) {
        int wanted = nonly == 0;
        for (int i = 0; i < nonly; i++) wanted |= strcmp(only[i], c->name) == 0;
        if (!wanted) continue;
        for (int v = 0; v < c->variants; v++) {
            stiff_input in;
            memset(&in, 0, sizeof in);
            if (c->make(&in, v) != 0) { fprintf(stderr, "stiff: out of memory in %s\n", c->name); return 1; }
            if (in.refuse) { stiff_input_free(&in); continue; }   /* no tree, no rays: test_stiff checks the refusal */
            uint32_t n = in.nrays;
            hit_d *ref = malloc((n ? n : 1) * sizeof *ref);
            hit *brute = malloc((n ? n : 1) * sizeof *brute);
            ray *rays = malloc((n ? n : 1) * sizeof *rays);
            if (!ref || !brute || !rays) { fprintf(stderr, "stiff: out of memory\n"); return 1; }
            for (uint32_t i = 0; i < n; i++) {
                const double o[3] = { in.rays[i].o.x, in.rays[i].o.y, in.rays[i].o.z };
                const double d[3] = { in.rays[i].d.x, in.rays[i].d.y, in.rays[i].d.z };
                ref[i] = brute_intersect_double(&in.m, o, d, INFINITY);
                rays[i] = ray_make(in.rays[i].o, in.rays[i].d);
            }
            /* Every builder's tree, once per variant. */
            bvh trees[32];
            int built[32], nb = 0, best_i = -1;
            for (const stiff_builder *B = stiff_builders; B->name && nb < 32; B++, nb++) {
                char msg[512];
                built[nb] = stiff_case_uses(c, B) && stiff_build_checked(&in, B, &trees[nb], msg, sizeof msg) == 0;
                if (built[nb] && B == best) best_i = nb;
            }
            for (int t = 0; t < 2; t++) {
                tri_test test = (tri_test)t;
                stiff_brute(&in, test, brute);
                uint64_t differ = 0, off = 0, baduv = 0, fmiss = 0, fextra = 0, other = 0, missed = 0, wrong = 0;
                double max_rel = 0.0;
                for (int k = 0; k < nb; k++) {
                    if (!built[k]) continue;
                    stiff_tally tl;
                    stiff_check_rays(&in, &trees[k], test, brute, &tl);
                    differ += tl.differ + tl.off_triangle;
                    off += tl.off_triangle;
                }
                for (uint32_t i = 0; i < n; i++) {
                    int fh = brute[i].prim != NO_HIT, dh = ref[i].prim != NO_HIT;
                    if (fh != dh) { fmiss += dh; fextra += fh; }
                    else if (fh && brute[i].prim != ref[i].prim) other++;
                    else if (fh) {
                        double e = fabs((double)brute[i].t - ref[i].t) / ref[i].t;
                        if (e > max_rel) max_rel = e;
                    }
                    const double o[3] = { in.rays[i].o.x, in.rays[i].o.y, in.rays[i].o.z };
                    const double d[3] = { in.rays[i].d.x, in.rays[i].d.y, in.rays[i].d.z };
                    wrong += brute_judge(&in.m, o, d, &brute[i], ref[i]) == JUDGE_WRONG;
                    if ((in.rays[i].flags & STIFF_MUST_HIT) && !fh) missed++;
                    if (fh && !(isfinite(brute[i].u) && isfinite(brute[i].v))) baduv++;
                }
                double mrays = 0.0;
                if (best_i >= 0 && n > 0) {
                    /* Enough passes over the rays for about 20 ms a run. */
                    trace_job j = { &trees[best_i], &in.m, rays, n, 1, test, 0 };
                    double t0 = now_ms();
                    trace_all(&j);
                    double once = now_ms() - t0;
                    j.inner = once > 0 && once < 20.0 ? (uint32_t)(20.0 / once) + 1 : 1;
                    timing tm = harness_run(trace_all, &j, 0, reps);
                    mrays = mrays_per_s((double)n * j.inner, tm.median_ms);
                }
                if (differ) status = 1;
                report_cell(&r, "%s", c->name);
                report_cell(&r, "%s", in.label);
                report_cell(&r, "%s", tri_test_name(test));
                report_cell(&r, "%u", n);
                report_cell(&r, "%llu", (unsigned long long)differ);
                report_cell(&r, "%llu", (unsigned long long)off);
                report_cell(&r, "%llu", (unsigned long long)baduv);
                report_cell(&r, "%llu/%llu", (unsigned long long)fmiss, (unsigned long long)fextra);
                report_cell(&r, "%llu", (unsigned long long)other);
                report_cell(&r, "%llu", (unsigned long long)wrong);
                report_cell(&r, "%.2g", max_rel);
                report_cell(&r, "%llu", (unsigned long long)missed);
                if (best_i >= 0) report_cell(&r, "%.2f", mrays);
                else report_cell(&r, "refused");
            }
            for (int k = 0; k < nb; k++)
                if (built[k]) bvh_free(&trees[k]);
            free(ref); free(brute); free(rays);
            stiff_input_free(&in);
        }
    }
    report_print(&r, stdout);
    printf("\nrays: the case's rays (stiff_cases.c says how they are made and what each case expects).\n"
           "unlike brute: closest or any hits, summed over the trees of all %d builders, that differ from brute\n"
           "  force with the same float test; must be 0 (test_stiff fails otherwise).\n"
           "off-tri: of those, the ones where a hit lies off its triangle (outside its box by more than t's\n"
           "  rounding): the float test accepted a ray that misses, and the box test culled it (ray.c did\n"
           "  until 14c6f58: far from the origin, and when det over- or underflowed).\n"
           "NaN u,v: brute-force hits whose barycentrics are NaN or infinite (ray.c until a2f2bd2).\n"
           "miss/extra vs double, other tri: the float brute force against an independent brute force in double\n"
           "  (Moller-Trumbore, edges inclusive) over the same float triangles and rays: rays the float test\n"
           "  misses and the double one hits / the other way round, and rays hitting another triangle. Many\n"
           "  rays are aimed exactly at vertices and edges: where an edge is shared either triangle is right\n"
           "  (\"other tri\" is then a tie), and at an open boundary (a lone triangle's edge, a grid's rim)\n"
           "  hit and miss are both right; a miss at a shared edge of a closed surface is a real leak.\n"
           "wrong: of the float brute force's answers unlike the double one, those brute_judge (common/brute.c)\n"
           "  calls wrong: off the triangle or its plane, or a clear hit missed, by more than %g float units\n"
           "  (2^-24 of the largest coordinate magnitude); must be 0 (test_stiff fails otherwise).\n"
           "max rel t err: the largest |t - t_double| / t_double over rays hitting the same triangle.\n"
           "must-hit missed: rays aimed across a closed or flat surface (shared edges and vertices) that\n"
           "  missed it; the watertight test must have 0.\n"
           "Mrays/s: closest-hit traversal of these rays, tree of '%s', median of %d.\n",
           nbuilders, JUDGE_GRAZE, best->name, reps);
    char path[1024];
    snprintf(path, sizeof path, "%s/stiff.csv", out_dir);
    if (report_write_csv(&r, path) == 0) printf("wrote %s\n", path);
    report_free(&r);
    if (status) fprintf(stderr, "stiff: some trees differ from brute force (run build/test_stiff)\n");
    return status;
}
