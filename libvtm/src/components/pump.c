/*
 * pump, fan -- machines that raise the pressure of the fluid they move
 * (seed 000 eq. 5-6; FORMAT.md `pump`, `fan` and version 1.1 "Machines").
 *
 *   pump  p_to - p_from = R1 |w| w + 2 R2 w q - R3 |q| q
 *   fan   p_to - p_from = R1 rho |w| w + 2 R2 w m - R3 |q| m
 *
 * w [rad/s] is the shaft speed (a reference, usually), q = m / rho_in the
 * volume flow at the inlet (the upwind node), m [kg/s] the mass flow. |q| q
 * and |q| m are regularised near zero flow like the resistance laws. The
 * fan's rho in R1 rho |w| w is the inlet's too, blended between the two
 * nodes within |m| < 1e-3 kg/s so that the rise stays continuous when the
 * flow reverses (head_density).
 *
 * Shaft power [W], all of it added to the fluid entering the downstream node
 * and counted as work_in, from the hydraulic power x = dp q (dp = p_to -
 * p_from):
 *
 *   P = x / efficiency                  x >= eps   (the machine pumps)
 *   P = x s(x / eps) / efficiency       0 < x < eps
 *   P = 0                               x <= 0, or eps = 0
 *
 * s(z) = z^2 (3 - 2 z), so P is C1 in the state and never negative. P is 0
 * for a machine at zero speed (dp = -R3 |q| q, so x <= 0, and eps = 0) and for
 * one the flow drives against its speed (reversed through it, or pushed past
 * its free delivery so that dp < 0): it does no work, recovers none, and is a
 * resistance on its own law. In the enthalpy form its pressure drop then
 * heats a liquid (h = cp T + p/rho) and leaves a gas isenthalpic; while it
 * pumps, the part of P above dp q (the internal loss, (1/efficiency - 1)
 * dp q) heats the fluid the same way. With `loss: hydraulic` the efficiency
 * is read as seed 002 eq. 5-7 reads its pump's: the heat is (1 - efficiency)
 * times the hydraulic power dp q, so P = (2 - efficiency) dp q (VTM__LOSS_PARAM).
 *
 * eps [W] is the power of the speed-driven head at the zero-flow
 * regularisation width: eps = (R1 w^2 + 2 |R2 w| q_d) q_d with q_d = 1e-5
 * m^3/s (pump), eps = (R1 rho w^2 + 2 |R2 w| m_d) m_d / rho with m_d = 1e-3
 * kg/s (fan); about a watt for a car's pump or fan, so P is dp q / efficiency
 * exactly wherever the machine does measurable work. Why smooth and not a mode
 * switched at roots of dp q: the switching point is where P vanishes on both
 * sides, and ordinary models sit on it -- a fan between two equal pressures
 * runs exactly at free delivery (dp = 0), a machine dead-ended into a closed
 * volume runs at q = 0 -- where the root's sign follows the Newton noise:
 * with roots such a model raised 3.9 million events in 1000 s.
 */
#include "comp.h"

enum { P_FROM, P_TO, P_SPEED, P_R1, P_R2, P_R3, P_EFF, P_LOSS };
enum { V_M_FLOW, V_V_FLOW, V_DP, V_POWER, V_SPEED };

#define MACHINE_PARAMS(r1unit, r1doc, r2unit, r3unit)                                        \
    {"from", VTM_PARAM_NODE, NULL, NULL, "inlet node", NULL},                                \
    {"to", VTM_PARAM_NODE, NULL, NULL, "outlet node", NULL},                                 \
    {"speed", VTM_PARAM_SIGNAL, "rad/s", NULL, "shaft speed w", NULL},                       \
    {"R1", VTM_PARAM_QUANTITY, r1unit, NULL, r1doc, NULL},                                   \
    {"R2", VTM_PARAM_QUANTITY, r2unit, "0", "speed-flow coefficient", NULL},                 \
    {"R3", VTM_PARAM_QUANTITY, r3unit, NULL, "flow coefficient (internal loss)", ">= 0"},     \
    {"efficiency", VTM_PARAM_QUANTITY, "1", "1", "hydraulic power / shaft power", "(0, 1]"},    \
    VTM__LOSS_PARAM,                                                                         \
    {0}

static const vtm_param_desc pump_params[] = {
    MACHINE_PARAMS("Pa*s^2", "speed coefficient: dp = R1 |w| w + 2 R2 w q - R3 |q| q",
                   "Pa*s^2/m^3", "Pa*s^2/m^6"),
};
static const vtm_param_desc fan_params[] = {
    MACHINE_PARAMS("m^2", "speed coefficient: dp = R1 rho |w| w + 2 R2 w m - R3 |q| m",
                   "Pa*s^2/kg", "Pa*s^2/(kg*m^3)"),
};

static const vtm_var_desc vars[] = {
    {"m_flow", "kg/s", "mass flow, positive from `from` to `to`"},
    {"V_flow", "m^3/s", "volume flow at the inlet density"},
    {"dp", "Pa", "pressure rise p_to - p_from"},
    {"power", "W", "shaft power: dp q / efficiency while pumping (dp q > 0), else 0"},
    {"speed", "rad/s", "shaft speed"},
    {0},
};

typedef struct machine {
    vtm_branch br;
    int fan;
    double R1, R2, R3, eff;
    double div; /* [1] P = shaft(dp q) / div: eff (loss: shaft), 1/(2 - eff) (hydraulic) */
    const vtm_signal *speed;
    vtm_index acc;
} machine;

static int setup(vtm_comp *c, int fan)
{
    machine *p = api->data(c);
    p->fan = fan;
    p->R1 = api->quantity(c, P_R1);
    p->R2 = api->quantity(c, P_R2);
    p->R3 = api->quantity(c, P_R3);
    p->eff = api->quantity(c, P_EFF);
    p->speed = api->signal(c, P_SPEED);
    if (!(p->eff > 0 && p->eff <= 1))
        return api->error(c, P_EFF, "efficiency must be in (0, 1]");
    p->div = api->flag(c, P_LOSS) ? 1.0 / (2.0 - p->eff) : p->eff;
    if (p->R3 < 0)
        return api->error(c, P_R3, "R3 must not be negative");
    int st = api->branch_setup(c, &p->br, P_FROM, P_TO, NULL, 1);
    if (st)
        return st;
    if (fan && p->br.medium->kind != VTM_IDEAL_GAS)
        return api->error(c, P_FROM, "a fan moves a gas; use a pump for %s", p->br.medium->name);
    if (!fan && p->br.medium->kind != VTM_LIQUID)
        return api->error(c, P_FROM, "a pump moves a liquid; use a fan for %s", p->br.medium->name);
    api->var_unknown(c, V_M_FLOW, p->br.m);
    p->acc = api->account(c, VTM_WORK_IN, NULL);
    return 0;
}

static int pump_setup(vtm_comp *c) { return setup(c, 0); }
static int fan_setup(vtm_comp *c) { return setup(c, 1); }

static int pattern(vtm_comp *c)
{
    machine *p = api->data(c);
    vtm__law_pattern(c, &p->br);
    api->reserve_signal(c, p->br.eq, p->speed);
    /* the shaft power reaches either node's energy, depending on the direction */
    const vtm_node *nd[2] = {p->br.a, p->br.b};
    for (int i = 0; i < 2; i++) {
        vtm_index eq = api->node_info(nd[i])->energy_eq;
        api->reserve_signal(c, eq, p->speed);
    }
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    machine *p = api->data(c);
    y[p->br.m] = 0;
    return 0;
}

/* The density in a fan's speed term R1 rho |w| w [kg/m^3]: the inlet's, but
 * blended across the zero-flow width m_d (a cubic step in m), because the
 * term does not vanish at m = 0 and the inlet swaps there: with the upwind
 * density alone the rise jumped by R1 |w| w (rho_a - rho_b) as the flow
 * changed sign (0.24 Pa at 50 rad/s between air at 30 and 35 degC), a
 * discontinuity the corrector stalled on near vehicle stops. Exactly the
 * inlet's for |m| >= m_d. *ds: d(rho_head)/dm; *wa = d/d rho_a, 1 - *wa = d/d rho_b. */
static double head_density(double m, double md, double ra, double rb, double *dm, double *wa)
{
    double ds, s = vtm__smooth_step((m + md) / (2 * md), &ds);
    *wa = s;
    *dm = (ra - rb) * ds / (2 * md);
    return rb + (ra - rb) * s;
}

/* Rise of the machine law (not of the nodes) with partials in w, m, rho (the
 * inlet's) and, for a fan, in rh (the speed term's density, head_density). */
static double law_rise(const machine *p, double w, double m, double rho, double rh, double reg,
                       double *dw, double *dm, double *drho, double *drh)
{
    double d;
    if (p->fan) {
        double r = vtm__reg(m, 2.0, VTM_M_SMALL * reg, &d); /* |m| m */
        *dw = 2 * p->R1 * rh * fabs(w) + 2 * p->R2 * m;
        *dm = 2 * p->R2 * w - p->R3 * d / rho;
        *drho = p->R3 * r / (rho * rho);
        *drh = p->R1 * fabs(w) * w;
        return p->R1 * rh * fabs(w) * w + 2 * p->R2 * w * m - p->R3 * r / rho;
    }
    double q = m / rho, r = vtm__reg(q, 2.0, VTM_Q_SMALL * reg, &d);
    *dw = 2 * p->R1 * fabs(w) + 2 * p->R2 * q;
    *dm = (2 * p->R2 * w - p->R3 * d) / rho;
    *drho = -(2 * p->R2 * w - p->R3 * d) * q / rho;
    *drh = 0;
    return p->R1 * fabs(w) * w + 2 * p->R2 * w * q - p->R3 * r;
}

/* eps [W] with its partials in w and rho (see the top of the file). */
static double power_scale(const machine *p, double w, double rho, double reg, double *dw,
                          double *drho)
{
    double sw = w > 0 ? 1 : w < 0 ? -1 : 0;
    if (p->fan) {
        double md = VTM_M_SMALL * reg, r2 = 2 * fabs(p->R2) * md * md / rho;
        *dw = 2 * p->R1 * w * md + r2 * sw;
        *drho = -r2 * fabs(w) / rho;
        return p->R1 * w * w * md + r2 * fabs(w);
    }
    double qd = VTM_Q_SMALL * reg, r2 = 2 * fabs(p->R2) * qd * qd;
    *dw = 2 * p->R1 * w * qd + r2 * sw;
    *drho = 0;
    return p->R1 * w * w * qd + r2 * fabs(w);
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    machine *p = api->data(c);
    double m = api->branch_m(ev, &p->br), dw, dm, dr, drh, dx, de, dsm, wa;
    double w = api->value(ev, p->speed), reg = api->regularization(ev);
    double rho = vtm__branch_rho(ev, &p->br, vtm__upwind(&p->br, m)), rh = rho;
    if (p->fan)
        rh = head_density(m, VTM_M_SMALL * reg, vtm__branch_rho(ev, &p->br, p->br.a),
                          vtm__branch_rho(ev, &p->br, p->br.b), &dsm, &wa);
    double rise = api->node_p(ev, p->br.b) - api->node_p(ev, p->br.a);
    api->res_add(ev, p->br.eq, rise - law_rise(p, w, m, rho, rh, reg, &dw, &dm, &dr, &drh));
    double eps = power_scale(p, w, rho, reg, &dw, &dr);
    double P = vtm__shaft_power(rise * m / rho, eps, &dx, &de) / p->div;
    api->branch_residual(ev, &p->br, P);
    api->account_add(ev, p->acc, P);
}

/* Shaft power as a dual: x = (p_b - p_a) m / rho_up, P = shaft(x, eps) / div. */
static void power(machine *p, vtm_eval *ev, vtm_dual *P, vtm_node_state *sa, vtm_node_state *sb)
{
    double m = api->branch_m(ev, &p->br), dw, dr, dx, de;
    vtm_node_state *su = m >= 0 ? sa : sb;
    vtm_dual rise, dm, q, x, w, eps;
    vtm_dual_lin2(&rise, 1.0, &sb->p, -1.0, &sa->p);
    vtm_dual_var(&dm, m, p->br.m);
    double rho = su->rho.v;
    vtm_dual_chain2(&q, m / rho, 1.0 / rho, &dm, -m / (rho * rho), &su->rho);
    vtm_dual_mul(&x, &rise, &q);
    api->grad(ev, p->speed, &w);
    double e = power_scale(p, w.v, rho, api->regularization(ev), &dw, &dr);
    vtm_dual_chain2(&eps, e, dw, &w, dr, &su->rho);
    double v = vtm__shaft_power(x.v, e, &dx, &de);
    vtm_dual_chain2(P, v / p->div, dx / p->div, &x, de / p->div, &eps);
}

/* An internal fluid node of a constant liquid whose state the host gives as
 * node_state's constant case: T and p their unknowns alone, rho constant. */
static int plain_liquid(const vtm_node_def *d)
{
    return !d->external && d->kind == VTM_NODE_FLUID && d->medium &&
           d->medium->kind == VTM_LIQUID && !d->medium->table && d->T >= 0 && d->p >= 0 &&
           d->T != d->p;
}

/* jacobian's pump (not a fan) between two such nodes with a speed of no
 * unknowns (w: a number, an input, a table of them): the same entries by the
 * same operations in the same order as the general code below, without the
 * node states and the duals it then builds: rho's gradient is empty, each
 * pressure's is its unknown alone, so the shaft power's gradient is on p_b,
 * p_a and m (rise = p_b - p_a, q = m / rho, x = rise q, P = shaft(x, eps) /
 * div, each summed from 0 as the dual operations sum), and the transport is
 * branch_jacobian's with that P. 0: not that case, nothing added. */
static int jacobian_plain(machine *p, vtm_eval *ev, const vtm_dual *w)
{
    const vtm_branch *br = &p->br;
    const vtm_node_def *da = api->node_info(br->a), *db = api->node_info(br->b);
    if (p->fan || w->n != 0 || !plain_liquid(da) || !plain_liquid(db) || da->p == db->p ||
        br->m == da->p || br->m == db->p || br->m < 0)
        return 0;
    const double *y = api->y(ev);
    double m = api->branch_m(ev, br), reg = api->regularization(ev), dw, dm, dr, drh;
    double rho = (m >= 0 ? da : db)->medium->rho; /* the upwind node's */
    law_rise(p, w->v, m, rho, rho, reg, &dw, &dm, &dr, &drh);
    api->jac_add(ev, br->eq, db->p, 1.0 * 1.0, 0);
    api->jac_add(ev, br->eq, da->p, -1.0 * 1.0, 0);
    api->jac_add(ev, br->eq, br->m, -(dm + drh * 0), 0);
    /* power(): rise, q, x, eps (no entries), P */
    double rise = 1.0 * y[db->p] + -1.0 * y[da->p], rb = 0.0 + 1.0 * 1.0, ra = 0.0 + -1.0 * 1.0;
    double q = m / rho, qm = 0.0 + 1.0 / rho * 1.0;
    double x = rise * q, xb = 0.0 + q * rb, xa = 0.0 + q * ra, xm = 0.0 + rise * qm;
    double dw2, dr2, dx, de;
    double e = power_scale(p, w->v, rho, api->regularization(ev), &dw2, &dr2);
    double v = vtm__shaft_power(x, e, &dx, &de), k = dx / p->div;
    vtm_dual P;
    P.v = v / p->div;
    P.n = 3;
    P.idx[0] = db->p, P.d[0] = 0.0 + k * xb;
    P.idx[1] = da->p, P.d[1] = 0.0 + k * xa;
    P.idx[2] = br->m, P.d[2] = 0.0 + k * xm;
    api->branch_jacobian(ev, br, &P);
    return 1;
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    machine *p = api->data(c);
    vtm_node_state sa, sb;
    vtm_dual w, P;
    api->grad(ev, p->speed, &w); /* first: node_state has no effect but its result */
    if (jacobian_plain(p, ev, &w))
        return;
    double m = api->branch_m(ev, &p->br), reg = api->regularization(ev), dw, dm, dr, drh;
    double dsm = 0, wa = 0;
    api->node_state(ev, p->br.a, &sa);
    api->node_state(ev, p->br.b, &sb);
    vtm_node_state *su = m >= 0 ? &sa : &sb;
    double rh = su->rho.v;
    if (p->fan)
        rh = head_density(m, VTM_M_SMALL * reg, sa.rho.v, sb.rho.v, &dsm, &wa);
    law_rise(p, w.v, m, su->rho.v, rh, reg, &dw, &dm, &dr, &drh);
    api->jac_add_dual(ev, p->br.eq, &sb.p, 1.0);
    api->jac_add_dual(ev, p->br.eq, &sa.p, -1.0);
    api->jac_add(ev, p->br.eq, p->br.m, -(dm + drh * dsm), 0);
    api->jac_add_dual(ev, p->br.eq, &w, -dw);
    if (dr != 0)
        api->jac_add_dual(ev, p->br.eq, &su->rho, -dr);
    if (drh != 0) {
        api->jac_add_dual(ev, p->br.eq, &sa.rho, -drh * wa);
        api->jac_add_dual(ev, p->br.eq, &sb.rho, -drh * (1 - wa));
    }
    power(p, ev, &P, &sa, &sb);
    api->branch_jacobian(ev, &p->br, &P);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    machine *p = api->data(c);
    vtm_node_state sa, sb;
    api->node_state(ev, p->br.a, &sa);
    api->node_state(ev, p->br.b, &sb);
    double m = api->branch_m(ev, &p->br);
    switch (var) {
    case V_DP:
        vtm_dual_lin2(out, 1.0, &sb.p, -1.0, &sa.p);
        return;
    case V_POWER:
        power(p, ev, out, &sa, &sb);
        return;
    case V_SPEED:
        api->grad(ev, p->speed, out);
        return;
    default: { /* V_FLOW */
        const vtm_dual *rho = m >= 0 ? &sa.rho : &sb.rho;
        vtm_dual dm;
        vtm_dual_var(&dm, m, p->br.m);
        vtm_dual_chain2(out, m / rho->v, 1.0 / rho->v, &dm, -m / (rho->v * rho->v), rho);
    }
    }
}

/* The law is linear in R1, R2, R3: F = rise - law_rise, so dF/dR = -d(law_rise)/dR;
 * the shaft power P = shaft(x, eps) / efficiency depends on R1 and R2 through
 * eps and on the efficiency: into the downstream node's energy (-P) and the
 * derived power. */
static int sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    machine *p = api->data(c);
    int k = rq->param;
    if (k != P_R1 && k != P_R2 && k != P_R3 && k != P_EFF)
        return -1;
    if (rq->what == VTM_SENS_QUERY || rq->what == VTM_SENS_INIT)
        return 0;
    double m = api->branch_m(ev, &p->br), reg = api->regularization(ev), dw, dr, dx, de, d;
    double w = api->value(ev, p->speed);
    const vtm_node *up = vtm__upwind(&p->br, m), *down = m >= 0 ? p->br.b : p->br.a;
    double rho = vtm__branch_rho(ev, &p->br, up), rh = rho, dsm, wa;
    if (p->fan)
        rh = head_density(m, VTM_M_SMALL * reg, vtm__branch_rho(ev, &p->br, p->br.a),
                          vtm__branch_rho(ev, &p->br, p->br.b), &dsm, &wa);
    double rise = api->node_p(ev, p->br.b) - api->node_p(ev, p->br.a);
    double eps = power_scale(p, w, rho, reg, &dw, &dr);
    double P = vtm__shaft_power(rise * m / rho, eps, &dx, &de) / p->div;
    /* d(law_rise)/dR and d(eps)/dR */
    double dlaw = 0, deps = 0, sr2 = p->R2 > 0 ? 1 : p->R2 < 0 ? -1 : 0;
    double small = p->fan ? VTM_M_SMALL * reg : VTM_Q_SMALL * reg;
    if (k == P_R1) {
        dlaw = (p->fan ? rh : 1.0) * fabs(w) * w;
        deps = w * w * small;
    } else if (k == P_R2) {
        dlaw = 2 * w * (p->fan ? m : m / rho);
        deps = 2 * sr2 * small * small * fabs(w) / (p->fan ? rho : 1.0);
    } else if (k == P_R3) {
        dlaw = p->fan ? -vtm__reg(m, 2.0, small, &d) / rho : -vtm__reg(m / rho, 2.0, small, &d);
    }
    /* P = shaft / eff, or shaft (2 - eff) with loss: hydraulic */
    double dP = k == P_EFF ? (api->flag(c, P_LOSS) ? -P / (2.0 - p->eff) : -P / p->eff)
                           : de * deps / p->div;
    if (rq->what == VTM_SENS_DERIVED) {
        if (rq->var == V_POWER)
            vtm_dual_add(rq->out, rq->col, dP);
        return 0;
    }
    api->jac_add(ev, p->br.eq, rq->col, -dlaw, 0);
    if (dP != 0 && !api->node_info(down)->external)
        api->jac_add(ev, api->node_info(down)->energy_eq, rq->col, -dP, 0);
    return 0;
}

const vtm_type vtm__type_pump = {
    VTM_TYPE_HEAD("pump"),
    .doc = "liquid pump driven at a shaft speed",
    .equations = "p_to - p_from = R1 |w| w + 2 R2 w q - R3 |q| q; power = dp q / efficiency "
                 "into the fluid while dp q > 0, else 0 (a resistance: at zero speed, or driven "
                 "by the flow against its speed), C1-smoothed below eps = (R1 w^2 + 2 |R2 w| "
                 "q_d) q_d, q_d = 1e-5 m^3/s",
    .params = pump_params,
    .vars = vars,
    .instance_size = sizeof(machine),
    .setup = pump_setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .param_sens = sens,
};

const vtm_type vtm__type_fan = {
    VTM_TYPE_HEAD("fan"),
    .doc = "fan moving a gas, driven at a shaft speed",
    .equations = "p_to - p_from = R1 rho |w| w + 2 R2 w m - R3 |q| m (rho, q at the inlet); "
                 "power = dp q / efficiency into the gas while dp q > 0, else 0 (isenthalpic: "
                 "at zero speed, or driven by the flow against its speed), C1-smoothed below "
                 "eps = (R1 rho w^2 + 2 |R2 w| m_d) m_d / rho, m_d = 1e-3 kg/s",
    .params = fan_params,
    .vars = vars,
    .instance_size = sizeof(machine),
    .setup = fan_setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .param_sens = sens,
};
