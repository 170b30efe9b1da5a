/*
 * max, min -- the largest or smallest of a list of signals (FORMAT.md `max`,
 * `min`).
 *
 *   max: y = max(u_1, ..., u_n)      min: y = min(u_1, ..., u_n)
 *
 * The inputs are quantities, references or lookups, all in one unit; y is in
 * that unit. No unknowns, no equations. The selection is exact: the mode is
 * the index k of the current extreme, y = u_k with u_k's gradient, and the
 * roots are g_j = u_j - u_k (max) or u_k - u_j (min) for j != k, which cross
 * upwards when u_j overtakes; g_k is the constant 1. At t0 (and on a tie at an
 * event) the first extreme in the list is taken.
 */
#include "comp.h"

enum { P_INPUTS };
enum { V_Y };

static const vtm_param_desc params[] = {
    {"inputs", VTM_PARAM_SIGNALS, "*", NULL, "the signals, a list [u1, u2, ...]", NULL},
    {0},
};

static const vtm_var_desc max_vars[] = {
    {"y", "*", "the largest input"},
    {0},
};
static const vtm_var_desc min_vars[] = {
    {"y", "*", "the smallest input"},
    {0},
};

typedef struct extreme {
    const vtm_signal *const *u;
    int n;
    int sign; /* +1 max, -1 min */
    int cur;  /* index of the current extreme */
} extreme;


static int setup(vtm_comp *c, int sign)
{
    extreme *x = api->data(c);
    x->sign = sign;
    x->n = api->signals(c, P_INPUTS, &x->u);
    if (x->n < 1)
        return api->error(c, P_INPUTS, "needs at least one input");
    if (x->n > 1)
        api->roots(c, x->n);
    return 0;
}

static int max_setup(vtm_comp *c) { return setup(c, 1); }
static int min_setup(vtm_comp *c) { return setup(c, -1); }

/* The output's unit: the first input's that is not a plain number's. */
static const char *inputs_unit(const vtm_signal *const *u, int n)
{
    for (int i = 0; i < n; i++) {
        const char *un = api->signal_unit(u[i]);
        if (un && *un && strcmp(un, "1") != 0)
            return un;
    }
    return "1";
}

static int pattern(vtm_comp *c)
{
    extreme *x = api->data(c);
    api->var_unit(c, V_Y, inputs_unit(x->u, x->n));
    for (int i = 0; i < x->n; i++)
        api->require_unit(c, x->u[i], inputs_unit(x->u, x->n), NULL,
                          x->sign > 0 ? "an input of a max" : "an input of a min");
    return 0;
}

/* The index of the extreme at ev, preferring `keep` on a tie. */
static int pick(extreme *x, vtm_eval *ev, int keep)
{
    int best = keep;
    double vb = x->sign * api->value(ev, x->u[best]);
    for (int j = 0; j < x->n; j++) {
        double v = x->sign * api->value(ev, x->u[j]);
        if (v > vb) {
            best = j;
            vb = v;
        }
    }
    return best;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    extreme *x = api->data(c);
    x->cur = pick(x, ev, 0);
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev) {}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    extreme *x = api->data(c);
    api->grad(ev, x->u[x->cur], out);
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    extreme *x = api->data(c);
    double vc = api->value(ev, x->u[x->cur]);
    for (int j = 0; j < x->n; j++)
        g[j] = j == x->cur ? 1.0 : vtm__tie(x->sign * (api->value(ev, x->u[j]) - vc), -1);
}

/* At a located root, and also with no root crossed (every dir[k] = 0): then
 * the mode is checked against the values (ties keep the current side). */
static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    extreme *x = api->data(c);
    int k = pick(x, ev, x->cur);
    if (k == x->cur)
        return 0;
    x->cur = k;
    return 1;
}

const vtm_type vtm__type_max = {
    VTM_TYPE_HEAD("max"),
    .doc = "the largest of a list of signals",
    .equations = "y = max(u_1, ..., u_n)",
    .params = params,
    .vars = max_vars,
    .instance_size = sizeof(extreme),
    .setup = max_setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .derive = derive,
    .roots = roots,
    .event = event,
};

const vtm_type vtm__type_min = {
    VTM_TYPE_HEAD("min"),
    .doc = "the smallest of a list of signals",
    .equations = "y = min(u_1, ..., u_n)",
    .params = params,
    .vars = min_vars,
    .instance_size = sizeof(extreme),
    .setup = min_setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .derive = derive,
    .roots = roots,
    .event = event,
};
