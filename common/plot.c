/* plot.c - write the data and a gnuplot script, then let gnuplot draw the PNG. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "plot.h"

void plot_init(plot *p, const char *title, const char *xlabel, const char *ylabel)
{
    memset(p, 0, sizeof *p);
    snprintf(p->title, sizeof p->title, "%s", title);
    snprintf(p->xlabel, sizeof p->xlabel, "%s", xlabel);
    snprintf(p->ylabel, sizeof p->ylabel, "%s", ylabel);
}

plot_series *plot_add_series(plot *p, const char *name)
{
    if (p->nseries == PLOT_MAX_SERIES) return NULL;
    plot_series *s = &p->series[p->nseries++];
    snprintf(s->name, sizeof s->name, "%s", name);
    return s;
}

void plot_add_point(plot_series *s, double x, double y, const char *label)
{
    if (!s || s->n == PLOT_MAX_POINTS) return;
    s->x[s->n] = x;
    s->y[s->n] = y;
    snprintf(s->label[s->n], sizeof s->label[s->n], "%s", label ? label : "");
    s->n++;
}

/* gnuplot strings are in double quotes; keep them free of quotes and backslashes. */
static void put_quoted(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) fputc(*s == '"' || *s == '\\' ? '\'' : *s, f);
    fputc('"', f);
}

/* All points on one value of an axis (one builder, or builders that agree) give
 * gnuplot an empty range, which it widens itself with a warning on stderr: widen it
 * here instead, by 5% (or by 1 around 0). On a log axis, to a factor of sqrt(10)
 * either side, which holds one power of ten to label and keeps the point inside:
 * within a factor of 1.1 there was no tick (one K of lesson 04, a build time of
 * 0.31 ms, drew an axis without numbers). Points that are not finite
 * (an SAH ratio of inf) are left out, as gnuplot leaves them out of the picture. */
static void fix_flat_range(FILE *f, const plot *p, int axis, int log)
{
    double lo = 0, hi = 0;
    int any = 0;
    for (int i = 0; i < p->nseries; i++)
        for (int k = 0; k < p->series[i].n; k++) {
            double v = axis ? p->series[i].y[k] : p->series[i].x[k];
            if (!isfinite(v)) continue;
            if (!any || v < lo) lo = v;
            if (!any || v > hi) hi = v;
            any = 1;
        }
    if (!any || lo != hi || (log && !(lo > 0))) return;    /* gnuplot's own handling */
    double a = lo - (lo != 0 ? 0.05 * (lo < 0 ? -lo : lo) : 1.0);
    double b = lo + (lo != 0 ? 0.05 * (lo < 0 ? -lo : lo) : 1.0);
    if (log) {
        a = lo / sqrt(10.0);
        b = lo * sqrt(10.0);
    }
    fprintf(f, "set %crange [%.9g:%.9g]\n", axis ? 'y' : 'x', a, b);
}

int plot_write(const plot *p, const char *base)
{
    char dat[1024], gp[1024], png[1024], cmd[2200];
    snprintf(dat, sizeof dat, "%s.dat", base);
    snprintf(gp, sizeof gp, "%s.gp", base);
    snprintf(png, sizeof png, "%s.png", base);
    FILE *f = fopen(dat, "w");
    if (!f) { perror(dat); return -1; }
    /* One block per series, separated by two blank lines: gnuplot's "index". */
    for (int i = 0; i < p->nseries; i++) {
        const plot_series *s = &p->series[i];
        fprintf(f, "# %s\n", s->name);
        for (int k = 0; k < s->n; k++) fprintf(f, "%.9g %.9g \"%s\"\n", s->x[k], s->y[k], s->label[k]);
        fprintf(f, "\n\n");
    }
    fclose(f);
    f = fopen(gp, "w");
    if (!f) { perror(gp); return -1; }
    fprintf(f, "set terminal pngcairo size 960,640 noenhanced\nset output ");
    put_quoted(f, png);
    fprintf(f, "\nset title ");
    put_quoted(f, p->title);
    fprintf(f, "\nset xlabel ");
    put_quoted(f, p->xlabel);
    fprintf(f, "\nset ylabel ");
    put_quoted(f, p->ylabel);
    fprintf(f, "\nset grid\nset key outside right top\nset format x \"%%g\"\n");
    if (p->logx) fprintf(f, "set logscale x\n");
    if (p->logy) fprintf(f, "set logscale y\n");
    fix_flat_range(f, p, 0, p->logx);
    fix_flat_range(f, p, 1, p->logy);
    fprintf(f, "plot ");
    for (int i = 0; i < p->nseries; i++) {
        fprintf(f, "%s", i ? ", \\\n     " : "");
        put_quoted(f, dat);
        /* gnuplot cycles 8 colours: past 8 series the dash pattern and the point shape
         * tell lines of the same colour apart. */
        fprintf(f, " index %d using 1:2 with %s lc %d pt %d", i, p->series[i].points_only ? "points" : "linespoints",
                i % 8 + 1, i % 13 + 1);
        if (!p->series[i].points_only) fprintf(f, " dt %d", i / 8 % 5 + 1);
        fprintf(f, " title ");
        put_quoted(f, p->series[i].name);
        fprintf(f, ", \"\" index %d using 1:2:3 with labels offset char 0.5,0.6 left font \",8\" notitle", i);
    }
    fprintf(f, "\n");
    fclose(f);
    if (system("command -v gnuplot >/dev/null 2>&1") != 0) {
        printf("note: gnuplot is not installed, so %s was not drawn (apt-get install gnuplot-nox;"
               " then: gnuplot %s)\n", png, gp);
        return 1;
    }
    snprintf(cmd, sizeof cmd, "gnuplot '%s'", gp);
    if (strchr(gp, '\'') || system(cmd) != 0) {
        fprintf(stderr, "%s: gnuplot failed\n", gp);
        return -1;
    }
    return 0;
}
