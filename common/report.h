/* report.h - result tables: aligned columns on stdout, the same rows as CSV; the
 * tally of the targets a benchmark checks. */
#ifndef PBVH_REPORT_H
#define PBVH_REPORT_H

#include <stdio.h>

#define REPORT_MAX_COLS 24

typedef struct {
    char title[256];                     /* as long as the driver's (a lesson's title + the runs) */
    int ncols, nrows;
    int ncells, cap;                     /* cells filled, cells allocated */
    const char *cols[REPORT_MAX_COLS];
    char **cells;                        /* nrows * ncols strings */
} report;

void report_init(report *r, const char *title, int ncols, const char *const *cols);
/* Append one printf-formatted cell; after ncols cells the next row starts. */
void report_cell(report *r, const char *fmt, ...)
#ifdef __GNUC__
    __attribute__((format(printf, 2, 3)))
#endif
    ;
void report_print(const report *r, FILE *f);
/* Write header + rows to path as CSV; 0 or -1 (message on stderr). Creates the
 * folder if needed. */
int report_write_csv(const report *r, const char *path);
void report_free(report *r);

/* One target of an issue (a speed or quality bar), tallied over the scenes of a
 * run: how many met it, and the ones that did not with their figure, in the order
 * added: whole entries only, and ", ..." after the last that fits. A benchmark's
 * verdict lines come from these. Initialize as { "what it asks", 0, 0, "" }. */
typedef struct { const char *what; int met, runs; char missed[256]; } report_target;

void report_target_add(report_target *t, const char *scene, double value, int met);
/* "  WHAT  M of N  (not: scene value, ...)", or WHAT and `none` when nothing was
 * measured. */
void report_target_print(const report_target *t, const char *none, FILE *f);

/* mkdir -p; 0 or -1. */
int make_dirs(const char *path);

#endif
