/*
 * boundary, thermal_mass, fixed_temperature -- the other nodes.
 *
 * boundary            a fluid node with given p [Pa] and T [K] (references
 *                     allowed): flow into it leaves the model (advected_out),
 *                     flow out of it enters at its enthalpy.
 * thermal_mass        C dT/dt = sum of heat flows in  [W]; T [K] state.
 * fixed_temperature   a thermal node at a given T; heat it takes in leaves the
 *                     model (heat_out), heat it gives enters (heat_in).
 */
#include "comp.h"

/* ---- boundary ---------------------------------------------------------------- */

enum { B_MEDIUM, B_P, B_T };
static const vtm_param_desc boundary_params[] = {
    {"medium", VTM_PARAM_MEDIUM, NULL, NULL, "the fluid", NULL},
    {"p", VTM_PARAM_SIGNAL, "Pa", NULL, "pressure (absolute)", "> 0"},
    {"T", VTM_PARAM_SIGNAL, "K", NULL, "temperature of fluid leaving the boundary", "> 0"},
    {0},
};
static const vtm_var_desc boundary_vars[] = {
    {"T", "K", "temperature"},
    {"p", "Pa", "pressure"},
    {0},
};

typedef struct boundary {
    const vtm_signal *p, *T;
} boundary;

static int boundary_setup(vtm_comp *c)
{
    boundary *b = api->data(c);
    b->p = api->signal(c, B_P);
    b->T = api->signal(c, B_T);
    vtm_node_def nd = {.kind = VTM_NODE_FLUID, .medium = api->medium(c, B_MEDIUM), .external = 1,
                       .T = -1, .p = -1, .energy_eq = -1, .mass_eq = -1,
                       .T_signal = b->T, .p_signal = b->p};
    return api->node_define(c, &nd) ? 0 : -1;
}

static void boundary_residual(vtm_comp *c, vtm_eval *ev) {}

static void boundary_derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    boundary *b = api->data(c);
    api->grad(ev, var == 0 ? b->T : b->p, out);
}

const vtm_type vtm__type_boundary = {
    VTM_TYPE_HEAD("boundary"),
    .doc = "fluid node with given pressure and temperature (ambient, tank vent, road air)",
    .equations = "p = p(t), T = T(t); flow into it is advected out of the model",
    .params = boundary_params,
    .vars = boundary_vars,
    .instance_size = sizeof(boundary),
    .setup = boundary_setup,
    .residual = boundary_residual,
    .derive = boundary_derive,
};

/* ---- thermal_mass ------------------------------------------------------------ */

enum { M_C, M_T0, M_HEAT };
static const vtm_param_desc mass_params[] = {
    {"C", VTM_PARAM_QUANTITY, "J/K", NULL, "heat capacity", "> 0"},
    {"T0", VTM_PARAM_QUANTITY, "K", NULL, "initial temperature", "> 0"},
    {"heat", VTM_PARAM_SIGNAL, "W", "0", "heat into the mass", NULL},
    {0},
};
static const vtm_var_desc mass_vars[] = {
    {"T", "K", "temperature"},
    {"heat", "W", "the `heat` input"},
    {0},
};

typedef struct thermal_mass {
    double C, T0; /* [J/K], [K] */
    vtm_index T, eq, acc;
    const vtm_signal *heat;
} thermal_mass;

static int mass_setup(vtm_comp *c)
{
    thermal_mass *m = api->data(c);
    m->C = api->quantity(c, M_C);
    m->T0 = api->quantity(c, M_T0);
    m->heat = api->signal(c, M_HEAT);
    m->T = api->unknown(c, "T", 1);
    m->eq = api->equation(c, "energy");
    api->var_unknown(c, 0, m->T);
    vtm_node_def nd = {.kind = VTM_NODE_THERMAL, .T = m->T, .p = -1, .energy_eq = m->eq,
                       .mass_eq = -1};
    m->acc = api->given(c, M_HEAT) ? api->account(c, VTM_HEAT_IN, NULL) : -1;
    return api->node_define(c, &nd) ? 0 : -1;
}

static int mass_pattern(vtm_comp *c)
{
    thermal_mass *m = api->data(c);
    api->reserve(c, m->eq, m->T);
    api->reserve_signal(c, m->eq, m->heat);
    return 0;
}

static int mass_init(vtm_comp *c, vtm_eval *ev, double *y)
{
    thermal_mass *m = api->data(c);
    y[m->T] = m->T0;
    return 0;
}

static void mass_residual(vtm_comp *c, vtm_eval *ev)
{
    thermal_mass *m = api->data(c);
    double Q = api->value(ev, m->heat);
    if (!(api->y(ev)[m->T] > 0))
        api->invalid(ev, "temperature %g K is not above absolute zero", api->y(ev)[m->T]);
    api->res_add(ev, m->eq, m->C * api->yp(ev)[m->T] - Q);
    api->account_add(ev, m->acc, Q);
}

static void mass_jacobian(vtm_comp *c, vtm_eval *ev)
{
    thermal_mass *m = api->data(c);
    vtm_dual dQ;
    api->grad(ev, m->heat, &dQ);
    api->jac_add(ev, m->eq, m->T, 0, m->C);
    api->jac_add_dual(ev, m->eq, &dQ, -1.0);
}

static void mass_derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    thermal_mass *m = api->data(c);
    api->grad(ev, m->heat, out);
}

static double mass_stored(vtm_comp *c, vtm_eval *ev)
{
    thermal_mass *m = api->data(c);
    return m->C * api->y(ev)[m->T];
}

/* dF/dC = dT/dt; T(0) = T0 */
static int mass_sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    thermal_mass *m = api->data(c);
    if (rq->param != M_C && rq->param != M_T0)
        return -1;
    if (rq->what == VTM_SENS_RESIDUAL && rq->param == M_C)
        api->jac_add(ev, m->eq, rq->col, api->yp(ev)[m->T], 0);
    else if (rq->what == VTM_SENS_INIT && rq->param == M_T0)
        rq->dy0[m->T] = 1.0;
    return 0;
}

const vtm_type vtm__type_thermal_mass = {
    VTM_TYPE_HEAD("thermal_mass"),
    .doc = "lumped heat capacity (engine block, battery pack, oil sump metal)",
    .equations = "C dT/dt = heat + sum of heat flows in",
    .params = mass_params,
    .vars = mass_vars,
    .instance_size = sizeof(thermal_mass),
    .setup = mass_setup,
    .pattern = mass_pattern,
    .init = mass_init,
    .residual = mass_residual,
    .jacobian = mass_jacobian,
    .derive = mass_derive,
    .stored = mass_stored,
    .param_sens = mass_sens,
};

/* ---- fixed_temperature ------------------------------------------------------- */

static const vtm_param_desc fixed_params[] = {
    {"T", VTM_PARAM_SIGNAL, "K", NULL, "temperature", "> 0"},
    {0},
};
static const vtm_var_desc fixed_vars[] = {
    {"T", "K", "temperature"},
    {"Q", "W", "heat it takes in from the model"},
    {0},
};

typedef struct fixed_temperature {
    const vtm_signal *T;
    vtm_node *node;
} fixed_temperature;

static int fixed_setup(vtm_comp *c)
{
    fixed_temperature *f = api->data(c);
    f->T = api->signal(c, 0);
    vtm_node_def nd = {.kind = VTM_NODE_THERMAL, .external = 1, .T = -1, .p = -1,
                       .energy_eq = -1, .mass_eq = -1, .T_signal = f->T};
    f->node = api->node_define(c, &nd);
    return f->node ? 0 : -1;
}

static void fixed_residual(vtm_comp *c, vtm_eval *ev) {}

static void fixed_derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    fixed_temperature *f = api->data(c);
    if (var == 0)
        api->grad(ev, f->T, out);
    else /* heat in, from a pass over the model; no gradient */
        vtm_dual_const(out, api->node_inflow(ev, f->node));
}

const vtm_type vtm__type_fixed_temperature = {
    VTM_TYPE_HEAD("fixed_temperature"),
    .doc = "thermal node at a given temperature (ambient, a test-bench bath)",
    .equations = "T = T(t); Q = sum of heat flows into it",
    .params = fixed_params,
    .vars = fixed_vars,
    .instance_size = sizeof(fixed_temperature),
    .setup = fixed_setup,
    .residual = fixed_residual,
    .derive = fixed_derive,
};
