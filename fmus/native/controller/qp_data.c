/* The MPC's condensed QP for the native controller, built as controller_qp.condense builds
 * it (the same cost and constraints; the states eliminated with the exact ZOH model, the
 * slacks' L1 penalties as multiplier bounds): see fmus/controller/controller_qp.py. */
#include <math.h>
#include <string.h>

#include "qp_data.h"

#define N HORIZON
#define NX N_STATES

static void expm5(double m[5][5], double out[5][5]) {
    double norm = 0.0; /* 1-norm: largest column sum */
    for (int j = 0; j < 5; j++) {
        double col = 0.0;
        for (int i = 0; i < 5; i++) col += fabs(m[i][j]);
        norm = fmax(norm, col);
    }
    int squarings = norm > 0.5 ? (int)fmax(0.0, ceil(log2(norm)) + 1) : 0;
    double scale = pow(2.0, squarings), sc[5][5], term[5][5], res[5][5], tmp[5][5];
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 5; j++) {
            sc[i][j] = m[i][j] / scale;
            term[i][j] = res[i][j] = i == j;
        }
    for (int k = 1; k < 20; k++) {
        for (int i = 0; i < 5; i++)
            for (int j = 0; j < 5; j++) {
                double acc = 0.0;
                for (int l = 0; l < 5; l++) acc += term[i][l] * sc[l][j];
                tmp[i][j] = acc / k;
            }
        for (int i = 0; i < 5; i++)
            for (int j = 0; j < 5; j++) res[i][j] += (term[i][j] = tmp[i][j]);
    }
    for (int s = 0; s < squarings; s++) {
        for (int i = 0; i < 5; i++)
            for (int j = 0; j < 5; j++) {
                double acc = 0.0;
                for (int l = 0; l < 5; l++) acc += res[i][l] * res[l][j];
                tmp[i][j] = acc;
            }
        memcpy(res, tmp, sizeof res);
    }
    memcpy(out, res, sizeof res);
}

/* Exact zero-order-hold discretisation: ad[i][0..3] = Ad, ad[i][4] = Bd. */
void discretize(double tau, double ts, double ad[N_STATES][N_STATES + 1]) {
    double m[5][5] = {{0}}, e[5][5];
    m[0][1] = 1.0 * ts;        /* gap' = v_rel */
    m[1][3] = -1.0 * ts;       /* v_rel' = -a (target at constant speed) */
    m[2][3] = 1.0 * ts;        /* v' = a */
    m[3][3] = -1.0 / tau * ts; /* a' = (u - a) / tau */
    m[3][4] = 1.0 / tau * ts;
    expm5(m, e);
    for (int i = 0; i < N_STATES; i++)
        for (int j = 0; j <= N_STATES; j++) ad[i][j] = e[i][j];
}


static int cholesky(const double *h, double *l) { /* h = l l', l lower; 0: not PD */
    memset(l, 0, sizeof(double) * N * N);
    for (int j = 0; j < N; j++) {
        double s = h[j * N + j];
        for (int c = 0; c < j; c++) s -= l[j * N + c] * l[j * N + c];
        if (!(s > 0.0)) return 0;
        l[j * N + j] = sqrt(s);
        for (int r = j + 1; r < N; r++) {
            double t = h[r * N + j];
            for (int c = 0; c < j; c++) t -= l[r * N + c] * l[j * N + c];
            l[r * N + j] = t / l[j * N + j];
        }
    }
    return 1;
}

void cholesky_solve(const double *l, const double *rhs, double *x) { /* (l l')^-1 rhs */
    double w[N];
    for (int r = 0; r < N; r++) {
        double s = rhs[r];
        for (int c = 0; c < r; c++) s -= l[r * N + c] * w[c];
        w[r] = s / l[r * N + r];
    }
    for (int r = N - 1; r >= 0; r--) {
        double s = w[r];
        for (int c = r + 1; c < N; c++) s -= l[c * N + r] * x[c];
        x[r] = s / l[r * N + r];
    }
}

/* Phi, Gamma: x_{k+1} = Ad x_k + Bd u_k, k = 0..N-1 */
static void prediction(double ad[NX][NX + 1], double *phi, double *gamma) {
    double a_k[NX][NX], g_k[NX][N], ta[NX][NX], tg[NX][N];
    memset(g_k, 0, sizeof g_k);
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NX; j++) a_k[i][j] = i == j;
    for (int k = 0; k < N; k++) {
        for (int i = 0; i < NX; i++) {
            for (int j = 0; j < NX; j++) {
                double s = 0.0;
                for (int q = 0; q < NX; q++) s += ad[i][q] * a_k[q][j];
                ta[i][j] = s;
            }
            for (int j = 0; j < N; j++) {
                double s = 0.0;
                for (int q = 0; q < NX; q++) s += ad[i][q] * g_k[q][j];
                tg[i][j] = s;
            }
        }
        memcpy(a_k, ta, sizeof a_k);
        memcpy(g_k, tg, sizeof g_k);
        for (int i = 0; i < NX; i++) g_k[i][k] += ad[i][NX];
        memcpy(phi + k * NX * NX, a_k, sizeof a_k);
        memcpy(gamma + k * NX * N, g_k, sizeof g_k);
    }
}

/* The state cost of one horizon step: 0.5 x'Qx + q'x (controller_qp.hessian_dense and
 * linear_cost per step k). */
static void stage_cost(const Params *p, int has_target, int use_ref, double q_m[NX][NX],
                       double q_v[NX]) {
    double w_gap = has_target ? p->w_gap : 0.0, w_v_rel = has_target ? p->w_v_rel : 0.0;
    double w_speed = has_target ? 0.0 : p->w_speed, w_ref = use_ref ? p->w_ref : 0.0;
    double tg = p->time_gap;
    memset(q_m, 0, sizeof(double) * NX * NX);
    memset(q_v, 0, sizeof(double) * NX);
    q_m[0][0] = 2 * w_gap;
    q_m[2][2] = 2 * w_gap * (tg * tg) + 2 * w_speed;
    q_m[0][2] = q_m[2][0] = -2 * w_gap * tg;
    q_m[1][1] = 2 * w_v_rel;
    q_m[3][3] = 2 * w_ref;
    if (has_target) {
        q_v[0] = -2 * p->w_gap * p->standstill;
        q_v[2] = 2 * p->w_gap * p->standstill * p->time_gap;
    } else {
        q_v[2] = -2 * p->w_speed * p->v_set;
    }
}

static void cost(const Params *p, int has_target, int use_ref, Condensed *c) {
    double q_m[NX][NX], q_v[NX];
    stage_cost(p, has_target, use_ref, q_m, q_v);
    memset(c->h, 0, sizeof c->h);
    memset(c->g0, 0, sizeof c->g0);
    memset(c->g_x0, 0, sizeof c->g_x0);
    for (int k = 0; k < N; k++) {
        const double *gk = c->gamma + k * NX * N, *pk = c->phi + k * NX * NX;
        double qg[NX][N], qp[NX][NX]; /* Q Gamma_k, Q Phi_k */
        for (int i = 0; i < NX; i++) {
            for (int j = 0; j < N; j++) {
                double s = 0.0;
                for (int q = 0; q < NX; q++) s += q_m[i][q] * gk[q * N + j];
                qg[i][j] = s;
            }
            for (int j = 0; j < NX; j++) {
                double s = 0.0;
                for (int q = 0; q < NX; q++) s += q_m[i][q] * pk[q * NX + j];
                qp[i][j] = s;
            }
        }
        for (int r = 0; r < N; r++) {
            for (int j = 0; j < N; j++) {
                double s = 0.0;
                for (int q = 0; q < NX; q++) s += gk[q * N + r] * qg[q][j];
                c->h[r * N + j] += s;
            }
            for (int j = 0; j < NX; j++) {
                double s = 0.0;
                for (int q = 0; q < NX; q++) s += gk[q * N + r] * qp[q][j];
                c->g_x0[r * NX + j] += s;
            }
            for (int q = 0; q < NX; q++) c->g0[r] += gk[q * N + r] * q_v[q];
        }
    }
    for (int k = 0; k < N; k++) { /* w_accel u_k^2 + w_jerk (u_k - u_{k-1})^2 */
        c->h[k * N + k] += 2 * p->w_accel + 2 * p->w_jerk;
        if (k > 0) {
            c->h[(k - 1) * N + k - 1] += 2 * p->w_jerk;
            c->h[k * N + k - 1] += -2 * p->w_jerk;
            c->h[(k - 1) * N + k] += -2 * p->w_jerk;
        }
    }
    for (int r = 0; r < N; r++)
        for (int j = 0; j < r; j++) /* symmetric to rounding, as the core makes it */
            c->h[r * N + j] = c->h[j * N + r] = 0.5 * (c->h[r * N + j] + c->h[j * N + r]);
    memset(c->g_u_prev, 0, sizeof c->g_u_prev);
    c->g_u_prev[0] = -2 * p->w_jerk;
    for (int j = 0; j < N; j++) /* g_ref[j][k] = -2 w_ref (Gamma_k row a)[j] */
        for (int k = 0; k < N; k++)
            c->g_ref[j * N + k] = use_ref ? -2 * p->w_ref * c->gamma[k * NX * N + 3 * N + j]
                                          : 0.0;
}

static void rows(const Params *p, int has_target, Condensed *c) {
    memset(c->a, 0, sizeof c->a);
    memset(c->b_x0, 0, sizeof c->b_x0);
    double dj = p->jerk * p->ts;
    for (int k = 0; k < N; k++) {
        c->a[(ROW_U_MAX + k) * N + k] = 1.0, c->b0[ROW_U_MAX + k] = p->a_max;
        c->a[(ROW_U_MIN + k) * N + k] = -1.0, c->b0[ROW_U_MIN + k] = -p->a_min;
    }
    for (int k = 1; k < N; k++) {
        int up = ROW_JERK_UP + k - 1, down = ROW_JERK_DOWN + k - 1;
        c->a[up * N + k] = 1.0, c->a[up * N + k - 1] = -1.0, c->b0[up] = dj;
        c->a[down * N + k] = -1.0, c->a[down * N + k - 1] = 1.0, c->b0[down] = dj;
    }
    for (int k = 0; k < N; k++) {
        const double *gk = c->gamma + k * NX * N, *pk = c->phi + k * NX * NX;
        int s = ROW_SAFETY + k, v = ROW_SPEED + k;
        /* gap - tg v + s >= ss  ->  -(gap - tg v)(u) <= (gap - tg v)(x0) - ss + s */
        for (int j = 0; j < N; j++) {
            c->a[s * N + j] = -(gk[0 * N + j] + -p->safe_tg * gk[2 * N + j]);
            c->a[v * N + j] = gk[2 * N + j]; /* v - r <= v_set */
        }
        for (int j = 0; j < NX; j++) {
            c->b_x0[s * NX + j] = pk[0 * NX + j] + -p->safe_tg * pk[2 * NX + j];
            c->b_x0[v * NX + j] = -pk[2 * NX + j];
        }
        c->b0[s] = -p->safe_ss, c->y_ub[s] = p->w_slack_safety, c->present[s] = has_target;
        c->b0[v] = p->v_set, c->y_ub[v] = p->w_slack_speed, c->present[v] = 1;
    }
    for (int r = 0; r < ROW_SAFETY; r++) c->y_ub[r] = INFINITY, c->present[r] = 1;
}

int condense(const Params *p, int has_target, int use_ref, Condensed *c) {
    double ad[NX][NX + 1];
    discretize(p->tau, p->ts, ad);
    prediction(ad, c->phi, c->gamma);
    cost(p, has_target, use_ref, c);
    if (!cholesky(c->h, c->h_chol)) return 0;
    rows(p, has_target, c);
    for (int i = 0; i < NROW; i++) cholesky_solve(c->h_chol, c->a + i * N, c->k + i * N);
    return 1;
}
