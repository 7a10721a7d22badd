/* The MPC's QP solver: fmus/controller/controller_active_set.py in C (see there). */
#include <math.h>
#include <string.h>

#include "active_set.h"

#define N HORIZON
#define M NROW

typedef struct {
    const double *a, *k;
    int rows[N], f;   /* the free set F in order */
    double l[N][N];   /* lower Cholesky factor of M_FF */
} Factor;

static double dot(const double *x, const double *y, int n) {
    double s = 0.0;
    for (int i = 0; i < n; i++) s += x[i] * y[i];
    return s;
}

static void column(const Factor *fa, int i, double *out) { /* M_Fi */
    for (int r = 0; r < fa->f; r++) out[r] = dot(fa->k + fa->rows[r] * N, fa->a + i * N, N);
}

static void forward(const Factor *fa, const double *rhs, double *x) { /* L^-1 rhs */
    for (int r = 0; r < fa->f; r++) x[r] = (rhs[r] - dot(fa->l[r], x, r)) / fa->l[r][r];
}

static void backward(const Factor *fa, const double *rhs, double *x) { /* L'^-1 rhs */
    for (int r = fa->f - 1; r >= 0; r--) {
        double s = 0.0;
        for (int c = r + 1; c < fa->f; c++) s += fa->l[c][r] * x[c];
        x[r] = (rhs[r] - s) / fa->l[r][r];
    }
}

static void factor_solve(const Factor *fa, const double *rhs, double *x) { /* M_FF^-1 rhs */
    double w[N];
    forward(fa, rhs, w);
    backward(fa, w, x);
}

static int try_add(Factor *fa, int i) {
    int f = fa->f;
    if (f >= N) return 0; /* N independent rows span the command space */
    double m_fi[N], w[N];
    column(fa, i, m_fi);
    forward(fa, m_fi, w);
    double m_ii = dot(fa->a + i * N, fa->k + i * N, N);
    double schur = m_ii - dot(w, w, f);
    if (!(schur > AS_DEPENDENCE_TOL * m_ii)) return 0;
    memcpy(fa->l[f], w, sizeof(double) * f);
    fa->l[f][f] = sqrt(schur);
    fa->rows[f] = i;
    fa->f = f + 1;
    return 1;
}

static int position(const Factor *fa, int i) {
    for (int r = 0; r < fa->f; r++)
        if (fa->rows[r] == i) return r;
    return -1;
}

/* Row j leaves F: the rows before it keep their factor rows, the rows after it are added
 * again in order; one that rounding made dependent goes to its nearer bound. */
static void leave(Factor *fa, int j, double *y, const double *ub, unsigned char *in_f) {
    int pos = position(fa, j), rest[N], n_rest = fa->f - pos - 1;
    memcpy(rest, fa->rows + pos + 1, sizeof(int) * n_rest);
    fa->f = pos;
    in_f[j] = 0;
    for (int r = 0; r < n_rest; r++)
        if (!try_add(fa, rest[r])) {
            int q = rest[r];
            in_f[q] = 0;
            y[q] = ub[q] - y[q] < y[q] ? ub[q] : 0.0;
        }
}

/* Largest t <= limit with 0 <= y + t d <= ub on F; *blocking: the row that stops it. */
static double ratio(const Factor *fa, const double *y, const double *ub, const double *d,
                    double limit, int *blocking) {
    double t = limit;
    *blocking = -1;
    for (int r = 0; r < fa->f; r++) {
        int j = fa->rows[r];
        double tj;
        if (d[r] < 0.0) tj = y[j] / -d[r];
        else if (d[r] > 0.0) tj = (ub[j] - y[j]) / d[r];
        else continue;
        if (tj < t) t = tj, *blocking = j;
    }
    return t > 0.0 ? t : 0.0;
}

/* Row i, violated, depends on F: along the null direction of M until a multiplier of F
 * (or y_i) reaches a bound. 1: i joined F; 0: y_i went to its other bound; -1: unbounded
 * (the hard rows cannot all hold). */
static int null_step(Factor *fa, int i, double *y, const double *ub, unsigned char *in_f) {
    double sigma = y[i] == 0.0 ? 1.0 : -1.0, m_fi[N], d[N];
    column(fa, i, m_fi);
    factor_solve(fa, m_fi, d);
    for (int r = 0; r < fa->f; r++) d[r] *= -sigma;
    int j;
    double t = ratio(fa, y, ub, d, ub[i], &j);
    if (!isfinite(t)) return -1;
    for (int r = 0; r < fa->f; r++) y[fa->rows[r]] += t * d[r];
    y[i] += sigma * t;
    if (j < 0) {
        y[i] = sigma > 0 ? ub[i] : 0.0;
        return 0;
    }
    y[j] = d[position(fa, j)] < 0 ? 0.0 : ub[j];
    leave(fa, j, y, ub, in_f); /* j leaves F, and i, now independent of F, joins it */
    if (!try_add(fa, i)) return -1;
    in_f[i] = 1;
    return 1;
}

static void primal(const double *a, const double *k, const double *u_free, const double *b,
                   const double *y, double *u, double *slack) {
    memcpy(u, u_free, sizeof(double) * N);
    for (int i = 0; i < M; i++)
        if (y[i] != 0.0)
            for (int c = 0; c < N; c++) u[c] -= y[i] * k[i * N + c];
    for (int i = 0; i < M; i++) slack[i] = b[i] - dot(a + i * N, u, N);
}

int as_solve(const double *a, const double *k, const double *u_free, const double *b,
             const double *ub, const unsigned char *present, double *y,
             unsigned char *freeset, int max_iter, double *u, double *slack, int *iterations) {
    Factor fa;
    fa.a = a, fa.k = k, fa.f = 0;
    unsigned char in_f[M];
    for (int i = 0; i < M; i++) {
        y[i] = present[i] ? fmin(fmax(y[i], 0.0), ub[i]) : 0.0;
        in_f[i] = 0;
    }
    for (int i = 0; i < M; i++)
        if (freeset[i] && present[i]) {
            if (try_add(&fa, i)) in_f[i] = 1;
            else y[i] = 0.0;
        }
    for (int i = 0; i < M; i++)
        if (!in_f[i] && present[i] && y[i] < ub[i]) y[i] = 0.0; /* off F: at a bound */
    int need_step = fa.f > 0, converged = 0, it = 0;
    double p[N], rhs[N];
    while (it < max_iter) {
        it++;
        primal(a, k, u_free, b, y, u, slack);
        if (!need_step) { /* at the minimum over F: free the most violated row */
            int i = -1;
            double worst = -INFINITY;
            for (int q = 0; q < M; q++) {
                if (in_f[q] || !present[q]) continue;
                double v = y[q] > 0.0 ? slack[q] : -slack[q]; /* saturated: slack; at 0: -slack */
                if (v > worst) worst = v, i = q;
            }
            if (!(worst > AS_OPT_TOL)) {
                converged = 1;
                break;
            }
            if (!try_add(&fa, i)) {
                int status = null_step(&fa, i, y, ub, in_f);
                if (status < 0) break;
                need_step = status > 0;
                continue;
            }
            in_f[i] = 1; /* then the step below, from this slack */
        }
        /* to the minimum over F: M_FF p = -slack_F */
        for (int r = 0; r < fa.f; r++) rhs[r] = -slack[fa.rows[r]];
        factor_solve(&fa, rhs, p);
        int j;
        double t = ratio(&fa, y, ub, p, 1.0, &j);
        for (int r = 0; r < fa.f; r++) y[fa.rows[r]] += t * p[r];
        need_step = j >= 0;
        if (need_step) { /* a multiplier reached its bound: it leaves F */
            y[j] = p[position(&fa, j)] < 0 ? 0.0 : ub[j];
            leave(&fa, j, y, ub, in_f);
        }
    }
    primal(a, k, u_free, b, y, u, slack);
    memcpy(freeset, in_f, sizeof in_f);
    *iterations = it;
    return converged;
}
