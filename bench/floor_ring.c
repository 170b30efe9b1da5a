/*
 * floor_ring.c -- the benchmark "floor": the coolant ring of bench/ring_model.py solved by
 * hand with SUNDIALS IDAS + SUNLinSol_KLU on a sparse CSC matrix, with no model layer in
 * between. libvtm solving the same model file cannot be faster than this by much; the
 * ratio vtm/floor in bench/run is the overhead of the general machinery.
 *
 * usage: floor_ring N        (N >= 4 volumes)
 *
 * ---- The ring --------------------------------------------------------------------------
 * N volumes v0 .. v{N-1} of coolant (rho = 1040 kg/m^3, cp = 3600 J/(kg K)), each
 * V = 10 L / N, T(0) = 25 degC. Element e_j joins v_j to v_{j+1 mod N}:
 *   e_j, j < N-1:  resistance r_j,  p_a - p_b = c2 reg(q),  c2 = 8e9/(N-1) [Pa s^2/m^6]
 *   e_{N-1}:       pump v{N-1} -> v0, p_b - p_a = R1 |w| w + 2 R2 w q - R3 reg(q),
 *                  w = 300 rad/s, R1 = 2.0, R2 = 0, R3 = 2.0e9, efficiency 1
 * with q = m/rho [m^3/s] from the mass flow m [kg/s] and reg(q) = q sqrt(q^2 + d^2),
 * d = 1e-5 m^3/s, as libvtm (a smooth |q| q). v0 is the reference node, p0 = 1.5 bar.
 * Heat: +40 kW into v{N/4}; a conductor G = 2000 W/K from v{N/2} to ambient at 25 degC.
 *
 * Unknowns (3N): per volume T_i [K] (differential) and p_i [Pa] (algebraic); per element
 * its mass flow m_j [kg/s] (algebraic). Stored interleaved, y = [T_0 p_0 m_0 T_1 p_1 m_1 ..],
 * so that the matrix is nearly banded, and equation k "belongs" to unknown k:
 *   row 3i   energy of v_i:    rho V cp dT_i/dt - (H_in - H_out) - Q_i = 0
 *   row 3i+1 mass of v_i:      m_{i-1} - m_i = 0          (v0: p_0 - 1.5e5 = 0)
 *   row 3i+2 momentum of e_i:  the resistance or pump law above
 * An element a->b with mass flow m carries H = m h(up), up = a if m >= 0 else b,
 * h = cp T + p/rho [J/kg]; a loses H, b gains H. The pump also adds its shaft power
 * P = dp q / eff (dp = p_b - p_a) to its downstream node (b if m >= 0 else a).
 * Q_i is +40 kW in v{N/4} and -G (T - T_amb) in v{N/2}.
 *
 * Energy bookkeeping: the H terms cancel over the ring, so the stored energy
 * sum rho V cp (T_i - T0) must equal heat in + pump work - radiator heat. The last two are
 * integrated as IDAS quadratures (outside error control, so they do not change the steps).
 *
 * ---- Solver ----------------------------------------------------------------------------
 * Analytic Jacobian dF/dy + cj dF/dy'. Its CSC pattern is built once, from one function
 * that describes every stamp (run twice: once to collect (row, col) pairs, once to look up
 * each stamp's slot in the finished pattern). IDA clears the whole sparse matrix,
 * pattern included, before every Jacobian call (SUNMatZero_Sparse zeroes the column
 * pointers and row indices too), so the callback copies the saved pattern back and then
 * adds values into the slots. The pattern never changes, so SUNLinSol_KLU keeps its
 * symbolic analysis (klu_l_analyze) from the first factorisation and only calls
 * klu_l_refactor afterwards (it redoes the analysis only after IDAReInit /
 * SUNLinSolInitialize or SUNLinSol_KLUReInit, which we never call).
 * Both upwind branches are reserved, so a reversing flow needs no new pattern.
 *
 * rtol = atol = 1e-6, t = 0 .. 3600 s, output every 10 s with IDA_NORMAL and
 * tstop = 3600 s (IDAS interpolates to the output times, no forced steps).
 * Flush-to-zero/denormals-are-zero are set first: ahead of the heat front the temperature
 * perturbations decay into denormal range, and arithmetic on denormals is slow (without
 * FTZ/DAZ N = 10000 took 1.4x as long on the 2-core CI machine; 2-3x reported elsewhere).
 *
 * Output: on stderr one summary line in the same form as `vtm run`:
 *   floor_ring: 3600 s simulated in 0.071 s (50704x real time), 812 steps, 95 Jacobians,
 *   1402 residuals, energy residual 1.2e-06 J of 1.4e+08 J
 * and on stdout a physics check of the radiator node against the steady state.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#if defined(__SSE2__)
#include <pmmintrin.h> /* _MM_SET_DENORMALS_ZERO_MODE */
#include <xmmintrin.h> /* _mm_getcsr, _mm_setcsr */
#endif

#include <idas/idas.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

/* ---- Physical constants of the ring -------------------------------------------------- */
#define RHO      1040.0    /* coolant density [kg/m^3] */
#define CP       3600.0    /* coolant specific heat [J/(kg K)] */
#define V_TOTAL  10e-3     /* total coolant volume [m^3] */
#define T_START  298.15    /* initial temperature of every volume [K] */
#define P_REF    1.5e5     /* pressure of the reference node v0 [Pa] */
#define C2_TOTAL 8.0e9     /* sum of the resistance coefficients [Pa s^2/m^6] */
#define PUMP_W   300.0     /* pump speed [rad/s] */
#define PUMP_R1  2.0       /* [Pa s^2/rad^2] */
#define PUMP_R2  0.0       /* [Pa s^2/(rad m^3)] */
#define PUMP_R3  2.0e9     /* [Pa s^2/m^6] */
#define PUMP_EFF 1.0       /* shaft power = dp q / eff */
#define Q_HEAT   40e3      /* heat input into v{N/4} [W] */
#define G_RAD    2000.0    /* radiator conductance v{N/2} -> ambient [W/K] */
#define T_AMB    298.15    /* ambient temperature [K] */
#define Q_REG    1e-5      /* regularisation flow (VTM_Q_SMALL) of |q| q [m^3/s] */

#define T_STOP   3600.0    /* [s] */
#define T_OUT    10.0      /* output interval [s] */
#define RTOL     1e-6
#define ATOL     1e-6

/* Unknown / equation indices (interleaved, see the top of the file). */
#define IT(i) (3 * (sunindextype)(i))     /* T_i, energy of v_i */
#define IP(i) (3 * (sunindextype)(i) + 1) /* p_i, mass of v_i */
#define IM(j) (3 * (sunindextype)(j) + 2) /* m_j, momentum of e_j */

/* Slots (positions in the CSC value array) of one element's stamps; -1 = not stamped. */
typedef struct {
    sunindextype mom[3];  /* momentum row of e_j: cols p_a, p_b, m_j */
    sunindextype mass_a;  /* mass row of v_a, col m_j (-1 if a is the reference) */
    sunindextype mass_b;  /* mass row of v_b, col m_j (-1 if b is the reference) */
    sunindextype ea[5];   /* energy row of v_a: cols m_j, T_a, p_a, T_b, p_b */
    sunindextype eb[5];   /* energy row of v_b: same cols */
} elem_slots;

typedef struct {
    long n;                /* number of volumes (= number of elements) */
    double V;              /* volume of one node [m^3] */
    double C;              /* heat capacity of one node, rho V cp [J/K] */
    double c2;             /* coefficient of one resistance [Pa s^2/m^6] */
    long i_heat, i_rad;    /* node with the heat source, node with the radiator */

    sunindextype neq, nnz;
    sunindextype *colptr;  /* [neq+1] saved CSC pattern */
    sunindextype *rowval;  /* [nnz] */
    elem_slots *es;        /* [n] */
    sunindextype *s_dT;    /* [n] slot of (energy row v_i, col T_i) */
    sunindextype s_p0;     /* slot of (mass row v0, col p_0) */

    /* Used only while building the pattern. */
    int collecting;
    sunindextype npairs, cap;
    sunindextype (*pairs)[2];  /* (col, row) */
} ring;

/* ---- Small helpers ------------------------------------------------------------------- */

static void die(const char *what, long code)
{
    fprintf(stderr, "floor_ring: %s failed (%ld)\n", what, code);
    exit(1);
}

/* Every SUNDIALS call returning a flag goes through this: negative means failure. */
#define CHECK(call)                                \
    do {                                           \
        int flag_ = (call);                        \
        if (flag_ < 0) die(#call, flag_);          \
    } while (0)
#define CHECK_PTR(p, what)                         \
    do {                                           \
        if ((p) == NULL) die(what, 0);             \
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

/* Smooth q|q| and its derivative [m^6/s^2], [m^3/s]. */
static double reg(double q) { return q * sqrt(q * q + Q_REG * Q_REG); }
static double dreg(double q)
{
    double s = sqrt(q * q + Q_REG * Q_REG);
    return (2.0 * q * q + Q_REG * Q_REG) / s;
}

/* ---- Pattern ------------------------------------------------------------------------- */

/* While collecting, remember (row, col) and return -1; afterwards return its slot. */
static sunindextype touch(ring *r, sunindextype row, sunindextype col)
{
    if (r->collecting) {
        if (r->npairs == r->cap) {
            r->cap = r->cap ? 2 * r->cap : 1024;
            r->pairs = realloc(r->pairs, (size_t)r->cap * sizeof *r->pairs);
            if (!r->pairs) die("realloc", (long)r->cap);
        }
        r->pairs[r->npairs][0] = col;
        r->pairs[r->npairs][1] = row;
        r->npairs++;
        return -1;
    }
    /* binary search of row in column col */
    sunindextype lo = r->colptr[col], hi = r->colptr[col + 1] - 1;
    while (lo <= hi) {
        sunindextype mid = lo + (hi - lo) / 2;
        if (r->rowval[mid] == row) return mid;
        if (r->rowval[mid] < row) lo = mid + 1; else hi = mid - 1;
    }
    die("touch: entry not in pattern", (long)row);
    return -1;
}

/* Every Jacobian entry the model will ever write, in one place. */
static void stamp_pattern(ring *r)
{
    long n = r->n;
    for (long i = 0; i < n; i++)
        r->s_dT[i] = touch(r, IT(i), IT(i));
    r->s_p0 = touch(r, IP(0), IP(0));
    for (long j = 0; j < n; j++) {
        long a = j, b = (j + 1) % n;
        elem_slots *e = &r->es[j];
        e->mom[0] = touch(r, IM(j), IP(a));
        e->mom[1] = touch(r, IM(j), IP(b));
        e->mom[2] = touch(r, IM(j), IM(j));
        e->mass_a = a != 0 ? touch(r, IP(a), IM(j)) : -1;
        e->mass_b = b != 0 ? touch(r, IP(b), IM(j)) : -1;
        sunindextype cols[5] = {IM(j), IT(a), IP(a), IT(b), IP(b)};
        for (int k = 0; k < 5; k++) {
            e->ea[k] = touch(r, IT(a), cols[k]);
            e->eb[k] = touch(r, IT(b), cols[k]);
        }
    }
}

static int cmp_pair(const void *x, const void *y)
{
    const sunindextype *p = x, *q = y;
    if (p[0] != q[0]) return p[0] < q[0] ? -1 : 1;
    if (p[1] != q[1]) return p[1] < q[1] ? -1 : 1;
    return 0;
}

/* Collect the stamps, sort by (col, row), drop duplicates, then resolve the slots. */
static void build_pattern(ring *r)
{
    r->collecting = 1;
    stamp_pattern(r);
    qsort(r->pairs, (size_t)r->npairs, sizeof *r->pairs, cmp_pair);

    r->colptr = xmalloc((size_t)(r->neq + 1) * sizeof *r->colptr);
    r->rowval = xmalloc((size_t)r->npairs * sizeof *r->rowval);
    sunindextype nnz = 0, col = 0;
    r->colptr[0] = 0;
    for (sunindextype k = 0; k < r->npairs; k++) {
        if (k > 0 && cmp_pair(r->pairs[k], r->pairs[k - 1]) == 0) continue;
        while (col < r->pairs[k][0]) r->colptr[++col] = nnz;
        r->rowval[nnz++] = r->pairs[k][1];
    }
    while (col < r->neq) r->colptr[++col] = nnz;
    r->nnz = nnz;
    free(r->pairs);
    r->pairs = NULL;

    r->collecting = 0;
    stamp_pattern(r);
}

/* ---- DAE callbacks ------------------------------------------------------------------- */

static int residual(realtype t, N_Vector yy, N_Vector yp, N_Vector rr, void *data)
{
    const ring *r = data;
    const double *y = N_VGetArrayPointer(yy), *dy = N_VGetArrayPointer(yp);
    double *F = N_VGetArrayPointer(rr);
    long n = r->n;

    for (long i = 0; i < n; i++) {
        F[IT(i)] = r->C * dy[IT(i)];
        F[IP(i)] = 0.0;
    }
    F[IP(0)] = y[IP(0)] - P_REF;

    for (long j = 0; j < n; j++) {
        long a = j, b = (j + 1) % n;
        double m = y[IM(j)], q = m / RHO;
        double pa = y[IP(a)], pb = y[IP(b)];

        if (j < n - 1)
            F[IM(j)] = pa - pb - r->c2 * reg(q);
        else
            F[IM(j)] = pb - pa - (PUMP_R1 * fabs(PUMP_W) * PUMP_W + 2.0 * PUMP_R2 * PUMP_W * q
                                  - PUMP_R3 * reg(q));

        if (a != 0) F[IP(a)] -= m;
        if (b != 0) F[IP(b)] += m;

        long up = m >= 0 ? a : b;
        double H = m * (CP * y[IT(up)] + y[IP(up)] / RHO);  /* [W] */
        F[IT(a)] += H;   /* residual = C dT/dt - (H_in - H_out) - Q */
        F[IT(b)] -= H;

        if (j == n - 1) {
            double P = (pb - pa) * q / PUMP_EFF;             /* shaft power [W] */
            F[IT(m >= 0 ? b : a)] -= P;
        }
    }
    F[IT(r->i_heat)] -= Q_HEAT;
    F[IT(r->i_rad)] += G_RAD * (y[IT(r->i_rad)] - T_AMB);
    return 0;
}

static int jacobian(realtype t, realtype cj, N_Vector yy, N_Vector yp, N_Vector rr,
                    SUNMatrix J, void *data, N_Vector t1, N_Vector t2, N_Vector t3)
{
    const ring *r = data;
    const double *y = N_VGetArrayPointer(yy);
    long n = r->n;

    /* IDA zeroed J including its pattern: put the pattern back, clear the values. */
    if (SUNSparseMatrix_NNZ(J) < r->nnz) return -1;
    memcpy(SUNSparseMatrix_IndexPointers(J), r->colptr, (size_t)(r->neq + 1) * sizeof *r->colptr);
    memcpy(SUNSparseMatrix_IndexValues(J), r->rowval, (size_t)r->nnz * sizeof *r->rowval);
    double *Jx = SUNSparseMatrix_Data(J);
    memset(Jx, 0, (size_t)r->nnz * sizeof *Jx);

    for (long i = 0; i < n; i++)
        Jx[r->s_dT[i]] += cj * r->C;
    Jx[r->s_p0] += 1.0;

    for (long j = 0; j < n; j++) {
        const elem_slots *e = &r->es[j];
        long a = j, b = (j + 1) % n;
        double m = y[IM(j)], q = m / RHO;
        double pa = y[IP(a)], pb = y[IP(b)];

        /* momentum */
        if (j < n - 1) {
            Jx[e->mom[0]] += 1.0;
            Jx[e->mom[1]] -= 1.0;
            Jx[e->mom[2]] -= r->c2 * dreg(q) / RHO;
        } else {
            Jx[e->mom[0]] -= 1.0;
            Jx[e->mom[1]] += 1.0;
            Jx[e->mom[2]] += (PUMP_R3 * dreg(q) - 2.0 * PUMP_R2 * PUMP_W) / RHO;
        }

        /* mass */
        if (e->mass_a >= 0) Jx[e->mass_a] -= 1.0;
        if (e->mass_b >= 0) Jx[e->mass_b] += 1.0;

        /* enthalpy flow H = m h(up): +H in row a, -H in row b.
           slot order: 0 m_j, 1 T_a, 2 p_a, 3 T_b, 4 p_b */
        int upa = m >= 0;
        long up = upa ? a : b;
        double dH_dm = CP * y[IT(up)] + y[IP(up)] / RHO;
        double dH_dT = m * CP, dH_dp = m / RHO;
        int kT = upa ? 1 : 3, kp = upa ? 2 : 4;
        Jx[e->ea[0]] += dH_dm;  Jx[e->eb[0]] -= dH_dm;
        Jx[e->ea[kT]] += dH_dT; Jx[e->eb[kT]] -= dH_dT;
        Jx[e->ea[kp]] += dH_dp; Jx[e->eb[kp]] -= dH_dp;

        /* pump power P = (p_b - p_a) q / eff into the downstream node's row */
        if (j == n - 1) {
            const sunindextype *row = upa ? e->eb : e->ea;
            Jx[row[0]] -= (pb - pa) / (RHO * PUMP_EFF);
            Jx[row[2]] += q / PUMP_EFF;
            Jx[row[4]] -= q / PUMP_EFF;
        }
    }
    /* radiator: +G (T - T_amb) */
    Jx[r->s_dT[r->i_rad]] += G_RAD;
    return 0;
}

/* Quadratures for the energy balance: [0] radiator heat out [W], [1] pump power [W]. */
static int quad_rhs(realtype t, N_Vector yy, N_Vector yp, N_Vector qdot, void *data)
{
    const ring *r = data;
    const double *y = N_VGetArrayPointer(yy);
    double *qd = N_VGetArrayPointer(qdot);
    long n = r->n, a = n - 1, b = 0;
    qd[0] = G_RAD * (y[IT(r->i_rad)] - T_AMB);
    qd[1] = (y[IP(b)] - y[IP(a)]) * (y[IM(n - 1)] / RHO) / PUMP_EFF;
    return 0;
}

/* ---- Main ---------------------------------------------------------------------------- */

int main(int argc, char **argv)
{
    if (argc != 2 || atol(argv[1]) < 4) {
        fprintf(stderr, "usage: floor_ring N   (number of volumes, N >= 4)\n");
        return 2;
    }

#if defined(__SSE2__)
    /* FTZ (0x8000) and DAZ (0x0040): treat denormals as zero. */
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    if ((_mm_getcsr() & 0x8040) != 0x8040)   /* e.g. under valgrind, which ignores them */
        fprintf(stderr, "floor_ring: warning: FTZ/DAZ not in effect (MXCSR %#x)\n", _mm_getcsr());
#endif

    double t_wall0 = now();

    ring r = {0};
    r.n = atol(argv[1]);
    r.V = V_TOTAL / r.n;
    r.C = RHO * r.V * CP;
    r.c2 = C2_TOTAL / (r.n - 1);
    r.i_heat = r.n / 4;
    r.i_rad = r.n / 2;
    r.neq = 3 * (sunindextype)r.n;
    r.es = xmalloc((size_t)r.n * sizeof *r.es);
    r.s_dT = xmalloc((size_t)r.n * sizeof *r.s_dT);
    build_pattern(&r);

    SUNContext ctx = NULL;
    CHECK(SUNContext_Create(NULL, &ctx));

    N_Vector yy = N_VNew_Serial(r.neq, ctx), yp = N_VNew_Serial(r.neq, ctx);
    N_Vector id = N_VNew_Serial(r.neq, ctx), yq = N_VNew_Serial(2, ctx);
    CHECK_PTR(yy, "N_VNew_Serial"); CHECK_PTR(yp, "N_VNew_Serial");
    CHECK_PTR(id, "N_VNew_Serial"); CHECK_PTR(yq, "N_VNew_Serial");

    /* Initial guess: T = T_START, the steady flow of the closed form
       q = sqrt(R1 w^2 / (R3 + sum c2)) and the pressures it implies. */
    double *y = N_VGetArrayPointer(yy), *dy = N_VGetArrayPointer(yp), *idv = N_VGetArrayPointer(id);
    double q0 = sqrt(PUMP_R1 * PUMP_W * PUMP_W / (PUMP_R3 + C2_TOTAL));
    double p = P_REF;
    for (long i = 0; i < r.n; i++) {
        y[IT(i)] = T_START;  idv[IT(i)] = 1.0;   /* differential */
        y[IP(i)] = p;        idv[IP(i)] = 0.0;   /* algebraic */
        y[IM(i)] = RHO * q0; idv[IM(i)] = 0.0;
        p -= r.c2 * q0 * q0;
    }
    N_VConst(0.0, yp);
    N_VConst(0.0, yq);
    (void)dy;

    void *ida = IDACreate(ctx);
    CHECK_PTR(ida, "IDACreate");
    CHECK(IDAInit(ida, residual, 0.0, yy, yp));
    CHECK(IDASStolerances(ida, RTOL, ATOL));
    CHECK(IDASetUserData(ida, &r));
    CHECK(IDASetId(ida, id));
    CHECK(IDASetStopTime(ida, T_STOP));
    CHECK(IDASetMaxNumSteps(ida, 100000));
    CHECK(IDAQuadInit(ida, quad_rhs, yq));
    CHECK(IDASetQuadErrCon(ida, SUNFALSE));

    SUNMatrix J = SUNSparseMatrix(r.neq, r.neq, r.nnz, CSC_MAT, ctx);
    CHECK_PTR(J, "SUNSparseMatrix");
    SUNLinearSolver LS = SUNLinSol_KLU(yy, J, ctx);
    CHECK_PTR(LS, "SUNLinSol_KLU");
    CHECK(IDASetLinearSolver(ida, LS, J));
    CHECK(IDASetJacFn(ida, jacobian));

    CHECK(IDACalcIC(ida, IDA_YA_YDP_INIT, T_OUT));
    CHECK(IDAGetConsistentIC(ida, yy, yp));

    double t = 0.0;
    for (int k = 1; k * T_OUT <= T_STOP + 1e-9; k++) {
        double tout = k * T_OUT;
        CHECK(IDASolve(ida, tout, &t, yy, yp, IDA_NORMAL));
    }
    double t_wall = now() - t_wall0;

    long nsteps = 0, njac = 0, nres = 0;
    CHECK(IDAGetNumSteps(ida, &nsteps));
    CHECK(IDAGetNumJacEvals(ida, &njac));
    CHECK(IDAGetNumResEvals(ida, &nres));

    /* Energy balance over the run [J]. */
    double tq;
    CHECK(IDAGetQuad(ida, &tq, yq));
    const double *Q = N_VGetArrayPointer(yq);
    double heat_in = Q_HEAT * t, heat_out = Q[0], work_in = Q[1], stored = 0.0;
    for (long i = 0; i < r.n; i++) stored += r.C * (y[IT(i)] - T_START);
    double resid = heat_in + work_in - heat_out - stored;
    double big = fmax(fmax(fabs(heat_in), fabs(heat_out)), fmax(fabs(work_in), fabs(stored)));

    fprintf(stderr, "floor_ring: %g s simulated in %.4g s (%.0fx real time), %ld steps, "
            "%ld Jacobians, %ld residuals, energy residual %.2g J of %.2g J\n",
            t, t_wall, t / t_wall, nsteps, njac, nres, resid, big);

    /* Physics check: at steady state the radiator rejects the heat plus the pump work. */
    double P_pump = (y[IP(0)] - y[IP(r.n - 1)]) * y[IM(r.n - 1)] / RHO / PUMP_EFF;
    double T_want = T_AMB + (Q_HEAT + P_pump) / G_RAD;
    printf("N=%ld neq=%ld nnz=%ld: m=%.6g kg/s, pump %.6g W, T(v%ld)=%.4f degC, "
           "steady state 25 + (40e3 + P)/2000 = %.4f degC\n",
           r.n, (long)r.neq, (long)r.nnz, y[IM(0)], P_pump, r.i_rad,
           y[IT(r.i_rad)] - 273.15, T_want - 273.15);

    IDAFree(&ida);
    CHECK(SUNLinSolFree(LS));
    SUNMatDestroy(J);
    N_VDestroy(yy); N_VDestroy(yp); N_VDestroy(id); N_VDestroy(yq);
    CHECK(SUNContext_Free(&ctx));
    free(r.colptr); free(r.rowval); free(r.es); free(r.s_dT);
    return 0;
}
