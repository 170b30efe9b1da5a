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

/* The fluid components on media with property tables of T (issue 7 item 2):
 * water-glycol cp(T), rho(T) in the coolant loop (volumes, pump, resistance,
 * valve, heat exchanger), engine oil through a volume-flow source (rho(T) of
 * its inlet) and a resistance with the viscosity correction, air with cp(T)
 * in a gas volume. No start temperature sits on a
 * table row, where cp and rho have kinks. */
static const char *table_media =
    "vtm: 1\n"
    "name: jac_table_media\n"
    "media:\n"
    "  wg: {kind: liquid, library: water_glycol_50}\n"
    "  oil: {kind: liquid, library: engine_oil, T_ref: \"90 degC\"}\n"
    "  air: {kind: ideal_gas, library: air}\n"
    "components:\n"
    "  tank: {type: volume, medium: wg, V: \"2 L\", T0: \"81.3 degC\", reference: true, p0: \"1.5 bar\"}\n"
    "  jacket: {type: volume, medium: wg, V: \"8 L\", T0: \"86.7 degC\", heat: \"30 kW\", C_wall: \"5 kJ/K\"}\n"
    "  radtop: {type: volume, medium: wg, V: \"3 L\", T0: \"84.2 degC\"}\n"
    "  pump: {type: pump, from: tank, to: jacket, speed: \"300 rad/s\", R1: 2.0, R2: 3000, R3: 2.0e9, efficiency: 0.6}\n"
    "  hose: {type: resistance, from: jacket, to: radtop, c2: 3.0e9, c1: 1.0e5}\n"
    "  thermo: {type: thermostat, sensor: jacket, T_open: \"80 degC\", T_full: \"95 degC\", tau: \"5 s\"}\n"
    "  bypass: {type: valve, from: radtop, to: tank, c2: 8.0e9, opening: thermo.closing}\n"
    "  air_in: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  plenum: {type: volume, medium: air, V: \"0.05 m^3\", p0: \"101325 Pa\", T0: \"31.2 degC\", C_wall: \"1 kJ/K\"}\n"
    "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  radiator:\n"
    "    type: heat_exchanger\n"
    "    hot: {from: radtop, to: tank, c2: 5.0e9}\n"
    "    cold: {from: air_in, to: plenum, c: 75, e: 1.8}\n"
    "    Gc: \"1.5 kW/K\"\n"
    "  fan: {type: fan, from: plenum, to: air_out, speed: \"150 rad/s\", R1: 0.005, R2: 0.01, R3: 20, efficiency: 0.5}\n"
    "  sump: {type: volume, medium: oil, V: \"6 L\", T0: \"95.5 degC\", reference: true}\n"
    "  gallery: {type: volume, medium: oil, V: \"1 L\", T0: \"97.3 degC\", heat: \"3 kW\"}\n"
    "  oil_pump: {type: flow_source, from: sump, to: gallery, V_flow: \"30 L/min\", efficiency: 0.5}\n"
    "  oil_back: {type: resistance, from: gallery, to: sump, c2: 4.0e10, c1: 2.0e7, T_visc: \"90 degC\", n_visc: 0.25}\n"
    "  oil_cooler: {type: conductor, a: gallery, b: jacket, G: \"200 W/K\"}\n"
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
    "  pr: {type: product, inputs: [filt.y, blk.T, mn.y], k: \"-1e-6 W/K^3\"}\n"
    "  h5: {type: heat_source, node: blk, Q: pr.y}\n"
    "  qu: {type: quotient, u1: filt.y, u2: blk.T, k: \"-2 W\"}\n"
    "  h6: {type: heat_source, node: blk, Q: qu.y}\n"
    "  cl: {type: clamp, input: g.y, limits: [\"800 K\", \"2000 K\"]}\n"
    "  cq: {type: product, inputs: [cl.y], k: \"0.1 W/K\"}\n"
    "  h7: {type: heat_source, node: blk, Q: cq.y}\n"
    "  db: {type: dead_band, input: blk.T, limits: [\"10 degC\", \"20 degC\"]}\n"
    "  dq: {type: product, inputs: [db.y], k: \"-0.5 W/K\"}\n"
    "  h8: {type: heat_source, node: blk, Q: dq.y}\n"
    "  se: {type: select, condition: blk.T, threshold: \"0 degC\", a: pr.y, b: 0}\n"
    "  h9: {type: heat_source, node: blk, Q: se.y}\n"
    "  rl: {type: rate_limiter, input: pr.y, rate: \"20 W/s\", tau: \"3 s\", y0: \"-40 W\"}\n"
    "  h10: {type: heat_source, node: blk, Q: rl.y}\n"
    "  hot: {type: thermal_mass, C: \"10 kJ/K\", T0: \"90 degC\"}\n"
    "  cool: {type: conductor, a: hot, b: amb, G: \"50 W/K\"}\n"
    "  thh: {type: thermostat, sensor: hot, T_open: \"60 degC\", T_full: \"95 degC\", tau: \"5 s\", hysteresis: \"5 K\"}\n"
    "  tho: {type: thermostat, sensor: blk, T_open: \"25 degC\", T_full: \"45 degC\", tau: \"5 s\", hysteresis: \"2 K\"}\n"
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

/* The auxiliary parts (issue 7): fans driven through viscous clutches (slip
 * from a table of a body's temperature, one lagged), the slip heat into a
 * thermal mass and into an air volume; relief valves open (a fuel rail fed by
 * a flow source, on seed 002 eq. 7's loss, relieving to the tank), closed (a
 * rail below its set pressure, fed by a pump on eq. 7's loss too) and on a gas. */
static const char *all_aux =
    "vtm: 1\n"
    "name: jac_aux\n"
    "media:\n"
    "  diesel: {kind: liquid, rho: \"830 kg/m^3\", cp: \"2000 J/(kg*K)\"}\n"
    "  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
    "tables:\n"
    "  sl: {x: {unit: degC, values: [20, 60, 80]}, y: {values: [0.9, 0.5, 0.05]}}\n"
    "components:\n"
    "  body: {type: thermal_mass, C: \"2 kJ/K\", T0: \"50 degC\", heat: \"100 W\"}\n"
    "  air_in: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  box: {type: volume, medium: air, V: \"0.05 m^3\", p0: \"101325 Pa\", T0: \"30 degC\"}\n"
    "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  fan1: {type: fan, from: air_in, to: box, speed: clutch1.speed, R1: 0.005, R2: 0.01, R3: 20, efficiency: 0.5}\n"
    "  box2: {type: volume, medium: air, V: \"0.03 m^3\", p0: \"101325 Pa\", T0: \"30 degC\"}\n"
    "  fan2: {type: fan, from: air_in, to: box2, speed: clutch2.speed, R1: 0.004, R2: 0, R3: 25, efficiency: 0.6}\n"
    "  clutch1: {type: fan_clutch, speed_in: \"2000 rpm\", slip: {lookup: sl, x: body.T}, load_power: fan1.power, node: body}\n"
    "  clutch2: {type: fan_clutch, speed_in: \"1500 rpm\", slip: {lookup: sl, x: body.T}, load_power: fan2.power, node: box2, tau: \"3 s\"}\n"
    "  vent: {type: resistance, from: box, to: air_out, c: 75, e: 2}\n"
    "  vent2: {type: resistance, from: box2, to: air_out, c: 150, e: 2}\n"
    "  gas_relief: {type: relief_valve, from: box2, to: air_out, p_set: \"10 Pa\", k: \"500 Pa*s/m^3\"}\n"
    "  tank: {type: boundary, medium: diesel, p: \"1 bar\", T: \"40 degC\"}\n"
    "  supply: {type: flow_source, from: tank, to: rail, V_flow: \"4 L/min\", efficiency: 0.8, loss: hydraulic}\n"
    "  rail: {type: volume, medium: diesel, V: \"0.1 L\", T0: \"40 degC\"}\n"
    "  injectors: {type: flow_source, from: rail, to: engine, m_flow: \"0.01 kg/s\"}\n"
    "  engine: {type: boundary, medium: diesel, p: \"1 bar\", T: \"40 degC\"}\n"
    "  relief: {type: relief_valve, from: rail, to: tank, p_set: \"4 bar\", k: \"1e9 Pa*s/m^3\"}\n"
    "  low: {type: boundary, medium: diesel, p: \"1.5 bar\", T: \"45 degC\"}\n"
    "  pipe: {type: resistance, from: low, to: rail2, c2: 1e10}\n"
    "  rail2: {type: volume, medium: diesel, V: \"0.1 L\", T0: \"40 degC\"}\n"
    "  boost: {type: pump, from: low, to: rail2, speed: \"300 rad/s\", R1: 2, R3: 2e9, efficiency: 0.7, loss: hydraulic}\n"
    "  shut: {type: relief_valve, from: rail2, to: tank, p_set: \"3 bar\", k: \"1e9 Pa*s/m^3\"}\n"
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
static const char *const aux_positive[] = {"relief.open", "gas_relief.open", "clutch1.Q",
                                           "clutch2.Q", "supply.power", "shut.m_flow", "boost.power", NULL};
static const char *const aux_zero[] = {"shut.open", NULL};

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


/* ---- states on a switch: one-sided differences (jaccheck.c) ---------------- */

/* A fan between a volume and a boundary at one pressure (rise 0), so its
 * hydraulic power x = dp q is 0 whatever the flow: the shaft-power switch
 * P = x s(x/eps)/efficiency sits exactly at the state. Here eps = R1 rho w^2
 * m_d = 0.015 W while a 0.1 Pa finite-difference step in p moves x by
 * 0.08 W (flow 0.94 kg/s), so a central difference straddles the C1 zone
 * and sees the slope of P above it halved (-0.395 in `vtm check
 * --jacobian` of the contract's 03_fan_pi at reversed flows); the analytic
 * dP/dp is exactly 0 there, as the one-sided difference on the idle side
 * shows. A plain resistance loop joins it, every flow exactly 0. */
static const char *on_switch =
    "vtm: 1\n"
    "name: jac_switch\n"
    "media:\n"
    "  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"
    "  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
    "components:\n"
    "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: \"80 degC\", reference: true, p0: \"1.5 bar\"}\n"
    "  jacket: {type: volume, medium: coolant, V: \"8 L\", T0: \"85 degC\"}\n"
    "  hot: {type: volume, medium: coolant, V: \"3 L\", T0: \"95 degC\"}\n"
    "  r1: {type: resistance, from: tank, to: jacket, c2: 3.0e9, c1: 1.0e5}\n"
    "  r2: {type: resistance, from: jacket, to: hot, c2: 3.0e9}\n"
    "  r3: {type: resistance, from: hot, to: tank, c: 2.0e5, e: 1.8}\n"
    "  air_in: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  plenum: {type: volume, medium: air, V: \"0.05 m^3\", p0: \"101325 Pa\", T0: \"30 degC\"}\n"
    "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"35 degC\"}\n"
    "  grille: {type: resistance, from: air_in, to: plenum, c: 75, e: 2}\n"
    "  fan: {type: fan, from: plenum, to: box, speed: \"50 rad/s\", R1: 0.005, R2: 0.01, R3: 20, efficiency: 0.5}\n"
    "  box: {type: volume, medium: air, V: \"0.02 m^3\", p0: \"101325 Pa\", T0: \"35 degC\"}\n"
    "  vent: {type: resistance, from: box, to: air_out, c: 75, e: 2}\n"
    "simulation: {start: 0, stop: 10}\n";

static int unknown(vtm_sim *s, const char *name)
{
    for (int i = 0; i < s->n; i++)
        if (!strcmp(s->uname[i], name))
            return i;
    fail_msg("no unknown %s", name);
    return -1;
}

/* The resistance r2 with a wrong entry: d(jacket.energy)/d(m) off by
 * 1000 W/(kg/s), which matches neither one-sided difference at m = 0. */
static const vtm_type *r2_type;
static void wrong_jacobian(vtm_comp *c, vtm_eval *ev)
{
    r2_type->jacobian(c, ev);
    const vtm_branch *br = vtm__host_api.data(c);
    vtm__host_api.jac_add(ev, vtm__host_api.node_info(br->a)->energy_eq, br->m, 1000.0, 0);
}

/* Every flow exactly 0 (the initial values): each branch's upwind node (its
 * carried enthalpy and the density of its law) switches at the state. */
static void test_zero_flow(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    assert_non_null(ctx);
    assert_int_equal(vtm_model_load_string(ctx, on_switch, "jac_switch", ".", &m), VTM_OK);
    int bad = -1;
    assert_int_equal(vtm_model_check_jacobian(m, 1e-4, stdout, &bad), VTM_OK);
    assert_int_equal(bad, 0);
    assert_int_equal(vtm__build(m, &s), VTM_OK);
    int n = s->n, mr2 = unknown(s, "r2.m_flow");
    double *y = malloc(sizeof(double) * n), *yp = malloc(sizeof(double) * n);
    memcpy(y, s->y0, sizeof(double) * n);
    memcpy(yp, s->yp0, sizeof(double) * n);
    for (int b = 0; b < s->nbranches; b++)
        assert_true(y[s->branches[b]->m] == 0);
    assert_int_equal(jaccheck(s, 0, y, yp, "zero flow"), 0);
    /* within a step of zero, on either side */
    y[mr2] = 3e-9;
    assert_int_equal(jaccheck(s, 0, y, yp, "r2 at +3e-9 kg/s"), 0);
    y[mr2] = -3e-9;
    assert_int_equal(jaccheck(s, 0, y, yp, "r2 at -3e-9 kg/s"), 0);
    /* a wrong entry at zero flow is still caught, and only it */
    int k = -1;
    for (int c = 0; c < s->ncomps; c++)
        if (!strcmp(s->comps[c].def->name, "r2"))
            k = c;
    assert_true(k >= 0);
    vtm_type wrong = *s->comps[k].type;
    r2_type = s->comps[k].type;
    wrong.jacobian = wrong_jacobian;
    s->comps[k].type = &wrong;
    for (int side = -1; side <= 1; side++) {
        y[mr2] = side * 3e-9;
        vtm__jacbad worst[4];
        int nb = vtm__jaccheck(s, -1, 0, y, yp, 2e-5, worst, 4, NULL);
        assert_int_equal(nb, 1);
        assert_int_equal(worst[0].unknown, mr2);
        assert_string_equal(s->ename[worst[0].eq], "jacket.energy");
        assert_true(fabs(worst[0].analytic - worst[0].fd) > 999);
    }
    s->comps[k].type = r2_type;
    free(y);
    free(yp);
    vtm__sim_destroy(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

/* The fan with rise 0 and its flow reversed (x = 0 on the switch), and in
 * the C1 zone 0 < x < eps pumping forward and pumping reversed (dp < 0,
 * m < 0: the shaft power goes to `from`), where central differences are
 * exact and check every partial of P: p, T of the upwind node through rho
 * in q and eps, m, and the downstream node's energy. */
static void test_fan_switch(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    assert_non_null(ctx);
    assert_int_equal(vtm_model_load_string(ctx, on_switch, "jac_switch", ".", &m), VTM_OK);
    assert_int_equal(vtm__build(m, &s), VTM_OK);
    int n = s->n, mf = unknown(s, "fan.m_flow"), pp = unknown(s, "plenum.p");
    int mg = unknown(s, "grille.m_flow");
    double *y = malloc(sizeof(double) * n), *yp = malloc(sizeof(double) * n);
    memcpy(y, s->y0, sizeof(double) * n);
    memcpy(yp, s->yp0, sizeof(double) * n);
    assert_true(y[pp] == 101325);
    char what[96];
    static const double flows[] = {-0.94, 0.94, -0.3};
    for (size_t k = 0; k < 3; k++) {
        y[mf] = y[mg] = flows[k];
        snprintf(what, sizeof what, "fan at rise 0, %g kg/s", flows[k]);
        assert_int_equal(jaccheck(s, 0, y, yp, what), 0);
    }
    /* x = eps / 2: eps = (R1 rho w^2 + 2 |R2 w| m_d) m_d / rho with rho =
     * p/(R T) of the upwind node; rise = p_box - p_plenum = x rho / m */
    double R = 8.314462618 / 0.02897, w = 50, md = 1e-3;
    int fan = -1, pb = unknown(s, "box.p"), mv = unknown(s, "vent.m_flow");
    for (int c = 0; c < s->ncomps; c++)
        if (!strcmp(s->comps[c].def->name, "fan"))
            fan = c;
    assert_true(fan >= 0);
    double *J = malloc(sizeof(double) * (s->nnz + 1)), *F1 = malloc(sizeof(double) * s->neq),
           *F2 = malloc(sizeof(double) * s->neq);
    for (int dir = -1; dir <= 1; dir += 2) {
        double mm = dir * 2e-3, Tup = dir > 0 ? 303.15 : 308.15;
        int up = dir > 0 ? pp : pb, other = dir > 0 ? pb : pp;
        y[up] = 101325;
        for (int it = 0; it < 5; it++) {
            double rho = y[up] / (R * Tup);
            double eps = (0.005 * rho * w * w + 2 * 0.01 * w * md) * md / rho;
            y[other] = y[up] + (dir > 0 ? 1 : -1) * 0.5 * eps * rho / mm;
        }
        y[mf] = y[mg] = y[mv] = mm;
        snprintf(what, sizeof what, "fan in its C1 zone, %g kg/s, rise %.6f Pa", mm, y[pb] - y[pp]);
        assert_int_equal(jaccheck(s, 0, y, yp, what), 0);
        /* the row's scale (the carried enthalpy, cp T) hides P's partials from
         * that check: the downstream node's energy row of the fan alone, every
         * column, to 1e-6 of itself + 1e-10: rho's part of dP/dp is 1.5e-7 (a missing
         * -m/rho^2 in q fails here); P is a quartic in x, exact across steps this small.
         * (eps's rho partial reaches dP/dp as 3e-12: not seen, and negligible.) */
        const char *down = dir > 0 ? "box.energy" : "plenum.energy";
        int eq = -1, seen = 0;
        for (int i = 0; i < s->neq; i++)
            if (!strcmp(s->ename[i], down))
                eq = i;
        assert_true(eq >= 0);
        assert_int_equal(vtm__jacobian_of(s, fan, 0, y, yp, 0.0, J), 0);
        for (int j = 0; j < n; j++) {
            double an = 0;
            for (long k = s->colptr[j]; k < s->colptr[j + 1]; k++)
                if (s->rowind[k] == eq)
                    an = J[k];
            double save = y[j], h = 1e-9 * fmax(fabs(save), 1);
            y[j] = save + h;
            assert_int_equal(vtm__residual_of(s, fan, 0, y, yp, F1), 0);
            y[j] = save - h;
            assert_int_equal(vtm__residual_of(s, fan, 0, y, yp, F2), 0);
            y[j] = save;
            double fd = (F1[eq] - F2[eq]) / (2 * h);
            if (fd != 0 || an != 0)
                printf("%s: d(%s)/d(%s) analytic %.10g, fd %.10g\n", what, down, s->uname[j], an, fd);
            seen += j == pp || j == pb ? fabs(fd) > 1e-4 : 0;
            assert_true(fabs(an - fd) <= 1e-6 * fabs(fd) + 1e-10);
        }
        assert_int_equal(seen, 2); /* P depends on both pressures */
    }
    free(J);
    free(F1);
    free(F2);
    free(y);
    free(yp);
    vtm__sim_destroy(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

/* A fan's rise is continuous through zero flow although its inlet, and with it
 * rho in R1 rho |w| w, swaps there: between plenum (30 degC) and box (35 degC)
 * the upwind density alone made the momentum residual jump by R1 w^2 (rho_a -
 * rho_b) = 0.24 Pa at 50 rad/s. At +-1e-12 kg/s it now differs by what the
 * flow terms give, far below that; at 2e-3 kg/s (beyond the blend) the rise
 * uses the inlet's density exactly. */
static void test_fan_rise_through_zero(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    assert_int_equal(vtm_model_load_string(ctx, on_switch, "jac_switch", ".", &m), VTM_OK);
    assert_int_equal(vtm__build(m, &s), VTM_OK);
    int n = s->n, mf = unknown(s, "fan.m_flow"), fan = -1, eq = -1;
    for (int c = 0; c < s->ncomps; c++)
        if (!strcmp(s->comps[c].def->name, "fan"))
            fan = c;
    for (int i = 0; i < s->neq; i++)
        if (s->eowner[i] == fan && strstr(s->ename[i], "momentum"))
            eq = i;
    assert_true(fan >= 0 && eq >= 0);
    double *y = malloc(sizeof(double) * n), *yp = malloc(sizeof(double) * n);
    double *Fp = malloc(sizeof(double) * s->neq), *Fm = malloc(sizeof(double) * s->neq);
    memcpy(y, s->y0, sizeof(double) * n);
    memcpy(yp, s->yp0, sizeof(double) * n);
    y[mf] = 1e-12;
    assert_int_equal(vtm__residual_of(s, fan, 0, y, yp, Fp), 0);
    y[mf] = -1e-12;
    assert_int_equal(vtm__residual_of(s, fan, 0, y, yp, Fm), 0);
    double R = 8.314462618 / 0.02897, ra = 101325 / (R * 303.15), rb = 101325 / (R * 308.15);
    double jump = 0.005 * 50 * 50 * (ra - rb);
    assert_true(jump > 0.2);
    assert_true(fabs(Fp[eq] - Fm[eq]) < 1e-6 * jump);
    /* beyond the blend: R1 rho_inlet w^2 exactly (rise - law with dp = 0: F = -law) */
    double mm = 2e-3;
    y[mf] = mm;
    assert_int_equal(vtm__residual_of(s, fan, 0, y, yp, Fp), 0);
    double reg = sqrt(mm * mm + 1e-6) * mm; /* |m| m regularised, m_d = 1e-3 kg/s */
    double law = 0.005 * ra * 2500 + 2 * 0.01 * 50 * mm - 20 * reg / ra;
    assert_true(fabs(-Fp[eq] - law) < 1e-9 * law);
    free(Fp);
    free(Fm);
    free(y);
    free(yp);
    vtm__sim_destroy(s);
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
static void test_table_media(void **state) { check_model(table_media, "jac_table_media", 30); }
static void test_hx_table(void **state) { check_hx_flows(all_fluid, "jac_fluid"); }
static void test_hx_constant(void **state) { check_hx_flows(hx_const, "jac_hx"); }
static void test_controllers(void **state) { check_model(all_controllers, "jac_controllers", 40); }
static void test_controllers_late(void **state) { check_model(all_controllers, "jac_controllers", 99); }
static void test_aux(void **state)
{
    check_model_signs(all_aux, "jac_aux", 30, aux_positive, aux_zero);
}


/* vtm check --jacobian on each model above: the Jacobian at its six states and
 * dF/dp, d(derived)/dp and dy0/dp of every parameter with exact
 * sensitivities (jaccheck.c, vtm__senscheck) against central differences. */
static void test_model_check_all(void **state)
{
    (void)state;
    const char *const texts[] = {all_fluid, all_controllers, all_machines, hx_const, on_switch,
                                 all_aux, table_media};
    for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
        vtm_ctx *ctx = vtm_ctx_new();
        vtm_model *m = NULL;
        assert_non_null(ctx);
        assert_int_equal(vtm_model_load_string(ctx, texts[i], "check", ".", &m), VTM_OK);
        int bad = -1;
        vtm_status st = vtm_model_check_jacobian(m, 1e-4, stdout, &bad);
        if (st)
            print_error("%s\n", vtm_errmsg(ctx));
        assert_int_equal(st, VTM_OK);
        assert_int_equal(bad, 0);
        vtm_model_free(m);
        vtm_ctx_free(ctx);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_model_check_all),
        cmocka_unit_test(test_fluid_components),
        cmocka_unit_test(test_fluid_components_late),
        cmocka_unit_test(test_machines),
        cmocka_unit_test(test_machines_late),
        cmocka_unit_test(test_table_media),
        cmocka_unit_test(test_hx_table),
        cmocka_unit_test(test_hx_constant),
        cmocka_unit_test(test_controllers),
        cmocka_unit_test(test_controllers_late),
        cmocka_unit_test(test_aux),
        cmocka_unit_test(test_zero_flow),
        cmocka_unit_test(test_fan_switch),
        cmocka_unit_test(test_fan_rise_through_zero),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
