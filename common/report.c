/* report.c - aligned tables on stdout, the same rows as CSV, and the tally of a
 * benchmark's targets. */
#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "report.h"

void report_init(report *r, const char *title, int ncols, const char *const *cols)
{
    memset(r, 0, sizeof *r);
    snprintf(r->title, sizeof r->title, "%s", title);
    r->ncols = ncols < REPORT_MAX_COLS ? ncols : REPORT_MAX_COLS;
    for (int i = 0; i < r->ncols; i++) r->cols[i] = cols[i];
}

void report_cell(report *r, const char *fmt, ...)
{
    if (r->ncells == r->cap) {
        int cap = r->cap ? 2 * r->cap : 16 * r->ncols;
        char **c = realloc(r->cells, (size_t)cap * sizeof *c);
        if (!c) return;
        r->cells = c;
        r->cap = cap;
    }
    char buf[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    r->cells[r->ncells++] = strdup(buf);
    r->nrows = r->ncells / r->ncols;
}

void report_print(const report *r, FILE *f)
{
    int width[REPORT_MAX_COLS];
    for (int c = 0; c < r->ncols; c++) {
        width[c] = (int)strlen(r->cols[c]);
        for (int i = 0; i < r->nrows; i++) {
            int w = (int)strlen(r->cells[i * r->ncols + c]);
            if (w > width[c]) width[c] = w;
        }
    }
    if (r->title[0]) fprintf(f, "%s\n", r->title);
    /* The first column (names) is left-aligned, numbers right-aligned. */
    for (int c = 0; c < r->ncols; c++) fprintf(f, c ? "  %*s" : "%-*s", width[c], r->cols[c]);
    fputc('\n', f);
    for (int i = 0; i < r->nrows; i++) {
        for (int c = 0; c < r->ncols; c++) fprintf(f, c ? "  %*s" : "%-*s", width[c], r->cells[i * r->ncols + c]);
        fputc('\n', f);
    }
}

static void csv_field(FILE *f, const char *s)
{
    if (strpbrk(s, ",\"\n")) {
        fputc('"', f);
        for (; *s; s++) { if (*s == '"') fputc('"', f); fputc(*s, f); }
        fputc('"', f);
    } else {
        fputs(s, f);
    }
}

int report_write_csv(const report *r, const char *path)
{
    char dir[1024];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash) { *slash = 0; if (make_dirs(dir) != 0) return -1; }
    FILE *f = fopen(path, "w");
    if (!f) { fprintf(stderr, "%s: cannot write: %s\n", path, strerror(errno)); return -1; }
    for (int c = 0; c < r->ncols; c++) { if (c) fputc(',', f); csv_field(f, r->cols[c]); }
    fputc('\n', f);
    for (int i = 0; i < r->nrows; i++) {
        for (int c = 0; c < r->ncols; c++) { if (c) fputc(',', f); csv_field(f, r->cells[i * r->ncols + c]); }
        fputc('\n', f);
    }
    if (fclose(f) != 0) { fprintf(stderr, "%s: write failed: %s\n", path, strerror(errno)); return -1; }
    return 0;
}

void report_free(report *r)
{
    for (int i = 0; i < r->ncells; i++) free(r->cells[i]);
    free(r->cells);
    memset(r, 0, sizeof *r);
}

int make_dirs(const char *path)
{
    char buf[1024];
    if (!*path || strlen(path) >= sizeof buf) {
        fprintf(stderr, "'%.40s': %s folder name\n", path, *path ? "too long a" : "an empty");
        return -1;
    }
    snprintf(buf, sizeof buf, "%s", path);
    for (char *p = buf + 1; ; p++) {
        if (*p == '/' || *p == 0) {
            char c = *p;
            *p = 0;
            if (mkdir(buf, 0777) != 0 && errno != EEXIST) {
                fprintf(stderr, "%s: cannot create folder: %s\n", buf, strerror(errno));
                return -1;
            }
            *p = c;
            if (!c) break;
        }
    }
    return 0;
}

void report_target_add(report_target *t, const char *scene, double value, int met)
{
    t->runs++;
    if (met) { t->met++; return; }
    /* Room is always kept for the mark, so that a figure is never cut in half
     * ("cow 1.0..." for 1.013 would read as another figure). An entry ends in its
     * figure's digits, so a list ending in "..." has been cut: nothing more goes in. */
    static const char mark[] = ", ...";
    size_t len = strlen(t->missed);
    if (len >= 3 && strcmp(t->missed + len - 3, "...") == 0) return;
    char entry[sizeof t->missed];
    int n = snprintf(entry, sizeof entry, "%s%s %.3f", len ? ", " : "", scene, value);
    if (n >= 0 && len + (size_t)n + sizeof mark <= sizeof t->missed) {
        memcpy(t->missed + len, entry, (size_t)n + 1);
        return;
    }
    snprintf(t->missed + len, sizeof t->missed - len, "%s", len ? mark : mark + 2);
}

void report_target_print(const report_target *t, const char *none, FILE *f)
{
    if (t->runs == 0) { fprintf(f, "  %-62s  - %s\n", t->what, none); return; }
    fprintf(f, "  %-62s %2d of %d%s%s%s\n", t->what, t->met, t->runs, t->missed[0] ? "  (not: " : "", t->missed,
            t->missed[0] ? ")" : "");
}
