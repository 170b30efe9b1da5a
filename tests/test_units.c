/*
 * test_units.c -- quantities and units (units.c): the contract's examples
 * with their exact SI values, the SI names of "*" quantities, table and
 * input columns, output conversions, and the errors a model author sees.
 */
#define _POSIX_C_SOURCE 200809L /* setenv */

#include <locale.h>
#include <malloc.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <udunits2.h>

#include "internal.h"
#include "units.h"

#define assert_near(got, want, tol)                                                         \
    do {                                                                                    \
        double g_ = (got), w_ = (want), t_ = (tol);                                         \
        if (!(fabs(g_ - w_) <= t_))                                                         \
            fail_msg("%s = %.17g, want %.17g +- %.3g", #got, g_, w_, t_);                   \
    } while (0)

#define assert_rel(got, want, rel) assert_near(got, want, fabs((double)(want)) * (rel))

static const double PI = 3.14159265358979323846;

/* One context for the file; its unit system is loaded on first use. */
static vtm_ctx ctx;

static int teardown(void **state)
{
    (void)state;
    vtm__units_free(&ctx);
    return 0;
}

/* vtm__quantity expecting success; returns the SI value. */
static double q(const char *text, const char *unit)
{
    char msg[512] = "", si[64] = "";
    double v = NAN;
    if (vtm__quantity(&ctx, text, unit, &v, si, sizeof si, msg, sizeof msg) != 0)
        fail_msg("vtm__quantity(\"%s\", \"%s\") failed: %s", text, unit, msg);
    return v;
}

/* vtm__quantity with unit "*": value and SI name. */
static double q_any(const char *text, char *si, size_t size)
{
    char msg[512] = "";
    double v = NAN;
    if (vtm__quantity(&ctx, text, "*", &v, si, size, msg, sizeof msg) != 0)
        fail_msg("vtm__quantity(\"%s\", \"*\") failed: %s", text, msg);
    return v;
}

/* vtm__quantity expecting failure; returns the message. */
static const char *q_err(const char *text, const char *unit)
{
    static char msg[512];
    double v = 12345;
    msg[0] = 0;
    if (vtm__quantity(&ctx, text, unit, &v, NULL, 0, msg, sizeof msg) == 0)
        fail_msg("vtm__quantity(\"%s\", \"%s\") succeeded with %.17g", text, unit, v);
    assert_true(v == 12345); /* untouched on failure */
    assert_true(msg[0] != 0);
    return msg;
}

static void assert_contains(const char *s, const char *part)
{
    if (!strstr(s, part))
        fail_msg("\"%s\" does not contain \"%s\"", s, part);
}

/* ---- Numbers -------------------------------------------------------------- */

static void test_is_number(void **state)
{
    (void)state;
    double v;
    const struct {
        const char *text;
        double want;
    } good[] = {{"1e-4", 1e-4}, {"-3", -3}, {" 2.5 ", 2.5}, {"+.5", 0.5},    {"5.", 5},
                {"1E3", 1000},  {"0", 0},   {"-0.0", 0},    {"\t7\n", 7},    {"3.0e9", 3e9},
                {"1e-400", 0}};
    for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
        v = -1;
        if (!vtm__is_number(good[i].text, &v))
            fail_msg("\"%s\" is a number", good[i].text);
        assert_near(v, good[i].want, fabs(good[i].want) * 1e-15);
    }
    const char *bad[] = {"",    " ",   "abc", "1.2.3", "0x10",  "inf", "-inf", "nan", "1e400",
                         "5 K", "1e",  "--1", ".",     "e5",    "1,5", "2 3",  "+",   "1e+"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        v = 99;
        if (vtm__is_number(bad[i], &v))
            fail_msg("\"%s\" is not a number", bad[i]);
        assert_true(v == 99);
    }
    assert_false(vtm__is_number(NULL, &v));
    assert_true(vtm__is_number("42", NULL));
}

/* A program may run with a decimal comma; model files still use a point. */
static void test_number_locale(void **state)
{
    (void)state;
    const char *names[] = {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "de_DE"};
    const char *got = NULL;
    for (size_t i = 0; i < 4 && !got; i++)
        got = setlocale(LC_NUMERIC, names[i]);
    if (!got) {
        setlocale(LC_NUMERIC, "C");
        skip(); /* no such locale installed */
    }
    double v = 0;
    int ok = vtm__is_number("2.5", &v);
    double w = 0;
    char msg[256];
    int rc = vtm__quantity(&ctx, "1.5 bar", "Pa", &w, NULL, 0, msg, sizeof msg);
    setlocale(LC_NUMERIC, "C");
    assert_true(ok);
    assert_true(v == 2.5);
    assert_int_equal(rc, 0);
    assert_true(w == 150000.0);
}

/* ---- Quantities ------------------------------------------------------------ */

static void test_contract_examples(void **state)
{
    (void)state;
    assert_near(q("8 L", "m^3"), 0.008, 1e-18);
    assert_near(q("25 degC", "K"), 298.15, 1e-12);
    assert_rel(q("2000 rpm", "rad/s"), 2000 * 2 * PI / 60, 1e-15); /* 209.43951023931953 */
    assert_near(q("2000 rpm", "rad/s"), 209.4395102393195, 1e-12);
    assert_true(q("1.5 bar", "Pa") == 150000.0);
    assert_rel(q("20 L/min", "m^3/s"), 20.0 / 60000.0, 1e-15);   /* 3.3333e-4 */
    assert_true(q("3.7 kW/K", "W/K") == 3700.0);
    assert_true(q("50 kJ/K", "J/K") == 50000.0);
    assert_true(q("3.0e9 Pa*s^2/m^6", "Pa*s^2/m^6") == 3.0e9);
    assert_true(q("300 rad/s", "rad/s") == 300.0);
    assert_rel(q("28.97 g/mol", "kg/mol"), 0.02897, 1e-15);
    assert_true(q("3600 J/(kg*K)", "J/(kg*K)") == 3600.0);
    assert_true(q("1040 kg/m^3", "kg/m^3") == 1040.0);
    assert_true(q("2 L", "m^3") == 0.002);
    assert_true(q("20 degC", "K") == 293.15);
    assert_true(q("1 kJ/K", "J/K") == 1000.0);
    assert_true(q("3600 s", "s") == 3600.0);
    assert_true(q("1 s", "s") == 1.0);
}

static void test_more_units(void **state)
{
    (void)state;
    assert_near(q("-40 degF", "K"), 233.15, 1e-12);
    assert_near(q("-40 degF", "degC"), -40.0, 1e-12);
    assert_near(q("300 K", "degC"), 26.85, 1e-12);
    assert_near(q("25 °C", "K"), 298.15, 1e-12); /* UTF-8 */
    assert_rel(q("100 km/h", "m/s"), 100 / 3.6, 1e-15);
    assert_rel(q("60 mph", "m/s"), 60 * 0.44704, 1e-15); /* mile/hour, not milli-phot */
    assert_true(q("1 kWh", "J") == 3.6e6);
    assert_true(q("2 MWh", "J") == 7.2e9);
    assert_true(q("1 h", "s") == 3600.0);
    assert_true(q("90 min", "s") == 5400.0);
    assert_rel(q("36 kg/h", "kg/s"), 0.01, 1e-15);
    assert_true(q("250 kPa", "Pa") == 250000.0);
    assert_rel(q("1 atm", "Pa"), 101325, 1e-15);
    assert_true(q("500 mL", "m^3") == 500 * 1e-6);
    assert_true(q("2 kW/degC", "W/K") == 2000.0); /* inside a product a degree is a difference */
    assert_true(q("4186 J/(kg*degC)", "J/(kg*K)") == 4186.0);
    assert_rel(q("180 degree/s", "rad/s"), PI, 1e-15);
    /* declared without the radian, as pump R1 [Pa*s^2] (dp = R1 w^2, w in rad/s):
     * 0.5 Pa/rpm^2 = 0.5 Pa / (2 pi/60 rad/s)^2 */
    assert_rel(q("0.5 Pa/rpm^2", "Pa*s^2"), 0.5 / pow(2 * PI / 60, 2), 1e-14);
    assert_rel(q("2000 rpm", "1/s"), 2000 * 2 * PI / 60, 1e-15);
    assert_true(q("8 kg m-3", "kg/m^3") == 8.0); /* udunits' own product syntax */
    assert_true(q("8 kg.m-3", "kg/m^3") == 8.0);
    assert_true(q("5 Pa.s2.m-6", "Pa*s^2/m^6") == 5.0);
    assert_true(q("10 W/m^2/K", "W/(m^2*K)") == 10.0);
    assert_true(q("  8 L  ", "m^3") == 0.008); /* spaces around */
    assert_true(q("8L", "m^3") == 0.008);      /* and none between */
    assert_true(q("1e3 L", "m^3") == 1.0);
}

static void test_plain_numbers(void **state)
{
    (void)state;
    char si[64], msg[128];
    double v;
    /* a plain number is SI already, whatever the unit, and needs no unit system */
    vtm_ctx fresh;
    memset(&fresh, 0, sizeof fresh);
    assert_int_equal(vtm__quantity(&fresh, "298.15", "K", &v, si, sizeof si, msg, sizeof msg), 0);
    assert_true(v == 298.15);
    assert_string_equal(si, "K");
    assert_int_equal(vtm__quantity(&fresh, " -2e9 ", "Pa*s^2/m^6", &v, si, sizeof si, msg,
                                   sizeof msg), 0);
    assert_true(v == -2e9);
    assert_string_equal(si, "Pa*s^2/m^6");
    assert_int_equal(vtm__quantity(&fresh, "7", "*", &v, si, sizeof si, msg, sizeof msg), 0);
    assert_true(v == 7);
    assert_string_equal(si, "1");
    assert_null(fresh.units);
    vtm__units_free(&fresh);
}

static void test_dimensionless(void **state)
{
    (void)state;
    assert_true(q("0.85", "1") == 0.85);
    assert_true(q("85 %", "1") == 0.85);
    assert_true(q("85%", "1") == 0.85);
    assert_true(q("50 percent", "1") == 0.5);
    assert_true(q("3 1", "1") == 3);
    assert_true(q("3 -", "1") == 3); /* "-", as in "[-]": no unit */
    assert_string_equal(q_err("2 m", "1"), "unit \"m\" of 2 m is not a dimensionless number (1)");
    /* a parameter declared without an angle takes one (as udunits does) */
    assert_true(q("1 rad", "1") == 1.0);
}

static void test_any_unit(void **state)
{
    (void)state;
    const struct {
        const char *text, *si;
        double want;
    } cases[] = {
        {"25 degC", "K", 298.15},
        {"2000 rpm", "rad/s", 2000 * 2 * PI / 60},
        {"20 L/min", "m^3/s", 20.0 / 60000},
        {"3.7 kW/K", "W/K", 3700},
        {"50 kJ/K", "J/K", 50000},
        {"1.5 bar", "Pa", 150000},
        {"3.0e9 Pa*s^2/m^6", "Pa*s^2/m^6", 3e9},
        {"2 Pa*s/m^3", "Pa*s/m^3", 2},
        {"28.97 g/mol", "kg/mol", 0.02897},
        {"3600 J/(kg*K)", "J/(kg*K)", 3600},
        {"1040 kg/m^3", "kg/m^3", 1040},
        {"36 kg/h", "kg/s", 0.01},
        {"100 km/h", "m/s", 100 / 3.6},
        {"2 h", "s", 7200},
        {"5 kW", "W", 5000},
        {"1 kWh", "J", 3.6e6},
        {"2 N*m", "J", 2},
        {"9.81 m/s^2", "m/s^2", 9.81},
        {"3 W/m^2/K", "W/(m^2*K)", 3},
        {"0.6 W/(m*K)", "W/(m*K)", 0.6},
        {"1e-3 Pa*s", "Pa*s", 1e-3},
        {"4 m^2", "m^2", 4},
        {"50 %", "1", 0.5},
        {"50 Hz", "1/s", 50},
        {"6 1/min", "1/s", 0.1},
        {"2 K/min", "K/s", 2.0 / 60},
        {"0.01 K/W", "K/W", 0.01},
        {"1 1/K", "1/K", 1},
        {"5 kg*m^2", "kg*m^2", 5},
        {"2 Pa*s^2", "Pa*s^2", 2},
        {"1 sr", "rad^2", 1},
        {"2 m^-1", "1/m", 2},
        {"3 kg*m/s", "kg*m/s", 3},
        {"1 W/(m^2*K^4)", "kg/(s^3*K^4)", 1},
        {"7 mol/s", "mol/s", 7},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char si[64] = "";
        double v = q_any(cases[i].text, si, sizeof si);
        if (strcmp(si, cases[i].si) != 0)
            fail_msg("\"%s\": SI unit %s, want %s", cases[i].text, si, cases[i].si);
        assert_rel(v, cases[i].want, 1e-15);
    }
}

static void test_si_unit_of_concrete(void **state)
{
    (void)state;
    char si[64] = "x", msg[128];
    double v;
    assert_int_equal(vtm__quantity(&ctx, "8 L", "m^3", &v, si, sizeof si, msg, sizeof msg), 0);
    assert_string_equal(si, "m^3");
    assert_int_equal(vtm__quantity(&ctx, "25 degC", "K", &v, si, sizeof si, msg, sizeof msg), 0);
    assert_string_equal(si, "K");
    /* NULL outputs are fine */
    assert_int_equal(vtm__quantity(&ctx, "8 L", "m^3", NULL, NULL, 0, NULL, 0), 0);
    assert_int_equal(vtm__quantity(&ctx, "8 kg", "m^3", NULL, NULL, 0, NULL, 0), -1);
}

static void test_errors(void **state)
{
    (void)state;
    /* the contract's bad unit (05_bad_unit.yaml) */
    assert_string_equal(q_err("8 kg", "m^3"), "unit \"kg\" of 8 kg is not a volume (m^3)");
    assert_string_equal(q_err("25 degC", "Pa"), "unit \"degC\" of 25 degC is not a pressure (Pa)");
    assert_string_equal(q_err("1 bar", "K"), "unit \"bar\" of 1 bar is not a temperature (K)");
    assert_string_equal(q_err("3 kW", "W/K"),
                        "unit \"kW\" of 3 kW is not a thermal conductance (W/K)");
    assert_string_equal(q_err("3 kW", "kg/s"), "unit \"kW\" of 3 kW is not a mass flow (kg/s)");
    assert_string_equal(q_err("3 kW", "J/K"), "unit \"kW\" of 3 kW is not a heat capacity (J/K)");
    assert_string_equal(q_err("2 L/min", "kg/s"),
                        "unit \"L/min\" of 2 L/min is not a mass flow (kg/s)");
    assert_string_equal(q_err("5 m", "s"), "unit \"m\" of 5 m is not a time (s)");
    assert_string_equal(q_err("5 kg", "Pa*s^2/m^6"),
                        "unit \"kg\" of 5 kg is not a quadratic flow resistance (Pa*s^2/m^6)");
    assert_string_equal(q_err("5 kg", "Pa*s^2/kg^2"), "unit \"kg\" of 5 kg does not convert to "
                                                      "Pa*s^2/kg^2");
    /* angles: udunits converts 1 Hz into 1 rad/s; we do not */
    assert_string_equal(q_err("50 Hz", "rad/s"),
                        "unit \"Hz\" of 50 Hz is not an angular speed (rad/s)");
    assert_contains(q_err("50 1/s", "rad/s"), "angular speed");
    assert_contains(q_err("5 1/min", "rad/s"), "angular speed");
    /* unknown units and garbage */
    assert_string_equal(q_err("5 furlongz", "m"), "unknown unit \"furlongz\" in \"5 furlongz\"");
    assert_contains(q_err("abc", "K"), "\"abc\" is not a quantity");
    assert_contains(q_err("", "K"), "is not a quantity");
    assert_contains(q_err("L", "m^3"), "\"L\" is not a quantity");
    assert_contains(q_err("5 kg/s/", "kg/s"), "is not a unit");
    assert_contains(q_err("5 (kg", "kg"), "is not a unit");
    assert_contains(q_err("1e400 K", "K"), "out of range");
    assert_contains(q_err("nan K", "K"), "is not a quantity");
    assert_contains(q_err("1 s since 2000-01-01", "s"), "time stamps");
    assert_contains(q_err("1 lg(re 1 mW)", "W"), "logarithmic");
    char msg[64];
    assert_int_equal(vtm__quantity(&ctx, NULL, "K", NULL, NULL, 0, msg, sizeof msg), -1);
    /* a message that does not fit is cut, not overrun */
    char tiny[8];
    memset(tiny, 'x', sizeof tiny);
    assert_int_equal(vtm__quantity(&ctx, "8 kg", "m^3", NULL, NULL, 0, tiny, sizeof tiny), -1);
    assert_int_equal(strlen(tiny), 7);
}

/* ---- SI forms of columns, and output units -------------------------------- */

static void unit_si(const char *unit, const char *want_si, double want_a, double want_b)
{
    char si[64] = "", msg[256] = "";
    double a = NAN, b = NAN;
    if (vtm__unit_si(&ctx, unit, si, sizeof si, &a, &b, msg, sizeof msg) != 0)
        fail_msg("vtm__unit_si(\"%s\"): %s", unit, msg);
    if (strcmp(si, want_si) != 0)
        fail_msg("vtm__unit_si(\"%s\") = %s, want %s", unit, si, want_si);
    assert_rel(a, want_a, 1e-15);
    assert_rel(b, want_b, 1e-15);
}

static void test_unit_si(void **state)
{
    (void)state;
    unit_si("degC", "K", 1, 273.15);
    unit_si("K", "K", 1, 0);
    unit_si("degF", "K", 5.0 / 9, 459.67 * 5 / 9);
    unit_si("km/h", "m/s", 1 / 3.6, 0);
    unit_si("rpm", "rad/s", 2 * PI / 60, 0);
    unit_si("kg/s", "kg/s", 1, 0);
    unit_si("kg/h", "kg/s", 1 / 3600.0, 0);
    unit_si("kW/K", "W/K", 1000, 0);
    unit_si("kW", "W", 1000, 0);
    unit_si("L/min", "m^3/s", 1 / 60000.0, 0);
    unit_si("bar", "Pa", 1e5, 0);
    unit_si("s", "s", 1, 0);
    unit_si("min", "s", 60, 0);
    unit_si("h", "s", 3600, 0);
    unit_si("%", "1", 0.01, 0);
    unit_si("1", "1", 1, 0);
    unit_si("", "1", 1, 0);
    unit_si("-", "1", 1, 0);
    unit_si(" kg/s ", "kg/s", 1, 0);
    unit_si("kWh", "J", 3.6e6, 0);
    unit_si("Hz", "1/s", 1, 0);
    unit_si("g/mol", "kg/mol", 1e-3, 0);
    /* degC to K exactly: 1 and 273.15, no cancellation */
    char si[16], msg[256];
    double a, b;
    assert_int_equal(vtm__unit_si(&ctx, "degC", si, sizeof si, &a, &b, msg, sizeof msg), 0);
    assert_true(a == 1.0 && b == 273.15);
    assert_true(25 * a + b == 298.15);
    /* errors */
    assert_int_equal(vtm__unit_si(&ctx, "furlongz", si, sizeof si, &a, &b, msg, sizeof msg), -1);
    assert_string_equal(msg, "unknown unit \"furlongz\"");
    assert_int_equal(vtm__unit_si(&ctx, "m/", si, sizeof si, &a, &b, msg, sizeof msg), -1);
    assert_contains(msg, "is not a unit");
    char small[4];
    assert_int_equal(vtm__unit_si(&ctx, "J/(kg*K)", small, sizeof small, &a, &b, msg, sizeof msg),
                     -1);
    assert_contains(msg, "too long");
}

/* Every SI name is a fixed point: it parses, and is its own SI form. */
static void test_si_names_round_trip(void **state)
{
    (void)state;
    const char *units[] = {"degC",  "rpm",     "L/min",      "kW/K",  "kJ/K",    "bar",
                           "g/mol", "J/(kg*K)", "Pa*s^2/m^6", "km/h",  "kg/h",    "W/m^2/K",
                           "lx",    "sr",      "ohm",        "V",     "A*s",     "K/min",
                           "mph",   "kWh",     "m^-1",       "1/rpm", "degree/s", "W/(m^2*K^4)",
                           "kg*m/s", "Pa/K",   "N*m/rad",    "%",     "mol",     "cd"};
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
        char si[64], si2[64], msg[256];
        double a, b, a2, b2;
        if (vtm__unit_si(&ctx, units[i], si, sizeof si, &a, &b, msg, sizeof msg))
            fail_msg("%s: %s", units[i], msg);
        if (vtm__unit_si(&ctx, si, si2, sizeof si2, &a2, &b2, msg, sizeof msg))
            fail_msg("%s -> %s: %s", units[i], si, msg);
        if (strcmp(si, si2) != 0)
            fail_msg("%s -> %s -> %s", units[i], si, si2);
        assert_true(a2 == 1.0 && b2 == 0.0);
        assert_int_equal(vtm__unit_compatible(&ctx, units[i], si, msg, sizeof msg), 1);
    }
}

/* The affine map of vtm__unit_si agrees with udunits' converter (which
 * vtm__quantity uses). */
static void test_affine_matches_converter(void **state)
{
    (void)state;
    const char *units[] = {"degC", "degF", "rpm",  "L/min", "kW/K", "bar",  "km/h", "mph",
                           "kWh",  "min",  "kg/h", "%",     "mL",   "psi",  "cal",  "hp",
                           "kcal/h", "degree/s", "cm^3", "K"};
    const double vals[] = {-40, 0, 1, 7.5, 1234.5};
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
        char si[64], msg[256], text[64];
        double a, b;
        assert_int_equal(vtm__unit_si(&ctx, units[i], si, sizeof si, &a, &b, msg, sizeof msg), 0);
        for (size_t k = 0; k < sizeof vals / sizeof vals[0]; k++) {
            snprintf(text, sizeof text, "%.17g %s", vals[k], units[i]);
            double want = vals[k] * a + b, got = q(text, si);
            assert_near(got, want, 1e-13 * (fabs(want) + fabs(b) + 1));
        }
    }
}

static void converter(const char *si, const char *unit, double want_a, double want_b)
{
    char msg[256] = "";
    double a = NAN, b = NAN;
    if (vtm__unit_converter(&ctx, si, unit, &a, &b, msg, sizeof msg) != 0)
        fail_msg("vtm__unit_converter(%s, %s): %s", si, unit, msg);
    assert_rel(a, want_a, 1e-15);
    assert_rel(b, want_b, 1e-15);
}

static void test_unit_converter(void **state)
{
    (void)state;
    char msg[256];
    double a, b;
    assert_int_equal(vtm__unit_converter(&ctx, "K", "degC", &a, &b, msg, sizeof msg), 0);
    assert_true(a == 1.0 && b == -273.15); /* exactly */
    assert_int_equal(vtm__unit_converter(&ctx, "W", "kW", &a, &b, msg, sizeof msg), 0);
    assert_true(a == 0.001 && b == 0.0);
    converter("K", "degF", 1.8, -459.67);
    converter("rad/s", "rpm", 60 / (2 * PI), 0);
    converter("Pa", "bar", 1e-5, 0);
    converter("m^3/s", "L/min", 60000, 0);
    converter("W/K", "kW/K", 1e-3, 0);
    converter("J", "kWh", 1 / 3.6e6, 0);
    converter("s", "h", 1 / 3600.0, 0);
    converter("1", "%", 100, 0);
    converter("K", "K", 1, 0);
    converter("m/s", "km/h", 3.6, 0);
    assert_int_equal(vtm__unit_converter(&ctx, "kg/s", "W", &a, &b, msg, sizeof msg), -1);
    assert_string_equal(msg, "unit \"W\" is not a mass flow (kg/s)");
    assert_int_equal(vtm__unit_converter(&ctx, "rad/s", "Hz", &a, &b, msg, sizeof msg), -1);
    assert_string_equal(msg, "unit \"Hz\" is not an angular speed (rad/s)");
    assert_int_equal(vtm__unit_converter(&ctx, "rad/s", "1/min", &a, &b, msg, sizeof msg), -1);
    converter("rad/s", "degree/s", 180 / PI, 0);
    assert_int_equal(vtm__unit_converter(&ctx, "K", "furlongz", &a, &b, msg, sizeof msg), -1);
    assert_string_equal(msg, "unknown unit \"furlongz\"");
}

static void test_unit_compatible(void **state)
{
    (void)state;
    char msg[256];
    assert_int_equal(vtm__unit_compatible(&ctx, "rad/s", "rpm", msg, sizeof msg), 1);
    assert_int_equal(vtm__unit_compatible(&ctx, "K", "degC", msg, sizeof msg), 1);
    assert_int_equal(vtm__unit_compatible(&ctx, "kg/s", "g/s", msg, sizeof msg), 1);
    assert_int_equal(vtm__unit_compatible(&ctx, "1", "%", msg, sizeof msg), 1);
    assert_int_equal(vtm__unit_compatible(&ctx, "1/s", "Hz", msg, sizeof msg), 1);
    assert_int_equal(vtm__unit_compatible(&ctx, "rad/s", "1/s", msg, sizeof msg), 0);
    assert_int_equal(vtm__unit_compatible(&ctx, "W", "W/K", msg, sizeof msg), 0);
    assert_int_equal(vtm__unit_compatible(&ctx, "1", "rad", msg, sizeof msg), 0);
    assert_int_equal(vtm__unit_compatible(&ctx, "W", "nonsense_unit", msg, sizeof msg), -1);
    assert_contains(msg, "nonsense_unit");
}

/* ---- udunits housekeeping --------------------------------------------------- */

static int handler_calls;
static int counting_handler(const char *fmt, va_list args)
{
    (void)fmt, (void)args;
    handler_calls++;
    return 0;
}

static void test_udunits_quiet_and_restored(void **state)
{
    (void)state;
    char msg[256];
    ut_error_message_handler old = ut_set_error_message_handler(counting_handler);
    handler_calls = 0;
    assert_int_equal(vtm__quantity(&ctx, "5 furlongz", "m", NULL, NULL, 0, msg, sizeof msg), -1);
    assert_int_equal(vtm__unit_si(&ctx, "m/", NULL, 0, NULL, NULL, msg, sizeof msg), -1);
    assert_int_equal(vtm__unit_converter(&ctx, "K", "(", NULL, NULL, msg, sizeof msg), -1);
    assert_int_equal(handler_calls, 0);
    /* the program's handler is back */
    ut_error_message_handler now = ut_set_error_message_handler(old);
    assert_true(now == counting_handler);
}

static void test_units_lifetime(void **state)
{
    (void)state;
    vtm_ctx c;
    memset(&c, 0, sizeof c);
    vtm__units_free(NULL);
    vtm__units_free(&c); /* never loaded */
    double v;
    char msg[256];
    /* a cached unit needs no database (units_cache.h); one the cache lacks loads it */
    assert_int_equal(vtm__quantity(&c, "8 L", "m^3", &v, NULL, 0, msg, sizeof msg), 0);
    assert_true(v == 0.008);
    assert_null(c.units);
    assert_int_equal(vtm__quantity(&c, "2 fathom", "m", &v, NULL, 0, msg, sizeof msg), 0);
    assert_non_null(c.units);
    struct ut_system *first = c.units;
    assert_int_equal(vtm__quantity(&c, "3 fathom", "m", &v, NULL, 0, msg, sizeof msg), 0);
    assert_ptr_equal(c.units, first); /* loaded once */
    vtm__units_free(&c);
    assert_null(c.units);
    vtm__units_free(&c);
    /* no context */
    assert_int_equal(vtm__quantity(NULL, "8 L", "m^3", &v, NULL, 0, msg, sizeof msg), -1);
}

static void test_missing_database(void **state)
{
    (void)state;
    const char *saved = getenv("UDUNITS2_XML_PATH");
    char *keep = saved ? strdup(saved) : NULL;
    setenv("UDUNITS2_XML_PATH", "/nonexistent/udunits2.xml", 1);
    vtm_ctx c;
    memset(&c, 0, sizeof c);
    char msg[256];
    double v;
    int rc = vtm__quantity(&c, "8 L", "m^3", &v, NULL, 0, msg, sizeof msg);
    if (keep)
        setenv("UDUNITS2_XML_PATH", keep, 1);
    else
        unsetenv("UDUNITS2_XML_PATH");
    free(keep);
    assert_int_equal(rc, -1);
    assert_contains(msg, "UDUNITS2_XML_PATH");
    assert_contains(msg, "/nonexistent/udunits2.xml");
    assert_null(c.units);
    /* plain numbers still work without a database */
    assert_int_equal(vtm__quantity(&c, "8", "m^3", &v, NULL, 0, msg, sizeof msg), 0);
}

/* Found by tests/fuzz/fuzz_units: udunits leaks the name after a factor of zero ("5 0m":
 * its lexer strdup()s "m", the failed product drops it) and reads "m)" as m. Units with
 * either are refused before udunits sees them, with a message; a zero origin after a
 * shift still parses, and so do exponents written without '^'. The leak is measured with
 * glibc's mallinfo2 (in-use bytes after 500 refusals; before the fix they grew by 500
 * small blocks, 7920 bytes); under ASan mallinfo2 reads 0 and LeakSanitizer checks. */
static void test_zero_factor_and_stray_paren(void **state)
{
    (void)state;
    char msg[512], si[64];
    double a, b;
    assert_contains(q_err("5 0m", "m"), "factor of zero");
    assert_contains(q_err("5 kg 0m", "kg*m"), "factor of zero");
    assert_contains(q_err("5 m/0m", "1"), "factor of zero");
    assert_contains(q_err("5 1e-400m", "m"), "factor of zero");
    assert_contains(q_err("5 d55+0Hm", "1"), "factor of zero"); /* after an exponent */
    assert_contains(q_err("8 m)", "m"), "')' without its '('");
    assert_contains(q_err("8 kg/s)", "kg/s"), "')' without its '('");
    assert_int_equal(vtm__unit_si(&ctx, "0Hz", si, sizeof si, &a, &b, msg, sizeof msg), -1);
    assert_contains(msg, "factor of zero");
    assert_int_equal(vtm__unit_compatible(&ctx, "m", "m 0m", msg, sizeof msg), -1);
    assert_contains(msg, "factor of zero");
    /* still units: exponents without '^', numbers as factors, parentheses that match */
    assert_near(q("2 m2", "m^2"), 2.0, 0);
    assert_near(q("2 s-1", "1/s"), 2.0, 0);
    assert_near(q("3 (kg)/(s)", "kg/s"), 3.0, 0);
    assert_near(q("1 0.5 m", "m"), 0.5, 0);
    assert_near(q("1 10 m", "m"), 10.0, 0);
    assert_int_equal(vtm__unit_si(&ctx, "K @ 0", si, sizeof si, &a, &b, msg, sizeof msg), 0);
    assert_string_equal(si, "K");
    assert_near(a, 1.0, 0);
    assert_near(b, 0.0, 0);

    for (int i = 0; i < 20; i++) /* warm up: udunits' lexer buffers, our first messages */
        (void)q_err("5 0m", "m");
    size_t before = mallinfo2().uordblks;
    for (int i = 0; i < 500; i++)
        (void)q_err(i % 2 ? "5 0m" : "5 kg 0Hz", "m");
    size_t after = mallinfo2().uordblks;
    if (after > before + 256)
        fail_msg("500 refused units kept %zu bytes", after - before);
}

/* The exact fast path of number parsing gives strtod's double, bit for bit: random
 * decimals of 1-25 digits, with points and exponents, and the edges of the fast path
 * (2^53, 19 digits, 10^22). */
static void test_numbers_as_strtod(void **state)
{
    (void)state;
    uint64_t x = 0x2545f4914f6cdd1dull;
    char text[96];
    int bad = 0;
    const char *edges[] = {"9007199254740992", "9007199254740993", "9007199254740991.5",
                           "1234567890123456789", "12345678901234567890", "1e22", "1e23",
                           "4.9e-324", "1.7976931348623157e308", "-0", "-0.0", "0e5",
                           "000000000000000000000000012.5", "0.0000000000000000000000123",
                           "123456789012345678e-22", "1.5e-22", "1.5e-23", "+7.25", "298.15",
                           "1e-400", "3.141592653589793238462643383279"};
    for (size_t i = 0; i < sizeof edges / sizeof edges[0]; i++) {
        double v = NAN, want = strtod(edges[i], NULL);
        int ok = vtm__is_number(edges[i], &v);
        if (isfinite(want) && (!ok || memcmp(&v, &want, sizeof v) != 0)) {
            print_error("%s: %.17g, strtod %.17g\n", edges[i], v, want);
            bad++;
        }
    }
    for (int i = 0; i < 200000; i++) {
        x ^= x >> 12, x ^= x << 25, x ^= x >> 27;
        uint64_t r = x * 2685821657736338717ull;
        int nd = 1 + (int)(r % 25), point = (int)((r >> 5) % (nd + 2)), o = 0;
        if (r >> 63)
            text[o++] = '-';
        uint64_t d = r;
        for (int k = 0; k < nd; k++) {
            if (k == point)
                text[o++] = '.';
            if (k % 12 == 11)
                d = d * 6364136223846793005ull + 1442695040888963407ull;
            text[o++] = (char)('0' + (d >> 20) % 10);
            d /= 10;
        }
        if ((r >> 40) % 3 == 0)
            o += snprintf(text + o, sizeof text - o, "e%d", (int)((r >> 44) % 61) - 30);
        text[o] = 0;
        double v = NAN, want = strtod(text, NULL);
        if (!vtm__is_number(text, &v) || memcmp(&v, &want, sizeof v) != 0) {
            if (bad++ < 10)
                print_error("%s: %.17g, strtod %.17g\n", text, v, want);
        }
    }
    assert_int_equal(bad, 0);
}

/* ---- The cache of udunits' answers (units_cache.h) ------------------------------ */

static int same_double(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* Every entry is what udunits answers now, field for field and bit for bit; between every
 * two entries of one dimension the conversion is ut_get_converter's, bit for bit, and
 * udunits finds them convertible; a cached unit's SI name is cached too. */
static void test_cache_agrees_with_udunits(void **state)
{
    (void)state;
    char msg[512], si[256];
    assert_true(vtm__units_cache_count > 100);
    vtm__cached_unit u;
    for (int i = 0; i < vtm__units_cache_count; i++) {
        const vtm__cached_unit *c = &vtm__units_cache[i];
        if (i > 0)
            assert_true(strcmp(vtm__units_cache[i - 1].text, c->text) < 0); /* sorted */
        assert_ptr_equal(vtm__units_cached(&ctx, c->text), c); /* valid here, found */
        if (vtm__units_answer(&ctx, c->text, 0, &u, si, sizeof si, msg, sizeof msg))
            fail_msg("\"%s\": %s", c->text, msg);
        for (int k = 0; k < 8; k++)
            if (u.e[k] != c->e[k])
                fail_msg("\"%s\": power %d is %d, cached %d", c->text, k, u.e[k], c->e[k]);
        if (u.other != c->other || u.galilean != c->galilean || !same_double(u.a, c->a) ||
            !same_double(u.b, c->b) || !same_double(u.scale, c->scale) ||
            !same_double(u.offset, c->offset))
            fail_msg("\"%s\": udunits says a %a b %a scale %a offset %a, cached %a %a %a %a",
                     c->text, u.a, u.b, u.scale, u.offset, c->a, c->b, c->scale, c->offset);
        if (si[0] && !vtm__units_cached(&ctx, si))
            fail_msg("\"%s\": its SI name %s is not cached", c->text, si);
    }
    assert_non_null(ctx.units); /* the uncached answers loaded the database */
    static const double values[] = {0, 1, -1, 0.1, 8, 25, -40, 85, 298.15, 1e-3, 2000,
                                    12345.678, 1.5e5, 3.6e6, 1e-9, 6.02e23};
    int pairs = 0;
    for (int i = 0; i < vtm__units_cache_count; i++) {
        const vtm__cached_unit *a = &vtm__units_cache[i];
        ut_unit *ua = ut_parse(ctx.units, a->text, UT_UTF8);
        assert_non_null(ua);
        for (int j = 0; j < vtm__units_cache_count; j++) {
            const vtm__cached_unit *b = &vtm__units_cache[j];
            int same = !a->other && !b->other;
            for (int k = 0; k < 7; k++) /* the radian aside, as units.c */
                same = same && a->e[k] == b->e[k];
            if (!same)
                continue;
            ut_unit *ub = ut_parse(ctx.units, b->text, UT_UTF8);
            assert_non_null(ub);
            if (!ut_are_convertible(ua, ub))
                fail_msg("udunits: \"%s\" and \"%s\" are not convertible", a->text, b->text);
            cv_converter *cv = ut_get_converter(ua, ub);
            assert_non_null(cv);
            for (size_t k = 0; k < sizeof values / sizeof values[0]; k++) {
                double want = cv_convert_double(cv, values[k]);
                double got = vtm__units_convert(a, b, values[k]);
                if (!same_double(got, want))
                    fail_msg("%.17g %s in %s: %.17g, udunits %.17g", values[k], a->text,
                             b->text, got, want);
            }
            cv_free(cv);
            ut_free(ub);
            pairs++;
        }
        ut_free(ua);
    }
    assert_true(pairs > vtm__units_cache_count);
}

/* The units of every built-in type's descriptors are cached: building a model of them
 * never loads the database. */
static void test_cache_holds_descriptor_units(void **state)
{
    (void)state;
    vtm_ctx *c = vtm_ctx_new();
    assert_non_null(c);
    int missing = 0;
    for (int t = 0; t < c->reg.ntypes; t++) {
        const vtm_type *ty = c->reg.types[t];
        for (const vtm_param_desc *p = ty->params; p && p->name; p++)
            if (p->unit && strcmp(p->unit, "*") != 0 && !vtm__units_cached(c, p->unit)) {
                print_error("%s.%s: unit \"%s\" is not in units_cache.txt\n", ty->name, p->name,
                            p->unit);
                missing++;
            }
        for (const vtm_var_desc *v = ty->vars; v && v->name; v++)
            if (v->unit && strcmp(v->unit, "*") != 0 && !vtm__units_cached(c, v->unit)) {
                print_error("%s.%s: unit \"%s\" is not in units_cache.txt\n", ty->name, v->name,
                            v->unit);
                missing++;
            }
    }
    assert_null(c->units);
    vtm_ctx_free(c);
    assert_int_equal(missing, 0);
}

/* With another database than the one the cache was made from, udunits answers. */
static void test_cache_off_for_another_database(void **state)
{
    (void)state;
    const char *saved = getenv("UDUNITS2_XML_PATH");
    char *keep = saved ? strdup(saved) : NULL;
    char dir[] = "/tmp/vtm_units_XXXXXX", path[128], cmd[512];
    assert_non_null(mkdtemp(dir));
    ut_status st;
    const char *db = ut_get_path_xml(NULL, &st);
    snprintf(path, sizeof path, "%s/udunits2.xml", dir);
    /* a copy of the installed database is another file: the cache does not vouch for it */
    snprintf(cmd, sizeof cmd, "cp \"$(dirname '%s')\"/udunits2*.xml '%s'/", db, dir);
    assert_int_equal(system(cmd), 0);
    setenv("UDUNITS2_XML_PATH", path, 1);
    vtm_ctx c;
    memset(&c, 0, sizeof c);
    char msg[256];
    double v;
    int rc = vtm__quantity(&c, "8 L", "m^3", &v, NULL, 0, msg, sizeof msg);
    const vtm__cached_unit *hit = vtm__units_cached(&c, "L");
    int loaded = c.units != NULL;
    vtm__units_free(&c);
    if (keep)
        setenv("UDUNITS2_XML_PATH", keep, 1);
    else
        unsetenv("UDUNITS2_XML_PATH");
    free(keep);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
    assert_int_equal(rc, 0);
    assert_true(v == 0.008);
    assert_null(hit);
    assert_true(loaded);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_is_number),
        cmocka_unit_test(test_number_locale),
        cmocka_unit_test(test_contract_examples),
        cmocka_unit_test(test_more_units),
        cmocka_unit_test(test_plain_numbers),
        cmocka_unit_test(test_dimensionless),
        cmocka_unit_test(test_any_unit),
        cmocka_unit_test(test_si_unit_of_concrete),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_unit_si),
        cmocka_unit_test(test_si_names_round_trip),
        cmocka_unit_test(test_affine_matches_converter),
        cmocka_unit_test(test_unit_converter),
        cmocka_unit_test(test_unit_compatible),
        cmocka_unit_test(test_udunits_quiet_and_restored),
        cmocka_unit_test(test_units_lifetime),
        cmocka_unit_test(test_missing_database),
        cmocka_unit_test(test_zero_factor_and_stray_paren),
        cmocka_unit_test(test_numbers_as_strtod),
        cmocka_unit_test(test_cache_agrees_with_udunits),
        cmocka_unit_test(test_cache_holds_descriptor_units),
        cmocka_unit_test(test_cache_off_for_another_database),
    };
    return cmocka_run_group_tests(tests, NULL, teardown);
}
