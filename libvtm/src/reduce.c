/*
 * reduce.c -- structural reduction at build time: alias elimination of series
 * flows.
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
 * Off: `simulation: {reduce: false}` or VTM_REDUCE=0 in the environment
 * (docs/guide.md). Sensitivities go through it (sens.c) while the map is
 * linear (vtm__reduce_sens_linear).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <btf.h>

#include "internal.h"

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

void vtm__reduce_free(vtm_sim *s)
{
    vtm__reduce *r = s ? s->red : NULL;
    if (!r)
        return;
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
    free(r->wscale);
    free(r->ypv);
    free(r);
    s->red = NULL;
}

static int pair_cmp(const void *a, const void *b)
{
    const vtm__pair *x = a, *y = b;
    if (x->col != y->col)
        return x->col < y->col ? -1 : 1;
    return x->row < y->row ? -1 : x->row > y->row;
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
    qsort(pr, (size_t)np, sizeof *pr, pair_cmp);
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

void vtm__reduce_expand(const vtm_sim *s, const double *yr, double *y)
{
    const vtm__reduce *r = s->red;
    const signed char *sg = r->sign;
    const int *col = r->col;
    for (int k = 0, n = s->n; k < n; k++)
        y[k] = sg[k] * yr[col[k]];
}

void vtm__reduce_compress(const vtm_sim *s, const double *y, double *yr)
{
    const vtm__reduce *r = s->red;
    for (int i = 0; i < r->n; i++)
        yr[i] = y[r->rep[i]];
}

void vtm__reduce_fold(const vtm_sim *s, const double *J, double *Jr)
{
    const vtm__reduce *r = s->red;
    memset(Jr, 0, sizeof(double) * (size_t)r->nnz);
    for (int u = 0; u < s->n; u++) {
        double g = r->sign[u];
        for (long k = s->colptr[u]; k < s->colptr[u + 1]; k++)
            if (r->pos[k] >= 0)
                Jr[r->pos[k]] += g * J[k];
    }
}

int vtm__reduce_residual(vtm_sim *s, double t, const double *yr, const double *ypr, double *Fr)
{
    vtm__reduce *r = s->red;
    vtm__reduce_expand(s, yr, r->y);
    vtm__reduce_expand(s, ypr, r->yp);
    int rc = vtm__residual(s, t, r->y, r->yp, r->F);
    for (int i = 0; i < r->neq; i++)
        Fr[i] = r->F[r->eq[i]];
    return rc;
}

int vtm__reduce_jacobian(vtm_sim *s, double t, const double *yr, const double *ypr, double cj,
                         double *Jr)
{
    vtm__reduce *r = s->red;
    vtm__reduce_expand(s, yr, r->y);
    vtm__reduce_expand(s, ypr, r->yp);
    int rc = vtm__jacobian(s, t, r->y, r->yp, cj, r->J);
    if (rc == 0)
        vtm__reduce_fold(s, r->J, Jr);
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
    r->wscale = vtm__alloc(sizeof(double) * n);
    r->ypv = vtm__alloc(sizeof(double) * n);
    r->J = vtm__alloc(sizeof(double) * (size_t)(s->nnz ? s->nnz : 1));
    double *yr = vtm__alloc(sizeof(double) * n), *ypr = vtm__alloc(sizeof(double) * n);
    vtm_status st = VTM_OK;
    if (!r->col || !r->sign || !r->rep || !r->row || !r->eq || !r->pos || !r->y || !r->yp ||
        !r->yv || !r->ypv || !r->wscale || !r->F || !r->J || !yr || !ypr) {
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
        vtm__reduce_expand(s, yr, r->y);
        vtm__reduce_expand(s, ypr, r->yp);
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
            break;
        }
    }
    /* error weights: a class of c unknowns weighs c times (solve.c) */
    for (int i = 0; i < r->n; i++)
        r->wscale[i] = 0;
    for (int k = 0; k < s->n; k++)
        r->wscale[r->col[k]] += 1;
    for (int i = 0; i < r->n; i++)
        r->wscale[i] = sqrt(r->wscale[i] * r->n / s->n);
    if (r->ndropped > 0 && r->n != r->neq) {
        st = vtm__fail(s->ctx, VTM_EINTERNAL, NULL,
                       "reduction: %d unknowns but %d equations after aliasing", r->n, r->neq);
        goto out;
    }
    if (r->ndropped > 0) {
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
    if (st || r->ndropped == 0)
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
        cnt[r->col[k]]++;
    int ncls = 0, inclass = 0;
    for (int i = 0; i < r->n; i++)
        if (cnt[i] > 1) {
            ncls++;
            inclass += cnt[i];
        }
    fprintf(f, "reduced: %d flow unknowns aliased to %d (%d mass equation%s dropped); %d -> %d "
               "unknowns%s\n",
            inclass, ncls, r->ndropped, r->ndropped == 1 ? "" : "s", s->n, r->n,
            vtm__reduce_wanted(s) ? "" : " (turned off for solving)");
    int shown = 0;
    for (int i = 0; i < r->n && shown < most; i++) {
        if (cnt[i] < 2)
            continue;
        shown++;
        fprintf(f, "  %s:", s->uname[r->rep[i]]);
        int listed = 0;
        for (int k = 0; k < s->n; k++)
            if (r->col[k] == i && k != r->rep[i]) {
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
    free(cnt);
}
