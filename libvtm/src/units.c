/*
 * units.c -- quantities ("8 L", "25 degC", "2000 rpm") and unit conversion
 * through UDUNITS-2.
 *
 * A quantity in a model file is a plain number, taken as SI already, or
 * "<number> <unit>" in UDUNITS-2 syntax. The number is split off first and
 * converted with a udunits converter: udunits itself would read "25 degC" as
 * a unit, 25 K, losing the offset. A standalone "25 degC" is an absolute
 * temperature, 298.15 K. Inside products temperatures are differences:
 * "kW/degC" is 1000 W/K.
 *
 * Every conversion is affine, v_to = v_from*a + b, b non-zero only for
 * temperatures with an offset (degC, degF). For table and input columns and
 * outputs a and b are taken from the units' structure (see unit_dims), not
 * read back off a converter, so "K" to "degC" is exactly 1 and -273.15.
 *
 * The SI form of a unit ("*" parameters, table and input columns) is built
 * from its dimension, not from udunits' own formatting (which writes "Hz"
 * for 1/s and "m2.kg.s-3.K-1" for W/K): a visitor walks the parsed unit down
 * to its basic units (kg, m, s, A, K, mol, cd and the dimensionless but
 * named radian) and sums their powers; the exponent vector is then looked up
 * in a table of readable SI names ("W/K", "J/(kg*K)", "Pa*s^2/m^6") or, when
 * it has no name there, spelled as a product ("kg*m^2/(s^3*K)"). Every name
 * produced parses back to the same unit.
 *
 * Angles: udunits keeps the radian in a unit's structure but treats it as
 * dimensionless when converting, so it would turn "50 Hz" into 50 rad/s, not
 * the 314 rad/s someone who wrote a pump speed in Hz meant. Here the radian
 * counts where a unit is declared with it: the SI form of rpm is rad/s
 * (209.44 rad/s for 2000 rpm), and Hz or 1/s are refused for a "rad/s"
 * parameter or output. A unit declared without one ("Pa*s^2" for a pump's
 * R1, which is really Pa*s^2/rad^2) still takes "Pa/rpm^2", converted right.
 * Write "rpm", "rad/s" or "degree/s" for rotational speeds.
 *
 * Changes to the udunits database: "Wh" added (so kWh and MWh parse); "mph"
 * is mile/hour (udunits reads it as milli-phot, a unit of illuminance); "L"
 * and "l" are exactly 0.001 m^3 (udunits' dm^3 is 0.1^3, two ulps off).
 *
 * The unit system is read once per context, on first use (ctx->units), and
 * freed by vtm__units_free. udunits is not thread-safe (its parser, status
 * and error handler are process-wide), so every call into it here runs under
 * one process-wide mutex (enter/leave): threads may load and build models at
 * once, in one context or in several (diagnose fits candidates in parallel).
 * No function here calls another public one while holding it. Its messages
 * on stderr are silenced during every call here, and numbers are read in the
 * C locale whatever the program's; both are put back afterwards.
 */
#if !defined(_POSIX_C_SOURCE) && !defined(_GNU_SOURCE)
#define _POSIX_C_SOURCE 200809L /* newlocale, uselocale */
#endif

#include <ctype.h>
#include <errno.h>
#include <locale.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <udunits2.h>

#include "internal.h"
#include "units.h"
#include "units_cache.h"

/* The longest unit or number text handled; longer ones are errors. */
#define UNIT_MAX 256
#define NUMBER_MAX 128

/* Every call into udunits holds this (see the header). */
static pthread_mutex_t udunits_lock = PTHREAD_MUTEX_INITIALIZER;

/* ---- Messages --------------------------------------------------------------- */

static int say(char *msg, size_t msgsize, const char *fmt, ...) VTM__FMT(3, 4);

/* Write a message into msg (if any) and return -1. */
static int say(char *msg, size_t msgsize, const char *fmt, ...)
{
    if (msg && msgsize) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(msg, msgsize, fmt, ap);
        va_end(ap);
    }
    return -1;
}

/* ---- Numbers ---------------------------------------------------------------- */

/* Length of the decimal number at s: [+-] digits [. digits] [(e|E) [+-] digits],
 * with at least one digit before the exponent; 0 when s does not start with
 * one. No hexadecimal, inf or nan (strtod would take them). */
static size_t number_span(const char *s)
{
    size_t i = 0, digits = 0;
    if (s[i] == '+' || s[i] == '-')
        i++;
    while (isdigit((unsigned char)s[i]))
        i++, digits++;
    if (s[i] == '.') {
        i++;
        while (isdigit((unsigned char)s[i]))
            i++, digits++;
    }
    if (!digits)
        return 0;
    if (s[i] == 'e' || s[i] == 'E') {
        size_t j = i + 1;
        if (s[j] == '+' || s[j] == '-')
            j++;
        if (isdigit((unsigned char)s[j])) {
            while (isdigit((unsigned char)s[j]))
                j++;
            i = j;
        }
    }
    return i;
}

/* The exact fast path of decimal conversion: a number of at most 19 significant digits w
 * <= 2^53 and a decimal exponent |E| <= 22 is w * 10^E or w / 10^-E, both exact doubles,
 * so the one rounding of that operation gives the correctly rounded value strtod gives
 * (in any rounding mode). The traces and inputs CSVs are nearly all such numbers: a
 * tenth of strtod's cost. 0 when the number needs strtod. */
static int number_fast(const char *s, size_t n, double *v)
{
    static const double p10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                   1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                   1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    size_t i = 0;
    int neg = 0, digits = 0, scale = 0;
    uint64_t w = 0;
    if (s[i] == '+' || s[i] == '-')
        neg = s[i++] == '-';
    for (; i < n && isdigit((unsigned char)s[i]); i++)
        if (w || s[i] != '0') {
            if (++digits > 19)
                return 0;
            w = w * 10 + (uint64_t)(s[i] - '0');
        }
    if (i < n && s[i] == '.')
        for (i++; i < n && isdigit((unsigned char)s[i]); i++) {
            if (w || s[i] != '0') {
                if (++digits > 19)
                    return 0;
                w = w * 10 + (uint64_t)(s[i] - '0');
            }
            scale--;
        }
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        int eneg = 0, e = 0;
        i++;
        if (i < n && (s[i] == '+' || s[i] == '-'))
            eneg = s[i++] == '-';
        for (; i < n && isdigit((unsigned char)s[i]); i++)
            if ((e = e * 10 + (s[i] - '0')) > 9999)
                return 0;
        scale += eneg ? -e : e;
    }
    if (i != n || w > (1ull << 53))
        return 0;
    double x = (double)w;
    if (w == 0)
        x = 0;
    else if (scale >= 0 && scale <= 22)
        x *= p10[scale];
    else if (scale < 0 && scale >= -22)
        x /= p10[-scale];
    else
        return 0;
    *v = neg ? -x : x;
    return 1;
}

/* Convert the n characters at s (a number_span) to a double. strtod follows
 * the C locale's decimal point; an embedding program may have set another
 * one, so the '.' is swapped for it. Returns 0 when the value is not finite. */
static int number_parse(const char *s, size_t n, double *v)
{
    if (n <= NUMBER_MAX && number_fast(s, n, v))
        return 1;
    char buf[NUMBER_MAX + 8];
    const char *point = localeconv()->decimal_point;
    size_t plen = point && *point ? strlen(point) : 1, o = 0;
    if (n > NUMBER_MAX)
        return 0;
    for (size_t i = 0; i < n; i++) {
        if (s[i] == '.' && point && *point && strcmp(point, ".") != 0 && plen <= 4) {
            memcpy(buf + o, point, plen);
            o += plen;
        } else {
            buf[o++] = s[i];
        }
    }
    buf[o] = 0;
    char *end;
    double x = strtod(buf, &end);
    if ((size_t)(end - buf) != o || !isfinite(x))
        return 0;
    *v = x;
    return 1;
}

static const char *skip_space(const char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    return s;
}

int vtm__is_number(const char *text, double *value)
{
    double v;
    if (!text)
        return 0;
    const char *p = skip_space(text);
    size_t n = number_span(p);
    if (!n || *skip_space(p + n) || !number_parse(p, n, &v))
        return 0;
    if (value)
        *value = v;
    return 1;
}

/* ---- The unit system ---------------------------------------------------- */

/* What every call into udunits needs around it. udunits reports through a
 * process-wide handler that writes to stderr by default: keep it quiet while
 * we work, then restore the caller's. And udunits reads numbers with the
 * locale's decimal point: under a decimal comma (de_DE) ut_read_xml fails on
 * the installed database and "0.001 m^3" misparses, so the calling thread
 * runs in the C locale meanwhile (uselocale: this thread only). */
typedef struct udunits_env {
    int on; /* set up for udunits (quiet, C locale) since enter */
    ut_error_message_handler handler;
    locale_t c_locale, old_locale;
} udunits_env;

/* Only one thread is between enter and leave (the mutex), so one environment. A call
 * answered from the cache (below) never reaches udunits and skips the set-up. */
static udunits_env udunits_now;

static void udunits_on(void)
{
    udunits_env *env = &udunits_now;
    if (env->on)
        return;
    env->on = 1;
    env->handler = ut_set_error_message_handler(ut_ignore);
    env->c_locale = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    env->old_locale = env->c_locale ? uselocale(env->c_locale) : (locale_t)0;
}

static void enter(udunits_env *unused)
{
    (void)unused;
    pthread_mutex_lock(&udunits_lock);
    udunits_now.on = 0;
}

static void leave(udunits_env *unused)
{
    udunits_env *env = &udunits_now;
    (void)unused;
    if (env->on) {
        if (env->c_locale) {
            uselocale(env->old_locale);
            freelocale(env->c_locale);
        }
        ut_set_error_message_handler(env->handler);
        env->on = 0;
    }
    pthread_mutex_unlock(&udunits_lock);
}

/* Map `symbol` to the unit `definition` in sys, so that prefixes work on it
 * too ("Wh" gives "kWh"). Failure only loses the alias. */
static void add_alias(ut_system *sys, const char *symbol, const char *definition)
{
    ut_unit *u = ut_parse(sys, definition, UT_ASCII);
    if (!u)
        return;
    if (ut_map_symbol_to_unit(symbol, UT_ASCII, u) != UT_SUCCESS) {
        ut_unmap_symbol_to_unit(sys, symbol, UT_ASCII);
        ut_map_symbol_to_unit(symbol, UT_ASCII, u);
    }
    ut_free(u);
}

/* Read the unit database into ctx->units unless that was done already.
 * Returns 0, -1 (msg says why), or -2 when memory ran out reading it. */
static int units_load(vtm_ctx *ctx, char *msg, size_t msgsize)
{
    if (!ctx)
        return say(msg, msgsize, "no context to hold the unit system");
    if (ctx->units)
        return 0;
    udunits_on();
    errno = 0;
    ut_system *sys = ut_read_xml(NULL);
    if (!sys) {
        ut_status st = ut_get_status(), src;
        /* udunits says "not a valid database" when expat's malloc fails */
        if (errno == ENOMEM && st != UT_OPEN_ENV && st != UT_OPEN_DEFAULT) {
            say(msg, msgsize, "out of memory reading the UDUNITS-2 unit database");
            return -2;
        }
        const char *path = ut_get_path_xml(NULL, &src);
        const char *env = getenv("UDUNITS2_XML_PATH");
        if (st == UT_OPEN_ENV || (env && *env))
            return say(msg, msgsize,
                       "cannot read the UDUNITS-2 unit database \"%s\" named by "
                       "UDUNITS2_XML_PATH",
                       env ? env : path ? path : "?");
        return say(msg, msgsize, "cannot read the UDUNITS-2 unit database \"%s\"%s",
                   path ? path : "?",
                   st == UT_OPEN_DEFAULT ? " (is libudunits2-data installed?)"
                                         : " (not a valid unit database)");
    }
    add_alias(sys, "Wh", "W*h");
    add_alias(sys, "mph", "mile/hour");
    /* udunits defines the litre as dm^3 and computes 0.1^3 = 0.0010000000000000002:
     * "8 L" would be 0.0080000000000000019 m^3. Say 0.001 m^3 exactly. */
    add_alias(sys, "L", "0.001 m^3");
    add_alias(sys, "l", "0.001 m^3");
    ctx->units = sys;
    return 0;
}

void vtm__units_free(vtm_ctx *ctx)
{
    if (!ctx || !ctx->units)
        return;
    pthread_mutex_lock(&udunits_lock);
    ut_free_system(ctx->units);
    pthread_mutex_unlock(&udunits_lock);
    ctx->units = NULL;
}

static int cache_valid(vtm_ctx *ctx);

vtm_status vtm__units_prepare(vtm_ctx *ctx)
{
    char msg[512];
    udunits_env env;
    enter(&env);
    int rc = ctx && cache_valid(ctx) ? 0 : units_load(ctx, msg, sizeof msg);
    leave(&env);
    return rc == -2 ? vtm__fail(ctx, VTM_ENOMEM, NULL, "%s", msg) : VTM_OK;
}

/* Copy `text` without its surrounding spaces into buf; 0 if too long. */
static int trim_copy(const char *text, char *buf, size_t size)
{
    const char *s = skip_space(text ? text : "");
    size_t n = strlen(s);
    while (n && isspace((unsigned char)s[n - 1]))
        n--;
    if (n >= size)
        return 0;
    memcpy(buf, s, n);
    buf[n] = 0;
    return 1;
}

/* A unit's text, trimmed; "" and "-" mean dimensionless ("1"). */
static int unit_text(const char *text, char *buf, size_t size)
{
    if (!trim_copy(text, buf, size))
        return 0;
    if (!buf[0] || strcmp(buf, "-") == 0)
        snprintf(buf, size, "1");
    return 1;
}

/* A byte that can be part of a udunits identifier or of the exponent after one ("m2",
 * "kg", "degC", UTF-8 "°", "µ"). */
static int ident_byte(unsigned char c) { return isalnum(c) || c == '_' || c >= 0x80; }

/* Does the word w start at s[i] as a whole word? */
static int word_at(const char *s, size_t i, const char *w)
{
    size_t n = strlen(w);
    if (i > 0 && ident_byte((unsigned char)s[i - 1]))
        return 0;
    for (size_t k = 0; k < n; k++)
        if (tolower((unsigned char)s[i + k]) != w[k])
            return 0;
    return !ident_byte((unsigned char)s[i + n]);
}

/* Text that ut_parse must not see, or NULL. udunits 2.2 (Debian's 2.2.28) leaks the
 * identifier after a factor of zero ("5 0m", "kg 0Hz", "m/0m": its lexer strdup()s the
 * name and the parser drops it when the product fails), and accepts one unmatched closing
 * parenthesis at the end ("m)" reads as m). Neither is a unit: a factor of zero (also one
 * that underflows, "1e-400m") scales everything to nothing. Numbers after a shift ("@",
 * since, after, from, ref) are an origin and may be zero ("K @ 0"). */
static const char *unit_refusal(const char *s)
{
    int depth = 0;
    for (size_t i = 0; s[i]; i++) {
        unsigned char c = (unsigned char)s[i], p = i ? (unsigned char)s[i - 1] : ' ';
        if (c == '(')
            depth++;
        else if (c == ')' && --depth < 0)
            return "has a ')' without its '('";
        if (c == '@' || word_at(s, i, "since") || word_at(s, i, "after") ||
            word_at(s, i, "from") || word_at(s, i, "ref"))
            break; /* the origin follows; udunits checks the rest */
        if (!(isdigit(c) || (c == '.' && isdigit((unsigned char)s[i + 1]))))
            continue;
        /* a number, unless it is an exponent ("m2", "s^-1", "m-1") or inside a name; a
         * sign after an exponent's digits starts a number ("m2+0m" is m^2 * 0 m) */
        unsigned char pp = i > 1 ? (unsigned char)s[i - 2] : ' ';
        if (ident_byte(p) || p == '^' ||
            ((p == '-' || p == '+') && ((ident_byte(pp) && !isdigit(pp)) || pp == ')')))
            continue;
        size_t n = number_span(s + i);
        double v;
        if (n && number_parse(s + i, n, &v) && v == 0)
            return "has a factor of zero";
        if (n)
            i += n - 1;
    }
    return NULL;
}

/* Parse a unit, or explain why not (`in`: the quantity it came from). */
static ut_unit *unit_parse(vtm_ctx *ctx, const char *text, const char *in, char *msg,
                           size_t msgsize)
{
    char buf[UNIT_MAX];
    if (!unit_text(text, buf, sizeof buf)) {
        say(msg, msgsize, "unit \"%.40s...\" is too long", text);
        return NULL;
    }
    const char *why = unit_refusal(buf);
    if (why) {
        say(msg, msgsize, "\"%s\"%s%s%s is not a unit: it %s", buf, in ? " in \"" : "",
            in ? in : "", in ? "\"" : "", why);
        return NULL;
    }
    ut_unit *u = ut_parse(ctx->units, buf, UT_UTF8);
    if (u)
        return u;
    ut_status st = ut_get_status();
    if (st == UT_UNKNOWN)
        say(msg, msgsize, "unknown unit \"%s\"%s%s%s", buf, in ? " in \"" : "", in ? in : "",
            in ? "\"" : "");
    else
        say(msg, msgsize, "\"%s\"%s%s%s is not a unit (UDUNITS-2 syntax: \"kW/K\", "
            "\"J/(kg*K)\", \"m^3\")", buf, in ? " in \"" : "", in ? in : "", in ? "\"" : "");
    return NULL;
}

/* ---- Dimensions and SI names ---------------------------------------------------- */

enum { DIM_KG, DIM_M, DIM_S, DIM_A, DIM_K, DIM_MOL, DIM_CD, DIM_RAD, NDIM };

static const char *const dim_symbol[NDIM] = {"kg", "m", "s", "A", "K", "mol", "cd", "rad"};

/* What a parsed unit is: v_base = v*a + b, where the base is the product of
 * the basic units raised to e[] ("degC": K, a = 1, b = 273.15; "kW": kg*m^2/s^3,
 * a = 1000, b = 0). Two units with equal e[] share their base, so a value
 * converts from u to w as v_w = v*(a_u/a_w) + (b_u - b_w)/a_w, without the
 * cancellation of reading a and b back off a udunits converter. */
typedef struct unit_dims {
    int e[NDIM];      /* power of each basic unit */
    double a, b;      /* affine map to the base */
    int other;        /* a basic unit outside dim_symbol (a user-defined base) */
    int nonlinear;    /* a time stamp or a logarithmic unit */
    int galilean;     /* udunits' Galilean unit over a product: its scale and offset */
    double scale, offset;
} unit_dims;

/* Readable SI names, with the dimension in words for messages. The first
 * entry of an exponent vector wins (J before N*m). */
static const struct named_unit {
    const char *name;  /* canonical spelling, parseable by udunits */
    const char *what;  /* "a volume": the dimension in words, or NULL */
    signed char e[NDIM]; /* kg m s A K mol cd rad */
} named_units[] = {
    {"1", "dimensionless number", {0, 0, 0, 0, 0, 0, 0, 0}},
    {"kg", "mass", {1, 0, 0, 0, 0, 0, 0, 0}},
    {"m", "length", {0, 1, 0, 0, 0, 0, 0, 0}},
    {"s", "time", {0, 0, 1, 0, 0, 0, 0, 0}},
    {"A", "electric current", {0, 0, 0, 1, 0, 0, 0, 0}},
    {"K", "temperature", {0, 0, 0, 0, 1, 0, 0, 0}},
    {"mol", "amount of substance", {0, 0, 0, 0, 0, 1, 0, 0}},
    {"cd", "luminous intensity", {0, 0, 0, 0, 0, 0, 1, 0}},
    {"rad", "angle", {0, 0, 0, 0, 0, 0, 0, 1}},
    {"m^2", "area", {0, 2, 0, 0, 0, 0, 0, 0}},
    {"m^3", "volume", {0, 3, 0, 0, 0, 0, 0, 0}},
    {"m/s", "speed", {0, 1, -1, 0, 0, 0, 0, 0}},
    {"m/s^2", "acceleration", {0, 1, -2, 0, 0, 0, 0, 0}},
    {"1/s", "rate", {0, 0, -1, 0, 0, 0, 0, 0}},
    {"rad/s", "angular speed", {0, 0, -1, 0, 0, 0, 0, 1}},
    {"rad/s^2", "angular acceleration", {0, 0, -2, 0, 0, 0, 0, 1}},
    {"K/s", "rate of temperature change", {0, 0, -1, 0, 1, 0, 0, 0}},
    {"1/K", "thermal expansion coefficient", {0, 0, 0, 0, -1, 0, 0, 0}},
    {"kg/s", "mass flow", {1, 0, -1, 0, 0, 0, 0, 0}},
    {"m^3/s", "volume flow", {0, 3, -1, 0, 0, 0, 0, 0}},
    {"kg/m^3", "density", {1, -3, 0, 0, 0, 0, 0, 0}},
    {"m^3/kg", "specific volume", {-1, 3, 0, 0, 0, 0, 0, 0}},
    {"N", "force", {1, 1, -2, 0, 0, 0, 0, 0}},
    {"Pa", "pressure", {1, -1, -2, 0, 0, 0, 0, 0}},
    {"J", "energy", {1, 2, -2, 0, 0, 0, 0, 0}},
    {"W", "power", {1, 2, -3, 0, 0, 0, 0, 0}},
    {"J/K", "heat capacity", {1, 2, -2, 0, -1, 0, 0, 0}},
    {"W/K", "thermal conductance", {1, 2, -3, 0, -1, 0, 0, 0}},
    {"K/W", "thermal resistance", {-1, -2, 3, 0, 1, 0, 0, 0}},
    {"J/kg", "specific energy", {0, 2, -2, 0, 0, 0, 0, 0}},
    {"J/(kg*K)", "specific heat capacity", {0, 2, -2, 0, -1, 0, 0, 0}},
    {"W/m^2", "heat flux", {1, 0, -3, 0, 0, 0, 0, 0}},
    {"W/(m^2*K)", "heat transfer coefficient", {1, 0, -3, 0, -1, 0, 0, 0}},
    {"W/(m*K)", "thermal conductivity", {1, 1, -3, 0, -1, 0, 0, 0}},
    {"kg/mol", "molar mass", {1, 0, 0, 0, 0, -1, 0, 0}},
    {"J/(mol*K)", "molar heat capacity", {1, 2, -2, 0, -1, -1, 0, 0}},
    {"Pa*s", "dynamic viscosity", {1, -1, -1, 0, 0, 0, 0, 0}},
    {"m^2/s", "kinematic viscosity", {0, 2, -1, 0, 0, 0, 0, 0}},
    {"Pa*s/m^3", "linear flow resistance", {1, -4, -1, 0, 0, 0, 0, 0}},
    {"Pa*s^2/m^6", "quadratic flow resistance", {1, -7, 0, 0, 0, 0, 0, 0}},
    {"Pa*s^2/m^3", NULL, {1, -4, 0, 0, 0, 0, 0, 0}},
    {"Pa*s^2", NULL, {1, -1, 0, 0, 0, 0, 0, 0}},
    {"Pa/K", NULL, {1, -1, -2, 0, -1, 0, 0, 0}},
    {"kg*m^2", "moment of inertia", {1, 2, 0, 0, 0, 0, 0, 0}},
    {"N*m/rad", "torsional stiffness", {1, 2, -2, 0, 0, 0, 0, -1}},
    {"V", "voltage", {1, 2, -3, -1, 0, 0, 0, 0}},
    {"ohm", "electric resistance", {1, 2, -3, -2, 0, 0, 0, 0}},
    {"C", "electric charge", {0, 0, 1, 1, 0, 0, 0, 0}},
};

#define NNAMED ((int)(sizeof named_units / sizeof named_units[0]))

static void dims_add_basic(unit_dims *d, const ut_unit *basic, int power)
{
    const char *sym = ut_get_symbol(basic, UT_ASCII);
    if (sym)
        for (int i = 0; i < NDIM; i++)
            if (strcmp(sym, dim_symbol[i]) == 0) {
                d->e[i] += power;
                return;
            }
    d->other = 1;
}

static ut_status visit_basic(const ut_unit *u, void *arg)
{
    dims_add_basic(arg, u, 1);
    return UT_SUCCESS;
}

static ut_status visit_product(const ut_unit *u, int count, const ut_unit *const *basics,
                               const int *powers, void *arg)
{
    (void)u;
    for (int i = 0; i < count; i++)
        dims_add_basic(arg, basics[i], powers[i]);
    return UT_SUCCESS;
}

static ut_status visit_galilean(const ut_unit *u, double scale, const ut_unit *under,
                                double offset, void *arg);

static ut_status visit_timestamp(const ut_unit *u, const ut_unit *t, double origin, void *arg)
{
    (void)u, (void)t, (void)origin;
    ((unit_dims *)arg)->nonlinear = 1;
    return UT_SUCCESS;
}

static ut_status visit_log(const ut_unit *u, double base, const ut_unit *ref, void *arg)
{
    (void)u, (void)base, (void)ref;
    ((unit_dims *)arg)->nonlinear = 1;
    return UT_SUCCESS;
}

static const ut_visitor dims_visitor = {visit_basic, visit_product, visit_galilean,
                                        visit_timestamp, visit_log};

/* A scaled or offset unit ("kW" is 1000 W, "degC" is K @ 273.15): its
 * dimension is the underlying unit's. */
static ut_status visit_galilean(const ut_unit *u, double scale, const ut_unit *under,
                                double offset, void *arg)
{
    unit_dims *d = arg;
    (void)u;
    /* udunits' Galilean unit: v_under = scale*(v + offset) ("0.5556 K @ 459.67"
     * is degF); the underlying unit maps on to the base as a_u*v_under + b_u. */
    d->a = 1;
    d->b = 0;
    ut_status st = ut_accept_visitor(under, &dims_visitor, arg);
    double au = d->a, bu = d->b;
    d->a = au * scale;
    d->b = au * scale * offset + bu;
    d->galilean = 1;
    d->scale = scale;
    d->offset = offset;
    return st;
}

static int unit_dims_of(const ut_unit *u, unit_dims *d)
{
    memset(d, 0, sizeof *d);
    d->a = 1;
    d->b = 0;
    d->scale = 1;
    if (ut_accept_visitor(u, &dims_visitor, d) != UT_SUCCESS)
        return -1;
    return isfinite(d->a) && d->a != 0 && isfinite(d->b) ? 0 : -1;
}

static const struct named_unit *named_of(const unit_dims *d)
{
    if (d->other || d->nonlinear)
        return NULL;
    for (int i = 0; i < NNAMED; i++) {
        int k = 0;
        while (k < NDIM && named_units[i].e[k] == d->e[k])
            k++;
        if (k == NDIM)
            return &named_units[i];
    }
    return NULL;
}

/* Append "sym" or "sym^p" (p = |power|) to buf at *o, with a separator. */
static void put_factor(char *buf, size_t size, size_t *o, const char *sep, const char *sym, int p)
{
    int n = p == 1 ? snprintf(buf + *o, size - *o, "%s%s", sep, sym)
                   : snprintf(buf + *o, size - *o, "%s%s^%d", sep, sym, p);
    if (n > 0)
        *o += (size_t)n < size - *o ? (size_t)n : size - *o - 1;
}

/* The SI name of a dimension into buf (size >= 2): a named unit, else the
 * product of basic units, positive powers first: "kg*m^2/(s^3*K)". */
static void si_name(const unit_dims *d, char *buf, size_t size)
{
    const struct named_unit *nu = named_of(d);
    if (nu) {
        vtm__strcpy_n(buf, size, nu->name);
        return;
    }
    size_t o = 0;
    int npos = 0, nneg = 0;
    buf[0] = 0;
    for (int i = 0; i < NDIM; i++) {
        if (d->e[i] > 0)
            put_factor(buf, size, &o, npos++ ? "*" : "", dim_symbol[i], d->e[i]);
        nneg += d->e[i] < 0;
    }
    if (!npos)
        put_factor(buf, size, &o, "", "1", 1);
    if (!nneg)
        return;
    put_factor(buf, size, &o, "", nneg > 1 ? "/(" : "/", 1);
    int k = 0;
    for (int i = 0; i < NDIM; i++)
        if (d->e[i] < 0)
            put_factor(buf, size, &o, k++ ? "*" : "", dim_symbol[i], -d->e[i]);
    if (nneg > 1)
        put_factor(buf, size, &o, "", ")", 1);
}

/* How radians must agree (see the top of the file). */
enum angle_rule {
    ANGLES_MATCH,       /* equal powers of the radian on both sides */
    ANGLES_OF_DECLARED  /* only when the declared unit has an angle: "rad/s" wants
                           one, "Pa*s^2" (pump R1, really Pa*s^2/rad^2) does not */
};

/* Can a value in `written` be converted into `declared`? Equal powers of every
 * basic unit, and of the radian as `rule` says. Where the radian powers differ
 * the conversion is still right: udunits takes the radian as 1 and rpm as
 * 2*pi/60 rad/s. (udunits' own test, ut_are_convertible, compares the same
 * powers but for its dimensionless basic units, the radian, and also accepts
 * reciprocals: equal powers imply it; test_units checks that on the cache.) */
static int dims_compatible(const unit_dims *dw, const unit_dims *dd, enum angle_rule rule)
{
    if (dw->other || dd->other)
        return 0;
    for (int i = 0; i < NDIM; i++)
        if (i != DIM_RAD && dw->e[i] != dd->e[i])
            return 0;
    if (dw->e[DIM_RAD] == dd->e[DIM_RAD])
        return 1;
    return rule == ANGLES_OF_DECLARED && dd->e[DIM_RAD] == 0;
}

/* v_to = v*a + b for compatible units. */
static void affine(const unit_dims *from, const unit_dims *to, double *a, double *b)
{
    if (a)
        *a = from->a / to->a;
    if (b)
        *b = (from->b - to->b) / to->a;
}

/* "is not a volume (m^3)" / "does not convert to Pa*s/kg" for unit `to`. */
static void describe_mismatch(const unit_dims *dt, const char *to, char *buf, size_t size)
{
    const struct named_unit *nu = named_of(dt);
    if (nu && nu->what)
        snprintf(buf, size, "is not %s %s (%s)", strchr("aeiou", nu->what[0]) ? "an" : "a",
                 nu->what, to);
    else
        snprintf(buf, size, "does not convert to %s", to);
}

/* ---- The cache of udunits' answers (units_cache.h) -------------------------------- */

/* Is the database udunits would read now the one the cache was made from? Checked once
 * per context (under the lock): the path, then each file's size and time. */
static int cache_valid(vtm_ctx *ctx)
{
    if (ctx->units_cache)
        return ctx->units_cache > 0;
    ctx->units_cache = -1;
    if (!vtm__units_cache_count || !vtm__units_cache_db[0])
        return 0;
    ut_status st;
    const char *path = ut_get_path_xml(NULL, &st);
    if (!path || strcmp(path, vtm__units_cache_db) != 0)
        return 0;
    const char *slash = strrchr(path, '/');
    size_t dir = slash ? (size_t)(slash - path) + 1 : 0;
    for (int i = 0; i < vtm__units_cache_nfiles; i++) {
        const vtm__cached_file *f = &vtm__units_cache_files[i];
        char name[1024];
        struct stat sb;
        if (dir + strlen(f->name) >= sizeof name)
            return 0;
        memcpy(name, path, dir);
        strcpy(name + dir, f->name);
        if (stat(name, &sb) != 0 || (long long)sb.st_size != f->size ||
            (long long)sb.st_mtim.tv_sec != f->mtime_sec ||
            (long long)sb.st_mtim.tv_nsec != f->mtime_nsec)
            return 0;
    }
    ctx->units_cache = 1;
    return 1;
}

static const vtm__cached_unit *cache_find(const char *text)
{
    int lo = 0, hi = vtm__units_cache_count - 1;
    while (lo <= hi) {
        int mid = lo + (hi - lo) / 2, c = strcmp(vtm__units_cache[mid].text, text);
        if (!c)
            return &vtm__units_cache[mid];
        if (c < 0)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return NULL;
}

static void dims_of_cached(const vtm__cached_unit *c, unit_dims *d)
{
    memset(d, 0, sizeof *d);
    for (int i = 0; i < NDIM; i++)
        d->e[i] = c->e[i];
    d->other = c->other;
    d->galilean = c->galilean;
    d->a = c->a;
    d->b = c->b;
    d->scale = c->scale;
    d->offset = c->offset;
}

/* A unit parsed with its dimension, and checked to be linear. */
typedef struct parsed_unit {
    unit_dims d;
} parsed_unit;

/* text's unit from the cache when `cached` and the cache holds it, else from udunits
 * (loading the database first if need be). */
static int parsed_lookup(vtm_ctx *ctx, const char *text, const char *in, parsed_unit *p,
                         int cached, char *msg, size_t msgsize)
{
    char buf[UNIT_MAX];
    const vtm__cached_unit *c;
    if (cached && ctx && unit_text(text, buf, sizeof buf) && cache_valid(ctx) &&
        (c = cache_find(buf))) {
        dims_of_cached(c, &p->d);
        return 0;
    }
    if (units_load(ctx, msg, msgsize))
        return -1;
    ut_unit *u = unit_parse(ctx, text, in, msg, msgsize);
    if (!u)
        return -1;
    int bad = unit_dims_of(u, &p->d) != 0 || p->d.nonlinear;
    ut_free(u);
    if (bad)
        return say(msg, msgsize, "unit \"%s\" cannot be used: only units that scale (and for "
                   "temperatures shift) are, not time stamps or logarithmic units", text);
    /* an origin ("@ 20", "from 3") means something only for a temperature; for any
     * other unit it silently added to the value ("40 W/K @ 20" read as 60 W/K) */
    int pure_temperature = p->d.e[DIM_K] == 1 && !p->d.other;
    for (int i = 0; i < NDIM; i++)
        if (i != DIM_K && p->d.e[i])
            pure_temperature = 0;
    if (p->d.b != 0 && !pure_temperature)
        return say(msg, msgsize, "unit \"%s\" has an origin (a shift such as '@ 20'): only a "
                   "temperature may be shifted (degC, degF)", text);
    return 0;
}

static int parsed_get(vtm_ctx *ctx, const char *text, const char *in, parsed_unit *p, char *msg,
                      size_t msgsize)
{
    return parsed_lookup(ctx, text, in, p, 1, msg, msgsize);
}

/* ---- Conversion as udunits does it --------------------------------------------------- */

/* ut_get_converter(from, to) for two linear units of equal dimension combines from's
 * converter to its product unit with to's from it (udunits 2.2, unitcore.c and
 * converter.c): a Galilean unit (scale s, offset o) goes to its product by s*v + o*s and
 * back by v/s... as (1/s)*v - o; each converter is simplified as cv_get_galilean does
 * (slope 1: an offset, intercept 0: a scale, both: nothing), and two are combined by
 * conv_combine's rules. The same arithmetic, in the same order, gives the same doubles
 * (test_units compares it with ut_get_converter on every pair of the cache). */
enum { CV_TRIVIAL, CV_SCALE, CV_OFFSET, CV_GALILEAN };
typedef struct conv {
    int kind;
    double slope, intercept; /* scale: slope; offset: intercept */
} conv;

static conv conv_galilean(double slope, double intercept)
{
    conv c = {CV_GALILEAN, slope, intercept};
    if (slope == 1)
        c = (conv){intercept == 0 ? CV_TRIVIAL : CV_OFFSET, 1, intercept};
    else if (intercept == 0)
        c = (conv){CV_SCALE, slope, 0};
    return c;
}

static conv conv_combine(conv f, conv s)
{
    if (f.kind == CV_TRIVIAL)
        return s;
    if (s.kind == CV_TRIVIAL)
        return f;
    switch (f.kind) {
    case CV_SCALE:
        if (s.kind == CV_SCALE) /* cv_get_scale: a product of 1 is trivial */
            return conv_galilean(f.slope * s.slope, 0);
        if (s.kind == CV_OFFSET)
            return conv_galilean(f.slope, s.intercept);
        return conv_galilean(f.slope * s.slope, s.intercept);
    case CV_OFFSET:
        if (s.kind == CV_SCALE)
            return conv_galilean(s.slope, f.intercept * s.slope);
        if (s.kind == CV_OFFSET)
            return conv_galilean(1, f.intercept + s.intercept);
        return conv_galilean(s.slope, f.intercept * s.slope + s.intercept);
    default: /* Galilean */
        if (s.kind == CV_SCALE)
            return conv_galilean(s.slope * f.slope, s.slope * f.intercept);
        if (s.kind == CV_OFFSET)
            return conv_galilean(f.slope, f.intercept + s.intercept);
        return conv_galilean(s.slope * f.slope, s.slope * f.intercept + s.intercept);
    }
}

static double conv_apply(conv c, double v)
{
    switch (c.kind) {
    case CV_SCALE: return c.slope * v;
    case CV_OFFSET: return c.intercept + v;
    case CV_GALILEAN: return c.slope * v + c.intercept;
    default: return v;
    }
}

/* v in `from` as a value in `to` (units of equal dimension). */
static double convert_value(const unit_dims *from, const unit_dims *to, double v)
{
    conv to_product = {CV_TRIVIAL, 1, 0}, from_product = {CV_TRIVIAL, 1, 0};
    if (from->galilean)
        to_product = conv_galilean(from->scale, from->offset * from->scale);
    if (to->galilean)
        from_product = conv_galilean(1.0 / to->scale, -to->offset);
    return conv_apply(conv_combine(to_product, from_product), v);
}

/* ---- Quantities ------------------------------------------------------------------ */

static int quantity(vtm_ctx *ctx, const char *text, const char *unit, double *value,
                    char *si_unit, size_t si_size, char *msg, size_t msgsize)
{
    char whole[UNIT_MAX + NUMBER_MAX], si[UNIT_MAX], why[UNIT_MAX + 64];
    double num;
    int any = !unit || strcmp(unit, "*") == 0;
    if (!text)
        return say(msg, msgsize, "no quantity given");
    const char *p = skip_space(text);
    size_t n = number_span(p);
    if (!trim_copy(p, whole, sizeof whole))
        return say(msg, msgsize, "quantity \"%.40s...\" is too long", p);
    if (!n)
        return say(msg, msgsize, "\"%s\" is not a quantity: write a number in SI units, or a "
                   "number and a unit such as \"8 L\"", whole);
    if (!number_parse(p, n, &num))
        return say(msg, msgsize, "the number in \"%s\" is out of range", whole);
    const char *utext = skip_space(p + n);

    if (!*utext) { /* a plain number: SI already */
        if (si_unit && si_size)
            vtm__strcpy_n(si_unit, si_size, any ? "1" : unit);
        if (value)
            *value = num;
        return 0;
    }
    parsed_unit from, to;
    if (parsed_get(ctx, utext, whole, &from, msg, msgsize))
        return -1;
    if (any) {
        if (from.d.other)
            return say(msg, msgsize, "unit \"%s\" of \"%s\" has no SI form", utext, whole);
        si_name(&from.d, si, sizeof si);
    } else {
        vtm__strcpy_n(si, sizeof si, unit);
    }
    if (parsed_get(ctx, si, NULL, &to, why, sizeof why))
        return say(msg, msgsize, "internal: the parameter's unit: %s", why);
    int rc = 0;
    if (!dims_compatible(&from.d, &to.d, ANGLES_OF_DECLARED)) {
        char ubuf[UNIT_MAX];
        unit_text(utext, ubuf, sizeof ubuf);
        describe_mismatch(&to.d, si, why, sizeof why);
        rc = say(msg, msgsize, "unit \"%s\" of %s %s", ubuf, whole, why);
    } else {
        double v = convert_value(&from.d, &to.d, num);
        if (!isfinite(v))
            rc = say(msg, msgsize, "\"%s\" is out of range in %s", whole, si);
        else {
            if (value)
                *value = v;
            if (si_unit && si_size)
                vtm__strcpy_n(si_unit, si_size, si);
        }
    }
    return rc;
}

int vtm__quantity(vtm_ctx *ctx, const char *text, const char *unit, double *value,
                  char *si_unit, size_t si_size, char *msg, size_t msgsize)
{
    udunits_env env;
    enter(&env);
    int rc = quantity(ctx, text, unit, value, si_unit, si_size, msg, msgsize);
    leave(&env);
    return rc;
}

/* ---- Units of outputs, tables and inputs ------------------------------------------ */

static int unit_converter(vtm_ctx *ctx, const char *si, const char *unit, double *a, double *b,
                          char *msg, size_t msgsize)
{
    parsed_unit from, to;
    char why[UNIT_MAX + 64];
    si = si ? si : "";
    unit = unit ? unit : "";
    if (parsed_get(ctx, si, NULL, &from, msg, msgsize) ||
        parsed_get(ctx, unit, NULL, &to, msg, msgsize))
        return -1;
    int rc = 0;
    if (!dims_compatible(&to.d, &from.d, ANGLES_OF_DECLARED)) {
        char ubuf[UNIT_MAX], sbuf[UNIT_MAX];
        unit_text(unit, ubuf, sizeof ubuf);
        unit_text(si, sbuf, sizeof sbuf);
        describe_mismatch(&from.d, sbuf, why, sizeof why);
        rc = say(msg, msgsize, "unit \"%s\" %s", ubuf, why);
    } else {
        affine(&from.d, &to.d, a, b);
    }
    return rc;
}

int vtm__unit_converter(vtm_ctx *ctx, const char *si, const char *unit, double *a, double *b,
                        char *msg, size_t msgsize)
{
    udunits_env env;
    enter(&env);
    int rc = unit_converter(ctx, si, unit, a, b, msg, msgsize);
    leave(&env);
    return rc;
}

static int unit_si(vtm_ctx *ctx, const char *unit, char *si, size_t si_size, double *a,
                   double *b, char *msg, size_t msgsize)
{
    parsed_unit from, to;
    char name[UNIT_MAX], why[UNIT_MAX + 64];
    unit = unit ? unit : "";
    if (parsed_get(ctx, unit, NULL, &from, msg, msgsize))
        return -1;
    if (from.d.other)
        return say(msg, msgsize, "unit \"%s\" has no SI form", unit);
    si_name(&from.d, name, sizeof name);
    if (parsed_get(ctx, name, NULL, &to, why, sizeof why))
        return say(msg, msgsize, "internal: SI form \"%s\" of \"%s\": %s", name, unit, why);
    int rc = 0;
    if (!dims_compatible(&from.d, &to.d, ANGLES_MATCH))
        rc = say(msg, msgsize, "internal: \"%s\" does not convert to its SI form %s", unit, name);
    else if (si && si_size && strlen(name) >= si_size)
        rc = say(msg, msgsize, "the SI form of \"%s\", %s, is too long", unit, name);
    else {
        affine(&from.d, &to.d, a, b);
        if (si && si_size)
            vtm__strcpy_n(si, si_size, name);
    }
    return rc;
}

int vtm__unit_si(vtm_ctx *ctx, const char *unit, char *si, size_t si_size, double *a, double *b,
                 char *msg, size_t msgsize)
{
    udunits_env env;
    enter(&env);
    int rc = unit_si(ctx, unit, si, si_size, a, b, msg, msgsize);
    leave(&env);
    return rc;
}

static int unit_compatible(vtm_ctx *ctx, const char *a, const char *b, char *msg, size_t msgsize)
{
    parsed_unit pa, pb;
    a = a ? a : "";
    b = b ? b : "";
    if (parsed_get(ctx, a, NULL, &pa, msg, msgsize) || parsed_get(ctx, b, NULL, &pb, msg, msgsize))
        return -1;
    return dims_compatible(&pa.d, &pb.d, ANGLES_MATCH);
}

int vtm__unit_compatible(vtm_ctx *ctx, const char *a, const char *b, char *msg, size_t msgsize)
{
    udunits_env env;
    enter(&env);
    int rc = unit_compatible(ctx, a, b, msg, msgsize);
    leave(&env);
    return rc;
}

/* ---- The cache's maker and its test (units.h) ------------------------------------- */

int vtm__units_answer(vtm_ctx *ctx, const char *text, int cached, vtm__cached_unit *out,
                      char *si, size_t si_size, char *msg, size_t msgsize)
{
    parsed_unit p;
    udunits_env env;
    enter(&env);
    int rc = parsed_lookup(ctx, text, NULL, &p, cached, msg, msgsize);
    leave(&env);
    if (rc)
        return rc;
    memset(out, 0, sizeof *out);
    for (int i = 0; i < NDIM; i++)
        out->e[i] = (signed char)p.d.e[i];
    out->other = (unsigned char)p.d.other;
    out->galilean = (unsigned char)p.d.galilean;
    out->a = p.d.a;
    out->b = p.d.b;
    out->scale = p.d.scale;
    out->offset = p.d.offset;
    if (si && si_size) {
        si[0] = 0;
        if (!p.d.other)
            si_name(&p.d, si, si_size);
    }
    return 0;
}

const char *vtm__units_named(int i) { return i >= 0 && i < NNAMED ? named_units[i].name : NULL; }

double vtm__units_convert(const vtm__cached_unit *from, const vtm__cached_unit *to, double v)
{
    unit_dims f, t;
    dims_of_cached(from, &f);
    dims_of_cached(to, &t);
    return convert_value(&f, &t, v);
}

const vtm__cached_unit *vtm__units_cached(vtm_ctx *ctx, const char *text)
{
    char buf[UNIT_MAX];
    const vtm__cached_unit *c = NULL;
    udunits_env env;
    enter(&env);
    if (ctx && unit_text(text, buf, sizeof buf) && cache_valid(ctx))
        c = cache_find(buf);
    leave(&env);
    return c;
}
