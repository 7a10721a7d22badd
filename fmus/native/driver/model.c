/* Native driver model: the C twin of fmus/driver/driver_core.py (CchdDriver, IdmDriver) and
 * of its adapter fmus/driver/driver_adapter.py. The same operations in the same order, and
 * Python's max/min (the first argument unless the second is strictly beyond it), so that
 * the outputs are those of the Python FMU bit for bit. */
#include <math.h>
#include <string.h>

#include "mil_fmi2.h"

#define V(name) (inst->d.v[VR_##name])
#define PY_MAX(a, b) ((b) > (a) ? (b) : (a))
#define PY_MIN(a, b) ((b) < (a) ? (b) : (a))

#define MODEL_CCHD 1
#define MODEL_IDM 2
#define N_PLAN 30
#define PLAN_STEP_S 0.1
#define G_MPS2 9.80665
/* CchdParams: UN R157 Annex 4 Appendix 3, as driver_core reads it */
#define CCHD_WANDER_M 0.375
#define CCHD_PERCEPTION_S 0.4
#define CCHD_REACTION_S 0.75
#define CCHD_RAMP_S 0.6
#define CCHD_DECEL_G 0.774
/* IdmParams: Treiber & Kesting 2013, Table 11.2 */
#define IDM_TIME_GAP_S 1.0
#define IDM_STANDSTILL_M 2.0
#define IDM_A_MAX_MPS2 1.0
#define IDM_B_COMF_MPS2 1.5
#define IDM_DELTA 4.0
#define IDM_A_MIN_MPS2 -9.0
#define IDM_SUBSTEP_S 0.05
/* Python's x ** 2 is libm's pow(x, 2.0), which is not always x * x (glibc: < 1 ulp, not
 * correctly rounded); GCC folds a constant exponent 2.0 into x * x: volatile keeps the call */
static volatile double IDM_DELTA_V = IDM_DELTA, SQUARE = 2.0;

MIL_VR_FAMILY(PLAN_VR, VR_a_plan_ALL, N_PLAN);

fmi2Status model_instantiate(Instance *inst) {
    (void)inst;
    return fmi2OK;
}

void model_free(Instance *inst) { (void)inst; }

fmi2Status model_exit_initialization(Instance *inst) {
    double model = V(model);
    if (model != MODEL_CCHD && model != MODEL_IDM)
        return mil_fail(inst, fmi2Error, "parameter model=%g must be 1 (CCHD) or 2 (IDM)",
                        model);
    memset(&inst->d.s, 0, sizeof inst->d.s); /* a fresh CCHD */
    return fmi2OK;
}

fmi2Status model_update_outputs(Instance *inst) {
    (void)inst; /* every output is computed in doStep (no direct feedthrough) */
    return fmi2OK;
}

/* CchdDriver.decel_at: the braking schedule's deceleration at t_s (>= 0) */
static double cchd_decel_at(const ModelState *s, double t_s) {
    if (!s->has_risk) return 0.0;
    double start = s->risk_at_s + CCHD_PERCEPTION_S + CCHD_REACTION_S;
    if (t_s < start) return 0.0;
    return CCHD_DECEL_G * G_MPS2 * PY_MIN(1.0, (t_s - start) / CCHD_RAMP_S);
}

static void cchd_step(Instance *inst, double h_s, double plan[N_PLAN]) {
    ModelState *s = &inst->d.s;
    double intrusion = V(pv_intrusion_m); /* finite: the frame refuses anything else */
    if (!s->has_lateral0) s->lateral0_m = intrusion, s->has_lateral0 = 1;
    if (!s->has_risk && intrusion - s->lateral0_m > CCHD_WANDER_M)
        s->risk_at_s = s->t_s, s->has_risk = 1;
    int closing = V(v_mps) > V(pv_v_mps);
    V(a_cmd_mps2) = closing ? -cchd_decel_at(s, s->t_s) : 0.0;
    for (int k = 0; k < N_PLAN; k++)
        plan[k] = closing ? -cchd_decel_at(s, s->t_s + PLAN_STEP_S * (k + 1)) : 0.0;
    V(risk_perceived) = s->has_risk;
    s->t_s += h_s;
}

/* IdmDriver.accel; v_rel_mps = v_ahead - v (negative: closing) */
static double idm_accel(double v_desired, double gap_m, double v_rel_mps, double v_mps,
                        int has_target) {
    double v0 = PY_MAX(v_desired, 0.1);
    double free = 1.0 - pow(PY_MAX(v_mps, 0.0) / v0, IDM_DELTA_V);
    if (!has_target) return PY_MAX(IDM_A_MAX_MPS2 * free, IDM_A_MIN_MPS2);
    double s_star = IDM_STANDSTILL_M +
                    PY_MAX(0.0, v_mps * IDM_TIME_GAP_S - v_mps * v_rel_mps /
                                    (2.0 * sqrt(IDM_A_MAX_MPS2 * IDM_B_COMF_MPS2)));
    double a = IDM_A_MAX_MPS2 * (free - pow(s_star / PY_MAX(gap_m, 0.1), SQUARE));
    return PY_MAX(a, IDM_A_MIN_MPS2);
}

/* IdmDriver.plan: a rollout with the vehicle ahead at constant speed (Euler substeps) */
static void idm_step(Instance *inst, double plan[N_PLAN]) {
    double vd = V(v_desired_mps), gap = V(gap_m), v = V(v_mps);
    double v_ahead = v + V(v_rel_mps), t = 0.0;
    int target_ahead = V(has_target) != 0.0;
    V(a_cmd_mps2) = idm_accel(vd, gap, V(v_rel_mps), v, target_ahead);
    for (int k = 0; k < N_PLAN; k++) {
        double target = PLAN_STEP_S * (k + 1);
        while (t < target - 1e-9) {
            double h = PY_MIN(IDM_SUBSTEP_S, target - t);
            double a = idm_accel(vd, gap, v_ahead - v, v, target_ahead);
            double v_new = PY_MAX(v + a * h, 0.0);
            gap += (v_ahead - 0.5 * (v + v_new)) * h;
            v = v_new, t = t + h;
        }
        plan[k] = idm_accel(vd, gap, v_ahead - v, v, target_ahead);
    }
    V(risk_perceived) = 0.0;
}

fmi2Status model_do_step(Instance *inst, double t_s, double h_s) {
    (void)t_s;
    double plan[N_PLAN];
    if (V(model) == MODEL_CCHD) cchd_step(inst, h_s, plan);
    else idm_step(inst, plan);
    for (int k = 0; k < N_PLAN; k++) inst->d.v[PLAN_VR[k]] = plan[k];
    return fmi2OK;
}
