/* Native predictor model: the C twin of LstmPredictor.step (fmus/predictor/predictor_core.py),
 * of its self-assessment (SelfAssessment.step, predictor_assessment.py) and of the adapter's
 * grid mapping (fmus/predictor/predictor_adapter.py). The weights are the
 * arrays the Python core computes with (fmus/native/predictor/generate.py), the LSTM matrix
 * product is float32 like the core's, everything else float64. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mil_fmi2.h"

#define V(name) (inst->d.v[VR_##name])
#define V_FLOOR_MPS 0.1 /* keeps thw finite at standstill (docs/contracts.md) */
#define D_FLOOR_M 0.1   /* keeps 1/ttc finite at contact */
#define TINY_STEP_S 1e-6 /* a step this short (a master's rounding) is accepted, no frame */

MIL_VR_FAMILY(OUTPUT_VR, VR_a_pred_ALL, N_PRED);

fmi2Status model_instantiate(Instance *inst) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", inst->resources_dir, WEIGHTS_FILE);
    FILE *f = fopen(path, "rb");
    if (!f)
        return mil_fail(inst, fmi2Error, "predictor weights missing: %s (the FMU's "
                        "resources/%s)", path, WEIGHTS_FILE);
    uint64_t head[2] = {0, 0};
    size_t got = fread(head, sizeof head[0], 2, f);
    if (got != 2 || head[0] != WEIGHTS_MAGIC || head[1] != WEIGHTS_BYTES) {
        fclose(f);
        return mil_fail(inst, fmi2Error, "%s: not the weights this binary was built for "
                        "(rebuild with mil build --native)", path);
    }
    ModelConst *k = calloc(1, sizeof *k);
    char *raw = k ? malloc(WEIGHTS_BYTES + WEIGHTS_ALIGN) : NULL;
    /* the blob at a WEIGHTS_ALIGN boundary (C99 has no aligned_alloc) */
    char *blob = raw ? raw + (WEIGHTS_ALIGN - (uintptr_t)raw % WEIGHTS_ALIGN) % WEIGHTS_ALIGN
                     : NULL;
    if (!blob || fread(blob, 1, WEIGHTS_BYTES, f) != WEIGHTS_BYTES) {
        fclose(f);
        free(raw);
        free(k);
        return mil_fail(inst, fmi2Error, "%s: truncated or out of memory", path);
    }
    fclose(f);
    k->blob = raw;
    char *p = blob;
/* each array padded to a multiple of WEIGHTS_ALIGN bytes (generate.py) */
#define TAKE(ptr, type, count)                                                            \
    (ptr = (type *)p,                                                                     \
     p += (sizeof(type) * (size_t)(count) + WEIGHTS_ALIGN - 1) / WEIGHTS_ALIGN * WEIGHTS_ALIGN)
    TAKE(k->w_in, DENSE_WEIGHT_T, FC_UNITS * N_FEATURES);
    TAKE(k->b_in, double, FC_UNITS);
    for (int i = 0; i < LSTM_LAYERS; i++) {
        int n_in = (i == 0 ? FC_UNITS : HIDDEN) + HIDDEN;
        TAKE(k->w_cat_t[i], float, n_in * 4 * HIDDEN);
        TAKE(k->b[i], double, 4 * HIDDEN);
    }
    int head_in = HIDDEN;
    if (HEAD_UNITS) {
        TAKE(k->w_mid, DENSE_WEIGHT_T, HEAD_UNITS * HIDDEN);
        TAKE(k->b_mid, double, HEAD_UNITS);
        head_in = HEAD_UNITS;
    }
    TAKE(k->w_out, DENSE_WEIGHT_T, N_OUT * head_in);
    TAKE(k->b_out, double, N_OUT);
#undef TAKE
    if ((size_t)(p - blob) != WEIGHTS_BYTES) {
        free(raw);
        free(k);
        return mil_fail(inst, fmi2Error, "%s: size does not match the model's dimensions",
                        path);
    }
    inst->k = k;
    return fmi2OK;
}

void model_free(Instance *inst) {
    if (inst->k) free(inst->k->blob);
    free(inst->k);
    inst->k = NULL;
}

fmi2Status model_exit_initialization(Instance *inst) {
    memset(&inst->d.s, 0, sizeof inst->d.s); /* zero state: how the LSTM was trained */
    return fmi2OK;
}

fmi2Status model_update_outputs(Instance *inst) {
    (void)inst; /* every output is computed in doStep (no direct feedthrough) */
    return fmi2OK;
}

/* y[r] = sum_j w_t[j][r] x[j] in float32, the sum in the order j = 0, 1, ... (as before
 * blocking: the same result bit for bit). Blocks of outputs are accumulated in
 * registers over every input, so y is not reloaded per input (perf: 56 % of the step was
 * this loop's loads and stores of y). Compiled for AVX2 and plain x86-64, chosen at load
 * time where the compiler can (no -march: the binary runs on any x86-64). */
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define MIL_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define MIL_CLONES
#endif
/* out-of-place y[r] = sum_j w_t[j][r] x[j] for rows r0.. in blocks of `width`, each block's
 * sums kept in registers over every input j, summed in the order j = 0, 1, ...; a weight
 * is widened to the accumulator's type exactly (float to double in the dense layers) */
#define SUM_BLOCK(acc_t, weight_t, width)                                                     \
    for (; r0 + (width) <= n_out; r0 += (width)) {                                            \
        acc_t acc[width] = {0};                                                               \
        for (int j = 0; j < n_in; j++) {                                                      \
            const acc_t xj = x[j];                                                            \
            const weight_t *col = w_t + (size_t)j * n_out + r0;                               \
            for (int r = 0; r < (width); r++) acc[r] += (acc_t)col[r] * xj;                   \
        }                                                                                     \
        memcpy(y + r0, acc, sizeof acc);                                                      \
    }
MIL_CLONES
static void matvec_from(const float *restrict w_t, const float *restrict x, int n_in,
                        int n_out, int r0, float *restrict y) {
    SUM_BLOCK(float, float, 64) /* 8 AVX registers of accumulators */
    SUM_BLOCK(float, float, 8)  /* the rest (4 * HIDDEN need not be a multiple of 64) */
    SUM_BLOCK(float, float, 1)
}

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define MIL_AVX512 1
/* The same sums with AVX-512 intrinsics: a block of up to 8 registers of outputs summed
 * over every input j in the order j = 0, 1, ..., multiply then add (no FMA: the rounding
 * of the generic code, bit for bit). GCC's own vectorisation of the generic blocks keeps
 * the accumulators in memory: the LSTM product took 17-24 us, this 11.7-12 us (alone, a
 * 64-byte aligned matrix). `lanes` values per register; (m < 8)-register blocks for the
 * rest, the `k < m` tests unrolled away. Returns the first output row not computed. */
#define AVX512_BLOCKS(acc_t, zero, lanes, load, add, mul, set1, store)                       \
    int r0 = 0;                                                                               \
    while (r0 + (lanes) <= n_out) {                                                           \
        int m = (n_out - r0) / (lanes);                                                       \
        if (m > 8) m = 8;                                                                     \
        acc_t acc[8];                                                                         \
        for (int k = 0; k < 8; k++) acc[k] = zero();                                          \
        const WEIGHT_T *col = w_t + r0;                                                       \
        for (int j = 0; j < n_in; j++, col += n_out) {                                        \
            const acc_t xj = set1(x[j]);                                                      \
            for (int k = 0; k < 8; k++)                                                       \
                if (k < m) acc[k] = add(acc[k], mul(load(col + (lanes) * k), xj));            \
        }                                                                                     \
        for (int k = 0; k < 8; k++)                                                           \
            if (k < m) store(y + r0 + (lanes) * k, acc[k]);                                   \
        r0 += (lanes) * m;                                                                    \
    }                                                                                         \
    return r0;

#define WEIGHT_T float
__attribute__((target("avx512f")))
static int matvec_avx512(const float *restrict w_t, const float *restrict x, int n_in,
                         int n_out, float *restrict y) {
    AVX512_BLOCKS(__m512, _mm512_setzero_ps, 16, _mm512_loadu_ps, _mm512_add_ps,
                  _mm512_mul_ps, _mm512_set1_ps, _mm512_storeu_ps)
}

#if DENSE_WEIGHT_FLOAT
/* float weights widened to double exactly, as in dense_from */
static inline __attribute__((target("avx512f"), always_inline)) __m512d
load_widened(const float *p) {
    return _mm512_cvtps_pd(_mm256_loadu_ps(p));
}
#endif

#if DENSE_WEIGHT_FLOAT
__attribute__((target("avx512f")))
static int dense_avx512(const float *restrict w_t, const double *restrict x, int n_in,
                        int n_out, double *restrict y) {
    AVX512_BLOCKS(__m512d, _mm512_setzero_pd, 8, load_widened, _mm512_add_pd,
                  _mm512_mul_pd, _mm512_set1_pd, _mm512_storeu_pd)
}
#endif
#undef WEIGHT_T
#undef AVX512_BLOCKS
#endif

static void matvec_t(const float *restrict w_t, const float *restrict x, int n_in, int n_out,
                     float *restrict y) {
    int r0 = 0;
#ifdef MIL_AVX512
    if (__builtin_cpu_supports("avx512f")) r0 = matvec_avx512(w_t, x, n_in, n_out, y);
#endif
    matvec_from(w_t, x, n_in, n_out, r0, y);
}

/* y = act(W x + b) in float64 with W input-major (w_t[j][r]); a float weight is widened
 * to float64 exactly, so the product is the same as with double storage */
MIL_CLONES
static void dense_from(const DENSE_WEIGHT_T *restrict w_t, const double *restrict x,
                       int n_in, int n_out, int r0, double *restrict y) {
    SUM_BLOCK(double, DENSE_WEIGHT_T, 32)
    SUM_BLOCK(double, DENSE_WEIGHT_T, 4)
    SUM_BLOCK(double, DENSE_WEIGHT_T, 1)
}
#undef SUM_BLOCK

static void dense_t(const DENSE_WEIGHT_T *restrict w_t, const double *restrict b,
                    const double *restrict x, int n_in, int n_out, int relu,
                    double *restrict y) {
    int r0 = 0;
#if defined(MIL_AVX512) && DENSE_WEIGHT_FLOAT
    if (__builtin_cpu_supports("avx512f")) r0 = dense_avx512(w_t, x, n_in, n_out, y);
#endif
    dense_from(w_t, x, n_in, n_out, r0, y);
    for (int r = 0; r < n_out; r++) {
        double v = y[r] + b[r];
        y[r] = relu && !(v > 0.0) ? 0.0 : v; /* not fmax: a libm call, no vectorising */
    }
}

/* x[i] = tanh(x[i]) in float64, written so that the compiler vectorises it (libm's tanh,
 * one call per value, was 25 % of the step): tanh(x) = (e - 1) / (e + 1), e = exp(2x),
 * absolute error a few 1e-16 (|tanh| <= 1, so no relative accuracy is needed near 0).
 * exp: 2x = n ln2 + r, |r| <= ln2 / 2 (Cody-Waite split of ln2, fdlibm's constants),
 * exp(r) by its Taylor series to r^13 (remainder < 5e-18), 2^n from the exponent bits. */
MIL_CLONES
static void tanh_vec(double *restrict x, int n) {
    const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10,
                 inv_ln2 = 1.44269504088896338700e+00, shift = 0x1.8p52; /* round to int */
    /* tanh(20) = 1 - 8e-18. Comparisons, not fmin/fmax (libm calls), and in a loop of
     * their own: in one loop with the rest, GCC threads the clamped case into a branch. */
    for (int i = 0; i < n; i++) {
        double y = 2.0 * x[i];
        x[i] = y < -40.0 ? -40.0 : y > 40.0 ? 40.0 : y;
    }
    for (int i = 0; i < n; i++) {
        double y = x[i];
        double kd = y * inv_ln2 + shift;
        uint64_t ki;
        memcpy(&ki, &kd, sizeof ki);
        kd -= shift;
        double r = (y - kd * ln2_hi) - kd * ln2_lo;
        double p = 1.0 / 6227020800.0;
        p = p * r + 1.0 / 479001600.0;
        p = p * r + 1.0 / 39916800.0;
        p = p * r + 1.0 / 3628800.0;
        p = p * r + 1.0 / 362880.0;
        p = p * r + 1.0 / 40320.0;
        p = p * r + 1.0 / 5040.0;
        p = p * r + 1.0 / 720.0;
        p = p * r + 1.0 / 120.0;
        p = p * r + 1.0 / 24.0;
        p = p * r + 1.0 / 6.0;
        p = p * r + 0.5;
        p = p * r + 1.0;
        p = p * r + 1.0;
        uint64_t sbits = (ki << 52) + ((uint64_t)1023 << 52);
        double scale;
        memcpy(&scale, &sbits, sizeof scale);
        double e = p * scale;
        x[i] = (e - 1.0) / (e + 1.0);
    }
}

/* predictor_core.compute_features: speeds clamped at 0 first (standstill noise) */
static double feature(int code, const double raw[6]) {
    double x_sv = raw[0], v_sv = fmax(raw[1], 0.0), a_sv = raw[2], x_pv = raw[3],
           v_pv = fmax(raw[4], 0.0), d = raw[5], d_bounded = fmax(d, D_FLOOR_BOUNDED_M);
    switch (code) {
    case FEAT_X_SV_M: return x_sv;
    case FEAT_X_PV_M: return x_pv;
    case FEAT_V_SV_MPS: return v_sv;
    case FEAT_V_PV_MPS: return v_pv;
    case FEAT_D_M: return d;
    case FEAT_V_REL_MPS: return v_pv - v_sv;
    case FEAT_A_SV_MPS2: return a_sv;
    case FEAT_THW_S: return d / fmax(v_sv, V_FLOOR_MPS);
    case FEAT_TTC_INV_1PS: return fmax(v_sv - v_pv, 0.0) / fmax(d, D_FLOOR_M);
    case FEAT_D_CLIP_M: return fmin(fmax(d, 0.0), D_CLIP_M);
    case FEAT_THW_INV_1PS: return fmin(v_sv / d_bounded, THW_INV_MAX_1PS);
    default: return fmin(fmax(v_sv - v_pv, 0.0) / d_bounded, TTC_INV_MAX_1PS); /* clip */
    }
}

/* DomainEnvelope.weight: 1 inside the training envelope, down to 0 a margin beyond it */
static double domain_weight(const double f[N_FEATURES]) {
    double worst = 0.0;
    for (int i = 0; i < N_FEATURES; i++) {
        double excess = fmax(DOMAIN_LO[i] - f[i], f[i] - DOMAIN_HI[i]) / DOMAIN_MARGIN[i];
        worst = fmax(worst, fmax(excess, 0.0));
    }
    return fmin(fmax(1.0 - worst, 0.0), 1.0);
}

static double lstm_step(const ModelConst *k, ModelState *s, const double raw[6],
                        double pred[N_OUT]) {
    double feats[N_FEATURES], x[N_FEATURES], z[FC_UNITS > HIDDEN ? FC_UNITS : HIDDEN];
    for (int f = 0; f < N_FEATURES; f++) feats[f] = feature(FEATURES[f], raw);
    double w = domain_weight(feats);
    for (int f = 0; f < N_FEATURES; f++) {
#if FALLBACK == FALLBACK_CLIP /* the network sees the features clipped to the envelope */
        x[f] = (fmin(fmax(feats[f], DOMAIN_LO[f]), DOMAIN_HI[f]) - NORM_MEAN[f]) / NORM_STD[f];
#else
        x[f] = (feats[f] - NORM_MEAN[f]) / NORM_STD[f];
#endif
    }
    dense_t(k->w_in, k->b_in, x, N_FEATURES, FC_UNITS, 1, z);
    int n_z = FC_UNITS;
    for (int i = 0; i < LSTM_LAYERS; i++) {
        float buf[(FC_UNITS > HIDDEN ? FC_UNITS : HIDDEN) + HIDDEN], pre[4 * HIDDEN];
        for (int j = 0; j < n_z; j++) buf[j] = (float)z[j];
        for (int j = 0; j < HIDDEN; j++) buf[n_z + j] = (float)s->h[i][j];
        matvec_t(k->w_cat_t[i], buf, n_z + HIDDEN, 4 * HIDDEN, pre);
        const double *b = k->b[i];
        double t[4 * HIDDEN], c_new[HIDDEN], tc[HIDDEN];
        for (int j = 0; j < 4 * HIDDEN; j++) t[j] = (double)pre[j] + b[j];
        tanh_vec(t, 4 * HIDDEN);
        /* gates i, f, g, o; i, f, o pre-scaled by 1/2: sigmoid(x) = (1 + tanh(x/2)) / 2 */
        for (int j = 0; j < HIDDEN; j++)
            c_new[j] = tc[j] = 0.5 * ((1.0 + t[HIDDEN + j]) * s->c[i][j] +
                                      (1.0 + t[j]) * t[2 * HIDDEN + j]);
        tanh_vec(tc, HIDDEN);
        for (int j = 0; j < HIDDEN; j++) {
            s->c[i][j] = c_new[j];
            s->h[i][j] = z[j] = 0.5 * (1.0 + t[3 * HIDDEN + j]) * tc[j];
        }
        n_z = HIDDEN;
    }
    const double *head_in = z;
    int n_head = HIDDEN;
#if HEAD_UNITS
    double mid[HEAD_UNITS];
    dense_t(k->w_mid, k->b_mid, z, HIDDEN, HEAD_UNITS, 1, mid);
    head_in = mid;
    n_head = HEAD_UNITS;
#endif
    dense_t(k->w_out, k->b_out, head_in, n_head, N_OUT, 0, pred);
    for (int r = 0; r < N_OUT; r++) {
        pred[r] += RESIDUAL ? raw[2] : 0.0;
#if FALLBACK == FALLBACK_PERSISTENCE
        if (w < 1.0) pred[r] = w * pred[r] + (1.0 - w) * raw[2];
#elif FALLBACK == FALLBACK_ZERO
        if (w < 1.0) pred[r] = w * pred[r];
#elif FALLBACK == FALLBACK_DECAY /* persistence fading out: a(t) exp(-h / DECAY_TIME_S) */
        if (w < 1.0) pred[r] = w * pred[r] + (1.0 - w) * raw[2] * exp(-HORIZON_S[r] / DECAY_TIME_S);
#endif
    }
    s->steps += 1;
    return w;
}

/* SelfAssessment.step: learn the errors this frame realises (predictions made SA_LAG[j]
 * frames ago against a between this frame and the last), then combine the net with
 * persistence by the weights (docs/fmus.md "Self-assessment") */
static void assess_step(ModelState *s, double a_now, const double net[N_OUT],
                        double out[N_OUT]) {
    const int n = (int)s->sa_frames;
    const double a_prev = n > 0 ? s->sa_a_hist[(n - 1) % (SA_DEPTH + 1)] : 0.0;
    for (int j = 0; j < N_OUT; j++) {
        if (SA_LAG[j] <= n) {
            const double truth = (1.0 - SA_FRAC[j]) * a_now + SA_FRAC[j] * a_prev;
            const int made = n - SA_LAG[j];
            const double e_net = s->sa_net_hist[made % SA_DEPTH][j] - truth;
            const double e_per = s->sa_a_hist[made % (SA_DEPTH + 1)] - truth;
            s->sa_sse[0][j] = SA_DECAY * s->sa_sse[0][j] + (1.0 - SA_DECAY) * e_net * e_net;
            s->sa_sse[1][j] = SA_DECAY * s->sa_sse[1][j] + (1.0 - SA_DECAY) * e_per * e_per;
            s->sa_sse[2][j] = SA_DECAY * s->sa_sse[2][j] + (1.0 - SA_DECAY) * e_net * e_per;
            s->sa_sw[j] = SA_DECAY * s->sa_sw[j] + (1.0 - SA_DECAY);
        }
        const double s_nn = s->sa_sse[0][j], s_pp = s->sa_sse[1][j], s_np = s->sa_sse[2][j];
        const double num = (s_pp - s_np) + SA_FLOOR[j] * SA_PRIOR;
        const double den = (s_nn + s_pp - 2.0 * s_np) + SA_FLOOR[j];
        const double w = fmin(fmax(num / den, 0.0), 1.0);
        s->sa_weight[j] = w;
        out[j] = w * net[j] + (1.0 - w) * a_now;
    }
    memcpy(s->sa_net_hist[n % SA_DEPTH], net, sizeof s->sa_net_hist[0]);
    s->sa_a_hist[n % (SA_DEPTH + 1)] = a_now;
    s->sa_frames = n + 1;
}

/* PredictorAdapter.to_grid: core horizon -> the MPC grid point g */
static double on_grid(const double x[N_OUT], int g) {
    double lo = x[GRID_LO[g]];
    return GRID_LO[g] == GRID_HI[g] ? lo : lo + GRID_FRAC[g] * (x[GRID_HI[g]] - lo);
}

/* PredictorAdapter.assessment_outputs */
static void assessment_outputs(Instance *inst) {
    const ModelState *s = &inst->d.s;
    double rmse[2][N_OUT], mean = 0.0;
    for (int j = 0; j < N_OUT; j++) {
        double sw = s->sa_sw[j] > 0.0 ? s->sa_sw[j] : 1.0;
        rmse[0][j] = sqrt(s->sa_sse[0][j] / sw);
        rmse[1][j] = sqrt(s->sa_sse[1][j] / sw);
        mean += s->sa_weight[j];
    }
    const int k1 = (int)(1.0 / 0.1 + 0.5) - 1; /* a_pred_10: 1 s on the 0.1 s grid */
    V(net_weight_next) = s->sa_weight[0];
    V(net_weight_1s) = on_grid(s->sa_weight, k1);
    V(net_weight_2s) = on_grid(s->sa_weight, 2 * k1 + 1);
    V(net_weight_3s) = on_grid(s->sa_weight, N_PRED - 1);
    V(net_weight_mean) = mean / N_OUT;
    V(rmse_net_1s_mps2) = on_grid(rmse[0], k1);
    V(rmse_persistence_1s_mps2) = on_grid(rmse[1], k1);
}

fmi2Status model_do_step(Instance *inst, double t_s, double h_s) {
    if (h_s <= TINY_STEP_S) {
        mil_log(inst, fmi2OK, LOG_EVENTS, "doStep of %g s at t=%.9g s: shorter than %g s, "
                "no LSTM frame, outputs held", h_s, t_s, TINY_STEP_S);
        return fmi2OK;
    }
    if (fabs(h_s - SAMPLE_TIME_S) > 1e-6)
        return mil_fail(inst, fmi2Error, "communication step %.17g s differs from the model's "
                        "sample time %g s (resources/lstm): the LSTM consumes one frame per "
                        "step", h_s, SAMPLE_TIME_S);
    double raw[6] = {V(x_sv_m), V(v_sv_mps), V(a_sv_mps2), V(x_pv_m), V(v_pv_mps), V(d_m)};
    double net[N_OUT], combined[N_OUT];
    double w = lstm_step(inst->k, &inst->d.s, raw, net);
    assess_step(&inst->d.s, raw[2], net, combined);
    const double *pred = V(self_assess) != 0.0 ? combined : net;
    V(domain_weight) = w;
    V(in_domain) = w >= 1.0;
    V(a_pred_next) = pred[0];
    for (int g = 0; g < N_PRED; g++) inst->d.v[OUTPUT_VR[g]] = on_grid(pred, g);
    assessment_outputs(inst);
    return fmi2OK;
}
