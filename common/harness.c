/* harness.c - timing: warm up, repeat, summarise. */
#include <stdlib.h>
#include <time.h>
#include "harness.h"

double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double thread_cpu_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double harness_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

timing harness_run(void (*fn)(void *ctx), void *ctx, int warmup, int reps)
{
    timing t = { 0, 0, 0, reps < 1 ? 1 : reps };
    double *ms = malloc((size_t)t.reps * sizeof *ms);
    for (int i = 0; i < warmup; i++) fn(ctx);
    for (int i = 0; i < t.reps; i++) {
        double start = now_ms();
        fn(ctx);
        double end = now_ms();
        if (ms) ms[i] = end - start;
    }
    if (!ms) return t;
    t.median_ms = harness_median(ms, t.reps);      /* sorts ms */
    t.min_ms = ms[0];
    t.max_ms = ms[t.reps - 1];
    free(ms);
    return t;
}
