/*
 * product -- a constant times the product of a list of signals (fuel power
 * from an air mass flow, a conductance times a temperature difference).
 *
 *   y = k u_1 u_2 ... u_n        (n >= 1; k any quantity, default 1)
 *   dy = k sum_i (prod_{j != i} u_j) du_i
 *
 * Units: y measures the product of what k was written in and what every input
 * measures, e.g. k "2.9 MJ/kg" times an air mass flow [kg/s] is a power [W]
 * that a heat_source's Q accepts. The unit is kept as the written product of
 * the SI units ("(J/kg)*(kg/s)"; one factor's unit alone when only one has
 * a unit), which the unit checks compare by dimension.
 * No unknowns, no equations: y is derived, with its gradient, and dy/dk for
 * IDAS forward sensitivities (param_sens).
 */
#include <stdio.h>

#include "comp.h"

enum { P_INPUTS, P_K };
enum { V_Y };

static const vtm_param_desc params[] = {
    {"inputs", VTM_PARAM_SIGNALS, "*", NULL, "the signals to multiply, a list [u1, u2, ...]",
     NULL},
    {"k", VTM_PARAM_QUANTITY, "*", "1", "a constant factor (its unit joins the product's)",
     NULL},
    {0},
};
static const vtm_var_desc vars[] = {
    {"y", "*", "k times the product of the inputs, in the product of their units"},
    {0},
};

typedef struct product {
    const vtm_signal *const *u;
    int n;
    double k;
    char unit[192]; /* the product of the units, "1" when all are plain */
} product;

static int setup(vtm_comp *c)
{
    product *p = api->data(c);
    p->n = api->signals(c, P_INPUTS, &p->u);
    if (p->n < 1)
        return api->error(c, P_INPUTS, "needs at least one input");
    p->k = api->quantity(c, P_K);
    return 0;
}

/* Appends "(unit)" to the product text unless the unit is a plain number's. */
static int append_unit(char *buf, size_t size, const char *un)
{
    if (!un || !*un || !strcmp(un, "1") || !strcmp(un, "*"))
        return 0;
    size_t len = strlen(buf);
    int w = snprintf(buf + len, size - len, "%s(%s)", len ? "*" : "", un);
    return w < 0 || (size_t)w >= size - len ? -1 : 0;
}

/* Is `un` a unit (not a plain number's)? */
static int has_unit(const char *un) { return un && *un && strcmp(un, "1") && strcmp(un, "*"); }

static int pattern(vtm_comp *c)
{
    product *p = api->data(c);
    const char *only = NULL; /* the one factor with a unit, if just one has */
    int nunits = 0;
    if (has_unit(api->quantity_unit(c, P_K)))
        nunits++, only = api->quantity_unit(c, P_K);
    for (int i = 0; i < p->n; i++)
        if (has_unit(api->signal_unit(p->u[i])))
            nunits++, only = api->signal_unit(p->u[i]);
    p->unit[0] = '\0';
    int bad = 0;
    if (nunits == 1) {
        bad = snprintf(p->unit, sizeof p->unit, "%s", only) >= (int)sizeof p->unit;
    } else {
        bad = append_unit(p->unit, sizeof p->unit, api->quantity_unit(c, P_K));
        for (int i = 0; i < p->n && !bad; i++)
            bad = append_unit(p->unit, sizeof p->unit, api->signal_unit(p->u[i]));
    }
    if (bad)
        return api->error(c, P_INPUTS, "the product of the units is too long");
    api->var_unit(c, V_Y, p->unit[0] ? p->unit : "1");
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev) {}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    product *p = api->data(c);
    double y = p->k;
    for (int i = 0; i < p->n; i++)
        y *= api->value(ev, p->u[i]);
    vtm_dual_const(out, y);
    for (int i = 0; i < p->n; i++) {
        double others = p->k; /* k prod_{j != i} u_j, without dividing by u_i */
        for (int j = 0; j < p->n; j++)
            if (j != i)
                others *= api->value(ev, p->u[j]);
        vtm_dual g;
        api->grad(ev, p->u[i], &g);
        vtm_dual_axpy_grad(out, others, &g);
    }
}

/* dy/dk = u_1 ... u_n (the sensitivity of the factor, for calibration) */
static int param_sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    product *p = api->data(c);
    if (rq->param != P_K)
        return -1;
    if (rq->what == VTM_SENS_DERIVED) {
        double y = 1.0;
        for (int i = 0; i < p->n; i++)
            y *= api->value(ev, p->u[i]);
        vtm_dual_add(rq->out, rq->col, y);
    }
    return 0;
}

const vtm_type vtm__type_product = {
    VTM_TYPE_HEAD("product"),
    .doc = "a constant times the product of a list of signals (fuel power from an air flow)",
    .equations = "y = k u_1 u_2 ... u_n",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(product),
    .setup = setup,
    .pattern = pattern,
    .residual = residual,
    .derive = derive,
    .param_sens = param_sens,
};
