/* The MPC's condensed QP for the native controller (qp_data.c), as controller_qp builds it. */
#ifndef MIL_CONTROLLER_QP_DATA_H
#define MIL_CONTROLLER_QP_DATA_H

#include "qp_layout.h" /* generated from controller_core */

/* The controller's parameters, in the order of its FMU variables (see params_of). */
typedef struct {
    double ts, tau, time_gap, standstill, safe_tg, safe_ss, a_min, a_max, jerk, v_set;
    double w_gap, w_v_rel, w_speed, w_accel, w_jerk, w_ref, w_slack_safety, w_slack_speed;
    double eps_abs, eps_rel, max_iter, sample_period, max_spacing_error;
} Params;

/* controller_qp.Condensed: min 0.5 u'Hu + g'u, rows a u <= b (+ slack on soft rows) with
 * g = g0 + g_x0 x0 + g_u_prev u_prev + g_ref a_ref, b = b0 + b_x0 x0; row-major arrays. */
typedef struct Condensed {
    double h[HORIZON * HORIZON], h_chol[HORIZON * HORIZON];
    double g0[HORIZON], g_x0[HORIZON * N_STATES], g_u_prev[HORIZON];
    double g_ref[HORIZON * HORIZON];
    double a[NROW * HORIZON], b0[NROW], b_x0[NROW * N_STATES], y_ub[NROW];
    unsigned char present[NROW];
    double k[NROW * HORIZON]; /* A H^-1 */
    double phi[HORIZON * N_STATES * N_STATES], gamma[HORIZON * N_STATES * HORIZON];
} Condensed;

/* Exact zero-order-hold discretisation: ad[i][0..3] = Ad, ad[i][4] = Bd. */
void discretize(double tau, double ts, double ad[N_STATES][N_STATES + 1]);
/* The condensed QP of a mode; 0 if H is not positive definite. */
int condense(const Params *p, int has_target, int use_ref, Condensed *c);
/* (L L')^-1 rhs for the lower factor L (HORIZON x HORIZON). */
void cholesky_solve(const double *l, const double *rhs, double *x);

#endif
