/*
 * vtm_plugin.h -- the component ABI of libvtm.
 *
 * Every component type, built-in or loaded from a plugin, is described by one
 * `vtm_type` and registered through the same host function table. A plugin is
 * a shared object exporting one entry point:
 *
 *     VTM_PLUGIN_EXPORT int vtm_plugin_init(vtm_registry *reg,
 *                                           const vtm_api *api, size_t api_size);
 *
 * The host passes its function table and that table's size. The table is
 * append-only: a plugin built against an older header sees a prefix of it and
 * must check `api_size >= offsetof(vtm_api, the_last_function_it_uses)`
 * (VTM_API_HAS does that). It also declares what it was built against with
 * VTM_PLUGIN_DECLARE_ABI; the host refuses a plugin whose ABI differs. The entry point registers types with
 * `api->register_type(reg, &type)` and returns VTM_OK; registering after the
 * entry point returned is a misuse error.
 *
 * How a component works (after the device models of a circuit simulator):
 *
 *   setup    reads its parameters (already parsed and converted to SI by the
 *            core from the descriptor), declares its unknowns (differential or
 *            algebraic), its equations, its variables, its node if it is one,
 *            its root functions and its energy accounts.
 *   pattern  reserves every Jacobian entry (equation x unknown) it will ever
 *            touch, in every mode and flow direction. The core builds the CSC
 *            pattern once and KLU's symbolic analysis once.
 *   init     writes initial values of its own unknowns and sets its modes.
 *   residual adds its terms into F(t, y, y') (`res_add`; or, in its common
 *            case, straight into F through api->frame and vtm_frame_add, and
 *            with `residual_frame` without any host call).
 *   jacobian adds dF/dy and dF/dy' into reserved entries (`jac_add`); the core
 *            applies IDA's cj. An entry that was not reserved is a bug the core
 *            reports with the component's name.
 *   derive   returns a variable that is not an unknown (a derived variable) as
 *            a value with its gradient with respect to the unknowns.
 *
 * Equation convention: each equation is a sum of terms that components add;
 * a node's energy equation is   C dT/dt - (sum of heat and enthalpy flowing
 * in) = 0,  its mass equation   (accumulation) - (mass flowing in) = 0,
 * so a flow element adds MINUS what flows into a node. `node_heat`,
 * `node_flow` and `node_power` do that, and route what reaches an external
 * node (boundary, fixed temperature) to the energy accounts instead.
 *
 * All quantities are SI: K, Pa, kg/s, W, J, m^3, rad/s.
 */
#ifndef VTM_PLUGIN_H
#define VTM_PLUGIN_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ABI version of vtm_type and vtm_api. A change that is not an append bumps it. */
#define VTM_ABI_VERSION 1

#if defined(_WIN32)
#define VTM_PLUGIN_EXPORT __declspec(dllexport)
#else
#define VTM_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

/* Opaque handles owned by the core. */
typedef struct vtm_registry vtm_registry; /* where types are registered */
typedef struct vtm_comp vtm_comp;         /* one component instance */
typedef struct vtm_eval vtm_eval;         /* one evaluation point (t, y, y') */
typedef struct vtm_signal vtm_signal;     /* a quantity, reference or lookup */
typedef struct vtm_node vtm_node;         /* a fluid or thermal node */
typedef struct vtm_table vtm_table;       /* a lookup table */
typedef struct vtm_sens_req vtm_sens_req; /* a question to param_sens (below vtm_type) */
typedef struct vtm_frame vtm_frame;       /* an evaluation point's vectors (api->frame) */

/* Index of an unknown, an equation, a root function or an energy account;
 * -1 means "none" and is ignored wherever an index is accepted. */
typedef int vtm_index;

/* ---- Values with gradients ---------------------------------------------- */

/* A value with its partial derivatives with respect to at most VTM_DUAL_MAX
 * unknowns: d[k] = dv/dy[idx[k]]. Returned by signals, nodes and derived
 * variables in Jacobian evaluation. When a result would need more entries the
 * core flags a model error ("too many dependencies") at pattern time. */
#define VTM_DUAL_MAX 32
typedef struct vtm_dual {
    double v;
    int n;
    int idx[VTM_DUAL_MAX];
    double d[VTM_DUAL_MAX];
} vtm_dual;

/* ---- Descriptors: one source of truth per type -------------------------- */

typedef enum vtm_param_kind {
    VTM_PARAM_QUANTITY = 1, /* a constant quantity */
    VTM_PARAM_SIGNAL,       /* quantity, reference "comp.var" or {lookup: ...} */
    VTM_PARAM_NODE,         /* name of a node component (volume, boundary, ...) */
    VTM_PARAM_MEDIUM,       /* name of a medium */
    VTM_PARAM_TABLE,        /* name of a table */
    VTM_PARAM_BOOL,         /* true / false */
    VTM_PARAM_CHOICE,       /* one word of `choices` ("direct|reverse") */
    VTM_PARAM_SIGNALS,      /* a list of signals */
    VTM_PARAM_LIMITS        /* a list of two constant quantities [lo, hi] */
} vtm_param_kind;

/* A parameter. `unit` is the SI unit the value is converted to and fixes its
 * dimension: "W/K", "Pa*s^2/m^6"; "K" converts temperatures as absolute; "1"
 * is dimensionless; "*" takes any unit and converts it to its SI base.
 * Nested keys are written with a dot: "hot.from" is `hot: {from: ...}`.
 * `def` is the default as a model would write it; NULL means required;
 * "" means optional without a default (use `given`).
 *
 * `choices` is what values the parameter allows (the field is that of ABI 1,
 * where only CHOICE used it; NULL before means NULL now):
 *
 *   CHOICE   the words, separated by '|' ("direct|reverse");
 *   QUANTITY, SIGNAL, SIGNALS, LIMITS: the domain, in the parameter's SI
 *            unit: "> 0", ">= 0", "< 1", "<= 1", an interval "(0, 1]",
 *            "[0, 1)", or a bound that is another QUANTITY parameter of the
 *            type: "> T_open". NULL: any finite value.
 *
 * Every constant must be finite. The core refuses a constant outside its
 * domain before setup runs, at the value's place (FILE:LINE:COLUMN), and a
 * lookup whose table points leave it (at the lookup). A reference or a lookup
 * is also checked whenever it is evaluated: a value outside makes the state
 * invalid (see `invalid`), naming the component, so the step is retried and
 * the run fails if it cannot avoid it. Setup need not check a domain again.
 * A malformed domain refuses the type at registration. `vtm types` prints it. */
typedef struct vtm_param_desc {
    const char *name;
    vtm_param_kind kind;
    const char *unit;
    const char *def;
    const char *doc;
    const char *choices; /* CHOICE: words separated by '|'; others: the domain ("> 0") */
} vtm_param_desc;

/* A variable a model can reference, trace or read. `unit` is its SI unit;
 * "*" means it is set per instance in setup (`var_unit`). */
typedef struct vtm_var_desc {
    const char *name;
    const char *unit;
    const char *doc;
} vtm_var_desc;

/* What a component type is. Zero-terminated tables; unused callbacks NULL. */
typedef struct vtm_type {
    int abi_version;      /* VTM_ABI_VERSION */
    size_t struct_size;   /* sizeof(vtm_type) */
    const char *name;     /* "resistance" */
    const char *doc;      /* one line */
    const char *equations;/* the equations, for `vtm types` and the docs */
    const vtm_param_desc *params; /* ends with {0} */
    const vtm_var_desc *vars;     /* ends with {0} */
    size_t instance_size; /* bytes of per-instance data the core allocates (zeroed) */

    int (*setup)(vtm_comp *c);
    int (*pattern)(vtm_comp *c);
    int (*init)(vtm_comp *c, vtm_eval *ev, double *y);
    void (*residual)(vtm_comp *c, vtm_eval *ev);
    void (*jacobian)(vtm_comp *c, vtm_eval *ev);
    /* A derived variable `var` (index into vars) at the evaluation point. */
    void (*derive)(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out);
    /* Root functions g[0..nroots-1]; the core locates their zeros. */
    void (*roots)(vtm_comp *c, vtm_eval *ev, double *g);
    /* Called at a located root; dir[k] is +1/-1 for a root that crossed up/
     * down, 0 for the others. Returns 1 if a mode changed, else 0. */
    int (*event)(vtm_comp *c, vtm_eval *ev, const int *dir);
    /* Energy stored in the component at the evaluation point [J]. */
    double (*stored)(vtm_comp *c, vtm_eval *ev);
    /* Release anything setup acquired besides the instance data. */
    void (*cleanup)(vtm_comp *c);

    /* ---- appended to ABI 1 (the host reads a field below only when the
     * type's struct_size covers it, so a type built against the header without
     * it keeps working) ---- */

    /* Parameter sensitivities for one of its QUANTITY parameters (optional):
     * what exact d/dp the component knows for parameter rq->param, the host's
     * forward sensitivity analysis (calibration) asks for it. SIGNAL
     * parameters written as constants need nothing here: the host makes their
     * gradient an entry on a pseudo-unknown column while it forms dF/dp, so
     * the `jacobian` and `derive` code covers them. See vtm_sens_req. Returns
     * 0, or -1 when it has no exact derivative for that parameter (the host
     * then refuses it for sensitivities and the caller falls back to finite
     * differences of whole runs). */
    int (*param_sens)(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq);

    /* Which parameters each derived variable reads (optional): var_inputs[k]
     * names, separated by spaces, the SIGNAL, SIGNALS and NODE parameters the
     * value of vars[k] depends on ("speed torque"; "" for none: its own
     * unknowns only). A NULL array or entry means every parameter, as before.
     * The core checks algebraic loops and reserves Jacobian entries per
     * variable from it, so a loop through a parameter that a variable does
     * not read is no loop (a vehicle's wheel speed read by the engine whose
     * torque drives it). derive must not read what it leaves out (those
     * gradient entries are not reserved: the core reports them). */
    const char *const *var_inputs;

    /* The residual with what it reads as arguments (optional): exactly the
     * terms `residual` adds, with the instance data (api->data(c)) and the
     * evaluation point (api->frame(ev), vtm_frame below) given, so that
     * the core's residual passes call it without a host call for either (a
     * common case without any call: a leaf function). `residual` stays
     * required and is what other passes call; it may simply be
     *     residual_frame(c, ev, api->data(c), api->frame(ev)). */
    void (*residual_frame)(vtm_comp *c, vtm_eval *ev, void *data, const vtm_frame *fr);
} vtm_type;

/* What param_sens is asked (rq->what):
 *   VTM_SENS_QUERY     is parameter rq->param supported? (ev NULL; return 0/-1)
 *   VTM_SENS_RESIDUAL  add dF/dp of its residual terms at the evaluation point
 *                      as Jacobian entries on the parameter's pseudo-unknown:
 *                      api->jac_add(ev, eq, rq->col, dF_dp, 0) (or
 *                      jac_add_dual with a gradient holding rq->col)
 *   VTM_SENS_DERIVED   add d(variable rq->var)/dp of a derived variable to
 *                      rq->out's gradient at index rq->col (vtm_dual_add);
 *                      rq->out already holds the value and the gradient derive
 *                      gave
 *   VTM_SENS_INIT      write d y0/dp of the unknowns its init sets into
 *                      rq->dy0 (indexed by unknown; zeroed by the host; ev
 *                      holds the initial values)
 * Only the derivative through the parameter's value itself: the host adds
 * the dependence through the unknowns. */
typedef enum vtm_sens_what {
    VTM_SENS_QUERY = 0,
    VTM_SENS_RESIDUAL,
    VTM_SENS_DERIVED,
    VTM_SENS_INIT
} vtm_sens_what;

struct vtm_sens_req {
    vtm_sens_what what;
    int param;           /* index into type->params (a QUANTITY) */
    vtm_index col;       /* RESIDUAL, DERIVED: the parameter's pseudo-unknown */
    int var;             /* DERIVED: index into type->vars */
    struct vtm_dual *out;/* DERIVED */
    double *dy0;         /* INIT */
};

/* Does type t (registered by a plugin of any ABI-1 header) have `field`? */
#define VTM_TYPE_HAS(t, field) \
    ((t)->struct_size >= offsetof(vtm_type, field) + sizeof(((vtm_type *)0)->field))
/* The size of vtm_type before the appended fields (the oldest ABI-1 layout). */
#define VTM_TYPE_SIZE_V1 offsetof(vtm_type, param_sens)

/* ---- Energy accounts ----------------------------------------------------- */

typedef enum vtm_energy_kind {
    VTM_HEAT_IN = 1,   /* heat added from outside the model */
    VTM_HEAT_OUT,      /* heat leaving the model */
    VTM_WORK_IN,       /* shaft work of pumps, fans, compressors */
    VTM_FUEL,          /* chemical energy of fuel burnt */
    VTM_ADVECTED_OUT,  /* net enthalpy carried out through boundary nodes */
    VTM_STORED,        /* change of stored energy (core-managed, from `stored`) */
    VTM_TRANSFER,      /* heat moved inside the model (shown, not summed) */
    /* appended to ABI 1 (a host that predates it refuses the kind at `account`) */
    VTM_WORK_OUT       /* shaft or traction work delivered out of the thermal system
                        * (an engine's brake work, a motor's shaft work that nothing
                        * in the model takes) */
} vtm_energy_kind;

/* ---- Media and nodes ----------------------------------------------------- */

typedef enum vtm_medium_kind { VTM_LIQUID = 1, VTM_IDEAL_GAS = 2 } vtm_medium_kind;

/* A fluid. The host owns every medium a component gets (api->medium,
 * node_info), so fields appended here are safe to read for a plugin built
 * against this header. rho and cp are constants for a medium with constant
 * properties; for a medium with property tables of T (`library:` or `table:`
 * in the model) they are the values at its reference temperature T_ref, and
 * api->medium_prop gives the properties at any temperature. */
struct vtm_medium_table; /* host-private property tables */
typedef struct vtm_medium {
    const char *name;
    vtm_medium_kind kind;
    double rho;        /* [kg/m^3] liquid density (at T_ref for a table medium) */
    double cp;         /* [J/(kg*K)] (at T_ref for a table medium) */
    double molar_mass; /* [kg/mol] ideal gas */
    double R;          /* [J/(kg*K)] specific gas constant, 8.314462618/M */
    /* ---- appended to ABI 1 ---- */
    double T_ref;      /* [K] where rho and cp hold for a table medium (0: constant medium) */
    const struct vtm_medium_table *table; /* NULL: constant properties */
} vtm_medium;

/* What api->medium_prop returns (appended to ABI 1). */
typedef enum vtm_medium_prop {
    VTM_PROP_CP = 1, /* specific heat cp(T) [J/(kg*K)] */
    VTM_PROP_RHO,    /* density [kg/m^3]: a liquid's rho(T) (p ignored), a gas's p/(R T) */
    VTM_PROP_MU,     /* dynamic viscosity mu(T) [Pa*s]; NaN when the medium has none */
    VTM_PROP_H       /* specific enthalpy that flows carry [J/kg]: liquid e(T) + p/rho_ref,
                        gas e(T), where e(T) is the integral of cp from 0 K (cp held below
                        the table) and rho_ref the constant field rho */
} vtm_medium_prop;

typedef enum vtm_node_kind {
    VTM_NODE_FLUID = 1,  /* has T and p; flow elements connect to it */
    VTM_NODE_THERMAL = 2 /* has T only; conductors connect to it */
} vtm_node_kind;

/* A node a component defines in setup. Internal nodes name the unknowns and
 * equations that hold their state; external nodes (boundary, fixed
 * temperature) give T (and p) as signals and receive flows into the energy
 * accounts of their component. */
typedef struct vtm_node_def {
    vtm_node_kind kind;
    const vtm_medium *medium;  /* fluid nodes */
    int external;              /* 1: boundary / fixed temperature */
    vtm_index T, p;            /* internal: unknowns holding T [K] and p [Pa] */
    vtm_index energy_eq;       /* internal: energy equation */
    vtm_index mass_eq;         /* internal fluid: mass (or reference) equation */
    const vtm_signal *T_signal, *p_signal; /* external: given T, p */
    int reference;             /* liquid volume fixing its loop's pressure */
} vtm_node_def;

/* The state of a node at an evaluation point, with gradients (Jacobian use). */
typedef struct vtm_node_state {
    vtm_dual T;   /* [K] */
    vtm_dual p;   /* [Pa] */
    vtm_dual h;   /* [J/kg] liquid cp T + p/rho, gas cp T */
    vtm_dual rho; /* [kg/m^3] */
} vtm_node_state;

/* ---- A flow element (branch) between two fluid nodes --------------------- */

/* The core's help for anything that moves fluid from `a` to `b`: it owns the
 * mass-flow unknown and the momentum equation, and carries mass and upwind
 * enthalpy (plus any shaft power) into the nodes. The component writes the
 * momentum law into `eq` as  F = (p_a - p_b) - dp_loss(m)  (or the rise for a
 * pump). Public fields are read-only after branch_setup. */
typedef struct vtm_branch {
    vtm_node *a, *b;        /* from, to */
    vtm_index m;            /* unknown: mass flow a -> b [kg/s] */
    vtm_index eq;           /* momentum equation */
    const vtm_medium *medium;
    int shaft;              /* 1 if it adds shaft power (pump, fan) */
} vtm_branch;

/* ---- An evaluation point, read in one call (api->frame) -------------------- */

/* What a residual reads and where it adds, for its common case: time, the
 * unknowns and their derivatives (indexed as api->y and api->yp), and F, the
 * residual being summed (NULL in a pass that sums none). A finite term v of
 * one of the component's own equations eq (an index its setup got, not -1)
 * may be added straight into F[eq]; anything else goes through res_add, which
 * checks the index and names the component that made a non-finite term:
 * vtm_frame_add (below) does the choice. Valid during the callback only. */
struct vtm_frame {
    double t;
    const double *y, *yp;
    double *F;
};

/* ---- The host's function table -------------------------------------------- */

typedef struct vtm_api {
    int abi_version;  /* VTM_ABI_VERSION of the host */
    size_t api_size;  /* sizeof(vtm_api) of the host */

    /* Registration, only inside vtm_plugin_init. */
    int (*register_type)(vtm_registry *reg, const vtm_type *type);

    /* Instance, parameters (setup and later). `param` indexes type->params. */
    const char *(*name)(const vtm_comp *c);
    void *(*data)(vtm_comp *c);
    int (*given)(const vtm_comp *c, int param);
    double (*quantity)(const vtm_comp *c, int param);
    const vtm_signal *(*signal)(const vtm_comp *c, int param);
    vtm_node *(*node)(const vtm_comp *c, int param);
    const vtm_medium *(*medium)(const vtm_comp *c, int param);
    const vtm_table *(*table)(const vtm_comp *c, int param);
    int (*flag)(const vtm_comp *c, int param);   /* BOOL: 0/1; CHOICE: word index */
    int (*signals)(const vtm_comp *c, int param, const vtm_signal *const **list);
    void (*limits)(const vtm_comp *c, int param, double *lo, double *hi);
    /* Report a model error at a parameter's value (param = -1: the component).
     * Returns the status to return from setup. */
    int (*error)(vtm_comp *c, int param, const char *fmt, ...)
        __attribute__((format(printf, 3, 4)));

    /* Setup: structure. */
    vtm_index (*unknown)(vtm_comp *c, const char *name, int differential);
    vtm_index (*equation)(vtm_comp *c, const char *name);
    void (*var_unknown)(vtm_comp *c, int var, vtm_index unknown);
    void (*var_unit)(vtm_comp *c, int var, const char *si_unit);
    vtm_node *(*node_define)(vtm_comp *c, const vtm_node_def *def);
    void (*roots)(vtm_comp *c, int nroots);
    vtm_index (*account)(vtm_comp *c, vtm_energy_kind kind, const char *row);
    int (*branch_setup)(vtm_comp *c, vtm_branch *br, int from_param, int to_param,
                        const char *prefix, int shaft);
    const char *(*signal_unit)(const vtm_signal *s);

    /* Nodes (setup and evaluation). */
    const vtm_node_def *(*node_info)(const vtm_node *n);
    const char *(*node_name)(const vtm_node *n);

    /* Pattern. */
    void (*reserve)(vtm_comp *c, vtm_index eq, vtm_index unknown);
    void (*reserve_signal)(vtm_comp *c, vtm_index eq, const vtm_signal *s);
    void (*reserve_node)(vtm_comp *c, vtm_index eq, const vtm_node *n);
    void (*reserve_dual)(vtm_comp *c, vtm_index eq, const vtm_dual *g);
    void (*branch_pattern)(vtm_comp *c, const vtm_branch *br);

    /* Evaluation. */
    double (*time)(const vtm_eval *ev);
    const double *(*y)(const vtm_eval *ev);
    const double *(*yp)(const vtm_eval *ev);
    double (*value)(vtm_eval *ev, const vtm_signal *s);
    void (*grad)(vtm_eval *ev, const vtm_signal *s, vtm_dual *out);
    double (*node_T)(vtm_eval *ev, const vtm_node *n);
    double (*node_p)(vtm_eval *ev, const vtm_node *n);
    void (*node_state)(vtm_eval *ev, const vtm_node *n, vtm_node_state *out);

    void (*res_add)(vtm_eval *ev, vtm_index eq, double v);
    void (*jac_add)(vtm_eval *ev, vtm_index eq, vtm_index unknown,
                    double dF_dy, double dF_dyp);
    /* Adds coef * g into row eq (all of g's entries). */
    void (*jac_add_dual)(vtm_eval *ev, vtm_index eq, const vtm_dual *g, double coef);

    /* Heat Q [W] into a node; on an external node it goes to the accounts. */
    void (*node_heat)(vtm_eval *ev, const vtm_node *n, double Q);
    /* Its Jacobian: dQ with gradient. */
    void (*node_heat_jac)(vtm_eval *ev, const vtm_node *n, const vtm_dual *dQ);
    /* Adds a rate [W] to an energy account (only in accounting passes). */
    void (*account_add)(vtm_eval *ev, vtm_index account, double rate);

    /* Branch transport: mass and upwind enthalpy, plus shaft power P [W] into
     * the downstream node (br->shaft only). */
    void (*branch_residual)(vtm_eval *ev, const vtm_branch *br, double P);
    void (*branch_jacobian)(vtm_eval *ev, const vtm_branch *br, const vtm_dual *P);
    double (*branch_m)(vtm_eval *ev, const vtm_branch *br);

    /* Tables: value and partial derivatives. y is ignored for 1-D tables. */
    double (*table_eval)(const vtm_table *t, double x, double y,
                         double *dz_dx, double *dz_dy);
    int (*table_dims)(const vtm_table *t);
    const char *(*table_unit)(const vtm_table *t);

    /* Heat flowing into an external node at the evaluation point [W] (runs an
     * accounting pass over the model; for outputs, no gradient). */
    double (*node_inflow)(vtm_eval *ev, const vtm_node *n);

    /* Factor (>= 1) by which a flow element widens its zero-flow
     * regularisation: the core raises it while it looks for consistent initial
     * conditions from a state with no flow, then brings it back to 1. */
    double (*regularization)(const vtm_eval *ev);

    /* The state is outside the component's domain (a temperature at or below
     * absolute zero, a gas pressure at or below zero): the integrator retries
     * with a smaller step, and if it cannot avoid the state the run fails
     * with this message, naming the component and the time. */
    void (*invalid)(vtm_eval *ev, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

    /* A table with `extrapolation: error` looked up outside its grid reports
     * the state invalid (see `invalid`); other tables pass. */
    void (*table_check)(vtm_eval *ev, const vtm_table *t, double x, double y);

    /* The SI unit a QUANTITY or LIMITS parameter of unit "*" was written in
     * ("rad/s" for "3000 rpm", "K" for "90 degC"; "1" for a plain number). */
    const char *(*quantity_unit)(const vtm_comp *c, int param);

    /* The SI unit of a table's axis: 0 x, 1 y (2-D tables), 2 its values. */
    const char *(*table_axis_unit)(const vtm_table *t, int axis);

    /* Require that signal s (one of c's parameter values) measure what `unit`
     * measures ("K", "rad/s"), or, when `like` is not NULL, what the signal
     * `like` measures (a setpoint and its measured value). Checked after every
     * component's pattern has set its variables' units; a plain number and
     * the units "1" and "*" pass. A mismatch refuses the model at s's place:
     * "<what> takes K, but this gives W". Call it in setup or pattern. */
    void (*require_unit)(vtm_comp *c, const vtm_signal *s, const char *unit,
                         const vtm_signal *like, const char *what);

    /* Property `prop` of medium md at temperature T [K] and pressure p [Pa]
     * (p matters only for a gas's density and a liquid's enthalpy), with its
     * derivative in T (d_dT may be NULL); the partial in p is 1/rho_ref for
     * a liquid's h and rho/p for a gas's density. A constant medium gives its
     * constants. Tables interpolate cp and rho linearly in T and ln(mu)
     * linearly in T, and hold the end values outside their range. Check
     * VTM_API_HAS(api, api_size, medium_prop) before calling it. */
    double (*medium_prop)(const vtm_medium *md, vtm_medium_prop prop, double T, double p,
                          double *d_dT);

    /* A flow element's whole residual in one call: adds its momentum equation
     *     F = p_a - p_b - dp   into br->eq
     * (dp [Pa] the drop its law gives at the current flow; a machine passes
     * minus its rise) and its transport with shaft power P [W], as res_add
     * and branch_residual would. When the core computes a node's pressure
     * from this equation instead of solving for it (structural reduction,
     * `vtm check -v` lists "torn" pressures), it does so here, at once.
     * The Jacobian is the element's as with those two: its momentum row by
     * jac_add / jac_add_dual, the transport by branch_jacobian. Check VTM_API_HAS(api, api_size, branch_law_residual)
     * before calling it; without it, res_add(br->eq, F) and branch_residual. */
    void (*branch_law_residual)(vtm_eval *ev, const vtm_branch *br, double dp, double P);

    /* The evaluation point as a vtm_frame (above): y, y' and F in one call
     * instead of api->y, api->yp and a res_add per term. Check
     * VTM_API_HAS(api, api_size, frame) before calling it. */
    const vtm_frame *(*frame)(vtm_eval *ev);

    /* Where signal s keeps its value when it is a plain constant (a number
     * in the model, with no domain to check at each evaluation); NULL for a
     * reference, a lookup, an input or time: call value. The value there may
     * change between evaluations (sensitivity analysis moves it): read it at
     * each one, never keep a copy. Setup and later; check
     * VTM_API_HAS(api, api_size, signal_constant). */
    const double *(*signal_constant)(const vtm_signal *s);
} vtm_api;

#define VTM_API_HAS(api, api_size, field) \
    ((api_size) >= offsetof(vtm_api, field) + sizeof(((vtm_api *)0)->field))

/* What a plugin was built against, checked before its entry point runs (the
 * sizes catch a header mismatch the version alone would miss). A plugin
 * declares it once with VTM_PLUGIN_DECLARE_ABI at file scope. */
typedef struct vtm_plugin_abi {
    int abi_version;
    size_t type_size, dual_size, branch_size, node_state_size, node_def_size;
} vtm_plugin_abi;
#define VTM_PLUGIN_ABI_SYMBOL "vtm_plugin_abi_info"
#define VTM_PLUGIN_DECLARE_ABI                                                               \
    VTM_PLUGIN_EXPORT const vtm_plugin_abi vtm_plugin_abi_info = {                             \
        VTM_ABI_VERSION,  sizeof(vtm_type),       sizeof(vtm_dual),                          \
        sizeof(vtm_branch), sizeof(vtm_node_state), sizeof(vtm_node_def)}

/* The entry point a plugin exports. */
typedef int (*vtm_plugin_init_fn)(vtm_registry *reg, const vtm_api *api, size_t api_size);
#define VTM_PLUGIN_ENTRY "vtm_plugin_init"

/* F[eq] += v through frame f where that is allowed (f->F set, v finite: v - v
 * is 0 only for a finite v), else a->res_add(ev, eq, v). eq: one of the
 * component's own equations, not -1 (see vtm_frame). */
static inline void vtm_frame_add(const vtm_api *a, const vtm_frame *f, vtm_eval *ev,
                                 vtm_index eq, double v)
{
    if (f->F && v - v == 0)
        f->F[eq] += v;
    else
        a->res_add(ev, eq, v);
}

/* ---- Helpers for gradients (header-only) ---------------------------------- */

static inline void vtm_dual_const(vtm_dual *r, double v) { r->v = v; r->n = 0; }

static inline void vtm_dual_var(vtm_dual *r, double v, vtm_index u)
{
    r->v = v;
    r->n = 0;
    if (u >= 0) { r->n = 1; r->idx[0] = u; r->d[0] = 1.0; }
}

/* r += k * g (gradient only; r->v untouched). Overflow sets n = VTM_DUAL_MAX+1. */
static inline void vtm_dual_axpy_grad(vtm_dual *r, double k, const vtm_dual *g)
{
    for (int i = 0; i < g->n; i++) {
        int j = 0;
        while (j < r->n && r->idx[j] != g->idx[i]) j++;
        if (j == r->n) {
            if (r->n >= VTM_DUAL_MAX) { r->n = VTM_DUAL_MAX + 1; return; }
            r->idx[j] = g->idx[i];
            r->d[j] = 0.0;
            r->n++;
        }
        r->d[j] += k * g->d[i];
    }
}

/* r = a*x + b*y as values and gradients (r may alias neither x nor y). */
static inline void vtm_dual_lin2(vtm_dual *r, double a, const vtm_dual *x,
                                 double b, const vtm_dual *y)
{
    r->v = a * x->v + b * y->v;
    r->n = 0;
    vtm_dual_axpy_grad(r, a, x);
    vtm_dual_axpy_grad(r, b, y);
}

/* r = f(x, y) given f's value and partials fx, fy. */
static inline void vtm_dual_chain2(vtm_dual *r, double f, double fx, const vtm_dual *x,
                                   double fy, const vtm_dual *y)
{
    r->v = f;
    r->n = 0;
    if (x) vtm_dual_axpy_grad(r, fx, x);
    if (y) vtm_dual_axpy_grad(r, fy, y);
}

/* r's gradient += d at index u (adds the entry if r has none there). */
static inline void vtm_dual_add(vtm_dual *r, vtm_index u, double d)
{
    vtm_dual g;
    vtm_dual_var(&g, 0, u);
    vtm_dual_axpy_grad(r, d, &g);
}

/* r = x * y */
static inline void vtm_dual_mul(vtm_dual *r, const vtm_dual *x, const vtm_dual *y)
{
    vtm_dual_chain2(r, x->v * y->v, y->v, x, x->v, y);
}

#ifdef __cplusplus
}
#endif
#endif /* VTM_PLUGIN_H */
