/*
 * sum, gain -- linear combinations of signals (FORMAT.md `sum`, `gain`).
 *
 *   sum:  y = u_1 + ... + u_n     (inputs in one unit; y in that unit)
 *   gain: y = k u                 (k any quantity, default 1; y in the product
 *                                  of k's unit and the input's, as `product`
 *                                  writes it: "(W/K)*(K)")
 *
 * No unknowns, no equations: y is derived, with the gradients added up.
 */
#include "comp.h"

#include <stdio.h>
#include <string.h>

/* The unit of a list of signals: the first one's that is not a plain number's. */
static const char *inputs_unit(const vtm_signal *const *u, int n)
{
    for (int i = 0; i < n; i++) {
        const char *un = api->signal_unit(u[i]);
        if (un && *un && strcmp(un, "1") != 0)
            return un;
    }
    return "1";
}

static void no_residual(vtm_comp *c, vtm_eval *ev) {}

/* ---- sum ---------------------------------------------------------------------- */

static const vtm_param_desc sum_params[] = {
    {"inputs", VTM_PARAM_SIGNALS, "*", NULL, "the signals to add, a list [u1, u2, ...]", NULL},
    {0},
};
static const vtm_var_desc sum_vars[] = {
    {"y", "*", "the sum of the inputs"},
    {0},
};

typedef struct sum {
    const vtm_signal *const *u;
    int n;
} sum;

static int sum_setup(vtm_comp *c)
{
    sum *s = api->data(c);
    s->n = api->signals(c, 0, &s->u);
    if (s->n < 1)
        return api->error(c, 0, "needs at least one input");
    return 0;
}

static int sum_pattern(vtm_comp *c)
{
    sum *s = api->data(c);
    api->var_unit(c, 0, inputs_unit(s->u, s->n));
    /* every input in one unit (the first one's that is not a plain number's) */
    for (int i = 0; i < s->n; i++)
        api->require_unit(c, s->u[i], inputs_unit(s->u, s->n), NULL, "an input of a sum");
    return 0;
}

static void sum_derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    sum *s = api->data(c);
    vtm_dual_const(out, 0);
    for (int i = 0; i < s->n; i++) {
        vtm_dual g;
        api->grad(ev, s->u[i], &g);
        out->v += g.v;
        vtm_dual_axpy_grad(out, 1.0, &g);
    }
}

const vtm_type vtm__type_sum = {
    VTM_TYPE_HEAD("sum"),
    .doc = "the sum of a list of signals",
    .equations = "y = u_1 + ... + u_n",
    .params = sum_params,
    .vars = sum_vars,
    .instance_size = sizeof(sum),
    .setup = sum_setup,
    .pattern = sum_pattern,
    .residual = no_residual,
    .derive = sum_derive,
};

/* ---- gain --------------------------------------------------------------------- */

static const vtm_param_desc gain_params[] = {
    {"input", VTM_PARAM_SIGNAL, "*", NULL, "the signal u", NULL},
    {"k", VTM_PARAM_QUANTITY, "*", "1", "the factor", NULL},
    {0},
};
static const vtm_var_desc gain_vars[] = {
    {"y", "*", "k times the input, in the product of k's unit and the input's"},
    {0},
};

typedef struct gain {
    const vtm_signal *u;
    double k;
    char unit[192]; /* "(k's unit)*(the input's)" when k has a unit */
} gain;

static int gain_setup(vtm_comp *c)
{
    gain *g = api->data(c);
    g->u = api->signal(c, 0);
    g->k = api->quantity(c, 1);
    return 0;
}

static int gain_pattern(vtm_comp *c)
{
    gain *g = api->data(c);
    const char *ku = api->quantity_unit(c, 1), *uu = inputs_unit(&g->u, 1);
    if (!ku || !*ku || !strcmp(ku, "1") || !strcmp(ku, "*")) { /* a plain factor */
        api->var_unit(c, 0, uu);
        return 0;
    }
    int w = strcmp(uu, "1") ? snprintf(g->unit, sizeof g->unit, "(%s)*(%s)", ku, uu)
                            : snprintf(g->unit, sizeof g->unit, "%s", ku);
    if (w < 0 || (size_t)w >= sizeof g->unit)
        return api->error(c, 1, "the unit of k times the input's is too long");
    api->var_unit(c, 0, g->unit);
    return 0;
}

static void gain_derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    gain *g = api->data(c);
    vtm_dual u;
    api->grad(ev, g->u, &u);
    vtm_dual_chain2(out, g->k * u.v, g->k, &u, 0, NULL);
}

/* dy/dk = u */
static int gain_sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    gain *g = api->data(c);
    if (rq->param != 1)
        return -1;
    if (rq->what == VTM_SENS_DERIVED)
        vtm_dual_add(rq->out, rq->col, api->value(ev, g->u));
    return 0;
}

const vtm_type vtm__type_gain = {
    VTM_TYPE_HEAD("gain"),
    .doc = "a signal times a constant factor",
    .equations = "y = k u",
    .params = gain_params,
    .vars = gain_vars,
    .instance_size = sizeof(gain),
    .setup = gain_setup,
    .pattern = gain_pattern,
    .residual = no_residual,
    .derive = gain_derive,
    .param_sens = gain_sens,
};
