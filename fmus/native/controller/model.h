/* Native controller: the MPC of fmus/controller/controller_core.py, its condensed QP
 * solved by the same active-set method (active_set.c). */
#ifndef MIL_CONTROLLER_MODEL_H
#define MIL_CONTROLLER_MODEL_H

#include "qp_layout.h" /* generated from controller_core */

/* Everything a solve depends on besides the inputs and parameters (copied with the FMU
 * state): the warm start and the sample clock. */
typedef struct {
    double y[NROW];            /* the rows' multipliers (warm start) */
    unsigned char free[NROW];  /* the active set's free rows (warm start) */
    double u_prev;
    int started, last_status, last_fallback;
    double clock_s, next_sample_s, solved_at_s;
    double tunable[3];  /* v_set_mps, time_gap_s, standstill_m last seen */
} ModelState;

struct Condensed;
/* Derived data, a function of the parameters and the mode alone (not part of a state):
 * the condensed QP of each target mode, rebuilt when its key differs. */
typedef struct {
    double key[2][32];  /* the parameters and use_ref each QP was built for */
    int valid[2];
    struct Condensed *qp[2]; /* [has_target] */
} ModelConst;

#endif
