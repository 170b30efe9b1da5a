/*
 * flow_source -- a machine that forces its flow whatever the pressures: an
 * ideal pump or a prescribed mass flow (FORMAT.md version 1.1; MSL
 * FluidHeatFlow's VolumeFlow / MassFlow sources).
 *
 *   m_flow given:  m = m_set                       [kg/s]
 *   V_flow given:  m = rho_in V_set                 [kg/s], V_set [m^3/s]
 *
 * rho_in is the density of the inlet, the node the fluid leaves (`from` for
 * m >= 0, `to` for m < 0); the setting may be a quantity, a reference or a
 * lookup, and may be zero or negative (the flow then runs from `to` to
 * `from`). The pressure rise dp = p_to - p_from is whatever the rest of the
 * network needs.
 *
 * Shaft power [W], all of it added to the fluid entering the downstream node
 * and counted as work_in:
 *
 *   P = x / efficiency                  x >= eps   (it pumps), x = dp q
 *   P = x s(x / eps) / efficiency       0 < x < eps
 *   P = 0                               x <= 0
 *
 * q = m / rho_in, s(z) = z^2 (3 - 2 z) as for pump and fan (vtm__shaft_power),
 * so P is C1 and never negative. When the network pushes the flow through it
 * (dp q < 0) it is a resistance: in the enthalpy form the pressure drop heats
 * a liquid (h = cp T + p/rho) and leaves a gas isenthalpic; while it pumps,
 * the part of P above dp q heats the fluid the same way. `loss: hydraulic`
 * reads the efficiency as seed 002 eq. 7 does (pump.c, VTM__LOSS_PARAM). eps = 1e-3 W (times
 * the IC continuation's widening): a source has no head of its own to scale
 * it by, and below a milliwatt the smoothing moves at most 1e-3 J in 1000 s
 * per source. Why not a mode switched at roots of dp times the setting (as
 * before): a setting that passes through or sits near zero (a table of time
 * reaching 1e-7 kg/s) puts g on its root within the Newton noise; a gas loop
 * driven so failed at rtol 1e-3 and 1e-5 and raised an event storm at 1e-7
 * (tests/test_machines.c, test_flow_source_through_zero).
 */
#define FS_EPS 1e-3 /* [W] */
#include "comp.h"

enum { P_FROM, P_TO, P_V_FLOW, P_M_FLOW, P_EFF, P_LOSS };
enum { V_M_FLOW, V_V_FLOW, V_DP, V_POWER };

static const vtm_param_desc params[] = {
    {"from", VTM_PARAM_NODE, NULL, NULL, "inlet node (positive flow leaves it)", NULL},
    {"to", VTM_PARAM_NODE, NULL, NULL, "outlet node", NULL},
    {"V_flow", VTM_PARAM_SIGNAL, "m^3/s", "",
     "volume flow at the inlet density (give V_flow or m_flow)", NULL},
    {"m_flow", VTM_PARAM_SIGNAL, "kg/s", "", "mass flow (give V_flow or m_flow)", NULL},
    {"efficiency", VTM_PARAM_QUANTITY, "1", "1", "hydraulic power / shaft power", "(0, 1]"},
    VTM__LOSS_PARAM,
    {0},
};

static const vtm_var_desc vars[] = {
    {"m_flow", "kg/s", "mass flow, positive from `from` to `to`"},
    {"V_flow", "m^3/s", "volume flow at the inlet density"},
    {"dp", "Pa", "pressure rise p_to - p_from"},
    {"power", "W", "shaft power: dp q / efficiency while pumping (dp q > 0), else 0"},
    {0},
};

typedef struct flow_source {
    vtm_branch br;
    const vtm_signal *set; /* m_set [kg/s] or V_set [m^3/s] */
    int volume;            /* 1: the setting is a volume flow */
    double eff;            /* [1] */
    double div;            /* [1] P = shaft(dp q) / div: eff, or 1/(2 - eff) (loss: hydraulic) */
    vtm_index acc;
} flow_source;

static int setup(vtm_comp *c)
{
    flow_source *f = api->data(c);
    int hv = api->given(c, P_V_FLOW), hm = api->given(c, P_M_FLOW);
    if (hv && hm)
        return api->error(c, P_M_FLOW, "give either V_flow or m_flow, not both");
    if (!hv && !hm)
        return api->error(c, -1, "needs the flow it forces: V_flow [m^3/s] or m_flow [kg/s]");
    f->volume = hv;
    f->set = api->signal(c, hv ? P_V_FLOW : P_M_FLOW);
    f->eff = api->quantity(c, P_EFF);
    if (!(f->eff > 0 && f->eff <= 1))
        return api->error(c, P_EFF, "efficiency must be in (0, 1]");
    f->div = api->flag(c, P_LOSS) ? 1.0 / (2.0 - f->eff) : f->eff;
    int st = api->branch_setup(c, &f->br, P_FROM, P_TO, NULL, 1);
    if (st)
        return st;
    api->var_unknown(c, V_M_FLOW, f->br.m);
    f->acc = api->account(c, VTM_WORK_IN, NULL);
    return 0;
}

static int pattern(vtm_comp *c)
{
    flow_source *f = api->data(c);
    /* a gas's inlet density depends on both nodes' states; a liquid's is a
     * constant, and its forced flow depends on no pressure (reserving them
     * would hide a structurally singular network: two sources in series) */
    if (f->br.medium->kind == VTM_LIQUID) {
        api->branch_pattern(c, &f->br);
        /* a table liquid's inlet density is rho(T) of the upwind node */
        if (f->br.medium->table && f->volume)
            for (int k = 0; k < 2; k++) {
                const vtm_node_def *d = api->node_info(k ? f->br.b : f->br.a);
                if (d->external)
                    api->reserve_signal(c, f->br.eq, d->T_signal);
                else
                    api->reserve(c, f->br.eq, d->T);
            }
    } else
        vtm__law_pattern(c, &f->br);
    api->reserve_signal(c, f->br.eq, f->set);
    return 0;
}

/* The inlet: the upwind node for flow m. */
static double inlet_rho(flow_source *f, vtm_eval *ev, double m)
{
    return vtm__branch_rho(ev, &f->br, vtm__upwind(&f->br, m));
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    flow_source *f = api->data(c);
    double s = api->value(ev, f->set);
    y[f->br.m] = f->volume ? s * inlet_rho(f, ev, s) : s;
    if (!isfinite(y[f->br.m]))
        y[f->br.m] = 0;
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    flow_source *f = api->data(c);
    double m = api->branch_m(ev, &f->br), s = api->value(ev, f->set);
    double rho = inlet_rho(f, ev, m);
    api->res_add(ev, f->br.eq, m - (f->volume ? rho * s : s));
    double rise = api->node_p(ev, f->br.b) - api->node_p(ev, f->br.a), dx, de;
    double P = vtm__shaft_power(rise * m / rho, FS_EPS * api->regularization(ev), &dx, &de) / f->div;
    api->branch_residual(ev, &f->br, P);
    api->account_add(ev, f->acc, P);
}

/* q = m / rho_in as a dual. */
static void volume_flow(flow_source *f, vtm_eval *ev, vtm_dual *q, const vtm_node_state *sa,
                        const vtm_node_state *sb)
{
    double m = api->branch_m(ev, &f->br);
    const vtm_dual *rho = m >= 0 ? &sa->rho : &sb->rho;
    vtm_dual dm;
    vtm_dual_var(&dm, m, f->br.m);
    vtm_dual_chain2(q, m / rho->v, 1.0 / rho->v, &dm, -m / (rho->v * rho->v), rho);
}

/* Shaft power as a dual: shaft(x, eps) / div with x = (p_b - p_a) q. */
static void power(flow_source *f, vtm_eval *ev, vtm_dual *P, const vtm_node_state *sa,
                  const vtm_node_state *sb)
{
    vtm_dual rise, q, x;
    vtm_dual_lin2(&rise, 1.0, &sb->p, -1.0, &sa->p);
    volume_flow(f, ev, &q, sa, sb);
    vtm_dual_mul(&x, &rise, &q);
    double dx, de;
    double v = vtm__shaft_power(x.v, FS_EPS * api->regularization(ev), &dx, &de);
    vtm_dual_chain2(P, v / f->div, dx / f->div, &x, 0.0, NULL);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    flow_source *f = api->data(c);
    vtm_node_state sa, sb;
    vtm_dual s, P;
    double m = api->branch_m(ev, &f->br);
    api->node_state(ev, f->br.a, &sa);
    api->node_state(ev, f->br.b, &sb);
    api->grad(ev, f->set, &s);
    const vtm_dual *rho = m >= 0 ? &sa.rho : &sb.rho;
    api->jac_add(ev, f->br.eq, f->br.m, 1.0, 0);
    if (f->volume) {
        api->jac_add_dual(ev, f->br.eq, &s, -rho->v);
        if (rho->n)
            api->jac_add_dual(ev, f->br.eq, rho, -s.v);
    } else {
        api->jac_add_dual(ev, f->br.eq, &s, -1.0);
    }
    power(f, ev, &P, &sa, &sb);
    api->branch_jacobian(ev, &f->br, &P);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    flow_source *f = api->data(c);
    vtm_node_state sa, sb;
    api->node_state(ev, f->br.a, &sa);
    api->node_state(ev, f->br.b, &sb);
    switch (var) {
    case V_DP:
        vtm_dual_lin2(out, 1.0, &sb.p, -1.0, &sa.p);
        return;
    case V_POWER:
        power(f, ev, out, &sa, &sb);
        return;
    default: /* V_V_FLOW */
        volume_flow(f, ev, out, &sa, &sb);
    }
}

const vtm_type vtm__type_flow_source = {
    VTM_TYPE_HEAD("flow_source"),
    .doc = "ideal pump or prescribed flow: forces its volume or mass flow whatever the pressures",
    .equations = "m = m_flow, or m = rho_in V_flow (rho_in at the inlet, the upwind node); "
                 "power = dp q / efficiency into the fluid while dp q > 0, else 0, C1-smoothed "
                 "below eps = 1e-3 W (dp = p_to - p_from; a pressure drop across it is "
                 "dissipated into the fluid)",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(flow_source),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
};
