/* Native scenario replay model: every output is a column of resources/trajectory.bin,
 * sampled at step_s; a Real is interpolated linearly between samples, a Boolean holds the
 * sample at or before the time; both hold the last sample after the end. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "mil_fmi2.h"

#define TRAJECTORY_FILE "trajectory.bin"
#define TRAJECTORY_MAGIC 0x4D494C52u /* "MILR" */

fmi2Status model_instantiate(Instance *inst) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", inst->resources_dir, TRAJECTORY_FILE);
    FILE *f = fopen(path, "rb");
    if (!f) return mil_fail(inst, fmi2Error, "replay trajectory missing: %s", path);
    uint64_t head[3];
    double step_s;
    ModelConst *k = calloc(1, sizeof *k);
    int ok = k && fread(head, sizeof head[0], 3, f) == 3 && head[0] == TRAJECTORY_MAGIC &&
             fread(&step_s, sizeof step_s, 1, f) == 1 && head[2] == (uint64_t)NV &&
             head[1] > 0 && step_s > 0;
    if (ok) {
        k->n_rows = head[1], k->n_cols = head[2], k->step_s = step_s;
        k->data = malloc(sizeof(double) * k->n_rows * k->n_cols);
        ok = k->data && fread(k->data, sizeof(double), k->n_rows * k->n_cols, f) ==
                            k->n_rows * k->n_cols;
    }
    fclose(f);
    if (!ok) {
        if (k) free(k->data);
        free(k);
        return mil_fail(inst, fmi2Error, "%s: not a trajectory of this FMU (%d columns)", path,
                        NV);
    }
    inst->k = k;
    return fmi2OK;
}

void model_free(Instance *inst) {
    if (inst->k) free(inst->k->data);
    free(inst->k);
    inst->k = NULL;
}

fmi2Status model_exit_initialization(Instance *inst) {
    (void)inst;
    return fmi2OK;
}

fmi2Status model_update_outputs(Instance *inst) {
    const ModelConst *k = inst->k;
    double x = inst->d.time_s / k->step_s, last = (double)(k->n_rows - 1);
    /* a time within 1e-9 of a sample is that sample (sums of floating-point steps) */
    double nearest = floor(x + 0.5);
    if (fabs(x - nearest) < 1e-9) x = nearest;
    x = fmin(fmax(x, 0.0), last);
    size_t i0 = (size_t)floor(x), i1 = i0 + 1 < k->n_rows ? i0 + 1 : i0;
    double frac = x - (double)i0;
    for (int vr = 0; vr < NV; vr++) {
        const double *col = k->data + (size_t)vr * k->n_rows;
        inst->d.v[vr] = VAR_KIND[vr] == KIND_REAL && frac > 0.0
                            ? col[i0] + frac * (col[i1] - col[i0]) : col[i0];
    }
    return fmi2OK;
}

fmi2Status model_do_step(Instance *inst, double t_s, double h_s) {
    (void)inst, (void)t_s, (void)h_s; /* the frame advances the time */
    return fmi2OK;
}
