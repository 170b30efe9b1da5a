/*
 * gearbox, final_drive -- gear pairs with losses that heat their oil
 * (plugin `vehicle`; seed 002 eq. 3-4, appendix B, D7 and Table 13).
 *
 *   w_in  = r w_out                                   [rad/s] (an algebraic unknown)
 *   P_in  = T_in w_in                                 [W] from the input shaft
 *   T_out = r T_in k - T_w,   k = eta driving (power flows in -> out),
 *                                 1/eta braking (power flows out -> in)
 *   Q     = P_in - T_out w_out = (1 - k) P_in + P_w  >= 0
 *
 * `torque` is the input (engine side) torque T_in, `speed` the output (wheel
 * side) speed w_out; r the ratio of the current gear (input over output
 * speed; negative for a reverse gear), eta its efficiency. Driving and braking
 * as seed 002 D7 eq. 3: while the input torque drives the load the losses
 * reduce the torque passed on, while the load drives the input (engine
 * braking, regeneration) they add to it, so Q >= 0 both ways. Seed 002 eq. 3
 * writes the gear heat as (1 - eta) TQ AV with the output torque and speed;
 * that is eta times the loss that closes P_in = P_out + Q, which is what is
 * used here (the two differ by (1 - eta)^2 P_in, 0.1 % of P_in at eta 0.97).
 *
 * Windage (seed 002 eq. 4, appendix B2/B3): `windage`, a table of loss torque
 * [N*m] against the speed of the output shaft (appendix B2's "transmission
 * speed", the output rpm of WD3) or of the input shaft (`windage_shaft`),
 * which must be 0 at zero speed. Its power P_w = T_w(|w_s|) |w_s| is taken
 * from the output torque, T_w = P_w / w_out (at the output shaft: T_w(|w|)
 * sign(w), continuous through w = 0 with a continuous slope).
 *
 * All of Q goes into `oil` (a volume or thermal mass), or leaves the model
 * (heat_out) without one. Energy: the gearbox books Q as work_in (row NAME):
 * the shaft power that enters the thermal model as heat; the input shaft
 * power P_in is whatever drives it (an engine's work_out), the output power
 * P_out what it drives (a vehicle's work_in), and P_in = P_out + Q exactly.
 *
 * At rest the factor k cannot jump from eta to 1/eta: a vehicle stopped on
 * a hill with the engine pulling would see its traction change by a factor
 * 1/eta^2 as its speed changes sign, break away backwards, stick again, and
 * chatter without end (a 40 t truck on NREL2VAIL did). A gear at rest passes
 * its torque within [eta r T, r T / eta] (static friction); here it passes
 * r T at rest and k moves to eta or 1/eta as the shaft turns one way or the
 * other, over `blend_speed` (default 0.1 rad/s of the output shaft):
 *   xi = sign(r T_in) w_out  (> 0: driving)
 *   k  = 1 - (1 - eta) s(xi / w_b)   for xi >= 0,   1 + (1/eta - 1) s(-xi / w_b) below
 * with s(z) = z^2 (3 - 2 z) up to z = 1 (C1; (1 - k) xi >= 0, so Q >= 0).
 *
 * T_out is continuous in T_in (0 at T_in = 0 whichever way the power would
 * flow) with a kink there (its slope is r k(w) on one side, r k(-w) on the
 * other); no mode: a root at T_in = 0 fires without end where the torque
 * sits at zero (a coasting car: the windage torque of a shaft at rest, of the
 * order of the solver's noise in its speed, changes sign at every step).
 *
 * The gear is a mode (exact, switched at roots, so no step straddles the
 * jump of the ratio): the gear k (1..n) of the `gear` signal, rounded; roots
 * at gear = k +- 1/2, so a shift (a shift_schedule's output, an input held
 * between samples) changes the ratio at one instant.
 *
 * final_drive is the same with one ratio (seed 002 D7: GR, drive shaft over
 * axle speed, EFF; Table 13: 6.0 front, 6.4286 rear, both 0.975).
 */
#include <math.h>
#include <string.h>

#include "vehicle.h"


/* gearbox parameters */
enum { G_GEAR, G_RATIOS, G_RATIO_OF, G_EFF, G_WINDAGE, G_SHAFT, G_TORQUE, G_SPEED, G_OIL, G_BLEND };
/* final_drive parameters */
enum { F_RATIO, F_EFF, F_WINDAGE, F_SHAFT, F_TORQUE, F_SPEED, F_OIL, F_BLEND };
enum { V_SPEED_IN, V_TORQUE_OUT, V_Q, V_P_IN, V_P_OUT, V_RATIO, V_EFF, V_Q_WINDAGE, V_GEAR };
enum { MAX_GEARS = 64 };

static const vtm_param_desc gearbox_params[] = {
    {"gear", VTM_PARAM_SIGNAL, "1", NULL,
     "gear engaged, 1..n (integer-valued: a shift_schedule's gear; rounded)", NULL},
    {"ratios", VTM_PARAM_SIGNALS, "1", NULL,
     "ratio of each gear [r1, r2, ...] (see ratio_of); negative for reverse", NULL},
    {"ratio_of", VTM_PARAM_CHOICE, NULL, "in_out",
     "in_out: ratios are input over output speed (a car's 1st gear 3.5); out_in: output over "
     "input (seed 002 appendix B1: 1st 0.0863, 16th 1.7913)", "in_out|out_in"},
    {"efficiency", VTM_PARAM_SIGNALS, "1", "",
     "efficiency: [one for every gear] or one per gear (without: 1)", "(0, 1]"},
    {"windage", VTM_PARAM_TABLE, NULL, "",
     "windage loss torque [N*m] against shaft speed, 0 at 0 (seed 002 appendix B2)", NULL},
    {"windage_shaft", VTM_PARAM_CHOICE, NULL, "output",
     "the shaft whose speed the windage table is against", "output|input"},
    {"torque", VTM_PARAM_SIGNAL, "N*m", NULL, "input (engine side) torque", NULL},
    {"speed", VTM_PARAM_SIGNAL, "rad/s", NULL, "output (wheel side) shaft speed", NULL},
    {"oil", VTM_PARAM_NODE, NULL, "", "node that takes the loss heat (without: it leaves)", NULL},
    {"blend_speed", VTM_PARAM_QUANTITY, "rad/s", "0.1 rad/s",
     "output speed over which the efficiency factor goes from 1 at rest to eta or 1/eta", "> 0"},
    {0},
};

static const vtm_param_desc final_params[] = {
    {"ratio", VTM_PARAM_SIGNAL, "1", NULL, "ratio, drive shaft over axle speed (seed 002 D7 GR)",
     NULL},
    {"efficiency", VTM_PARAM_SIGNAL, "1", "1", "torsional efficiency (seed 002 D7 EFF)", "(0, 1]"},
    {"windage", VTM_PARAM_TABLE, NULL, "", "windage loss torque [N*m] against shaft speed, 0 at 0",
     NULL},
    {"windage_shaft", VTM_PARAM_CHOICE, NULL, "output",
     "the shaft whose speed the windage table is against", "output|input"},
    {"torque", VTM_PARAM_SIGNAL, "N*m", NULL, "drive shaft (input) torque", NULL},
    {"speed", VTM_PARAM_SIGNAL, "rad/s", NULL, "axle (output) speed", NULL},
    {"oil", VTM_PARAM_NODE, NULL, "", "node that takes the loss heat (without: it leaves)", NULL},
    {"blend_speed", VTM_PARAM_QUANTITY, "rad/s", "0.1 rad/s",
     "output speed over which the efficiency factor goes from 1 at rest to eta or 1/eta", "> 0"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"speed_in", "rad/s", "input shaft speed r w_out"},
    {"torque_out", "N*m", "output torque"},
    {"Q", "W", "loss heat P_in - P_out (gear losses and windage)"},
    {"P_in", "W", "input shaft power T_in w_in"},
    {"P_out", "W", "output shaft power T_out w_out"},
    {"ratio", "1", "ratio of the engaged gear"},
    {"efficiency", "1", "efficiency of the engaged gear"},
    {"Q_windage", "W", "windage loss T_w w"},
    {"gear", "1", "gear engaged (gearbox; 1 for a final drive)"},
    {0},
};

typedef struct pair {
    int n, neff;                      /* gears, efficiencies given (0: eta = 1, 1 or n) */
    const vtm_signal *const *ratio;   /* n */
    const vtm_signal *const *eff;     /* neff */
    const vtm_signal *one_ratio, *one_eff; /* final_drive's */
    const vtm_signal *gear, *torque, *speed;
    const vtm_table *windage;
    int input_shaft;                  /* windage against the input shaft's speed */
    int inverse;                      /* ratios given as output over input speed */
    vtm_node *oil;
    vtm_index acc_work, acc_out;
    vtm_index w_in, eq;               /* unknown speed_in (algebraic), its equation */
    int k;                            /* mode: gear index 0..n-1 (always within) */
    double wb;                        /* [rad/s] blend speed */
} pair;

/* The losses and the output at the evaluation point, with gradients. */
typedef struct flows {
    vtm_dual w, T, r, eta;   /* w_out, T_in, ratio, efficiency */
    vtm_dual w_in, P_in, T_out, P_out, Q, P_w;
} flows;

static void eval_flows(pair *p, vtm_eval *ev, flows *f)
{
    api->grad(ev, p->speed, &f->w);
    api->grad(ev, p->torque, &f->T);
    api->grad(ev, p->ratio[p->k], &f->r);
    if (p->inverse) {
        vtm_dual q = f->r;
        vtm_dual_chain2(&f->r, 1.0 / q.v, -1.0 / (q.v * q.v), &q, 0, NULL);
    }
    if (p->neff)
        api->grad(ev, p->eff[p->neff > 1 ? p->k : 0], &f->eta);
    else
        vtm_dual_const(&f->eta, 1.0);
    vtm_dual_mul(&f->w_in, &f->r, &f->w);
    vtm_dual_mul(&f->P_in, &f->T, &f->w_in);
    /* the efficiency factor k(xi), xi = sign(r T) w: eta driving, 1/eta
     * braking, 1 at rest */
    vtm_dual kf, rT, t;
    double sg = f->r.v * f->T.v >= 0 ? 1.0 : -1.0, z = sg * f->w.v / p->wb, e = f->eta.v;
    double az = fmin(fabs(z), 1.0), sm = az * az * (3 - 2 * az), dsm = az < 1 ? 6 * az * (1 - az) : 0;
    if (z >= 0) /* k = 1 - (1 - eta) s(z): dk/deta = s, dk/dw = -(1 - eta) s' sg / wb */
        vtm_dual_chain2(&kf, 1 - (1 - e) * sm, sm, &f->eta, -(1 - e) * dsm * sg / p->wb, &f->w);
    else /* k = 1 + (1/eta - 1) s(-z): dk/deta = -s/eta^2, dk/dw = -(1/eta - 1) s' sg / wb */
        vtm_dual_chain2(&kf, 1 + (1 / e - 1) * sm, -sm / (e * e), &f->eta,
                        -(1 / e - 1) * dsm * sg / p->wb, &f->w);
    vtm_dual_mul(&rT, &f->r, &f->T);
    vtm_dual_mul(&t, &rT, &kf);
    /* windage power and its torque at the output shaft */
    vtm_dual_const(&f->P_w, 0);
    vtm_dual Tw;
    vtm_dual_const(&Tw, 0);
    if (p->windage) {
        const vtm_dual *ws = p->input_shaft ? &f->w_in : &f->w;
        double s = fabs(ws->v), dT, Tws = api->table_eval(p->windage, s, 0, &dT, NULL);
        double sg = ws->v > 0 ? 1.0 : ws->v < 0 ? -1.0 : 0.0;
        api->table_check(ev, p->windage, s, 0);
        /* P_w = T(|ws|) |ws|: dP_w/dws = (T'(|ws|) |ws| + T) sign(ws) */
        vtm_dual_chain2(&f->P_w, Tws * s, (dT * s + Tws) * sg, ws, 0, NULL);
        if (p->input_shaft) {
            /* T_w = T(|r w|) |r| sign(w) */
            double ar = fabs(f->r.v), sr = f->r.v > 0 ? 1.0 : -1.0;
            double sw = f->w.v > 0 ? 1.0 : f->w.v < 0 ? -1.0 : 0.0;
            /* d/dw of T(|r||w|) |r| sign(w) = T' |r|^2; d/dr = (T' |r| |w| + T) sign(r) sign(w) */
            vtm_dual_chain2(&Tw, Tws * ar * sw, dT * ar * ar, &f->w,
                            (dT * ar * fabs(f->w.v) + Tws) * sr * sw, &f->r);
        } else {
            /* T_w = T(|w|) sign(w): dT_w/dw = T'(|w|) */
            vtm_dual_chain2(&Tw, Tws * sg, dT, &f->w, 0, NULL);
        }
    }
    vtm_dual_lin2(&f->T_out, 1.0, &t, -1.0, &Tw);
    vtm_dual_mul(&f->P_out, &f->T_out, &f->w);
    vtm_dual_lin2(&f->Q, 1.0, &f->P_in, -1.0, &f->P_out);
}

/* Shared setup; the type's parameter indices. */
static int pair_setup(vtm_comp *c, pair *p, int P_torque, int P_speed, int P_windage, int P_shaft,
                      int P_oil, int P_blend)
{
    p->wb = api->quantity(c, P_blend);
    p->torque = api->signal(c, P_torque);
    p->speed = api->signal(c, P_speed);
    p->input_shaft = api->flag(c, P_shaft) == 1;
    p->windage = NULL;
    if (api->given(c, P_windage)) {
        p->windage = api->table(c, P_windage);
        if (api->table_dims(p->windage) != 1)
            return api->error(c, P_windage, "windage is a 1-D table: loss torque against speed");
        const char *xu = api->table_axis_unit(p->windage, 0), *zu = api->table_unit(p->windage);
        if (strcmp(xu, "rad/s") || (strcmp(zu, "J") && strcmp(zu, "N*m")))
            return api->error(c, P_windage,
                              "windage is a loss torque [N*m] against shaft speed [rad/s], but "
                              "this table gives %s against %s",
                              zu, xu);
        double T0 = api->table_eval(p->windage, 0, 0, NULL, NULL);
        if (T0 != 0)
            return api->error(c, P_windage,
                              "the windage torque must be 0 at zero speed (it is %g N*m): it "
                              "opposes the rotation, so it changes sign with the speed",
                              T0);
    }
    p->oil = NULL;
    if (api->given(c, P_oil)) {
        p->oil = api->node(c, P_oil);
        if (!p->oil)
            return -1;
    }
    p->acc_work = api->account(c, VTM_WORK_IN, NULL);
    p->acc_out = p->oil ? -1 : api->account(c, VTM_HEAT_OUT, NULL);
    /* speed_in is an algebraic unknown rather than a derived variable: the
     * torque runs from the engine to the wheels and the speed back, so a
     * shaft speed derived from the next component's output would make the
     * two components depend on each other (an algebraic loop to the core,
     * which takes every derived variable to depend on all its component's
     * signals); an unknown breaks it */
    p->w_in = api->unknown(c, "speed_in", 0);
    p->eq = api->equation(c, "speed_in");
    api->var_unknown(c, V_SPEED_IN, p->w_in);
    return 0;
}

static int gearbox_setup(vtm_comp *c)
{
    pair *p = api->data(c);
    p->gear = api->signal(c, G_GEAR);
    p->inverse = api->flag(c, G_RATIO_OF) == 1;
    p->n = api->signals(c, G_RATIOS, &p->ratio);
    if (p->n < 1)
        return api->error(c, G_RATIOS, "a gearbox needs at least one ratio");
    if (p->n > MAX_GEARS)
        return api->error(c, G_RATIOS, "%d gears are more than %d", p->n, MAX_GEARS);
    p->neff = api->given(c, G_EFF) ? api->signals(c, G_EFF, &p->eff) : 0;
    if (p->neff > 1 && p->neff != p->n)
        return api->error(c, G_EFF,
                          "give one efficiency for every gear or one per gear (%d), not %d",
                          p->n, p->neff);
    api->roots(c, 2);
    return pair_setup(c, p, G_TORQUE, G_SPEED, G_WINDAGE, G_SHAFT, G_OIL, G_BLEND);
}

static int final_setup(vtm_comp *c)
{
    pair *p = api->data(c);
    p->one_ratio = api->signal(c, F_RATIO);
    p->one_eff = api->signal(c, F_EFF);
    p->ratio = &p->one_ratio;
    p->eff = &p->one_eff;
    p->n = p->neff = 1;
    p->gear = NULL;
    return pair_setup(c, p, F_TORQUE, F_SPEED, F_WINDAGE, F_SHAFT, F_OIL, F_BLEND);
}

static int pattern(vtm_comp *c)
{
    pair *p = api->data(c);
    api->reserve(c, p->eq, p->w_in);
    api->reserve_signal(c, p->eq, p->speed);
    for (int i = 0; i < p->n; i++)
        api->reserve_signal(c, p->eq, p->ratio[i]);
    if (!p->oil)
        return 0;
    vtm_index eq = api->node_info(p->oil)->energy_eq;
    if (eq < 0)
        return 0; /* an external node: the heat goes to its accounts */
    api->reserve_signal(c, eq, p->torque);
    api->reserve_signal(c, eq, p->speed);
    for (int i = 0; i < p->n; i++)
        api->reserve_signal(c, eq, p->ratio[i]);
    for (int i = 0; i < p->neff; i++)
        api->reserve_signal(c, eq, p->eff[i]);
    return 0;
}

/* The gear index (0-based) of the gear signal's value. */
static int gear_index(const pair *p, double g) { return (int)floor(g + 0.5) - 1; }

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    pair *p = api->data(c);
    p->k = p->gear ? gear_index(p, api->value(ev, p->gear)) : 0;
    if (p->k < 0 || p->k >= p->n)
        p->k = p->k < 0 ? 0 : p->n - 1; /* the residual reports the gear signal */
    double r = api->value(ev, p->ratio[p->k]);
    y[p->w_in] = (p->inverse ? 1.0 / r : r) * api->value(ev, p->speed);
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    pair *p = api->data(c);
    if (p->gear) {
        int k = gear_index(p, api->value(ev, p->gear));
        if (k < 0 || k >= p->n) {
            api->invalid(ev, "gear %g is not one of the %d gears", api->value(ev, p->gear), p->n);
            return;
        }
    }
    flows f;
    eval_flows(p, ev, &f);
    if (!(f.r.v != 0 && isfinite(f.r.v))) {
        api->invalid(ev, "the ratio of gear %d is 0", p->k + 1);
        return;
    }
    api->res_add(ev, p->eq, api->y(ev)[p->w_in] - f.w_in.v);
    if (p->oil)
        api->node_heat(ev, p->oil, f.Q.v);
    else
        api->account_add(ev, p->acc_out, f.Q.v);
    api->account_add(ev, p->acc_work, f.Q.v);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    pair *p = api->data(c);
    flows f;
    eval_flows(p, ev, &f);
    api->jac_add(ev, p->eq, p->w_in, 1.0, 0);
    api->jac_add_dual(ev, p->eq, &f.w_in, -1.0);
    if (p->oil)
        api->node_heat_jac(ev, p->oil, &f.Q);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    pair *p = api->data(c);
    if (var == V_GEAR) {
        vtm_dual_const(out, p->k + 1);
        return;
    }
    flows f;
    eval_flows(p, ev, &f);
    const vtm_dual *d[] = {&f.w_in, &f.T_out, &f.Q, &f.P_in, &f.P_out, &f.r, &f.eta, &f.P_w};
    *out = *d[var];
}

/* gearbox: g0,1 = gear - (k + 1 +- 1/2) (the next gear up and down). */
static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    pair *p = api->data(c);
    double gr = api->value(ev, p->gear);
    g[0] = vtm_veh_tie(gr - (p->k + 1.5), -1);
    g[1] = vtm_veh_tie(gr - (p->k + 0.5), 1);
}

/* At a crossing of k + 1/2 or k - 1/2 the next gear up or down; then (and at
 * a consistent start, no root crossed) the gear signal's value decides. */
static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    pair *p = api->data(c);
    int k = gear_index(p, api->value(ev, p->gear));
    if (dir[0] > 0 && k <= p->k)
        k = p->k + 1;
    if (dir[1] < 0 && k >= p->k)
        k = p->k - 1;
    return vtm_veh_set_mode(&p->k, k < 0 ? 0 : k >= p->n ? p->n - 1 : k);
}

#define PAIR_TYPE_COMMON                                                                     \
    .abi_version = VTM_ABI_VERSION, .struct_size = sizeof(vtm_type), .vars = vars,           \
    .instance_size = sizeof(pair), .pattern = pattern, .init = init, .residual = residual,   \
    .jacobian = jacobian, .derive = derive

const vtm_type vtm_veh_type_gearbox = {
    PAIR_TYPE_COMMON,
    .name = "gearbox",
    .doc = "gearbox: the engaged gear's ratio and efficiency (driving/braking), windage; the "
           "losses heat the oil (seed 002 eq. 3-4, appendix B) (plugin)",
    .equations = "w_in = r_k w_out; T_out = r_k T_in eta_k (driving) or r_k T_in / eta_k "
                 "(braking) - T_w; Q = T_in w_in - T_out w_out into oil; "
                 "T_w w_out = T_wind(|w_s|) |w_s|",
    .params = gearbox_params,
    .setup = gearbox_setup,
    .roots = roots,
    .event = event,
};

const vtm_type vtm_veh_type_final_drive = {
    PAIR_TYPE_COMMON,
    .name = "final_drive",
    .doc = "final drive or differential: one ratio and efficiency (driving/braking, seed 002 "
           "D7, Table 13); the losses heat an optional node (plugin)",
    .equations = "w_in = r w_out; T_out = r T_in eta (driving) or r T_in / eta (braking) - T_w; "
                 "Q = T_in w_in - T_out w_out",
    .params = final_params,
    .setup = final_setup,
};
