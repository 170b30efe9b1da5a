/*
 * valve4 -- a 4-way valve for coolant: two flow paths, straight or crossed
 * (seed 003 section 3.3, Figure 16: "developed ... starting from the model
 * of the 3-way valve"; section 4: two 4-way valves switch the loops between
 * configurations 0, 1 and 2).
 *
 *   straight (position 0):  a -> b  and  c -> d
 *   crossed  (position 1):  a -> d  and  c -> b
 *
 * Four branches ab, cd, ad, cb, each a valve (FORMAT.md `valve`) at full
 * open coefficient c2:
 *
 *   p_from - p_to = c2 |q| q / o^2,   q = m / rho                [Pa]
 *   o_ab = o_cd = l + (1 - l) s(1 - x),  o_ad = o_cb = l + (1 - l) s(x)
 *   s(z) = z^2 (3 - 2 z) on [0, 1], 0 below, 1 above
 *
 * x the position (0..1, a reference: a controller's output, through a lag
 * or rate_limiter for the actuator's travel time), l the leakage (fraction
 * of the full-open area left when closed, default 1e-4). Between 0 and 1
 * all four paths are partly open, as in a real valve on its way. The area
 * moves along the C1 step s (slowly near the ends, where a valve's area
 * changes least with its travel), so that at the ends, where it rests, the
 * opening has no slope: a lag's round-off past its target, or a position
 * outside [0, 1], is the nearer end, and 1/o^2 at the closed end (o = l)
 * does not vary with x. |q| q is
 * regularised as in `valve`: dp = c2 f(q / o) with f(z) = z sqrt(z^2 +
 * d^2), d = 1e-5 m^3/s, so a closed path passes its leakage flow. Flow may
 * reverse in every path (upwind enthalpy). For a liquid only (rho constant).
 */
#include "ev.h"

#define Q_SMALL 1e-5 /* [m^3/s] zero-flow regularisation, as the built-in valve */

enum { P_A, P_B, P_C, P_D, P_C2, P_POSITION, P_LEAKAGE };
enum { V_POSITION, V_AB, V_CD, V_AD, V_CB };

static const vtm_param_desc params[] = {
    {"a", VTM_PARAM_NODE, NULL, NULL, "port a: flows to b when straight, to d when crossed", NULL},
    {"b", VTM_PARAM_NODE, NULL, NULL, "port b", NULL},
    {"c", VTM_PARAM_NODE, NULL, NULL, "port c: flows to d when straight, to b when crossed", NULL},
    {"d", VTM_PARAM_NODE, NULL, NULL, "port d", NULL},
    {"c2", VTM_PARAM_QUANTITY, "Pa*s^2/m^6", NULL,
     "quadratic coefficient of one open path: dp = c2 |q| q / o^2", "> 0"},
    {"position", VTM_PARAM_SIGNAL, "1", NULL,
     "0 straight, 1 crossed (usually a reference; outside [0, 1]: the nearer end)", NULL},
    {"leakage", VTM_PARAM_QUANTITY, "1", "1e-4", "fraction of the full-open area left when closed",
     "(0, 1)"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"position", "1", "valve position (0 straight, 1 crossed)"},
    {"ab.m_flow", "kg/s", "mass flow a -> b (straight path)"},
    {"cd.m_flow", "kg/s", "mass flow c -> d (straight path)"},
    {"ad.m_flow", "kg/s", "mass flow a -> d (crossed path)"},
    {"cb.m_flow", "kg/s", "mass flow c -> b (crossed path)"},
    {0},
};

typedef struct valve4 {
    vtm_branch br[4]; /* ab, cd, ad, cb */
    double c2;   /* [Pa*s^2/m^6] one open path */
    double leak; /* [1] area fraction left when closed */
    const vtm_signal *x;
} valve4;

static const int ports[4][2] = {{P_A, P_B}, {P_C, P_D}, {P_A, P_D}, {P_C, P_B}};
static const char *names[4] = {"ab", "cd", "ad", "cb"};

static int setup(vtm_comp *c)
{
    valve4 *v = api->data(c);
    v->c2 = api->quantity(c, P_C2);
    v->leak = api->quantity(c, P_LEAKAGE);
    v->x = api->signal(c, P_POSITION);
    for (int k = 0; k < 4; k++) {
        int st = api->branch_setup(c, &v->br[k], ports[k][0], ports[k][1], names[k], 0);
        if (st)
            return st;
        api->var_unknown(c, V_AB + k, v->br[k].m);
    }
    if (v->br[0].medium->kind != VTM_LIQUID)
        return api->error(c, P_A, "valve4 is for a liquid, not %s", v->br[0].medium->name);
    return 0;
}

static int pattern(vtm_comp *c)
{
    valve4 *v = api->data(c);
    for (int k = 0; k < 4; k++) {
        api->branch_pattern(c, &v->br[k]);
        api->reserve_node(c, v->br[k].eq, v->br[k].a);
        api->reserve_node(c, v->br[k].eq, v->br[k].b);
        api->reserve_signal(c, v->br[k].eq, v->x);
    }
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    valve4 *v = api->data(c);
    for (int k = 0; k < 4; k++)
        y[v->br[k].m] = 0;
    return 0;
}

/* dp of path k at flow m with opening o; partials in m and o. */
static double path_dp(const valve4 *v, double m, double o, double reg, double *dm, double *dO)
{
    double rho = v->br[0].medium->rho, q = m / rho, d = Q_SMALL * reg * o;
    double s = q * q + d * d, r = sqrt(s), k = v->c2 / (o * o);
    double dp = k * q * r;
    /* d(dp)/dq = k (2 q^2 + d^2) / r; d(dp)/do = -k q (2 q^2 + d^2) / (o r) (d is o times a constant) */
    double g = k * (2 * q * q + d * d) / r;
    *dm = g / rho;
    *dO = -2 * dp / o + k * q * d * d / (o * r);
    return dp;
}

/* Opening of path k and its slope in x. */
static double opening(const valve4 *v, int k, double x, double *dx)
{
    double ds, z = k < 2 ? 1 - x : x, s = ev_smooth_step(z, &ds);
    *dx = (k < 2 ? -1 : 1) * (1 - v->leak) * ds;
    return v->leak + (1 - v->leak) * s;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    valve4 *v = api->data(c);
    double x = api->value(ev, v->x), reg = api->regularization(ev);
    for (int k = 0; k < 4; k++) {
        const vtm_branch *br = &v->br[k];
        double dm, dO, dx, o = opening(v, k, x, &dx);
        double dp = path_dp(v, api->branch_m(ev, br), o, reg, &dm, &dO);
        api->res_add(ev, br->eq, api->node_p(ev, br->a) - api->node_p(ev, br->b) - dp);
        api->branch_residual(ev, br, 0);
    }
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    valve4 *v = api->data(c);
    vtm_dual x;
    api->grad(ev, v->x, &x);
    double reg = api->regularization(ev);
    for (int k = 0; k < 4; k++) {
        const vtm_branch *br = &v->br[k];
        vtm_node_state sa, sb;
        api->node_state(ev, br->a, &sa);
        api->node_state(ev, br->b, &sb);
        double dm, dO, dx, o = opening(v, k, x.v, &dx);
        path_dp(v, api->branch_m(ev, br), o, reg, &dm, &dO);
        api->jac_add_dual(ev, br->eq, &sa.p, 1.0);
        api->jac_add_dual(ev, br->eq, &sb.p, -1.0);
        api->jac_add(ev, br->eq, br->m, -dm, 0);
        api->jac_add_dual(ev, br->eq, &x, -dO * dx);
        api->branch_jacobian(ev, br, NULL);
    }
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    valve4 *v = api->data(c);
    api->grad(ev, v->x, out); /* V_POSITION; the flows are unknowns */
}

const vtm_type ev_type_valve4 = {
    EV_TYPE_HEAD("valve4"),
    .doc = "4-way coolant valve: paths a->b, c->d (straight) or a->d, c->b (crossed) (plugin ev)",
    .equations = "four valves: dp = c2 |q| q / o^2, o = l + (1 - l) s(1 - x) straight, "
                 "l + (1 - l) s(x) crossed, s(z) = z^2 (3 - 2 z) on [0, 1]",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(valve4),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
};
