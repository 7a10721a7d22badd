#define _POSIX_C_SOURCE 200809L /* clock_gettime under -std=c99 */
/* Native controller model: the C twin of MpcController (fmus/controller/controller_core.py)
 * and of its FMU wrapper (fmus/controller/controller_fmu.py): the same sample clock, the
 * same condensed QP (qp_data.c), solved by the same active-set method (active_set.c) from
 * the same warm start, the same KKT-based status and fallback. The QP's data is a function
 * of the parameters and the mode, cached per instance; the warm start is part of the FMU
 * state, so a restored state reproduces the outputs bit for bit. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "active_set.h"
#include "mil_fmi2.h"
#include "qp_data.h"

#define V(name) (inst->d.v[VR_##name])
#define N_REF 30            /* reference inputs a_ref_1..30 at k * 0.1 s */
#define REF_STEP_S 0.1

MIL_VR_FAMILY(REF_VR, VR_a_ref_ALL, N_REF);

static Params params_of(Instance *inst) {
    Params p = {V(ts_s), V(tau_s), V(time_gap_s), V(standstill_m), V(safe_time_gap_s),
                V(safe_standstill_m), V(a_min_mps2), V(a_max_mps2), V(jerk_max_mps3),
                V(v_set_mps), V(w_gap), V(w_v_rel), V(w_speed), V(w_accel), V(w_jerk),
                V(w_ref), V(w_slack_safety), V(w_slack_speed), V(eps_abs), V(eps_rel),
                V(max_iter), V(sample_period_s), V(max_spacing_error_m)};
    return p;
}

/* ---- the condensed QP of a mode, cached per instance ------------------------------------ */
static Condensed *qp_for(Instance *inst, const Params *p, int has_target, int use_ref) {
    ModelConst *c = inst->k;
    double key[32];
    memset(key, 0, sizeof key);
    memcpy(key, p, sizeof *p);
    key[31] = use_ref;
    if (!c->valid[has_target] || memcmp(key, c->key[has_target], sizeof key) != 0) {
        c->valid[has_target] = 0;
        if (!condense(p, has_target, use_ref, c->qp[has_target])) return NULL;
        memcpy(c->key[has_target], key, sizeof key);
        c->valid[has_target] = 1;
    }
    return c->qp[has_target];
}

/* ---- KKT-based status: controller_core.classify ----------------------------------------- */
static int classify(const Params *p, const Condensed *c, const double *g, const double *b,
                    const double *u, const double *y) {
    for (int i = 0; i < HORIZON; i++)
        if (!isfinite(u[i])) return STATUS_FAILED;
    for (int i = 0; i < NROW; i++)
        if (!isfinite(y[i])) return STATUS_FAILED;
    double au[NROW], at_y[HORIZON] = {0}, max_au = 0.0, max_b = 0.0;
    for (int i = 0; i < NROW; i++) {
        double s = 0.0;
        for (int j = 0; j < HORIZON; j++) s += c->a[i * HORIZON + j] * u[j];
        au[i] = s;
        for (int j = 0; j < HORIZON; j++) at_y[j] += c->a[i * HORIZON + j] * y[i];
        if (!c->present[i]) continue;
        if (y[i] < 0 || y[i] > c->y_ub[i]) return STATUS_FAILED;
        max_au = fmax(max_au, fabs(au[i]));
        max_b = fmax(max_b, fabs(b[i]));
    }
    double dual = 0.0, max_hu = 0.0, max_at = 0.0, max_g = 0.0;
    for (int r = 0; r < HORIZON; r++) {
        double hu = 0.0;
        for (int j = 0; j < HORIZON; j++) hu += c->h[r * HORIZON + j] * u[j];
        dual = fmax(dual, fabs(hu + g[r] + at_y[r]));
        max_hu = fmax(max_hu, fabs(hu));
        max_at = fmax(max_at, fabs(at_y[r]));
        max_g = fmax(max_g, fabs(g[r]));
    }
    double tol_p = 10 * (p->eps_abs + p->eps_rel * fmax(fmax(max_au, max_b), 1.0));
    double tol_d = 10 * (p->eps_abs + p->eps_rel * fmax(fmax(fmax(max_hu, max_at), max_g), 1.0));
    double mismatch = 0.0, hard_violation = 0.0;
    for (int i = 0; i < NROW; i++) {
        if (!c->present[i]) continue;
        double slack = b[i] - au[i];
        double m = y[i] <= 0.0 ? -slack : (y[i] >= c->y_ub[i] ? slack : fabs(slack));
        mismatch = fmax(mismatch, m);
        if (isinf(c->y_ub[i])) hard_violation = fmax(hard_violation, -slack);
    }
    if (mismatch <= tol_p && dual <= tol_d) return STATUS_SOLVED;
    if (hard_violation <= INACCURATE_TOL) return STATUS_INACCURATE;
    return STATUS_FAILED;
}

/* ---- one control step: MpcController.step ---------------------------------------------- */
typedef struct {
    double a_cmd, solve_time_s;
    int status, fallback;
} StepResult;

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void cold_start(ModelState *s) {
    memset(s->y, 0, sizeof s->y);
    memset(s->free, 0, sizeof s->free);
}

/* controller_core._vectors: g and b of this solve, and the first command's bounds */
static void vectors(const Params *p, const Condensed *c, const ModelState *s,
                    const double x0[N_STATES], const double *a_ref, double dt, double *g,
                    double *b, double *lo, double *hi) {
    for (int r = 0; r < HORIZON; r++) {
        double v = c->g0[r];
        double gx = 0.0;
        for (int j = 0; j < N_STATES; j++) gx += c->g_x0[r * N_STATES + j] * x0[j];
        v = v + gx + c->g_u_prev[r] * s->u_prev;
        if (a_ref) {
            double gr = 0.0;
            for (int k = 0; k < HORIZON; k++) gr += c->g_ref[r * HORIZON + k] * a_ref[k];
            v = v + gr;
        }
        g[r] = v;
    }
    for (int i = 0; i < NROW; i++) {
        double bx = 0.0;
        for (int j = 0; j < N_STATES; j++) bx += c->b_x0[i * N_STATES + j] * x0[j];
        b[i] = c->b0[i] + bx;
    }
    double du = p->jerk * dt;
    *lo = fmax(p->a_min, s->u_prev - du), *hi = fmin(p->a_max, s->u_prev + du);
    if (*lo > *hi) *lo = p->a_min, *hi = p->a_max; /* previous command outside changed limits */
    b[ROW_U_MAX] = *hi, b[ROW_U_MIN] = -*lo;
}

static fmi2Status solve(Instance *inst, const Params *p, int has_target, int use_ref,
                        const double x0[N_STATES], const double *a_ref, double dt,
                        StepResult *res) {
    ModelState *s = &inst->d.s;
    Condensed *c = qp_for(inst, p, has_target, use_ref);
    if (!c)
        return mil_fail(inst, fmi2Error, "invalid MPC parameters: the QP is not strictly "
                        "convex (need w_accel > 0 or w_jerk > 0)");
    double g[HORIZON], b[NROW], lo, hi, u_free[HORIZON], u[HORIZON], slack[NROW], y[NROW];
    unsigned char freeset[NROW];
    vectors(p, c, s, x0, a_ref, dt, g, b, &lo, &hi);
    memcpy(y, s->y, sizeof y);
    memcpy(freeset, s->free, sizeof freeset);
    double t0 = now_s();
    cholesky_solve(c->h_chol, g, u_free);
    for (int r = 0; r < HORIZON; r++) u_free[r] = -u_free[r];
    int iterations;
    as_solve(c->a, c->k, u_free, b, c->y_ub, c->present, y, freeset, (int)p->max_iter, u,
             slack, &iterations);
    res->solve_time_s = now_s() - t0;
    int status = classify(p, c, g, b, u, y);
    if (status == STATUS_FAILED) { /* maximum braking, flagged; the next solve starts cold */
        s->u_prev = p->a_min;
        cold_start(s);
        s->last_status = STATUS_FAILED, s->last_fallback = 1;
        res->a_cmd = p->a_min, res->status = STATUS_FAILED, res->fallback = 1;
        return fmi2OK;
    }
    double u0 = fmin(fmax(u[0], lo), hi);
    memcpy(s->y, y, sizeof y);
    memcpy(s->free, freeset, sizeof freeset);
    s->u_prev = u0;
    s->last_status = status, s->last_fallback = 0;
    res->a_cmd = u0, res->status = status, res->fallback = 0;
    return fmi2OK;
}

static fmi2Status mpc_step(Instance *inst, const Params *p, double dt_s, const double *a_ref,
                           StepResult *res) {
    ModelState *s = &inst->d.s;
    double period = p->sample_period > 0 ? p->sample_period : p->ts, dt = dt_s;
    if (s->started) {
        s->clock_s += dt;
        /* tolerance: the clock is a sum of floating-point steps */
        if (p->sample_period > 0 && s->clock_s < s->next_sample_s - 1e-9 * period) {
            res->a_cmd = s->u_prev, res->status = s->last_status;
            res->fallback = s->last_fallback, res->solve_time_s = 0.0;
            return fmi2OK;
        }
        dt = s->clock_s - s->solved_at_s;
    }
    s->started = 1;
    s->solved_at_s = s->clock_s;
    if (p->sample_period > 0)
        s->next_sample_s = p->sample_period *
                           (floor(s->clock_s / p->sample_period + 1e-9) + 1);
    int has_target = V(has_target) != 0.0;
    double gap = V(gap_m), v = fmax(V(v_mps), 0.0); /* standstill noise reads as 0 */
    if (has_target)
        gap = fmin(gap, p->standstill + p->time_gap * fmax(v, 0.0) + p->max_spacing_error);
    double x0[N_STATES] = {gap, V(v_rel_mps), v, V(a_mps2)};
    return solve(inst, p, has_target, a_ref != NULL, x0, a_ref, dt, res);
}

/* ---- FMI side: controller_fmu.MilController -------------------------------------------- */
fmi2Status model_instantiate(Instance *inst) {
    ModelConst *c = calloc(1, sizeof *c);
    if (c) c->qp[0] = calloc(1, sizeof(Condensed)), c->qp[1] = calloc(1, sizeof(Condensed));
    inst->k = c;
    if (!c || !c->qp[0] || !c->qp[1])
        return mil_fail(inst, fmi2Error, "MPC: out of memory for the QP's data");
    return fmi2OK;
}

void model_free(Instance *inst) {
    if (inst->k) free(inst->k->qp[0]), free(inst->k->qp[1]);
    free(inst->k);
    inst->k = NULL;
}

static fmi2Status check_params(Instance *inst, const Params *p) {
    const char *positive[] = {"ts_s", "tau_s", "jerk_max_mps3", "eps_abs", "eps_rel"};
    const double pos_val[] = {p->ts, p->tau, p->jerk, p->eps_abs, p->eps_rel};
    for (int i = 0; i < 5; i++)
        if (!(pos_val[i] > 0))
            return mil_fail(inst, fmi2Error, "invalid MPC parameters: %s=%g must be > 0",
                            positive[i], pos_val[i]);
    const char *nonneg[] = {"sample_period_s", "time_gap_s", "standstill_m",
                            "safe_time_gap_s", "safe_standstill_m", "max_spacing_error_m",
                            "v_set_mps", "w_gap", "w_v_rel", "w_speed", "w_accel", "w_jerk",
                            "w_ref", "w_slack_safety", "w_slack_speed"};
    const double nn_val[] = {p->sample_period, p->time_gap, p->standstill, p->safe_tg,
                             p->safe_ss, p->max_spacing_error, p->v_set, p->w_gap,
                             p->w_v_rel, p->w_speed, p->w_accel, p->w_jerk, p->w_ref,
                             p->w_slack_safety, p->w_slack_speed};
    for (int i = 0; i < 15; i++)
        if (nn_val[i] < 0)
            return mil_fail(inst, fmi2Error, "invalid MPC parameters: %s=%g must be >= 0",
                            nonneg[i], nn_val[i]);
    if (V(horizon_steps) != HORIZON)
        return mil_fail(inst, fmi2Error, "invalid MPC parameters: horizon_steps=%g: this "
                        "native controller is built for horizon_steps=%d (its QP sparsity "
                        "is compiled in; use the Python controller FMU for other horizons)",
                        V(horizon_steps), HORIZON);
    if (p->max_iter < 1)
        return mil_fail(inst, fmi2Error, "invalid MPC parameters: max_iter=%g must be a "
                        "positive integer", p->max_iter);
    if (!(p->w_accel + p->w_jerk > 0))
        return mil_fail(inst, fmi2Error, "invalid MPC parameters: need w_accel > 0 or "
                        "w_jerk > 0 (the QP must be strictly convex)");
    if (!(p->a_min < 0 && 0 < p->a_max))
        return mil_fail(inst, fmi2Error, "invalid MPC parameters: need a_min_mps2 < 0 < "
                        "a_max_mps2, got %g, %g", p->a_min, p->a_max);
    return fmi2OK;
}

static void remember_tunables(Instance *inst) {
    double *t = inst->d.s.tunable;
    t[0] = V(v_set_mps), t[1] = V(time_gap_s), t[2] = V(standstill_m);
}

fmi2Status model_exit_initialization(Instance *inst) {
    Params p = params_of(inst);
    fmi2Status status = check_params(inst, &p);
    if (status != fmi2OK) return status;
    ModelState *s = &inst->d.s;
    memset(s, 0, sizeof *s);
    s->last_status = STATUS_SOLVED;
    remember_tunables(inst);
    if (!qp_for(inst, &p, 1, V(use_ref) != 0.0)) /* the QP of the target mode now */
        return mil_fail(inst, fmi2Error, "invalid MPC parameters: the QP is not strictly "
                        "convex (need w_accel > 0 or w_jerk > 0)");
    return fmi2OK;
}

fmi2Status model_update_outputs(Instance *inst) {
    (void)inst; /* every output is computed in doStep (no direct feedthrough) */
    return fmi2OK;
}

/* The reference at the MPC's grid ts * k: the inputs where the grids agree, else linear
 * interpolation over 0.1 s * k, held beyond 3 s (like np.interp in the Python wrapper). */
static void reference(Instance *inst, double ts, double ref[HORIZON]) {
    for (int k = 1; k <= HORIZON; k++) {
        double t = ts * k, x;
        if (t <= REF_STEP_S * 1) {
            x = inst->d.v[REF_VR[0]];
        } else if (t >= REF_STEP_S * N_REF) {
            x = inst->d.v[REF_VR[N_REF - 1]];
        } else {
            int j = 0; /* REF_STEP_S (j + 1) <= t < REF_STEP_S (j + 2) */
            while (j < N_REF - 2 && REF_STEP_S * (j + 2) <= t) j++;
            double t0 = REF_STEP_S * (j + 1), t1 = REF_STEP_S * (j + 2);
            double y0 = inst->d.v[REF_VR[j]], y1 = inst->d.v[REF_VR[j + 1]];
            x = y0 + (t - t0) * (y1 - y0) / (t1 - t0);
        }
        ref[k - 1] = x;
    }
}

fmi2Status model_do_step(Instance *inst, double t_s, double h_s) {
    ModelState *s = &inst->d.s;
    if (s->tunable[0] != V(v_set_mps) || s->tunable[1] != V(time_gap_s) ||
        s->tunable[2] != V(standstill_m)) {
        mil_log(inst, fmi2OK, LOG_EVENTS, "settings changed at t=%.3f s: v_set_mps=%g, "
                "time_gap_s=%g, standstill_m=%g", t_s, V(v_set_mps), V(time_gap_s),
                V(standstill_m));
        remember_tunables(inst); /* the QP is rebuilt (qp_for), the warm start kept */
    }
    Params p = params_of(inst);
    double ref[HORIZON];
    int use_ref = V(use_ref) != 0.0;
    if (use_ref) reference(inst, p.ts, ref);
    StepResult r;
    fmi2Status status = mpc_step(inst, &p, h_s, use_ref ? ref : NULL, &r);
    if (status != fmi2OK) return status;
    V(a_cmd_mps2) = r.a_cmd;
    V(solver_status) = r.status;
    V(solve_time_s) = r.solve_time_s;
    V(fallback) = r.fallback;
    if (r.fallback && r.solve_time_s > 0)
        mil_log(inst, fmi2Warning, LOG_WARNING, "MPC failed at t=%.3f s: maximum braking %g "
                "m/s2 commanded", t_s, r.a_cmd);
    return fmi2OK;
}
