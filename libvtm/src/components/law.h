/*
 * law.h -- the resistance laws' data and their quadratic formula, shared by
 * the built-in flow elements (comp.h, law.c) and the host (reduce.c's chain
 * pass evaluates a declared law element's residual itself: vtm__law_element);
 * and a volume's energy term, which the host's residual pass adds itself
 * likewise (vtm__energy_leaf). Only <math.h>: no host or plugin types.
 */
#ifndef VTM_LAW_H
#define VTM_LAW_H

#include <math.h>

#define VTM_Q_SMALL 1e-5 /* [m^3/s] (0.6 L/min) */
#define VTM_M_SMALL 1e-3 /* [kg/s] */

typedef struct vtm__law {
    int power;      /* 0: quadratic in q; 1: power law in m (or volume-mass, vq) */
    int vq;         /* with power: dp = c q |m|^e, q = m / rho_up (seed 000 eq. 3) */
    double c2, c1;  /* [Pa*s^2/m^6], [Pa*s/m^3] */
    double c, e;    /* [Pa/(kg/s)^e], [1] */
    double flow_scale; /* [1] regularisation width as a multiple of d (0: 1) */
} vtm__law;

/* A capacity element's Jacobian (vtm__capacity_element): a liquid volume of
 * constant properties whose heat is a constant and which is no reference
 * adds, in a Jacobian without sensitivities, the one entry
 *     dF[eq]/du = rho V dcp/dT u' + cj (rho V cp + C_wall),   dcp/dT = 0,
 * and nothing else (its heat's gradient is empty). The numbers are read where
 * these point at each Jacobian. */
typedef struct vtm__cap {
    int eq, u;
    const double *rho, *cp, *V, *C_wall;
} vtm__cap;
/* A component's residual that is one term into its own equation,
 *     e = C y'[T] - *heat,  F[eq] += e  where y[T] > 0 and e is finite
 * (else its residual, which says why): a liquid volume of constant
 * properties with a constant heat (volume.c's leaf case). */
typedef struct vtm__leaf {
    int T, eq;           /* y index, equation */
    double C;            /* [J/K] */
    const double *heat;  /* [W] where the constant heat keeps its value */
} vtm__leaf;

/* Regularised x |x|^(e-1) and its derivative (dfdx may be NULL). Inline: with
 * e = 2 and no derivative it is x sqrt(x^2 + d^2), no call. */
static inline double vtm__reg_at(double x, double e, double d, double *dfdx)
{
    double s = x * x + d * d;
    if (e == 2.0) {
        double r = sqrt(s);
        if (dfdx)
            *dfdx = (2 * x * x + d * d) / r;
        return x * r;
    }
    double base = pow(s, 0.5 * (e - 3));
    if (dfdx)
        *dfdx = base * (e * x * x + d * d);
    return x * base * s;
}
/* The quadratic law's dp = c2 |q| q + c1 q at volume flow q [m^3/s], regularised
 * at VTM_Q_SMALL reg (reg with the law's flow_scale applied); *dfdq (may be NULL)
 * the derivative of the regularised |q| q. */
static inline double vtm__law_quadratic(const vtm__law *law, double q, double reg, double *dfdq)
{
    return law->c2 * vtm__reg_at(q, 2.0, VTM_Q_SMALL * reg, dfdq) + law->c1 * q;
}
#endif
