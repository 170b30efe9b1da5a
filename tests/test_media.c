/*
 * test_media -- media as property tables of T (issue 7 item 2): the library
 * tables hold the numbers of their data/media CSV files at the table points;
 * the enthalpy is the exact integral of the piecewise-linear cp; a liquid and
 * a gas volume heated by a known Q reach the temperature that integral gives;
 * a heated water-glycol loop closes its energy balance; rho(T) reaches the
 * flow laws; and user tables with bad columns, units or order are refused at
 * FILE:LINE:COL.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "internal.h"
#include "vtm/vtm.h"
#include "fixture.h"

/* |a - b| <= tol in double precision (cmocka's assert_float_equal is single) */
#define assert_near(a, b, tol)                                                                \
    do {                                                                                      \
        double a_ = (a), b_ = (b);                                                            \
        if (!(fabs(a_ - b_) <= (tol)))                                                        \
            fail_msg("%s = %.17g, expected %.17g within %g", #a, a_, b_, (double)(tol));     \
    } while (0)

/* ---- the CSV as the test reads it, independently of the library ------------ */

typedef struct rows {
    int n, ncol;
    double v[64][4]; /* as written: degC, J/(kg*K), kg/m^3 or -, mPa*s or uPa*s */
} rows;

static void read_rows(const char *name, rows *r)
{
    const char *src = getenv("VTM_SOURCE_DIR");
    char path[1024], line[1024];
    snprintf(path, sizeof path, "%s/data/media/%s.csv", src ? src : "..", name);
    FILE *fp = fopen(path, "r");
    if (!fp)
        fail_msg("cannot open %s", path);
    int header = 0;
    r->n = 0;
    r->ncol = 0;
    while (fgets(line, sizeof line, fp)) {
        if (line[0] == '#' || line[0] == '\n')
            continue;
        if (!header) {
            header = 1;
            r->ncol = 1;
            for (char *p = line; *p; p++)
                r->ncol += *p == ',';
            continue;
        }
        char *p = line;
        for (int c = 0; c < r->ncol; c++) {
            r->v[r->n][c] = strtod(p, &p);
            if (*p == ',')
                p++;
        }
        r->n++;
    }
    fclose(fp);
    assert_true(r->n >= 2);
}

/* e(T) - e(T0) [J/kg], the integral of the linearly interpolated cp of the
 * rows (T in K, held outside), by the trapezoid rule per segment (exact). */
static double cp_at(const rows *r, double T)
{
    double t = T - 273.15;
    if (t <= r->v[0][0])
        return r->v[0][1];
    for (int i = 0; i + 1 < r->n; i++)
        if (t < r->v[i + 1][0]) {
            double s = (t - r->v[i][0]) / (r->v[i + 1][0] - r->v[i][0]);
            return r->v[i][1] + s * (r->v[i + 1][1] - r->v[i][1]);
        }
    return r->v[r->n - 1][1];
}

static double cp_integral(const rows *r, double T0, double T1)
{
    /* the kinks are at the rows: integrate segment by segment */
    double pts[80];
    int np = 0;
    pts[np++] = T0;
    for (int i = 0; i < r->n; i++) {
        double Ti = r->v[i][0] + 273.15;
        if (Ti > T0 && Ti < T1)
            pts[np++] = Ti;
    }
    pts[np++] = T1;
    double e = 0;
    for (int i = 0; i + 1 < np; i++)
        e += 0.5 * (cp_at(r, pts[i]) + cp_at(r, pts[i + 1])) * (pts[i + 1] - pts[i]);
    return e;
}

/* The T where g(T) = cp_integral(T0, T) - R (T - T0) reaches de, by bisection. */
static double T_reached(const rows *r, double T0, double de, double R)
{
    double lo = T0, hi = T0 + 1000;
    for (int k = 0; k < 200; k++) {
        double mid = 0.5 * (lo + hi);
        if (cp_integral(r, T0, mid) - R * (mid - T0) < de)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

static const vtm_medium *medium_of(fixture *f, const char *name)
{
    vtm_model *m = f->model;
    int i = vtm__model_medium(m, name);
    assert_true(i >= 0);
    return &m->media[i];
}

/* ---- the library tables are their files ----------------------------------- */

static void library_holds_the_data(void **state)
{
    static const char *const names[] = {"water_glycol_50", "engine_oil", "transmission_oil",
                                        "diesel", "air"};
    fixture f;
    start(&f, "vtm: 1\nname: lib\nmedia:\n"
              "  water_glycol_50: {kind: liquid, library: water_glycol_50}\n"
              "  engine_oil: {kind: liquid, library: engine_oil}\n"
              "  transmission_oil: {kind: liquid, library: transmission_oil}\n"
              "  diesel: {kind: liquid, library: diesel}\n"
              "  air: {kind: ideal_gas, library: air}\n"
              "components:\n  m: {type: thermal_mass, C: 1, T0: 300}\n");
    for (int k = 0; k < 5; k++) {
        rows r;
        read_rows(names[k], &r);
        const vtm_medium *md = medium_of(&f, names[k]);
        int gas = md->kind == VTM_IDEAL_GAS;
        assert_int_equal(md->table->n, r.n);
        for (int i = 0; i < r.n; i++) {
            double T = r.v[i][0] + 273.15, d;
            assert_near(vtm__medium_cp(md, T, NULL), r.v[i][1], 1e-9 * r.v[i][1]);
            if (!gas)
                assert_near(vtm__medium_rho(md, T, NULL), r.v[i][2], 1e-9 * r.v[i][2]);
            int cmu = gas ? 2 : 3;
            if (r.ncol > cmu) {
                double mu = r.v[i][cmu] * (gas ? 1e-6 : 1e-3); /* uPa*s, mPa*s */
                assert_near(vtm__medium_mu(md, T, &d), mu, 1e-9 * mu);
                assert_near(vtm__medium_prop(md, VTM_PROP_MU, T, 0, NULL), mu, 1e-9 * mu);
            }
            /* the enthalpy is the exact integral of cp: between rows and across them */
            if (i > 0) {
                double T0 = r.v[i - 1][0] + 273.15, Tm = 0.5 * (T0 + T);
                double de = vtm__medium_e(md, T, NULL) - vtm__medium_e(md, T0, NULL);
                assert_near(de, cp_integral(&r, T0, T), 1e-9 * fabs(de));
                double dm = vtm__medium_e(md, Tm, &d) - vtm__medium_e(md, T0, NULL);
                assert_near(dm, cp_integral(&r, T0, Tm), 1e-9 * fabs(dm));
                assert_near(d, cp_at(&r, Tm), 1e-9 * d); /* de/dT = cp */
            }
        }
        /* the constant fields hold at T_ref = 20 degC */
        assert_near(md->T_ref, 293.15, 0);
        assert_near(md->cp, cp_at(&r, 293.15), 1e-9 * md->cp);
        /* held outside the table */
        double Tlo = r.v[0][0] + 273.15, Thi = r.v[r.n - 1][0] + 273.15, d;
        assert_near(vtm__medium_cp(md, Tlo - 30, &d), r.v[0][1], 1e-9 * r.v[0][1]);
        assert_true(d == 0);
        assert_near(vtm__medium_e(md, Thi + 10, NULL) - vtm__medium_e(md, Thi, NULL),
                           10 * r.v[r.n - 1][1], 1e-9 * r.v[r.n - 1][1] * 10);
    }
    /* air is an ideal gas of M = 28.9586 g/mol: rho = p/(R T) */
    const vtm_medium *air = medium_of(&f, "air");
    assert_near(air->molar_mass, 28.9586e-3, 1e-12);
    double d, rho = vtm__medium_prop(air, VTM_PROP_RHO, 300, 1e5, &d);
    assert_near(rho, 1e5 / (8.314462618 / 28.9586e-3 * 300), 1e-12 * rho);
    assert_near(d, -rho / 300, 1e-12 * rho);
    finish(&f);
}

/* ---- a volume heated by a known Q: T from the exact integral of cp ---------- */

static void liquid_volume_heated(void **state)
{
    rows r;
    read_rows("water_glycol_50", &r);
    fixture f;
    /* 10 L at 20 degC, 10 kW for 250 s: 2.5 MJ into 10.65 kg, through 0-100 degC of the
     * table, where cp rises from 3312 to 3646 J/(kg*K) */
    start(&f, "vtm: 1\nname: heated\nmedia:\n  wg: {kind: liquid, library: water_glycol_50}\n"
              "components:\n"
              "  tank: {type: volume, medium: wg, V: \"10 L\", T0: \"20 degC\", reference: true, "
              "heat: \"10 kW\"}\n"
              "simulation: {rtol: 1e-10, atol: 1e-10}\n");
    run_to(&f, 250);
    double m = 0.010 * r.v[5][2]; /* rho at 20 degC, row 5 */
    assert_near(r.v[5][0], 20, 0);
    double T = T_reached(&r, 293.15, 2.5e6 / m, 0);
    assert_near(var(&f, "tank.T"), T, 1e-6);
    assert_near(var(&f, "tank.m"), m, 1e-9);
    /* with cp held at its 20 degC value it would be ~4 K hotter: the test sees cp(T) */
    assert_true(293.15 + 2.5e6 / (m * r.v[5][1]) - T > 3.0);
    assert_near(energy(&f, "tank", "stored"), 2.5e6, 1e-7 * 2.5e6);
    assert_near(energy(&f, "balance", "residual"), 0, 1e-8 * 2.5e6);
    finish(&f);
}

static void gas_volume_heated(void **state)
{
    rows r;
    read_rows("air", &r);
    fixture f;
    /* 1 m^3 of air at 1 bar, 300 K, 2 kW for 60 s: u(T) - u(T0) = Q t / m with
     * u = e(T) - R T, m = p0 V / (R T0) */
    start(&f, "vtm: 1\nname: heated_air\nmedia:\n  air: {kind: ideal_gas, library: air}\n"
              "components:\n"
              "  box: {type: volume, medium: air, V: \"1 m^3\", T0: 300, p0: 1e5, heat: \"2 kW\"}\n"
              "simulation: {rtol: 1e-10, atol: 1e-10}\n");
    run_to(&f, 60);
    double R = 8.314462618 / 28.9586e-3, m = 1e5 / (R * 300);
    double T = T_reached(&r, 300, 1.2e5 / m, R);
    assert_near(var(&f, "box.T"), T, 1e-6);
    assert_near(var(&f, "box.m"), m, 1e-9 * m);
    assert_near(var(&f, "box.p"), 1e5 * T / 300, 1e-9 * 1e5 * T / 300);
    assert_near(energy(&f, "box", "stored"), 1.2e5, 1e-7 * 1.2e5);
    finish(&f);
}

/* ---- a heated loop closes its energy balance -------------------------------- */

#define LOOP_AT(speed, extra)                                                                 \
    "vtm: 1\nname: loop\nmedia:\n  wg: {kind: liquid, library: water_glycol_50}\n"            \
    "components:\n"                                                                           \
    "  engine: {type: volume, medium: wg, V: \"4 L\", T0: \"20 degC\", reference: true, "     \
    "p0: \"1.5 bar\", heat: \"30 kW\"}\n"                                                      \
    "  radiator: {type: volume, medium: wg, V: \"3 L\", T0: \"20 degC\"}\n"                    \
    "  pump: {type: pump, from: radiator, to: engine, speed: \"" speed "\", R1: 0.01, R2: 0, "  \
    "R3: 1e8}\n"                                                                              \
    "  hose: {type: resistance, from: engine, to: radiator, c2: 1e9, c1: 1e5}\n"              \
    "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"                                        \
    "  rad: {type: conductor, a: radiator, b: amb, G: \"400 W/K\"}\n" extra
#define LOOP(extra) LOOP_AT("3000 rpm", extra)

static void loop_energy_closed(void **state)
{
    fixture f;
    start(&f, LOOP("simulation: {rtol: 1e-8, atol: 1e-8}\n"));
    run_to(&f, 900);
    double res = energy(&f, "balance", "residual"), heat = energy(&f, "engine", "heat_in");
    double stored = energy(&f, "engine", "stored") + energy(&f, "radiator", "stored");
    assert_near(heat, 30e3 * 900, 1e-3);
    assert_true(stored > 0.05 * heat); /* it warms: cp(T) matters in the stored term */
    assert_true(fabs(res) < 1e-6 * heat);
    /* the coolant ran through the table: the engine ends above 60 degC */
    assert_true(var(&f, "engine.T") > 333.15);
    finish(&f);
}

/* The same loop with the pump turning backwards: the flow runs engine ->
 * pump -> radiator -> hose -> engine, each element's upwind node swapped. */
static void loop_energy_closed_reversed(void **state)
{
    fixture f;
    start(&f, LOOP_AT("-3000 rpm", "simulation: {rtol: 1e-8, atol: 1e-8}\n"));
    run_to(&f, 900);
    double res = energy(&f, "balance", "residual"), heat = energy(&f, "engine", "heat_in");
    assert_true(var(&f, "hose.m_flow") < -0.1);
    assert_true(var(&f, "engine.T") > 333.15);
    assert_true(fabs(res) < 1e-6 * heat);
    finish(&f);
}

/* rho(T) is the density of volume flows: hot coolant through the same hose
 * gives V_flow = m_flow / rho(T_upwind) */
static void volume_flow_at_rho_T(void **state)
{
    fixture f;
    start(&f, LOOP("simulation: {rtol: 1e-8, atol: 1e-8}\n"));
    run_to(&f, 600);
    const vtm_medium *wg = medium_of(&f, "wg");
    double T = var(&f, "engine.T"), m = var(&f, "hose.m_flow"), q = var(&f, "hose.V_flow");
    double rho = vtm__medium_rho(wg, T, NULL);
    assert_true(m > 0);
    assert_near(q, m / rho, 1e-9 * fabs(q));
    assert_true(fabs(rho - wg->rho) > 5); /* differs from rho(20 degC) */
    finish(&f);
}

/* The viscosity correction: an oil flow forced through a resistance whose
 * c1, c2 hold at 40 degC, at 100 degC: dp = c2 r^n q^2 + c1 r q with
 * r = mu(100 degC)/mu(40 degC) of the table. */
static void viscosity_correction(void **state)
{
    rows r;
    read_rows("engine_oil", &r);
    fixture f;
    start(&f, "vtm: 1\nname: visc\nmedia:\n  oil: {kind: liquid, library: engine_oil}\n"
              "components:\n"
              "  sump: {type: volume, medium: oil, V: \"5 L\", T0: \"100 degC\", reference: true}\n"
              "  gallery: {type: volume, medium: oil, V: \"1 L\", T0: \"100 degC\"}\n"
              "  pump: {type: flow_source, from: sump, to: gallery, V_flow: \"40 L/min\"}\n"
              "  back: {type: resistance, from: gallery, to: sump, c2: 2.0e10, c1: 4.0e7, "
              "T_visc: \"40 degC\", n_visc: 0.25}\n"
              "simulation: {rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 1);
    double T = var(&f, "gallery.T"), q = var(&f, "back.V_flow");
    assert_true(T > 373.15 && T < 373.2); /* the friction heat warms it a little */
    double mu40 = r.v[6][3], rho = 0;    /* row 6: 40 degC */
    assert_near(r.v[6][0], 40, 0);
    const vtm_medium *md = medium_of(&f, "oil");
    double ratio = vtm__medium_mu(md, T, NULL) / (mu40 * 1e-3);
    rho = vtm__medium_rho(md, T, NULL);
    assert_near(q, var(&f, "back.m_flow") / rho, 1e-12);
    assert_near(q * 60000, 40 * vtm__medium_rho(md, var(&f, "sump.T"), NULL) / rho, 1e-6);
    /* q |q| regularised as q sqrt(q^2 + d^2), d = 1e-5 m^3/s (docs/guide.md, Equations) */
    double dp = 2.0e10 * pow(ratio, 0.25) * q * sqrt(q * q + 1e-10) + 4.0e7 * ratio * q;
    assert_near(var(&f, "back.dp"), dp, 1e-6 * dp);
    assert_true(ratio < 0.15); /* oil at 100 degC: 8x thinner than at 40 degC */
    finish(&f);
}

/* ---- a user's own table ------------------------------------------------------ */

static const char *write_tmp(const char *name, const char *text)
{
    static char path[256];
    snprintf(path, sizeof path, "/tmp/vtm_test_media_%d_%s", (int)getpid(), name);
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs(text, fp);
    fclose(fp);
    return path;
}

static void user_table(void **state)
{
    const char *p = write_tmp("oil.csv", "# a test oil\n"
                                         "T [degC],cp [kJ/(kg*K)],rho [g/cm^3],mu [mPa*s]\n"
                                         "0,1.8,0.89,1000\n"
                                         "100,2.2,0.83,10\n");
    char text[1024];
    snprintf(text, sizeof text,
             "vtm: 1\nname: user\nmedia:\n  oil: {kind: liquid, table: %s, T_ref: \"50 degC\"}\n"
             "components:\n  m: {type: thermal_mass, C: 1, T0: 300}\n", p);
    fixture f;
    start(&f, text);
    const vtm_medium *md = medium_of(&f, "oil");
    double d;
    assert_near(md->cp, 2000, 1e-9);  /* at T_ref = 50 degC */
    assert_near(md->rho, 860, 1e-9);
    assert_near(vtm__medium_cp(md, 273.15 + 25, &d), 1900, 1e-9);
    assert_near(d, 4, 1e-12);
    assert_near(vtm__medium_rho(md, 273.15 + 25, &d), 875, 1e-9);
    assert_near(d, -0.6, 1e-12);
    /* ln(mu) linear: the geometric mean halfway */
    assert_near(vtm__medium_mu(md, 273.15 + 50, &d), 0.1, 1e-12);
    assert_near(d, 0.1 * log(1e-2) / 100, 1e-12);
    finish(&f);
    remove(p);
}

static void refused(const char *csv, const char *medium_extra, const char *want, int line, int col)
{
    const char *p = csv ? write_tmp("bad.csv", csv) : NULL;
    char text[1024], mark[512];
    snprintf(text, sizeof text, "vtm: 1\nname: bad\nmedia:\n  x: {kind: liquid, %s%s}\n"
             "components:\n  m: {type: thermal_mass, C: 1, T0: 300}\n",
             p ? "table: " : "", p ? p : medium_extra);
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_string(ctx, text, "test.yaml", ".", &m);
    assert_int_equal(st, VTM_EMODEL);
    const char *msg = vtm_errmsg(ctx);
    if (!strstr(msg, want))
        fail_msg("'%s' does not say '%s'", msg, want);
    snprintf(mark, sizeof mark, "%s:%d:%d: error:", p ? p : "test.yaml", line, col);
    if (strncmp(msg, mark, strlen(mark)) != 0)
        fail_msg("'%s' is not at %s", msg, mark);
    vtm_ctx_free(ctx);
    if (p)
        remove(p);
}

static void bad_tables(void **state)
{
    refused("T [degC],cp [J/(kg*K)],rho [kg/m^3]\n0,3000,1000\n20,3100,990\n20,3200,980\n", NULL,
            "T values must increase strictly", 4, 1);
    refused("T [degC],rho [kg/m^3]\n0,1000\n20,990\n", NULL, "has no cp column", 1, 1);
    refused("T [degC],cp [J/kg],rho [kg/m^3]\n0,3000,1000\n20,3100,990\n", NULL,
            "does not measure a specific heat", 1, 2);
    refused("T [degC],cp,rho [kg/m^3]\n0,3000,1000\n20,3100,990\n", NULL,
            "needs its unit in brackets", 1, 2);
    refused("T [degC],cp [J/(kg*K)],rho [kg/m^3],visc [Pa*s]\n0,3000,1000,1\n20,3100,990,1\n",
            NULL, "unknown column 'visc'", 1, 4);
    refused("T [degC],cp [J/(kg*K)],rho [kg/m^3]\n0,3000,1000\n20,-3100,990\n", NULL,
            "cp must be positive", 3, 2);
    refused(NULL, "library: water_glycol50", "did you mean 'water_glycol_50'", 4, 30);
    refused(NULL, "library: air", "library medium air is an ideal gas, not a liquid", 4, 30);
    refused(NULL, "library: diesel, cp: 2000", "cp comes from its library table", 4, 42);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(library_holds_the_data), cmocka_unit_test(liquid_volume_heated),
        cmocka_unit_test(gas_volume_heated),      cmocka_unit_test(loop_energy_closed),     cmocka_unit_test(loop_energy_closed_reversed),
        cmocka_unit_test(volume_flow_at_rho_T),   cmocka_unit_test(user_table),
        cmocka_unit_test(bad_tables),           cmocka_unit_test(viscosity_correction),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
