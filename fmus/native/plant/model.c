/* Native plant model: the C twin of fmus/plant/plant_core.py (Plant.step, sense) and of the
 * wrapper fmus/plant/plant_fmu.py. Same operations in the same order, so that the results
 * agree to rounding (the parity tests ask for 1e-9). */
#include <math.h>
#include <string.h>

#include "mil_fmi2.h"

#define V(name) (inst->d.v[VR_##name])
#define G_MPS2 9.80665          /* standard gravity */
#define TIME_SENTINEL_S 1.0e3   /* "no finite value" of TTC and THW */

fmi2Status model_instantiate(Instance *inst) {
    (void)inst;
    return fmi2OK;
}

void model_free(Instance *inst) { (void)inst; }

static fmi2Status check_params(Instance *inst) {
    if (!(V(tau_s) > 0))
        return mil_fail(inst, fmi2Error, "invalid plant parameters: tau_s=%g must be > 0",
                        V(tau_s));
    if (!(V(a_min_mps2) < 0 && 0 < V(a_max_mps2)))
        return mil_fail(inst, fmi2Error, "invalid plant parameters: need a_min_mps2 < 0 < "
                        "a_max_mps2, got %g, %g", V(a_min_mps2), V(a_max_mps2));
    if (!(V(length_m) > 0) || !(V(sensor_range_m) > 0))
        return mil_fail(inst, fmi2Error, "invalid plant parameters: length_m=%g and "
                        "sensor_range_m=%g must be > 0", V(length_m), V(sensor_range_m));
    if (V(rolling_coeff) < 0 || V(drag_per_m) < 0)
        return mil_fail(inst, fmi2Error, "invalid plant parameters: rolling_coeff and "
                        "drag_per_m must be >= 0");
    if (fabs(V(grade_rad)) > 0.5)
        return mil_fail(inst, fmi2Error, "invalid plant parameters: grade_rad=%g must be "
                        "within [-0.5, 0.5]", V(grade_rad));
    return fmi2OK;
}

static void initial_state(Instance *inst) {
    ModelState *s = &inst->d.s;
    s->x_m = V(x0_m);
    s->v_mps = fmax(V(v0_mps), 0.0); /* down to -0.5 m/s: standstill noise (plant_core) */
    s->a_act_mps2 = V(a0_mps2);
    s->a_mps2 = V(a0_mps2);
    s->collided = 0;
}

fmi2Status model_exit_initialization(Instance *inst) {
    fmi2Status status = check_params(inst);
    if (status != fmi2OK) return status;
    initial_state(inst);
    return fmi2OK;
}

typedef struct {
    int has_target, overlap;
    double gap_m, v_rel_mps, ttc_s, thw_s;
} Sensed;

typedef struct {
    double x_m, v_mps, length_m;
    int in_lane;
} Vehicle;

static Sensed sense(const ModelState *s, double length_sv_m, double range_m,
                    const Vehicle *others, int n) {
    double front_sv = s->x_m + 0.5 * length_sv_m;
    const Vehicle *best = NULL;
    double best_gap = INFINITY;
    for (int i = 0; i < n; i++) {
        const Vehicle *o = &others[i];
        if (!o->in_lane || o->x_m <= s->x_m) continue;
        double gap = o->x_m - 0.5 * o->length_m - front_sv;
        if (gap < best_gap) best = o, best_gap = gap;
    }
    Sensed r = {0, 0, range_m, 0.0, TIME_SENTINEL_S, TIME_SENTINEL_S};
    if (!best || best_gap > range_m) return r;
    double v_rel = best->v_mps - s->v_mps, closing = -v_rel;
    double ttc = closing > 0 && best_gap > 0 ? best_gap / closing : TIME_SENTINEL_S;
    double thw = s->v_mps > 0 && best_gap > 0 ? best_gap / s->v_mps : TIME_SENTINEL_S;
    if (best_gap <= 0) ttc = 0.0, thw = 0.0;
    r.has_target = 1;
    r.gap_m = best_gap;
    r.v_rel_mps = v_rel;
    r.ttc_s = fmin(ttc, TIME_SENTINEL_S);
    r.thw_s = fmin(thw, TIME_SENTINEL_S);
    r.overlap = best_gap <= 0;
    return r;
}

static fmi2Status vehicles(Instance *inst, Vehicle out[2]) {
    out[0] = (Vehicle){V(leader_x_m), V(leader_v_mps), V(leader_length_m),
                       V(leader_in_lane) != 0};
    out[1] = (Vehicle){V(pv_x_m), V(pv_v_mps), V(pv_length_m), V(pv_in_lane) != 0};
    if (!(out[0].length_m > 0) || !(out[1].length_m > 0))
        return mil_fail(inst, fmi2Error, "plant input %s_length_m=%g must be > 0",
                        out[0].length_m > 0 ? "pv" : "leader",
                        out[0].length_m > 0 ? out[1].length_m : out[0].length_m);
    return fmi2OK;
}

fmi2Status model_update_outputs(Instance *inst) {
    ModelState before_init;
    const ModelState *s = &inst->d.s;
    if (inst->d.phase < PHASE_STEP) { /* outputs follow the parameters until then */
        ModelState saved = inst->d.s;
        initial_state(inst);
        before_init = inst->d.s;
        inst->d.s = saved;
        s = &before_init;
    }
    Vehicle others[2];
    fmi2Status status = vehicles(inst, others);
    if (status != fmi2OK) return status;
    Sensed r = sense(s, V(length_m), V(sensor_range_m), others, 2);
    V(x_m) = s->x_m;
    V(v_mps) = s->v_mps;
    V(a_mps2) = s->a_mps2;
    V(gap_m) = r.gap_m;
    V(v_rel_mps) = r.v_rel_mps;
    V(ttc_s) = r.ttc_s;
    V(thw_s) = r.thw_s;
    V(has_target) = r.has_target;
    V(collision) = s->collided || r.overlap;
    V(pv_d_m) = V(pv_x_m) - 0.5 * V(pv_length_m) - (s->x_m + 0.5 * V(length_m));
    return fmi2OK;
}

static double resistance_mps2(Instance *inst, double v_mps) {
    double cr = V(rolling_coeff), grade = V(grade_rad), drag = V(drag_per_m);
    if (cr == 0.0 && grade == 0.0 && drag == 0.0) return 0.0;
    double rolling = v_mps > 0 ? cr * G_MPS2 * cos(grade) : 0.0;
    return rolling + G_MPS2 * sin(grade) + drag * v_mps * v_mps;
}

/* Time in [0, dt] at which v(t) = v + u_net t + a0 tau (1 - e^{-t/tau}) reaches 0. */
static double stop_time_s(double v_mps, double tau, double u_net, double a0, double dt_s) {
    double lo = 0.0, hi = dt_s;
    for (int i = 0; i < 60; i++) { /* bisection: v(0) >= 0 > v(dt) */
        double mid = 0.5 * (lo + hi);
        double v_mid = v_mps + u_net * mid + a0 * tau * (1.0 - exp(-mid / tau));
        if (v_mid > 0.0) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}

fmi2Status model_do_step(Instance *inst, double t_s, double dt_s) {
    (void)t_s;
    ModelState *s = &inst->d.s;
    /* the sensor reading at the start of the step latches a collision */
    if (V(collision) != 0.0) s->collided = 1;
    double u = fmin(fmax(V(a_cmd_mps2), V(a_min_mps2)), V(a_max_mps2));
    double tau = V(tau_s);
    double decay = exp(-dt_s / tau);
    double a0 = s->a_act_mps2 - u;
    double a_res = resistance_mps2(inst, s->v_mps);
    double dv = (u - a_res) * dt_s + a0 * tau * (1.0 - decay);
    double dx = s->v_mps * dt_s + 0.5 * (u - a_res) * (dt_s * dt_s) +
                a0 * tau * (dt_s - tau * (1.0 - decay));
    double a_act_end = u + a0 * decay;
    if (s->v_mps + dv < 0.0) {
        double t_stop = stop_time_s(s->v_mps, tau, u - a_res, a0, dt_s);
        double d_stop = exp(-t_stop / tau);
        dx = s->v_mps * t_stop + 0.5 * (u - a_res) * (t_stop * t_stop) +
             a0 * tau * (t_stop - tau * (1.0 - d_stop));
        s->x_m += fmax(dx, 0.0);
        s->v_mps = 0.0;
    } else {
        s->x_m += dx;
        s->v_mps += dv;
    }
    s->a_act_mps2 = a_act_end;
    double a_vehicle = a_act_end - resistance_mps2(inst, s->v_mps);
    if (s->v_mps == 0.0 && a_vehicle < 0.0) a_vehicle = 0.0; /* the brakes hold */
    s->a_mps2 = a_vehicle;
    return fmi2OK;
}
