/*
 * quotient -- a constant times one signal divided by another (a specific
 * power from a power and a flow, a ratio of two temperatures' differences).
 *
 *   y = k u1 / u2                (k any quantity, default 1; u2 != 0)
 *   dy = (k / u2) du1 - (k u1 / u2^2) du2
 *
 * Units: y measures k's unit times u1's over u2's, kept as the written
 * expression of the SI units ("(J/kg)*(W)/(kg/s)"; a factor without a unit is
 * left out), which the unit checks compare by dimension.
 * u2 = 0 makes the state invalid (api->invalid, naming the component): the
 * step is retried and the run fails if it cannot avoid it.
 * No unknowns, no equations: y is derived, with its gradient, and dy/dk for
 * IDAS forward sensitivities (param_sens).
 */
#include <stdio.h>

#include "comp.h"

enum { P_NUM, P_DEN, P_K };
enum { V_Y };

static const vtm_param_desc params[] = {
    {"u1", VTM_PARAM_SIGNAL, "*", NULL, "the numerator", NULL},
    {"u2", VTM_PARAM_SIGNAL, "*", NULL, "the denominator (never 0)", NULL},
    {"k", VTM_PARAM_QUANTITY, "*", "1", "a constant factor (its unit joins the numerator's)",
     NULL},
    {0},
};
static const vtm_var_desc vars[] = {
    {"y", "*", "k u1 / u2, in k's unit times u1's over u2's"},
    {0},
};

typedef struct quotient {
    const vtm_signal *u1, *u2;
    double k;
    char unit[192];
} quotient;

static int setup(vtm_comp *c)
{
    quotient *q = api->data(c);
    q->u1 = api->signal(c, P_NUM);
    q->u2 = api->signal(c, P_DEN);
    q->k = api->quantity(c, P_K);
    return 0;
}

/* Is `un` a unit (not a plain number's)? */
static int has_unit(const char *un) { return un && *un && strcmp(un, "1") && strcmp(un, "*"); }

static int pattern(vtm_comp *c)
{
    quotient *q = api->data(c);
    const char *uk = api->quantity_unit(c, P_K), *un = api->signal_unit(q->u1),
               *ud = api->signal_unit(q->u2);
    char num[128] = "";
    int w = 0;
    if (has_unit(uk) && has_unit(un))
        w = snprintf(num, sizeof num, "(%s)*(%s)", uk, un);
    else if (has_unit(uk) || has_unit(un))
        w = snprintf(num, sizeof num, "%s", has_unit(uk) ? uk : un);
    if (w < 0 || (size_t)w >= sizeof num)
        return api->error(c, P_NUM, "the quotient's unit is too long");
    if (has_unit(ud))
        w = snprintf(q->unit, sizeof q->unit, "(%s)/(%s)", num[0] ? num : "1", ud);
    else
        w = snprintf(q->unit, sizeof q->unit, "%s", num[0] ? num : "1");
    if (w < 0 || (size_t)w >= sizeof q->unit)
        return api->error(c, P_NUM, "the quotient's unit is too long");
    api->var_unit(c, V_Y, q->unit);
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev) {}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    quotient *q = api->data(c);
    double a = api->value(ev, q->u1), b = api->value(ev, q->u2);
    if (b == 0 || !isfinite(a / b)) {
        api->invalid(ev, "divides by u2 = %g", b);
        vtm_dual_const(out, 0);
        return;
    }
    vtm_dual_const(out, q->k * a / b);
    vtm_dual g;
    api->grad(ev, q->u1, &g);
    vtm_dual_axpy_grad(out, q->k / b, &g);
    api->grad(ev, q->u2, &g);
    vtm_dual_axpy_grad(out, -q->k * a / (b * b), &g);
}

/* dy/dk = u1 / u2 (the sensitivity of the factor, for calibration) */
static int param_sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    quotient *q = api->data(c);
    if (rq->param != P_K)
        return -1;
    if (rq->what == VTM_SENS_DERIVED) {
        double b = api->value(ev, q->u2);
        if (b != 0)
            vtm_dual_add(rq->out, rq->col, api->value(ev, q->u1) / b);
    }
    return 0;
}

const vtm_type vtm__type_quotient = {
    VTM_TYPE_HEAD("quotient"),
    .doc = "a constant times one signal divided by another (a power per unit of flow)",
    .equations = "y = k u1 / u2   (u2 != 0)",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(quotient),
    .setup = setup,
    .pattern = pattern,
    .residual = residual,
    .derive = derive,
    .param_sens = param_sens,
};
