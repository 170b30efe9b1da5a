/*
 * test_csv.c -- reading CSV files (vtm__csv_read) and evaluating the time
 * series built from them (vtm__input_eval), both in input.c.
 *
 * Run from tests/: the files are in data/. Files whose bytes matter (CRLF,
 * a lone CR, a byte-order mark, a large file) are written to a temporary
 * folder at run time, so no checkout can alter their line ends.
 */
#define _POSIX_C_SOURCE 200809L /* mkstemp, unlink */

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "internal.h"

#define assert_near(got, want, tol)                                                         \
    do {                                                                                    \
        double g_ = (got), w_ = (want), t_ = (tol);                                         \
        if (!(fabs(g_ - w_) <= t_))                                                         \
            fail_msg("%s = %.17g, want %.17g +- %.3g", #got, g_, w_, t_);                   \
    } while (0)

/* Row r of csv is exactly the fields given (NULL-terminated), from line `line`. */
static void assert_row(const vtm__csv *csv, int r, int line, ...)
{
    va_list ap;
    int n = 0;
    assert_true(r < csv->nrows);
    va_start(ap, line);
    for (const char *want; (want = va_arg(ap, const char *)); n++) {
        if (n >= csv->nfields[r])
            fail_msg("row %d has %d fields, wanted more", r, csv->nfields[r]);
        if (strcmp(csv->cell[r][n], want) != 0)
            fail_msg("row %d field %d is \"%s\", want \"%s\"", r, n, csv->cell[r][n], want);
    }
    va_end(ap);
    assert_int_equal(csv->nfields[r], n);
    assert_int_equal(csv->line[r], line);
}

/* Write `len` bytes to a new temporary file; its path into path[]. */
static void temp_file(char *path, size_t size, const char *bytes, size_t len)
{
    const char *dir = getenv("TMPDIR");
    snprintf(path, size, "%s/vtm_test_csv_XXXXXX", dir && *dir ? dir : "/tmp");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(bytes, 1, len, f), len);
    assert_int_equal(fclose(f), 0);
}

/* ---- CSV ---------------------------------------------------------------------- */

static void test_csv_basic(void **state)
{
    (void)state;
    vtm__csv csv;
    char msg[512];
    assert_int_equal(vtm__csv_read("data/csv_basic.csv", &csv, msg, sizeof msg), 0);
    assert_int_equal(csv.nrows, 8);
    assert_int_equal(csv.ncols, 3);
    assert_row(&csv, 0, 2, "time", "speed_kmh", "label", NULL);        /* spaces trimmed */
    assert_row(&csv, 1, 5, "0", "0", "start", NULL);                   /* after a blank line
                                                                          and a comment */
    assert_row(&csv, 2, 6, "10", "25.5", "cruise, steady", NULL);      /* comma in quotes */
    assert_row(&csv, 3, 7, "20", "30", "say \"hi\"", NULL);            /* "" is a quote */
    assert_row(&csv, 4, 8, "30", "40", "two\nlines", NULL);            /* a line break in
                                                                          quotes */
    assert_row(&csv, 5, 10, "40", "", "", NULL);                       /* empty fields */
    assert_row(&csv, 6, 12, "50", NULL);                               /* short row kept */
    assert_row(&csv, 7, 14, "60", "1", " padded ", NULL);              /* no final newline;
                                                                          quoted spaces kept */
    vtm__csv_free(&csv);
    assert_int_equal(csv.nrows, 0);
    assert_null(csv.cell);
    vtm__csv_free(&csv); /* twice is fine */
}

static void test_csv_fuel_cooler(void **state)
{
    (void)state;
    vtm__csv csv;
    char msg[512];
    assert_int_equal(vtm__csv_read("data/fuel_cooler_heat_per_etd.csv", &csv, msg, sizeof msg), 0);
    assert_int_equal(csv.nrows, 6); /* header + 5 x rows; 3 comment lines skipped */
    assert_int_equal(csv.ncols, 6);
    assert_row(&csv, 0, 4, "outer_kg_s", "0", "0.827", "1.034", "1.240", "1.447", NULL);
    assert_row(&csv, 1, 5, "0", "0", "0", "0", "0", "0", NULL);
    assert_row(&csv, 2, 6, "1.291", "0", "0.559", "0.585", "0.607", "0.628", NULL);
    assert_row(&csv, 5, 9, "1.760", "0", "0.654", "0.685", "0.711", "0.737", NULL);
    vtm__csv_free(&csv);
}

static void test_csv_line_ends_and_bom(void **state)
{
    (void)state;
    char path[512], msg[512];
    vtm__csv csv;
    static const char crlf[] = "\xEF\xBB\xBFtime,v\r\n# c\r\n\r\n0,1\r\n1,\"a\r\nb\"\r\n2,3";
    temp_file(path, sizeof path, crlf, sizeof crlf - 1);
    assert_int_equal(vtm__csv_read(path, &csv, msg, sizeof msg), 0);
    unlink(path);
    assert_int_equal(csv.nrows, 4);
    assert_row(&csv, 0, 1, "time", "v", NULL); /* the byte-order mark is not in "time" */
    assert_row(&csv, 1, 4, "0", "1", NULL);
    assert_row(&csv, 2, 5, "1", "a\nb", NULL);
    assert_row(&csv, 3, 7, "2", "3", NULL);
    vtm__csv_free(&csv);

    static const char cr[] = "t,v\r0,1\r\r1,2\r"; /* old Mac line ends */
    temp_file(path, sizeof path, cr, sizeof cr - 1);
    assert_int_equal(vtm__csv_read(path, &csv, msg, sizeof msg), 0);
    unlink(path);
    assert_int_equal(csv.nrows, 3);
    assert_row(&csv, 0, 1, "t", "v", NULL);
    assert_row(&csv, 1, 2, "0", "1", NULL);
    assert_row(&csv, 2, 4, "1", "2", NULL);
    vtm__csv_free(&csv);
}

static void test_csv_empty(void **state)
{
    (void)state;
    vtm__csv csv;
    char msg[512];
    assert_int_equal(vtm__csv_read("data/csv_empty.csv", &csv, msg, sizeof msg), 0);
    assert_int_equal(csv.nrows, 0);
    assert_int_equal(csv.ncols, 0);
    vtm__csv_free(&csv);
    assert_int_equal(vtm__csv_read("data/csv_comments_only.csv", &csv, msg, sizeof msg), 0);
    assert_int_equal(csv.nrows, 0);
    vtm__csv_free(&csv);
}

static void test_csv_errors(void **state)
{
    (void)state;
    vtm__csv csv;
    char msg[512];
    assert_int_equal(vtm__csv_read("data/no_such_file.csv", &csv, msg, sizeof msg), -1);
    assert_string_equal(msg, "cannot read data/no_such_file.csv: No such file or directory");
    assert_int_equal(csv.nrows, 0);
    assert_null(csv.cell);
    vtm__csv_free(&csv);

    assert_int_equal(vtm__csv_read("data", &csv, msg, sizeof msg), -1); /* a folder */
    assert_non_null(strstr(msg, "cannot read data"));

    assert_int_equal(vtm__csv_read("data/csv_unterminated.csv", &csv, msg, sizeof msg), -1);
    assert_string_equal(msg, "data/csv_unterminated.csv:3: unterminated quoted field: the quote "
                             "opened on this line is never closed");
    assert_int_equal(csv.nrows, 0); /* nothing to free after a failure */
    assert_null(csv.cell);

    assert_int_equal(vtm__csv_read("data/csv_after_quote.csv", &csv, msg, sizeof msg), -1);
    assert_string_equal(msg, "data/csv_after_quote.csv:2: text after the closing quote of a field");
}

/* Any size: 200000 rows, with line numbers and the last value checked. */
static void test_csv_large(void **state)
{
    (void)state;
    enum { ROWS = 200000 };
    size_t cap = (size_t)ROWS * 40 + 64, len = 0;
    char *text = malloc(cap);
    assert_non_null(text);
    len += (size_t)snprintf(text + len, cap - len, "# big\ntime,a,b\n");
    for (int i = 0; i < ROWS; i++)
        len += (size_t)snprintf(text + len, cap - len, "%d,%d.5,\"x%d\"\n", i, 2 * i, i % 7);
    char path[512], msg[512];
    temp_file(path, sizeof path, text, len);
    free(text);
    vtm__csv csv;
    assert_int_equal(vtm__csv_read(path, &csv, msg, sizeof msg), 0);
    unlink(path);
    assert_int_equal(csv.nrows, ROWS + 1);
    assert_row(&csv, 0, 2, "time", "a", "b", NULL);
    assert_row(&csv, 1, 3, "0", "0.5", "x0", NULL);
    assert_row(&csv, ROWS, ROWS + 2, "199999", "399998.5", "x2", NULL);
    vtm__csv_free(&csv);
}

/* ---- Time series ---------------------------------------------------------------- */

static double ts_t[] = {0, 10, 20, 30, 45, 60};          /* [s] */
static double ts_a[] = {1.30, 1.75, 1.75, 0.5, 2.0, 3.0}; /* e.g. a mass flow [kg/s] */
static double ts_b[] = {800, 2400, 1000, 1000, 0, -100};  /* e.g. a speed */

static vtm__input series(vtm__interp interp)
{
    static double *cols[2] = {ts_a, ts_b};
    vtm__input in = {0};
    in.nt = 6;
    in.ncol = 2;
    in.t = ts_t;
    in.col = cols;
    in.interp = interp;
    return in;
}

/* The value by a plain scan, for comparison. */
static double reference(const vtm__input *in, int k, double t)
{
    const double *c = in->col[k];
    if (t <= in->t[0])
        return c[0];
    if (t >= in->t[in->nt - 1])
        return c[in->nt - 1];
    int i = 0;
    while (!(in->t[i] <= t && t < in->t[i + 1]))
        i++;
    if (in->interp == VTM__INTERP_PREVIOUS)
        return c[i];
    return c[i] + (t - in->t[i]) / (in->t[i + 1] - in->t[i]) * (c[i + 1] - c[i]);
}

static void test_input_linear(void **state)
{
    (void)state;
    vtm__input in = series(VTM__INTERP_LINEAR);
    int h = 0;
    /* 04_flows.csv-like ramps: 1.30 + (1.75-1.30)*t/10 */
    assert_near(vtm__input_eval(&in, 0, 0, &h), 1.30, 1e-15);
    assert_near(vtm__input_eval(&in, 0, 4, &h), 1.48, 1e-14);
    assert_near(vtm__input_eval(&in, 1, 4, &h), 800 + 1600 * 0.4, 1e-12);
    assert_near(vtm__input_eval(&in, 0, 10, &h), 1.75, 1e-15);
    assert_int_equal(h, 1);
    assert_near(vtm__input_eval(&in, 0, 25, &h), 1.125, 1e-14);
    assert_near(vtm__input_eval(&in, 1, 25, &h), 1000, 1e-12);
    assert_near(vtm__input_eval(&in, 0, 50, &h), 2.0 + 1.0 / 3, 1e-14);
    /* hold outside */
    assert_true(vtm__input_eval(&in, 0, -5, &h) == 1.30);
    assert_true(vtm__input_eval(&in, 0, 60, &h) == 3.0);
    assert_true(vtm__input_eval(&in, 1, 1e9, &h) == -100);
    /* every sample exactly */
    for (int i = 0; i < 6; i++)
        assert_true(vtm__input_eval(&in, 0, ts_t[i], &h) == ts_a[i]);
}

static void test_input_previous(void **state)
{
    (void)state;
    vtm__input in = series(VTM__INTERP_PREVIOUS);
    int h = 0;
    assert_true(vtm__input_eval(&in, 1, -1, &h) == 800);
    assert_true(vtm__input_eval(&in, 1, 0, &h) == 800);
    assert_true(vtm__input_eval(&in, 1, 9.999, &h) == 800);
    assert_true(vtm__input_eval(&in, 1, 10, &h) == 2400); /* the new value at its time */
    assert_true(vtm__input_eval(&in, 1, 19.5, &h) == 2400);
    assert_true(vtm__input_eval(&in, 1, 44.9, &h) == 1000);
    assert_true(vtm__input_eval(&in, 1, 45, &h) == 0);
    assert_true(vtm__input_eval(&in, 1, 59.99, &h) == 0);
    assert_true(vtm__input_eval(&in, 1, 60, &h) == -100);
    assert_true(vtm__input_eval(&in, 1, 600, &h) == -100);
}

/* Hints: forward marching, stepping back, jumps, and nonsense hints, against
 * the plain scan. */
static void test_input_hints(void **state)
{
    (void)state;
    for (int ip = VTM__INTERP_LINEAR; ip <= VTM__INTERP_PREVIOUS; ip++) {
        vtm__input in = series((vtm__interp)ip);
        int h = 0;
        /* forwards in small steps, then backwards */
        for (double t = -3; t <= 65; t += 0.25) {
            assert_near(vtm__input_eval(&in, 0, t, &h), reference(&in, 0, t), 1e-13);
            assert_true(h >= 0 && h <= in.nt - 2);
        }
        for (double t = 65; t >= -3; t -= 0.3) {
            assert_near(vtm__input_eval(&in, 1, t, &h), reference(&in, 1, t), 1e-10);
            assert_true(h >= 0 && h <= in.nt - 2);
        }
        /* the hint lands on the interval of t */
        vtm__input_eval(&in, 0, 33, &h);
        assert_int_equal(h, 3);
        vtm__input_eval(&in, 0, 12, &h);
        assert_int_equal(h, 1);
        /* any hint value is safe */
        const int hints[] = {-100, -1, 0, 4, 5, 6, 1000};
        for (size_t k = 0; k < sizeof hints / sizeof hints[0]; k++) {
            h = hints[k];
            assert_near(vtm__input_eval(&in, 0, 47, &h), reference(&in, 0, 47), 1e-13);
            assert_int_equal(h, 4);
        }
        /* no hint at all */
        assert_near(vtm__input_eval(&in, 0, 47, NULL), reference(&in, 0, 47), 1e-13);
    }
}

/* A long series, a solver-like walk: forwards with retreats after "failed
 * steps", and random jumps. */
static void test_input_long_walk(void **state)
{
    (void)state;
    enum { N = 5000 };
    static double t[N], c[N];
    static double *cols[1] = {c};
    for (int i = 0; i < N; i++) {
        t[i] = i * 0.1 + (i % 5) * 0.013;
        c[i] = cos(0.37 * i);
    }
    vtm__input in = {0};
    in.nt = N;
    in.ncol = 1;
    in.t = t;
    in.col = cols;
    unsigned seed = 777;
    for (int ip = VTM__INTERP_LINEAR; ip <= VTM__INTERP_PREVIOUS; ip++) {
        in.interp = (vtm__interp)ip;
        int h = 0;
        double x = -1;
        for (int k = 0; k < 20000; k++) {
            seed = seed * 1103515245u + 12345u;
            int r = (int)((seed >> 10) % 100);
            if (r < 80)
                x += 0.037;                     /* forward step */
            else if (r < 95)
                x -= 0.05;                      /* step back */
            else
                x = -5 + (t[N - 1] + 10) * ((seed >> 4) % 10007) / 10007.0; /* jump */
            assert_near(vtm__input_eval(&in, 0, x, &h), reference(&in, 0, x), 1e-12);
        }
    }
}

static void test_input_edge_cases(void **state)
{
    (void)state;
    double t1[] = {5.0}, c1[] = {42.0};
    double *cols[1] = {c1};
    vtm__input in = {0};
    in.nt = 1;
    in.ncol = 1;
    in.t = t1;
    in.col = cols;
    int h = 3;
    assert_true(vtm__input_eval(&in, 0, -1, &h) == 42.0);
    assert_true(vtm__input_eval(&in, 0, 5, &h) == 42.0);
    assert_true(vtm__input_eval(&in, 0, 99, &h) == 42.0);
    assert_int_equal(h, 0);
    /* misuse gives NaN, not a crash */
    assert_true(isnan(vtm__input_eval(&in, 1, 0, &h)));
    assert_true(isnan(vtm__input_eval(&in, -1, 0, &h)));
    assert_true(isnan(vtm__input_eval(&in, 0, NAN, &h)));
    assert_true(isnan(vtm__input_eval(NULL, 0, 0, &h)));
    in.nt = 0;
    assert_true(isnan(vtm__input_eval(&in, 0, 0, &h)));
}

static void test_input_free(void **state)
{
    (void)state;
    vtm__input_free(NULL);
    /* as model.c builds one, and as it leaves one half-built */
    vtm__input *in = calloc(1, sizeof *in);
    assert_non_null(in);
    in->name = malloc(6);
    in->ncol = 2;
    in->nt = 3;
    in->t = calloc(3, sizeof(double));
    in->col = calloc(2, sizeof(double *));
    in->colname = calloc(2, sizeof(char *));
    in->unit = calloc(2, sizeof *in->unit);
    in->col[0] = calloc(3, sizeof(double));
    in->colname[0] = malloc(4); /* column 1 never allocated */
    vtm__input_free(in);
    in = calloc(1, sizeof *in);
    assert_non_null(in);
    in->ncol = 4; /* the arrays themselves failed */
    vtm__input_free(in);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_csv_basic),
        cmocka_unit_test(test_csv_fuel_cooler),
        cmocka_unit_test(test_csv_line_ends_and_bom),
        cmocka_unit_test(test_csv_empty),
        cmocka_unit_test(test_csv_errors),
        cmocka_unit_test(test_csv_large),
        cmocka_unit_test(test_input_linear),
        cmocka_unit_test(test_input_previous),
        cmocka_unit_test(test_input_hints),
        cmocka_unit_test(test_input_long_walk),
        cmocka_unit_test(test_input_edge_cases),
        cmocka_unit_test(test_input_free),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
