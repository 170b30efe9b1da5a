/*
 * thermostat -- a wax-element thermostat: its opening follows the sensed
 * temperature with a first-order lag (FORMAT.md `thermostat`).
 *
 *   tau dx/dt = clamp(s, 0, 1) - x,   s = (T - T_open) / (T_full - T_open)
 *   x(t0) = clamp(s(T(t0)), 0, 1)
 *
 * T [K] is the temperature of the `sensor` node (a volume, thermal mass,
 * boundary or fixed temperature), T_open < T_full [K], tau > 0 [s]. x [1] is
 * the opening (0 closed, 1 fully open), usually the `opening` of a valve;
 * closing = 1 - x is the opening of a bypass. Unknown: x (differential).
 *
 * The clamp is exact: mode 0 (s < 0, target 0), 1 (target s), 2 (s > 1,
 * target 1), switched at the roots g0 = s and g1 = s - 1.
 *
 * Hysteresis (optional `hysteresis` H > 0 [K]: a wax element opens and closes
 * at different temperatures). The element opens along the heating curve
 * s_h = clamp((T - T_open)/D, 0, 1) and closes along the cooling curve
 * s_c = clamp((T + H - T_open)/D, 0, 1) = s_h(T + H), the opening curve shifted
 * down by H (D = T_full - T_open); between the two curves it stays where it is
 * (a play, or backlash, operator between the temperature and the opening):
 *
 *   tau dx/dt = s_h - x   if x < s_h         (opening)
 *   tau dx/dt = s_c - x   if x > s_c         (closing)
 *   tau dx/dt = 0         if s_h <= x <= s_c (held)
 *   x(t0) = s_h(T(t0))  (held)
 *
 * Whether it opens or closes is read off the values (x against the two
 * curves), not off dT/dt, which a fixed-temperature sensor does not have;
 * for tau small against the time T takes to cross the band it is the play
 * of T itself (opening on the way up, the curve shifted by H on the way
 * down, held at a reversal until T has moved back by H). dx/dt is continuous
 * across every switch (it is 0 on both sides of each), so the modes are
 * exact without jumps: opening, held or closing, switched at the roots
 * g0 = s_h - x and g1 = x - s_c, and each curve's clamp at roots of
 * t_h = (T - T_open)/D, t_h - 1, t_c = t_h(T + H), t_c - 1 as above (an x a
 * rounding error above 1 under s_c = 1 closes towards 1, not along t_c).
 * Without `hysteresis` the element is the one above, unchanged.
 */
#include "comp.h"

enum { P_SENSOR, P_T_OPEN, P_T_FULL, P_TAU, P_HYST };
enum { V_OPENING, V_CLOSING };
enum { M_CLOSED, M_LINEAR, M_FULL };
/* motion with hysteresis (each curve has its clamp's mode 0/1/2 besides) */
enum { H_HOLD, H_OPEN, H_CLOSE };

static const vtm_param_desc params[] = {
    {"sensor", VTM_PARAM_NODE, NULL, NULL, "node whose temperature the element senses", NULL},
    {"T_open", VTM_PARAM_QUANTITY, "K", NULL, "temperature at which it starts to open", "> 0"},
    {"T_full", VTM_PARAM_QUANTITY, "K", NULL, "temperature at which it is fully open",
     "> T_open"},
    {"tau", VTM_PARAM_QUANTITY, "s", NULL, "time constant of the element", "> 0"},
    {"hysteresis", VTM_PARAM_QUANTITY, "K", "",
     "closes along the opening curve shifted down by this temperature difference (write it in "
     "K: \"3 K\"); held between the two curves", "(0, 100)"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"opening", "1", "opening x, 0 closed .. 1 fully open"},
    {"closing", "1", "1 - x (the opening of a bypass)"},
    {0},
};

typedef struct thermostat {
    vtm_node *sensor;
    double T_open, T_full, tau; /* [K], [K], [s] */
    double H;                   /* [K] hysteresis; 0: none */
    vtm_index x, eq;
    int mode;         /* M_* without hysteresis, H_* with */
    int sub_h, sub_c; /* with hysteresis: the clamp's mode of the heating and cooling curve */
} thermostat;


static double scaled(const thermostat *h, double T) { return (T - h->T_open) / (h->T_full - h->T_open); }

static int classify(const thermostat *h, double s, const int *dir)
{
    double g[2] = {s, s - 1.0};
    int m = 0;
    for (int j = 0; j < 2; j++) {
        int sg = dir && dir[j] ? dir[j] : g[j] > 0 ? 1 : g[j] < 0 ? -1 : (h->mode > j ? 1 : -1);
        m += sg > 0;
    }
    return m;
}

static int setup(vtm_comp *c)
{
    thermostat *h = api->data(c);
    h->sensor = api->node(c, P_SENSOR);
    if (!h->sensor)
        return -1;
    h->T_open = api->quantity(c, P_T_OPEN);
    h->T_full = api->quantity(c, P_T_FULL);
    h->tau = api->quantity(c, P_TAU);
    h->H = api->given(c, P_HYST) ? api->quantity(c, P_HYST) : 0;
    h->x = api->unknown(c, "opening", 1);
    h->eq = api->equation(c, "opening");
    api->var_unknown(c, V_OPENING, h->x);
    api->roots(c, h->H > 0 ? 6 : 2);
    return 0;
}

/* ---- with hysteresis ---------------------------------------------------------- */

static double clamp01(double v) { return v < 0 ? 0 : v > 1 ? 1 : v; }

/* The clamp's mode (0 below, 1 within, 2 above [0, 1]) of a curve at t; ties keep `cur`. */
static int sub_mode(double t, const int *dir, int cur)
{
    double g[2] = {t, t - 1.0};
    int m = 0;
    for (int j = 0; j < 2; j++) {
        int sg = dir && dir[j] ? dir[j] : g[j] > 0 ? 1 : g[j] < 0 ? -1 : (cur > j ? 1 : -1);
        m += sg > 0;
    }
    return m;
}

/* The root functions: g0 = s_h - x, g1 = x - s_c, g2 = t_h, g3 = t_h - 1, g4 = t_c,
 * g5 = t_c - 1, t_h and t_c the unclamped curves (see the top). */
static void hroots(const thermostat *h, double T, double x, double *g)
{
    double th = scaled(h, T), tc = scaled(h, T + h->H);
    g[0] = clamp01(th) - x;
    g[1] = x - clamp01(tc);
    g[2] = th;
    g[3] = th - 1.0;
    g[4] = tc;
    g[5] = tc - 1.0;
}

/* The side of root j the current modes are on (ties keep it). */
static int hside(const thermostat *h, int j)
{
    switch (j) {
    case 0: return h->mode == H_OPEN ? 1 : -1;
    case 1: return h->mode == H_CLOSE ? 1 : -1;
    case 2: return h->sub_h > 0 ? 1 : -1;
    case 3: return h->sub_h > 1 ? 1 : -1;
    case 4: return h->sub_c > 0 ? 1 : -1;
    default: return h->sub_c > 1 ? 1 : -1;
    }
}

/* Set the modes from the values (or the crossing directions); 1 if one changed. */
static int hclassify(thermostat *h, double T, double x, const int *dir)
{
    double g[6];
    int sg[2];
    hroots(h, T, x, g);
    for (int j = 0; j < 2; j++)
        sg[j] = dir && dir[j] ? dir[j] : g[j] > 0 ? 1 : g[j] < 0 ? -1 : hside(h, j);
    int motion = sg[0] > 0 ? H_OPEN : sg[1] > 0 ? H_CLOSE : H_HOLD;
    int sh = sub_mode(g[2], dir ? dir + 2 : NULL, h->sub_h);
    int sc = sub_mode(g[4], dir ? dir + 4 : NULL, h->sub_c);
    int changed = motion != h->mode || sh != h->sub_h || sc != h->sub_c;
    h->mode = motion;
    h->sub_h = sh;
    h->sub_c = sc;
    return changed;
}

/* The target of the lag in the current modes (x itself while held) and its
 * slope in T: the curve it moves along, clamped by its mode. */
static double htarget(const thermostat *h, double T, double x, double *dT)
{
    *dT = 0;
    if (h->mode == H_HOLD)
        return x;
    int sub = h->mode == H_OPEN ? h->sub_h : h->sub_c;
    if (sub != 1)
        return sub == 2 ? 1.0 : 0.0;
    *dT = 1.0 / (h->T_full - h->T_open);
    return scaled(h, h->mode == H_OPEN ? T : T + h->H);
}

static int pattern(vtm_comp *c)
{
    thermostat *h = api->data(c);
    api->reserve(c, h->eq, h->x);
    api->reserve_node(c, h->eq, h->sensor);
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    thermostat *h = api->data(c);
    double T = api->node_T(ev, h->sensor), s = scaled(h, T);
    if (h->H > 0) {
        y[h->x] = clamp01(s);
        h->mode = H_HOLD;
        h->sub_h = h->sub_c = 0;
        hclassify(h, T, y[h->x], NULL);
        return 0;
    }
    h->mode = M_CLOSED;
    h->mode = classify(h, s, NULL);
    y[h->x] = h->mode == M_CLOSED ? 0.0 : h->mode == M_FULL ? 1.0 : s;
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    thermostat *h = api->data(c);
    double x = api->y(ev)[h->x], xp = api->yp(ev)[h->x];
    if (h->H > 0) {
        double dT, target = htarget(h, api->node_T(ev, h->sensor), x, &dT);
        api->res_add(ev, h->eq, h->tau * xp - (target - x));
        return;
    }
    double target = h->mode == M_CLOSED ? 0.0
                    : h->mode == M_FULL ? 1.0
                                        : scaled(h, api->node_T(ev, h->sensor));
    api->res_add(ev, h->eq, h->tau * xp - (target - x));
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    thermostat *h = api->data(c);
    if (h->H > 0) {
        double dT;
        htarget(h, api->node_T(ev, h->sensor), 0, &dT);
        api->jac_add(ev, h->eq, h->x, h->mode == H_HOLD ? 0.0 : 1.0, h->tau);
        if (dT != 0) {
            vtm_node_state st;
            api->node_state(ev, h->sensor, &st);
            api->jac_add_dual(ev, h->eq, &st.T, -dT);
        }
        return;
    }
    api->jac_add(ev, h->eq, h->x, 1.0, h->tau);
    if (h->mode == M_LINEAR) {
        vtm_node_state st;
        api->node_state(ev, h->sensor, &st);
        api->jac_add_dual(ev, h->eq, &st.T, -1.0 / (h->T_full - h->T_open));
    }
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    thermostat *h = api->data(c);
    /* V_CLOSING */
    vtm_dual x;
    vtm_dual_var(&x, api->y(ev)[h->x], h->x);
    vtm_dual_chain2(out, 1.0 - x.v, -1.0, &x, 0, NULL);
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    thermostat *h = api->data(c);
    if (h->H > 0) {
        hroots(h, api->node_T(ev, h->sensor), api->y(ev)[h->x], g);
        for (int j = 0; j < 6; j++)
            g[j] = vtm__tie(g[j], hside(h, j));
        return;
    }
    double s = scaled(h, api->node_T(ev, h->sensor));
    g[0] = vtm__tie(s, h->mode > 0 ? 1 : -1);
    g[1] = vtm__tie(s - 1.0, h->mode > 1 ? 1 : -1);
}

/* At a located root, and also with no root crossed (every dir[k] = 0): then
 * the mode is checked against the values (ties keep the current side). */
static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    thermostat *h = api->data(c);
    if (h->H > 0)
        return hclassify(h, api->node_T(ev, h->sensor), api->y(ev)[h->x], dir);
    int m = classify(h, scaled(h, api->node_T(ev, h->sensor)), dir);
    return vtm__set_mode(&h->mode, m);
}

/* F = tau x' - (s - x) with s = (T - T_open)/(T_full - T_open) while opening:
 * dF/dtau = x', dF/dT_open = -(T - T_full)/D^2, dF/dT_full = (T - T_open)/D^2,
 * D = T_full - T_open; x(0) = s(T(0)) likewise. The switching times move with
 * T_open and T_full too, but the target is continuous where it switches, so
 * x' and the sensitivities do not jump there (sens.c, events). With
 * hysteresis the closing curve t_c = (T + H - T_open)/D gives dF/dT_open =
 * -(T + H - T_full)/D^2, dF/dT_full = (T + H - T_open)/D^2, dF/dH = -1/D while
 * it closes along it; x(0) = s_h(T(0)) as without. */
static int sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    thermostat *h = api->data(c);
    int p = rq->param;
    if (p != P_T_OPEN && p != P_T_FULL && p != P_TAU && !(p == P_HYST && h->H > 0))
        return -1;
    if (rq->what == VTM_SENS_QUERY || rq->what == VTM_SENS_DERIVED)
        return 0;
    if (rq->what == VTM_SENS_RESIDUAL && p == P_TAU) {
        api->jac_add(ev, h->eq, rq->col, api->yp(ev)[h->x], 0);
        return 0;
    }
    if (h->H > 0) {
        double T = api->node_T(ev, h->sensor), D = h->T_full - h->T_open;
        if (rq->what == VTM_SENS_INIT) {
            double s = scaled(h, T);
            if (s > 0 && s < 1 && p != P_HYST && p != P_TAU)
                rq->dy0[h->x] = p == P_T_OPEN ? (T - h->T_full) / (D * D) : -(T - h->T_open) / (D * D);
            return 0;
        }
        double dT;
        htarget(h, T, 0, &dT);
        if (dT == 0 || p == P_TAU)
            return 0;
        double Ts = h->mode == H_OPEN ? T : T + h->H;
        double ds = p == P_T_OPEN ? (Ts - h->T_full) / (D * D)
                    : p == P_T_FULL ? -(Ts - h->T_open) / (D * D)
                    : h->mode == H_CLOSE ? 1.0 / D : 0.0;
        api->jac_add(ev, h->eq, rq->col, -ds, 0);
        return 0;
    }
    if (h->mode != M_LINEAR || p == P_TAU)
        return 0;
    double T = api->node_T(ev, h->sensor), D = h->T_full - h->T_open;
    double ds = p == P_T_OPEN ? (T - h->T_full) / (D * D) : -(T - h->T_open) / (D * D);
    if (rq->what == VTM_SENS_RESIDUAL)
        api->jac_add(ev, h->eq, rq->col, -ds, 0);
    else if (rq->what == VTM_SENS_INIT)
        rq->dy0[h->x] = ds;
    return 0;
}

const vtm_type vtm__type_thermostat = {
    VTM_TYPE_HEAD("thermostat"),
    .doc = "wax thermostat: opening follows the sensed temperature with a first-order lag",
    .equations = "tau dx/dt = clamp((T - T_open)/(T_full - T_open), 0, 1) - x, "
                 "x(0) = clamp(s(T(0))); closing = 1 - x. With hysteresis H: tau dx/dt = "
                 "s_h - x while x < s_h = clamp(s(T)), s_c - x while x > s_c = clamp(s(T + H)), "
                 "0 between (a play between T and x), x(0) = s_h(T(0))",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(thermostat),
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
