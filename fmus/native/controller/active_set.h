/* Exact solver of the MPC's condensed QP: the primal active-set method on its dual of
 * fmus/controller/controller_active_set.py, written once more in C (the same steps in the
 * same order; see that module for the method). Sizes from qp_layout.h. */
#ifndef MIL_ACTIVE_SET_H
#define MIL_ACTIVE_SET_H

#include "qp_layout.h" /* generated from controller_core: HORIZON, NROW */

/* Solve min_y 0.5 y'My + q'y, 0 <= y <= ub (M = A H^-1 A') from the warm start (y, freeset).
 * a, k: NROW x HORIZON row-major (k = A H^-1); u_free = -H^-1 g; rows with present[i] == 0
 * take no part. On return y, freeset hold the solution and its free set, u the commands,
 * slack = b - A u; returns 1 if converged, 0 if not (iteration limit, infeasible). */
int as_solve(const double *a, const double *k, const double *u_free, const double *b,
             const double *ub, const unsigned char *present, double *y,
             unsigned char *freeset, int max_iter, double *u, double *slack, int *iterations);

#endif
