/*
 * motor -- a traction motor with its inverter (seed 003 section 3.2, Figures
 * 8-9): torque within the peak/continuous envelope, losses from an
 * efficiency map over speed and torque, a winding temperature state with a
 * conductance to a coolant node, and the available power moving from peak to
 * continuous as the winding nears its limit.
 *
 *   P_avail  = P_peak - (P_peak - P_cont) s((T_w - T_derate)/(T_max - T_derate))
 *   T_lim    = min(max_torque, P_avail / |w|)                     [N*m]
 *   torque   = command T_lim          (command >= 0, motoring)
 *            = command regen_share T_lim   (command < 0, braking)
 *        or  = min(max(torque asked, -regen_share T_lim), T_lim)   (`torque`)
 *   P_shaft  = torque w
 *   P_elec   = P_shaft / eta   when P_shaft >= 0 (motoring)
 *            = P_shaft eta     when P_shaft < 0  (generating)
 *   eta      = efficiency(|w|, |torque|)   (motor and inverter)
 *   C dT_w/dt = (P_elec - P_shaft) - G (T_w - T_coolant)
 *
 * s is the C1 step z^2 (3 - 2 z) (Figure 8: "the available power switches
 * gradually from peak to continuous"). A model gives one of `command`, the
 * fraction of the available torque a driver asks for in [-1, 1], or
 * `torque`, a torque request (as the engine type takes). `regen_share`
 * scales the braking torque (seed 003 section 3.2: "the motors assist the
 * mechanical brakes by providing a torque of up to 10% that available in
 * normal driving conditions", regen_share 0.1). A negative command asks for
 * negative torque in either direction of rotation, so backwards it drives at
 * regen_share: scaling by the sign of the power instead would jump the
 * torque at w = 0 under a held brake. The min, the sign of the command and
 * the limits of a torque request are exact modes switched at roots
 * (max_torque |w| = P_avail, command = 0, torque = T_lim, torque =
 * -regen_share T_lim), so no step straddles a corner. The sign of the speed (|w|, and whether the
 * shaft power is positive) is taken from its value: both sides give 0 at
 * w = 0, and a vehicle held at rest leaves w at round-off around 0, where a
 * root would fire at every step.
 *
 * Energy: the electrical power in is `work_in` (the battery books it as
 * `work_out`), the shaft power out `work_out` (a vehicle takes it as
 * `work_in`); both are negative while generating. The loss heats the winding
 * (stored C T_w), and G (T_w - T_coolant) goes into the coolant node. The
 * winding is a thermal node, so a stator mass can sit between it and the
 * coolant (a thermal_mass and conductors) instead of `coolant`.
 */
#include "ev.h"

enum { P_SPEED, P_COMMAND, P_TORQUE, P_EFF, P_TMAX, P_PEAK, P_CONT, P_REGEN, P_C, P_COOLANT, P_G,
       P_T0, P_TDERATE, P_TLIMIT };
enum { V_TORQUE, V_SPEED, V_POWER, V_P_ELEC, V_EFF, V_Q, V_Q_COOLANT, V_T, V_TORQUE_MAX,
       V_P_AVAIL };

static const vtm_param_desc params[] = {
    {"speed", VTM_PARAM_SIGNAL, "rad/s", NULL, "shaft speed", NULL},
    {"command", VTM_PARAM_SIGNAL, "1", "",
     "fraction of the available torque asked for: 0..1 motoring, -1..0 braking (or torque)", "[-1, 1]"},
    {"torque", VTM_PARAM_SIGNAL, "N*m", "",
     "torque asked for, held within -regen_share T_lim .. T_lim (or command)", NULL},
    {"efficiency", VTM_PARAM_TABLE, NULL, NULL,
     "motor and inverter efficiency [1] over |speed| [rad/s] (x) and |torque| [N*m] (y)", NULL},
    {"max_torque", VTM_PARAM_QUANTITY, "N*m", NULL, "peak torque at low speed", "> 0"},
    {"peak_power", VTM_PARAM_QUANTITY, "W", NULL, "peak shaft power", "> 0"},
    {"continuous_power", VTM_PARAM_QUANTITY, "W", NULL,
     "continuous shaft power (what is left at the winding limit)", "> 0"},
    {"regen_share", VTM_PARAM_QUANTITY, "1", "1",
     "braking torque at command -1 as a fraction of the available torque", "[0, 1]"},
    {"C", VTM_PARAM_QUANTITY, "J/K", NULL, "heat capacity of the winding (and what moves with it)", "> 0"},
    {"coolant", VTM_PARAM_NODE, NULL, "", "the coolant node (a volume or thermal node)", NULL},
    {"G", VTM_PARAM_SIGNAL, "W/K", "", "conductance from the winding to the coolant", ">= 0"},
    {"T0", VTM_PARAM_QUANTITY, "K", NULL, "initial winding temperature", "> 0"},
    {"T_derate", VTM_PARAM_QUANTITY, "K", "",
     "winding temperature where the available power starts to fall from peak", "> 0"},
    {"T_max", VTM_PARAM_QUANTITY, "K", "",
     "winding temperature limit: only the continuous power is left", "> T_derate"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"torque", "N*m", "shaft torque (negative braking)"},
    {"speed", "rad/s", "shaft speed"},
    {"power", "W", "shaft power torque x speed"},
    {"P_elec", "W", "electrical power in (negative generating)"},
    {"efficiency", "1", "motor and inverter efficiency at this point"},
    {"Q", "W", "loss heat P_elec - power"},
    {"Q_coolant", "W", "heat to the coolant G (T - T_coolant)"},
    {"T", "K", "winding temperature"},
    {"torque_max", "N*m", "available torque min(max_torque, P_avail/|w|)"},
    {"P_avail", "W", "available power between peak and continuous"},
    {0},
};

enum { M_TORQUE = 0, M_POWER = 1 };

typedef struct motor {
    const vtm_signal *w, *cmd, *G;
    const vtm_table *eff;
    vtm_node *coolant, *self;
    double tmax;       /* [N*m] peak torque */
    double peak, cont; /* [W] peak and continuous power */
    double regen;      /* [1] braking torque share */
    double C;          /* [J/K] winding heat capacity */
    double T0, Td, Tl; /* [K] initial, derating start, winding limit */
    int derates;
    vtm_index T, eq, acc_in, acc_out;
    int use_torque;   /* 1: `torque` given, 0: `command` */
    int lim, cmd_neg; /* modes: power-limited, command below 0 */
    int clamp;        /* torque mode: 0 as asked, 1 at T_lim, -1 at -regen_share T_lim */
} motor;

typedef struct mstate {
    vtm_dual w, cmd, T, pav, tlim, torque, power, eta, pel, loss, Qc;
} mstate;

static int setup(vtm_comp *c)
{
    motor *m = api->data(c);
    m->w = api->signal(c, P_SPEED);
    if (api->given(c, P_COMMAND) == api->given(c, P_TORQUE))
        return api->error(c, api->given(c, P_TORQUE) ? P_TORQUE : -1,
                          "give one of command (a fraction of the available torque) or torque");
    m->use_torque = api->given(c, P_TORQUE);
    m->cmd = api->signal(c, m->use_torque ? P_TORQUE : P_COMMAND);
    m->eff = api->table(c, P_EFF);
    if (!m->eff)
        return -1;
    if (api->table_dims(m->eff) != 2)
        return api->error(c, P_EFF, "the efficiency map must be a 2-D table over speed and torque");
    if (strcmp(api->table_axis_unit(m->eff, 0), "rad/s") ||
        strcmp(api->table_axis_unit(m->eff, 1), "J") ||
        strcmp(api->table_unit(m->eff), "1"))
        return api->error(c, P_EFF,
                          "the efficiency map must be over speed (x, rad/s) and torque (y, N*m) "
                          "and give a fraction (1); it has x %s, y %s, values %s",
                          api->table_axis_unit(m->eff, 0), api->table_axis_unit(m->eff, 1),
                          api->table_unit(m->eff));
    m->tmax = api->quantity(c, P_TMAX);
    m->peak = api->quantity(c, P_PEAK);
    m->cont = api->quantity(c, P_CONT);
    m->regen = api->quantity(c, P_REGEN);
    m->C = api->quantity(c, P_C);
    m->T0 = api->quantity(c, P_T0);
    if (m->cont > m->peak)
        return api->error(c, P_CONT, "continuous_power must not exceed peak_power");
    if (api->given(c, P_TDERATE) != api->given(c, P_TLIMIT))
        return api->error(c, api->given(c, P_TDERATE) ? P_TDERATE : P_TLIMIT,
                          "T_derate and T_max go together");
    m->derates = api->given(c, P_TDERATE);
    if (m->derates) {
        m->Td = api->quantity(c, P_TDERATE);
        m->Tl = api->quantity(c, P_TLIMIT);
    }
    if (api->given(c, P_COOLANT) != api->given(c, P_G))
        return api->error(c, api->given(c, P_COOLANT) ? P_COOLANT : P_G,
                          "coolant and G go together: the conductance to the coolant needs both");
    if (api->given(c, P_COOLANT)) {
        if (!(m->coolant = api->node(c, P_COOLANT)))
            return -1;
        m->G = api->signal(c, P_G);
    }
    m->T = api->unknown(c, "T", 1);
    m->eq = api->equation(c, "energy");
    api->var_unknown(c, V_T, m->T);
    m->acc_in = api->account(c, VTM_WORK_IN, NULL);
    m->acc_out = api->account(c, VTM_WORK_OUT, NULL);
    vtm_node_def nd = {.kind = VTM_NODE_THERMAL, .T = m->T, .p = -1, .energy_eq = m->eq,
                       .mass_eq = -1};
    if (!(m->self = api->node_define(c, &nd)))
        return -1;
    api->roots(c, 3);
    return 0;
}

static int pattern(vtm_comp *c)
{
    motor *m = api->data(c);
    api->reserve(c, m->eq, m->T);
    api->reserve_signal(c, m->eq, m->w);
    api->reserve_signal(c, m->eq, m->cmd);
    if (m->coolant) {
        vtm_index ce = api->node_info(m->coolant)->energy_eq;
        api->reserve_node(c, m->eq, m->coolant);
        api->reserve_signal(c, m->eq, m->G);
        if (ce >= 0) {
            api->reserve(c, ce, m->T);
            api->reserve_node(c, ce, m->coolant);
            api->reserve_signal(c, ce, m->G);
        }
    }
    return 0;
}

/* Root functions: g0 = max_torque |w| - P_avail (> 0: power-limited);
 * command mode: g1 = command, g2 = 1 (none); torque mode: g1 = T_req - T_lim
 * (> 0: held at T_lim), g2 = T_req + regen_share T_lim (< 0: held at the
 * braking limit). */
static void root_values(motor *m, vtm_eval *ev, double *g)
{
    double w = fabs(api->value(ev, m->w)), Tw = api->y(ev)[m->T], ds;
    double pav = m->peak;
    if (m->derates)
        pav -= (m->peak - m->cont) * ev_smooth_step((Tw - m->Td) / (m->Tl - m->Td), &ds);
    g[0] = m->tmax * w - pav;
    double u = api->value(ev, m->cmd);
    if (!m->use_torque) {
        g[1] = u;
        g[2] = 1;
        return;
    }
    double tlim = m->tmax * w > pav ? pav / w : m->tmax;
    g[1] = u - tlim;
    g[2] = u + m->regen * tlim;
}

/* The side of root k: 1 above, 0 below, -1 on it (a tie: keep the mode). */
static int side_of(const int *dir, const double *g, int k)
{
    return dir && dir[k] ? dir[k] > 0 : g[k] > 0 ? 1 : g[k] < 0 ? 0 : -1;
}

static void classify(motor *m, vtm_eval *ev, const int *dir)
{
    double g[3];
    root_values(m, ev, g);
    int s0 = side_of(dir, g, 0), s1 = side_of(dir, g, 1), s2 = side_of(dir, g, 2);
    if (s0 >= 0)
        m->lim = s0;
    if (!m->use_torque) {
        if (s1 >= 0)
            m->cmd_neg = !s1;
        return;
    }
    int up = s1 >= 0 ? s1 : m->clamp == 1, low = s2 >= 0 ? !s2 : m->clamp == -1;
    m->clamp = up ? 1 : low ? -1 : 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    motor *m = api->data(c);
    y[m->T] = m->T0;
    m->lim = M_TORQUE;
    m->cmd_neg = 0;
    m->clamp = 0;
    classify(m, ev, NULL);
    return 0;
}

static void state(motor *m, vtm_eval *ev, int grad, mstate *s)
{
    const double *y = api->y(ev);
    if (grad) {
        api->grad(ev, m->w, &s->w);
        api->grad(ev, m->cmd, &s->cmd);
    } else {
        vtm_dual_const(&s->w, api->value(ev, m->w));
        vtm_dual_const(&s->cmd, api->value(ev, m->cmd));
    }
    vtm_dual_var(&s->T, y[m->T], grad ? m->T : -1);
    if (!(s->T.v > 0))
        api->invalid(ev, "winding temperature %g K is not above absolute zero", s->T.v);
    /* available power */
    vtm_dual_const(&s->pav, m->peak);
    if (m->derates) {
        double ds, span = m->Tl - m->Td;
        double st = ev_smooth_step((s->T.v - m->Td) / span, &ds);
        vtm_dual_chain2(&s->pav, m->peak - (m->peak - m->cont) * st,
                        -(m->peak - m->cont) * ds / span, &s->T, 0, NULL);
    }
    /* torque limit, in the stored mode; |w| */
    int w_neg = s->w.v < 0;
    double sw = w_neg ? -1 : 1;
    vtm_dual aw;
    ev_dual_scale(&aw, sw, &s->w);
    if (m->lim == M_POWER && aw.v > 0)
        vtm_dual_chain2(&s->tlim, s->pav.v / aw.v, 1 / aw.v, &s->pav, -s->pav.v / (aw.v * aw.v),
                        &aw);
    else
        vtm_dual_const(&s->tlim, m->tmax);
    if (!m->use_torque) {
        vtm_dual_mul(&s->torque, &s->cmd, &s->tlim);
        ev_dual_scale(&s->torque, m->cmd_neg ? m->regen : 1, &s->torque);
    } else if (m->clamp == 1)
        s->torque = s->tlim;
    else if (m->clamp == -1)
        ev_dual_scale(&s->torque, -m->regen, &s->tlim);
    else
        s->torque = s->cmd;
    vtm_dual_mul(&s->power, &s->torque, &s->w);
    /* efficiency at (|w|, |torque|); generating when torque and speed differ in sign
     * (both sides give 0 at torque 0 or w 0) */
    int t_neg = s->torque.v < 0, gen = t_neg != w_neg;
    vtm_dual at;
    ev_dual_scale(&at, t_neg ? -1 : 1, &s->torque);
    double ex, ey, e = api->table_eval(m->eff, aw.v, at.v, &ex, &ey);
    api->table_check(ev, m->eff, aw.v, at.v);
    vtm_dual_chain2(&s->eta, e, ex, &aw, ey, &at);
    if (!(e > 0 && e <= 1)) {
        api->invalid(ev, "efficiency %g at %g rad/s, %g N*m is outside (0, 1]", e, aw.v, at.v);
        vtm_dual_const(&s->eta, 1);
    }
    double P = s->power.v, eta = s->eta.v;
    if (gen)
        vtm_dual_chain2(&s->pel, P * eta, eta, &s->power, P, &s->eta);
    else
        vtm_dual_chain2(&s->pel, P / eta, 1 / eta, &s->power, -P / (eta * eta), &s->eta);
    vtm_dual_lin2(&s->loss, 1.0, &s->pel, -1.0, &s->power);
    ev_conductance_heat(ev, m->G, m->coolant, &s->T, grad, &s->Qc);
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    motor *m = api->data(c);
    mstate s;
    state(m, ev, 0, &s);
    api->res_add(ev, m->eq, m->C * api->yp(ev)[m->T] - s.loss.v + s.Qc.v);
    if (m->coolant)
        api->node_heat(ev, m->coolant, s.Qc.v);
    api->account_add(ev, m->acc_in, s.pel.v);
    api->account_add(ev, m->acc_out, s.power.v);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    motor *m = api->data(c);
    mstate s;
    state(m, ev, 1, &s);
    api->jac_add(ev, m->eq, m->T, 0, m->C);
    api->jac_add_dual(ev, m->eq, &s.loss, -1.0);
    api->jac_add_dual(ev, m->eq, &s.Qc, 1.0);
    if (m->coolant)
        api->node_heat_jac(ev, m->coolant, &s.Qc);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    motor *m = api->data(c);
    mstate s;
    state(m, ev, 1, &s);
    switch (var) {
    case V_TORQUE: *out = s.torque; break;
    case V_SPEED: *out = s.w; break;
    case V_POWER: *out = s.power; break;
    case V_P_ELEC: *out = s.pel; break;
    case V_EFF: *out = s.eta; break;
    case V_Q: *out = s.loss; break;
    case V_Q_COOLANT: *out = s.Qc; break;
    case V_TORQUE_MAX: *out = s.tlim; break;
    case V_P_AVAIL: *out = s.pav; break;
    default: vtm_dual_const(out, 0);
    }
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    motor *m = api->data(c);
    root_values(m, ev, g);
    /* IDAS ignores a function that is zero where it restarts: a tie is put
     * on the side of the current mode */
    int side[3] = {m->lim ? 1 : -1, m->use_torque ? (m->clamp == 1 ? 1 : -1) : (m->cmd_neg ? -1 : 1),
                   m->clamp == -1 ? -1 : 1};
    for (int k = 0; k < 3; k++)
        if (g[k] == 0)
            g[k] = side[k] * 1e-30;
}

static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    motor *m = api->data(c);
    int before[3] = {m->lim, m->cmd_neg, m->clamp};
    classify(m, ev, dir);
    return before[0] != m->lim || before[1] != m->cmd_neg || before[2] != m->clamp;
}

static double stored(vtm_comp *c, vtm_eval *ev)
{
    motor *m = api->data(c);
    return m->C * api->y(ev)[m->T];
}

const vtm_type ev_type_motor = {
    EV_TYPE_HEAD("motor"),
    .doc = "traction motor and inverter: efficiency map, peak/continuous power, winding "
           "temperature, derating near the winding limit, regenerative braking share (plugin ev)",
    .equations = "torque = command T_lim (x regen_share braking), T_lim = min(max_torque, "
                 "P_avail/|w|), P_avail from peak to continuous over T_derate..T_max; "
                 "P_elec = P/eta motoring, P eta generating; C dT/dt = P_elec - P - G (T - T_coolant)",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(motor),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .roots = roots,
    .event = event,
    .stored = stored,
};
