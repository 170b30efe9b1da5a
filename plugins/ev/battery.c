/*
 * battery -- a traction battery as an equivalent circuit of its open-circuit
 * voltage and internal resistance, both functions of state of charge and cell
 * temperature, with a lumped cell heat capacity and a conductance to the
 * coolant plate (seed 003 section 3.2, Figure 6).
 *
 *   U = OCV(SOC, T) - R(SOC, T) I,   P = U I                      [V], [W]
 *   I = 2 P / (OCV + sqrt(OCV^2 - 4 R P))                         [A]
 *   Q_cap dSOC/dt = -I                                            [A]
 *   C dT/dt = R I^2 - G (T - T_plate)  (+ heat other parts put in) [W]
 *   dE/dt = OCV I                                                  [W]
 *
 * OCV and R are the pack's: the tables give one cell's, times `series` for
 * the voltage and `series`/`parallel` for the resistance; Q_cap is
 * `parallel` x the cell capacity. The tables are 2-D over SOC [1] x T [K] or
 * 1-D over SOC. P [W] is the demand at the terminals, positive discharging.
 *
 * The current solves R I^2 - OCV I + P = 0 exactly. Of its two roots the
 * physical one is the smaller in magnitude, the branch that meets I = 0 at
 * P = 0 (terminal voltage above OCV/2); written as above it has no
 * cancellation for small P. A demand beyond the maximum OCV^2/(4 R), where no
 * real current delivers it, makes the state invalid (the step is retried, and
 * the run fails naming the battery if the demand stays there), as does a SOC
 * outside [0, 1].
 *
 * Energy: E [J] is the chemical energy released since the start (a state, so
 * it holds OCV's dependence on T exactly; the unknown is E / (Q_cap series),
 * in volts, so that it is scaled like SOC), and the battery's stored energy is
 * C T - E: the chemical energy left plus the heat in the cells. The terminal
 * power P leaves as `work_out` (to the motors and the auxiliaries that book
 * it as `work_in`); R I^2 heats the cells, G (T - T_plate) goes into the
 * plate node. So -d(stored)/dt = P + G (T - T_plate), and the battery closes
 * its own balance exactly.
 *
 * The cells are a thermal node (other parts may connect to `NAME`: a
 * conductor to the ambient, a heater).
 */
#include "ev.h"

enum { P_POWER, P_OCV, P_R, P_CAPACITY, P_SERIES, P_PARALLEL, P_C, P_PLATE, P_G, P_SOC0, P_T0 };
enum { V_SOC, V_T, V_I, V_U, V_OCV, V_R, V_P, V_Q_LOSS, V_Q_PLATE, V_E, V_P_MAX };

static const vtm_param_desc params[] = {
    {"power", VTM_PARAM_SIGNAL, "W", NULL,
     "electrical power demand at the terminals, positive discharging", NULL},
    {"ocv", VTM_PARAM_TABLE, NULL, NULL,
     "open-circuit voltage of one cell [V] over SOC [1] (x) and cell temperature [K] (y), or over SOC alone", NULL},
    {"R", VTM_PARAM_TABLE, NULL, NULL,
     "internal resistance of one cell [ohm] over SOC [1] (x) and cell temperature [K] (y), or over SOC alone", NULL},
    {"capacity", VTM_PARAM_QUANTITY, "A*s", NULL, "charge of one cell from SOC 0 to 1 (\"60 A*h\")", "> 0"},
    {"series", VTM_PARAM_QUANTITY, "1", "1", "cells in series", ">= 1"},
    {"parallel", VTM_PARAM_QUANTITY, "1", "1", "cells (strings) in parallel", ">= 1"},
    {"C", VTM_PARAM_QUANTITY, "J/K", NULL, "heat capacity of the cells", "> 0"},
    {"plate", VTM_PARAM_NODE, NULL, "", "the coolant plate (a volume or thermal node)", NULL},
    {"G", VTM_PARAM_SIGNAL, "W/K", "", "conductance from the cells to the plate", ">= 0"},
    {"SOC0", VTM_PARAM_QUANTITY, "1", NULL, "initial state of charge", "[0, 1]"},
    {"T0", VTM_PARAM_QUANTITY, "K", NULL, "initial cell temperature", "> 0"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"SOC", "1", "state of charge"},
    {"T", "K", "cell temperature"},
    {"I", "A", "current, positive discharging"},
    {"U", "V", "terminal voltage OCV - R I"},
    {"OCV", "V", "open-circuit voltage of the pack"},
    {"R", "ohm", "internal resistance of the pack"},
    {"P", "W", "terminal power U I (= the demand)"},
    {"Q_loss", "W", "ohmic heat R I^2"},
    {"Q_plate", "W", "heat to the plate G (T - T_plate)"},
    {"E", "J", "chemical energy released since the start (integral of OCV I)"},
    {"P_max", "W", "largest power the pack can deliver now, OCV^2 / (4 R)"},
    {0},
};

typedef struct battery {
    const vtm_signal *P, *G;
    const vtm_table *ocv, *R;
    vtm_node *plate, *self;
    double cap;    /* [A*s] pack charge from SOC 0 to 1 (parallel x cell) */
    double ns, np; /* [1] cells in series, in parallel */
    double C;      /* [J/K] heat capacity of the cells */
    double soc0;   /* [1] */
    double T0;     /* [K] */
    double escale; /* [A*s] cap x series: E [J] = escale e, e the unknown [V] */
    vtm_index soc, T, E, eq_soc, eq_T, eq_E, acc_out;
} battery;

/* Everything at the evaluation point, with gradients. */
typedef struct bstate {
    vtm_dual soc, T, P, ocv, R, I, loss, chem, Qp, pmax;
} bstate;

static int check_table(vtm_comp *c, int p, const char *unit)
{
    const vtm_table *t = api->table(c, p);
    if (!t)
        return -1;
    if (strcmp(api->table_axis_unit(t, 0), "1"))
        return api->error(c, p, "the table's x axis must be the state of charge (unit 1), not %s",
                          api->table_axis_unit(t, 0));
    if (api->table_dims(t) == 2 && strcmp(api->table_axis_unit(t, 1), "K"))
        return api->error(c, p, "the table's y axis must be the cell temperature (K), not %s",
                          api->table_axis_unit(t, 1));
    if (strcmp(api->table_unit(t), unit))
        return api->error(c, p, "the table must give %s, not %s", unit, api->table_unit(t));
    return 0;
}

static int setup(vtm_comp *c)
{
    battery *b = api->data(c);
    int st;
    if ((st = check_table(c, P_OCV, "V")) || (st = check_table(c, P_R, "ohm")))
        return st;
    b->P = api->signal(c, P_POWER);
    b->ocv = api->table(c, P_OCV);
    b->R = api->table(c, P_R);
    b->ns = api->quantity(c, P_SERIES);
    b->np = api->quantity(c, P_PARALLEL);
    b->cap = api->quantity(c, P_CAPACITY) * b->np;
    b->escale = b->cap * b->ns;
    b->C = api->quantity(c, P_C);
    b->soc0 = api->quantity(c, P_SOC0);
    b->T0 = api->quantity(c, P_T0);
    if (api->given(c, P_PLATE) != api->given(c, P_G))
        return api->error(c, api->given(c, P_PLATE) ? P_PLATE : P_G,
                          "plate and G go together: the conductance to the plate needs both");
    if (api->given(c, P_PLATE)) {
        if (!(b->plate = api->node(c, P_PLATE)))
            return -1;
        b->G = api->signal(c, P_G);
    }
    b->soc = api->unknown(c, "SOC", 1);
    b->T = api->unknown(c, "T", 1);
    b->E = api->unknown(c, "e", 1);
    b->eq_soc = api->equation(c, "charge");
    b->eq_T = api->equation(c, "energy");
    b->eq_E = api->equation(c, "chemical");
    api->var_unknown(c, V_SOC, b->soc);
    api->var_unknown(c, V_T, b->T);
    b->acc_out = api->account(c, VTM_WORK_OUT, NULL);
    vtm_node_def nd = {.kind = VTM_NODE_THERMAL, .T = b->T, .p = -1, .energy_eq = b->eq_T,
                       .mass_eq = -1};
    if (!(b->self = api->node_define(c, &nd)))
        return -1;
    return 0;
}

static int pattern(vtm_comp *c)
{
    battery *b = api->data(c);
    vtm_index eqs[3] = {b->eq_soc, b->eq_T, b->eq_E};
    for (int i = 0; i < 3; i++) {
        api->reserve(c, eqs[i], b->soc);
        api->reserve(c, eqs[i], b->T);
        api->reserve_signal(c, eqs[i], b->P);
    }
    api->reserve(c, b->eq_E, b->E);
    if (b->plate) {
        vtm_index pe = api->node_info(b->plate)->energy_eq;
        api->reserve_node(c, b->eq_T, b->plate);
        api->reserve_signal(c, b->eq_T, b->G);
        if (pe >= 0) {
            api->reserve(c, pe, b->T);
            api->reserve_node(c, pe, b->plate);
            api->reserve_signal(c, pe, b->G);
        }
    }
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    battery *b = api->data(c);
    y[b->soc] = b->soc0;
    y[b->T] = b->T0;
    y[b->E] = 0;
    return 0;
}

/* The state at ev; with grad = 0 only the values are filled. */
static void state(battery *b, vtm_eval *ev, int grad, bstate *s)
{
    const double *y = api->y(ev);
    vtm_dual_var(&s->soc, y[b->soc], grad ? b->soc : -1);
    vtm_dual_var(&s->T, y[b->T], grad ? b->T : -1);
    if (grad)
        api->grad(ev, b->P, &s->P);
    else
        vtm_dual_const(&s->P, api->value(ev, b->P));
    if (!(s->soc.v >= 0 && s->soc.v <= 1))
        api->invalid(ev, "state of charge %g is outside [0, 1]", s->soc.v);
    if (!(s->T.v > 0))
        api->invalid(ev, "temperature %g K is not above absolute zero", s->T.v);
    api->table_check(ev, b->ocv, s->soc.v, s->T.v);
    api->table_check(ev, b->R, s->soc.v, s->T.v);
    vtm_dual cell;
    ev_table_dual(b->ocv, &s->soc, &s->T, &cell);
    ev_dual_scale(&s->ocv, b->ns, &cell);
    ev_table_dual(b->R, &s->soc, &s->T, &cell);
    ev_dual_scale(&s->R, b->ns / b->np, &cell);
    double ocv = s->ocv.v, R = s->R.v, P = s->P.v;
    if (!(ocv > 0))
        api->invalid(ev, "open-circuit voltage %g V is not positive", ocv);
    if (!(R > 0))
        api->invalid(ev, "internal resistance %g ohm is not positive", R);
    double pmax = R > 0 ? ocv * ocv / (4 * R) : INFINITY;
    double D = ocv * ocv - 4 * R * P;
    if (!(D > 0)) {
        api->invalid(ev, "power demand %g W is beyond the battery's maximum %g W", P, pmax);
        D = 0;
    }
    double S = sqrt(D), I = 2 * P / (ocv + S);
    /* implicit derivative of R I^2 - OCV I + P = 0: (2 R I - OCV) dI = I dOCV - I^2 dR - dP,
     * and 2 R I - OCV = -S */
    s->I.v = I;
    s->I.n = 0;
    if (grad && S > 0) {
        vtm_dual_axpy_grad(&s->I, 1 / S, &s->P);
        vtm_dual_axpy_grad(&s->I, -I / S, &s->ocv);
        vtm_dual_axpy_grad(&s->I, I * I / S, &s->R);
    }
    vtm_dual_chain2(&s->loss, R * I * I, I * I, &s->R, 2 * R * I, &s->I);
    vtm_dual_chain2(&s->chem, ocv * I, I, &s->ocv, ocv, &s->I);
    vtm_dual_chain2(&s->pmax, pmax, 2 * ocv / (4 * R), &s->ocv, -pmax / R, &s->R);
    ev_conductance_heat(ev, b->G, b->plate, &s->T, grad, &s->Qp);
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    battery *b = api->data(c);
    const double *yp = api->yp(ev);
    bstate s;
    state(b, ev, 0, &s);
    api->res_add(ev, b->eq_soc, b->cap * yp[b->soc] + s.I.v);
    api->res_add(ev, b->eq_T, b->C * yp[b->T] - s.loss.v + s.Qp.v);
    api->res_add(ev, b->eq_E, b->escale * yp[b->E] - s.chem.v);
    if (b->plate)
        api->node_heat(ev, b->plate, s.Qp.v);
    api->account_add(ev, b->acc_out, s.P.v);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    battery *b = api->data(c);
    bstate s;
    state(b, ev, 1, &s);
    api->jac_add(ev, b->eq_soc, b->soc, 0, b->cap);
    api->jac_add_dual(ev, b->eq_soc, &s.I, 1.0);
    api->jac_add(ev, b->eq_T, b->T, 0, b->C);
    api->jac_add_dual(ev, b->eq_T, &s.loss, -1.0);
    api->jac_add_dual(ev, b->eq_T, &s.Qp, 1.0);
    api->jac_add(ev, b->eq_E, b->E, 0, b->escale);
    api->jac_add_dual(ev, b->eq_E, &s.chem, -1.0);
    if (b->plate)
        api->node_heat_jac(ev, b->plate, &s.Qp);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    battery *b = api->data(c);
    bstate s;
    state(b, ev, 1, &s);
    switch (var) {
    case V_I: *out = s.I; break;
    case V_U: {
        /* U = P / I, or OCV at I = 0; as OCV - R I */
        vtm_dual RI;
        vtm_dual_mul(&RI, &s.R, &s.I);
        vtm_dual_lin2(out, 1.0, &s.ocv, -1.0, &RI);
        break;
    }
    case V_OCV: *out = s.ocv; break;
    case V_R: *out = s.R; break;
    case V_P: *out = s.P; break;
    case V_Q_LOSS: *out = s.loss; break;
    case V_Q_PLATE: *out = s.Qp; break;
    case V_P_MAX: *out = s.pmax; break;
    case V_E: vtm_dual_var(out, b->escale * api->y(ev)[b->E], b->E); out->d[0] = b->escale; break;
    default: vtm_dual_const(out, 0);
    }
}

static double stored(vtm_comp *c, vtm_eval *ev)
{
    battery *b = api->data(c);
    const double *y = api->y(ev);
    return b->C * y[b->T] - b->escale * y[b->E];
}

const vtm_type ev_type_battery = {
    EV_TYPE_HEAD("battery"),
    .doc = "traction battery: OCV and R over SOC and T, ohmic heat, cell heat capacity, "
           "conductance to its coolant plate (plugin ev)",
    .equations = "P = U I, U = OCV(SOC,T) - R(SOC,T) I, I = 2P/(OCV + sqrt(OCV^2 - 4RP)); "
                 "Q_cap dSOC/dt = -I; C dT/dt = R I^2 - G (T - T_plate); dE/dt = OCV I; "
                 "stored = C T - E",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(battery),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .stored = stored,
};
