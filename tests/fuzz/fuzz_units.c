/*
 * fuzz_units.c -- quantities and units (units.c, through UDUNITS-2).
 *
 * Input: one selector byte, then text (up to the first NUL). The selector's
 * low bits pick a declared unit from the units that component parameters,
 * tables and outputs use (or "*", any unit); its high bits pick the call:
 *
 *   0  vtm__quantity(text, declared): on success the value is finite and,
 *      for "*", the SI unit it names is its own SI form;
 *   1  vtm__unit_si(text): on success a is finite and non-zero, b finite,
 *      and the SI name parses back to itself with a = 1, b = 0;
 *   2  vtm__unit_converter(declared, text): a finite and non-zero, b finite;
 *   3  vtm__unit_compatible(A, B) for text "A|B" (or text and declared)
 *      answers the same both ways round.
 *
 * vtm__is_number runs on every text. One context holds the unit system for
 * the whole run.
 */
#include "fuzz.h"

static const char *const declared[] = {
    "*", "1", "K", "W", "W/K", "J/K", "J/(kg*K)", "Pa", "kg/s", "m^3/s", "rad/s", "m^3", "m",
    "s", "kg/m^3", "Pa*s^2/m^6", "Pa*s^2", "N*m", "V", "degC", "kW/K", "rpm", "bar", "L/min",
    "km/h", "degF", "kWh", "m^2", "Pa*s", "1/K", "A", "rad"};
#define NDECL ((int)(sizeof declared / sizeof declared[0]))

static void check_si_form(vtm_ctx *ctx, const char *si, const char *from)
{
    char si2[128] = "", msg[512] = "";
    double a = NAN, b = NAN;
    FUZZ_CHECK(vtm__unit_si(ctx, si, si2, sizeof si2, &a, &b, msg, sizeof msg) == 0,
               "SI form \"%s\" of \"%s\" does not parse: %s", si, from, msg);
    FUZZ_CHECK(strcmp(si, si2) == 0, "SI form \"%s\" of \"%s\" has SI form \"%s\"", si, from,
               si2);
    FUZZ_CHECK(a == 1 && b == 0, "SI form \"%s\" of \"%s\" maps with a = %.17g, b = %.17g", si,
               from, a, b);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vtm_ctx *ctx = fuzz_ctx();
    char text[600], si[128], msg[512];
    double v, a, b;
    if (size < 1)
        return 0;
    int sel = data[0];
    const char *unit = declared[sel % NDECL];
    size_t n = size - 1;
    const uint8_t *nul = memchr(data + 1, 0, n);
    if (nul)
        n = (size_t)(nul - (data + 1));
    if (n >= sizeof text)
        n = sizeof text - 1;
    memcpy(text, data + 1, n);
    text[n] = 0;

    (void)vtm__is_number(text, &v);
    switch ((sel / NDECL) % 4) {
    case 0:
        si[0] = 0;
        if (vtm__quantity(ctx, text, unit, &v, si, sizeof si, msg, sizeof msg) == 0) {
            FUZZ_CHECK(isfinite(v), "\"%s\" in %s is %g", text, unit, v);
            if (strcmp(unit, "*") == 0)
                check_si_form(ctx, si, text);
        }
        break;
    case 1:
        if (vtm__unit_si(ctx, text, si, sizeof si, &a, &b, msg, sizeof msg) == 0) {
            FUZZ_CHECK(isfinite(a) && a != 0 && isfinite(b), "\"%s\": a = %g, b = %g", text, a,
                       b);
            check_si_form(ctx, si, text);
        }
        break;
    case 2:
        if (strcmp(unit, "*") != 0 &&
            vtm__unit_converter(ctx, unit, text, &a, &b, msg, sizeof msg) == 0)
            FUZZ_CHECK(isfinite(a) && a != 0 && isfinite(b), "%s to \"%s\": a = %g, b = %g",
                       unit, text, a, b);
        break;
    default: {
        char *bar = strchr(text, '|');
        const char *ua = text, *ub = unit;
        if (bar) {
            *bar = 0;
            ub = bar + 1;
        }
        if (strcmp(ub, "*") == 0)
            break;
        int ab = vtm__unit_compatible(ctx, ua, ub, msg, sizeof msg);
        int ba = vtm__unit_compatible(ctx, ub, ua, msg, sizeof msg);
        FUZZ_CHECK(ab == ba, "compatible(\"%s\", \"%s\") = %d but the other way %d", ua, ub, ab,
                   ba);
        break;
    }
    }
    return 0;
}
