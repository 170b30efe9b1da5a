/*
 * valve -- a flow resistance whose area is set by a signal (FORMAT.md
 * `valve`; seed 000 eq. 3-4 with the area scaled).
 *
 *   p_from - p_to = dp = c2 |q| q / a^2,   q = m / rho_upwind   [Pa], q [m^3/s]
 *   a = min(max(opening, leakage), 1)                            [1]
 *
 * c2 [Pa*s^2/m^6] is the coefficient at full opening; `opening` (0..1, usually
 * thermostat.opening or a controller output) scales the flow area; `leakage`
 * (default 1e-4) is the fraction of the full-open area left when the valve is
 * closed, so the system stays regular. An opening above 1 is taken as 1 (a
 * valve cannot open wider than fully). |q| q is regularised as in law.c,
 * with the width scaled by a (comp.h): dp = c2 f(q / a) with f the full-open
 * law, so a closed valve passes the leakage flow a sqrt(dp / c2) of its
 * formula and not the far smaller flow of the law's linear part.
 *
 * Unknown: m_flow [kg/s], positive from `from` to `to` (upwind enthalpy, as
 * for a resistance). Both clamps are exact: mode 0 (a = leakage), 1 (a =
 * opening), 2 (a = 1), switched at the roots g0 = opening - leakage and
 * g1 = opening - 1.
 */
#include "comp.h"

enum { P_FROM, P_TO, P_C2, P_OPENING, P_LEAKAGE };
enum { V_M_FLOW, V_DP, V_OPENING };
enum { M_LEAK, M_OPEN, M_FULL };

static const vtm_param_desc params[] = {
    {"from", VTM_PARAM_NODE, NULL, NULL, "upstream node (positive flow leaves it)", NULL},
    {"to", VTM_PARAM_NODE, NULL, NULL, "downstream node", NULL},
    {"c2", VTM_PARAM_QUANTITY, "Pa*s^2/m^6", NULL,
     "quadratic coefficient at full opening: dp = c2 |q| q / a^2", "> 0"},
    {"opening", VTM_PARAM_SIGNAL, "1", NULL,
     "flow area as a fraction of full opening, 0..1 (usually a reference)", NULL},
    {"leakage", VTM_PARAM_QUANTITY, "1", "1e-4",
     "fraction of the full-open area left when closed", "(0, 1)"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"m_flow", "kg/s", "mass flow, positive from `from` to `to`"},
    {"dp", "Pa", "pressure drop p_from - p_to"},
    {"opening", "1", "effective opening a = min(max(opening, leakage), 1)"},
    {0},
};

typedef struct valve {
    vtm_branch br;
    double c2, leak;
    const vtm_signal *opening;
    int mode;
} valve;


/* The mode for an opening o; at a threshold the side is given by side[j]. */
static int classify(const valve *v, double o, const int *dir)
{
    double g[2] = {o - v->leak, o - 1.0};
    int m = 0;
    for (int j = 0; j < 2; j++) {
        int s = dir && dir[j] ? dir[j] : g[j] > 0 ? 1 : g[j] < 0 ? -1 : (v->mode > j ? 1 : -1);
        m += s > 0;
    }
    return m;
}

/* The effective opening a with its gradient, in the stored mode. */
static void area(valve *v, vtm_eval *ev, vtm_dual *a)
{
    if (v->mode == M_LEAK)
        vtm_dual_const(a, v->leak);
    else if (v->mode == M_FULL)
        vtm_dual_const(a, 1.0);
    else
        api->grad(ev, v->opening, a);
}

static double area_value(valve *v, vtm_eval *ev)
{
    return v->mode == M_LEAK ? v->leak : v->mode == M_FULL ? 1.0 : api->value(ev, v->opening);
}

static int setup(vtm_comp *c)
{
    valve *v = api->data(c);
    int st;
    v->c2 = api->quantity(c, P_C2);
    v->leak = api->quantity(c, P_LEAKAGE);
    v->opening = api->signal(c, P_OPENING);
    if (!(v->c2 > 0))
        return api->error(c, P_C2, "c2 must be positive");
    if (!(v->leak > 0 && v->leak < 1))
        return api->error(c, P_LEAKAGE, "leakage must be in (0, 1)");
    if ((st = api->branch_setup(c, &v->br, P_FROM, P_TO, NULL, 0)))
        return st;
    api->var_unknown(c, V_M_FLOW, v->br.m);
    api->roots(c, 2);
    return 0;
}

static int pattern(vtm_comp *c)
{
    valve *v = api->data(c);
    vtm__law_pattern(c, &v->br);
    api->reserve_signal(c, v->br.eq, v->opening);
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    valve *v = api->data(c);
    y[v->br.m] = 0;
    v->mode = M_LEAK;
    v->mode = classify(v, api->value(ev, v->opening), NULL);
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    valve *v = api->data(c);
    double a = area_value(v, ev);
    vtm__law law = {.c2 = v->c2 / (a * a), .flow_scale = a};
    vtm__law_residual_inline(ev, &v->br, &law);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    valve *v = api->data(c);
    vtm_dual a;
    area(v, ev, &a);
    vtm__law law = {.c2 = v->c2 / (a.v * a.v), .flow_scale = a.v};
    vtm__law_jacobian(ev, &v->br, &law);
    if (v->mode == M_OPEN) {
        /* dp = c2 f(q / a): d(dp)/da = -(q / a) d(dp)/dq, so
         * dF/da = (q / a) d(dp)/dq = m d(dp)/dm / a (2 dp / a off the regularisation) */
        double m = api->branch_m(ev, &v->br), dm, dr;
        vtm_node_state su;
        api->node_state(ev, vtm__upwind(&v->br, m), &su);
        vtm__law_dp(&law, m, su.rho.v, api->regularization(ev), &dm, &dr);
        api->jac_add_dual(ev, v->br.eq, &a, m * dm / a.v);
    }
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    valve *v = api->data(c);
    if (var == V_OPENING) {
        area(v, ev, out);
        return;
    }
    /* V_DP */
    vtm_node_state sa, sb;
    api->node_state(ev, v->br.a, &sa);
    api->node_state(ev, v->br.b, &sb);
    vtm_dual_lin2(out, 1.0, &sa.p, -1.0, &sb.p);
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    valve *v = api->data(c);
    double o = api->value(ev, v->opening);
    g[0] = vtm__tie(o - v->leak, v->mode > 0 ? 1 : -1);
    g[1] = vtm__tie(o - 1.0, v->mode > 1 ? 1 : -1);
}

/* At a located root, and also with no root crossed (every dir[k] = 0): then
 * the mode is checked against the values (ties keep the current side). */
static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    valve *v = api->data(c);
    int m = classify(v, api->value(ev, v->opening), dir);
    return vtm__set_mode(&v->mode, m);
}

/* F = p_a - p_b - dp(m), dp linear in c2: dF/dc2 = -dp / c2. */
static int sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    valve *v = api->data(c);
    if (rq->param != P_C2)
        return -1;
    if (rq->what != VTM_SENS_RESIDUAL)
        return 0;
    double a = area_value(v, ev), m = api->branch_m(ev, &v->br), dm, dr;
    vtm__law law = {.c2 = v->c2 / (a * a), .flow_scale = a};
    double rho = vtm__branch_rho(ev, &v->br, vtm__upwind(&v->br, m));
    double dp = vtm__law_dp(&law, m, rho, api->regularization(ev), &dm, &dr);
    api->jac_add(ev, v->br.eq, rq->col, -dp / v->c2, 0);
    return 0;
}

const vtm_type vtm__type_valve = {
    VTM_TYPE_HEAD("valve"),
    .doc = "flow resistance with a variable opening (thermostat valve, bypass, shutter)",
    .equations = "p_from - p_to = c2 |q| q / a^2 (q = m/rho_upwind), "
                 "a = min(max(opening, leakage), 1)",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(valve),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .roots = roots,
    .event = event,
    .param_sens = sens,
};
