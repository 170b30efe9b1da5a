/*
 * floor_ring1.c -- the second benchmark floor: the coolant ring of bench/ring_model.py
 * with ONE flow unknown, N + 1 unknowns in all, solved by hand with SUNDIALS IDAS +
 * SUNLinSol_KLU. This is what a Modelica compiler's alias elimination and tearing make of
 * the series circuit: every element carries the same mass flow m, and the pressures
 * follow from it along the chain, so they are computed, not solved for. bench/floor_ring.c
 * keeps vtm's 3N formulation (every T, p and m an unknown) and measures the
 * implementation; this one measures the formulation a user would compare against.
 *
 * usage: floor_ring1 N [TRACES.csv]     (N >= 4 volumes)
 *
 * ---- The ring (the same physics as floor_ring.c and ring_model.py) -------------------
 * N volumes v0 .. v{N-1} (rho = 1040 kg/m^3, cp = 3600 J/(kg K), V = 10 L / N, T(0) =
 * 25 degC); element e_j joins v_j to v_{j+1 mod N}: resistances r_j (j < N-1),
 * p_a - p_b = c2 reg(q), c2 = 8e9/(N-1) Pa s^2/m^6, and the pump e_{N-1} (v{N-1} -> v0),
 * p_b - p_a = R1 |w| w + 2 R2 w q - R3 reg(q), w = 300 rad/s, R1 = 2, R2 = 0, R3 = 2e9,
 * efficiency 1; q = m/rho, reg(q) = q sqrt(q^2 + d^2), d = 1e-5 m^3/s. v0 is the
 * reference, p0 = 1.5 bar. +40 kW into v{N/4}; 2000 W/K from v{N/2} to 25 degC.
 *
 * Unknowns (N + 1): T_0 .. T_{N-1} [K] (differential), m [kg/s] (algebraic, last).
 * Pressures from the chain: p_0 = P_REF, p_{i+1} = p_i - c2 reg(q) (i < N-1), so
 * p_i = P_REF - i c2 reg(q) and dp_i/dm = -i c2 reg'(q)/rho.
 *   row i < N  energy of v_i:  rho V cp dT_i/dt - (H_in - H_out) - Q_i = 0, with
 *              H_j = m (cp T_up + p_up/rho) (up = a if m >= 0 else b) and the pump's
 *              shaft power P = (p_0 - p_{N-1}) q / eff into its downstream node;
 *   row N      the loop's momentum: p_0 - p_{N-1} - (R1 |w| w + 2 R2 w q - R3 reg(q)) = 0,
 *              i.e. (N-1) c2 reg(q) + R3 reg(q) - R1 |w| w - 2 R2 w q = 0.
 * The residuals are those of floor_ring.c with its pressure and mass rows substituted, so
 * both floors (and vtm) integrate the same DAE up to the index of the unknowns.
 *
 * Analytic Jacobian; its CSC pattern (energy row i: T_{i-1}, T_i, T_{i+1}, m, both upwind
 * branches reserved; the momentum row: m) is built once, KLU analyses it once. rtol =
 * atol = 1e-6, outputs every 10 s by IDA_NORMAL to tstop = 3600 s, FTZ/DAZ set, as in
 * floor_ring.c. The traces (v{N/2}.T in degC, m, pump power, radiator heat, the columns
 * of ring_model.py) are kept in memory and written to TRACES.csv after the timing, in the
 * traces format of vtm run, so bench/run can compare them with vtm's.
 *
 * Output: on stderr one summary line in the form of `vtm run`'s; on stdout the physics
 * check of floor_ring.c.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#if defined(__SSE2__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#endif

#include <idas/idas.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#define RHO      1040.0
#define CP       3600.0
#define V_TOTAL  10e-3
#define T_START  298.15
#define P_REF    1.5e5
#define C2_TOTAL 8.0e9
#define PUMP_W   300.0
#define PUMP_R1  2.0
#define PUMP_R2  0.0
#define PUMP_R3  2.0e9
#define PUMP_EFF 1.0
#define Q_HEAT   40e3
#define G_RAD    2000.0
#define T_AMB    298.15
#define Q_REG    1e-5

#define T_STOP   3600.0
#define T_OUT    10.0
#define RTOL     1e-6
#define ATOL     1e-6

typedef struct {
    long n;
    double C, c2;
    long i_heat, i_rad;
    sunindextype neq, nnz;
    sunindextype *colptr, *rowval;
    /* slots of energy row i: [0] T_{i-1}, [1] T_i, [2] T_{i+1}, [3] m */
    sunindextype (*s)[4];
    sunindextype s_mm; /* momentum row, col m */
} ring1;

static void die(const char *what, long code)
{
    fprintf(stderr, "floor_ring1: %s failed (%ld)\n", what, code);
    exit(1);
}

#define CHECK(call)                                \
    do {                                           \
        int flag_ = (call);                        \
        if (flag_ < 0) die(#call, flag_);          \
    } while (0)

static void *xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p) die("malloc", (long)n);
    return p;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static double reg(double q) { return q * sqrt(q * q + Q_REG * Q_REG); }
static double dreg(double q)
{
    double s = sqrt(q * q + Q_REG * Q_REG);
    return (2.0 * q * q + Q_REG * Q_REG) / s;
}

static long prev(const ring1 *r, long i) { return (i + r->n - 1) % r->n; }
static long next(const ring1 *r, long i) { return (i + 1) % r->n; }

/* Pattern: column by column, rows ascending. Column j < N (T_j) holds the energy rows of
 * v_{j-1}, v_j, v_{j+1}; column N (m) every row. */
static void build_pattern(ring1 *r)
{
    long n = r->n;
    r->neq = n + 1;
    r->colptr = xmalloc((size_t)(r->neq + 1) * sizeof *r->colptr);
    r->rowval = xmalloc((size_t)(3 * n + n + 1) * sizeof *r->rowval);
    r->s = xmalloc((size_t)n * sizeof *r->s);
    sunindextype k = 0;
    for (long j = 0; j < n; j++) {
        r->colptr[j] = k;
        long rows[3] = {prev(r, j), j, next(r, j)};
        /* sort the three rows (they are distinct for n >= 4) */
        for (int a = 0; a < 3; a++)
            for (int b = a + 1; b < 3; b++)
                if (rows[b] < rows[a]) {
                    long t = rows[a];
                    rows[a] = rows[b];
                    rows[b] = t;
                }
        for (int a = 0; a < 3; a++) {
            long i = rows[a];
            r->rowval[k] = i;
            /* in row i, column j is T_{i-1}, T_i or T_{i+1} */
            int slot = j == prev(r, i) ? 0 : j == i ? 1 : 2;
            r->s[i][slot] = k++;
        }
    }
    r->colptr[n] = k;
    for (long i = 0; i <= n; i++) {
        r->rowval[k] = i;
        if (i < n)
            r->s[i][3] = k;
        else
            r->s_mm = k;
        k++;
    }
    r->colptr[n + 1] = k;
    r->nnz = k;
}

/* Pressure of v_i and its derivative by m. */
static double pres(const ring1 *r, long i, double q) { return P_REF - (double)i * r->c2 * reg(q); }
static double dpres(const ring1 *r, long i, double q) { return -(double)i * r->c2 * dreg(q) / RHO; }

static int residual(realtype t, N_Vector yy, N_Vector yp, N_Vector rr, void *data)
{
    const ring1 *r = data;
    const double *y = N_VGetArrayPointer(yy), *dy = N_VGetArrayPointer(yp);
    double *F = N_VGetArrayPointer(rr);
    long n = r->n;
    double m = y[n], q = m / RHO, rq = reg(q);
    int fwd = m >= 0;

    for (long i = 0; i < n; i++)
        F[i] = r->C * dy[i];
    for (long j = 0; j < n; j++) {
        long a = j, b = next(r, j), up = fwd ? a : b;
        double H = m * (CP * y[up] + pres(r, up, q) / RHO);
        F[a] += H;
        F[b] -= H;
    }
    double P = (double)(n - 1) * r->c2 * rq * q / PUMP_EFF; /* (p_0 - p_{N-1}) q / eff */
    F[fwd ? 0 : n - 1] -= P;
    F[r->i_heat] -= Q_HEAT;
    F[r->i_rad] += G_RAD * (y[r->i_rad] - T_AMB);
    F[n] = (double)(n - 1) * r->c2 * rq -
           (PUMP_R1 * fabs(PUMP_W) * PUMP_W + 2.0 * PUMP_R2 * PUMP_W * q - PUMP_R3 * rq);
    return 0;
}

static int jacobian(realtype t, realtype cj, N_Vector yy, N_Vector yp, N_Vector rr,
                    SUNMatrix J, void *data, N_Vector t1, N_Vector t2, N_Vector t3)
{
    const ring1 *r = data;
    const double *y = N_VGetArrayPointer(yy);
    long n = r->n;
    if (SUNSparseMatrix_NNZ(J) < r->nnz) return -1;
    memcpy(SUNSparseMatrix_IndexPointers(J), r->colptr, (size_t)(r->neq + 1) * sizeof *r->colptr);
    memcpy(SUNSparseMatrix_IndexValues(J), r->rowval, (size_t)r->nnz * sizeof *r->rowval);
    double *Jx = SUNSparseMatrix_Data(J);
    memset(Jx, 0, (size_t)r->nnz * sizeof *Jx);

    double m = y[n], q = m / RHO, rq = reg(q), drq = dreg(q) / RHO; /* d reg / dm */
    int fwd = m >= 0;
    for (long i = 0; i < n; i++)
        Jx[r->s[i][1]] += cj * r->C;
    for (long j = 0; j < n; j++) {
        long a = j, b = next(r, j), up = fwd ? a : b;
        double dH_dm = CP * y[up] + pres(r, up, q) / RHO + m * dpres(r, up, q) / RHO;
        double dH_dT = m * CP;
        /* row a: +H; T_up is T_a (slot 1) or T_b = T_{a+1} (slot 2) */
        Jx[r->s[a][3]] += dH_dm;
        Jx[r->s[a][fwd ? 1 : 2]] += dH_dT;
        /* row b: -H; T_up is T_a = T_{b-1} (slot 0) or T_b (slot 1) */
        Jx[r->s[b][3]] -= dH_dm;
        Jx[r->s[b][fwd ? 0 : 1]] -= dH_dT;
    }
    double dP_dm = (double)(n - 1) * r->c2 * (drq * q + rq / RHO) / PUMP_EFF;
    Jx[r->s[fwd ? 0 : n - 1][3]] -= dP_dm;
    Jx[r->s[r->i_rad][1]] += G_RAD;
    Jx[r->s_mm] = (double)(n - 1) * r->c2 * drq + PUMP_R3 * drq - 2.0 * PUMP_R2 * PUMP_W / RHO;
    return 0;
}

/* [0] radiator heat out [W], [1] pump power [W] */
static int quad_rhs(realtype t, N_Vector yy, N_Vector yp, N_Vector qdot, void *data)
{
    const ring1 *r = data;
    const double *y = N_VGetArrayPointer(yy);
    double *qd = N_VGetArrayPointer(qdot);
    double q = y[r->n] / RHO;
    qd[0] = G_RAD * (y[r->i_rad] - T_AMB);
    qd[1] = (double)(r->n - 1) * r->c2 * reg(q) * q / PUMP_EFF;
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2 || argc > 3 || atol(argv[1]) < 4) {
        fprintf(stderr, "usage: floor_ring1 N [TRACES.csv]   (number of volumes, N >= 4)\n");
        return 2;
    }
#if defined(__SSE2__)
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    if ((_mm_getcsr() & 0x8040) != 0x8040)
        fprintf(stderr, "floor_ring1: warning: FTZ/DAZ not in effect (MXCSR %#x)\n", _mm_getcsr());
#endif
    double t_wall0 = now();

    ring1 r = {0};
    r.n = atol(argv[1]);
    r.C = RHO * (V_TOTAL / r.n) * CP;
    r.c2 = C2_TOTAL / (r.n - 1);
    r.i_heat = r.n / 4;
    r.i_rad = r.n / 2;
    build_pattern(&r);
    long nrows = (long)(T_STOP / T_OUT + 0.5) + 1;
    double (*trace)[5] = xmalloc((size_t)nrows * sizeof *trace);

    SUNContext ctx = NULL;
    CHECK(SUNContext_Create(NULL, &ctx));
    N_Vector yy = N_VNew_Serial(r.neq, ctx), yp = N_VNew_Serial(r.neq, ctx);
    N_Vector id = N_VNew_Serial(r.neq, ctx), yq = N_VNew_Serial(2, ctx);
    if (!yy || !yp || !id || !yq) die("N_VNew_Serial", 0);
    double *y = N_VGetArrayPointer(yy), *idv = N_VGetArrayPointer(id);
    double q0 = sqrt(PUMP_R1 * PUMP_W * PUMP_W / (PUMP_R3 + C2_TOTAL));
    for (long i = 0; i < r.n; i++) {
        y[i] = T_START;
        idv[i] = 1.0;
    }
    y[r.n] = RHO * q0;
    idv[r.n] = 0.0;
    N_VConst(0.0, yp);
    N_VConst(0.0, yq);

    void *ida = IDACreate(ctx);
    if (!ida) die("IDACreate", 0);
    CHECK(IDAInit(ida, residual, 0.0, yy, yp));
    CHECK(IDASStolerances(ida, RTOL, ATOL));
    CHECK(IDASetUserData(ida, &r));
    CHECK(IDASetId(ida, id));
    CHECK(IDASetStopTime(ida, T_STOP));
    CHECK(IDASetMaxNumSteps(ida, 100000));
    CHECK(IDAQuadInit(ida, quad_rhs, yq));
    CHECK(IDASetQuadErrCon(ida, SUNFALSE));
    SUNMatrix J = SUNSparseMatrix(r.neq, r.neq, r.nnz, CSC_MAT, ctx);
    if (!J) die("SUNSparseMatrix", 0);
    SUNLinearSolver LS = SUNLinSol_KLU(yy, J, ctx);
    if (!LS) die("SUNLinSol_KLU", 0);
    CHECK(IDASetLinearSolver(ida, LS, J));
    CHECK(IDASetJacFn(ida, jacobian));
    CHECK(IDACalcIC(ida, IDA_YA_YDP_INIT, T_OUT));
    CHECK(IDAGetConsistentIC(ida, yy, yp));

    double t = 0.0;
    long row = 0;
    for (int k = 0;; k++) {
        double tout = k * T_OUT;
        if (tout > T_STOP + 1e-9)
            break;
        if (k > 0)
            CHECK(IDASolve(ida, tout, &t, yy, yp, IDA_NORMAL));
        double q = y[r.n] / RHO;
        trace[row][0] = tout;
        trace[row][1] = y[r.i_rad] - 273.15;
        trace[row][2] = y[r.n];
        trace[row][3] = (double)(r.n - 1) * r.c2 * reg(q) * q / PUMP_EFF;
        trace[row][4] = G_RAD * (y[r.i_rad] - T_AMB);
        row++;
    }
    double t_wall = now() - t_wall0;

    long nsteps = 0, njac = 0, nres = 0, netf = 0;
    CHECK(IDAGetNumSteps(ida, &nsteps));
    CHECK(IDAGetNumJacEvals(ida, &njac));
    CHECK(IDAGetNumResEvals(ida, &nres));
    CHECK(IDAGetNumErrTestFails(ida, &netf));
    double tq;
    CHECK(IDAGetQuad(ida, &tq, yq));
    const double *Q = N_VGetArrayPointer(yq);
    double heat_in = Q_HEAT * t, heat_out = Q[0], work_in = Q[1], stored = 0.0;
    for (long i = 0; i < r.n; i++)
        stored += r.C * (y[i] - T_START);
    double resid = heat_in + work_in - heat_out - stored;
    double big = fmax(fmax(fabs(heat_in), fabs(heat_out)), fmax(fabs(work_in), fabs(stored)));
    fprintf(stderr, "floor_ring1: %g s simulated in %.4g s (%.0fx real time), %ld steps, "
            "%ld Jacobians, %ld residuals, %ld error-test failures, energy residual %.2g J of "
            "%.2g J\n", t, t_wall, t / t_wall, nsteps, njac, nres, netf, resid, big);
    double P_pump = trace[row - 1][3];
    double T_want = T_AMB + (Q_HEAT + P_pump) / G_RAD;
    printf("N=%ld neq=%ld nnz=%ld: m=%.6g kg/s, pump %.6g W, T(v%ld)=%.4f degC, "
           "steady state 25 + (40e3 + P)/2000 = %.4f degC\n",
           r.n, (long)r.neq, (long)r.nnz, y[r.n], P_pump, r.i_rad, y[r.i_rad] - 273.15,
           T_want - 273.15);
    if (argc == 3) {
        FILE *f = fopen(argv[2], "w");
        if (!f) die(argv[2], 0);
        fprintf(f, "time [s],v%ld.T [degC],pump.m_flow [kg/s],pump.power [W],radiator.Q [W]\n",
                r.i_rad);
        for (long k = 0; k < row; k++)
            fprintf(f, "%.10g,%.10g,%.10g,%.10g,%.10g\n", trace[k][0], trace[k][1], trace[k][2],
                    trace[k][3], trace[k][4]);
        if (fclose(f) != 0) die("fclose", 0);
    }

    IDAFree(&ida);
    CHECK(SUNLinSolFree(LS));
    SUNMatDestroy(J);
    N_VDestroy(yy); N_VDestroy(yp); N_VDestroy(id); N_VDestroy(yq);
    CHECK(SUNContext_Free(&ctx));
    free(r.colptr); free(r.rowval); free(r.s); free(trace);
    return 0;
}
