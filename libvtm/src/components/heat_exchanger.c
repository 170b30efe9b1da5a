/*
 * heat_exchanger -- two flow paths exchanging heat by the entrance
 * temperature difference method (seed 001; seed 002 eq. 10).
 *
 *   Q = G (T_hot,in - T_cold,in)                                        [W]
 *   G = smin(max(Gc, 0), smin(C_hot, C_cold))                           [W/K]
 *   C = cp m^2 / sqrt(m^2 + m_s^2)   for each side, m_s = 1e-3 kg/s     [W/K]
 *
 * Gc [W/K] is the given heat per entrance temperature difference: a
 * quantity, a reference or (usually) a lookup of the two mass flows
 * `hot.m_flow` and `cold.m_flow` (a table axis in kg/s starting at zero is
 * looked up at |m|: build.c, docs/guide.md). Gc = eps C_min, so no
 * exchanger moves more than the smaller stream can carry:
 * |Q| <= C_min |T_hot,in - T_cold,in|, C_min = cp |m| of the smaller side.
 * G is Gc with that limit applied smoothly:
 *
 * - C is cp |m| made C1 at m = 0 (C ~ cp m^2 / m_s below m_s, and
 *   C <= cp |m| everywhere; relative error (m_s/m)^2/2 above m_s: 5e-3 at
 *   0.01 kg/s, 1.3e-7 at 2 kg/s). So G and Q -> 0 as either flow -> 0, with
 *   zero slope: Q is C1 through zero flow on either side.
 * - smin(a, b) is min(a, b) except where a and b differ by less than 10 %
 *   of their mean, |a - b| < DELTA (a + b) with DELTA = 0.05; there it is
 *   the C1 quadratic blend (a + b)/2 - w/4 - (a - b)^2/(4 w), w = DELTA (a + b),
 *   which meets min(a, b) with equal value and slope at the band's edges and
 *   lies below it inside (by w/4 = DELTA/2 of the mean at a = b). Outside
 *   the band it is exact: a Gc below 0.905 C_min (effectiveness below 0.9:
 *   the contract's radiators, car_udds's radiator table at its grid points)
 *   is used unchanged, so the limit costs nothing where data are physical.
 *   A smooth p-norm (Gc^-n + C_min^-n)^(-1/n) changes every Gc, by about
 *   (Gc/C_min)^n / n: it needs n >= 9 to keep contract 02's radtop.T within
 *   its 0.01 K, and then still takes 2.7 % off car_udds's Gc where
 *   Gc = 0.85 C_min. The blend is exact there and C1 everywhere, which is
 *   what Newton needs.
 * - Gc's domain is >= 0 (heat does not flow from the colder stream to the
 *   hotter): the core refuses a negative constant and fails a run whose
 *   reference or lookup goes negative; the law itself counts a negative Gc
 *   as 0.
 *
 * T_hot,in and T_cold,in are the temperatures of the nodes each side's fluid
 * comes from (upwind: `from` for m >= 0, `to` for m < 0); Q is taken from
 * the hot side's downstream node and given to the cold side's downstream
 * node, which swap with the flow too. Both switches at m = 0 are continuous
 * because G = 0 and dG/dm = 0 there. Each side is a flow path with its own
 * resistance law (quadratic c2/c1 or power c/e), so a heat exchanger is two
 * resistances plus the heat flow between them.
 */
#include "comp.h"

enum { P_HOT_FROM, P_HOT_TO, P_HOT_C2, P_HOT_C1, P_HOT_C, P_HOT_E, P_HOT_CQ,
       P_COLD_FROM, P_COLD_TO, P_COLD_C2, P_COLD_C1, P_COLD_C, P_COLD_E, P_COLD_CQ, P_GC };
enum { V_Q, V_HOT_M, V_COLD_M, V_HOT_DP, V_COLD_DP, V_GC, V_G };

#define HX_M_SMALL VTM_M_SMALL /* [kg/s] m_s: where C = m cp turns into m^2 cp / m_s */
#define HX_DELTA 0.05          /* [1] the smooth minimum's band: |a - b| < DELTA (a + b) */

static const vtm_param_desc params[] = {
    {"hot.from", VTM_PARAM_NODE, NULL, NULL, "hot side inlet node", NULL},
    {"hot.to", VTM_PARAM_NODE, NULL, NULL, "hot side outlet node", NULL},
    VTM__LAW_PARAMS("hot."),
    {"cold.from", VTM_PARAM_NODE, NULL, NULL, "cold side inlet node", NULL},
    {"cold.to", VTM_PARAM_NODE, NULL, NULL, "cold side outlet node", NULL},
    VTM__LAW_PARAMS("cold."),
    {"Gc", VTM_PARAM_SIGNAL, "W/K", NULL,
     "heat per entrance temperature difference (usually a lookup of hot.m_flow, cold.m_flow; "
     "a kg/s axis from 0 is looked up at the flow magnitude); limited smoothly to C_min, the smaller m cp",
     ">= 0"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"Q", "W", "heat from the hot to the cold side"},
    {"hot.m_flow", "kg/s", "hot side mass flow"},
    {"cold.m_flow", "kg/s", "cold side mass flow"},
    {"hot.dp", "Pa", "hot side pressure drop"},
    {"cold.dp", "Pa", "cold side pressure drop"},
    {"Gc", "W/K", "heat per entrance temperature difference as given"},
    {"G", "W/K", "Gc after the C_min limit: Q / (T_hot,in - T_cold,in)"},
    {0},
};

typedef struct heat_exchanger {
    vtm_branch hot, cold;
    vtm__law hot_law, cold_law;
    const vtm_signal *Gc;
    vtm_index acc;
} heat_exchanger;

/* Smooth minimum of a, b >= 0 (see the header) and its partials; NaN in,
 * NaN out (so the core names this component's equation as non-finite). */
static double smin(double a, double b, double *fa, double *fb)
{
    double s = a + b, d = a - b, w = HX_DELTA * s;
    if (isnan(s)) {
        *fa = *fb = NAN;
        return NAN;
    }
    if (s == 0) { /* both zero: smin(a, b) >= 0 is at its minimum, flat */
        *fa = *fb = 0.0;
        return 0.0;
    }
    if (!(fabs(d) < w)) {
        *fa = a <= b ? 1.0 : 0.0;
        *fb = 1.0 - *fa;
        return a <= b ? a : b;
    }
    double k = 0.5 - 0.25 * HX_DELTA, r = d / s;
    *fa = k - r / (2 * HX_DELTA) + r * r / (4 * HX_DELTA);
    *fb = k + r / (2 * HX_DELTA) + r * r / (4 * HX_DELTA);
    return k * s - d * r / (4 * HX_DELTA);
}

/* Capacity rate of one side, cp |m| made C1 at zero flow [W/K]; dC/dm. */
static double capacity(double cp, double m, double *dC)
{
    double s = m * m + HX_M_SMALL * HX_M_SMALL, r = sqrt(s);
    *dC = cp * m * (m * m + 2 * HX_M_SMALL * HX_M_SMALL) / (s * r);
    return cp * m * m / r;
}

/* G from Gc and the two flows [W/K], with its partials. */
static double limited(const heat_exchanger *x, double Gc, double mh, double mc, double *dGc,
                      double *dmh, double *dmc)
{
    double dCh, dCc, fh, fc, fg, fm;
    double Ch = capacity(x->hot.medium->cp, mh, &dCh), Cc = capacity(x->cold.medium->cp, mc, &dCc);
    double Cmin = smin(Ch, Cc, &fh, &fc);
    double G = smin(Gc < 0 ? 0.0 : Gc, Cmin, &fg, &fm);
    *dGc = Gc < 0 ? 0.0 : fg;
    *dmh = fm * fh * dCh;
    *dmc = fm * fc * dCc;
    return G;
}

static int setup(vtm_comp *c)
{
    heat_exchanger *x = api->data(c);
    int st;
    if ((st = vtm__law_read(c, P_HOT_C2, &x->hot_law)))
        return st;
    if ((st = vtm__law_read(c, P_COLD_C2, &x->cold_law)))
        return st;
    if ((st = api->branch_setup(c, &x->hot, P_HOT_FROM, P_HOT_TO, "hot", 0)))
        return st;
    if ((st = api->branch_setup(c, &x->cold, P_COLD_FROM, P_COLD_TO, "cold", 0)))
        return st;
    api->var_unknown(c, V_HOT_M, x->hot.m);
    api->var_unknown(c, V_COLD_M, x->cold.m);
    x->Gc = api->signal(c, P_GC);
    x->acc = api->account(c, VTM_TRANSFER, NULL);
    return 0;
}

static int pattern(vtm_comp *c)
{
    heat_exchanger *x = api->data(c);
    vtm__law_pattern(c, &x->hot);
    vtm__law_pattern(c, &x->cold);
    const vtm_node *nd[4] = {x->hot.a, x->hot.b, x->cold.a, x->cold.b};
    for (int i = 0; i < 4; i++) {
        vtm_index eq = api->node_info(nd[i])->energy_eq;
        api->reserve_signal(c, eq, x->Gc);
        api->reserve(c, eq, x->hot.m);
        api->reserve(c, eq, x->cold.m);
        for (int j = 0; j < 4; j++)
            api->reserve_node(c, eq, nd[j]);
    }
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    heat_exchanger *x = api->data(c);
    y[x->hot.m] = 0;
    y[x->cold.m] = 0;
    return 0;
}

/* The side's downstream node (the one Q goes to or comes from). */
static const vtm_node *downstream(const vtm_branch *br, double m) { return m >= 0 ? br->b : br->a; }

static void residual(vtm_comp *c, vtm_eval *ev)
{
    heat_exchanger *x = api->data(c);
    vtm__law_residual_inline(ev, &x->hot, &x->hot_law);
    vtm__law_residual_inline(ev, &x->cold, &x->cold_law);
    double mh = api->branch_m(ev, &x->hot), mc = api->branch_m(ev, &x->cold), d1, d2, d3;
    double Th = api->node_T(ev, vtm__upwind(&x->hot, mh));
    double Tc = api->node_T(ev, vtm__upwind(&x->cold, mc));
    double Q = limited(x, api->value(ev, x->Gc), mh, mc, &d1, &d2, &d3) * (Th - Tc);
    api->node_heat(ev, downstream(&x->hot, mh), -Q);
    api->node_heat(ev, downstream(&x->cold, mc), Q);
    api->account_add(ev, x->acc, Q);
}

/* G with its gradient. */
static void limited_grad(heat_exchanger *x, vtm_eval *ev, vtm_dual *G)
{
    double mh = api->branch_m(ev, &x->hot), mc = api->branch_m(ev, &x->cold), dGc, dmh, dmc;
    vtm_dual Gc, m;
    api->grad(ev, x->Gc, &Gc);
    double g = limited(x, Gc.v, mh, mc, &dGc, &dmh, &dmc);
    vtm_dual_var(&m, mh, x->hot.m);
    vtm_dual_chain2(G, g, dGc, &Gc, dmh, &m);
    vtm_dual_var(&m, mc, x->cold.m);
    vtm_dual_axpy_grad(G, dmc, &m);
}

static void heat(heat_exchanger *x, vtm_eval *ev, vtm_dual *Q)
{
    double mh = api->branch_m(ev, &x->hot), mc = api->branch_m(ev, &x->cold);
    vtm_node_state sh, sc;
    vtm_dual G, dT;
    api->node_state(ev, vtm__upwind(&x->hot, mh), &sh);
    api->node_state(ev, vtm__upwind(&x->cold, mc), &sc);
    limited_grad(x, ev, &G);
    vtm_dual_lin2(&dT, 1.0, &sh.T, -1.0, &sc.T);
    vtm_dual_mul(Q, &G, &dT);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    heat_exchanger *x = api->data(c);
    vtm__law_jacobian(ev, &x->hot, &x->hot_law);
    vtm__law_jacobian(ev, &x->cold, &x->cold_law);
    double mh = api->branch_m(ev, &x->hot), mc = api->branch_m(ev, &x->cold);
    vtm_dual Q, mQ;
    heat(x, ev, &Q);
    mQ = Q;
    mQ.v = -Q.v;
    for (int i = 0; i < mQ.n; i++)
        mQ.d[i] = -mQ.d[i];
    api->node_heat_jac(ev, downstream(&x->hot, mh), &mQ);
    api->node_heat_jac(ev, downstream(&x->cold, mc), &Q);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    heat_exchanger *x = api->data(c);
    if (var == V_Q) {
        heat(x, ev, out);
        return;
    }
    if (var == V_GC) {
        api->grad(ev, x->Gc, out);
        return;
    }
    if (var == V_G) {
        limited_grad(x, ev, out);
        return;
    }
    const vtm_branch *br = var == V_HOT_DP ? &x->hot : &x->cold;
    vtm_node_state sa, sb;
    api->node_state(ev, br->a, &sa);
    api->node_state(ev, br->b, &sb);
    vtm_dual_lin2(out, 1.0, &sa.p, -1.0, &sb.p);
}

const vtm_type vtm__type_heat_exchanger = {
    VTM_TYPE_HEAD("heat_exchanger"),
    .doc = "two flow paths exchanging heat by the entrance temperature difference (ETD) method",
    .equations = "Q = G (T_hot,in - T_cold,in), G = Gc limited smoothly to C_min (C = m cp of "
                 "each side, C1 at zero flow), taken from the hot side's downstream node and "
                 "given to the cold side's (inlet and downstream node follow each side's flow); "
                 "each side: p_from - p_to = resistance law",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(heat_exchanger),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
};
