/*
 * reduce.c -- structural reduction at build time: alias elimination of series
 * flows, and pressures computed along chains (torn).
 *
 * A liquid volume's mass equation whose only terms are the mass flows of two
 * branches (api->branch_residual adds s_1 m_1 + s_2 m_2, s = +1 where the
 * volume is the branch's `from`, -1 where it is its `to`) says
 *     m_2 = -s_1 s_2 m_1:
 * +1 when one flows in and the other out, -1 when both enter or both leave.
 * Such equations are found from the pattern (the row holds exactly the two
 * flows, and the node no other branch, is no reference and no boundary), the
 * flows joined into classes by a union-find with a sign, one representative
 * kept per class (its smallest unknown) and the equations that made the
 * aliases dropped: a class of k unknowns drops exactly k - 1 equations (an
 * equation joining two flows already in one class is kept). The integrator
 * then works on the reduced vector; components never see it: before every
 * evaluation the full vector is expanded from it,
 *     y[k] = sign[k] y_r[col[k]],   y'[k] likewise,
 * into storage allocated here once, so api->y() and every index a component
 * holds stay valid. The full residual's dropped rows are identically zero
 * there (m_2 -/+ m_1 with m_2 = +/-m_1 exactly) and are left out; the full
 * Jacobian is folded into the reduced pattern,
 *     J_r[row[i], col[k]] += sign[k] J[i, k]   (dropped rows left out),
 * which is exactly the Jacobian of the reduced residual by the chain rule
 * (dy/dy_r is the 0/+-1 matrix of the map). KLU analyses the reduced pattern.
 *
 * A dropped row must be zero at every state: built-in volumes only add the
 * flows there, but a plugin might res_add a constant into a node's mass
 * equation without reserving a column. The full residual is evaluated once at
 * the reduced initial state and any candidate row that is not exactly zero
 * is taken out of the reduction (and the classes found again).
 *
 * Torn pressures (stage B). On the aliases, a liquid node's pressure that
 * only one equation determines, along a chain from a known pressure, is
 * computed rather than solved for: the reference's p = p0, then an element's
 * momentum equation F_j = p_a - p_b - dp_j(m) = 0 gives p_b once p_a is
 * known. A pair (equation, pressure) is torn when
 *   - the equation is a liquid branch's momentum equation (no shaft: a
 *     machine's power reads both pressures) or holds only its pressure, one
 *     component reserves all of it (s->ewriter), and that component owns no
 *     other pair;
 *   - its columns are its pressure, pressures torn before, flows, and the
 *     temperatures of its two nodes only where the Jacobian is zero at every
 *     probe (a constant-density liquid's rho: a viscosity correction or a
 *     rho(T) table reads them, and the pressure stays an unknown: torn, every
 *     pressure downstream would depend on every temperature upstream);
 *   - dF/dp is the same nonzero number at every probe (affine with a
 *     constant coefficient: one evaluation solves it exactly), no equation
 *     holds a y' of the pressure, and the component's own terms in its other
 *     equations read no pressure that may be torn (chain() evaluates it
 *     before those are known);
 *   - what it depends on (the flows in it and its torn pressures' lists) is
 *     at most TEAR_DEPS reduced unknowns (the fill of the reduced Jacobian);
 *   - a pressure the accounts read (a pump's outlet) only from an equation
 *     without other torn pressures (quad_fn computes those alone).
 * The probes are Jacobians at three states about the initial one (flows
 * +0.1 and -0.1 kg/s with pressures moved, flows of other sizes with
 * temperatures moved). The pairs are chosen fewest dependencies first; the
 * order they are found in is the chain order (each reads only earlier ones).
 * The residual is one pass: the pairs' components first, in chain order, each
 * at the pressures known so far and its own at the last value, its equation
 * solved for its pressure (p = p_trial - F/coef), its branches' energy terms
 * (branch_residual, kept back meanwhile) added at the pressures found; then
 * every other component. The torn equations are zero there and dropped; the
 * Jacobian is the Schur complement J_rr + J_rt S, S = dp_t/dy_r = -J_tt^-1
 * J_tr by forward substitution along the chains (J_tt lower bidiagonal or
 * so, in chain order), each row of S on its few dependencies. A torn
 * pressure's y' is 0 (it is algebraic; IDAS no longer controls its error).
 * The torn equations are checked zero at the reduced initial state after the
 * whole pass (another component's term in one would be lost: that pair is
 * not torn). vtm check -v lists what was torn and the pressures kept.
 *
 * Off: `simulation: {reduce: false}` or VTM_REDUCE=0 in the environment
 * (docs/guide.md). Sensitivities go through it (sens.c) while the map is
 * linear (vtm__reduce_sens_linear).
 */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <btf.h>

#include "internal.h"
#include "components/law.h"

/* find with path compression; *sg: the sign of x relative to its root */
static int uf_find(int *parent, signed char *rel, int x, int *sg)
{
    int s = 1, r = x;
    while (parent[r] != r) {
        s *= rel[r];
        r = parent[r];
    }
    /* compress: every node on the path points at the root with its sign */
    int cs = s;
    while (parent[x] != x) {
        int nx = parent[x], ns = cs * rel[x];
        parent[x] = r;
        rel[x] = (signed char)cs;
        x = nx;
        cs = ns;
    }
    *sg = s;
    return r;
}

static void free_red(vtm__reduce *r);
static int expand_lists(vtm_sim *s, vtm__reduce *r);

void vtm__reduce_free(vtm_sim *s)
{
    if (!s)
        return;
    free_red(s->red);
    s->red = NULL;
}

static void free_red(vtm__reduce *r)
{
    if (!r)
        return;
    free_red(r->alias);
    free(r->col);
    free(r->sign);
    free(r->rep);
    free(r->row);
    free(r->eq);
    free(r->colptr);
    free(r->rowind);
    free(r->pos);
    free(r->y);
    free(r->yp);
    free(r->F);
    free(r->J);
    free(r->yv);
    free(r->ypv);
    free(r->t_eq);
    free(r->t_u);
    free(r->t_coef);
    free(r->t_val);
    free(r->t_of_u);
    free(r->t_comp);
    free(r->t_law);
    free(r->t_cls);
    free(r->t_mass);
    free(r->others);
    free(r->o_leaf);
    free(r->o_heat);
    free(r->o_run);
    free(r->zrange);
    free(r->acc_t);
    free(r->dn);
    free(r->dcol);
    free(r->sv);
    free(r->B_e);
    free(r->B_pos);
    free(r->B_t);
    free(r->C_e);
    free(r->C_k);
    free(r->C_j);
    free(r->C_g);
    free(r->tt_ptr);
    free(r->TT_e);
    free(r->TT_l);
    free(r->TT_map);
    free(r->t_diag);
    free(r->ign_e);
    free(r->key);
    free(r->Fs);
    free(r->xk);
    free(r->xc);
    free(r->xrun);
    free(r->reprun);
    free(r->eqrun);
    free(r->zrow);
    free(r->fl_k);
    free(r->fl_p);
    free(r->fl_zero);
    free(r->fl_g);
    free(r->cl_k);
    free(r->cl_p);
    free(r->cl_zero);
    free(r->cl_g);
    free(r->tl_ptr);
    free(r->tl_dst);
    free(r->tl_e);
    free(r->tl_src);
    free(r->bl_dst);
    free(r->bl_e);
    free(r->bl_src);
    free(r);
}

/* A copy of the alias-level reduction (before tearing), with its own
 * storage: the system sensitivities go through (sens.c needs a linear map).
 * NULL: out of memory. */
static vtm__reduce *alias_copy(vtm_sim *s, const vtm__reduce *r)
{
    vtm__reduce *a = vtm__alloc(sizeof *a);
    if (!a)
        return NULL;
    a->n = r->n, a->neq = r->neq, a->nnz = r->nnz, a->ndropped = r->ndropped;
    a->naliased = r->naliased;
#define DUP(f, cnt)                                                                             \
    ((a->f = vtm__alloc(sizeof *a->f * ((size_t)(cnt) + 1))) != NULL &&                        \
     memcpy(a->f, r->f, sizeof *a->f * (size_t)(cnt)))
#define NEW(f, cnt) ((a->f = vtm__alloc(sizeof *a->f * ((size_t)(cnt) + 1))) != NULL)
    int ok = DUP(col, s->n) && DUP(sign, s->n) && DUP(rep, r->n) && DUP(row, s->neq) &&
             DUP(eq, r->neq) && DUP(colptr, r->n + 1) && DUP(rowind, r->nnz) && DUP(pos, s->nnz) &&
             NEW(y, s->n) && NEW(yp, s->n) && NEW(F, s->neq) && NEW(J, s->nnz) && NEW(yv, s->n) &&
             NEW(ypv, s->n);
#undef DUP
#undef NEW
    if (ok)
        ok = expand_lists(s, a) == 0;
    if (!ok) {
        free_red(a);
        return NULL;
    }
    return a;
}

/* With sensitivities the integrator takes the aliases alone (sens.c
 * integrates them through a linear map; the torn pressures are not one). */
void vtm__reduce_for_sens(vtm_sim *s)
{
    vtm__reduce *r = s ? s->red : NULL;
    if (!r || !r->alias)
        return;
    vtm__reduce *a = r->alias;
    r->alias = NULL;
    a->alias = r; /* freed with it */
    s->red = a;
}

/* The classes, maps and reduced pattern, with the candidate equations whose
 * node is in `skip` left out. 0, -1: out of memory. */
static int classes(vtm_sim *s, vtm__reduce *r, const char *skip)
{
    int n = s->n, neq = s->neq;
    int *parent = vtm__alloc(sizeof(int) * (size_t)(n ? n : 1));
    signed char *rel = vtm__alloc((size_t)(n ? n : 1));
    int *rowcnt = vtm__alloc(sizeof(int) * (size_t)(neq ? neq : 1));
    if (!parent || !rel || !rowcnt)
        goto oom;
    for (int i = 0; i < n; i++) {
        parent[i] = i;
        rel[i] = 1;
    }
    for (long k = 0; k < s->nnz; k++)
        rowcnt[s->rowind[k]]++;
    for (int i = 0; i < neq; i++)
        r->row[i] = 0; /* 0 kept, -1 dropped (numbered below) */
    /* the two branches at each node */
    int *nb = vtm__alloc(sizeof(int) * (size_t)(s->nnodes ? s->nnodes : 1));
    int (*at)[2] = vtm__alloc(sizeof *at * (size_t)(s->nnodes ? s->nnodes : 1));
    signed char (*sa)[2] = vtm__alloc(sizeof *sa * (size_t)(s->nnodes ? s->nnodes : 1));
    if (!nb || !at || !sa) {
        free(nb);
        free(at);
        free(sa);
        goto oom;
    }
    for (int b = 0; b < s->nbranches; b++) {
        const vtm_branch *br = s->branches[b];
        for (int e = 0; e < 2; e++) {
            const vtm_node *nd = e ? br->b : br->a;
            if (nb[nd->index] < 2) {
                at[nd->index][nb[nd->index]] = br->m;
                sa[nd->index][nb[nd->index]] = (signed char)(e ? -1 : 1);
            }
            nb[nd->index]++;
        }
    }
    r->ndropped = 0;
    for (int i = 0; i < s->nnodes; i++) {
        const vtm_node *nd = s->nodes[i];
        if (skip[i] || nd->def.kind != VTM_NODE_FLUID || nd->def.external || nd->def.reference ||
            nd->flow_mass_eq < 0 || !nd->def.medium || nd->def.medium->kind != VTM_LIQUID ||
            nb[i] != 2 || nd->nbranches != 2)
            continue;
        int eq = nd->flow_mass_eq, m1 = at[i][0], m2 = at[i][1];
        if (m1 == m2 || rowcnt[eq] != 2 || s->udiff[m1] || s->udiff[m2])
            continue;
        /* the row holds exactly m1 and m2 */
        int found = 0;
        for (int e = 0; e < 2; e++) {
            int u = e ? m2 : m1;
            for (long k = s->colptr[u]; k < s->colptr[u + 1]; k++)
                found += s->rowind[k] == eq;
        }
        if (found != 2)
            continue;
        int g1, g2, r1 = uf_find(parent, rel, m1, &g1), r2 = uf_find(parent, rel, m2, &g2);
        if (r1 == r2)
            continue; /* already one class: the equation stays */
        /* m2 = w m1 with w = -s1 s2; m1 = g1 R1, m2 = g2 R2 -> R2 = g2 w g1 R1 */
        int w = -sa[i][0] * sa[i][1];
        parent[r2] = r1;
        rel[r2] = (signed char)(g2 * w * g1);
        r->row[eq] = -1;
        r->ndropped++;
    }
    free(nb);
    free(at);
    free(sa);
    /* representatives: the smallest unknown of each class keeps its place;
     * rel[] becomes each unknown's sign relative to its root */
    int *repof = rowcnt; /* reused: root -> representative (n <= neq) */
    for (int i = 0; i < n; i++)
        repof[i] = -1;
    r->n = 0;
    r->naliased = 0;
    for (int i = 0; i < n; i++) {
        int g, root = uf_find(parent, rel, i, &g);
        if (repof[root] < 0) {
            repof[root] = i;
            r->rep[r->n] = i;
            r->col[i] = r->n++;
        } else {
            r->col[i] = r->col[repof[root]];
            r->naliased++;
        }
        r->sign[i] = (signed char)g; /* relative to the root, for now */
    }
    for (int i = n - 1; i >= 0; i--) /* a representative, the smallest, comes last */
        r->sign[i] = (signed char)(r->sign[i] * r->sign[r->rep[r->col[i]]]);
    r->neq = 0;
    for (int i = 0; i < neq; i++)
        if (r->row[i] == 0) {
            r->eq[r->neq] = i;
            r->row[i] = r->neq++;
        }
    free(parent);
    free(rel);
    free(rowcnt);
    /* the reduced pattern */
    vtm__pair *pr = vtm__alloc(sizeof *pr * (size_t)(s->nnz ? s->nnz : 1));
    if (!pr)
        return -1;
    long np = 0;
    for (int u = 0; u < n; u++)
        for (long k = s->colptr[u]; k < s->colptr[u + 1]; k++)
            if (r->row[s->rowind[k]] >= 0) {
                pr[np].col = r->col[u];
                pr[np].row = r->row[s->rowind[k]];
                np++;
            }
    vtm__pairs_sort(pr, np);
    free(r->colptr);
    free(r->rowind);
    r->colptr = vtm__alloc(sizeof(long) * (size_t)(r->n + 1));
    r->rowind = vtm__alloc(sizeof(long) * (size_t)(np ? np : 1));
    if (!r->colptr || !r->rowind) {
        free(pr);
        return -1;
    }
    long nz = 0;
    for (int c = 0; c <= r->n; c++)
        r->colptr[c] = 0;
    for (long k = 0; k < np; k++) {
        if (k && pr[k].col == pr[k - 1].col && pr[k].row == pr[k - 1].row)
            continue;
        r->rowind[nz++] = pr[k].row;
        r->colptr[pr[k].col + 1]++;
    }
    for (int c = 0; c < r->n; c++)
        r->colptr[c + 1] += r->colptr[c];
    r->nnz = nz;
    free(pr);
    /* where each full entry goes */
    for (int u = 0; u < n; u++)
        for (long k = s->colptr[u]; k < s->colptr[u + 1]; k++) {
            int row = r->row[s->rowind[k]], c = r->col[u];
            r->pos[k] = -1;
            if (row < 0)
                continue;
            long lo = r->colptr[c], hi = r->colptr[c + 1];
            while (lo < hi) {
                long mid = (lo + hi) / 2;
                if (r->rowind[mid] < row)
                    lo = mid + 1;
                else
                    hi = mid;
            }
            r->pos[k] = lo;
        }
    return 0;
oom:
    free(parent);
    free(rel);
    free(rowcnt);
    return -1;
}

/* ---- torn pressures (stage B) ---------------------------------------------- */

#define TEAR_DEPS 4 /* a torn pressure depends on at most this many reduced unknowns */

/* (y, y') from the reduced (y_r, y_r'): one pass over the lists for both.
 * torn: the torn pressures' y to 0 and y' to 0 (else the caller's: chain()
 * sets every y, and r->yp's torn entries are 0 for good: expand() is all
 * that writes r->yp, it writes only 0 there, and calloc began it so). */
static void expand_to(const vtm_sim *s, const double *restrict yr, const double *restrict ypr,
                      double *restrict y, double *restrict yp, int torn)
{
    const vtm__reduce *r = s->red;
    if (!r->xk) { /* while the reduction is being found */
        for (int k = 0, n = s->n; k < n; k++) {
            y[k] = r->sign[k] * yr[r->col[k]];
            yp[k] = r->sign[k] * ypr[r->col[k]];
        }
        return;
    }
    /* each reduced unknown at its representative, then the aliases by sign
     * (torn ones are chain()'s); unrolled: the loops are mostly their own
     * bookkeeping (ring N = 1000: 3000 full unknowns each residual) */
    const int *restrict xk = r->xk, *restrict xc = r->xc;
    /* the representatives by runs of one stride (expand_lists: a ring's
     * temperatures are every other unknown), no index per unknown */
    const int *restrict rr = r->reprun;
    for (int q = 0, nq = r->nreprun; q < nq; q++) {
        int i0 = rr[3 * q], cnt = rr[3 * q + 1], st = rr[3 * q + 2];
        double *restrict ty = y + r->rep[i0], *restrict typ = yp + r->rep[i0];
        const double *restrict fy = yr + i0, *restrict fyp = ypr + i0;
#pragma GCC unroll 4
        for (int j = 0; j < cnt; j++) {
            ty[(long)j * st] = fy[j];
            typ[(long)j * st] = fyp[j];
        }
    }
    /* by runs of one column (expand_lists), the value in a register */
    const int *restrict xr = r->xrun;
    for (int q = 0, nq = r->nxrun; q < nq; q++) {
        int j0 = xr[2 * q], e = j0 + xr[2 * q + 1], c = xc[j0];
        double v = yr[c], vp = ypr[c];
        if (j0 >= r->nxpos)
            v = -v, vp = -vp;
#pragma GCC unroll 4
        for (int j = j0; j < e; j++) {
            y[xk[j]] = v;
            yp[xk[j]] = vp;
        }
    }
    if (torn) {
        const int *restrict tu = r->t_u;
#pragma GCC unroll 4
        for (int j = 0, e = r->nt; j < e; j++)
            y[tu[j]] = yp[tu[j]] = 0;
    }
}

static void expand(const vtm_sim *s, const double *yr, const double *ypr, double *y, double *yp)
{
    expand_to(s, yr, ypr, y, yp, 1);
}

/* *runs: [3 *nruns] (first, count, stride) covering idx[0..n) by runs of one
 * positive stride (idx[first + j] = idx[first] + j stride). 0, -1: out of memory. */
static int stride_runs(const int *idx, int n, int **runs, int *nruns)
{
    free(*runs);
    int *ru = *runs = vtm__alloc(sizeof(int) * 3 * ((size_t)n + 1));
    if (!ru)
        return -1;
    int nr = 0;
    for (int i = 0; i < n;) {
        int st = i + 1 < n ? idx[i + 1] - idx[i] : 1, e = i + 1;
        if (st <= 0)
            st = 1;
        while (e < n && idx[e] - idx[e - 1] == st)
            e++;
        if (e - i < 2)
            st = 1;
        ru[3 * nr] = i;
        ru[3 * nr + 1] = e - i;
        ru[3 * nr + 2] = st;
        nr++;
        i = e;
    }
    *nruns = nr;
    return 0;
}

/* The lists expand() runs on, and the rows of F that no reduced equation
 * reads and chain() does not zero (the dropped ones: vtm__reduce_residual
 * zeroes them before each pass, with the kept ones). 0, -1: out of memory. */
static int expand_lists(vtm_sim *s, vtm__reduce *r)
{
    int nx = 0;
    for (int k = 0; k < s->n; k++)
        nx += r->sign[k] != 0 && r->rep[r->col[k]] != k;
    r->xk = vtm__alloc(sizeof(int) * (size_t)(nx + 1));
    r->xc = vtm__alloc(sizeof(int) * (size_t)(nx + 1));
    r->zrow = vtm__alloc(sizeof(int) * (size_t)(s->neq + 1));
    if (!r->xk || !r->xc || !r->zrow)
        return -1;
    r->nx = nx;
    r->nxpos = 0;
    /* the representatives' and the kept rows' runs (first, count, stride)
     * of one stride */
    if (stride_runs(r->rep, r->n, &r->reprun, &r->nreprun) ||
        stride_runs(r->eq, r->neq, &r->eqrun, &r->neqrun))
        return -1;
    /* the positives, then the negatives, each by column (a counting sort):
     * runs of one column, which expand_to writes from one value */
    int *cnt = vtm__alloc(sizeof(int) * ((size_t)r->n + 1));
    if (!cnt)
        return -1;
    int j = 0;
    r->nxrun = 0;
    for (int pass = 0; pass < 2; pass++) {
        signed char sg = pass ? -1 : 1;
        memset(cnt, 0, sizeof(int) * ((size_t)r->n + 1));
        for (int k = 0; k < s->n; k++)
            if (r->sign[k] == sg && r->rep[r->col[k]] != k)
                cnt[r->col[k] + 1]++;
        for (int c = 0; c < r->n; c++)
            cnt[c + 1] += cnt[c];
        int j0 = j;
        for (int k = 0; k < s->n; k++)
            if (r->sign[k] == sg && r->rep[r->col[k]] != k) {
                int at = j0 + cnt[r->col[k]]++;
                r->xk[at] = k;
                r->xc[at] = r->col[k];
                j++;
            }
        if (!pass)
            r->nxpos = j;
    }
    free(cnt);
    for (int a = 0; a < nx; a++) /* runs: (first, count) of one column and sign */
        if (a == 0 || a == r->nxpos || r->xc[a] != r->xc[a - 1])
            r->nxrun++;
    free(r->xrun);
    r->xrun = vtm__alloc(sizeof(int) * 2 * ((size_t)r->nxrun + 1));
    if (!r->xrun)
        return -1;
    r->nxrun = 0;
    for (int a = 0; a < nx; a++) {
        if (a == 0 || a == r->nxpos || r->xc[a] != r->xc[a - 1]) {
            r->xrun[2 * r->nxrun] = a;
            r->xrun[2 * r->nxrun + 1] = 0;
            r->nxrun++;
        }
        r->xrun[2 * r->nxrun - 1]++;
    }
    char *kept = vtm__alloc((size_t)s->neq + 1);
    if (!kept)
        return -1;
    for (int i = 0; i < r->neq; i++)
        kept[r->eq[i]] = 1;
    for (int k = 0; k < r->nt; k++) /* chain() zeroes these itself: 0 before and after */
        kept[r->t_eq[k]] = 1;
    r->nzrow = 0;
    for (int i = 0; i < s->neq; i++)
        if (!kept[i])
            r->zrow[r->nzrow++] = i;
    /* the runs vtm__reduce_residual zeroes F by: every row but the torn ones'
     * longer stretches (a torn row is 0 between passes, so zeroing it as well
     * changes nothing; across fewer than a cache line's 8 the run goes on) */
    memset(kept, 0, (size_t)s->neq + 1);
    for (int k = 0; k < r->nt; k++)
        kept[r->t_eq[k]] = 1; /* here: torn */
    free(r->zrange);
    r->zrange = vtm__alloc(sizeof(int) * 2 * ((size_t)s->neq + 1));
    if (!r->zrange) {
        free(kept);
        return -1;
    }
    r->nzrange = 0;
    for (int i = 0; i < s->neq;) {
        if (kept[i]) {
            i++;
            continue;
        }
        int j = i;
        for (;;) {
            while (j < s->neq && !kept[j])
                j++;
            int g = j;
            while (g < s->neq && kept[g] && g - j < 8)
                g++;
            if (g < s->neq && !kept[g] && g - j < 8)
                j = g; /* a short torn gap: zeroed with the rest */
            else
                break;
        }
        r->zrange[2 * r->nzrange] = i;
        r->zrange[2 * r->nzrange + 1] = j - i;
        r->nzrange++;
        i = j;
    }
    free(kept);
    r->fzero = 0; /* the search above left values in F */
    return 0;
}

void vtm__reduce_compress(const vtm_sim *s, const double *y, double *yr)
{
    const vtm__reduce *r = s->red;
    for (int i = 0; i < r->n; i++)
        yr[i] = y[r->rep[i]];
}

static void restamp(vtm_sim *s, vtm_eval *ev)
{
    ev->stamp = ++s->stamp;
    if (s->stamp == 0)
        ev->stamp = ++s->stamp;
}

/* A torn pair whose component is a law element (vtm__law_element) with the
 * quadratic law in a constant liquid between two internal nodes, its one
 * branch writing the pair's equation: what its residual and
 * branch_law_residual would read, resolved once (tear_laws), in the order
 * law_pair reads it, one record per pair in chain order; the constants
 * (law, medium) in a class that pairs with the same ones share (a chain's
 * resistances mostly do), so that the pass reads 32 bytes per pair and a few
 * classes instead of the component's law and the branch's nodes (and the
 * mass rows, r->t_mass, only in a class that adds to some). */
typedef struct vtm__tlaw {
    int cls;                      /* r->t_cls, or -1: the pair goes through its component */
    int m, pa, pb, Ta, Tb;        /* the branch's y indices */
    int ea, eb;                   /* its nodes' energy rows */
} vtm__tlaw;

typedef struct vtm__tlawc {
    double c2, c1, flow_scale;    /* the law's (law.h) */
    double rho, cp;               /* the medium's */
    double coef, rcp;             /* the pairs' t_coef (a change takes a pair out: cls -1),
                                   * 1 / coef where it is a power of two (then x * rcp ==
                                   * x / coef exactly), else 0 */
    int upa;                      /* 1: the pairs' pressure is their pa, 0: pb */
    int mass;                     /* 1: r->t_mass holds mass rows the pairs add their flow to */
    double d2;                    /* the regularisation's d^2 at r->t_reg (tlaw_reg) */
} vtm__tlawc;

void vtm__law_element(vtm_comp *c, const vtm_branch *br, const vtm__law *law)
{
    c->law_br = br;
    c->law = law;
    c->law_type = c->type;
}

void vtm__energy_leaf(vtm_comp *c, const vtm__leaf *lf)
{
    c->leaf = lf;
    c->leaf_type = c->type;
}

/* A leaf term as the pass reads it: vtm__leaf with its heat's value (copied
 * at s->const_gen: a constant does not change after the build but where it is
 * perturbed, which bumps that). */
typedef struct vtm__oleaf {
    int T, eq;
    double C, Q;
} vtm__oleaf;

/* The heats of r->o_leaf from where they are kept. */
static void others_heat(vtm_sim *s, vtm__reduce *r)
{
    for (int i = 0; i < r->nothers; i++)
        if (r->o_leaf[i].T >= 0)
            r->o_leaf[i].Q = *r->o_heat[i];
    r->o_gen = s->const_gen;
}

/* r->o_leaf: the declared leaf term of each of r->others (vtm__energy_leaf),
 * in pass order, T = -1 for one without: the pass reads 24 bytes per volume
 * there instead of its component, its data and their pointers, and the
 * heat's signal. 0, -1 out of memory. */
static int others_leaf(vtm_sim *s, vtm__reduce *r)
{
    free(r->o_leaf);
    free(r->o_heat);
    r->o_leaf = vtm__alloc(sizeof *r->o_leaf * (size_t)(r->nothers ? r->nothers : 1));
    r->o_heat = vtm__alloc(sizeof *r->o_heat * (size_t)(r->nothers ? r->nothers : 1));
    if (!r->o_leaf || !r->o_heat)
        return -1;
    for (int i = 0; i < r->nothers; i++) {
        const vtm_comp *c = &s->comps[r->others[i]];
        const vtm__leaf *lf = c->leaf;
        int ok = lf && c->type == c->leaf_type && (unsigned)lf->T < (unsigned)s->n &&
                 (unsigned)lf->eq < (unsigned)s->neq && lf->heat;
        r->o_leaf[i] = ok ? (vtm__oleaf){.T = lf->T, .eq = lf->eq, .C = lf->C}
                          : (vtm__oleaf){.T = -1};
        r->o_heat[i] = ok ? lf->heat : NULL;
    }
    /* o_run[i]: the leaves from i on, to the next component without */
    free(r->o_run);
    r->o_run = vtm__alloc(sizeof(int) * ((size_t)r->nothers + 1));
    if (!r->o_run)
        return -1;
    for (int i = r->nothers - 1; i >= 0; i--)
        r->o_run[i] = r->o_leaf[i].T >= 0 ? r->o_run[i + 1] + 1 : 0;
    others_heat(s, r);
    return 0;
}

/* 1/c when c is a power of two (x * (1/c) == x / c for every x then), else 0. */
static double exact_rcp(double c)
{
    int e;
    if (!isfinite(c) || c == 0 || fabs(frexp(c, &e)) != 0.5 || e < -1000 || e > 1000)
        return 0;
    return 1 / c;
}

/* The classes' d^2 at regularisation reg: law_pair's d = VTM_Q_SMALL reg
 * flow_scale, as vtm__law_quadratic has it (the same operations). */
static void tlaw_reg(vtm__reduce *r, double reg)
{
    for (int i = 0; i < r->nt_cls; i++) {
        double rg = reg;
        if (r->t_cls[i].flow_scale > 0)
            rg *= r->t_cls[i].flow_scale;
        double d = VTM_Q_SMALL * rg;
        r->t_cls[i].d2 = d * d;
    }
    r->t_reg = reg;
}

/* r->t_law for the pairs of r->t_*: 0, -1 out of memory. A component's type
 * does not change after the build (test_jacobian swaps one's jacobian, which
 * vtm__jacobian_of checks at each call), nor a law element's law: checked and
 * copied here once. */
static int tear_laws(vtm_sim *s, vtm__reduce *r)
{
    free(r->t_law);
    free(r->t_cls);
    free(r->t_mass);
    r->t_cls = NULL;
    r->t_mass = NULL;
    r->nt_cls = 0;
    int nt = r->nt;
    r->t_law = vtm__alloc(sizeof *r->t_law * (size_t)(nt + 1)); /* [nt]: cls -1, law_run's end */
    r->t_cls = vtm__alloc(sizeof *r->t_cls * (size_t)(nt ? nt : 1));
    r->t_mass = vtm__alloc(sizeof(int) * 2 * (size_t)(nt ? nt : 1));
    vtm__tlawc *lcs = vtm__alloc(sizeof *lcs * (size_t)(nt ? nt : 1));
    char *kept = vtm__alloc((size_t)s->neq + 1);
    int *lawrows = vtm__alloc(sizeof(int) * ((size_t)s->neq + 1));
    if (!r->t_law || !r->t_cls || !r->t_mass || !lcs || !kept || !lawrows) {
        free(lcs);
        free(kept);
        free(lawrows);
        return -1;
    }
    for (int i = 0; i < r->neq; i++)
        kept[r->eq[i]] = 1;
    for (int k = 0; k <= nt; k++)
        r->t_law[k].cls = -1;
    for (int k = 0; k < nt; k++) {
        vtm_comp *c = &s->comps[r->t_comp[k]];
        const vtm_branch *br = c->law_br;
        const vtm_node *a = br ? br->a : NULL, *b = br ? br->b : NULL;
        const vtm_medium *md = br ? br->medium : NULL;
        if (!c->law || c->type != c->law_type || c->law->power || c->nbranches != 1 || !a || !b || !(a->plain & b->plain) ||
            md->kind != VTM_LIQUID || md->table || br->shaft || br->eq != r->t_eq[k] ||
            (unsigned)br->m >= (unsigned)s->n || (r->t_u[k] != a->def.p && r->t_u[k] != b->def.p) ||
            a->def.p == b->def.p)
            continue;
        vtm__tlawc *lc = &lcs[k];
        memset(lc, 0, sizeof *lc); /* the padding too: classes are compared bytewise */
        lc->c2 = c->law->c2, lc->c1 = c->law->c1, lc->flow_scale = c->law->flow_scale;
        lc->rho = md->rho, lc->cp = md->cp, lc->coef = r->t_coef[k];
        lc->rcp = exact_rcp(r->t_coef[k]), lc->upa = r->t_u[k] == a->def.p;
        r->t_law[k] = (vtm__tlaw){
            .cls = 0, .m = br->m, .pa = a->def.p, .pb = b->def.p,
            .Ta = a->def.T, .Tb = b->def.T, .ea = a->def.energy_eq, .eb = b->def.energy_eq};
        r->t_mass[2 * k] = a->flow_mass_eq;
        r->t_mass[2 * k + 1] = b->flow_mass_eq;
        if (a->flow_mass_eq >= 0 && !kept[a->flow_mass_eq])
            lawrows[a->flow_mass_eq]++;
        if (b->flow_mass_eq >= 0 && !kept[b->flow_mass_eq])
            lawrows[b->flow_mass_eq]++;
    }
    /* A dropped mass row is zero at every state (reduce.c's header): where
     * law pairs add both its flows (a node of two branches), their m and -m
     * sum to +0 exactly, what vtm__reduce_residual zeroed it to: they need not
     * add them. Then each pair's class: the same constants, bit for bit (the
     * last few looked at). */
    for (int k = 0; k < nt; k++) {
        if (r->t_law[k].cls < 0)
            continue;
        int *mm = &r->t_mass[2 * k];
        for (int j = 0; j < 2; j++)
            if (mm[j] >= 0 && !kept[mm[j]] && lawrows[mm[j]] == 2)
                mm[j] = -1;
        lcs[k].mass = mm[0] >= 0 || mm[1] >= 0;
        int cls = -1;
        for (int i = r->nt_cls - 1; i >= 0 && i >= r->nt_cls - 8 && cls < 0; i--)
            if (!memcmp(&r->t_cls[i], &lcs[k], offsetof(vtm__tlawc, d2)))
                cls = i;
        if (cls < 0) {
            cls = r->nt_cls++;
            r->t_cls[cls] = lcs[k];
        }
        r->t_law[k].cls = cls;
    }
    free(lcs);
    free(kept);
    free(lawrows);
    tlaw_reg(r, s->reg_scale > 1 ? s->reg_scale : 1.0);
    return 0;
}

/* A law pair (tl->cls set) without its component: resistance.c's residual
 * (vtm__law_residual_inline) and api_branch_law_residual's chain case, the
 * same operations in the same order (so the same bits), the regularisation
 * its class's at this pass's. 0, nothing done but the trial: the momentum
 * term is not finite, the pair goes through its component (which names it).
 * Its equation's row is left as it is, 0: vtm__reduce_residual zeroes F
 * once, and only the pair's component writes that row (s->ewriter), where
 * chain_pair leaves it 0 again. */
static inline __attribute__((always_inline)) int law_pair(vtm_sim *s, vtm__reduce *r,
                                                         vtm_eval *ev, double *y, double *Fs,
                                                         int full, int k, const vtm__tlaw *tl)
{
    const vtm__tlawc *lc = &r->t_cls[tl->cls];
    double *pu = &y[lc->upa ? tl->pa : tl->pb];
    double trial = r->t_val[k];
    *pu = trial;
    double m = y[tl->m];
    double q = m / lc->rho;
    /* vtm__law_quadratic: c2 reg_at(q, 2, d) + c1 q, reg_at = q sqrt(q^2 + d^2) */
    double dp = lc->c2 * (q * sqrt(q * q + lc->d2)) + lc->c1 * q;
    double Fm = y[tl->pa] - y[tl->pb] - dp;
    if (!isfinite(Fm))
        return 0;
    double p = trial - (lc->rcp != 0 ? Fm * lc->rcp : Fm / lc->coef);
    *pu = p;
    r->t_val[k] = p; /* finite: Fm is and t_coef is nonzero */
    if (!full)
        return 1;
    int fwd = m >= 0;
    double Tu = y[fwd ? tl->Ta : tl->Tb], pup = y[fwd ? tl->pa : tl->pb];
    double H = m * (lc->cp * Tu + pup / lc->rho);
    if (!isfinite(H)) {
        vtm_comp *c = &s->comps[r->t_comp[k]];
        ev->comp = c;
        vtm__transport_general(ev, c->law_br, 0);
        return 1;
    }
    if (lc->mass) {
        const int *mm = &r->t_mass[2 * k];
        if (mm[0] >= 0)
            Fs[mm[0]] += m;
        if (mm[1] >= 0)
            Fs[mm[1]] -= m;
    }
    Fs[tl->ea] += H;
    Fs[tl->eb] -= H;
    return 1;
}

static void chain_pair_cold(vtm_sim *s, vtm_eval *ev, double *y, double *Fs, int k)
    __attribute__((noinline, cold));

/* law_pair for the run of pairs from k0 of one class in a residual pass
 * (full), the class's constants in registers (upa, rcp: constants of each
 * copy, law_run), the law's dp reused while the flow is the same (bit for
 * bit: a series chain's pairs are one flow): the same operations on the same
 * numbers, so the same bits. Each pressure is computed from the trial (the
 * pair's last one) in place of y[u] as law_pair reads it after writing it
 * there. Returns the pair after the run; a pair whose terms are not finite
 * goes through its component (law_pair's cases). */
static inline __attribute__((always_inline)) int law_run_of(vtm_sim *s, vtm__reduce *r,
                                                           vtm_eval *ev, double *y, double *F,
                                                           int k0, const int upa, const int mul,
                                                           const int mass)
{
    const vtm__tlaw *restrict tl = r->t_law;
    const vtm__tlawc *lc = &r->t_cls[tl[k0].cls];
    const double c2 = lc->c2, c1 = lc->c1, d2 = lc->d2, rho = lc->rho, cp = lc->cp;
    const double rcp = lc->rcp, coef = lc->coef;
    const int cls = tl[k0].cls;
    const int *restrict mr = r->t_mass;
    double *restrict tv = r->t_val;
    double mlast = y[tl[k0].m], dp;
    {
        double q = mlast / rho;
        dp = c2 * (q * sqrt(q * q + d2)) + c1 * q;
    }
    /* the pressure written last, at lu: a chain's next pair reads it (from
     * here, not through memory: the chain is one dependency from pair to pair) */
    int k = k0, lu = -1;
    double lp = 0;
    for (; tl[k].cls == cls; k++) { /* t_law[nt].cls is -1 */
        const vtm__tlaw *t = &tl[k];
        double trial = tv[k], m = y[t->m];
        if (memcmp(&m, &mlast, sizeof m)) {
            double q = m / rho;
            dp = c2 * (q * sqrt(q * q + d2)) + c1 * q;
            mlast = m;
        }
        double ya, yb;
        if (upa) {
            ya = trial;
            if (__builtin_expect(t->pb == lu, 1))
                yb = lp;
            else
                yb = y[t->pb];
        } else {
            yb = trial;
            if (__builtin_expect(t->pa == lu, 1))
                ya = lp;
            else
                ya = y[t->pa];
        }
        double Fm = ya - yb - dp;
        /* x / coef: x * rcp for a power of two, and for -1 (a pair's pressure
         * downstream) a - x * -1 is a + x exactly */
        double p = mul == 2 ? trial + Fm : trial - (mul ? Fm * rcp : Fm / coef);
        if (upa)
            ya = p;
        else
            yb = p;
        int fwd = m >= 0;
        double Tu = y[fwd ? t->Ta : t->Tb], pup = fwd ? ya : yb;
        double H = m * (cp * Tu + pup / rho);
        if (!(fabs(Fm) + fabs(H) <= DBL_MAX)) { /* one not finite (or both large) */
            if (!isfinite(Fm)) {
                lu = -1;
                chain_pair_cold(s, ev, y, F, k);
                continue;
            }
            if (!isfinite(H)) {
                lu = -1;
                y[upa ? t->pa : t->pb] = p;
                tv[k] = p;
                vtm_comp *c = &s->comps[r->t_comp[k]];
                ev->comp = c;
                vtm__transport_general(ev, c->law_br, 0);
                continue;
            }
        }
        lu = upa ? t->pa : t->pb;
        lp = p;
        y[lu] = p;
        tv[k] = p;
        if (mass) {
            if (mr[2 * k] >= 0)
                F[mr[2 * k]] += m;
            if (mr[2 * k + 1] >= 0)
                F[mr[2 * k + 1]] -= m;
        }
        F[t->ea] += H;
        F[t->eb] -= H;
    }
    return k;
}

static int law_run(vtm_sim *s, vtm__reduce *r, vtm_eval *ev, double *y, double *F, int k0)
{
    const vtm__tlawc *lc = &r->t_cls[r->t_law[k0].cls];
#define LAW_RUN(upa, mul)                                                                     \
    (lc->mass ? law_run_of(s, r, ev, y, F, k0, upa, mul, 1)                                   \
              : law_run_of(s, r, ev, y, F, k0, upa, mul, 0))
    int mul = lc->rcp == -1 ? 2 : lc->rcp != 0;
    if (lc->upa)
        return mul == 2 ? LAW_RUN(1, 2) : mul ? LAW_RUN(1, 1) : LAW_RUN(1, 0);
    return mul == 2 ? LAW_RUN(0, 2) : mul ? LAW_RUN(0, 1) : LAW_RUN(0, 0);
#undef LAW_RUN
}


/* The torn pressures of the full (y, y') in chain order: each pair's
 * component evaluated at the pressures known so far (its own at the trial
 * value, the last one), its equation solved for its pressure (affine with the
 * constant coefficient t_coef: exact). F: NULL, a scratch row per equation
 * (only the pressures wanted), or the full residual being summed: then the
 * branches' terms the components kept back are added at the pressures found,
 * the torn equations set to their value there (zero) and the other components
 * are left to the caller.
 *
 * A component with one branch that writes its residual with
 * branch_law_residual (law.c's do) has its equation solved there, from what
 * chain() puts in ev->tear_*, and its transport added at once: its equation is
 * left 0, so p stays, and nothing is kept back. One with several branches
 * gets no equation (tear_eq -1): its terms go as with res_add and
 * branch_residual, in the same order. The derived variables are re-evaluated
 * (a new stamp) after a pair only if one was cached since: it may read the
 * pressure. */
static inline __attribute__((always_inline)) void chain_pair(vtm_sim *s, vtm_eval *ev, double *y,
                                                            double *Fs, int full, int k)
{
    vtm__reduce *r = s->red;
    int eq = r->t_eq[k], u = r->t_u[k];
    vtm_comp *c = &s->comps[r->t_comp[k]];
    /* what is read after the residual, by address (fewer values kept across the call) */
    double *pu = &y[u], *fe = &Fs[eq], *tv = &r->t_val[k];
    *pu = *tv; /* the trial: it reads only earlier pressures and its own */
    ev->comp = c;
    ev->ndefer = 0;
    ev->tear_eq = c->nbranches > 1 ? -1 : eq; /* one branch: solved in branch_law_residual */
    ev->tear_u = u;
    ev->tear_coef = r->t_coef[k];
    *fe = 0;
    c->type->residual(c, ev);
    if (*fe != 0) { /* not solved yet (p - 0 / coef would be p) */
        *pu -= *fe / ev->tear_coef;
        *fe = 0; /* its value at p, to rounding */
    }
    /* the next trial: the last finite pressure (the equation is affine in it,
     * so any finite trial gives the same p; a NaN kept from one bad iterate,
     * a NaN flow, would make every later pass NaN) */
    if (isfinite(*pu))
        *tv = *pu;
    if (ev->cached) { /* derived variables may read the pressure */
        restamp(s, ev);
        ev->cached = 0;
    }
    if (ev->ndefer && full) {
        ev->torn = 0;
        for (int d = 0; d < ev->ndefer; d++)
            vtm__host_api.branch_residual(ev, ev->defer[d].br, ev->defer[d].P);
        ev->torn = 1;
    }
}

/* chain_pair of a residual pass (full) out of law_run's loop. */
static void chain_pair_cold(vtm_sim *s, vtm_eval *ev, double *y, double *Fs, int k)
{
    chain_pair(s, ev, y, Fs, 1, k);
}

static int chain(vtm_sim *s, vtm_eval *ev, double *y, double *yp, double *F, const int *list,
                 int nlist)
{
    vtm__reduce *r = s->red;
    double *Fs = F ? F : r->Fs;
    int full = F != NULL;
    (void)yp; /* expand() set the torn y' to 0 */
    ev->F = Fs;
    ev->tear_y = y;
    ev->tear_terms = full;
    ev->torn = 1;
    const vtm__tlaw *tl = r->t_law;
    double reg = s->reg_scale > 1 ? s->reg_scale : 1.0; /* api->regularization's */
    if (tl && reg != r->t_reg)
        tlaw_reg(r, reg);
    if (list)
        for (int q = 0; q < nlist; q++) {
            int k = list[q];
            if (!tl || tl[k].cls < 0 || !law_pair(s, r, ev, y, Fs, full, k, &tl[k]))
                chain_pair(s, ev, y, Fs, full, k);
        }
    else if (full && tl)
        for (int k = 0, nt = r->nt; k < nt;) {
            if (tl[k].cls >= 0) {
                k = law_run(s, r, ev, y, Fs, k);
            } else {
                chain_pair(s, ev, y, Fs, full, k);
                k++;
            }
        }
    else
        for (int k = 0, nt = r->nt; k < nt; k++)
            if (!tl || tl[k].cls < 0 || !law_pair(s, r, ev, y, Fs, full, k, &tl[k]))
                chain_pair(s, ev, y, Fs, full, k);
    ev->torn = 0;
    return 0;
}

/* The full (y, y') of the reduced: aliases by their sign, the torn pressures
 * of the pairs in list (all: NULL) computed by chain() without the rest of the
 * residual; keep: the other torn pressures keep their last values (else
 * expand()'s 0 until their pair sets them). */
static int full_state(vtm_sim *s, double t, const double *yr, const double *ypr, double *y,
                      double *yp, const int *list, int nlist, int keep)
{
    vtm__reduce *r = s->red;
    /* the torn entries need no zeroing where every torn y is set below (all
     * pairs computed, or kept) and yp is r->yp or r->ypv (only expand()
     * writes those, 0 at the torn ones) */
    int sets_y = !list || keep, yp_zero = yp == r->yp || yp == r->ypv;
    expand_to(s, yr, ypr, y, yp, !(sets_y && yp_zero));
    if (r->nt == 0)
        return 0;
    if (keep)
        for (int k = 0; k < r->nt; k++)
            y[r->t_u[k]] = r->t_val[k];
    vtm_eval ev;
    vtm__eval_begin(s, &ev, VTM__EV_RESIDUAL, t, y, yp);
    chain(s, &ev, y, yp, NULL, list, nlist);
    return vtm__eval_finish(s, &ev);
}

int vtm__reduce_full(vtm_sim *s, double t, const double *yr, const double *ypr, double *y,
                     double *yp)
{
    return full_state(s, t, yr, ypr, y, yp, NULL, 0, 0);
}

/* The same for the energy accounts: only the pairs whose pressure an account
 * reads (the list is in chain order and holds no pair reading another's
 * pressure). */
int vtm__reduce_full_acc(vtm_sim *s, double t, const double *yr, const double *ypr, double *y,
                         double *yp)
{
    return full_state(s, t, yr, ypr, y, yp, s->red->acc_t, s->red->nacc_t, 1);
}

static void set_key(vtm__reduce *r, double t, const double *yr, const double *ypr)
{
    memcpy(r->key, yr, sizeof(double) * (size_t)r->n);
    memcpy(r->key + r->n, ypr, sizeof(double) * (size_t)r->n);
    r->key_t = t;
    r->key_ok = 1;
}

int vtm__reduce_residual(vtm_sim *s, double t, const double *yr, const double *ypr, double *Fr)
{
    vtm__reduce *r = s->red;
    double *y = r->y, *yp = r->yp, *F = r->F;
    expand_to(s, yr, ypr, y, yp, 0); /* chain() sets the torn y, r->yp's torn are 0 */
    r->key_ok = 0;
    /* F to zero: the rows the last pass wrote, the kept and the dropped ones
     * (the torn ones are 0 from the last pass: chain() leaves them so), by
     * the runs of expand_lists (the ring: a few memsets); F keeps the full
     * residual after the pass (fixed.c names the largest) */
    const int *restrict eq = r->eq, *restrict zr = r->zrange;
    if (!r->fzero) {
        memset(F, 0, sizeof(double) * (size_t)s->neq);
        r->fzero = 1;
    } else {
        for (int i = 0, nz = r->nzrange; i < nz; i++)
            memset(F + zr[2 * i], 0, sizeof(double) * (size_t)zr[2 * i + 1]);
    }
    vtm_eval ev;
    vtm__eval_begin(s, &ev, VTM__EV_RESIDUAL, t, y, yp);
    ev.F = F;
    if (r->nt == 0) {
        for (vtm_comp *c = s->comps, *end = s->comps + s->ncomps; c < end; c++)
            vtm__comp_residual(c, &ev);
    } else {
        /* one pass: the torn pairs' components first, in chain order, then
         * every other component at the pressures found */
        chain(s, &ev, y, yp, F, NULL, 0);
        /* the lists in locals: a component's call could change what r points
         * at, as far as the compiler knows, so it would load them again */
        vtm_comp *comps = s->comps;
        const int *oth = r->others;
        if (r->o_gen != s->const_gen)
            others_heat(s, r);
        const vtm__oleaf *ol = r->o_leaf;
        for (int i = 0, no = r->nothers; i < no; i++) {
            /* volume.c's residual_frame, its leaf case, along a run of them
             * (y, yp, F kept in registers: no call in between) */
            const double *restrict ly = y, *restrict lyp = yp;
            double *restrict lF = F;
            for (int e = i + r->o_run[i]; i < e; i++) {
                const vtm__oleaf *lf = &ol[i];
                double T = ly[lf->T];
                double e = lf->C * lyp[lf->T] - lf->Q;
                if (!(T > 0 && e - e == 0))
                    break;
                lF[lf->eq] += e;
            }
            if (i < no)
                vtm__comp_residual(comps + oth[i], &ev);
        }
    }
    vtm__eval_ranges(&ev);
    int rc = vtm__eval_finish(s, &ev);
    /* the kept rows by runs of one stride (expand_lists), as the unknowns */
    const int *restrict er = r->eqrun;
    for (int q = 0, nq = r->neqrun; q < nq; q++) {
        int i0 = er[3 * q], cnt = er[3 * q + 1], st = er[3 * q + 2];
        const double *restrict from = F + eq[i0];
        double *restrict to = Fr + i0;
#pragma GCC unroll 4
        for (int j = 0; j < cnt; j++)
            to[j] = from[(long)j * st];
    }
    if (rc == 0 && r->nt)
        set_key(r, t, yr, ypr);
    return rc;
}

/* The reduced Jacobian: the full one at the expanded state, aliased columns
 * folded with their sign, then the torn pairs eliminated,
 *     J_red = J_rr + J_rt S,  S = dp_t/dy_r = -J_tt^-1 J_tr,
 * S by forward substitution along the chains (J_tt is lower triangular in
 * chain order), each row of S on its pressure's few dependencies. */
/* One flat list: the n entries (src[i], dst[i], g[i]) with dst[i] < m, those
 * first into their dst first (set), the rest after them (added), each part
 * in the given order, so that every dst gets the same sums in the same
 * order; *oz the dsts none has where want[d] (NULL: all). 0, -1: out of
 * memory. */
static int flat_list(const long *src, const long *dst, const double *g, long n, long m,
                     const char *want, int **ok, int **op, double **og, int **oz, long *nset,
                     long *nzero)
{
    char *hit = vtm__alloc((size_t)m + 1), *first = vtm__alloc((size_t)n + 1);
    *ok = vtm__alloc(sizeof(int) * (size_t)(n + 1));
    *op = vtm__alloc(sizeof(int) * (size_t)(n + 1));
    *og = vtm__alloc(sizeof(double) * (size_t)(n + 1));
    *oz = vtm__alloc(sizeof(int) * (size_t)(m + 1));
    if (!hit || !first || !*ok || !*op || !*og || !*oz) {
        free(hit);
        free(first);
        return -1;
    }
    for (long i = 0; i < n; i++) {
        first[i] = !hit[dst[i]];
        hit[dst[i]] = 1;
    }
    long j = 0;
    for (int pass = 0; pass < 2; pass++) {
        if (pass)
            *nset = j;
        for (long i = 0; i < n; i++)
            if (first[i] == !pass) {
                (*ok)[j] = (int)src[i];
                (*op)[j] = (int)dst[i];
                (*og)[j++] = g[i];
            }
    }
    *nzero = 0;
    for (long d = 0; d < m; d++)
        if (!hit[d] && (!want || want[d]))
            (*oz)[(*nzero)++] = (int)d;
    free(hit);
    free(first);
    return 0;
}

/* dst from a flat list (flat_list's) over the values J: its first nset entries
 * set to 0 + g J (the bits of zeroing and adding), the nz dsts of none zeroed,
 * the rest (to n) added, in order. */
static inline void flat_apply(double *restrict dst, const double *restrict J,
                              const int *restrict k, const int *restrict p,
                              const double *restrict g, long nset, long n,
                              const int *restrict z, long nz)
{
    for (long i = 0; i < nset; i++)
        dst[p[i]] = 0.0 + g[i] * J[k[i]];
    for (long i = 0; i < nz; i++)
        dst[z[i]] = 0;
    for (long i = nset; i < n; i++)
        dst[p[i]] += g[i] * J[k[i]];
}

/* vtm__reduce_jacobian's fold and J_tr as flat lists (r->fl_*, r->cl_*):
 * r->fl_state 1, or -1 (out of memory, or too many entries for an int) and
 * the loops go as they are. */
static void fold_lists(const vtm_sim *s, vtm__reduce *r)
{
    r->fl_state = -1;
    long K = r->dmax, nsv = (long)r->nt * K, n = 0;
    if (s->nnz >= INT_MAX || r->nnz >= INT_MAX || nsv >= INT_MAX)
        return;
    for (long k = 0; k < s->nnz; k++)
        n += r->pos[k] >= 0;
    long *src = vtm__alloc(sizeof(long) * (size_t)(n + r->nC + 1));
    long *dst = vtm__alloc(sizeof(long) * (size_t)(n + r->nC + 1));
    double *g = vtm__alloc(sizeof(double) * (size_t)(n + r->nC + 1));
    char *want = vtm__alloc((size_t)nsv + 1);
    int rc = -1;
    if (!src || !dst || !g || !want)
        goto out;
    long j = 0;
    for (int u = 0; u < s->n; u++)
        for (long k = s->colptr[u]; k < s->colptr[u + 1]; k++)
            if (r->pos[k] >= 0) {
                src[j] = k;
                dst[j] = r->pos[k];
                g[j++] = r->sign[u];
            }
    if (flat_list(src, dst, g, n, r->nnz, NULL, &r->fl_k, &r->fl_p, &r->fl_g, &r->fl_zero,
                  &r->nfl_set, &r->nfl_zero))
        goto out;
    r->nfl = n;
    for (long c = 0; c < r->nC; c++) {
        src[c] = r->C_e[c];
        dst[c] = (long)r->C_k[c] * K + r->C_j[c];
        g[c] = r->C_g[c];
    }
    for (int k = 0; k < r->nt; k++) /* what the substitution reads of sv */
        for (int q = 0; q < K; q++)
            want[(long)k * K + q] = q < r->dn[k];
    if (flat_list(src, dst, g, r->nC, nsv, want, &r->cl_k, &r->cl_p, &r->cl_g, &r->cl_zero,
                  &r->ncl_set, &r->ncl_zero))
        goto out;
    r->ncl = r->nC;
    /* the substitution's and the fill's terms, in the loops' order */
    long ntl = 0, nbl = 0;
    for (long e = 0; r->nt && e < r->tt_ptr[r->nt]; e++) /* (no pairs: no tt_ptr) */
        ntl += r->dn[r->TT_l[e]];
    for (long b = 0; b < r->nB; b++)
        nbl += r->dn[r->B_t[b]];
    if (ntl >= INT_MAX || nbl >= INT_MAX ||
        !(r->tl_ptr = vtm__alloc(sizeof(int) * (size_t)(r->nt + 1))) ||
        !(r->tl_dst = vtm__alloc(sizeof(int) * (size_t)(ntl + 1))) ||
        !(r->tl_e = vtm__alloc(sizeof(int) * (size_t)(ntl + 1))) ||
        !(r->tl_src = vtm__alloc(sizeof(int) * (size_t)(ntl + 1))) ||
        !(r->bl_dst = vtm__alloc(sizeof(int) * (size_t)(nbl + 1))) ||
        !(r->bl_e = vtm__alloc(sizeof(int) * (size_t)(nbl + 1))) ||
        !(r->bl_src = vtm__alloc(sizeof(int) * (size_t)(nbl + 1))))
        goto out;
    ntl = 0;
    for (int k = 0; k < r->nt; k++) {
        r->tl_ptr[k] = (int)ntl;
        for (long e = r->tt_ptr[k]; e < r->tt_ptr[k + 1]; e++) {
            int l = r->TT_l[e];
            for (int q = 0; q < r->dn[l]; q++) {
                r->tl_dst[ntl] = (int)((long)k * K + r->TT_map[e * K + q]);
                r->tl_e[ntl] = (int)r->TT_e[e];
                r->tl_src[ntl++] = (int)((long)l * K + q);
            }
        }
    }
    r->tl_ptr[r->nt] = (int)ntl;
    nbl = 0;
    for (long b = 0; b < r->nB; b++) {
        int tk = r->B_t[b];
        for (int q = 0; q < r->dn[tk]; q++) {
            r->bl_dst[nbl] = (int)r->B_pos[b * K + q];
            r->bl_e[nbl] = (int)r->B_e[b];
            r->bl_src[nbl++] = (int)((long)tk * K + q);
        }
    }
    r->nbl = nbl;
    rc = 0;
out:
    free(src);
    free(dst);
    free(g);
    free(want);
    if (rc == 0)
        r->fl_state = 1;
}

int vtm__reduce_jacobian(vtm_sim *s, double t, const double *yr, const double *ypr, double cj,
                         double *Jr)
{
    vtm__reduce *r = s->red;
    int rc = 0;
    if (r->nt && r->key_ok && r->key_t == t &&
        !memcmp(r->key, yr, sizeof(double) * (size_t)r->n) &&
        !memcmp(r->key + r->n, ypr, sizeof(double) * (size_t)r->n))
        ; /* r->y, r->yp hold this state (the residual just evaluated it) */
    else
        rc = vtm__reduce_full(s, t, yr, ypr, r->y, r->yp);
    if (rc < 0)
        return rc;
    double *J = r->J;
    if ((rc = vtm__jacobian(s, t, r->y, r->yp, cj, J)) != 0)
        return rc;
    if (!r->fl_state)
        fold_lists(s, r);
    int K = r->dmax;
    double *sv = r->sv;
    if (r->fl_state > 0) {
        /* the loops below as flat lists: each entry's first term set to 0 + g J
         * (the bits of zeroing and adding), the others added in the same order */
        flat_apply(Jr, J, r->fl_k, r->fl_p, r->fl_g, r->nfl_set, r->nfl, r->fl_zero,
                   r->nfl_zero);
        if (r->nt == 0)
            return 0;
        flat_apply(sv, J, r->cl_k, r->cl_p, r->cl_g, r->ncl_set, r->ncl, r->cl_zero,
                   r->ncl_zero);
    } else {
        memset(Jr, 0, sizeof(double) * (size_t)r->nnz);
        for (int u = 0; u < s->n; u++) {
            double g = r->sign[u];
            for (long k = s->colptr[u]; k < s->colptr[u + 1]; k++)
                if (r->pos[k] >= 0)
                    Jr[r->pos[k]] += g * J[k];
        }
        if (r->nt == 0)
            return 0;
        memset(sv, 0, sizeof(double) * (size_t)r->nt * (size_t)K);
        for (long c = 0; c < r->nC; c++)
            sv[(size_t)r->C_k[c] * K + r->C_j[c]] += r->C_g[c] * J[r->C_e[c]];
    }
    const int fl = r->fl_state > 0;
    for (int k = 0; k < r->nt; k++) {
        double *sk = sv + (size_t)k * K;
        if (fl) { /* the loop below as a flat list */
            const int *restrict td = r->tl_dst, *restrict te = r->tl_e, *restrict ts = r->tl_src;
            for (int i = r->tl_ptr[k], e = r->tl_ptr[k + 1]; i < e; i++)
                sv[td[i]] += J[te[i]] * sv[ts[i]];
        } else {
            for (long e = r->tt_ptr[k]; e < r->tt_ptr[k + 1]; e++) {
                int l = r->TT_l[e];
                double v = J[r->TT_e[e]];
                const double *sl = sv + (size_t)l * K;
                for (int j = 0; j < r->dn[l]; j++)
                    sk[r->TT_map[(size_t)e * K + j]] += v * sl[j];
            }
        }
        double d = J[r->t_diag[k]];
        if (d == 0 || !isfinite(d))
            d = r->t_coef[k];
        else if (d != r->t_coef[k]) { /* not the probes' constant (a mode of a plugin's law):
                                      * the chain solves with this one from now on */
            r->t_coef[k] = d;
            if (r->t_law)
                r->t_law[k].cls = -1; /* not its class's: through its component */
            r->ign_nonzero++;
        }
        for (int j = 0; j < r->dn[k]; j++)
            sk[j] = -sk[j] / d;
    }
    if (fl) { /* the loop below as a flat list */
        const int *restrict bd = r->bl_dst, *restrict be = r->bl_e, *restrict bs = r->bl_src;
        for (long i = 0, e = r->nbl; i < e; i++)
            Jr[bd[i]] += J[be[i]] * sv[bs[i]];
    }
    for (long b = 0; !fl && b < r->nB; b++) {
        double v = J[r->B_e[b]];
        int tk = r->B_t[b];
        const double *st = sv + (size_t)tk * K;
        for (int j = 0; j < r->dn[tk]; j++)
            Jr[r->B_pos[(size_t)b * K + j]] += v * st[j];
    }
    for (long i = 0; i < r->nign; i++)
        r->ign_nonzero += J[r->ign_e[i]] != 0;
    return 0;
}

/* Where (row, col) sits in a CSC pattern, -1 if not there. */
static long find_entry(const long *colptr, const long *rowind, int col, long row)
{
    long lo = colptr[col], hi = colptr[col + 1];
    while (lo < hi) {
        long mid = (lo + hi) / 2;
        if (rowind[mid] < row)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < colptr[col + 1] && rowind[lo] == row ? lo : -1;
}

/* What the tearing works on, in the alias-reduced system (na unknowns,
 * neqa equations, r->colptr/rowind): */
typedef struct tear_ctx {
    int na, neqa;
    long nnza;
    long *rptr, *rent;  /* the pattern by rows: entries of each row (indices into r->rowind) */
    int *acol;          /* [nnza] the column of each entry */
    char *alive;        /* [nnza] nonzero at some probe */
    char *avar;         /* [nnza] not the same at every probe */
    char *ayp;          /* [nnza] holds a y' term (or is not finite) */
    double *aval;       /* [nnza] its value at the first probe */
    int *pnode;         /* [na] the liquid node whose pressure it is, -1 */
    char *pacc;         /* [na] a pressure the accounts read: torn only from an equation
                         * without another torn pressure (the quadratures compute it alone) */
    char *flow;         /* [na] an algebraic flow */
    int *tnode;         /* [na] the node whose temperature it is, -1 */
    int *rowbr;         /* [neqa] the branch whose momentum equation it is, -1 */
    int *torn;          /* [na] torn index of a pressure, -1 */
    int *trow;          /* [neqa] torn index of an equation, -1 */
    char *skip;         /* [neqa] not to be torn (a check failed) */
    char *ok_comp;      /* [ncomps] may own a torn equation */
    char *used_comp;    /* [ncomps] owns one already */
    int nt, *t_row, *t_col, *dn, *dA; /* the pairs so far; dA [nt*TEAR_DEPS] alias columns */
} tear_ctx;

/* Can alias row ai be torn now? Its pressure column, and its dependencies in
 * D (*nd of them), or -1. */
static int row_tear(const vtm_sim *s, const tear_ctx *x, int ai, int *D, int *nd)
{
    const vtm__reduce *r = s->red;
    int eq = r->eq[ai], w = s->ewriter[eq], b = x->rowbr[ai];
    *nd = 0;
    if (x->skip[ai] || x->trow[ai] >= 0 || w < 0 || w != s->eowner[eq] || !x->ok_comp[w] ||
        x->used_comp[w])
        return -1;
    const vtm_branch *br = b >= 0 ? s->branches[b] : NULL;
    if (br && (br->shaft || br->medium->kind != VTM_LIQUID))
        return -1;
    int untorn = -1;
    long kp = -1;
    for (long q = x->rptr[ai]; q < x->rptr[ai + 1]; q++) {
        long ka = x->rent[q];
        int c = x->acol[ka];
        if (x->pnode[c] >= 0) {
            if (br && x->pnode[c] != br->a->index && x->pnode[c] != br->b->index)
                return -1;
            int tk = x->torn[c];
            if (tk < 0) {
                if (untorn >= 0)
                    return -1;
                untorn = c;
                kp = ka;
                continue;
            }
            for (int j = 0; j < x->dn[tk]; j++)
                if (vtm__index_add(D, nd, TEAR_DEPS, x->dA[tk * TEAR_DEPS + j]))
                    return -1;
        } else if (x->flow[c]) {
            if (vtm__index_add(D, nd, TEAR_DEPS, c))
                return -1;
        } else if (br && x->tnode[c] >= 0 &&
                   (x->tnode[c] == br->a->index || x->tnode[c] == br->b->index) && !x->alive[ka]) {
            continue; /* a temperature the law does not read (rho of a constant-density liquid) */
        } else {
            return -1;
        }
    }
    if (untorn < 0 || !x->alive[kp] || x->avar[kp] || x->aval[kp] == 0)
        return -1;
    if (x->pacc[untorn])
        for (long q = x->rptr[ai]; q < x->rptr[ai + 1]; q++)
            if (x->acol[x->rent[q]] != untorn && x->pnode[x->acol[x->rent[q]]] >= 0)
                return -1;
    return untorn;
}

/* The pairs, chosen from the rows that can be torn, fewest dependencies
 * first; each pair's pressure then may open the rows beside it. */
static int select_pairs(vtm_sim *s, tear_ctx *x)
{
    vtm__reduce *r = s->red;
    long cap = x->nnza + x->neqa + 1;
    long *q[TEAR_DEPS + 1], head[TEAR_DEPS + 1], tail[TEAR_DEPS + 1];
    int ok = 1;
    for (int b = 0; b <= TEAR_DEPS; b++) {
        q[b] = vtm__alloc(sizeof(long) * (size_t)cap);
        head[b] = tail[b] = 0;
        ok &= q[b] != NULL;
    }
    int D[TEAR_DEPS], nd;
    x->nt = 0;
    for (int c = 0; c < x->na; c++)
        x->torn[c] = -1;
    for (int i = 0; i < x->neqa; i++)
        x->trow[i] = -1;
    memset(x->used_comp, 0, (size_t)(s->ncomps ? s->ncomps : 1));
    for (int i = 0; ok && i < x->neqa; i++)
        if (row_tear(s, x, i, D, &nd) >= 0 && tail[nd] < cap)
            q[nd][tail[nd]++] = i;
    for (;;) {
        int b = 0;
        while (b <= TEAR_DEPS && head[b] == tail[b])
            b++;
        if (!ok || b > TEAR_DEPS)
            break;
        int ai = (int)q[b][head[b]++];
        int p = row_tear(s, x, ai, D, &nd);
        if (p < 0)
            continue;
        int k = x->nt++;
        x->torn[p] = k;
        x->trow[ai] = k;
        x->t_row[k] = ai;
        x->t_col[k] = p;
        x->dn[k] = nd;
        memcpy(x->dA + k * TEAR_DEPS, D, sizeof(int) * (size_t)nd);
        x->used_comp[s->ewriter[r->eq[ai]]] = 1;
        for (long e = r->colptr[p]; e < r->colptr[p + 1]; e++) {
            int a2 = (int)r->rowind[e], nd2;
            if (row_tear(s, x, a2, D, &nd2) >= 0 && tail[nd2] < cap)
                q[nd2][tail[nd2]++] = a2;
        }
    }
    for (int b = 0; b <= TEAR_DEPS; b++)
        free(q[b]);
    return ok ? 0 : -1;
}

/* The probes: the full Jacobian (cj = 0 and 1) at three states about the
 * initial one (every flow +, every flow - with the pressures moved, the flows
 * of other sizes with the temperatures moved): which entries are ever
 * nonzero, which change, which hold a y' term. And the candidate components'
 * own terms (their branches' terms left out, as the chain pass evaluates
 * them): a component may own a torn equation only if no other equation of
 * its own terms reads a pressure that may be torn (chain() evaluates it
 * before those pressures are known). */
static int own_terms(vtm_sim *s, tear_ctx *x, const char *which, const double *y,
                     const double *yp, double *J0, double *J1, char *own)
{
    if (vtm__jacobian_own(s, which, 1, s->model->start, y, yp, 0.0, J0) ||
        vtm__jacobian_own(s, which, 1, s->model->start, y, yp, 1.0, J1))
        return -1;
    for (long e = 0; e < s->nnz; e++)
        own[e] |= J0[e] != 0 || J1[e] != 0;
    (void)x;
    return 0;
}

/* Rows outside one component's own that its own terms read a candidate
 * pressure in: -1 if some such row is written by several components (the
 * terms cannot be told apart), else the components found are taken out. */
static int own_check(vtm_sim *s, tear_ctx *x, const char *own, int per_comp, int ci)
{
    vtm__reduce *r = s->red;
    int *rowof = NULL;
    if (!per_comp) {
        rowof = vtm__alloc(sizeof(int) * (size_t)(s->ncomps ? s->ncomps : 1));
        if (!rowof)
            return -2;
        for (int i = 0; i < s->ncomps; i++)
            rowof[i] = -1;
    }
    int unattributed = 0, own_row = -1;
    for (int u = 0; u < s->n; u++) {
        if (x->pnode[r->col[u]] < 0)
            continue;
        for (long e = s->colptr[u]; e < s->colptr[u + 1]; e++) {
            if (!own[e])
                continue;
            int eq = (int)s->rowind[e], w = s->ewriter[eq];
            if (per_comp) { /* ci's own terms alone: in one row it writes alone */
                if (w != ci || (own_row >= 0 && own_row != eq))
                    x->ok_comp[ci] = 0;
                own_row = eq;
                continue;
            }
            if (w < 0) {
                unattributed = 1;
                continue;
            }
            if (rowof[w] >= 0 && rowof[w] != eq)
                x->ok_comp[w] = 0; /* two equations of its own read pressures */
            rowof[w] = eq;
        }
    }
    free(rowof);
    return unattributed ? -1 : 0;
}

static int probe(vtm_sim *s, tear_ctx *x)
{
    vtm__reduce *r = s->red;
    int n = s->n, na = x->na, rc = 0;
    long nnz = s->nnz;
    double *yr = vtm__alloc(sizeof(double) * (size_t)na), *ypr = vtm__alloc(sizeof(double) * (size_t)na);
    double *y = vtm__alloc(sizeof(double) * (size_t)n), *yp = vtm__alloc(sizeof(double) * (size_t)n);
    double *Y = vtm__alloc(sizeof(double) * (size_t)n * 6);
    double *J0 = vtm__alloc(sizeof(double) * (size_t)(nnz + 1)), *J1 = vtm__alloc(sizeof(double) * (size_t)(nnz + 1));
    char *own = vtm__alloc((size_t)(nnz + 1)), *one = vtm__alloc((size_t)(s->ncomps + 1));
    char *accc = vtm__alloc((size_t)(s->ncomps + 1));
    if (accc)
        for (int i = 0; i < s->nacc_comps; i++)
            accc[s->acc_comps[i]] = 1;
    if (!yr || !ypr || !y || !yp || !Y || !J0 || !J1 || !own || !one || !accc) {
        rc = -1;
        goto out;
    }
    for (int pr = 0; pr < 3 && rc == 0; pr++) {
        vtm__reduce_compress(s, s->y0, yr);
        vtm__reduce_compress(s, s->yp0, ypr);
        for (int c = 0; c < na; c++) {
            if (x->flow[c])
                yr[c] = (pr == 1 ? -0.1 : 0.1) * (1 + 0.37 * (c % 5)) * (pr == 2 ? 3 : 1);
            else if (x->pnode[c] >= 0 && pr < 2)
                yr[c] += (pr ? -1e3 : 1e3) * (1 + c % 3);
            else if (x->tnode[c] >= 0 && pr == 2)
                yr[c] += 2.5;
        }
        expand(s, yr, ypr, Y + (size_t)n * 2 * pr, Y + (size_t)n * (2 * pr + 1));
        y = memcpy(y, Y + (size_t)n * 2 * pr, sizeof(double) * (size_t)n);
        yp = memcpy(yp, Y + (size_t)n * (2 * pr + 1), sizeof(double) * (size_t)n);
        if (vtm__jacobian(s, s->model->start, y, yp, 0.0, J0) ||
            vtm__jacobian(s, s->model->start, y, yp, 1.0, J1)) {
            rc = -1;
            break;
        }
        for (int u = 0; u < n; u++)
            for (long e = s->colptr[u]; e < s->colptr[u + 1]; e++) {
                long ka = r->pos[e];
                if (ka < 0)
                    continue;
                if (J0[e] != 0 || J1[e] != 0)
                    x->alive[ka] = 1;
                if (J1[e] != J0[e] || !isfinite(J0[e]))
                    x->ayp[ka] = 1;
                if (pr == 0)
                    x->aval[ka] = J0[e];
                else if (x->aval[ka] != J0[e])
                    x->avar[ka] = 1;
            }
        if (own_terms(s, x, x->ok_comp, y, yp, J0, J1, own))
            rc = -1;
        /* the pressures the accounts' components read (their branches' terms too) */
        if (rc == 0 && (vtm__jacobian_own(s, accc, 0, s->model->start, y, yp, 0.0, J0) ||
                        vtm__jacobian_own(s, accc, 0, s->model->start, y, yp, 1.0, J1)))
            rc = -1;
        for (int u = 0; rc == 0 && u < n; u++)
            for (long e = s->colptr[u]; e < s->colptr[u + 1]; e++)
                if ((J0[e] != 0 || J1[e] != 0) && x->pnode[r->col[u]] >= 0)
                    x->pacc[r->col[u]] = 1;
    }
    if (rc == 0) {
        int oc = own_check(s, x, own, 0, -1);
        if (oc == -2)
            rc = -1;
        else if (oc == -1) /* tell the components apart: each one's own terms alone */
            for (int ci = 0; ci < s->ncomps && rc == 0; ci++) {
                if (!x->ok_comp[ci])
                    continue;
                memset(one, 0, (size_t)s->ncomps);
                one[ci] = 1;
                memset(own, 0, (size_t)nnz);
                for (int pr = 0; pr < 3 && rc == 0; pr++)
                    rc = own_terms(s, x, one, Y + (size_t)n * 2 * pr, Y + (size_t)n * (2 * pr + 1),
                                   J0, J1, own);
                if (rc == 0)
                    own_check(s, x, own, 1, ci);
            }
    }
    /* a pressure with a y' term anywhere is no candidate */
    for (int u = 0; rc == 0 && u < n; u++) {
        int c = r->col[u];
        if (x->pnode[c] < 0)
            continue;
        for (long e = s->colptr[u]; e < s->colptr[u + 1]; e++)
            if (r->pos[e] >= 0 && x->ayp[r->pos[e]])
                x->pnode[c] = -1;
    }
out:
    free(yr);
    free(ypr);
    free(y);
    free(yp);
    free(Y);
    free(J0);
    free(J1);
    free(own);
    free(one);
    free(accc);
    return rc;
}

/* The reduced system with the pairs of x eliminated: numbering, pattern
 * (with the fill: a kept equation reading a torn pressure reads what it
 * depends on) and the Jacobian's programme. 0, -1: out of memory. */
static int finalize(vtm_sim *s, vtm__reduce *r, tear_ctx *x)
{
    int na = x->na, neqa = x->neqa, nt = x->nt, K = TEAR_DEPS;
    int *fc = vtm__alloc(sizeof(int) * (size_t)na), *fr = vtm__alloc(sizeof(int) * (size_t)neqa);
    vtm__pair *pr = NULL;
    long *colptr = NULL, *rowind = NULL;
    int rc = -1;
    if (!fc || !fr)
        goto out;
    int nf = 0, nfr = 0;
    for (int a = 0; a < na; a++)
        fc[a] = x->torn[a] >= 0 ? -1 : nf++;
    for (int i = 0; i < neqa; i++)
        fr[i] = x->trow[i] >= 0 ? -1 : nfr++;
    r->dmax = K;
    r->nt = nt;
#define GROW(p, cnt) ((p) = vtm__alloc(sizeof *(p) * ((size_t)(cnt) + 1)))
    if (!GROW(r->t_eq, nt) || !GROW(r->t_u, nt) || !GROW(r->t_coef, nt) || !GROW(r->t_val, nt) ||
        !GROW(r->t_comp, nt) || !GROW(r->dn, nt) || !GROW(r->dcol, (size_t)nt * K) ||
        !GROW(r->sv, (size_t)nt * K) || !GROW(r->t_diag, nt) || !GROW(r->tt_ptr, nt + 1) ||
        !GROW(r->t_of_u, s->n) || !GROW(r->others, s->ncomps) || !GROW(r->Fs, s->neq) ||
        !GROW(r->key, 2 * (size_t)s->n))
        goto out;
    char *owns = vtm__alloc((size_t)(s->ncomps ? s->ncomps : 1));
    if (!owns)
        goto out;
    for (int k = 0; k < nt; k++) {
        int ai = x->t_row[k], c = x->t_col[k];
        r->t_eq[k] = r->eq[ai];
        r->t_u[k] = r->rep[c];
        r->t_comp[k] = s->ewriter[r->eq[ai]];
        owns[r->t_comp[k]] = 1;
        r->t_val[k] = s->y0[r->t_u[k]];
        r->dn[k] = x->dn[k];
        for (int j = 0; j < x->dn[k]; j++)
            r->dcol[k * K + j] = fc[x->dA[k * K + j]];
        long kp = find_entry(r->colptr, r->rowind, c, ai);
        r->t_coef[k] = kp >= 0 ? x->aval[kp] : 1;
    }
    if (!GROW(r->acc_t, nt)) {
        free(owns);
        goto out;
    }
    r->nacc_t = 0;
    for (int k = 0; k < nt; k++)
        if (x->pacc[x->t_col[k]])
            r->acc_t[r->nacc_t++] = k;
    r->nothers = 0;
    for (int i = 0; i < s->ncomps; i++)
        if (!owns[i])
            r->others[r->nothers++] = i;
    free(owns);
    if (tear_laws(s, r) || others_leaf(s, r)) /* after every change of the pairs' t_* */
        goto out;
    /* the pattern */
    long np = 0;
    for (int a = 0; a < na; a++)
        for (long e = r->colptr[a]; e < r->colptr[a + 1]; e++)
            if (fr[r->rowind[e]] >= 0)
                np += fc[a] >= 0 ? 1 : x->dn[x->torn[a]];
    pr = vtm__alloc(sizeof *pr * (size_t)(np ? np : 1));
    if (!pr)
        goto out;
    np = 0;
    for (int a = 0; a < na; a++)
        for (long e = r->colptr[a]; e < r->colptr[a + 1]; e++) {
            int row = fr[r->rowind[e]];
            if (row < 0)
                continue;
            if (fc[a] >= 0) {
                pr[np].col = fc[a];
                pr[np++].row = row;
            } else {
                int k = x->torn[a];
                for (int j = 0; j < x->dn[k]; j++) {
                    pr[np].col = r->dcol[k * K + j];
                    pr[np++].row = row;
                }
            }
        }
    vtm__pairs_sort(pr, np);
    colptr = vtm__alloc(sizeof(long) * (size_t)(nf + 1));
    rowind = vtm__alloc(sizeof(long) * (size_t)(np ? np : 1));
    if (!colptr || !rowind)
        goto out;
    long nz = 0;
    for (long k = 0; k < np; k++) {
        if (k && pr[k].col == pr[k - 1].col && pr[k].row == pr[k - 1].row)
            continue;
        rowind[nz++] = pr[k].row;
        colptr[pr[k].col + 1]++;
    }
    for (int c = 0; c < nf; c++)
        colptr[c + 1] += colptr[c];
    /* the programme, over the full entries */
    long nB = 0, nC = 0, nTT = 0, nI = 0;
    for (int pass = 0; pass < 2; pass++) {
        if (pass == 1) {
            if (!GROW(r->B_e, nB) || !GROW(r->B_t, nB) || !GROW(r->B_pos, (size_t)nB * K) ||
                !GROW(r->C_e, nC) || !GROW(r->C_k, nC) || !GROW(r->C_j, nC) || !GROW(r->C_g, nC) ||
                !GROW(r->TT_e, nTT) || !GROW(r->TT_l, nTT) || !GROW(r->TT_map, (size_t)nTT * K) ||
                !GROW(r->ign_e, nI))
                goto out;
            /* TT entries grouped by their row's pair: counts to offsets */
            long acc = 0;
            for (int k = 0; k <= nt; k++) {
                long c = k < nt ? r->tt_ptr[k] : 0;
                r->tt_ptr[k] = acc;
                acc += c;
            }
            nB = nC = nI = 0;
        } else {
            for (int k = 0; k <= nt; k++)
                r->tt_ptr[k] = 0;
        }
        for (int u = 0; u < s->n; u++)
            for (long e = s->colptr[u]; e < s->colptr[u + 1]; e++) {
                int ai = r->row[s->rowind[e]];
                int a = r->col[u];
                if (ai < 0) {
                    if (pass)
                        r->pos[e] = -1;
                    continue;
                }
                int kr = x->trow[ai], kc = x->torn[a];
                if (kr < 0 && kc < 0) {
                    if (pass)
                        r->pos[e] = find_entry(colptr, rowind, fc[a], fr[ai]);
                    continue;
                }
                if (pass)
                    r->pos[e] = -1;
                if (kr < 0) { /* kept row, torn column: the fill */
                    if (pass) {
                        r->B_e[nB] = e;
                        r->B_t[nB] = kc;
                        for (int j = 0; j < K; j++)
                            r->B_pos[nB * K + j] =
                                j < x->dn[kc] ? find_entry(colptr, rowind, r->dcol[kc * K + j], fr[ai])
                                              : -1;
                    }
                    nB++;
                } else if (kc < 0) { /* torn row, kept column: J_tr where it is one of D */
                    int j = -1;
                    for (int q = 0; q < x->dn[kr]; q++)
                        if (x->dA[kr * K + q] == a)
                            j = q;
                    if (j < 0) {
                        if (pass)
                            r->ign_e[nI] = e;
                        nI++;
                    } else {
                        if (pass) {
                            r->C_e[nC] = e;
                            r->C_k[nC] = kr;
                            r->C_j[nC] = j;
                            r->C_g[nC] = r->sign[u];
                        }
                        nC++;
                    }
                } else if (kc == kr) {
                    if (pass)
                        r->t_diag[kr] = e;
                } else if (kc < kr) { /* an earlier pair's pressure */
                    if (pass) {
                        long t = r->tt_ptr[kr]++;
                        r->TT_e[t] = e;
                        r->TT_l[t] = kc;
                        for (int j = 0; j < K; j++) {
                            int m = -1;
                            for (int q = 0; j < x->dn[kc] && q < x->dn[kr]; q++)
                                if (x->dA[kr * K + q] == x->dA[kc * K + j])
                                    m = q;
                            r->TT_map[t * K + j] = m;
                        }
                    } else {
                        r->tt_ptr[kr]++;
                    }
                    nTT += !pass;
                } else {
                    if (pass)
                        r->ign_e[nI] = e;
                    nI++;
                }
            }
        if (pass) { /* tt_ptr[k] now ends row k: shift back to starts */
            for (int k = nt; k > 0; k--)
                r->tt_ptr[k] = r->tt_ptr[k - 1];
            r->tt_ptr[0] = 0;
        }
    }
    r->nB = nB;
    r->nC = nC;
    r->nign = nI;
    /* renumber */
    for (int k = 0; k < s->n; k++) {
        int a = r->col[k];
        r->t_of_u[k] = x->torn[a];
        if (x->torn[a] >= 0) {
            r->col[k] = 0;
            r->sign[k] = 0;
        } else {
            r->col[k] = fc[a];
        }
    }
    for (int a = 0; a < na; a++)
        if (fc[a] >= 0)
            r->rep[fc[a]] = r->rep[a];
    for (int i = 0; i < s->neq; i++)
        if (r->row[i] >= 0)
            r->row[i] = fr[r->row[i]];
    for (int i = 0; i < neqa; i++)
        if (fr[i] >= 0)
            r->eq[fr[i]] = r->eq[i];
    free(r->colptr);
    free(r->rowind);
    r->colptr = colptr;
    r->rowind = rowind;
    colptr = rowind = NULL;
    r->nnz = nz;
    r->n = nf;
    r->neq = nfr;
    rc = 0;
out:
    free(fc);
    free(fr);
    free(pr);
    free(colptr);
    free(rowind);
    return rc;
#undef GROW
}

/* Tear what can be torn on top of the aliases. 0 (perhaps nothing), -1: out of memory. */
static int tear(vtm_sim *s, vtm__reduce *r)
{
    tear_ctx x;
    memset(&x, 0, sizeof x);
    x.na = r->n;
    x.neqa = r->neq;
    x.nnza = r->nnz;
    int na = x.na, neqa = x.neqa, rc = -1;
    long nnza = x.nnza;
    size_t nc = (size_t)(s->ncomps ? s->ncomps : 1);
    x.rptr = vtm__alloc(sizeof(long) * (size_t)(neqa + 1));
    x.rent = vtm__alloc(sizeof(long) * (size_t)(nnza ? nnza : 1));
    x.acol = vtm__alloc(sizeof(int) * (size_t)(nnza ? nnza : 1));
    x.alive = vtm__alloc((size_t)(nnza ? nnza : 1));
    x.avar = vtm__alloc((size_t)(nnza ? nnza : 1));
    x.ayp = vtm__alloc((size_t)(nnza ? nnza : 1));
    x.aval = vtm__alloc(sizeof(double) * (size_t)(nnza ? nnza : 1));
    x.pnode = vtm__alloc(sizeof(int) * (size_t)na);
    x.pacc = vtm__alloc((size_t)na);
    x.flow = vtm__alloc((size_t)na);
    x.tnode = vtm__alloc(sizeof(int) * (size_t)na);
    x.rowbr = vtm__alloc(sizeof(int) * (size_t)(neqa ? neqa : 1));
    x.torn = vtm__alloc(sizeof(int) * (size_t)na);
    x.trow = vtm__alloc(sizeof(int) * (size_t)(neqa ? neqa : 1));
    x.skip = vtm__alloc((size_t)(neqa ? neqa : 1));
    x.ok_comp = vtm__alloc(nc);
    x.used_comp = vtm__alloc(nc);
    x.t_row = vtm__alloc(sizeof(int) * (size_t)(na ? na : 1));
    x.t_col = vtm__alloc(sizeof(int) * (size_t)(na ? na : 1));
    x.dn = vtm__alloc(sizeof(int) * (size_t)(na ? na : 1));
    x.dA = vtm__alloc(sizeof(int) * (size_t)(na ? na : 1) * TEAR_DEPS);
    double *yr = vtm__alloc(sizeof(double) * (size_t)(na ? na : 1));
    double *ypr = vtm__alloc(sizeof(double) * (size_t)(na ? na : 1));
    if (!x.rptr || !x.rent || !x.acol || !x.alive || !x.avar || !x.ayp || !x.aval || !x.pnode || !x.pacc ||
        !x.flow || !x.tnode || !x.rowbr || !x.torn || !x.trow || !x.skip || !x.ok_comp ||
        !x.used_comp || !x.t_row || !x.t_col || !x.dn || !x.dA || !yr || !ypr)
        goto out;
    /* the pattern by rows */
    for (int a = 0; a < na; a++)
        for (long e = r->colptr[a]; e < r->colptr[a + 1]; e++) {
            x.acol[e] = a;
            x.rptr[r->rowind[e] + 1]++;
        }
    for (int i = 0; i < neqa; i++)
        x.rptr[i + 1] += x.rptr[i];
    {
        long *fill = vtm__alloc(sizeof(long) * (size_t)(neqa + 1));
        if (!fill)
            goto out;
        memcpy(fill, x.rptr, sizeof(long) * (size_t)(neqa + 1));
        for (long e = 0; e < nnza; e++)
            x.rent[fill[r->rowind[e]]++] = e;
        free(fill);
    }
    /* what each unknown and equation is */
    for (int a = 0; a < na; a++)
        x.pnode[a] = x.tnode[a] = -1;
    for (int i = 0; i < neqa; i++)
        x.rowbr[i] = -1;
    int ncand = 0;
    for (int i = 0; i < s->nnodes; i++) {
        const vtm_node *nd = s->nodes[i];
        if (nd->def.kind != VTM_NODE_FLUID || nd->def.external)
            continue;
        if (nd->def.T >= 0 && nd->def.T < s->n)
            x.tnode[r->col[nd->def.T]] = i;
        if (!nd->def.medium || nd->def.medium->kind != VTM_LIQUID || nd->def.p < 0 ||
            nd->def.p >= s->n || s->udiff[nd->def.p])
            continue;
        int a = r->col[nd->def.p];
        if (r->rep[a] == nd->def.p && x.tnode[a] < 0) {
            x.pnode[a] = i;
            ncand++;
        }
    }
    for (int b = 0; b < s->nbranches; b++) {
        const vtm_branch *br = s->branches[b];
        if (br->m >= 0 && br->m < s->n && !s->udiff[br->m] && x.pnode[r->col[br->m]] < 0)
            x.flow[r->col[br->m]] = 1;
        if (br->eq >= 0 && br->eq < s->neq && r->row[br->eq] >= 0)
            x.rowbr[r->row[br->eq]] = b;
    }
    if (ncand == 0) {
        rc = 0;
        goto out;
    }
    for (int i = 0; i < s->ncomps; i++)
        x.ok_comp[i] = 1;
    if (probe(s, &x)) {
        rc = 0; /* a probe failed: nothing torn */
        goto out;
    }
    for (int pass = 0; pass < 4; pass++) {
        if (select_pairs(s, &x))
            goto out;
        if (x.nt == 0)
            break;
        /* every torn equation at zero at the initial state: its component
         * alone writes it (a term another one adds would be lost) */
        r->nt = x.nt;
        r->dmax = TEAR_DEPS;
        free(r->t_law); /* the trial goes through the components */
        r->t_law = NULL;
        int ok = 1;
        for (int k = 0; k < x.nt; k++)
            ok &= s->ewriter[r->eq[x.t_row[k]]] >= 0;
        if (!ok)
            break;
        int *teq = vtm__alloc(sizeof(int) * (size_t)x.nt), *tu = vtm__alloc(sizeof(int) * (size_t)x.nt);
        int *tcomp = vtm__alloc(sizeof(int) * (size_t)x.nt);
        double *tcoef = vtm__alloc(sizeof(double) * (size_t)x.nt), *tval = vtm__alloc(sizeof(double) * (size_t)x.nt);
        char *owns = vtm__alloc(nc);
        double *Fs = vtm__alloc(sizeof(double) * (size_t)(s->neq ? s->neq : 1));
        if (!teq || !tu || !tcomp || !tcoef || !tval || !owns || !Fs) {
            free(teq), free(tu), free(tcomp), free(tcoef), free(tval), free(owns), free(Fs);
            goto out;
        }
        for (int k = 0; k < x.nt; k++) {
            teq[k] = r->eq[x.t_row[k]];
            tu[k] = r->rep[x.t_col[k]];
            tcomp[k] = s->ewriter[teq[k]];
            owns[tcomp[k]] = 1;
            tval[k] = s->y0[tu[k]];
            long kp = find_entry(r->colptr, r->rowind, x.t_col[k], x.t_row[k]);
            tcoef[k] = kp >= 0 ? x.aval[kp] : 1;
        }
        r->t_eq = teq, r->t_u = tu, r->t_comp = tcomp, r->t_coef = tcoef, r->t_val = tval;
        r->Fs = Fs;
        vtm__reduce_compress(s, s->y0, yr);
        vtm__reduce_compress(s, s->yp0, ypr);
        expand(s, yr, ypr, r->y, r->yp);
        vtm_eval ev;
        vtm__eval_begin(s, &ev, VTM__EV_RESIDUAL, s->model->start, r->y, r->yp);
        memset(r->F, 0, sizeof(double) * (size_t)s->neq);
        chain(s, &ev, r->y, r->yp, r->F, NULL, 0);
        for (int i = 0; i < s->ncomps; i++)
            if (!owns[i]) {
                ev.comp = &s->comps[i];
                ev.comp->type->residual(ev.comp, &ev);
            }
        int erc = vtm__eval_finish(s, &ev);
        int more = 0;
        for (int k = 0; k < x.nt; k++)
            if (erc < 0 || r->F[teq[k]] != 0) {
                x.skip[x.t_row[k]] = 1;
                more = 1;
            }
        free(teq), free(tu), free(tcomp), free(tcoef), free(tval), free(owns), free(Fs);
        r->t_eq = r->t_u = r->t_comp = NULL;
        r->t_coef = r->t_val = r->Fs = NULL;
        r->nt = 0;
        if (erc < 0) {
            s->ctx->code = VTM_OK;
            x.nt = 0;
            break;
        }
        if (!more)
            break;
        if (pass == 3)
            x.nt = 0; /* give up: no torn pairs */
    }
    r->nt = 0;
    if (x.nt > 0 && finalize(s, r, &x))
        goto out;
    rc = 0;
out:
    free(x.rptr), free(x.rent), free(x.acol), free(x.alive), free(x.avar), free(x.ayp);
    free(x.aval), free(x.pnode), free(x.pacc), free(x.flow), free(x.tnode), free(x.rowbr), free(x.torn);
    free(x.trow), free(x.skip), free(x.ok_comp), free(x.used_comp), free(x.t_row), free(x.t_col);
    free(x.dn), free(x.dA), free(yr), free(ypr);
    return rc;
}

/* Is reduction asked for? (the model's key; VTM_REDUCE=0 in the environment turns it off) */
int vtm__reduce_wanted(const vtm_sim *s)
{
    const char *e = getenv("VTM_REDUCE");
    if (e && !strcmp(e, "0"))
        return 0;
    return s->model->reduce != 0;
}

vtm_status vtm__reduce_find(vtm_sim *s)
{
    vtm__reduce_free(s);
    if (s->n == 0 || s->nbranches == 0)
        return VTM_OK;
    vtm__reduce *r = vtm__alloc(sizeof *r);
    char *skip = vtm__alloc((size_t)(s->nnodes ? s->nnodes : 1));
    if (!r || !skip) {
        free(r);
        free(skip);
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    s->red = r;
    size_t n = (size_t)s->n, neq = (size_t)s->neq;
    r->col = vtm__alloc(sizeof(int) * n);
    r->sign = vtm__alloc(n);
    r->rep = vtm__alloc(sizeof(int) * n);
    r->row = vtm__alloc(sizeof(int) * neq);
    r->eq = vtm__alloc(sizeof(int) * neq);
    r->pos = vtm__alloc(sizeof(long) * (size_t)(s->nnz ? s->nnz : 1));
    r->y = vtm__alloc(sizeof(double) * n);
    r->yp = vtm__alloc(sizeof(double) * n);
    r->F = vtm__alloc(sizeof(double) * neq);
    r->yv = vtm__alloc(sizeof(double) * n);
    r->ypv = vtm__alloc(sizeof(double) * n);
    r->J = vtm__alloc(sizeof(double) * (size_t)(s->nnz ? s->nnz : 1));
    double *yr = vtm__alloc(sizeof(double) * n), *ypr = vtm__alloc(sizeof(double) * n);
    vtm_status st = VTM_OK;
    int gave_up = 0;
    if (!r->col || !r->sign || !r->rep || !r->row || !r->eq || !r->pos || !r->y || !r->yp ||
        !r->yv || !r->ypv || !r->F || !r->J || !yr || !ypr) {
        st = vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto out;
    }
    for (int pass = 0; pass < 4; pass++) {
        if (classes(s, r, skip)) {
            st = vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
            goto out;
        }
        if (r->ndropped == 0)
            break;
        /* every dropped row is zero at the reduced initial state */
        vtm__reduce_compress(s, s->y0, yr);
        vtm__reduce_compress(s, s->yp0, ypr);
        expand(s, yr, ypr, r->y, r->yp);
        if (vtm__residual(s, s->model->start, r->y, r->yp, r->F) < 0) {
            st = s->ctx->code ? s->ctx->code : VTM_ESOLVER;
            goto out;
        }
        int more = 0;
        for (int i = 0; i < s->nnodes; i++) {
            int eq = s->nodes[i]->flow_mass_eq;
            if (eq >= 0 && r->row[eq] < 0 && r->F[eq] != 0) {
                skip[i] = 1;
                more = 1;
            }
        }
        if (!more)
            break;
        if (pass == 3) { /* give up: the full system */
            r->ndropped = 0;
            gave_up = 1;
            break;
        }
    }
    if (r->ndropped > 0 && r->n != r->neq) {
        st = vtm__fail(s->ctx, VTM_EINTERNAL, NULL,
                       "reduction: %d unknowns but %d equations after aliasing", r->n, r->neq);
        goto out;
    }
    /* the torn pressures, on the aliases (kept apart for sensitivities) */
    if (!gave_up && r->ndropped > 0 && !(r->alias = alias_copy(s, r))) {
        st = vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto out;
    }
    if (!gave_up && tear(s, r)) {
        st = vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto out;
    }
    if (r->nt == 0 && r->alias) { /* nothing torn: the copy is the same */
        free_red(r->alias);
        r->alias = NULL;
    }
    if ((r->ndropped > 0 || r->nt > 0) && expand_lists(s, r)) {
        st = vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto out;
    }
    if (r->ndropped > 0 || r->nt > 0) {
        /* the reduced pattern keeps the full structural rank */
        long *match = vtm__alloc(sizeof(long) * (size_t)r->n);
        long *work = vtm__alloc(sizeof(long) * (size_t)(5 * r->n));
        double flops = 0;
        long rank = match && work ? btf_l_maxtrans(r->n, r->n, r->colptr, r->rowind, 0.0, &flops,
                                                   match, work)
                                  : -1;
        free(match);
        free(work);
        if (rank != r->n) {
            st = rank < 0 ? vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory")
                          : vtm__fail(s->ctx, VTM_EINTERNAL, NULL,
                                      "reduction: structural rank %ld of %d", rank, r->n);
            goto out;
        }
    }
out:
    free(yr);
    free(ypr);
    free(skip);
    if (st || (r->ndropped == 0 && r->nt == 0))
        vtm__reduce_free(s);
    return st;
}

int vtm__reduce_active(const vtm_sim *s) { return s && s->red && s->red->active; }

/* sens.c integrates the parameter sensitivities on the reduced vector when the
 * map from it to the full one is y[k] = sign[k] y_r[col[k]], sign +-1 for
 * every unknown: linear and independent of the parameters, so the same map
 * expands a sensitivity, the dropped rows' sensitivity residuals vanish with
 * them, and the folded Jacobian is its Jacobian. Aliases alone are; an
 * unknown computed from the reduced ones instead (sign 0: a pressure along a
 * chain) would need its own tangent, so then the sensitivities solve the full
 * system. */
int vtm__reduce_sens_linear(const vtm_sim *s)
{
    if (!s || !s->red)
        return 0;
    for (int k = 0; k < s->n; k++)
        if (s->red->sign[k] != 1 && s->red->sign[k] != -1)
            return 0;
    return 1;
}

void vtm__reduce_write(vtm_sim *s, FILE *f, int most)
{
    vtm__reduce *r = s->red;
    if (!r) {
        fprintf(f, "reduced: nothing (no two flows in series through a volume); %d unknowns\n",
                s->n);
        return;
    }
    /* classes by representative */
    int *cnt = vtm__alloc(sizeof(int) * (size_t)r->n);
    if (!cnt)
        return;
    for (int k = 0; k < s->n; k++)
        cnt[r->col[k]] += r->sign[k] != 0;
    int ncls = 0, inclass = 0;
    for (int i = 0; i < r->n; i++)
        if (cnt[i] > 1) {
            ncls++;
            inclass += cnt[i];
        }
    fprintf(f, "reduced: %d flow unknowns aliased to %d (%d mass equation%s dropped); %d -> %d "
               "unknowns%s\n",
            inclass, ncls, r->ndropped, r->ndropped == 1 ? "" : "s", s->n, s->n - r->naliased,
            vtm__reduce_wanted(s) ? "" : " (turned off for solving)");
    int shown = 0;
    for (int i = 0; i < r->n && shown < most; i++) {
        if (cnt[i] < 2)
            continue;
        shown++;
        fprintf(f, "  %s:", s->uname[r->rep[i]]);
        int listed = 0;
        for (int k = 0; k < s->n; k++)
            if (r->col[k] == i && r->sign[k] && k != r->rep[i]) {
                if (listed < 4)
                    fprintf(f, " %s%s", r->sign[k] < 0 ? "-" : "", s->uname[k]);
                listed++;
            }
        if (listed > 4)
            fprintf(f, " and %d more", listed - 4);
        fputc('\n', f);
    }
    if (ncls > shown)
        fprintf(f, "  and %d more classes\n", ncls - shown);
    if (r->nt > 0) {
        fprintf(f, "torn: %d pressure%s computed along chains (%d equation%s dropped); %d -> %d "
                   "unknowns\n",
                r->nt, r->nt == 1 ? "" : "s", r->nt, r->nt == 1 ? "" : "s", s->n - r->naliased,
                r->n);
        fprintf(f, "  ");
        for (int k = 0; k < r->nt && k < 4; k++)
            fprintf(f, "%s%s from %s", k ? ", " : "", s->uname[r->t_u[k]], s->ename[r->t_eq[k]]);
        if (r->nt > 4)
            fprintf(f, " and %d more", r->nt - 4);
        fputc('\n', f);
    }
    int kept = 0;
    for (int i = 0; i < s->nnodes; i++) {
        const vtm_node *nd = s->nodes[i];
        if (nd->def.kind == VTM_NODE_FLUID && !nd->def.external && nd->def.medium &&
            nd->def.medium->kind == VTM_LIQUID && nd->def.p >= 0 && nd->def.p < s->n &&
            r->sign[nd->def.p] != 0) {
            if (kept < 4)
                fprintf(f, "%s%s", kept ? ", " : "  liquid pressures kept as unknowns: ",
                        s->uname[nd->def.p]);
            kept++;
        }
    }
    if (kept > 4)
        fprintf(f, " and %d more", kept - 4);
    if (kept)
        fputc('\n', f);
    free(cnt);
}
