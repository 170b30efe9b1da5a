/*
 * table.c -- looking up tables: 1-D piecewise linear y(x) and 2-D bilinear
 * z(x, y), with the exact partial derivatives the Jacobian needs.
 *
 * Inside the grid the table is the piecewise-(bi)linear interpolant of its
 * points. Derivatives are those of that function on the cell in use: on a
 * grid line the cell to the right (above) is used, that is the interval
 * x_i <= x < x_{i+1}, and the last interval for x = x_max. Outside the grid,
 * per axis:
 *
 *   HOLD    the end value, with zero derivative along that axis;
 *   LINEAR  the end interval extended;
 *   ERROR   as HOLD: the caller checks the range and reports.
 *
 * The table is assumed checked by model.c: dims 1 or 2, nx >= 2 (and ny >= 2
 * for 2-D: model.c refuses a one-point axis), x and y strictly increasing, z
 * of nx (nx*ny) values. Defensively, an axis of a single point is evaluated
 * as constant along that axis (derivative 0). A NaN
 * argument gives NaN. No allocation: a lookup is two binary searches.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

/* Where v falls on the axis p[0..n-1]: interval i (p[i] .. p[i+1], or the
 * single point when n == 1), the fraction u along it (0..1 inside, beyond
 * for LINEAR extrapolation) and du/dv. */
typedef struct axis_pos {
    int i, i1;     /* the interval's ends (i1 == i when n == 1) */
    double u;      /* [1] */
    double du;     /* [1/axis unit] */
} axis_pos;

static void axis_locate(const double *p, int n, double v, vtm__extrap extrap, axis_pos *ap)
{
    if (n <= 1) {
        ap->i = ap->i1 = 0;
        ap->u = ap->du = 0;
        return;
    }
    int i;
    if (v < p[0]) {
        i = 0;
    } else if (v >= p[n - 1]) {
        i = n - 2;
    } else { /* p[lo] <= v < p[hi] */
        int lo = 0, hi = n - 1;
        while (hi - lo > 1) {
            int mid = lo + (hi - lo) / 2;
            if (p[mid] <= v)
                lo = mid;
            else
                hi = mid;
        }
        i = lo;
    }
    double h = p[i + 1] - p[i];
    ap->i = i;
    ap->i1 = i + 1;
    ap->u = (v - p[i]) / h;
    ap->du = 1.0 / h;
    if (extrap != VTM__EXTRAP_LINEAR && (v < p[0] || v > p[n - 1])) {
        ap->u = v < p[0] ? 0.0 : 1.0;
        ap->du = 0.0;
    }
}

double vtm__table_eval(const vtm_table *t, double x, double y, double *dz_dx, double *dz_dy)
{
    axis_pos ax, ay;
    double z;
    if (dz_dx)
        *dz_dx = 0;
    if (dz_dy)
        *dz_dy = 0;
    if (isnan(x) || (t->dims == 2 && isnan(y))) {
        if (dz_dx)
            *dz_dx = NAN;
        if (dz_dy)
            *dz_dy = NAN;
        return NAN;
    }
    axis_locate(t->x, t->nx, x, t->extrap, &ax);
    if (t->dims != 2) {
        double z0 = t->z[ax.i], z1 = t->z[ax.i1];
        if (dz_dx)
            *dz_dx = (z1 - z0) * ax.du;
        /* exact at both ends of the interval (u = 0 and u = 1) */
        return ax.u == 1.0 ? z1 : z0 + ax.u * (z1 - z0);
    }
    axis_locate(t->y, t->ny, y, t->extrap, &ay);
    const int ny = t->ny;
    double z00 = t->z[(size_t)ax.i * (size_t)ny + (size_t)ay.i];
    double z01 = t->z[(size_t)ax.i * (size_t)ny + (size_t)ay.i1];
    double z10 = t->z[(size_t)ax.i1 * (size_t)ny + (size_t)ay.i];
    double z11 = t->z[(size_t)ax.i1 * (size_t)ny + (size_t)ay.i1];
    /* along x on the two y lines of the cell, then along y */
    double u = ax.u, v = ay.u;
    double za = u == 1.0 ? z10 : z00 + u * (z10 - z00);
    double zb = u == 1.0 ? z11 : z01 + u * (z11 - z01);
    z = v == 1.0 ? zb : za + v * (zb - za);
    if (dz_dx)
        *dz_dx = ((1.0 - v) * (z10 - z00) + v * (z11 - z01)) * ax.du;
    if (dz_dy)
        *dz_dy = (zb - za) * ay.du;
    return z;
}

void vtm__table_value_text(const vtm_table *t, int axis, double si, char *buf, size_t n)
{
    int digits = axis >= 3 ? 17 : 6; /* 3, 4, 5: the axes with all digits */
    axis %= 3;
    const char *text = axis == 0 ? t->xtext : axis == 1 ? t->ytext : t->ztext;
    const char *siu = axis == 0 ? t->xunit : axis == 1 ? t->yunit : t->unit;
    double a = axis == 0 ? t->xa : axis == 1 ? t->ya : t->za;
    double b = axis == 0 ? t->xb : axis == 1 ? t->yb : t->zb;
    if (text[0] && a != 0)
        snprintf(buf, n, "%.*g %s", digits, (si - b) / a, text);
    else if (siu[0] && strcmp(siu, "1"))
        snprintf(buf, n, "%.*g %s", digits, si, siu);
    else
        snprintf(buf, n, "%.*g", digits, si);
}

void vtm__table_free(vtm_table *t)
{
    if (!t)
        return;
    free(t->name);
    free(t->x);
    free(t->y);
    free(t->z);
    free(t);
}
