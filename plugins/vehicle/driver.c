/*
 * driver -- a driver following a speed target: PI on the speed error to an
 * accelerator and a brake pedal (plugin `vehicle`).
 *
 *   e = target - measured                            [m/s]
 *   u = kp e + I + feedforward                       [1] the command
 *   y = clamp(u, -1, 1)
 *   dI/dt = ki e + (y - u) / Tt                      anti-windup (as pi.c)
 *   accel = (y - d)/(1 - d) for y > d, else 0        [0, 1]
 *   brake = (-y - d)/(1 - d) for y < -d, else 0      [0, 1]
 *   I(t0) = -kp e(t0) - feedforward(t0) (the pedals start released)
 *
 * One pedal at a time: a positive command presses the accelerator, a negative
 * one the brake, and within the dead band |u| <= d (`dead_band`) neither.
 * Both pedals are continuous in u (zero at the band's edges); the pieces are
 * exact modes switched at roots u = 1, u = d, u = -d, u = -1 (LOW, BRAKE,
 * DEAD, ACCEL, HIGH), so no step straddles a corner. While the command is
 * held at a pedal's end the tracking term (y - u)/Tt keeps the integral from
 * winding up (Tt defaults to 0.01 s). `feedforward` (optional, in pedal units)
 * adds a known command, such as the road load at the target speed over the
 * full traction force.
 *
 * kp is pedal per m/s of error [s/m], ki pedal per m/s and second [1/m]. For
 * a vehicle of mass m whose full pedal gives F_max, kp F_max / m [1/s] is the
 * bandwidth of the speed loop: kp = 0.5 s/m on 1500 kg and 5 kN is 1.7 rad/s.
 */
#include <math.h>
#include <string.h>

#include "vehicle.h"

enum { P_TARGET, P_MEASURED, P_KP, P_KI, P_DEAD, P_FF, P_TT };
enum { V_ACCEL, V_BRAKE, V_U, V_E, V_I };
enum { M_LOW, M_BRAKE, M_DEAD, M_ACCEL, M_HIGH };

static const vtm_param_desc params[] = {
    {"target", VTM_PARAM_SIGNAL, "m/s", NULL, "target speed (usually a drive cycle input)", NULL},
    {"measured", VTM_PARAM_SIGNAL, "m/s", NULL, "vehicle speed (usually VEHICLE.v)", NULL},
    {"kp", VTM_PARAM_QUANTITY, "s/m", NULL, "proportional gain: pedal per m/s of error", ">= 0"},
    {"ki", VTM_PARAM_QUANTITY, "1/m", NULL, "integral gain: pedal per m/s of error and second",
     ">= 0"},
    {"dead_band", VTM_PARAM_QUANTITY, "1", "0.01",
     "command band -d <= u <= d in which neither pedal is pressed", "[0, 1)"},
    {"feedforward", VTM_PARAM_SIGNAL, "1", "0", "command added to the PI (pedal units)", NULL},
    {"Tt", VTM_PARAM_QUANTITY, "s", "0.01 s", "anti-windup tracking time", "> 0"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"accel", "1", "accelerator pedal [0, 1]"},
    {"brake", "1", "brake pedal [0, 1]"},
    {"u", "1", "command kp e + I + feedforward (before the limits)"},
    {"e", "m/s", "speed error target - measured"},
    {"I", "1", "integral part of the command"},
    {0},
};

typedef struct driver {
    const vtm_signal *target, *measured, *ff;
    double kp, ki, d, Tt;
    vtm_index I, eq;
    int mode;
} driver;

static void error_dual(driver *p, vtm_eval *ev, vtm_dual *e)
{
    vtm_dual r, m;
    api->grad(ev, p->target, &r);
    api->grad(ev, p->measured, &m);
    vtm_dual_lin2(e, 1.0, &r, -1.0, &m);
}

/* u with its gradient. */
static void command(driver *p, vtm_eval *ev, vtm_dual *u)
{
    vtm_dual e, I, f, t;
    error_dual(p, ev, &e);
    vtm_dual_var(&I, api->y(ev)[p->I], p->I);
    api->grad(ev, p->ff, &f);
    vtm_dual_lin2(&t, p->kp, &e, 1.0, &I);
    vtm_dual_lin2(u, 1.0, &t, 1.0, &f);
}

static double command_value(driver *p, vtm_eval *ev)
{
    double e = api->value(ev, p->target) - api->value(ev, p->measured);
    return p->kp * e + api->y(ev)[p->I] + api->value(ev, p->ff);
}

/* The mode of u; a root crossing's direction decides at a located root, a
 * value exactly on an edge keeps the current side. */
static int classify(const driver *p, double u, const int *dir)
{
    const double edge[4] = {1.0, p->d, -p->d, -1.0};
    int above[4];
    for (int k = 0; k < 4; k++) {
        int now_above = p->mode > 3 - k; /* the mode's side of edge k */
        above[k] = dir[k] ? dir[k] > 0 : u > edge[k] ? 1 : u < edge[k] ? 0 : now_above;
    }
    if (above[0])
        return M_HIGH;
    if (above[1])
        return M_ACCEL;
    if (above[2])
        return M_DEAD;
    if (above[3])
        return M_BRAKE;
    return M_LOW;
}

static int setup(vtm_comp *c)
{
    driver *p = api->data(c);
    p->target = api->signal(c, P_TARGET);
    p->measured = api->signal(c, P_MEASURED);
    p->ff = api->signal(c, P_FF);
    p->kp = api->quantity(c, P_KP);
    p->ki = api->quantity(c, P_KI);
    p->d = api->quantity(c, P_DEAD);
    p->Tt = api->quantity(c, P_TT);
    p->I = api->unknown(c, "I", 1);
    p->eq = api->equation(c, "integral");
    api->var_unknown(c, V_I, p->I);
    api->roots(c, 4);
    return 0;
}

static int pattern(vtm_comp *c)
{
    driver *p = api->data(c);
    api->reserve(c, p->eq, p->I);
    api->reserve_signal(c, p->eq, p->target);
    api->reserve_signal(c, p->eq, p->measured);
    api->reserve_signal(c, p->eq, p->ff);
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    driver *p = api->data(c);
    double e = api->value(ev, p->target) - api->value(ev, p->measured);
    y[p->I] = -p->kp * e - api->value(ev, p->ff);
    p->mode = M_DEAD;
    return 0;
}

static double held(const driver *p) { return p->mode == M_HIGH ? 1.0 : -1.0; }

static void residual(vtm_comp *c, vtm_eval *ev)
{
    driver *p = api->data(c);
    double e = api->value(ev, p->target) - api->value(ev, p->measured);
    double F = api->yp(ev)[p->I] - p->ki * e;
    if (p->mode == M_HIGH || p->mode == M_LOW)
        F -= (held(p) - command_value(p, ev)) / p->Tt;
    api->res_add(ev, p->eq, F);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    driver *p = api->data(c);
    vtm_dual e, u;
    error_dual(p, ev, &e);
    api->jac_add(ev, p->eq, p->I, 0, 1.0);
    api->jac_add_dual(ev, p->eq, &e, -p->ki);
    if (p->mode == M_HIGH || p->mode == M_LOW) {
        command(p, ev, &u);
        api->jac_add_dual(ev, p->eq, &u, 1.0 / p->Tt);
    }
}

/* A pedal k u + b held within [0, 1] (its gradient where it is held: none). */
static void pedal(vtm_dual *out, double value, double k, const vtm_dual *u)
{
    if (value <= 0 || value >= 1)
        vtm_dual_const(out, value <= 0 ? 0.0 : 1.0);
    else
        vtm_dual_chain2(out, value, k, u, 0, NULL);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    driver *p = api->data(c);
    vtm_dual u;
    if (var == V_E) {
        error_dual(p, ev, out);
        return;
    }
    command(p, ev, &u);
    if (var == V_U) {
        *out = u;
        return;
    }
    /* V_ACCEL, V_BRAKE */
    /* within its mode a pedal is never below 0 or above 1: a trial point of
     * the root search can lie a little past the mode's edge */
    double k = 1.0 / (1.0 - p->d);
    if (var == V_ACCEL && p->mode == M_ACCEL)
        pedal(out, k * (u.v - p->d), k, &u);
    else if (var == V_BRAKE && p->mode == M_BRAKE)
        pedal(out, k * (-u.v - p->d), -k, &u);
    else
        vtm_dual_const(out, (var == V_ACCEL && p->mode == M_HIGH) ||
                                    (var == V_BRAKE && p->mode == M_LOW)
                                ? 1.0
                                : 0.0);
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    driver *p = api->data(c);
    double u = command_value(p, ev);
    const double edge[4] = {1.0, p->d, -p->d, -1.0};
    for (int k = 0; k < 4; k++)
        g[k] = vtm_veh_tie(u - edge[k], p->mode > 3 - k ? 1 : -1);
}

static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    driver *p = api->data(c);
    return vtm_veh_set_mode(&p->mode, classify(p, command_value(p, ev), dir));
}

const vtm_type vtm_veh_type_driver = {
    .abi_version = VTM_ABI_VERSION,
    .struct_size = sizeof(vtm_type),
    .name = "driver",
    .doc = "driver following a target speed: PI with anti-windup to accelerator and brake "
           "pedals, one at a time with a dead band (plugin)",
    .equations = "e = target - measured; u = kp e + I + feedforward; y = clamp(u, -1, 1); "
                 "dI/dt = ki e + (y - u)/Tt; accel = (y - d)/(1 - d) for y > d; "
                 "brake = (-y - d)/(1 - d) for y < -d; I(0) = -kp e(0) - feedforward(0)",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(driver),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .roots = roots,
    .event = event,
};
