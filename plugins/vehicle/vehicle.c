/*
 * vehicle -- longitudinal dynamics of a road vehicle (plugin `vehicle`).
 *
 *   (m + m_rot) dv/dt = F_t - F_aero - F_grade - F_fric           [N]
 *   dx/dt = v,   dz/dt = v sin(a)                                 [m/s]
 *   wheel_speed = v / wheel_radius (an algebraic unknown)         [rad/s]
 *
 *   F_t     = force + torque / wheel_radius      traction at the wheels
 *   F_aero  = rho_air/2 CdA |v + w| (v + w)      w: headwind (positive against);
 *             |u| u exact outside |u| < 0.5 m/s, C2 through still air (abs_square)
 *   F_grade = m g sin(a)
 *   F_fric  = (F_brake + Crr m g cos(a)) sign(v) while moving; at rest the
 *             static friction takes whatever holds the vehicle, up to
 *             F_brake + Crr m g cos(a) (Coulomb friction, stick and slip)
 *
 * x is the distance travelled along the road, z the elevation. The slope
 * comes from `grade` (rise over run g: sin a = g / sqrt(1 + g^2)) or from a
 * `road` table of elevation against distance along the road. The table is
 * linear between its points, so its own derivative is piecewise constant and
 * the grade force would jump wherever x passes a point (the integrator would
 * step across each jump, or fail there). The slope is taken instead as the
 * centred difference over a window L (`road_window`, default 10 m):
 *
 *   sin a(x) = (z_road(x + L/2) - z_road(x - L/2)) / L
 *
 * which is continuous in x (piecewise linear: the grade changes over L
 * instead of at once; at 30 m/s over a third of a second). It is the slope of
 * the road averaged over L, so it equals the table's slope along every
 * segment longer than L. The elevation z is a state, dz/dt = v sin a, so the
 * potential energy m g z changes exactly by the grade force's work (the
 * energy balance closes to the solver tolerance); z starts at z_road(x0) and
 * follows the window average of the table (within the table's change over
 * L/2 of it).
 *
 * Rest: the vehicle does not creep. Friction is exact in three modes switched
 * at roots, no regularised sign:
 *   FWD    v > 0:  F_fric = +(F_brake + F_roll)
 *   BWD    v < 0:  F_fric = -(F_brake + F_roll)
 *   STUCK  v = 0:  the static friction balances the net force F_n = F_t -
 *          F_aero - F_grade as long as |F_n| <= F_brake + F_roll; the equation
 *          is (m + m_rot) (dv/dt + v / hold_tau) = 0, which holds v at 0: the
 *          speed left at the located stop decays with hold_tau instead of
 *          staying (far below the tolerances it is noise the corrector does
 *          not resolve: |v| < 2e-11 m/s at every stop of models/vehicle_udds).
 * Roots: g0 = v (FWD, BWD: the vehicle stops), g1 = F_n - F_c and g2 = F_n +
 * F_c (STUCK: it breaks away forward or backward), F_c = F_brake + F_roll.
 * A moving mode kept by the forces at its stop is past it (v on the other
 * side of 0 by the corrector's noise): it stops where its net force turns,
 * g1 (FWD) or g2 (BWD), or moves on once v is back on its side (event).
 * A vehicle braked on a hill stays at x to the solver's round-off, and one
 * whose brake is released rolls back when m g sin a > Crr m g cos a.
 * A smooth sign tanh(v / v_s) instead would let a braked vehicle creep down
 * a hill at v = v_s atanh(F_grade / F_c).
 *
 * Energy: stored = (m + m_rot) v^2 / 2 + m g z; traction work F_t v is
 * work_in (row NAME); brake, rolling and aero dissipation F v are heat_out
 * (rows NAME.brake, NAME.rolling, NAME.aero; at rest the holding force is
 * booked under brake). A tailwind faster than the vehicle pushes it: the aero
 * row is then negative (the wind does work on the vehicle).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "vehicle.h"

#define AIR_SMALL 0.5 /* [m/s] air speed below which |u| u is a polynomial (abs_square) */

enum {
    P_MASS, P_MROT, P_CRR, P_CDA, P_RHO, P_WIND, P_ROAD, P_WINDOW, P_GRADE, P_FORCE,
    P_TORQUE, P_RWHEEL, P_BRAKE, P_V0, P_X0, P_HOLD, P_GRAVITY
};
enum {
    V_V, V_X, V_A, V_GRADE, V_ELEV, V_FROLL, V_FAERO, V_FGRADE, V_PTRAC, V_PBRAKE,
    V_FTRAC, V_FBRAKE, V_WSPEED, V_MOVING
};
enum { M_STUCK, M_FWD, M_BWD };

static const vtm_param_desc params[] = {
    {"mass", VTM_PARAM_QUANTITY, "kg", NULL, "vehicle mass (gravity, rolling, inertia)", "> 0"},
    {"m_rot", VTM_PARAM_QUANTITY, "kg", "0 kg",
     "equivalent mass of the rotating parts (inertia only): kinetic energy (m + m_rot) v^2/2", ">= 0"},
    {"Crr", VTM_PARAM_QUANTITY, "1", NULL, "rolling resistance coefficient", ">= 0"},
    {"CdA", VTM_PARAM_QUANTITY, "m^2", NULL, "drag coefficient times frontal area", ">= 0"},
    {"rho_air", VTM_PARAM_QUANTITY, "kg/m^3", "1.2 kg/m^3", "air density", "> 0"},
    {"wind", VTM_PARAM_SIGNAL, "m/s", "0 m/s", "wind speed, headwind positive", NULL},
    {"road", VTM_PARAM_TABLE, NULL, "",
     "elevation [m] against distance along the road [m] (instead of grade)", NULL},
    {"road_window", VTM_PARAM_QUANTITY, "m", "10 m",
     "length over which the road table's slope is taken (centred difference)", "> 0"},
    {"grade", VTM_PARAM_SIGNAL, "1", "0", "road grade, rise over run (instead of road)", NULL},
    {"force", VTM_PARAM_SIGNAL, "N", "0 N", "traction force at the wheels", NULL},
    {"torque", VTM_PARAM_SIGNAL, "N*m", "0 N*m",
     "traction torque at the wheels (adds torque / wheel_radius to force)", NULL},
    {"wheel_radius", VTM_PARAM_QUANTITY, "m", "", "rolling radius (for torque and wheel_speed)",
     "> 0"},
    {"brake_force", VTM_PARAM_SIGNAL, "N", "0 N",
     "friction brake force (magnitude; a negative value counts as 0)", NULL},
    {"v0", VTM_PARAM_QUANTITY, "m/s", "0 m/s", "initial speed", NULL},
    {"x0", VTM_PARAM_QUANTITY, "m", "0 m", "initial position along the road", NULL},
    {"hold_tau", VTM_PARAM_QUANTITY, "s", "0.1 s",
     "at rest, the time in which a residual speed left by the located stop decays", "> 0"},
    {"g", VTM_PARAM_QUANTITY, "m/s^2", "9.80665 m/s^2", "gravitational acceleration", "> 0"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"v", "m/s", "speed"},
    {"x", "m", "distance travelled along the road"},
    {"a", "m/s^2", "acceleration dv/dt"},
    {"grade", "1", "road grade, rise over run, tan(a)"},
    {"elevation", "m", "elevation z (dz/dt = v sin a)"},
    {"F_roll", "N", "rolling resistance (signed: opposes the motion; 0 at rest)"},
    {"F_aero", "N", "aerodynamic drag rho/2 CdA abs(v + w) (v + w)"},
    {"F_grade", "N", "grade force m g sin(a)"},
    {"P_traction", "W", "traction power F_t v"},
    {"P_brake", "W", "power dissipated by the brakes (at rest: by the holding force)"},
    {"F_traction", "N", "traction force F_t"},
    {"F_brake", "N", "brake force applied (signed: opposes the motion; at rest the holding force)"},
    {"wheel_speed", "rad/s", "wheel speed v / wheel_radius"},
    {"moving", "1", "friction mode: 1 forward, -1 backward, 0 at rest"},
    {0},
};

typedef struct vehicle {
    double m, m_rot, Crr, CdA, rho, L, v0, x0, tau, g, r; /* SI; r = 0: no wheel radius */
    const vtm_signal *wind, *grade, *force, *torque, *brake;
    const vtm_table *road;
    vtm_index v, x, z, eq_v, eq_x, eq_z;
    vtm_index ww, eq_w; /* wheel speed (algebraic, with wheel_radius), its equation */
    vtm_index acc_trac, acc_brake, acc_roll, acc_aero;
    int mode;
    int past; /* FWD at v < 0 or BWD at v > 0, kept by the forces at its stop (event) */
} vehicle;

/* The forces at the evaluation point, with gradients. */
typedef struct forces {
    vtm_dual v, s, Ft, Fa, Fg, Fb, Fr; /* speed, sin a, traction, aero, grade, brake, roll (>= 0) */
    vtm_dual Fn, Fc;                   /* net driving force, friction capacity */
} forces;

/* |u| u, exact for |u| >= du and the odd quintic that meets it with two
 * derivatives at +-du within (u = v + w, still air at u = 0, where |u| u has
 * no second derivative and a central difference across it is off by half its
 * step); *d its derivative. Within the band the drag is below rho/2 CdA du^2
 * (0.1 N for 0.7 m^2). */
static double abs_square(double u, double *d)
{
    double t = u / AIR_SMALL;
    if (fabs(t) >= 1) {
        *d = 2 * fabs(u);
        return fabs(u) * u;
    }
    double t2 = t * t;
    *d = AIR_SMALL * (0.375 + t2 * (2.25 - 0.625 * t2));
    return AIR_SMALL * AIR_SMALL * t * (0.375 + t2 * (0.75 - 0.125 * t2));
}

/* sin a with its gradient. */
static void slope(vehicle *w, vtm_eval *ev, vtm_dual *s)
{
    if (w->road) {
        const double *y = api->y(ev);
        double x = y[w->x], zp, zm, dp, dm;
        zp = api->table_eval(w->road, x + 0.5 * w->L, 0, &dp, NULL);
        zm = api->table_eval(w->road, x - 0.5 * w->L, 0, &dm, NULL);
        api->table_check(ev, w->road, x + 0.5 * w->L, 0);
        api->table_check(ev, w->road, x - 0.5 * w->L, 0);
        vtm_dual_var(s, (zp - zm) / w->L, w->x);
        if (s->n)
            s->d[0] = (dp - dm) / w->L;
    } else {
        vtm_dual g;
        api->grad(ev, w->grade, &g);
        double q = 1.0 + g.v * g.v;
        vtm_dual_chain2(s, g.v / sqrt(q), 1.0 / (q * sqrt(q)), &g, 0, NULL);
    }
    if (!(fabs(s->v) < 1.0))
        api->invalid(ev, "the road's slope %g is not below 1 (vertical)", s->v);
}

static void eval_forces(vehicle *w, vtm_eval *ev, forces *f)
{
    vtm_dual wind, tq;
    const double *y = api->y(ev);
    vtm_dual_var(&f->v, y[w->v], w->v);
    slope(w, ev, &f->s);
    api->grad(ev, w->force, &f->Ft);
    if (w->torque) {
        api->grad(ev, w->torque, &tq);
        vtm_dual t = f->Ft;
        vtm_dual_lin2(&f->Ft, 1.0, &t, 1.0 / w->r, &tq);
    }
    api->grad(ev, w->wind, &wind);
    vtm_dual vr;
    vtm_dual_lin2(&vr, 1.0, &f->v, 1.0, &wind);
    double k = 0.5 * w->rho * w->CdA, dq, q = abs_square(vr.v, &dq);
    vtm_dual_chain2(&f->Fa, k * q, k * dq, &vr, 0, NULL);
    vtm_dual_chain2(&f->Fg, w->m * w->g * f->s.v, w->m * w->g, &f->s, 0, NULL);
    double c = sqrt(1.0 - f->s.v * f->s.v), N = w->m * w->g;
    vtm_dual_chain2(&f->Fr, w->Crr * N * c, -w->Crr * N * f->s.v / c, &f->s, 0, NULL);
    api->grad(ev, w->brake, &f->Fb);
    if (f->Fb.v < 0) /* a pedal a rounding error below zero, or a trial point past its root */
        vtm_dual_const(&f->Fb, 0);
    vtm_dual t1;
    vtm_dual_lin2(&t1, 1.0, &f->Ft, -1.0, &f->Fa);
    vtm_dual_lin2(&f->Fn, 1.0, &t1, -1.0, &f->Fg);
    vtm_dual_lin2(&f->Fc, 1.0, &f->Fb, 1.0, &f->Fr);
}

/* The friction force applied (opposing the motion), with its gradient. At
 * rest: the holding force F_n + (m + m_rot) v / tau. */
static void friction(vehicle *w, const forces *f, vtm_dual *out)
{
    if (w->mode == M_FWD)
        *out = f->Fc;
    else if (w->mode == M_BWD)
        vtm_dual_lin2(out, -1.0, &f->Fc, 0.0, &f->Fc);
    else
        vtm_dual_lin2(out, 1.0, &f->Fn, (w->m + w->m_rot) / w->tau, &f->v);
}

/* The brake's and the tyres' parts of the applied friction. */
static void friction_parts(vehicle *w, const forces *f, vtm_dual *brake, vtm_dual *roll)
{
    double sg = w->mode == M_FWD ? 1.0 : w->mode == M_BWD ? -1.0 : 0.0;
    if (w->mode == M_STUCK) {
        friction(w, f, brake);
        vtm_dual_const(roll, 0);
        return;
    }
    vtm_dual_lin2(brake, sg, &f->Fb, 0.0, &f->Fb);
    vtm_dual_lin2(roll, sg, &f->Fr, 0.0, &f->Fr);
}

static int setup(vtm_comp *c)
{
    vehicle *w = api->data(c);
    w->m = api->quantity(c, P_MASS);
    w->m_rot = api->quantity(c, P_MROT);
    w->Crr = api->quantity(c, P_CRR);
    w->CdA = api->quantity(c, P_CDA);
    w->rho = api->quantity(c, P_RHO);
    w->L = api->quantity(c, P_WINDOW);
    w->v0 = api->quantity(c, P_V0);
    w->x0 = api->quantity(c, P_X0);
    w->tau = api->quantity(c, P_HOLD);
    w->g = api->quantity(c, P_GRAVITY);
    w->r = api->given(c, P_RWHEEL) ? api->quantity(c, P_RWHEEL) : 0;
    w->wind = api->signal(c, P_WIND);
    w->force = api->signal(c, P_FORCE);
    w->brake = api->signal(c, P_BRAKE);
    w->torque = api->given(c, P_TORQUE) ? api->signal(c, P_TORQUE) : NULL;
    if (w->torque && !w->r)
        return api->error(c, P_TORQUE, "a traction torque needs wheel_radius");
    w->road = NULL;
    if (api->given(c, P_ROAD)) {
        if (api->given(c, P_GRADE))
            return api->error(c, P_GRADE, "give either road (a table) or grade, not both");
        w->road = api->table(c, P_ROAD);
        if (api->table_dims(w->road) != 1)
            return api->error(c, P_ROAD, "road is a 1-D table: elevation against distance");
        if (strcmp(api->table_axis_unit(w->road, 0), "m") || strcmp(api->table_unit(w->road), "m"))
            return api->error(c, P_ROAD,
                              "road is elevation [m] against distance [m], but this table "
                              "gives %s against %s",
                              api->table_unit(w->road), api->table_axis_unit(w->road, 0));
    }
    w->grade = api->signal(c, P_GRADE);
    w->v = api->unknown(c, "v", 1);
    w->x = api->unknown(c, "x", 1);
    w->z = api->unknown(c, "elevation", 1);
    w->eq_v = api->equation(c, "momentum");
    w->eq_x = api->equation(c, "distance");
    w->eq_z = api->equation(c, "elevation");
    api->var_unknown(c, V_V, w->v);
    api->var_unknown(c, V_X, w->x);
    api->var_unknown(c, V_ELEV, w->z);
    /* the wheel speed is an unknown, ww = v / r: a final drive reads it and
     * the vehicle reads the final drive's torque; a derived wheel speed would
     * make the two depend on each other (an algebraic loop to the core) */
    w->ww = w->eq_w = -1;
    if (w->r) {
        w->ww = api->unknown(c, "wheel_speed", 0);
        w->eq_w = api->equation(c, "wheel_speed");
        api->var_unknown(c, V_WSPEED, w->ww);
    }
    api->roots(c, 3);
    char row[256];
    const char *nm = api->name(c);
    w->acc_trac = api->account(c, VTM_WORK_IN, NULL);
    snprintf(row, sizeof row, "%s.brake", nm);
    w->acc_brake = api->account(c, VTM_HEAT_OUT, row);
    snprintf(row, sizeof row, "%s.rolling", nm);
    w->acc_roll = api->account(c, VTM_HEAT_OUT, row);
    snprintf(row, sizeof row, "%s.aero", nm);
    w->acc_aero = api->account(c, VTM_HEAT_OUT, row);
    return 0;
}

static int pattern(vtm_comp *c)
{
    vehicle *w = api->data(c);
    const vtm_signal *sig[] = {w->force, w->torque, w->wind, w->brake, w->road ? NULL : w->grade};
    api->reserve(c, w->eq_v, w->v);
    api->reserve(c, w->eq_x, w->x);
    api->reserve(c, w->eq_x, w->v);
    api->reserve(c, w->eq_z, w->z);
    api->reserve(c, w->eq_z, w->v);
    api->reserve(c, w->eq_w, w->ww);
    api->reserve(c, w->eq_w, w->v);
    if (w->road) {
        api->reserve(c, w->eq_v, w->x);
        api->reserve(c, w->eq_z, w->x);
    } else {
        api->reserve_signal(c, w->eq_z, w->grade);
    }
    for (size_t i = 0; i < sizeof sig / sizeof sig[0]; i++)
        if (sig[i])
            api->reserve_signal(c, w->eq_v, sig[i]);
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    vehicle *w = api->data(c);
    y[w->v] = w->v0;
    y[w->x] = w->x0;
    y[w->z] = w->road ? api->table_eval(w->road, w->x0, 0, NULL, NULL) : 0.0;
    if (w->ww >= 0)
        y[w->ww] = w->v0 / w->r;
    /* at rest the start is stuck until the forces say otherwise (the core
     * calls event with no root crossed after the consistent start) */
    w->mode = w->v0 > 0 ? M_FWD : w->v0 < 0 ? M_BWD : M_STUCK;
    w->past = 0;
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    vehicle *w = api->data(c);
    const double *y = api->y(ev), *yp = api->yp(ev);
    forces f;
    vtm_dual ff, fb, fr;
    eval_forces(w, ev, &f);
    friction(w, &f, &ff);
    double me = w->m + w->m_rot, v = y[w->v];
    api->res_add(ev, w->eq_v, me * yp[w->v] - (f.Fn.v - ff.v));
    api->res_add(ev, w->eq_x, yp[w->x] - v);
    api->res_add(ev, w->eq_z, yp[w->z] - v * f.s.v);
    if (w->ww >= 0)
        api->res_add(ev, w->eq_w, y[w->ww] - v / w->r);
    friction_parts(w, &f, &fb, &fr);
    api->account_add(ev, w->acc_trac, f.Ft.v * v);
    api->account_add(ev, w->acc_brake, fb.v * v);
    api->account_add(ev, w->acc_roll, fr.v * v);
    api->account_add(ev, w->acc_aero, f.Fa.v * v);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    vehicle *w = api->data(c);
    const double *y = api->y(ev);
    forces f;
    vtm_dual ff;
    eval_forces(w, ev, &f);
    friction(w, &f, &ff);
    double me = w->m + w->m_rot, v = y[w->v];
    api->jac_add(ev, w->eq_v, w->v, 0, me);
    api->jac_add_dual(ev, w->eq_v, &f.Fn, -1.0);
    api->jac_add_dual(ev, w->eq_v, &ff, 1.0);
    api->jac_add(ev, w->eq_x, w->x, 0, 1.0);
    api->jac_add(ev, w->eq_x, w->v, -1.0, 0);
    api->jac_add(ev, w->eq_z, w->z, 0, 1.0);
    api->jac_add(ev, w->eq_z, w->v, -f.s.v, 0);
    api->jac_add_dual(ev, w->eq_z, &f.s, -v);
    if (w->ww >= 0) {
        api->jac_add(ev, w->eq_w, w->ww, 1.0, 0);
        api->jac_add(ev, w->eq_w, w->v, -1.0 / w->r, 0);
    }
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    vehicle *w = api->data(c);
    forces f;
    vtm_dual t, fb, fr;
    eval_forces(w, ev, &f);
    switch (var) {
    case V_A:
        friction(w, &f, &t);
        vtm_dual_lin2(out, 1.0 / (w->m + w->m_rot), &f.Fn, -1.0 / (w->m + w->m_rot), &t);
        break;
    case V_GRADE: {
        double s = f.s.v, c2 = 1.0 - s * s;
        vtm_dual_chain2(out, s / sqrt(c2), 1.0 / (c2 * sqrt(c2)), &f.s, 0, NULL);
        break;
    }
    case V_FROLL:
        friction_parts(w, &f, &fb, out);
        break;
    case V_FBRAKE:
        friction_parts(w, &f, out, &fr);
        break;
    case V_FAERO:
        *out = f.Fa;
        break;
    case V_FGRADE:
        *out = f.Fg;
        break;
    case V_FTRAC:
        *out = f.Ft;
        break;
    case V_PTRAC:
        vtm_dual_mul(out, &f.Ft, &f.v);
        break;
    case V_PBRAKE:
        friction_parts(w, &f, &fb, &fr);
        vtm_dual_mul(out, &fb, &f.v);
        break;
    case V_WSPEED:
        if (!w->r) {
            api->invalid(ev, "wheel_speed needs wheel_radius");
            vtm_dual_const(out, 0);
            break;
        }
        vtm_dual_lin2(out, 1.0 / w->r, &f.v, 0.0, &f.v);
        break;
    case V_MOVING:
        vtm_dual_const(out, w->mode == M_FWD ? 1 : w->mode == M_BWD ? -1 : 0);
        break;
    default:
        vtm_dual_const(out, 0);
    }
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    vehicle *w = api->data(c);
    forces f;
    eval_forces(w, ev, &f);
    double v = api->y(ev)[w->v];
    /* only the mode's own roots move; the others are held away from zero */
    g[0] = g[1] = g[2] = 1.0;
    if (w->mode == M_FWD) {
        g[0] = vtm_veh_tie(v, 1);
        if (w->past) /* past its stop: it stops when the net force turns */
            g[1] = vtm_veh_tie(f.Fn.v - f.Fc.v, 1);
    } else if (w->mode == M_BWD) {
        g[0] = vtm_veh_tie(v, -1);
        if (w->past)
            g[2] = vtm_veh_tie(f.Fn.v + f.Fc.v, -1);
    } else {
        g[1] = vtm_veh_tie(f.Fn.v - f.Fc.v, -1);
        g[2] = vtm_veh_tie(f.Fn.v + f.Fc.v, 1);
    }
}

/* The mode after a located root, or after a consistent start (dir all 0):
 * a moving vehicle that reached v = 0 sticks unless the net force exceeds
 * the friction; a stuck one breaks away when the net force exceeds it. */
static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    vehicle *w = api->data(c);
    forces f;
    eval_forces(w, ev, &f);
    double v = api->y(ev)[w->v], Fn = f.Fn.v, Fc = f.Fc.v;
    int m = w->mode;
    /* back on the mode's side of v = 0: no longer past its stop */
    if ((w->mode == M_FWD && (dir[0] > 0 || v > 0)) || (w->mode == M_BWD && (dir[0] < 0 || v < 0)))
        w->past = 0;
    int stop_fwd = w->mode == M_FWD && (dir[0] < 0 || (!dir[0] && v < 0) ||
                                        (w->past && (dir[1] < 0 || (!dir[1] && Fn <= Fc))));
    int stop_bwd = w->mode == M_BWD && (dir[0] > 0 || (!dir[0] && v > 0) ||
                                        (w->past && (dir[2] > 0 || (!dir[2] && Fn >= -Fc))));
    if (stop_fwd || stop_bwd)
        m = Fn > Fc ? M_FWD : Fn < -Fc ? M_BWD : M_STUCK;
    else if (w->mode == M_STUCK) {
        if (dir[1] > 0 || (!dir[1] && Fn > Fc))
            m = M_FWD;
        else if (dir[2] < 0 || (!dir[2] && Fn < -Fc))
            m = M_BWD;
    }
    /* A moving mode kept at its stop (the net force beyond the friction the
     * way it moves, so dv/dt has the mode's sign and v cannot have crossed 0:
     * the crossing is the corrector's noise, v is 0 to the tolerances) is
     * past its stop: v and the mode disagree in sign while v creeps back to 0
     * (a PI driver holding the vehicle on a hill: v ~ 1e-10 m/s for tens of
     * seconds), and the stop that follows does not cross v = 0 again. It is
     * seen where the net force turns instead (M dv/dt = Fn -+ Fc crosses 0).
     * Without: models/vehicle_nrel2vail drove off at 54.05 s still BWD, its
     * friction 2 x 132 N forward, until a restart at 60.6 s (0.49 km/h off at
     * 70.9 s; tests/vehicle_stop_kept.sh). */
    if (m == w->mode && (stop_fwd || stop_bwd))
        w->past = 1;
    else if (m != w->mode)
        w->past = 0;
    return vtm_veh_set_mode(&w->mode, m);
}

static double stored(vtm_comp *c, vtm_eval *ev)
{
    vehicle *w = api->data(c);
    const double *y = api->y(ev);
    double v = y[w->v];
    return 0.5 * (w->m + w->m_rot) * v * v + w->m * w->g * y[w->z];
}

/* Parameter sensitivities (calibrating mass, m_rot, Crr, CdA or rho_air on a
 * coast-down, say): the partials of the forces in p, then of the momentum
 * residual F = me v' - F_n + F_fric and of the derived forces. */
static int sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    vehicle *w = api->data(c);
    int p = rq->param;
    /* not v0 or x0: at rest a changed v0 changes the starting mode */
    if (p != P_MASS && p != P_MROT && p != P_CRR && p != P_CDA && p != P_RHO)
        return -1;
    if (rq->what == VTM_SENS_QUERY || rq->what == VTM_SENS_INIT)
        return 0;
    forces f;
    eval_forces(w, ev, &f);
    const double *y = api->y(ev), *yp = api->yp(ev);
    double v = y[w->v], me = w->m + w->m_rot, dq;
    double q = abs_square(v + api->value(ev, w->wind), &dq); /* F_aero = rho/2 CdA q */
    double ca = sqrt(1.0 - f.s.v * f.s.v);
    double dFa = 0, dFg = 0, dFr = 0, dme = 0;
    if (p == P_CDA)
        dFa = 0.5 * w->rho * q;
    else if (p == P_RHO)
        dFa = 0.5 * w->CdA * q;
    else if (p == P_CRR)
        dFr = w->m * w->g * ca;
    else if (p == P_MASS) {
        dFg = w->g * f.s.v;
        dFr = w->Crr * w->g * ca;
        dme = 1;
    } else /* P_MROT */
        dme = 1;
    double dFn = -dFa - dFg, dff;
    if (w->mode == M_FWD)
        dff = dFr;
    else if (w->mode == M_BWD)
        dff = -dFr;
    else
        dff = dFn + dme * v / w->tau;
    if (rq->what == VTM_SENS_RESIDUAL) {
        api->jac_add(ev, w->eq_v, rq->col, dme * yp[w->v] - dFn + dff, 0);
        return 0;
    }
    /* VTM_SENS_DERIVED */
    double d = 0;
    switch (rq->var) {
    case V_A: {
        vtm_dual ff;
        friction(w, &f, &ff);
        d = (dFn - dff) / me - (f.Fn.v - ff.v) / me * dme / me;
        break;
    }
    case V_FROLL:
        d = w->mode == M_FWD ? dFr : w->mode == M_BWD ? -dFr : 0;
        break;
    case V_FAERO:
        d = dFa;
        break;
    case V_FGRADE:
        d = dFg;
        break;
    case V_FBRAKE:
        d = w->mode == M_STUCK ? dff : 0;
        break;
    case V_PBRAKE:
        d = w->mode == M_STUCK ? dff * v : 0;
        break;
    default:
        return 0;
    }
    vtm_dual_add(rq->out, rq->col, d);
    return 0;
}

const vtm_type vtm_veh_type_vehicle = {
    .abi_version = VTM_ABI_VERSION,
    .struct_size = sizeof(vtm_type),
    .name = "vehicle",
    .doc = "longitudinal vehicle: traction, brakes, rolling, aero drag, grade from a road "
           "table or a signal, stick-slip at rest (plugin)",
    .equations = "(m + m_rot) dv/dt = F_t - rho/2 CdA |v + w| (v + w) - m g sin a - F_fric; "
                 "dx/dt = v; dz/dt = v sin a; F_fric = (F_brake + Crr m g cos a) sign(v) moving, "
                 "static up to that at rest; road: sin a = (z(x + L/2) - z(x - L/2))/L; "
                 "grade g: sin a = g/sqrt(1 + g^2)",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(vehicle),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .roots = roots,
    .event = event,
    .stored = stored,
    .param_sens = sens,
};
