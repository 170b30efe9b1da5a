/*
 * test_jacobian -- every built-in component's analytic Jacobian against
 * central finite differences of its residual, at states reached by a short
 * run, at perturbed states, and with every flow reversed; machines (pump,
 * fan, flow_source) in both their pumping and their idle mode; the heat
 * exchanger also at chosen flows on each side (forward, reversed, near zero).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "jaccheck.h"

static const char *all_fluid =
    "vtm: 1\n"
    "name: jac_fluid\n"
    "media:\n"
    "  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"
    "  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
    "tables:\n"
    "  gc: {x: {unit: kg/s, values: [0, 1, 2, 4, 8]}, y: {unit: W/K, values: [0, 800, 1300, 2000, 2500]}}\n"
    "  gc2:\n"
    "    x: {unit: kg/s, values: [0, 2, 5]}\n"
    "    y: {unit: kg/s, values: [0, 1, 3, 6]}\n"
    "    z: {unit: W/K, values: [[0, 0, 0, 0], [0, 900, 1500, 1700], [0, 1200, 2200, 2600]]}\n"
    "components:\n"
    "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: \"80 degC\", reference: true, p0: \"1.5 bar\"}\n"
    "  jacket: {type: volume, medium: coolant, V: \"8 L\", T0: \"85 degC\", heat: \"30 kW\", C_wall: \"5 kJ/K\"}\n"
    "  radtop: {type: volume, medium: coolant, V: \"3 L\", T0: \"84 degC\"}\n"
    "  pump: {type: pump, from: tank, to: jacket, speed: \"300 rad/s\", R1: 2.0, R2: 3000, R3: 2.0e9, efficiency: 0.6}\n"
    "  hose: {type: resistance, from: jacket, to: radtop, c2: 3.0e9, c1: 1.0e5}\n"
    "  thermo: {type: thermostat, sensor: jacket, T_open: \"80 degC\", T_full: \"95 degC\", tau: \"5 s\"}\n"
    "  bypass: {type: valve, from: radtop, to: tank, c2: 8.0e9, opening: thermo.closing}\n"
    "  air_in: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  plenum: {type: volume, medium: air, V: \"0.05 m^3\", p0: \"101325 Pa\", T0: \"30 degC\", C_wall: \"1 kJ/K\"}\n"
    "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  radiator:\n"
    "    type: heat_exchanger\n"
    "    hot: {from: radtop, to: tank, c2: 5.0e9}\n"
    "    cold: {from: air_in, to: plenum, c: 75, e: 1.8}\n"
    "    Gc: {lookup: gc2, x: radiator.cold.m_flow, y: radiator.hot.m_flow}\n"
    "  fan: {type: fan, from: plenum, to: air_out, speed: fan_ctl.y, R1: 0.005, R2: 0.01, R3: 20, efficiency: 0.5}\n"
    "  fan_ctl: {type: pi, measured: jacket.T, setpoint: \"88 degC\", kp: 20, ki: 2, limits: [10, 300], action: reverse, y0: 100}\n"
    "  block: {type: thermal_mass, C: \"20 kJ/K\", T0: \"60 degC\", heat: \"1 kW\"}\n"
    "  amb: {type: fixed_temperature, T: \"25 degC\"}\n"
    "  skin: {type: conductor, a: jacket, b: block, G: {lookup: gc, x: pump.m_flow}}\n"
    "  loss: {type: conductor, a: block, b: amb, G: \"20 W/K\"}\n"
    "  warm: {type: heat_source, node: plenum, Q: \"200 W\"}\n"
    "simulation: {start: 0, stop: 100, rtol: 1e-7, atol: 1e-7}\n";

static const char *all_controllers =
    "vtm: 1\n"
    "name: jac_controllers\n"
    "tables:\n"
    "  tq: {x: {unit: K, values: [0, 100, 400]}, y: {unit: W, values: [0, 300, 200]}}\n"
    "components:\n"
    "  blk: {type: thermal_mass, C: \"10 kJ/K\", T0: \"30 degC\"}\n"
    "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
    "  leak: {type: conductor, a: blk, b: amb, G: \"10 W/K\"}\n"
    "  filt: {type: lag, input: blk.T, tau: \"20 s\"}\n"
    "  g: {type: gain, input: filt.y, k: 3}\n"
    "  mx: {type: max, inputs: [g.y, 900, blk.T]}\n"
    "  mn: {type: min, inputs: [mx.y, 1200]}\n"
    "  s: {type: sum, inputs: [mn.y, -800]}\n"
    "  sw: {type: switch, input: blk.T, on_above: \"60 degC\", off_below: \"40 degC\", on: 0, off: 500}\n"
    "  h1: {type: heat_source, node: blk, Q: sw.y}\n"
    "  h2: {type: heat_source, node: blk, Q: {lookup: tq, x: s.y}}\n"
    "  ctl: {type: pi, measured: blk.T, setpoint: \"50 degC\", kp: 10, ki: 0.5, limits: [0, 400]}\n"
    "  h3: {type: heat_source, node: blk, Q: ctl.y}\n"
    "  lk: {type: lookup, table: tq, x: g.y}\n"
    "  h4: {type: heat_source, node: blk, Q: lk.y}\n"
    "simulation: {start: 0, stop: 100}\n";

/* Machines in both modes (FORMAT.md 1.1): flow sources pumping (a liquid one
 * set by a lookup, a gas one by volume flow at a volume's density) and one the
 * pressures push through, a stopped pump and a stopped fan the flow drives,
 * a valve at a looked-up opening and one closed to its leakage. */
static const char *all_machines =
    "vtm: 1\n"
    "name: jac_machines\n"
    "media:\n"
    "  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"
    "  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
    "tables:\n"
    "  vt: {x: {unit: K, values: [300, 400]}, y: {unit: m^3/s, values: [0.001, 0.002]}}\n"
    "  op: {x: {unit: K, values: [300, 400]}, y: {values: [0.1, 0.6]}}\n"
    "components:\n"
    "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: \"80 degC\", reference: true, p0: \"1.5 bar\"}\n"
    "  src: {type: flow_source, from: tank, to: jacket, V_flow: {lookup: vt, x: jacket.T}, efficiency: 0.7}\n"
    "  jacket: {type: volume, medium: coolant, V: \"8 L\", T0: \"85 degC\", heat: \"5 kW\"}\n"
    "  hose: {type: resistance, from: jacket, to: tank, c2: 3.0e9}\n"
    "  idle: {type: pump, from: jacket, to: tank, speed: 0, R1: 2, R2: 1000, R3: 2.0e9, efficiency: 0.6}\n"
    "  part: {type: valve, from: jacket, to: tank, c2: 8.0e9, opening: {lookup: op, x: jacket.T}}\n"
    "  shut: {type: valve, from: jacket, to: tank, c2: 8.0e9, opening: 0}\n"
    "  ram: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  stopped: {type: fan, from: ram, to: box, speed: 0, R1: 0.004, R2: 0.01, R3: 15, efficiency: 0.4}\n"
    "  box: {type: volume, medium: air, V: \"0.05 m^3\", p0: \"101325 Pa\", T0: \"30 degC\"}\n"
    "  gsrc: {type: flow_source, from: box, to: box2, V_flow: \"0.2 m^3/s\", efficiency: 0.5}\n"
    "  box2: {type: volume, medium: air, V: \"0.05 m^3\", p0: \"101325 Pa\", T0: \"30 degC\"}\n"
    "  vent: {type: resistance, from: box2, to: out, c: 75, e: 2}\n"
    "  out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  push: {type: boundary, medium: air, p: \"102325 Pa\", T: \"25 degC\"}\n"
    "  msrc: {type: flow_source, from: push, to: box2, m_flow: \"0.05 kg/s\"}\n"
    "simulation: {start: 0, stop: 100, rtol: 1e-7, atol: 1e-7}\n";

/* Variables that must be positive / exactly zero at the reached state (so
 * that each mode is really checked). */
static void check_signs(vtm_sim *s, const char *const *positive, const char *const *zero)
{
    for (; positive && *positive; positive++) {
        double v = vtm_sim_var_value(s, vtm_sim_var_index(s, *positive));
        if (!(v > 0))
            print_error("%s = %g, want > 0\n", *positive, v);
        assert_true(v > 0);
    }
    for (; zero && *zero; zero++) {
        double v = vtm_sim_var_value(s, vtm_sim_var_index(s, *zero));
        if (v != 0)
            print_error("%s = %g, want 0\n", *zero, v);
        assert_true(v == 0);
    }
}

/* Load, run a little, and check at the reached state, a perturbed one and
 * with flows reversed. */
static void check_model_signs(const char *text, const char *name, double t_run,
                              const char *const *positive, const char *const *zero)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    assert_non_null(ctx);
    vtm_status st = vtm_model_load_string(ctx, text, name, ".", &m);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    st = vtm_sim_new(m, &s);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    st = vtm_sim_run(s, t_run);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    int n = s->n;
    double *y = malloc(sizeof(double) * n), *yp = malloc(sizeof(double) * n);
    memcpy(y, vtm__sim_y(s), sizeof(double) * n);
    memcpy(yp, vtm__sim_yp(s), sizeof(double) * n);
    double t = vtm_sim_time(s);
    check_signs(s, positive, zero);
    assert_int_equal(jaccheck(s, t, y, yp, "reached"), 0);
    /* a perturbed, inconsistent state: every unknown and derivative moved */
    srand(7);
    for (int i = 0; i < n; i++) {
        y[i] *= 1 + 0.02 * ((double)rand() / RAND_MAX - 0.5);
        yp[i] = yp[i] * 1.5 + 0.01 * ((double)rand() / RAND_MAX - 0.5);
    }
    assert_int_equal(jaccheck(s, t, y, yp, "perturbed"), 0);
    /* every flow reversed (away from zero, where upwinding switches) */
    int flows = 0;
    for (int i = 0; i < n; i++)
        if (strstr(s->uname[i], "m_flow")) {
            y[i] = -(fabs(y[i]) + 0.05);
            flows++;
        }
    if (flows)
        assert_int_equal(jaccheck(s, t, y, yp, "reversed"), 0);
    free(y);
    free(yp);
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

static void check_model(const char *text, const char *name, double t_run)
{
    check_model_signs(text, name, t_run, NULL, NULL);
}

static const char *const machines_pumping[] = {"src.power", "gsrc.power", "part.opening", NULL};
static const char *const machines_idle[] = {"idle.power", "stopped.power", "msrc.power", NULL};

/* A constant Gc of 1.2 kW/K: at the reached state the air side's C = m cp is
 * close to Gc, so the smooth minimum's band is in use. */
static const char *hx_const =
    "vtm: 1\n"
    "name: jac_hx\n"
    "media:\n"
    "  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"
    "  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
    "components:\n"
    "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: \"80 degC\", reference: true, p0: \"1.5 bar\"}\n"
    "  jacket: {type: volume, medium: coolant, V: \"8 L\", T0: \"85 degC\", heat: \"30 kW\"}\n"
    "  radtop: {type: volume, medium: coolant, V: \"3 L\", T0: \"84 degC\"}\n"
    "  pump: {type: pump, from: tank, to: jacket, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9}\n"
    "  hose: {type: resistance, from: jacket, to: radtop, c2: 3.0e9}\n"
    "  air_in: {type: boundary, medium: air, p: \"101425 Pa\", T: \"25 degC\"}\n"
    "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  radiator:\n"
    "    type: heat_exchanger\n"
    "    hot: {from: radtop, to: tank, c2: 5.0e9}\n"
    "    cold: {from: air_in, to: air_out, c: 70, e: 2}\n"
    "    Gc: \"1.2 kW/K\"\n"
    "simulation: {start: 0, stop: 100, rtol: 1e-7, atol: 1e-7}\n";

/* The heat exchanger `radiator` at chosen flows on each side: forward,
 * reversed, in the smooth minimum's band, and near zero (in the C1 zone
 * below m_s = 1e-3 kg/s, but not so near that a finite difference crosses
 * zero, where each side's downstream node swaps). */
static void check_hx_flows(const char *text, const char *name)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    assert_non_null(ctx);
    vtm_status st = vtm_model_load_string(ctx, text, name, ".", &m);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    st = vtm_sim_new(m, &s);
    assert_int_equal(st, VTM_OK);
    st = vtm_sim_run(s, 20);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    int n = s->n, ih = -1, ic = -1;
    for (int i = 0; i < n; i++) {
        if (!strcmp(s->uname[i], "radiator.hot.m_flow"))
            ih = i;
        if (!strcmp(s->uname[i], "radiator.cold.m_flow"))
            ic = i;
    }
    assert_true(ih >= 0 && ic >= 0);
    double *y = malloc(sizeof(double) * n), *yp = malloc(sizeof(double) * n);
    const double *y0 = vtm__sim_y(s);
    double mh = y0[ih], mc = y0[ic];
    if (!(mh > 0.05 && mc > 0.05))
        print_error("%s: reached flows hot %g, cold %g kg/s\n", name, mh, mc);
    assert_true(mh > 0.05 && mc > 0.05);
    /* {hot, cold} as multiples of the reached flows, or absolute (|f| < 0.01) */
    static const double cases[][2] = {
        {1, 1},      {-1, 1},     {1, -1},     {-1, -1},    {1, 3e-4},  {1, -3e-4},
        {1, 2e-6},   {1, -2e-6},  {3e-4, 1},   {-3e-4, 1},  {2e-6, 1},  {-2e-6, -1},
        {1, 0.97},   {1, 1.03},   {-1, -0.99}, {3e-4, 3e-4}, {-5e-4, 4e-4},
    };
    char what[96];
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        memcpy(y, y0, sizeof(double) * n);
        memcpy(yp, vtm__sim_yp(s), sizeof(double) * n);
        y[ih] = fabs(cases[k][0]) < 0.01 ? cases[k][0] : cases[k][0] * mh;
        y[ic] = fabs(cases[k][1]) < 0.01 ? cases[k][1] : cases[k][1] * mc;
        snprintf(what, sizeof what, "%s hot %g cold %g kg/s", name, y[ih], y[ic]);
        assert_int_equal(jaccheck(s, vtm_sim_time(s), y, yp, what), 0);
    }
    free(y);
    free(yp);
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

static void test_fluid_components(void **state) { check_model(all_fluid, "jac_fluid", 30); }
static void test_machines(void **state)
{
    check_model_signs(all_machines, "jac_machines", 30, machines_pumping, machines_idle);
}
static void test_machines_late(void **state)
{
    check_model_signs(all_machines, "jac_machines", 95, machines_pumping, machines_idle);
}
static void test_fluid_components_late(void **state) { check_model(all_fluid, "jac_fluid", 95); }
static void test_hx_table(void **state) { check_hx_flows(all_fluid, "jac_fluid"); }
static void test_hx_constant(void **state) { check_hx_flows(hx_const, "jac_hx"); }
static void test_controllers(void **state) { check_model(all_controllers, "jac_controllers", 40); }
static void test_controllers_late(void **state) { check_model(all_controllers, "jac_controllers", 99); }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fluid_components),
        cmocka_unit_test(test_fluid_components_late),
        cmocka_unit_test(test_machines),
        cmocka_unit_test(test_machines_late),
        cmocka_unit_test(test_hx_table),
        cmocka_unit_test(test_hx_constant),
        cmocka_unit_test(test_controllers),
        cmocka_unit_test(test_controllers_late),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
