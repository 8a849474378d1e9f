/* plot.h - line plots through gnuplot (Debian's gnuplot-nox), written as a data file
 * plus a script beside the PNG so that a student can re-plot or change them. */
#ifndef PBVH_PLOT_H
#define PBVH_PLOT_H

#define PLOT_MAX_SERIES 32
#define PLOT_MAX_POINTS 64

typedef struct {
    char name[64];
    int n;
    double x[PLOT_MAX_POINTS], y[PLOT_MAX_POINTS];
    char label[PLOT_MAX_POINTS][24];      /* printed beside each point */
    int points_only;                      /* 1: points without a line through them */
} plot_series;

typedef struct {
    char title[160], xlabel[80], ylabel[80];
    int logx, logy;
    int nseries;
    plot_series series[PLOT_MAX_SERIES];
} plot;

void plot_init(plot *p, const char *title, const char *xlabel, const char *ylabel);
/* Start a new series (one line in the plot) and return it, or NULL when full. */
plot_series *plot_add_series(plot *p, const char *name);
void plot_add_point(plot_series *s, double x, double y, const char *label);
/* Write BASE.dat and BASE.gp and run gnuplot to make BASE.png. Returns 0, 1 when
 * gnuplot is not installed (the data and script are still written; a note is
 * printed), or -1 on an error. */
int plot_write(const plot *p, const char *base);

#endif
