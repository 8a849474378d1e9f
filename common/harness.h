/* harness.h - the timing harness: a monotonic clock, warm-up runs, then K timed
 * repetitions summarised as min, median and max. Report the median; min shows
 * what the machine can do, max shows the noise. */
#ifndef PBVH_HARNESS_H
#define PBVH_HARNESS_H

double now_ms(void);                       /* CLOCK_MONOTONIC, in milliseconds */
/* This thread's CPU time, ms: leaves out the time it waited for a core, which the
 * wall clock counts on a machine shared with other work. */
double thread_cpu_ms(void);
/* The median of v[0..n-1] (n >= 1); sorts v. */
double harness_median(double *v, int n);

typedef struct { double min_ms, median_ms, max_ms; int reps; } timing;

/* Run fn(ctx) `warmup` times untimed, then `reps` times timed (reps >= 1). */
timing harness_run(void (*fn)(void *ctx), void *ctx, int warmup, int reps);
/* Rays per second, in millions, from the real number of rays and a time. */
static inline double mrays_per_s(double rays, double ms) { return ms > 0 ? rays / (ms * 1e3) : 0.0; }

#endif
