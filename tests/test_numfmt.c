/*
 * test_numfmt -- vtm__format_g writes exactly what snprintf("%.*g") writes: random
 * doubles of every exponent, the traces' magnitudes, decimal ties, powers of ten and
 * their neighbours, integers, zeros, subnormals, inf and nan, at 10 digits (the traces
 * CSV) and at every other precision, with "." and with a decimal comma.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "internal.h"

static uint64_t state = 0x9e3779b97f4a7c15ull;
static uint64_t next(void) /* xorshift64* */
{
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    return state * 2685821657736338717ull;
}

static int bad;

static void check(double x, int prec, const char *point)
{
    char want[512], got[512];
    snprintf(want, sizeof want, "%.*g", prec, x);
    if (strcmp(point, ".") != 0) { /* what printf writes in a locale with that point */
        char *p = strchr(want, '.');
        if (p) {
            char tail[512];
            snprintf(tail, sizeof tail, "%s", p + 1);
            snprintf(p, sizeof want - (size_t)(p - want), "%s%s", point, tail);
        }
    }
    int n = vtm__format_g(got, sizeof got, x, prec, point);
    if (n != (int)strlen(want) || strcmp(got, want) != 0) {
        if (bad++ < 20)
            print_error("%.17g (%a) at %d: got \"%s\", want \"%s\"\n", x, x, prec, got, want);
    }
}

static void test_random_bits(void **state_)
{
    bad = 0;
    for (int i = 0; i < 100000; i++) {
        uint64_t b = next();
        double x;
        memcpy(&x, &b, sizeof x);
        check(x, 10, ".");
        check(x, (int)(b % 17) + 1, ".");
    }
    assert_int_equal(bad, 0);
}

static void test_trace_magnitudes(void **state_)
{
    bad = 0;
    for (int i = 0; i < 100000; i++) {
        /* log-uniform over 1e-15 .. 1e25, both signs */
        double u = (double)(next() >> 11) / 9007199254740992.0;
        double x = pow(10.0, -15 + 40 * u) * ((next() & 1) ? -1 : 1);
        check(x, 10, ".");
        check(x, 6, ".");
        check(x, 17, ".");
        /* the same, rounded to few decimals (times, set points: 298.15, 3600) */
        double r = round(x * 1000) / 1000;
        check(r, 10, ".");
    }
    assert_int_equal(bad, 0);
}

static void test_edges(void **state_)
{
    bad = 0;
    double special[] = {0.0, -0.0, 1, -1, 0.5, 1.5, 2.5, 9.5, 10, 298.15, 1e-4, 1e-5,
                        9.9999999995e-5, 1e9, 1e10, 9999999999.5, 9999999998.5,
                        12345678905, 12345678915, 1e15, 1e16, 1e17, 1e22, 1e23, 1e300,
                        1e-300, 5e-324, 2.2250738585072014e-308, INFINITY, -INFINITY, NAN,
                        0.1, 0.2, 0.3, 1.0 / 3, 2.0 / 3, 123456789.5, 0.000123456789,
                        4503599627370496.5, 9007199254740993.0, 1.7976931348623157e308};
    for (size_t i = 0; i < sizeof special / sizeof special[0]; i++)
        for (int p = 1; p <= 17; p++) {
            check(special[i], p, ".");
            check(-special[i], p, ".");
        }
    /* powers of ten and their neighbours, halfway cases k + 0.5 at every scale */
    for (int k = -20; k <= 30; k++) {
        double x = pow(10.0, k);
        for (int p = 1; p <= 17; p++) {
            check(x, p, ".");
            check(nextafter(x, 0), p, ".");
            check(nextafter(x, INFINITY), p, ".");
        }
    }
    for (long i = 0; i < 100000; i++) {
        double x = (double)(next() % 100000000000ull) + 0.5;
        check(x, 10, ".");
        check(ldexp((double)(next() >> 11), -(int)(next() % 60)), 10, ".");
        check((double)(int64_t)(next() >> 8), 10, ".");
    }
    assert_int_equal(bad, 0);
}

static void test_decimal_comma(void **state_)
{
    bad = 0;
    for (int i = 0; i < 20000; i++) {
        double u = (double)(next() >> 11) / 9007199254740992.0;
        check(pow(10.0, -8 + 20 * u), 10, ",");
    }
    check(298.15, 10, ",");
    check(1e-7, 10, ",");
    assert_int_equal(bad, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_bits),
        cmocka_unit_test(test_trace_magnitudes),
        cmocka_unit_test(test_edges),
        cmocka_unit_test(test_decimal_comma),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
