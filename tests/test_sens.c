/*
 * test_sens.c -- IDAS forward parameter sensitivities (sens.c).
 *
 *   lumped block (contract 01/07): C dT/dt = Q - G (T - Ta), T(0) = T0, so
 *     T = Tinf + (T0 - Tinf) e^(-a t),  a = G/C,  Tinf = Ta + Q/G, and
 *     dT/dQ  = (1 - e^(-a t)) / G            dT/dT0 = e^(-a t)
 *     dT/dTa = 1 - e^(-a t)
 *     dT/dG  = -Q/G^2 (1 - e^(-a t)) - (T0 - Tinf) e^(-a t) t / C
 *     dT/dC  = (T0 - Tinf) e^(-a t) G t / C^2
 *   and the conductor's Q = G (T - Ta): dQ/dG = T - Ta + G dT/dG;
 *   a fluid loop (volume, pump, valve, heat exchanger ...): sensitivities
 *     against central differences of whole runs;
 *   models with events (a thermostat that opens, a switch that cycles): the
 *     same, the switch through the sensitivities' jump at each switching.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include <idas/idas.h>
#include <nvector/nvector_serial.h>

#include "internal.h"

typedef struct sensrun {
    vtm_ctx *ctx;
    vtm_model *m;
    vtm_sim *s;
} sensrun;

/* Component.parameter names -> indices. */
static void param_index(vtm_model *m, const char *name, int *ci, int *pi)
{
    char buf[128];
    snprintf(buf, sizeof buf, "%s", name);
    char *dot = strchr(buf, '.');
    assert_non_null(dot);
    *dot = 0;
    *ci = vtm__model_comp(m, buf);
    assert_true(*ci >= 0);
    const vtm_type *t = m->comps[*ci].type;
    *pi = -1;
    for (int i = 0; t->params[i].name; i++)
        if (!strcmp(t->params[i].name, dot + 1))
            *pi = i;
    assert_true(*pi >= 0);
}

static void open_model(sensrun *r, const char *text)
{
    r->s = NULL;
    r->ctx = vtm_ctx_new();
    assert_non_null(r->ctx);
    vtm_status st = vtm_model_load_string(r->ctx, text, "test.yaml", ".", &r->m);
    if (st)
        print_error("%s\n", vtm_errmsg(r->ctx));
    assert_int_equal(st, VTM_OK);
}

/* Build, declare the sensitivity parameters, start. */
static vtm_status start_sens(sensrun *r, int np, const char *const *names)
{
    int ci[16], pi[16];
    assert_true(np <= 16);
    for (int k = 0; k < np; k++)
        param_index(r->m, names[k], &ci[k], &pi[k]);
    vtm_status st = vtm__build(r->m, &r->s);
    if (st)
        print_error("%s\n", vtm_errmsg(r->ctx));
    assert_int_equal(st, VTM_OK);
    if ((st = vtm__sens_setup(r->s, np, ci, pi)))
        return st;
    st = vtm__solver_start(r->s);
    if (st)
        print_error("%s\n", vtm_errmsg(r->ctx));
    assert_int_equal(st, VTM_OK);
    return VTM_OK;
}

static void close_run(sensrun *r)
{
    vtm__sim_free(r->s);
    r->s = NULL;
    vtm_model_free(r->m);
    vtm_ctx_free(r->ctx);
}

static void run_to(sensrun *r, double t)
{
    vtm_status st = vtm_sim_run(r->s, t);
    if (st)
        print_error("%s\n", vtm_errmsg(r->ctx));
    assert_int_equal(st, VTM_OK);
}

static const char *lumped =
    "vtm: 1\nname: t\n"
    "components:\n"
    "  block:   {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
    "  ambient: {type: fixed_temperature, T: \"15 degC\"}\n"
    "  heater:  {type: heat_source, node: block, Q: \"2 kW\"}\n"
    "  skin:    {type: conductor, a: block, b: ambient, G: \"40 W/K\"}\n"
    "simulation: {start: 0, stop: \"5000 s\", rtol: 1e-9, atol: 1e-9}\n";

static double relerr(double a, double b, double scale)
{
    return fabs(a - b) / fmax(fabs(b), scale);
}

static void test_lumped_analytic(void **state)
{
    (void)state;
    sensrun r;
    open_model(&r, lumped);
    static const char *const names[] = {"skin.G", "block.C", "block.T0", "heater.Q",
                                        "ambient.T"};
    assert_int_equal(start_sens(&r, 5, names), VTM_OK);
    double C = 50e3, G = 40, Q = 2000, Ta = 288.15, T0 = 293.15, Tinf = Ta + Q / G, a = G / C;
    int iT = vtm__var_find(r.s, "block.T"), iQ = vtm__var_find(r.s, "skin.Q");
    assert_true(iT >= 0 && iQ >= 0);
    double worst = 0;
    const double times[] = {0, 10, 300, 1250, 2500, 5000};
    for (int j = 0; j < 6; j++) {
        double t = times[j];
        if (t > 0)
            run_to(&r, t);
        double e = exp(-a * t), T = Tinf + (T0 - Tinf) * e;
        double want[5] = {
            -Q / (G * G) * (1 - e) - (T0 - Tinf) * e * t / C,
            (T0 - Tinf) * e * G * t / (C * C),
            e,
            (1 - e) / G,
            1 - e,
        };
        /* a scale per parameter (the derivative's size over the run) for
         * derivatives that start at zero */
        double scale[5] = {0.5, 1e-4, 1, 0.02, 1};
        double got[5];
        assert_int_equal(vtm__sens_var(r.s, t, iT, got), VTM_OK);
        for (int k = 0; k < 5; k++) {
            double err = relerr(got[k], want[k], 1e-6 * scale[k]);
            if (err > worst)
                worst = err;
            if (err > 1e-6)
                print_error("t = %g: dT/d%s = %.12g, analytic %.12g (rel %.3g)\n", t, names[k],
                            got[k], want[k], err);
            assert_true(err <= 1e-6);
        }
        /* the derived heat flow: explicit in G, through T for all */
        double dQ[5];
        assert_int_equal(vtm__sens_var(r.s, t, iQ, dQ), VTM_OK);
        double wantQG = (T - Ta) + G * want[0];
        assert_true(relerr(dQ[0], wantQG, 1e-3) <= 1e-6);
        assert_true(relerr(dQ[4], G * (want[4] - 1), 1e-3) <= 1e-6);
    }
    print_message("lumped: worst relative error of dT/dp %.3g\n", worst);
    close_run(&r);
}

/* By names: the same numbers; a name that is no parameter is refused. */
static void test_by_names(void **state)
{
    (void)state;
    sensrun r;
    open_model(&r, lumped);
    assert_int_equal(vtm__build(r.m, &r.s), VTM_OK);
    static const char *const bad[] = {"skin.G", "skin.H"};
    assert_int_equal(vtm__sens_setup_names(r.s, 2, bad), VTM_ENOTFOUND);
    assert_non_null(strstr(vtm_errmsg(r.ctx), "skin.H"));
    static const char *const names[] = {"block.T0", "skin.G"};
    assert_int_equal(vtm__sens_setup_names(r.s, 2, names), VTM_OK);
    assert_int_equal(vtm__solver_start(r.s), VTM_OK);
    run_to(&r, 1250);
    double d[2], e = exp(-40.0 / 50e3 * 1250), Tinf = 288.15 + 2000.0 / 40;
    assert_int_equal(vtm__sens_var(r.s, 1250, vtm__var_find(r.s, "block.T"), d), VTM_OK);
    assert_true(relerr(d[0], e, 1e-6) <= 1e-6);
    assert_true(relerr(d[1], -2000.0 / 1600 * (1 - e) - (293.15 - Tinf) * e * 1250 / 50e3, 1e-6) <= 1e-6);
    /* after the start it is refused */
    assert_int_equal(vtm__sens_setup_names(r.s, 1, names), VTM_EINVAL);
    close_run(&r);
}

/* Many parameters at once (in groups of VTM__SENS_GROUP): 20 heaters on the
 * block, a sum of their heat as a derived variable, every Q a parameter:
 * dT/dQ_i = (1 - e^(-a t)) / G for each, d(sum)/dQ_i = 1. */
static void test_many(void **state)
{
    (void)state;
    char text[8192], names_buf[20][16];
    const char *names[20];
    int len = snprintf(text, sizeof text,
                       "vtm: 1\nname: many\ncomponents:\n"
                       "  block:   {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
                       "  ambient: {type: fixed_temperature, T: \"15 degC\"}\n"
                       "  skin:    {type: conductor, a: block, b: ambient, G: \"40 W/K\"}\n"
                       "  total:   {type: sum, inputs: [");
    for (int i = 0; i < 20; i++)
        len += snprintf(text + len, sizeof text - len, "%sh%d.Q", i ? ", " : "", i);
    len += snprintf(text + len, sizeof text - len, "]}\n");
    for (int i = 0; i < 20; i++) {
        len += snprintf(text + len, sizeof text - len,
                        "  h%d: {type: heat_source, node: block, Q: \"%d W\"}\n", i, 50 + 10 * i);
        snprintf(names_buf[i], sizeof names_buf[i], "h%d.Q", i);
        names[i] = names_buf[i];
    }
    snprintf(text + len, sizeof text - len, "simulation: {stop: 1000, rtol: 1e-9, atol: 1e-9}\n");
    sensrun r;
    open_model(&r, text);
    assert_int_equal(vtm__build(r.m, &r.s), VTM_OK);
    assert_int_equal(vtm__sens_setup_names(r.s, 20, names), VTM_OK);
    assert_int_equal(vtm__solver_start(r.s), VTM_OK);
    run_to(&r, 700);
    double d[20], e = exp(-40.0 / 50e3 * 700);
    assert_int_equal(vtm__sens_var(r.s, 700, vtm__var_find(r.s, "block.T"), d), VTM_OK);
    for (int i = 0; i < 20; i++)
        assert_true(relerr(d[i], (1 - e) / 40, 1e-9) <= 1e-6);
    assert_int_equal(vtm__sens_var(r.s, 700, vtm__var_find(r.s, "total.y"), d), VTM_OK);
    for (int i = 0; i < 20; i++)
        assert_true(fabs(d[i] - 1) <= 1e-12);
    close_run(&r);
}

/* Sensitivities out of the error test (vtm__sens_errcon off): the states'
 * steps only; on the lumped block still within 1e-5 of the closed form. */
static void test_no_errcon(void **state)
{
    (void)state;
    sensrun r;
    open_model(&r, lumped);
    assert_int_equal(vtm__build(r.m, &r.s), VTM_OK);
    static const char *const names[] = {"skin.G", "block.C"};
    assert_int_equal(vtm__sens_setup_names(r.s, 2, names), VTM_OK);
    assert_int_equal(vtm__sens_errcon(r.s, 0), VTM_OK);
    assert_int_equal(vtm__solver_start(r.s), VTM_OK);
    double C = 50e3, G = 40, Q = 2000, T0 = 293.15, Tinf = 288.15 + Q / G, a = G / C, worst = 0;
    for (double t = 500; t <= 5000; t += 1500) {
        run_to(&r, t);
        double d[2], e = exp(-a * t);
        assert_int_equal(vtm__sens_var(r.s, t, vtm__var_find(r.s, "block.T"), d), VTM_OK);
        worst = fmax(worst, relerr(d[0], -Q / (G * G) * (1 - e) - (T0 - Tinf) * e * t / C, 1e-6));
        worst = fmax(worst, relerr(d[1], (T0 - Tinf) * e * G * t / (C * C), 1e-6));
    }
    print_message("lumped, sensitivities out of the error test: worst relative error %.3g\n", worst);
    assert_true(worst <= 1e-5);
    close_run(&r);
}

/* A type built against the header before param_sens (struct_size the old
 * layout's): the host never reads the field (here a poisoned callback in the
 * bytes past the old size), refuses its QUANTITY parameters, and still takes
 * the model's signal constants. */
extern const vtm_type vtm__type_thermal_mass;
static int poisoned_calls;
static int poisoned(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    (void)c;
    (void)ev;
    (void)rq;
    poisoned_calls++;
    return 0;
}

static void test_old_layout(void **state)
{
    (void)state;
    static vtm_type old;
    old = vtm__type_thermal_mass;
    old.name = "old_mass";
    old.struct_size = VTM_TYPE_SIZE_V1;
    old.param_sens = poisoned;
    sensrun r;
    r.s = NULL;
    r.ctx = vtm_ctx_new();
    assert_non_null(r.ctx);
    r.ctx->reg.open = 1;
    assert_int_equal(vtm__host_api.register_type(&r.ctx->reg, &old), VTM_OK);
    r.ctx->reg.open = 0;
    const char *text = "vtm: 1\nname: old\ncomponents:\n"
                       "  block:   {type: old_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
                       "  ambient: {type: fixed_temperature, T: \"15 degC\"}\n"
                       "  skin:    {type: conductor, a: block, b: ambient, G: \"40 W/K\"}\n"
                       "simulation: {stop: 100, rtol: 1e-9, atol: 1e-9}\n";
    assert_int_equal(vtm_model_load_string(r.ctx, text, "old.yaml", ".", &r.m), VTM_OK);
    static const char *const refused[] = {"block.C"}, *const taken[] = {"skin.G"};
    assert_int_equal(vtm__build(r.m, &r.s), VTM_OK);
    assert_int_equal(vtm__sens_setup_names(r.s, 1, refused), VTM_EINVAL);
    assert_non_null(strstr(vtm_errmsg(r.ctx), "no exact dF/dp"));
    assert_int_equal(vtm__sens_setup_names(r.s, 1, taken), VTM_OK);
    assert_int_equal(vtm__solver_start(r.s), VTM_OK);
    run_to(&r, 100);
    double d;
    assert_int_equal(vtm__sens_var(r.s, 100, vtm__var_find(r.s, "block.T"), &d), VTM_OK);
    double e = exp(-40.0 / 50e3 * 100);
    assert_true(relerr(d, -(293.15 - 288.15) * e * 100 / 50e3, 1e-9) <= 1e-6);
    int bad = -1;
    assert_int_equal(vtm_model_check_jacobian(r.m, 1e-4, NULL, &bad), VTM_OK);
    assert_int_equal(bad, 0);
    assert_int_equal(poisoned_calls, 0);
    close_run(&r);
}

/* Parameters without an exact dF/dp are refused with a message. */
static void test_refused(void **state)
{
    (void)state;
    sensrun r;
    open_model(&r,
               "vtm: 1\nname: t\n"
               "components:\n"
               "  block:   {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
               "  ambient: {type: fixed_temperature, T: \"15 degC\"}\n"
               "  heater:  {type: heat_source, node: block, Q: skin.Q}\n"
               "  skin:    {type: conductor, a: block, b: ambient, G: \"40 W/K\"}\n"
               "  sw:      {type: switch, input: block.T, on_above: 300, off_below: 290}\n"
               "simulation: {stop: 10}\n");
    static const char *const names[] = {"heater.Q"};
    assert_int_equal(start_sens(&r, 1, names), VTM_EINVAL);
    assert_non_null(strstr(vtm_errmsg(r.ctx), "heater.Q"));
    assert_non_null(strstr(vtm_errmsg(r.ctx), "not a constant"));
    vtm__sim_free(r.s);
    r.s = NULL;
    static const char *const names2[] = {"block.C", "sw.on_above"};
    assert_int_equal(start_sens(&r, 2, names2), VTM_EINVAL);
    assert_non_null(strstr(vtm_errmsg(r.ctx), "sw.on_above"));
    assert_non_null(strstr(vtm_errmsg(r.ctx), "no exact dF/dp"));
    close_run(&r);
}


/* ---- against central differences of whole runs ---------------------------------- */

/* The variables at the times from one run with parameter values (NULL: as
 * written); sens: also their sensitivities [var][time][param]. The runs
 * without (the central differences) solve the full system, the references
 * of the sensitivity runs, which go through the structural reduction: a
 * reduced run's difference from the full one is within solver tolerance
 * (test_reduce), but where v hardly moves with p (radiator.Q with bypass.c2:
 * 5e-7 of Q for h = 1e-3 c2) that error is all a difference sees (5e-5 of
 * it for reduced runs, 1e-5 for full ones), while the reduced and the full
 * sensitivities agree to 1e-9 (test_reduced_sensitivities). */
static void run_at(const char *text, int np, const char *const *names, const double *values,
                   int nv, const char *const *vars, int nt, const double *times, double *out,
                   double *sens)
{
    sensrun r;
    open_model(&r, text);
    for (int k = 0; values && k < np; k++)
        assert_int_equal(vtm_model_set_param(r.m, names[k], values[k]), VTM_OK);
    if (!sens)
        r.m->reduce = 0;
    if (sens)
        assert_int_equal(start_sens(&r, np, names), VTM_OK);
    else
        assert_int_equal(start_sens(&r, 0, NULL), VTM_OK);
    for (int j = 0; j < nt; j++) {
        run_to(&r, times[j]);
        for (int i = 0; i < nv; i++) {
            int vi = vtm__var_find(r.s, vars[i]);
            assert_true(vi >= 0);
            out[i * nt + j] = vtm_sim_var_value(r.s, vi);
            if (sens)
                assert_int_equal(vtm__sens_var(r.s, times[j], vi, sens + ((size_t)i * nt + j) * np),
                                 VTM_OK);
        }
    }
    close_run(&r);
}

/* Sensitivities against (v(p + h) - v(p - h)) / 2h of whole runs, h = rel_h |p|.
 * Each run carries its own error (~1e-9 |v| at rtol 1e-12; at rtol 1e-10 and
 * h = 1e-4 |p| the differences scattered by 3e-4), so an entry passes when
 *   |sens - fd| <= tol max(|fd|, floor B / |p|) + 1e-9 |v| / h,
 * B the largest |dv/dp_q p_q| of that variable and time. Returns the worst
 * |sens - fd| / |fd| over the entries with |fd| above 100 times that noise;
 * *nbad counts the entries that fail. */
static double compare_fd(const char *text, int np, const char *const *names, int nv,
                         const char *const *vars, int nt, const double *times, double rel_h,
                         double tol, double floor, int *nbad)
{
    *nbad = 0;
    double *v = calloc((size_t)nv * nt, sizeof(double)), *S = calloc((size_t)nv * nt * np, sizeof(double)),
           *vp = calloc((size_t)nv * nt, sizeof(double)), *vm = calloc((size_t)nv * nt, sizeof(double)),
           *p0 = calloc((size_t)np, sizeof(double)), *pv = calloc((size_t)np, sizeof(double));
    assert_non_null(v && S && vp && vm && p0 && pv);
    sensrun r;
    open_model(&r, text);
    for (int k = 0; k < np; k++)
        assert_int_equal(vtm_model_get_param(r.m, names[k], &p0[k]), VTM_OK);
    close_run(&r);
    run_at(text, np, names, NULL, nv, vars, nt, times, v, S);
    double worst = 0;
    for (int k = 0; k < np; k++) {
        double h = rel_h * fabs(p0[k]);
        memcpy(pv, p0, sizeof(double) * np);
        pv[k] = p0[k] + h;
        run_at(text, np, names, pv, nv, vars, nt, times, vp, NULL);
        pv[k] = p0[k] - h;
        run_at(text, np, names, pv, nv, vars, nt, times, vm, NULL);
        for (int i = 0; i < nv; i++)
            for (int j = 0; j < nt; j++) {
                double big = 0;
                for (int q = 0; q < np; q++)
                    big = fmax(big, fabs(S[((size_t)i * nt + j) * np + q] * p0[q]));
                double fd = (vp[i * nt + j] - vm[i * nt + j]) / (2 * h);
                double an = S[((size_t)i * nt + j) * np + k];
                double noise = 1e-9 * fabs(v[i * nt + j]) / h;
                double err = fabs(an - fd);
                if (fabs(fd) > 100 * noise && err / fabs(fd) > worst)
                    worst = err / fabs(fd);
                if (!(err <= tol * fmax(fabs(fd), floor * big / fabs(p0[k])) + noise)) {
                    (*nbad)++;
                    print_error("d(%s)/d(%s) at %g s: sensitivity %.10g, runs %.10g (rel %.3g)\n",
                                vars[i], names[k], times[j], an, fd, err / fabs(fd));
                }
            }
    }
    free(v);
    free(S);
    free(vp);
    free(vm);
    free(p0);
    free(pv);
    return worst;
}

static const char *loop =
    "vtm: 1\nname: loop\n"
    "media:\n"
    "  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"
    "  air:     {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
    "components:\n"
    "  tank:    {type: volume, medium: coolant, V: \"2 L\", T0: \"25 degC\", reference: true, p0: \"1.5 bar\"}\n"
    "  jacket:  {type: volume, medium: coolant, V: \"8 L\", T0: \"30 degC\", heat: \"40 kW\", C_wall: \"4 kJ/K\"}\n"
    "  radtop:  {type: volume, medium: coolant, V: \"3 L\", T0: \"25 degC\"}\n"
    "  pump:    {type: pump, from: tank, to: jacket, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9, efficiency: 0.7}\n"
    "  hose:    {type: resistance, from: jacket, to: radtop, c2: 3.0e9}\n"
    "  bypass:  {type: valve, from: radtop, to: tank, c2: 8.0e9, opening: 0.4}\n"
    "  air_in:  {type: boundary, medium: air, p: \"101625 Pa\", T: \"25 degC\"}\n"
    "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  radiator:\n"
    "    type: heat_exchanger\n"
    "    hot:  {from: radtop, to: tank, c2: 5.0e9}\n"
    "    cold: {from: air_in, to: air_out, c: 75, e: 2}\n"
    "    Gc: \"1000 W/K\"\n"
    "  sensor:  {type: lag, input: jacket.T, tau: \"4 s\"}\n"
    "simulation: {start: 0, stop: \"200 s\", rtol: 1e-12, atol: 1e-12}\n";

static void test_loop_against_runs(void **state)
{
    (void)state;
    static const char *const names[] = {"jacket.V", "jacket.T0", "jacket.C_wall", "jacket.heat",
                                        "pump.R1", "pump.R3", "pump.efficiency", "bypass.c2",
                                        "radiator.Gc", "sensor.tau", "air_in.p", "hose.c2"};
    static const char *const vars[] = {"jacket.T", "radtop.T", "pump.m_flow", "bypass.m_flow",
                                       "radiator.Q", "pump.power", "sensor.y", "jacket.p"};
    const double times[] = {2, 20, 200};
    int bad;
    double worst = compare_fd(loop, 12, names, 8, vars, 3, times, 1e-3, 1e-4, 1e-6, &bad);
    print_message("fluid loop: worst relative difference to whole runs %.3g\n", worst);
    assert_int_equal(bad, 0);
    assert_true(worst <= 1e-4);
}

/* Events. The thermostat's target clamp(s) is continuous where it switches,
 * so y' and the sensitivities do not jump there; a switch steps its output,
 * so they do (test_switch_event). */
static const char *thermo_loop =
    "vtm: 1\nname: thermo\n"
    "media:\n"
    "  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"
    "  air:     {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
    "components:\n"
    "  tank:    {type: volume, medium: coolant, V: \"2 L\", T0: \"70 degC\", reference: true, p0: \"1.5 bar\"}\n"
    "  jacket:  {type: volume, medium: coolant, V: \"8 L\", T0: \"72 degC\", heat: \"40 kW\"}\n"
    "  radtop:  {type: volume, medium: coolant, V: \"3 L\", T0: \"70 degC\"}\n"
    "  pump:    {type: pump, from: tank, to: jacket, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9}\n"
    "  hose:    {type: resistance, from: jacket, to: radtop, c2: 3.0e9}\n"
    "  thermo:  {type: thermostat, sensor: jacket, T_open: \"80 degC\", T_full: \"95 degC\", tau: \"5 s\"}\n"
    "  bypass:  {type: valve, from: radtop, to: tank, c2: 8.0e9, opening: thermo.closing}\n"
    "  air_in:  {type: boundary, medium: air, p: \"101625 Pa\", T: \"25 degC\"}\n"
    "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  radiator:\n"
    "    type: heat_exchanger\n"
    "    hot:  {from: radtop, to: tank, c2: 5.0e9}\n"
    "    cold: {from: air_in, to: air_out, c: 75, e: 2}\n"
    "    Gc: \"300 W/K\"\n"
    "simulation: {start: 0, stop: \"400 s\", rtol: 1e-12, atol: 1e-12}\n";

/* h = 1e-4 |p|: with the opening inside the run v(p) is only C1 in T_open
 * and T_full (the switching time moves), so a central difference with a
 * larger step carries an O(h) error (8e-4 at h = 1e-3 |p|). */
static void test_thermostat_event(void **state)
{
    (void)state;
    static const char *const names[] = {"jacket.heat", "radiator.Gc", "thermo.T_open",
                                        "thermo.T_full", "thermo.tau", "jacket.T0"};
    static const char *const vars[] = {"jacket.T", "thermo.opening", "bypass.m_flow"};
    const double times[] = {30, 150, 400};
    int bad;
    double worst = compare_fd(thermo_loop, 6, names, 3, vars, 3, times, 1e-4, 1e-4, 1e-6, &bad);
    print_message("thermostat loop (opens during the run): worst relative difference to "
                  "whole runs %.3g\n", worst);
    assert_int_equal(bad, 0);
    assert_true(worst <= 1e-4);
}


/* The thermostat with hysteresis heated into its band and cooled back out:
 * the opening while it opens, while it is held (its value set where dx/dt came
 * to 0) and while it closes along the shifted curve, against whole runs for
 * T_open, T_full, tau and the hysteresis. dx/dt is 0 on both sides of each
 * switch, so the sensitivities do not jump there. Sensed twice: as a mass
 * heated at 100 W from 70 degC to 86 degC and cooled at 100 W, and as a fixed
 * temperature ramped the same way (test_aux.c), where the opening is the only
 * state and every y' is 0 as it is held: the time step for dg/dt at that root,
 * 1e-7 max|y| / max|y'|, was then 9e4 s, the jump it gave wrong and the held
 * sensitivity 0 (sens.c now bounds the step by 1e-7 max(1, |t|) too). */
static void test_thermostat_hysteresis(void **state)
{
    (void)state;
    const char *const texts[] = {
        "vtm: 1\nname: th\n"
        "components:\n"
        "  sensed: {type: thermal_mass, C: \"1 kJ/K\", T0: \"70 degC\", heat: q.y}\n"
        "  q: {type: select, condition: time, threshold: \"160 s\", a: \"-100 W\", b: \"100 W\"}\n"
        "  th: {type: thermostat, sensor: sensed, T_open: \"80 degC\", T_full: \"90 degC\", "
        "tau: \"2 s\", hysteresis: \"4 K\"}\n"
        "simulation: {start: 0, stop: 320, rtol: 1e-12, atol: 1e-12}\n",
        "vtm: 1\nname: th\n"
        "tables:\n"
        "  ramp: {x: {unit: s, values: [0, 160, 320]}, y: {unit: degC, values: [70, 86, 70]}}\n"
        "components:\n"
        "  sensed: {type: fixed_temperature, T: {lookup: ramp, x: time}}\n"
        "  th: {type: thermostat, sensor: sensed, T_open: \"80 degC\", T_full: \"90 degC\", "
        "tau: \"2 s\", hysteresis: \"4 K\"}\n"
        "simulation: {start: 0, stop: 320, rtol: 1e-12, atol: 1e-12}\n"};
    static const char *const names[] = {"th.T_open", "th.T_full", "th.tau", "th.hysteresis"};
    static const char *const vars[] = {"th.opening"};
    const double times[] = {150, 190, 230};
    for (int i = 0; i < 2; i++) {
        int bad;
        double worst = compare_fd(texts[i], 4, names, 1, vars, 3, times, 1e-4, 1e-4, 1e-6, &bad);
        print_message("thermostat with hysteresis (%s): worst relative difference to whole "
                      "runs %.3g\n", i ? "fixed temperature" : "mass", worst);
        assert_int_equal(bad, 0);
        assert_true(worst <= 1e-4);
    }
}

/* A switch steps its output (a fan taking 1500 W at 30 degC, off at 25 degC;
 * it cycles from about 320 s): the switching time moves with p, so the
 * differential sensitivities jump there (sens.c, vtm__sens_event); without
 * the jump the gradient after the first switch was off by a factor 4.7. */
static void test_switch_event(void **state)
{
    (void)state;
    const char *text =
        "vtm: 1\nname: sw\n"
        "components:\n"
        "  block:   {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
        "  ambient: {type: fixed_temperature, T: \"15 degC\"}\n"
        "  heater:  {type: heat_source, node: block, Q: \"2 kW\"}\n"
        "  skin:    {type: conductor, a: block, b: ambient, G: \"40 W/K\"}\n"
        "  sw:      {type: switch, input: block.T, on_above: \"30 degC\", off_below: \"25 degC\", on: -1500, off: 0}\n"
        "  fan:     {type: heat_source, node: block, Q: sw.y}\n"
        "simulation: {start: 0, stop: \"3000 s\", rtol: 1e-12, atol: 1e-12}\n";
    static const char *const names[] = {"heater.Q", "skin.G", "block.C"};
    static const char *const vars[] = {"block.T"};
    const double times[] = {100, 300, 1000, 3000};
    int bad;
    double w = compare_fd(text, 3, names, 1, vars, 4, times, 1e-4, 1e-4, 1e-6, &bad);
    print_message("switch (cycling from 320 s): worst relative difference to whole runs %.3g\n", w);
    assert_int_equal(bad, 0);
    assert_true(w <= 1e-5);
}


/* A loop on a property table (library: water_glycol_50, data/media) heated
 * from 25 to ~60 degC, so every temperature crosses rows at 30, 40, 50 degC
 * where the slopes of rho(T) and cp(T) change: the algebraic unknowns'
 * sensitivities (flows, pressures) jump there. With them in IDAS's error
 * test the sensitivity run stalled at t = 6.2 s (50054 steps, 2 s:
 * IDA_TOO_MUCH_WORK); out of it (sens_tolerances) it takes 160 steps at
 * rtol 1e-6, 174 without sensitivities, and here, at 1e-12, about twice the
 * run's. jacket.V (8e-3 m^3) is in because at atol 1e-12 per m^3 its
 * sensitivity stalled too (t = 1.6 ms, with constant media as well). The
 * gradients, of the temperatures and of the algebraic flows and pressure
 * across the rows, against central differences of whole runs. */
static const char *table_loop =
    "vtm: 1\nname: table_loop\n"
    "media:\n"
    "  coolant: {kind: liquid, library: water_glycol_50}\n"
    "  air:     {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
    "components:\n"
    "  tank:    {type: volume, medium: coolant, V: \"2 L\", T0: \"25 degC\", reference: true, p0: \"1.5 bar\"}\n"
    "  jacket:  {type: volume, medium: coolant, V: \"8 L\", T0: \"25 degC\", heat: \"40 kW\", C_wall: \"4 kJ/K\"}\n"
    "  radtop:  {type: volume, medium: coolant, V: \"3 L\", T0: \"25 degC\"}\n"
    "  pump:    {type: pump, from: tank, to: jacket, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9, efficiency: 0.7}\n"
    "  hose:    {type: resistance, from: jacket, to: radtop, c2: 3.0e9}\n"
    "  bypass:  {type: valve, from: radtop, to: tank, c2: 8.0e9, opening: 0.4}\n"
    "  air_in:  {type: boundary, medium: air, p: \"101625 Pa\", T: \"25 degC\"}\n"
    "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  radiator:\n"
    "    type: heat_exchanger\n"
    "    hot:  {from: radtop, to: tank, c2: 5.0e9}\n"
    "    cold: {from: air_in, to: air_out, c: 75, e: 2}\n"
    "    Gc: \"1000 W/K\"\n"
    "simulation: {start: 0, stop: \"600 s\", rtol: 1e-12, atol: 1e-12}\n";

static void test_table_media(void **state)
{
    (void)state;
    static const char *const names[] = {"radiator.Gc", "jacket.heat", "jacket.T0", "pump.R3",
                                        "jacket.C_wall", "jacket.V"};
    static const char *const vars[] = {"jacket.T", "radtop.T", "pump.m_flow", "bypass.m_flow",
                                       "jacket.p"};
    const double times[] = {20, 150, 600};
    /* the run with sensitivities takes about as many steps as without */
    sensrun r;
    open_model(&r, table_loop);
    assert_int_equal(start_sens(&r, 6, names), VTM_OK);
    run_to(&r, 600);
    long with = 0, without = 0;
    assert_int_equal(IDAGetNumSteps(r.s->ida, &with), 0);
    close_run(&r);
    open_model(&r, table_loop);
    assert_int_equal(start_sens(&r, 0, NULL), VTM_OK);
    run_to(&r, 600);
    assert_int_equal(IDAGetNumSteps(r.s->ida, &without), 0);
    close_run(&r);
    print_message("table media: %ld steps with 6 sensitivities, %ld without\n", with, without);
    assert_true(with < 3 * without); /* the stall: 50000 steps by t = 6.2 s */
    int bad;
    double worst = compare_fd(table_loop, 6, names, 5, vars, 3, times, 1e-4, 1e-4, 1e-6, &bad);
    print_message("table media: worst relative difference to whole runs %.3g\n", worst);
    assert_int_equal(bad, 0);
    assert_true(worst <= 1e-4);
}

/* Sensitivities through the structural reduction (reduce.c: the series flows
 * pump/hose of the loops share one unknown, their mass equation dropped)
 * equal those of the full system: the loop, the thermostat loop (an event,
 * the sensitivities' jump), the table loop, each with the reduction on and
 * off, every variable, parameter and time: |reduced - full| <= 1e-7 S +
 * 1e-9, S the larger of |dv/dp| and max_q |dv/dp_q p_q| / |p| (the two runs
 * take their own steps, each at rtol = atol = 1e-12; 1e-9 is 1000 atol, the
 * error control's floor on a sensitivity: the thermostat's opening before it
 * opens has sensitivities of 1e-10 and below that differ by 5e-5 of
 * themselves, 1e-14). */
static void reduced_vs_full(const char *what, const char *text, int np, const char *const *names,
                            int nv, const char *const *vars, int nt, const double *times)
{
    double *S[2], p[16];
    int nu[2], nfull = 0;
    assert_true(np <= 16);
    for (int red = 0; red < 2; red++) {
        S[red] = calloc((size_t)nv * nt * np, sizeof(double));
        assert_non_null(S[red]);
        sensrun r;
        open_model(&r, text);
        r.m->reduce = red;
        for (int k = 0; k < np; k++)
            assert_int_equal(vtm_model_get_param(r.m, names[k], &p[k]), VTM_OK);
        assert_int_equal(start_sens(&r, np, names), VTM_OK);
        assert_int_equal(vtm__reduce_active(r.s), red);
        nu[red] = (int)N_VGetLength((N_Vector)r.s->yy);
        nfull = r.s->n;
        for (int j = 0; j < nt; j++) {
            run_to(&r, times[j]);
            for (int i = 0; i < nv; i++) {
                int vi = vtm__var_find(r.s, vars[i]);
                assert_true(vi >= 0);
                assert_int_equal(vtm__sens_var(r.s, times[j], vi,
                                               S[red] + ((size_t)i * nt + j) * np), VTM_OK);
            }
        }
        close_run(&r);
    }
    assert_int_equal(nu[0], nfull);
    assert_true(nu[1] < nu[0]);
    double worst = 0;
    for (int i = 0; i < nv; i++)
        for (int j = 0; j < nt; j++) {
            const double *a = S[1] + ((size_t)i * nt + j) * np, *b = S[0] + ((size_t)i * nt + j) * np;
            double big = 0;
            for (int k = 0; k < np; k++)
                big = fmax(big, fabs(b[k] * p[k]));
            for (int k = 0; k < np; k++) {
                /* |a - b| <= 1e-7 S + 1e-9, as a fraction of its bound */
                double S = fmax(fabs(b[k]), big / fabs(p[k]));
                double e = fabs(a[k] - b[k]) / (1e-7 * S + 1e-9);
                if (!(e <= 1))
                    print_error("%s: d(%s)/d(%s) at %g s: reduced %.10g, full %.10g\n", what,
                                vars[i], names[k], times[j], a[k], b[k]);
                worst = fmax(worst, isfinite(e) ? e : INFINITY);
            }
        }
    print_message("%s: %d -> %d unknowns, reduced against full sensitivities: worst %.3g of "
                  "the bound\n", what, nu[0], nu[1], worst);
    assert_true(worst <= 1);
    free(S[0]);
    free(S[1]);
}

static void test_reduced_sensitivities(void **state)
{
    (void)state;
    static const char *const ln[] = {"jacket.V", "jacket.T0", "jacket.C_wall", "jacket.heat",
                                     "pump.R1", "pump.R3", "pump.efficiency", "bypass.c2",
                                     "radiator.Gc", "sensor.tau", "air_in.p", "hose.c2"};
    static const char *const lv[] = {"jacket.T", "radtop.T", "pump.m_flow", "hose.m_flow",
                                     "bypass.m_flow", "radiator.Q", "pump.power", "sensor.y",
                                     "jacket.p"};
    const double lt[] = {2, 20, 200};
    reduced_vs_full("fluid loop", loop, 12, ln, 9, lv, 3, lt);
    /* the hose written from radtop to jacket: its flow is -pump.m_flow, an
     * alias of sign -1 (same length, so the copy is edited in place) */
    char *rev = strdup(loop), *h = strstr(rev, "from: jacket, to: radtop");
    assert_non_null(h);
    memcpy(h, "from: radtop, to: jacket", 24);
    reduced_vs_full("fluid loop, hose reversed", rev, 12, ln, 9, lv, 3, lt);
    free(rev);
    static const char *const tn[] = {"jacket.heat", "radiator.Gc", "thermo.T_open",
                                     "thermo.T_full", "thermo.tau", "jacket.T0"};
    static const char *const tv[] = {"jacket.T", "thermo.opening", "pump.m_flow", "hose.m_flow",
                                     "bypass.m_flow"};
    const double tt[] = {30, 150, 400};
    reduced_vs_full("thermostat loop", thermo_loop, 6, tn, 5, tv, 3, tt);
    static const char *const bn[] = {"radiator.Gc", "jacket.heat", "jacket.T0", "pump.R3",
                                     "jacket.C_wall"};
    static const char *const bv[] = {"jacket.T", "radtop.T", "pump.m_flow", "hose.m_flow",
                                     "bypass.m_flow", "jacket.p"};
    const double bt[] = {20, 150, 600};
    reduced_vs_full("table loop", table_loop, 5, bn, 6, bv, 3, bt);
}

/* Initial values that depend on a parameter of another component, through
 * its derived variables (the owner's init sets nothing of it): a lag of a
 * chain of gains, and a flow_source forced by a product of the lag:
 *   filt.y(0) = g2.k g1.k u = 3,  filt.y(t) = 3 (its input is constant),
 *   src.m = pf.k 0.1 filt.y = 0.06 kg/s,
 * so for all t  d(filt.y)/d(g1.k) = g2.k u = 6,  d(filt.y)/d(g2.k) = 1,
 *   d(src.m)/d(g1.k) = 0.02 * 6 = 0.12,  d(src.m)/d(pf.k) = 0.3,
 *   d(filt.y)/d(g1.input) = 1.5 (a signal constant: the control).
 * Before the fix dy0/dp of the QUANTITY parameters was 0 here, so the lag's
 * sensitivity rose as 6 (1 - e^(-t/10)) and vtm check --jacobian reported
 * five dy0/dp entries. */
static const char *chain =
    "vtm: 1\nname: chain\n"
    "media:\n  coolant: {kind: liquid, rho: \"1000 kg/m^3\", cp: \"4000 J/(kg*K)\"}\n"
    "components:\n"
    "  tank:   {type: volume, medium: coolant, V: \"10 L\", T0: \"300 K\", p0: \"1 bar\", reference: true}\n"
    "  jacket: {type: volume, medium: coolant, V: \"10 L\", T0: \"310 K\"}\n"
    "  g1:     {type: gain, input: \"2 kg/s\", k: 0.5}\n"
    "  g2:     {type: gain, input: g1.y, k: 3}\n"
    "  filt:   {type: lag, input: g2.y, tau: \"10 s\"}\n"
    "  pf:     {type: product, inputs: [filt.y, 0.1], k: 0.2}\n"
    "  src:    {type: flow_source, from: tank, to: jacket, m_flow: pf.y}\n"
    "  back:   {type: valve, from: jacket, to: tank, c2: 1e9, opening: 1}\n"
    "simulation: {start: 0, stop: \"100 s\", rtol: 1e-8, atol: 1e-8}\n";

/* Inits that read another component's QUANTITY through signals into the
 * states they set: a thermostat sensing a fixed temperature T = off.y (a
 * product of a gain), a pi whose setpoint is the gain (I(0) = y0 - kp e(0)),
 * a lag of the thermostat's opening. For test_check_models. */
static const char *chain_controls =
    "vtm: 1\nname: ctl\n"
    "components:\n"
    "  block:  {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
    "  sp:     {type: gain, input: \"300 K\", k: 1.1}\n"
    "  off:    {type: product, inputs: [sp.y], k: 0.98}\n"
    "  amb:    {type: fixed_temperature, T: off.y}\n"
    "  thermo: {type: thermostat, sensor: amb, T_open: \"310 K\", T_full: \"330 K\", tau: \"5 s\"}\n"
    "  ctl:    {type: pi, measured: block.T, setpoint: sp.y, kp: \"100 W/K\", ki: \"1 W/(K*s)\", y0: \"500 W\"}\n"
    "  heater: {type: heat_source, node: block, Q: ctl.y}\n"
    "  f2:     {type: lag, input: thermo.opening, tau: \"3 s\"}\n"
    "  skin:   {type: conductor, a: block, b: amb, G: \"40 W/K\"}\n"
    "simulation: {start: 0, stop: \"100 s\"}\n";

static void test_init_through_signals(void **state)
{
    (void)state;
    sensrun r;
    open_model(&r, chain);
    static const char *const names[] = {"g1.k", "g2.k", "pf.k", "g1.input"};
    assert_int_equal(start_sens(&r, 4, names), VTM_OK);
    int iy = vtm__var_find(r.s, "filt.y"), im = vtm__var_find(r.s, "src.m_flow");
    assert_true(iy >= 0 && im >= 0);
    const double wy[4] = {6, 1, 0, 1.5}, wm[4] = {0.12, 0.02, 0.3, 0.03};
    const double times[] = {0, 1, 10, 100};
    for (int j = 0; j < 4; j++) {
        if (times[j] > 0)
            run_to(&r, times[j]);
        double dy[4], dm[4];
        assert_int_equal(vtm__sens_var(r.s, times[j], iy, dy), VTM_OK);
        assert_int_equal(vtm__sens_var(r.s, times[j], im, dm), VTM_OK);
        for (int k = 0; k < 4; k++) {
            if (fabs(dy[k] - wy[k]) > 1e-6 * fmax(wy[k], 1) ||
                fabs(dm[k] - wm[k]) > 1e-6 * fmax(wm[k], 0.01))
                print_error("t = %g: d(filt.y)/d(%s) = %.10g (want %g), d(src.m_flow) = %.10g "
                            "(want %g)\n", times[j], names[k], dy[k], wy[k], dm[k], wm[k]);
            assert_true(fabs(dy[k] - wy[k]) <= 1e-6 * fmax(wy[k], 1));
            assert_true(fabs(dm[k] - wm[k]) <= 1e-6 * fmax(wm[k], 0.01));
        }
    }
    close_run(&r);
}

/* vtm check --jacobian (with its dF/dp, d(derived)/dp and dy0/dp check) on
 * the repository's models and this file's: no entry disagrees. */
static void test_check_models(void **state)
{
    (void)state;
    const char *const files[] = {"../models/car_udds.yaml", "../models/passenger_car/model.yaml",
                                 "fuzz/corpus/yaml/01_lumped_heatup.yaml",
                                 "fuzz/corpus/yaml/02_single_loop.yaml",
                                 "fuzz/corpus/yaml/03_fan_pi.yaml"};
    const char *const texts[] = {lumped, loop, thermo_loop, chain, chain_controls};
    enum { NF = sizeof files / sizeof *files, NT = sizeof texts / sizeof *texts };
    for (int i = 0; i < NF + NT; i++) {
        vtm_ctx *ctx = vtm_ctx_new();
        vtm_model *m = NULL;
        assert_non_null(ctx);
        vtm_status st = i < NF ? vtm_model_load_file(ctx, files[i], &m)
                               : vtm_model_load_string(ctx, texts[i - NF], "test.yaml", ".", &m);
        if (st)
            print_error("%s\n", vtm_errmsg(ctx));
        assert_int_equal(st, VTM_OK);
        int bad = -1;
        st = vtm_model_check_jacobian(m, 1e-4, stdout, &bad);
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
        cmocka_unit_test(test_lumped_analytic),
        cmocka_unit_test(test_refused),
        cmocka_unit_test(test_by_names),
        cmocka_unit_test(test_many),
        cmocka_unit_test(test_no_errcon),
        cmocka_unit_test(test_old_layout),
        cmocka_unit_test(test_loop_against_runs),
        cmocka_unit_test(test_thermostat_event),
        cmocka_unit_test(test_thermostat_hysteresis),
        cmocka_unit_test(test_switch_event),
        cmocka_unit_test(test_table_media),
        cmocka_unit_test(test_reduced_sensitivities),
        cmocka_unit_test(test_init_through_signals),
        cmocka_unit_test(test_check_models),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
