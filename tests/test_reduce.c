/*
 * test_reduce -- the build's alias elimination of series flows (reduce.c):
 * which flows share an unknown and with which sign, how many equations are
 * dropped, that a branch point or parallel paths are left alone, that the
 * reduced run gives the unreduced run's results (both turned on and off by
 * `simulation: {reduce: false}` and VTM_REDUCE=0), that every aliased flow reads
 * its representative's value with its sign by name, the energy balance closed,
 * and the reduced Jacobian against central differences of the reduced residual.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "internal.h"
#include "fixture.h"

#define COOLANT "  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"

/* A loop of four volumes, the reference first, with two elements written
 * against the flow (r1 from c to b, r3 from a to d): the flow runs
 * a -> b -> c -> d -> a, so r1 and r3 carry minus the pump's flow. */
static const char *reversed_loop =
    "vtm: 1\nname: reversed\nmedia:\n" COOLANT "components:\n"
    "  a: {type: volume, medium: coolant, V: \"2 L\", T0: \"20 degC\", reference: true, p0: \"1.5 bar\"}\n"
    "  b: {type: volume, medium: coolant, V: \"3 L\", T0: \"30 degC\", heat: \"10 kW\"}\n"
    "  c: {type: volume, medium: coolant, V: \"4 L\", T0: \"40 degC\"}\n"
    "  d: {type: volume, medium: coolant, V: \"5 L\", T0: \"50 degC\"}\n"
    "  pump: {type: pump, from: a, to: b, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9, efficiency: 0.5}\n"
    "  r1: {type: resistance, from: c, to: b, c2: 3.0e9}\n"
    "  r2: {type: resistance, from: c, to: d, c2: 4.0e9}\n"
    "  r3: {type: resistance, from: a, to: d, c2: 1.0e9}\n"
    "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
    "  loss: {type: conductor, a: d, b: amb, G: \"200 W/K\"}\n"
    "simulation: {stop: 600, rtol: 1e-9, atol: 1e-9%s}\n";

/* Parallel paths with a chain in one of them: split and join hold three
 * branches each (no alias there), mid two (a1 and a2 share a flow). */
static const char *parallel =
    "vtm: 1\nname: parallel\nmedia:\n" COOLANT "components:\n"
    "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: \"20 degC\", reference: true, p0: \"1 bar\"}\n"
    "  split: {type: volume, medium: coolant, V: \"1 L\", T0: \"20 degC\", heat: \"5 kW\"}\n"
    "  mid: {type: volume, medium: coolant, V: \"1 L\", T0: \"20 degC\"}\n"
    "  join: {type: volume, medium: coolant, V: \"1 L\", T0: \"20 degC\"}\n"
    "  pump: {type: pump, from: tank, to: split, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9, efficiency: 0.5}\n"
    "  a1: {type: resistance, from: split, to: mid, c2: 2.0e9}\n"
    "  a2: {type: resistance, from: join, to: mid, c2: 2.0e9}\n"
    "  b: {type: resistance, from: split, to: join, c2: 16.0e9}\n"
    "  back: {type: resistance, from: join, to: tank, c2: 1.0e9}\n"
    "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
    "  loss: {type: conductor, a: tank, b: amb, G: \"300 W/K\"}\n"
    "simulation: {stop: 600, rtol: 1e-9, atol: 1e-9%s}\n";

/* The balance residual must be small against the largest term. */
static void assert_balance(fixture *f, double rel)
{
    int n = vtm_sim_energy_count(f->sim);
    double big = 0, res = NAN;
    for (int i = 0; i < n; i++) {
        const char *c, *k;
        double j;
        vtm_sim_energy_row(f->sim, i, &c, &k, &j);
        if (!strcmp(c, "balance"))
            res = j;
        else
            big = fmax(big, fabs(j));
    }
    if (!(fabs(res) <= rel * big))
        print_error("energy residual %g J against %g J\n", res, big);
    assert_true(fabs(res) <= rel * big);
}

static void load(fixture *f, const char *fmt, int reduce)
{
    char text[4096];
    snprintf(text, sizeof text, fmt, reduce ? "" : ", reduce: false");
    start(f, text);
}

static const char *const reversed_vars[] = {"pump.m_flow", "r1.m_flow", "r2.m_flow",
                                            "r3.m_flow", "b.T", "c.T", "d.T", "a.T",
                                            "b.p", "c.p", "d.p", "pump.power", NULL};

/* The classes and signs, the counts, and the run against the unreduced one. */
static void test_reversed_loop(void **state)
{
    (void)state;
    fixture f, g;
    load(&f, reversed_loop, 1);
    vtm_sim *s = f.sim;
    assert_non_null(s->red);
    assert_true(s->red->active);
    /* 4 volumes x (T, p) + 4 flows; 3 flows aliased away, 3 mass equations
     * dropped; then a.p (the reference), d.p (r3 from a) and c.p (r2 to d)
     * torn: b.p is the pump's outlet, which the accounts read, and follows from
     * no equation that holds it alone */
    assert_int_equal(s->n, 12);
    assert_int_equal(s->n - s->red->naliased, 9);
    assert_int_equal(s->red->ndropped, 3);
    assert_int_equal(s->red->naliased, 3);
    assert_int_equal(s->red->nt, 3);
    assert_int_equal(s->red->n, 6);
    assert_int_equal(s->red->neq, 6);
    const char *torn[3] = {"a.p", "d.p", "c.p"}, *from[3] = {"a.reference_pressure",
                                                          "r3.momentum", "r2.momentum"};
    for (int k = 0; k < 3; k++) {
        assert_string_equal(s->uname[s->red->t_u[k]], torn[k]);
        assert_string_equal(s->ename[s->red->t_eq[k]], from[k]);
    }
    int m[4];
    const char *names[4] = {"pump.m_flow", "r1.m_flow", "r2.m_flow", "r3.m_flow"};
    for (int k = 0; k < 4; k++) {
        m[k] = s->vars[index_of(&f, names[k])].unknown;
        assert_true(m[k] >= 0);
        assert_int_equal(s->red->col[m[k]], s->red->col[m[0]]);
    }
    assert_int_equal(s->red->sign[m[0]], 1);
    assert_int_equal(s->red->sign[m[1]], -1);
    assert_int_equal(s->red->sign[m[2]], 1);
    assert_int_equal(s->red->sign[m[3]], -1);
    load(&g, reversed_loop, 0);
    assert_false(g.sim->red && g.sim->red->active);
    run_to(&f, 600);
    run_to(&g, 600);
    double q = var(&f, "pump.m_flow");
    assert_true(q > 0.5);
    assert_float_equal(var(&f, "r1.m_flow"), -q, 1e-15);
    assert_float_equal(var(&f, "r3.m_flow"), -q, 1e-15);
    assert_float_equal(var(&f, "r2.m_flow"), q, 1e-15);
    for (int k = 0; reversed_vars[k]; k++) {
        double a = var(&f, reversed_vars[k]), b = var(&g, reversed_vars[k]);
        assert_float_equal(a, b, 1e-6 * fmax(1.0, fabs(b)));
    }
    assert_balance(&f, 1e-7);
    assert_balance(&g, 1e-7);
    finish(&f);
    finish(&g);
}

/* A branch point is no alias; a chain inside one of two parallel paths is. */
static void test_parallel_paths(void **state)
{
    (void)state;
    fixture f, g;
    load(&f, parallel, 1);
    vtm_sim *s = f.sim;
    assert_non_null(s->red);
    assert_int_equal(s->red->ndropped, 1);
    assert_int_equal(s->red->naliased, 1);
    /* torn past the branch points: tank.p, join.p from back (on back's flow),
     * mid.p from a2 (on back's and a1's); split.p, the pump's outlet, kept */
    assert_int_equal(s->red->nt, 3);
    assert_int_equal(s->red->n, s->n - 4);
    assert_string_equal(s->uname[s->red->t_u[2]], "mid.p");
    assert_int_equal(s->red->dn[2], 2);
    assert_int_equal(s->red->t_of_u[s->vars[index_of(&f, "split.p")].unknown], -1);
    int a1 = s->vars[index_of(&f, "a1.m_flow")].unknown, a2 = s->vars[index_of(&f, "a2.m_flow")].unknown;
    int b = s->vars[index_of(&f, "b.m_flow")].unknown, p = s->vars[index_of(&f, "pump.m_flow")].unknown;
    int back = s->vars[index_of(&f, "back.m_flow")].unknown;
    assert_int_equal(s->red->col[a1], s->red->col[a2]);
    assert_int_equal(s->red->sign[a2], -1); /* both enter mid */
    assert_int_not_equal(s->red->col[b], s->red->col[a1]);
    assert_int_not_equal(s->red->col[p], s->red->col[back]);
    assert_int_not_equal(s->red->col[p], s->red->col[b]);
    load(&g, parallel, 0);
    run_to(&f, 600);
    run_to(&g, 600);
    const char *vars[] = {"a1.m_flow", "a2.m_flow", "b.m_flow", "pump.m_flow", "mid.T", "join.T",
                          "split.p", "mid.p", NULL};
    for (int k = 0; vars[k]; k++) {
        double x = var(&f, vars[k]), y = var(&g, vars[k]);
        assert_float_equal(x, y, 1e-6 * fmax(1.0, fabs(y)));
    }
    assert_float_equal(var(&f, "a2.m_flow"), -var(&f, "a1.m_flow"), 1e-15);
    /* the paths share the flow as sqrt(16/4) (the laws' zero-flow smoothing and
     * the temperatures' p/rho aside: 1e-4) */
    assert_float_equal(var(&f, "a1.m_flow") / var(&f, "b.m_flow"), 2.0, 1e-4);
    assert_balance(&f, 1e-7);
    finish(&f);
    finish(&g);
}

/* The trajectory of a run: its output callback's values at every interval. */
typedef struct track {
    double v[1024][16];
    int rows;
} track;

static int track_row(void *user, double t, const double *values, int n)
{
    (void)t;
    track *k = user;
    if (k->rows < 1024)
        memcpy(k->v[k->rows++], values, sizeof(double) * (size_t)n);
    return 0;
}

/* The ring's temperatures and its loop flow every 0.1 s into k. */
static void track_ring(vtm_sim *s, int N, track *k)
{
    int vars[16];
    char name[32];
    for (int i = 0; i <= N; i++) {
        snprintf(name, sizeof name, i < N ? "v%d.T" : "pump.m_flow", i);
        vars[i] = vtm_sim_var_index(s, name);
        assert_true(vars[i] >= 0);
    }
    k->rows = 0;
    assert_int_equal(vtm_sim_set_output(s, 0.1, vars, N + 1, track_row, k), VTM_OK);
}

/* The largest difference from ref's over the run of a's temperatures (the
 * first N columns), or of its flow (column N). */
static double track_err(const track *a, const track *ref, int N, int flow)
{
    assert_int_equal(a->rows, ref->rows);
    double e = 0;
    for (int r = 0; r < a->rows; r++)
        for (int i = flow ? N : 0; i < (flow ? N + 1 : N); i++)
            e = fmax(e, fabs(a->v[r][i] - ref->v[r][i]));
    return e;
}

/* A closed series loop of N volumes (one the reference) and N elements keeps
 * one flow: 3N -> 2N + 1 unknowns, N - 1 mass equations dropped. */
static void test_ring_counts(void **state)
{
    (void)state;
    char text[16384];
    int N = 12, len = snprintf(text, sizeof text, "vtm: 1\nname: ring\nmedia:\n" COOLANT "components:\n");
    for (int i = 0; i < N; i++)
        len += snprintf(text + len, sizeof text - (size_t)len,
                        "  v%d: {type: volume, medium: coolant, V: \"1 L\", T0: \"%d degC\"%s}\n", i,
                        20 + i, i ? "" : ", reference: true, p0: \"1.5 bar\"");
    len += snprintf(text + len, sizeof text - (size_t)len,
                    "  pump: {type: pump, from: v0, to: v1, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9}\n");
    for (int i = 1; i < N; i++)
        len += snprintf(text + len, sizeof text - (size_t)len,
                        "  r%d: {type: resistance, from: v%d, to: v%d, c2: 1.0e9}\n", i, i, (i + 1) % N);
    snprintf(text + len, sizeof text - (size_t)len, "simulation: {stop: 100}\n");
    fixture f;
    start(&f, text);
    assert_int_equal(f.sim->n, 3 * N);
    assert_int_equal(f.sim->n - f.sim->red->naliased, 2 * N + 1);
    assert_int_equal(f.sim->red->ndropped, N - 1);
    /* every pressure but the pump's outlet v1 torn: N + 2 unknowns */
    assert_int_equal(f.sim->red->nt, N - 1);
    assert_int_equal(f.sim->red->n, N + 2);
    char *buf = NULL;
    size_t sz = 0;
    FILE *mf = open_memstream(&buf, &sz);
    assert_int_equal(vtm_model_write_reduction(f.model, mf), VTM_OK);
    fclose(mf);
    assert_non_null(strstr(buf, "reduced: 12 flow unknowns aliased to 1 (11 mass equations "
                                "dropped); 36 -> 25 unknowns"));
    assert_non_null(strstr(buf, "torn: 11 pressures computed along chains (11 equations "
                                "dropped); 25 -> 14 unknowns"));
    assert_non_null(strstr(buf, "liquid pressures kept as unknowns: v1.p\n"));
    free(buf);
    /* VTM_REDUCE=0: the integrator gets the full system */
    setenv("VTM_REDUCE", "0", 1);
    vtm_sim *s2 = NULL;
    assert_int_equal(vtm_sim_new(f.model, &s2), VTM_OK);
    assert_false(s2->red && s2->red->active);
    unsetenv("VTM_REDUCE");
    static track tr, tf, tref;
    track_ring(f.sim, N, &tr);
    track_ring(s2, N, &tf);
    run_to(&f, 100);
    assert_int_equal(vtm_sim_run(s2, 100), VTM_OK);
    double a = var(&f, "v6.T"), b = vtm_sim_var_value(s2, vtm_sim_var_index(s2, "v6.T"));
    assert_float_equal(a, b, 1e-4);
    /* the error test counts each unknown the integrator solves for once
     * (IDAS's weights, solve.c): on the reduced system the 12 temperatures
     * are 12 of 14 unknowns, on the full one 12 of 36 beside 12 flows and 12
     * pressures whose errors are the loop flow's and its pressures' (aliased
     * or torn in the reduction), so the reduced test is the tighter one: more
     * steps, and over the run (every 0.1 s) temperatures at least as close
     * as the full run's to a reduced run at rtol = atol = 1e-10 */
    vtm_stats sr, sf;
    vtm_sim_stats(f.sim, &sr);
    vtm_sim_stats(s2, &sf);
    assert_int_equal(vtm_model_set_param(f.model, "simulation.rtol", 1e-10), VTM_OK);
    assert_int_equal(vtm_model_set_param(f.model, "simulation.atol", 1e-10), VTM_OK);
    vtm_sim *s3 = NULL;
    assert_int_equal(vtm_sim_new(f.model, &s3), VTM_OK);
    track_ring(s3, N, &tref);
    assert_int_equal(vtm_sim_run(s3, 100), VTM_OK);
    assert_int_equal(tref.rows, 1001);
    double erT = track_err(&tr, &tref, N, 0), efT = track_err(&tf, &tref, N, 0),
           erm = track_err(&tr, &tref, N, 1), efm = track_err(&tf, &tref, N, 1);
    print_message("steps reduced %ld, full %ld; Jacobians %ld, %ld; largest error against "
                  "rtol 1e-10: T reduced %.3g K, full %.3g K; m_flow %.3g, %.3g kg/s\n",
                  sr.steps, sf.steps, sr.jacobians, sf.jacobians, erT, efT, erm, efm);
    assert_true(sr.steps >= sf.steps);
    assert_true(erT <= efT);
    /* the loop flow (constant here: algebraic, fixed by the pump and the
     * resistances) is one unknown of 14 now, where the full run counts its
     * 12 copies: within its own tolerance rtol |m| + atol (the defaults,
     * 1e-6), no longer far below it (the old weights, which counted the 12:
     * 5.3e-8 kg/s) */
    assert_true(erm <= 1e-6 * fabs(tref.v[0][N]) + 1e-6);
    vtm_sim_free(s3);
    vtm_sim_free(s2);
    finish(&f);
}

/* A loop whose middle resistance has the viscosity correction (an oil of
 * constant density and cp whose viscosity falls 100x from 0 to 100 degC): its
 * law reads the upwind temperature, so b.p, which only it could give, stays an
 * unknown (torn, every pressure downstream would read the temperatures
 * upstream); c.p follows from `back` and sump's reference. */
static const char *visc_loop =
    "vtm: 1\nname: visc\nmedia:\n  oil: {kind: liquid, table: %s}\ncomponents:\n"
    "  sump: {type: volume, medium: oil, V: \"2 L\", T0: \"40 degC\", reference: true, p0: \"1.5 bar\"}\n"
    "  a: {type: volume, medium: oil, V: \"1 L\", T0: \"40 degC\", heat: \"3 kW\"}\n"
    "  b: {type: volume, medium: oil, V: \"1 L\", T0: \"40 degC\"}\n"
    "  c: {type: volume, medium: oil, V: \"1 L\", T0: \"40 degC\"}\n"
    "  pump: {type: pump, from: sump, to: a, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9}\n"
    "  r1: {type: resistance, from: a, to: b, c2: 1.0e9}\n"
    "  visc: {type: resistance, from: b, to: c, c2: 2.0e9, c1: 1.0e6, T_visc: \"40 degC\", n_visc: 0.25}\n"
    "  back: {type: resistance, from: c, to: sump, c2: 1.0e9}\n"
    "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
    "  loss: {type: conductor, a: c, b: amb, G: \"100 W/K\"}\n"
    "simulation: {stop: 300, rtol: 1e-9, atol: 1e-9%s}\n";

static const char *oil_table(void)
{
    static char path[256];
    snprintf(path, sizeof path, "%s/test_reduce_oil_%d.csv", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp",
             (int)getpid());
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("# constant rho and cp, mu falling 100x: a made-up oil for test_reduce\n"
          "T [degC],cp [J/(kg*K)],rho [kg/m^3],mu [mPa*s]\n"
          "0,2000,870,1000\n100,2000,870,10\n", f);
    fclose(f);
    return path;
}

static void load_visc(fixture *f, int reduce)
{
    char text[4096];
    snprintf(text, sizeof text, visc_loop, oil_table(), reduce ? "" : ", reduce: false");
    start(f, text);
}

/* A ring of N volumes (v0 the reference) and one pump, N - 1 resistances. */
static void ring_text(char *text, size_t size, int N)
{
    int len = snprintf(text, size, "vtm: 1\nname: ring\nmedia:\n" COOLANT "components:\n");
    for (int i = 0; i < N; i++)
        len += snprintf(text + len, size - (size_t)len,
                        "  v%d: {type: volume, medium: coolant, V: \"1 L\", T0: \"%d degC\"%s%s}\n", i,
                        20 + i, i ? "" : ", reference: true, p0: \"1.5 bar\"",
                        i == N / 2 ? ", heat: \"20 kW\"" : "");
    len += snprintf(text + len, size - (size_t)len,
                    "  pump: {type: pump, from: v0, to: v1, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9}\n");
    for (int i = 1; i < N; i++)
        len += snprintf(text + len, size - (size_t)len,
                        "  r%d: {type: resistance, from: v%d, to: v%d, c2: 1.0e9}\n", i, i, (i + 1) % N);
    len += snprintf(text + len, size - (size_t)len,
                    "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
                    "  loss: {type: conductor, a: v%d, b: amb, G: \"300 W/K\"}\n", N - 1);
    snprintf(text + len, size - (size_t)len, "simulation: {stop: 100, rtol: 1e-9, atol: 1e-9}\n");
}

/* The reduced Jacobian (the full one folded, the torn pairs eliminated)
 * against central differences of the reduced residual, at the state reached
 * and with every flow reversed. The differences as vtm check --jacobian takes
 * them (jaccheck.c: steps 1e-6 max(|v|, 1e-2), tolerance on the entry and
 * 5e-3 of its row's largest): with torn pressures a flow moves the pressures
 * along its chain, so an energy row's large enthalpy terms no longer cancel
 * bit for bit, and its rounding over a step of 1e-6 is some 1e-4 W/(kg/s). */
static void check_reduced_jacobian(fixture *f, double t)
{
    vtm_sim *s = f->sim;
    vtm__reduce *r = s->red;
    int n = r->n;
    double *y = calloc((size_t)n, sizeof *y), *yp = calloc((size_t)n, sizeof *yp);
    double *J0 = calloc((size_t)r->nnz, sizeof *J0), *J1 = calloc((size_t)r->nnz, sizeof *J1);
    double *Fa = calloc((size_t)n, sizeof *Fa), *Fb = calloc((size_t)n, sizeof *Fb);
    double *scale = calloc((size_t)n, sizeof *scale);
    assert_true(y && yp && J0 && J1 && Fa && Fb && scale);
    for (int flip = 0; flip < 2; flip++) {
        vtm__reduce_compress(s, vtm__sim_y(s), y);
        vtm__reduce_compress(s, vtm__sim_yp(s), yp);
        for (int k = 0; flip && k < s->n; k++)
            if (!s->udiff[k] && strstr(s->uname[k], "m_flow") && r->sign[k] && r->rep[r->col[k]] == k)
                y[r->col[k]] = -y[r->col[k]];
        assert_int_equal(vtm__reduce_jacobian(s, t, y, yp, 0.0, J0), 0);
        assert_int_equal(vtm__reduce_jacobian(s, t, y, yp, 1.0, J1), 0);
        for (int i = 0; i < n; i++)
            scale[i] = 0;
        for (int c = 0; c < n; c++)
            for (long k = r->colptr[c]; k < r->colptr[c + 1]; k++)
                scale[r->rowind[k]] = fmax(scale[r->rowind[k]], fabs(J0[k]) + fabs(J1[k] - J0[k]));
        int bad = 0, checked = 0;
        for (int prime = 0; prime < 2; prime++)
            for (int c = 0; c < n; c++) {
                double *v = prime ? yp : y, keep = v[c], h = 1e-6 * fmax(fabs(keep), 1e-2);
                v[c] = keep + h;
                assert_true(vtm__reduce_residual(s, t, y, yp, Fa) >= 0);
                v[c] = keep - h;
                assert_true(vtm__reduce_residual(s, t, y, yp, Fb) >= 0);
                v[c] = keep;
                for (int i = 0; i < n; i++) {
                    double fd = (Fa[i] - Fb[i]) / (2 * h), an = 0;
                    for (long k = r->colptr[c]; k < r->colptr[c + 1]; k++)
                        if (r->rowind[k] == i)
                            an = prime ? J1[k] - J0[k] : J0[k];
                    if (an == 0 && fd == 0)
                        continue;
                    checked++;
                    double big = fmax(fabs(an), fabs(fd)) + 5e-3 * scale[i];
                    if (fabs(an - fd) > 1e-5 * big + 1e-12) {
                        printf("flip %d: d(%s)/d%s(%s): analytic %.10g, fd %.10g\n", flip,
                               s->ename[r->eq[i]], prime ? "'" : "", s->uname[r->rep[c]], an, fd);
                        bad++;
                    }
                }
            }
        assert_true(checked > n);
        assert_int_equal(bad, 0);
    }
    assert_int_equal(r->ign_nonzero, 0); /* no entry taken as zero was not */
    free(y);
    free(yp);
    free(J0);
    free(J1);
    free(Fa);
    free(Fb);
    free(scale);
}

static void test_reduced_jacobian(void **state)
{
    (void)state;
    fixture f;
    load(&f, parallel, 1);
    run_to(&f, 50);
    check_reduced_jacobian(&f, 50);
    finish(&f);
    load(&f, reversed_loop, 1);
    run_to(&f, 50);
    check_reduced_jacobian(&f, 50);
    finish(&f);
    char text[16384];
    ring_text(text, sizeof text, 12);
    start(&f, text);
    run_to(&f, 50);
    assert_int_equal(f.sim->red->nt, 11);
    check_reduced_jacobian(&f, 50);
    finish(&f);
    load_visc(&f, 1);
    run_to(&f, 50);
    check_reduced_jacobian(&f, 50);
    finish(&f);
}

/* The full Jacobian with and without the law and capacity elements'
 * records (build.c jac_records: the resistances and the volumes of constant
 * heat that are no reference add their entries themselves otherwise), and
 * the reduced one with and without vtm__reduce_jacobian's flat lists: the
 * same bits, at the state reached, with every flow reversed, and with a NaN
 * flow (the records step aside, the components name it: the same failure). */
static void jacobian_both_ways(vtm_sim *s, double t, const double *y, const double *yp,
                               double cj, double *J1, double *J2)
{
    memset(J1, 0x5a, sizeof(double) * (size_t)s->nnz); /* anything: both must write it all */
    memset(J2, 0xa5, sizeof(double) * (size_t)s->nnz);
    int rc1 = vtm__jacobian_of(s, -1, t, y, yp, cj, J1);
    const struct vtm__jrec **keep = malloc(sizeof *keep * (size_t)s->ncomps);
    assert_non_null(keep);
    for (int i = 0; i < s->ncomps; i++) {
        keep[i] = s->comps[i].jrec;
        s->comps[i].jrec = NULL;
    }
    int rc2 = vtm__jacobian_of(s, -1, t, y, yp, cj, J2);
    for (int i = 0; i < s->ncomps; i++)
        s->comps[i].jrec = keep[i];
    free(keep);
    assert_int_equal(rc1, rc2);
    assert_memory_equal(J1, J2, sizeof(double) * (size_t)s->nnz);
}

static void test_jacobian_records(void **state)
{
    (void)state;
    fixture f;
    load(&f, reversed_loop, 0);
    run_to(&f, 50);
    vtm_sim *s = f.sim;
    int n = s->n, recs = 0;
    double *y = malloc(sizeof(double) * n), *yp = malloc(sizeof(double) * n);
    double *J1 = malloc(sizeof(double) * (size_t)s->nnz), *J2 = malloc(sizeof(double) * (size_t)s->nnz);
    assert_true(y && yp && J1 && J2);
    memcpy(y, vtm__sim_y(s), sizeof(double) * n);
    memcpy(yp, vtm__sim_yp(s), sizeof(double) * n);
    for (int i = 0; i < s->ncomps; i++)
        recs += s->comps[i].jrec != NULL;
    assert_int_equal(recs, 6); /* r1, r2, r3 and the volumes b, c, d (a is the reference) */
    jacobian_both_ways(s, 50, y, yp, 0.37, J1, J2);
    for (int b = 0; b < s->nbranches; b++)
        y[s->branches[b]->m] = -y[s->branches[b]->m];
    jacobian_both_ways(s, 50, y, yp, 0.37, J1, J2);
    y[s->branches[1]->m] = NAN;
    jacobian_both_ways(s, 50, y, yp, 0.37, J1, J2);
    free(y), free(yp), free(J1), free(J2);
    finish(&f);
    /* the reduced ring: the lists against the loops */
    char text[16384];
    ring_text(text, sizeof text, 12);
    start(&f, text);
    run_to(&f, 50);
    s = f.sim;
    vtm__reduce *r = s->red;
    assert_true(r && r->nt == 11);
    double *yr = malloc(sizeof(double) * r->n), *ypr = malloc(sizeof(double) * r->n);
    J1 = malloc(sizeof(double) * (size_t)r->nnz), J2 = malloc(sizeof(double) * (size_t)r->nnz);
    assert_true(yr && ypr && J1 && J2);
    vtm__reduce_compress(s, vtm__sim_y(s), yr);
    vtm__reduce_compress(s, vtm__sim_yp(s), ypr);
    for (int pass = 0; pass < 2; pass++) {
        if (pass) /* every flow reversed: the one flow unknown */
            for (int i = 0; i < r->n; i++)
                if (s->red->rep[i] == s->branches[0]->m)
                    yr[i] = -yr[i];
        memset(J1, 0x5a, sizeof(double) * (size_t)r->nnz);
        memset(J2, 0xa5, sizeof(double) * (size_t)r->nnz);
        assert_int_equal(vtm__reduce_jacobian(s, 50, yr, ypr, 0.37, J1), 0);
        assert_int_equal(r->fl_state, 1);
        r->fl_state = -1; /* the loops */
        assert_int_equal(vtm__reduce_jacobian(s, 50, yr, ypr, 0.37, J2), 0);
        r->fl_state = 1;
        assert_memory_equal(J1, J2, sizeof(double) * (size_t)r->nnz);
    }
    free(yr), free(ypr), free(J1), free(J2);
    finish(&f);
}

/* The viscosity-corrected resistance's equation is not torn (it reads a
 * temperature), the plain ones are; the run equals the unreduced one. */
static void test_viscosity_not_torn(void **state)
{
    (void)state;
    fixture f, g;
    load_visc(&f, 1);
    vtm__reduce *r = f.sim->red;
    assert_non_null(r);
    assert_int_equal(r->nt, 2);
    assert_string_equal(f.sim->uname[r->t_u[0]], "sump.p");
    assert_string_equal(f.sim->uname[r->t_u[1]], "c.p");
    assert_string_equal(f.sim->ename[r->t_eq[1]], "back.momentum");
    for (int k = 0; k < r->nt; k++)
        assert_string_not_equal(f.sim->ename[r->t_eq[k]], "visc.momentum");
    assert_int_equal(r->t_of_u[f.sim->vars[index_of(&f, "b.p")].unknown], -1);
    load_visc(&g, 0);
    run_to(&f, 300);
    run_to(&g, 300);
    const char *vars[] = {"pump.m_flow", "visc.dp", "back.dp", "a.T", "b.T", "c.T", "a.p", "b.p", "c.p",
                          "pump.power", NULL};
    for (int k = 0; vars[k]; k++) {
        double x = var(&f, vars[k]), y = var(&g, vars[k]);
        assert_float_equal(x, y, 1e-6 * fmax(1.0, fabs(y)));
    }
    assert_true(var(&f, "c.T") > 313.2); /* the heat went round */
    assert_balance(&f, 1e-7);
    finish(&f);
    finish(&g);
    unlink(oil_table());
}

/* The ring's torn pressures (p_i from v0 back along the chain) equal the
 * unreduced run's, and so do the flow and the temperatures. */
static void test_ring_torn_equals_full(void **state)
{
    (void)state;
    char text[16384];
    ring_text(text, sizeof text, 12);
    fixture f;
    start(&f, text);
    setenv("VTM_REDUCE", "0", 1);
    vtm_sim *g = NULL;
    assert_int_equal(vtm_sim_new(f.model, &g), VTM_OK);
    unsetenv("VTM_REDUCE");
    run_to(&f, 100);
    assert_int_equal(vtm_sim_run(g, 100), VTM_OK);
    char name[32];
    for (int i = 0; i < 12; i++)
        for (int q = 0; q < 2; q++) {
            snprintf(name, sizeof name, "v%d.%s", i, q ? "p" : "T");
            double a = var(&f, name), b = vtm_sim_var_value(g, vtm_sim_var_index(g, name));
            assert_float_equal(a, b, 1e-6 * fmax(1.0, fabs(b)));
        }
    double m = var(&f, "pump.m_flow");
    assert_true(m > 1);
    assert_float_equal(m, vtm_sim_var_value(g, vtm_sim_var_index(g, "pump.m_flow")), 1e-6 * m);
    /* each resistance's law holds exactly along the chain */
    for (int i = 2; i < 12; i++) {
        snprintf(name, sizeof name, "r%d.dp", i);
        double q = m / 1040, dp = 1.0e9 * q * sqrt(q * q + 1e-10);
        assert_float_equal(var(&f, name), dp, 1e-9 * dp);
    }
    assert_balance(&f, 1e-7);
    vtm_sim_free(g);
    finish(&f);
}

/* A loop whose chain runs through a valve (its equation solved for its
 * `from` pressure) and a resistance written against the flow (solved for its
 * `to` pressure, which is also its upwind node: the transport reads the
 * pressure just found), both in branch_law_residual. Against the unreduced
 * run, the reduced Jacobian against differences, and a non-finite flow named
 * by the chain's first element that reads it, with its equation. */
static const char *law_loop =
    "vtm: 1\nname: law_loop\nmedia:\n" COOLANT "components:\n"
    "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: \"20 degC\", reference: true, p0: \"1.5 bar\"}\n"
    "  a: {type: volume, medium: coolant, V: \"1 L\", T0: \"30 degC\"}\n"
    "  b: {type: volume, medium: coolant, V: \"1 L\", T0: \"40 degC\", heat: \"8 kW\"}\n"
    "  c: {type: volume, medium: coolant, V: \"1 L\", T0: \"50 degC\"}\n"
    "  pump: {type: pump, from: tank, to: a, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9, efficiency: 0.5}\n"
    "  r: {type: resistance, from: a, to: b, c2: 1.0e9}\n"
    "  r2: {type: resistance, from: c, to: b, c2: 2.0e9}\n"
    "  vlv: {type: valve, from: c, to: tank, c2: 1.0e9, opening: 0.6}\n"
    "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
    "  loss: {type: conductor, a: c, b: amb, G: \"300 W/K\"}\n"
    "simulation: {stop: 300, rtol: 1e-9, atol: 1e-9%s}\n";

static void test_torn_law_elements(void **state)
{
    (void)state;
    fixture f, g;
    load(&f, law_loop, 1);
    load(&g, law_loop, 0);
    vtm_sim *s = f.sim;
    vtm__reduce *r = s->red;
    assert_non_null(r);
    const char *torn[3] = {"tank.p", "c.p", "b.p"}, *from[3] = {"tank.reference_pressure",
                                                             "vlv.momentum", "r2.momentum"};
    assert_int_equal(r->nt, 3);
    for (int k = 0; k < 3; k++) {
        assert_string_equal(s->uname[r->t_u[k]], torn[k]);
        assert_string_equal(s->ename[r->t_eq[k]], from[k]);
    }
    run_to(&f, 300);
    run_to(&g, 300);
    const char *names[] = {"pump.m_flow", "r2.m_flow", "a.T", "b.T", "c.T", "tank.T",
                           "a.p", "b.p", "c.p", "loss.Q", "vlv.dp", "r2.dp", NULL};
    for (int k = 0; names[k]; k++) {
        double x = var(&f, names[k]), y = var(&g, names[k]);
        assert_float_equal(x, y, 1e-6 * fmax(1.0, fabs(y)));
    }
    assert_true(var(&f, "pump.m_flow") > 0.3 && var(&f, "loss.Q") > 1000);
    assert_float_equal(var(&f, "r2.m_flow"), -var(&f, "pump.m_flow"), 1e-15);
    assert_balance(&f, 1e-7);
    check_reduced_jacobian(&f, 300);
    /* a NaN flow: the valve, first in the chain to read it, is named, with its equation */
    double *y = calloc((size_t)r->n, sizeof *y), *yp = calloc((size_t)r->n, sizeof *yp);
    double *F = calloc((size_t)r->n, sizeof *F);
    assert_true(y && yp && F);
    vtm__reduce_compress(s, vtm__sim_y(s), y);
    vtm__reduce_compress(s, vtm__sim_yp(s), yp);
    y[r->col[s->vars[index_of(&f, "pump.m_flow")].unknown]] = NAN;
    assert_int_equal(vtm__reduce_residual(s, 300, y, yp, F), 1);
    assert_true(s->nf_comp >= 0);
    assert_string_equal(s->comps[s->nf_comp].def->name, "vlv");
    assert_string_equal(s->ename[s->nf_eq], "vlv.momentum");
    free(y);
    free(yp);
    free(F);
    finish(&f);
    finish(&g);
}

/* A plugin's flow element (tests/fixtures/flow_law.c, dp = k m) written with
 * branch_law_residual, and with res_add and branch_residual (`split`): its
 * pressures are torn either way, the two runs agree to the last bit, and
 * both agree with the unreduced run. */
static void load_flow_law(fixture *f, const char *split, int reduce)
{
    char text[4096];
    const char *dir = getenv("VTM_FIXTURE_DIR");
    assert_non_null(dir);
    snprintf(text, sizeof text,
             "vtm: 1\nname: flow_law\nplugins: [\"%s/flow_law.so\"]\nmedia:\n" COOLANT "components:\n"
             "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: \"20 degC\", reference: true, p0: \"1.5 bar\"}\n"
             "  a: {type: volume, medium: coolant, V: \"1 L\", T0: \"30 degC\", heat: \"6 kW\"}\n"
             "  b: {type: volume, medium: coolant, V: \"1 L\", T0: \"40 degC\"}\n"
             "  c: {type: volume, medium: coolant, V: \"1 L\", T0: \"50 degC\"}\n"
             "  pump: {type: pump, from: tank, to: a, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9, efficiency: 0.5}\n"
             "  f1: {type: fixture_flow_law, from: a, to: b, k: 2.0e4%s}\n"
             "  f2: {type: fixture_flow_law, from: c, to: b, k: 3.0e4%s}\n"
             "  f3: {type: fixture_flow_law, from: c, to: tank, k: 1.0e4%s}\n"
             "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
             "  loss: {type: conductor, a: c, b: amb, G: \"250 W/K\"}\n"
             "simulation: {stop: 200, rtol: 1e-9, atol: 1e-9%s}\n",
             dir, split, split, split, reduce ? "" : ", reduce: false");
    start(f, text);
}

static void test_plugin_flow_law(void **state)
{
    (void)state;
    fixture f, g, h;
    load_flow_law(&f, "", 1);
    load_flow_law(&g, ", split: true", 1);
    load_flow_law(&h, "", 0);
    for (int k = 0; k < 2; k++) {
        vtm__reduce *r = (k ? g.sim : f.sim)->red;
        assert_non_null(r);
        assert_int_equal(r->nt, 3); /* tank.p, c.p from f3, b.p from f2 (against its flow) */
        assert_string_equal((k ? g.sim : f.sim)->ename[r->t_eq[2]], "f2.momentum");
    }
    run_to(&f, 200);
    run_to(&g, 200);
    run_to(&h, 200);
    const char *names[] = {"pump.m_flow", "f2.m_flow", "a.T", "b.T", "c.T", "tank.T", "a.p",
                           "b.p", "c.p", "loss.Q", NULL};
    for (int k = 0; names[k]; k++) {
        double x = var(&f, names[k]);
        assert_true(x == var(&g, names[k])); /* the same numbers, bit for bit */
        assert_float_equal(x, var(&h, names[k]), 1e-6 * fmax(1.0, fabs(x)));
    }
    double m = var(&f, "pump.m_flow");
    assert_true(m > 0.3);
    assert_float_equal(var(&f, "f2.m_flow"), -m, 1e-15);
    assert_float_equal(var(&f, "c.p") - var(&f, "b.p"), -3.0e4 * m, 1e-9 * 3.0e4 * m);
    assert_balance(&f, 1e-7);
    check_reduced_jacobian(&f, 200);
    finish(&f);
    finish(&g);
    finish(&h);
}

/* F by each component's own residual callback, in model order (what the
 * residual passes did before residual_frame). */
static int residual_by_callbacks(vtm_sim *s, const double *y, const double *yp, double *F)
{
    vtm_eval ev;
    vtm__eval_begin(s, &ev, VTM__EV_RESIDUAL, 0, y, yp);
    ev.F = F;
    memset(F, 0, sizeof(double) * (size_t)s->neq);
    for (int i = 0; i < s->ncomps; i++) {
        ev.comp = &s->comps[i];
        ev.comp->type->residual(ev.comp, &ev);
    }
    return vtm__eval_finish(s, &ev);
}

/* The residual passes call a volume's residual_frame (no host call in its
 * leaf case: a liquid of constant properties, a constant heat, no reference,
 * no heat account), other passes its residual: the same terms bit for bit in
 * every case (leaf c, reference a, a heat account b, a heat by reference d,
 * a gas g), at the start and at a state with every y' nonzero; the constant
 * heat read where it is kept, so that moving it (as sensitivity analysis does)
 * moves the term (c's energy row at rest is -heat); a temperature of 0 K
 * still reported invalid. */
static void test_volume_residual_frame(void **state)
{
    (void)state;
    char text[4096];
    snprintf(text, sizeof text, "%s",
             "vtm: 1\nname: frame\nmedia:\n" COOLANT
             "  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
             "components:\n"
             "  a: {type: volume, medium: coolant, V: \"2 L\", T0: \"20 degC\", reference: true, p0: \"1.5 bar\"}\n"
             "  b: {type: volume, medium: coolant, V: \"3 L\", T0: \"30 degC\", heat: \"10 kW\"}\n"
             "  c: {type: volume, medium: coolant, V: \"4 L\", T0: \"40 degC\", C_wall: \"2 kJ/K\"}\n"
             "  d: {type: volume, medium: coolant, V: \"5 L\", T0: \"50 degC\", heat: loss.Q}\n"
             "  g: {type: volume, medium: air, V: \"1 L\", T0: \"300 K\"}\n"
             "  pump: {type: pump, from: a, to: b, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9, efficiency: 0.5}\n"
             "  r1: {type: resistance, from: b, to: c, c2: 3.0e9}\n"
             "  r2: {type: resistance, from: c, to: d, c2: 4.0e9}\n"
             "  r3: {type: resistance, from: d, to: a, c2: 1.0e9}\n"
             "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
             "  loss: {type: conductor, a: d, b: amb, G: \"200 W/K\"}\n"
             "simulation: {stop: 600, reduce: false}\n");
    fixture f;
    start(&f, text);
    vtm_sim *s = f.sim;
    int n = s->n, neq = s->neq;
    double *y = malloc(sizeof(double) * n), *yp = malloc(sizeof(double) * n);
    double *F1 = malloc(sizeof(double) * neq), *F2 = malloc(sizeof(double) * neq);
    assert_true(y && yp && F1 && F2);
    memcpy(y, s->y0, sizeof(double) * n);
    for (int pass = 0; pass < 2; pass++) {
        for (int k = 0; k < n; k++)
            yp[k] = pass ? 0.01 * (k + 1) : 0;
        assert_int_equal(vtm__residual(s, 0, y, yp, F1), 0);
        assert_int_equal(residual_by_callbacks(s, y, yp, F2), 0);
        assert_memory_equal(F1, F2, sizeof(double) * neq);
    }
    /* c's energy row: C dT/dt - heat, C = rho V cp + C_wall; its heat moved */
    int ci = -1, eq = -1, Tc = vtm_sim_var_index(s, "c.T");
    for (int i = 0; i < s->ncomps; i++)
        if (!strcmp(s->comps[i].def->name, "c"))
            ci = i;
    assert_true(ci >= 0 && Tc >= 0);
    for (int e = 0; e < neq; e++)
        if (!strcmp(s->ename[e], "c.energy"))
            eq = e;
    assert_true(eq >= 0);
    vtm_signal *heat = s->comps[ci].pv[6].sig;
    assert_non_null(heat);
    assert_int_equal(heat->kind, VTM__SIG_CONST);
    heat->v = 123.0;
    memset(yp, 0, sizeof(double) * n); /* the row is the heat alone: no flow at y0 */
    assert_int_equal(vtm__residual(s, 0, y, yp, F1), 0);
    assert_int_equal(residual_by_callbacks(s, y, yp, F2), 0);
    assert_memory_equal(F1, F2, sizeof(double) * neq);
    int u = s->vars[Tc].unknown;
    assert_true(u >= 0);
    heat->v = 0;
    assert_int_equal(vtm__residual(s, 0, y, yp, F2), 0);
    assert_float_equal(F1[eq], -123.0, 1e-12);
    assert_float_equal(F2[eq], 0.0, 0.0);
    /* 0 K: invalid through the leaf's fallback, named */
    y[u] = 0;
    assert_int_equal(vtm__residual(s, 0, y, yp, F1), 1);
    free(y), free(yp), free(F1), free(F2);
    finish(&f);
}

/* vtm__reduce_residual zeroes only the rows it wrote (not all of F) and
 * leaves the full residual in red->F: after passes at three states (the
 * start, after 50 s, every flow reversed after a pass with NaN flows) its kept rows are the reduced
 * residual, and every row is the full residual at the expanded state (the
 * dropped and torn rows zero there, to rounding of the row's terms). */
static void test_reduce_full_F(void **state)
{
    (void)state;
    char text[16384];
    ring_text(text, sizeof text, 12);
    fixture f;
    start(&f, text);
    vtm_sim *s = f.sim;
    vtm__reduce *r = s->red;
    assert_non_null(r);
    assert_true(r->nt > 0 && r->nzrow > 0);
    int n = r->n, neq = s->neq;
    double *yr = malloc(sizeof(double) * n), *ypr = malloc(sizeof(double) * n);
    double *Fr = malloc(sizeof(double) * n), *F = malloc(sizeof(double) * neq);
    double *y = malloc(sizeof(double) * s->n), *yp = malloc(sizeof(double) * s->n);
    assert_true(yr && ypr && Fr && F && y && yp);
    for (int pass = 0; pass < 3; pass++) {
        if (pass == 1)
            run_to(&f, 50);
        if (pass == 2) { /* a NaN flow first: no trace of it may stay in F */
            vtm__reduce_compress(s, vtm__sim_y(s), yr);
            for (int i = 0; i < n; i++)
                if (!s->udiff[r->rep[i]])
                    yr[i] = NAN;
            assert_int_not_equal(vtm__reduce_residual(s, 0, yr, ypr, Fr), -1);
            /* chain() starts each pressure from its last finite value: the
             * finite pass below must not inherit the NaN (a run recovers from
             * one bad Newton iterate) */
            for (int k = 0; k < r->nt; k++)
                assert_true(isfinite(r->t_val[k]));
        }
        vtm__reduce_compress(s, pass ? vtm__sim_y(s) : s->y0, yr);
        for (int i = 0; i < n; i++) {
            ypr[i] = 0.001 * (i + 1);
            if (pass == 2 && !s->udiff[r->rep[i]]) /* flows (and kept pressures) reversed */
                yr[i] = -yr[i];
        }
        assert_int_equal(vtm__reduce_residual(s, 0, yr, ypr, Fr), 0);
        for (int i = 0; i < r->neq; i++)
            assert_memory_equal(&r->F[r->eq[i]], &Fr[i], sizeof(double));
        memcpy(y, r->y, sizeof(double) * s->n);
        memcpy(yp, r->yp, sizeof(double) * s->n);
        assert_int_equal(vtm__residual(s, 0, y, yp, F), 0);
        for (int e = 0; e < neq; e++) /* the terms are up to ~1e6 W: 1e-3 is their rounding */
            if (!(fabs(r->F[e] - F[e]) <= 1e-9 * fabs(F[e]) + 1e-3))
                fail_msg("pass %d row %s: %.17g, full %.17g", pass, s->ename[e], r->F[e], F[e]);
    }
    free(yr), free(ypr), free(Fr), free(F), free(y), free(yp);
    finish(&f);
}

/* The reduced pass adds a leaf volume's energy term itself (vtm__energy_leaf)
 * with a copy of its heat constant: a constant changed after the build, with
 * sim->const_gen bumped as sens.c and jaccheck.c do, is the one the pass
 * adds (v3.energy moves by exactly the heat's change in the full residual's
 * terms, to their rounding), and putting it back gives the first pass's F bit
 * for bit. */
static void test_reduce_leaf_heat(void **state)
{
    (void)state;
    char text[16384];
    ring_text(text, sizeof text, 12);
    fixture f;
    start(&f, text);
    vtm_sim *s = f.sim;
    vtm__reduce *r = s->red;
    assert_non_null(r);
    assert_true(r->nt > 0);
    int ci = -1, eq = -1, n = r->n, neq = s->neq;
    for (int i = 0; i < s->ncomps; i++)
        if (!strcmp(s->comps[i].def->name, "v3"))
            ci = i;
    for (int e = 0; e < neq; e++)
        if (!strcmp(s->ename[e], "v3.energy"))
            eq = e;
    assert_true(ci >= 0 && eq >= 0);
    assert_non_null(s->comps[ci].leaf); /* a leaf: its term is the pass's own */
    vtm_signal *heat = s->comps[ci].pv[6].sig;
    assert_true(heat && heat->kind == VTM__SIG_CONST && heat->v == 0);
    double *yr = malloc(sizeof(double) * n), *ypr = malloc(sizeof(double) * n);
    double *Fr = malloc(sizeof(double) * n), *F0 = malloc(sizeof(double) * neq);
    double *F = malloc(sizeof(double) * neq);
    assert_true(yr && ypr && Fr && F0 && F);
    vtm__reduce_compress(s, s->y0, yr);
    for (int i = 0; i < n; i++)
        ypr[i] = 0.001 * (i + 1);
    assert_int_equal(vtm__reduce_residual(s, 0, yr, ypr, Fr), 0);
    memcpy(F0, r->F, sizeof(double) * neq);
    heat->v = 123.0;
    s->const_gen++;
    assert_int_equal(vtm__reduce_residual(s, 0, yr, ypr, Fr), 0);
    assert_int_equal(vtm__residual(s, 0, r->y, r->yp, F), 0); /* the volume's own code */
    assert_float_equal(r->F[eq] - F0[eq], -123.0, 1e-6);
    assert_float_equal(r->F[eq], F[eq], 1e-9 * fabs(F[eq]) + 1e-6);
    heat->v = 0;
    s->const_gen++;
    assert_int_equal(vtm__reduce_residual(s, 0, yr, ypr, Fr), 0);
    assert_memory_equal(r->F, F0, sizeof(double) * neq);
    free(yr), free(ypr), free(Fr), free(F0), free(F);
    finish(&f);
}

/* A mistyped key value is refused at its place. */
static void test_reduce_key(void **state)
{
    (void)state;
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    char text[4096];
    snprintf(text, sizeof text, parallel, ", reduce: maybe");
    assert_int_equal(vtm_model_load_string(ctx, text, "test.yaml", ".", &m), VTM_EMODEL);
    assert_non_null(strstr(vtm_errmsg(ctx), "reduce must be true or false"));
    vtm_ctx_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reversed_loop),  cmocka_unit_test(test_parallel_paths),
        cmocka_unit_test(test_ring_counts),    cmocka_unit_test(test_reduced_jacobian),
        cmocka_unit_test(test_viscosity_not_torn), cmocka_unit_test(test_ring_torn_equals_full),
        cmocka_unit_test(test_torn_law_elements), cmocka_unit_test(test_plugin_flow_law),
        cmocka_unit_test(test_reduce_key),
        cmocka_unit_test(test_volume_residual_frame),
        cmocka_unit_test(test_reduce_full_F),
        cmocka_unit_test(test_jacobian_records),
        cmocka_unit_test(test_reduce_leaf_heat),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
