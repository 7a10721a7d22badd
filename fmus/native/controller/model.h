/* Native controller: the MPC of fmus/controller/controller_core.py with an embedded OSQP. */
#ifndef MIL_CONTROLLER_MODEL_H
#define MIL_CONTROLLER_MODEL_H

#include "qp_layout.h" /* generated from controller_core */

/* Everything a solve depends on besides the inputs (the MPC's "params" and mode): the
 * solver workspace is rebuilt from it whenever it differs from what is loaded. */
typedef struct {
    double values[32]; /* QP-shaping parameters, see qp_params() */
    int has_target, use_ref;
    double rho;        /* OSQP's (adapted) step size */
} SolverConfig;

typedef struct {
    double z[NZ], lam_x[NZ], lam_a[NCON]; /* warm start: last solution and multipliers */
    double u_prev;
    int started, last_status, last_fallback;
    double clock_s, next_sample_s, solved_at_s;
    double tunable[3];  /* v_set_mps, time_gap_s, standstill_m the QP was built with */
    double rho;         /* OSQP step size after the last solve */
    double ad[N_STATES][N_STATES + 1]; /* [Ad | Bd] at ts_s */
} ModelState;

typedef struct {
    int unused;
} ModelConst;

#endif
