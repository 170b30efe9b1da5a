/*
 * domain.c -- the values a parameter allows (vtm_param_desc.domain).
 *
 *   domain  := op bound | open bound "," bound close
 *   op      := ">" | ">=" | "<" | "<="
 *   open    := "(" | "["          close := ")" | "]"
 *   bound   := a number in the parameter's SI unit, or the name of another
 *              QUANTITY parameter of the same type (its value, in SI)
 *
 * "> 0" on a temperature [K] is "above absolute zero"; "(0, 1]" an
 * efficiency; "> T_open" a thermostat's full-open temperature. Parsed at
 * registration (a malformed domain refuses the type) and again where it is
 * used; a domain is a few characters, so nothing is cached beyond the parse.
 */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

static const char *skip(const char *p)
{
    while (*p == ' ')
        p++;
    return p;
}

/* A bound at *pp: a number or a parameter name (index into t's params). */
static int parse_bound(const vtm_type *t, const char **pp, double *v, int *param, char *msg,
                       size_t msz)
{
    const char *p = skip(*pp);
    *param = -1;
    if (isalpha((unsigned char)*p) || *p == '_') {
        const char *q = p;
        while (isalnum((unsigned char)*q) || *q == '_' || *q == '.')
            q++;
        size_t n = (size_t)(q - p);
        for (int i = 0; t && t->params[i].name; i++)
            if (strlen(t->params[i].name) == n && !strncmp(t->params[i].name, p, n)) {
                if (t->params[i].kind != VTM_PARAM_QUANTITY) {
                    snprintf(msg, msz, "bound %s is not a quantity parameter", t->params[i].name);
                    return -1;
                }
                *param = i;
                *v = 0;
                *pp = q;
                return 0;
            }
        snprintf(msg, msz, "bound '%.*s' is no parameter of the type", (int)n, p);
        return -1;
    }
    char *end;
    double x = strtod(p, &end);
    if (end == p || !isfinite(x)) {
        snprintf(msg, msz, "'%s' has no number or parameter name where a bound should be", *pp);
        return -1;
    }
    *v = x;
    *pp = end;
    return 0;
}

int vtm__domain_parse(const vtm_type *t, const char *text, vtm__domain *d, char *msg, size_t msz)
{
    memset(d, 0, sizeof *d);
    d->lo_param = d->hi_param = -1;
    if (!text)
        return 0;
    const char *p = skip(text);
    if (*p == '(' || *p == '[') {
        d->has_lo = d->has_hi = 1;
        d->lo_open = *p == '(';
        p++;
        if (parse_bound(t, &p, &d->lo, &d->lo_param, msg, msz))
            return -1;
        p = skip(p);
        if (*p != ',') {
            snprintf(msg, msz, "domain \"%s\": an interval is (lo, hi), [lo, hi], ...", text);
            return -1;
        }
        p++;
        if (parse_bound(t, &p, &d->hi, &d->hi_param, msg, msz))
            return -1;
        p = skip(p);
        if (*p != ')' && *p != ']') {
            snprintf(msg, msz, "domain \"%s\": an interval ends with ) or ]", text);
            return -1;
        }
        d->hi_open = *p == ')';
        p++;
    } else if (*p == '>' || *p == '<') {
        int lower = *p == '>';
        int open = p[1] != '=';
        p += open ? 1 : 2;
        if (lower) {
            d->has_lo = 1;
            d->lo_open = open;
            if (parse_bound(t, &p, &d->lo, &d->lo_param, msg, msz))
                return -1;
        } else {
            d->has_hi = 1;
            d->hi_open = open;
            if (parse_bound(t, &p, &d->hi, &d->hi_param, msg, msz))
                return -1;
        }
    } else {
        snprintf(msg, msz, "domain \"%s\" is not \"> x\", \">= x\", \"< x\", \"<= x\" or an interval",
                 text);
        return -1;
    }
    if (*skip(p)) {
        snprintf(msg, msz, "domain \"%s\" has more after its end", text);
        return -1;
    }
    if (d->has_lo && d->has_hi && d->lo_param < 0 && d->hi_param < 0 && !(d->lo <= d->hi)) {
        snprintf(msg, msz, "domain \"%s\" is empty", text);
        return -1;
    }
    return 0;
}

int vtm__domain_holds(const vtm__domain *d, double v)
{
    if (!isfinite(v))
        return 0;
    if (d->has_lo && !(d->lo_open ? v > d->lo : v >= d->lo))
        return 0;
    if (d->has_hi && !(d->hi_open ? v < d->hi : v <= d->hi))
        return 0;
    return 1;
}

/* "> 0 K", "in (0, 1]", "> T_open (363.15 K)" */
void vtm__domain_text(const vtm_type *t, const vtm__domain *d, const char *unit, char *buf,
                      size_t n)
{
    char lo[128] = "", hi[128] = "";
    const char *u = unit && *unit && strcmp(unit, "1") && strcmp(unit, "*") ? unit : "";
    const char *sp = *u ? " " : "";
    if (d->has_lo) {
        if (d->lo_param >= 0 && t)
            snprintf(lo, sizeof lo, "%s (%.6g%s%s)", t->params[d->lo_param].name, d->lo, sp, u);
        else
            snprintf(lo, sizeof lo, "%.6g", d->lo);
    }
    if (d->has_hi) {
        if (d->hi_param >= 0 && t)
            snprintf(hi, sizeof hi, "%s (%.6g%s%s)", t->params[d->hi_param].name, d->hi, sp, u);
        else
            snprintf(hi, sizeof hi, "%.6g", d->hi);
    }
    int lo_num = d->has_lo && d->lo_param < 0, hi_num = d->has_hi && d->hi_param < 0;
    if (d->has_lo && d->has_hi)
        snprintf(buf, n, "in %c%s, %s%c%s%s", d->lo_open ? '(' : '[', lo, hi,
                 d->hi_open ? ')' : ']', hi_num ? sp : "", hi_num ? u : "");
    else if (d->has_lo)
        snprintf(buf, n, "%s %s%s%s", d->lo_open ? ">" : ">=", lo, lo_num ? sp : "",
                 lo_num ? u : "");
    else if (d->has_hi)
        snprintf(buf, n, "%s %s%s%s", d->hi_open ? "<" : "<=", hi, hi_num ? sp : "",
                 hi_num ? u : "");
    else
        snprintf(buf, n, "finite");
}

int vtm__param_has_domain(const vtm_param_desc *pd)
{
    return pd->kind != VTM_PARAM_CHOICE && pd->choices && *pd->choices;
}
