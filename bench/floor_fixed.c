/*
 * floor_fixed.c -- the fixed-step benchmark floor: the coolant ring of bench/floor_ring.c
 * (the same 3N equations, residual and analytic Jacobian copied from there) stepped by a
 * hand-written implicit Euler loop at 1 kHz with KLU called directly, the numeric factors
 * frozen: the policy of libvtm's fixed-step solver (libvtm/src/fixed.c) written out with
 * no model layer:
 *   y'_k = (y_k - y_{k-1})/h, predictor 2 y_{k-1} - y_{k-2}, up to 3 Newton iterations
 *   with the frozen factors, converged at wrms(update) <= 0.1 (weights 1/(rtol|y| + atol),
 *   rtol = atol = 1e-6); if not, one klu_l_refactor at the iterate and up to 3 more.
 * Energy accounts by the same formula (q_k = q_{k-1} + h r_k).
 *
 * usage: floor_fixed N [STEPS]     (N >= 4 volumes: 3N unknowns; STEPS of 1 ms, default 60000)
 *
 * Output on stderr, in the form of `vtm run --timing`'s mean line:
 *   floor_fixed: 60 s in 60000 fixed steps of 0.001 s, mean 1.1 us, worst 30 us, 60010 Newton
 *   iterations, 2 refactorizations, energy residual 1e-06 J of 2.4e+06 J
 * Each step is timed with CLOCK_MONOTONIC as fixed.c times its steps.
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

#include <klu.h>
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
    fprintf(stderr, "floor_fixed: %s failed (%ld)\n", what, code);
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

/* The Newton matrix at (t, y, yp) into KLU: the first time klu_l_factor, then
 * klu_l_refactor (the pivot order kept, no allocation). */
static void refactor(ring *r, double t, double cj, N_Vector yy, N_Vector yp, N_Vector rr,
                     SUNMatrix J, SuiteSparse_long *Ap, SuiteSparse_long *Ai,
                     klu_l_symbolic *sym, klu_l_numeric **num, klu_l_common *common)
{
    jacobian(t, cj, yy, yp, rr, J, r, NULL, NULL, NULL);
    double *Jx = SUNSparseMatrix_Data(J);
    if (!*num)
        *num = klu_l_factor(Ap, Ai, Jx, sym, common);
    else if (!klu_l_refactor(Ap, Ai, Jx, sym, *num, common))
        die("klu_l_refactor", common->status);
    CHECK_PTR(*num, "klu_l_factor");
}

/* Up to 3 Newton iterations on F(t, y, cj y + c) = 0; 1 when converged. */
static int newton3(long n, double cj, double t, ring *r, N_Vector yy, N_Vector yp, N_Vector rr,
                   const double *c, const double *w, klu_l_symbolic *sym, klu_l_numeric *num,
                   klu_l_common *common, long *iters)
{
    double *y = N_VGetArrayPointer(yy), *dy = N_VGetArrayPointer(yp), *F = N_VGetArrayPointer(rr);
    for (int it = 0; it < 3; it++) {
        residual(t, yy, yp, rr, r);
        if (!klu_l_solve(sym, num, n, 1, F, common))
            die("klu_l_solve", common->status);
        double nrm = 0;
        for (long i = 0; i < n; i++) {
            y[i] -= F[i];
            dy[i] = cj * y[i] + c[i];
            double e = F[i] * w[i];
            nrm += e * e;
        }
        (*iters)++;
        if (sqrt(nrm / n) <= 0.1)
            return 1;
    }
    return 0;
}

/* ---- Main ---------------------------------------------------------------------------- */

int main(int argc, char **argv)
{
    if (argc < 2 || atol(argv[1]) < 4) {
        fprintf(stderr, "usage: floor_fixed N [STEPS]   (number of volumes, N >= 4)\n");
        return 2;
    }
    long nsteps = argc > 2 ? atol(argv[2]) : 60000;
#if defined(__SSE2__)
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#endif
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
    long n = (long)r.neq;

    SUNContext ctx = NULL;
    CHECK(SUNContext_Create(NULL, &ctx));
    N_Vector yy = N_VNew_Serial(r.neq, ctx), yp = N_VNew_Serial(r.neq, ctx);
    N_Vector rr = N_VNew_Serial(r.neq, ctx), qd = N_VNew_Serial(2, ctx);
    SUNMatrix J = SUNSparseMatrix(r.neq, r.neq, r.nnz, CSC_MAT, ctx);
    CHECK_PTR(yy, "N_VNew_Serial"); CHECK_PTR(yp, "N_VNew_Serial");
    CHECK_PTR(rr, "N_VNew_Serial"); CHECK_PTR(qd, "N_VNew_Serial"); CHECK_PTR(J, "SUNSparseMatrix");
    double *y = N_VGetArrayPointer(yy), *dy = N_VGetArrayPointer(yp);
    double *y1 = xmalloc((size_t)n * sizeof *y1), *y2 = xmalloc((size_t)n * sizeof *y2);
    double *c = xmalloc((size_t)n * sizeof *c), *w = xmalloc((size_t)n * sizeof *w);

    /* consistent start: uniform T, the closed-form steady flow and its pressures */
    double q0 = sqrt(PUMP_R1 * PUMP_W * PUMP_W / (PUMP_R3 + C2_TOTAL)), p = P_REF;
    for (long i = 0; i < r.n; i++) {
        y[IT(i)] = T_START;
        y[IP(i)] = p;
        y[IM(i)] = RHO * q0;
        p -= r.c2 * q0 * q0;
    }
    N_VConst(0.0, yp);

    klu_l_common common;
    klu_l_defaults(&common);
    SuiteSparse_long *Ap = (SuiteSparse_long *)r.colptr, *Ai = (SuiteSparse_long *)r.rowval;
    if (sizeof(sunindextype) != sizeof(SuiteSparse_long)) die("index size", 0);
    klu_l_symbolic *sym = klu_l_analyze(n, Ap, Ai, &common);
    CHECK_PTR(sym, "klu_l_analyze");
    klu_l_numeric *num = NULL;

    const double h = 1e-3, cj = 1.0 / h;
    double heat_out = 0, work_in = 0, sum = 0, worst = 0;
    long iters = 0, refactors = 0, unconverged = 0;
    int history = 0, need = 1;
    double t = 0;
    for (long k = 1; k <= nsteps; k++) {
        double t0 = now();
        t = k * h;
        if (history)
            memcpy(y2, y1, (size_t)n * sizeof *y);
        memcpy(y1, y, (size_t)n * sizeof *y);
        for (long i = 0; i < n; i++) {
            c[i] = -y1[i] / h;
            w[i] = 1.0 / (RTOL * fabs(y1[i]) + ATOL);
            if (history)
                y[i] = 2.0 * y1[i] - y2[i];
            dy[i] = cj * y[i] + c[i];
        }
        int fresh = 0, conv = 0;
        if (need) {
            refactor(&r, t, cj, yy, yp, rr, J, Ap, Ai, sym, &num, &common);
            refactors++;
            need = 0;
            fresh = 1;
        }
        conv = newton3(n, cj, t, &r, yy, yp, rr, c, w, sym, num, &common, &iters);
        if (!conv && !fresh) {
            refactor(&r, t, cj, yy, yp, rr, J, Ap, Ai, sym, &num, &common);
            refactors++;
            conv = newton3(n, cj, t, &r, yy, yp, rr, c, w, sym, num, &common, &iters);
        }
        unconverged += !conv;
        quad_rhs(t, yy, yp, qd, &r);
        heat_out += h * N_VGetArrayPointer(qd)[0];
        work_in += h * N_VGetArrayPointer(qd)[1];
        history = 1;
        double dt = now() - t0;
        sum += dt;
        if (dt > worst)
            worst = dt;
    }
    double heat_in = Q_HEAT * t, stored = 0.0;
    for (long i = 0; i < r.n; i++)
        stored += r.C * (y[IT(i)] - T_START);
    double resid = heat_in + work_in - heat_out - stored;
    double big = fmax(fmax(fabs(heat_in), fabs(heat_out)), fmax(fabs(work_in), fabs(stored)));
    fprintf(stderr, "floor_fixed: %g s in %ld fixed steps of %g s (%ld unknowns), mean %.3f us, "
            "worst %.3f us, %ld Newton iterations, %ld refactorizations, %ld not converged, "
            "energy residual %.2g J of %.2g J\n", t, nsteps, h, n, 1e6 * sum / nsteps,
            1e6 * worst, iters, refactors, unconverged, resid, big);
    printf("N=%ld: T(v%ld) = %.6f degC, m = %.9g kg/s at t = %g s\n", r.n, r.i_rad,
           y[IT(r.i_rad)] - 273.15, y[IM(0)], t);
    klu_l_free_numeric(&num, &common);
    klu_l_free_symbolic(&sym, &common);
    SUNMatDestroy(J);
    N_VDestroy(yy); N_VDestroy(yp); N_VDestroy(rr); N_VDestroy(qd);
    CHECK(SUNContext_Free(&ctx));
    free(y1); free(y2); free(c); free(w);
    free(r.colptr); free(r.rowval); free(r.es); free(r.s_dT);
    return 0;
}
