/* Native scenario replay: recorded trajectories as FMU outputs (fmus/native/replay.py). */
#ifndef MIL_REPLAY_MODEL_H
#define MIL_REPLAY_MODEL_H

typedef struct {
    int unused;
} ModelState; /* the outputs follow the time alone */

typedef struct {
    unsigned long long n_rows, n_cols;
    double step_s;
    double *data; /* column-major: column of value reference vr = data + vr * n_rows */
} ModelConst;

#endif
