/*
 * pi -- proportional-integral controller with output limits and anti-windup
 * (seed 002 Appendix D6: S2 = ERI + GKP e, dERI/dt = GKI e; FORMAT.md `pi`).
 *
 *   e = setpoint - measured   (action: direct: the output rises when the
 *                              measured value is below the setpoint, a heater)
 *   e = measured - setpoint   (action: reverse: a fan or valve cooling it)
 *   u = kp e + I,   y = clamp(u, lo, hi)
 *   dI/dt = ki e + (y - u) / Tt
 *   I(t0) = clamp(y0, lo, hi) - kp e(t0), so that y(t0) = clamp(y0)
 *   (e(t0) is read from the initial values; if measured is algebraic, a
 *   flow or a pressure, that is the guess before the solver makes the start
 *   consistent)
 *
 * kp [output per error], ki [output per error and second], the limits and y0
 * are in the output's unit (the unit of whatever reads y: a fan speed in
 * rad/s, an opening in 1); e is in the unit of `measured`. Without `limits`
 * y = u and it is a plain PI controller. Unknown: I (differential), the
 * integral part.
 *
 * Anti-windup: while the output is held at a limit, the tracking term
 * (y - u)/Tt holds the integral so that u stays within Tt (ki e + kp de/dt)
 * of the limit: the integrator stops winding up, and the output leaves the
 * limit as soon as the error turns round. (Stopping the integrator outright,
 * dI/dt = 0, makes a saturated loop chatter: held, u = kp e + I falls back
 * inside as the error shrinks; released, the integral drives it out again.
 * Tracking is its limit without the chattering: the right-hand side is
 * continuous across the limit.) Tt defaults to the integral time kp/ki
 * (0.01 s without an integral part): held at a limit, the integral part then
 * settles at the limit itself (u - y = Tt ki e = kp e: I = y), so the output
 * leaves the limit when the error turns round, and the margin kp e by which u
 * stands beyond the limit is the proportional part's own, larger than kp
 * times the solver's noise on the error whatever the gains. A short Tt
 * (0.01 s was the default) leaves a margin Tt ki e that kp times the noise
 * crosses back and forth: an event storm (seed 002's fan controllers at a
 * limit, KP 120 rpm/K, KI 2 rpm/(K s), at rtol 1e-5).
 *
 * Modes (exact, switched at roots): FREE (lo <= u <= hi, y = u), HIGH
 * (u > hi, y = hi), LOW (u < lo, y = lo); roots g0 = u - hi, g1 = u - lo.
 */
#include "comp.h"

enum { P_MEASURED, P_SETPOINT, P_KP, P_KI, P_LIMITS, P_ACTION, P_Y0, P_TT };
enum { V_Y, V_E, V_I };
enum { M_FREE, M_HIGH, M_LOW };

static const vtm_param_desc params[] = {
    {"measured", VTM_PARAM_SIGNAL, "*", NULL, "the controlled quantity (usually a reference)", NULL},
    {"setpoint", VTM_PARAM_SIGNAL, "*", NULL, "its target, in the same unit", NULL},
    {"kp", VTM_PARAM_QUANTITY, "*", NULL, "proportional gain: output per unit of error", NULL},
    {"ki", VTM_PARAM_QUANTITY, "*", NULL,
     "integral gain: output per unit of error and second (1/s)", NULL},
    {"limits", VTM_PARAM_LIMITS, "*", "",
     "output limits [lo, hi]; the integrator stops winding up while the output is held at one",
     NULL},
    {"action", VTM_PARAM_CHOICE, NULL, "direct",
     "direct: e = setpoint - measured; reverse: e = measured - setpoint", "direct|reverse"},
    {"y0", VTM_PARAM_QUANTITY, "*", "0", "initial output (clamped to the limits)", NULL},
    {"Tt", VTM_PARAM_QUANTITY, "s", "",
     "anti-windup tracking time: dI/dt = ki e + (y - u)/Tt (default: the integral time "
     "|kp/ki|, so that the integral part holds at the limit; 0.01 s when kp or ki is 0)",
     "> 0"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"y", "*", "output clamp(kp e + I, lo, hi), in the unit of what it drives"},
    {"e", "*", "error, in the unit of measured"},
    {"I", "*", "integral part of the output"},
    {0},
};

typedef struct pi {
    const vtm_signal *measured, *setpoint;
    double kp, ki, lo, hi, y0, Tt;
    int limited, reverse, Tt_default; /* Tt_default: Tt = |kp/ki| (not given) */
    vtm_index I, eq;
    int mode;
} pi;


static void error_dual(pi *p, vtm_eval *ev, vtm_dual *e)
{
    vtm_dual r, m;
    api->grad(ev, p->setpoint, &r);
    api->grad(ev, p->measured, &m);
    if (p->reverse)
        vtm_dual_lin2(e, 1.0, &m, -1.0, &r);
    else
        vtm_dual_lin2(e, 1.0, &r, -1.0, &m);
}

static double error_value(pi *p, vtm_eval *ev)
{
    double r = api->value(ev, p->setpoint), m = api->value(ev, p->measured);
    return p->reverse ? m - r : r - m;
}

/* The mode for u; where a root crossed its direction decides, and a value
 * exactly at a limit keeps the current side. */
static int classify(const pi *p, double u, const int *dir)
{
    if (!p->limited)
        return M_FREE;
    int s0 = dir && dir[0] ? dir[0] : u > p->hi ? 1 : u < p->hi ? -1 : (p->mode == M_HIGH ? 1 : -1);
    int s1 = dir && dir[1] ? dir[1] : u > p->lo ? 1 : u < p->lo ? -1 : (p->mode == M_LOW ? -1 : 1);
    return s0 > 0 ? M_HIGH : s1 < 0 ? M_LOW : M_FREE;
}

static int setup(vtm_comp *c)
{
    pi *p = api->data(c);
    p->measured = api->signal(c, P_MEASURED);
    p->setpoint = api->signal(c, P_SETPOINT);
    p->kp = api->quantity(c, P_KP);
    p->ki = api->quantity(c, P_KI);
    p->y0 = api->quantity(c, P_Y0);
    p->Tt_default = !api->given(c, P_TT) && p->kp != 0 && p->ki != 0;
    p->Tt = api->given(c, P_TT) ? api->quantity(c, P_TT)
            : p->Tt_default ? fabs(p->kp / p->ki) : 0.01;
    p->reverse = api->flag(c, P_ACTION) == 1;
    p->limited = api->given(c, P_LIMITS);
    if (p->limited)
        api->limits(c, P_LIMITS, &p->lo, &p->hi);
    /* kp, ki, y0 and the limits are finite, Tt > 0 and lo <= hi: the core
     * checked them against the descriptor */
    p->I = api->unknown(c, "I", 1);
    p->eq = api->equation(c, "integral");
    api->var_unknown(c, V_I, p->I);
    if (p->limited)
        api->roots(c, 2);
    return 0;
}

static int pattern(vtm_comp *c)
{
    pi *p = api->data(c);
    api->reserve(c, p->eq, p->I);
    api->reserve_signal(c, p->eq, p->measured);
    api->reserve_signal(c, p->eq, p->setpoint);
    api->var_unit(c, V_E, api->signal_unit(p->measured));
    /* the setpoint measures what the measured value measures */
    api->require_unit(c, p->setpoint, NULL, p->measured, "setpoint (in the unit of measured)");
    /* the output's unit, from the limits or y0 as written ("[0 rpm, 3000 rpm]") */
    const char *yu = api->given(c, P_LIMITS) ? api->quantity_unit(c, P_LIMITS) : "1";
    if (!strcmp(yu, "1"))
        yu = api->quantity_unit(c, P_Y0);
    api->var_unit(c, V_Y, yu);
    api->var_unit(c, V_I, yu);
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    pi *p = api->data(c);
    double e = error_value(p, ev), y0 = p->y0;
    if (p->limited)
        y0 = fmin(fmax(y0, p->lo), p->hi);
    y[p->I] = y0 - p->kp * e;
    /* u(t0) = y0 is within the limits; at a limit it starts on the inside */
    p->mode = M_FREE;
    return 0;
}

/* The held output of a saturated mode. */
static double held(const pi *p) { return p->mode == M_HIGH ? p->hi : p->lo; }

/* F = I' - ki e - (y - u)/Tt; in FREE y = u. */
static void residual(vtm_comp *c, vtm_eval *ev)
{
    pi *p = api->data(c);
    double e = error_value(p, ev), I = api->y(ev)[p->I], Ip = api->yp(ev)[p->I];
    double F = Ip - p->ki * e;
    if (p->mode != M_FREE)
        F -= (held(p) - (p->kp * e + I)) / p->Tt;
    api->res_add(ev, p->eq, F);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    pi *p = api->data(c);
    vtm_dual e;
    error_dual(p, ev, &e);
    double de = -p->ki, dI = 0;
    if (p->mode != M_FREE) {
        de += p->kp / p->Tt;
        dI = 1.0 / p->Tt;
    }
    api->jac_add(ev, p->eq, p->I, dI, 1.0);
    api->jac_add_dual(ev, p->eq, &e, de);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    pi *p = api->data(c);
    if (var == V_E) {
        error_dual(p, ev, out);
        return;
    }
    /* V_Y */
    if (p->mode != M_FREE) {
        vtm_dual_const(out, held(p));
        return;
    }
    vtm_dual e, I;
    error_dual(p, ev, &e);
    vtm_dual_var(&I, api->y(ev)[p->I], p->I);
    vtm_dual_lin2(out, p->kp, &e, 1.0, &I);
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    pi *p = api->data(c);
    double u = p->kp * error_value(p, ev) + api->y(ev)[p->I];
    g[0] = vtm__tie(u - p->hi, p->mode == M_HIGH ? 1 : -1);
    g[1] = vtm__tie(u - p->lo, p->mode == M_LOW ? -1 : 1);
}

/* At a located root, and also with no root crossed (every dir[k] = 0): then
 * the mode is checked against the values (ties keep the current side). */
static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    pi *p = api->data(c);
    double u = p->kp * error_value(p, ev) + api->y(ev)[p->I];
    int m = classify(p, u, dir);
    return vtm__set_mode(&p->mode, m);
}

/* F = I' - ki e - [saturated] (held - (kp e + I))/Tt: dF/dki = -e,
 * dF/dkp = [saturated] e/Tt; with the default Tt = |kp/ki| also, saturated,
 * d(1/Tt)/dkp = -1/(Tt kp) and d(1/Tt)/dki = 1/(Tt ki) times -(held - u);
 * y = kp e + I (free): dy/dkp = e; I(0) = y0 - kp e(0): dI0/dkp = -e(0). */
static int sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    pi *p = api->data(c);
    if (rq->param != P_KP && rq->param != P_KI)
        return -1;
    if (rq->what == VTM_SENS_QUERY)
        return 0;
    double e = error_value(p, ev);
    if (rq->what == VTM_SENS_RESIDUAL) {
        double gap = p->mode != M_FREE ? held(p) - (p->kp * e + api->y(ev)[p->I]) : 0;
        double ds = !p->Tt_default ? 0 /* d(1/Tt)/dk */
                    : rq->param == P_KI ? 1.0 / (p->Tt * p->ki) : -1.0 / (p->Tt * p->kp);
        if (rq->param == P_KI)
            api->jac_add(ev, p->eq, rq->col, -e - gap * ds, 0);
        else if (p->mode != M_FREE)
            api->jac_add(ev, p->eq, rq->col, e / p->Tt - gap * ds, 0);
    } else if (rq->what == VTM_SENS_DERIVED) {
        if (rq->var == V_Y && rq->param == P_KP && p->mode == M_FREE)
            vtm_dual_add(rq->out, rq->col, e);
    } else if (rq->what == VTM_SENS_INIT && rq->param == P_KP) {
        rq->dy0[p->I] = -e;
    }
    return 0;
}

const vtm_type vtm__type_pi = {
    VTM_TYPE_HEAD("pi"),
    .doc = "PI controller with output limits and anti-windup (the integrator stops winding up at a limit)",
    .equations = "e = setpoint - measured (reverse: measured - setpoint); u = kp e + I; "
                 "y = clamp(u, lo, hi); dI/dt = ki e + (y - u)/Tt; I(0) = y0 - kp e(0)",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(pi),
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
