/* The master's stepping loop in C (mil/sim/stepper.py loads it through ctypes).
 *
 * The same algorithm as mil/sim/master.py's Python loop, call for call: at each
 * communication point every FMU, in step order, gets its inputs gathered from the value
 * vector and its outputs read back into it; then every FMU does doStep(t_k, h). Only the
 * per-step work is here (fmpy instantiates, initialises and frees the FMUs), so one step
 * costs the FMUs' own time plus ~1 us instead of ~35 us of Python and ctypes. */
#include <math.h>
#include <stddef.h>

typedef int (*set_real_t)(void *, const unsigned *, size_t, const double *);
typedef int (*get_real_t)(void *, const unsigned *, size_t, double *);
typedef int (*set_int_t)(void *, const unsigned *, size_t, const int *);
typedef int (*get_int_t)(void *, const unsigned *, size_t, int *);
typedef int (*do_step_t)(void *, double, double, int);

enum { REAL, INTEGER, BOOLEAN, N_TYPES };
/* what failed: mil/sim/stepper.py's CALLS */
enum { CALL_DO_STEP, CALL_SET = 1, CALL_GET = 1 + N_TYPES };
enum { LOOP_OK, LOOP_COLLISION, LOOP_FMI_ERROR, LOOP_NAN };

typedef struct {
    size_t n;
    const unsigned *vr;
    const long long *slot; /* index of each value in the value vector */
    void *buf;             /* n values: double (Real), int (Integer, Boolean) */
} Port;

typedef struct {
    void *component;
    void *set[N_TYPES], *get[N_TYPES]; /* fmi2Set/Get Real, Integer, Boolean */
    do_step_t do_step;
    Port in[N_TYPES], out[N_TYPES];
} Slave;

typedef struct {
    Slave *slaves; /* in step order */
    int n_slaves;
    double *vec;   /* every output, then this step's scenario inputs */
    long long n_out, n_series;
    const double *series; /* (steps + 1) x n_series, row-major */
    double *record;       /* (steps + 1) x n_out, row-major */
    long long contact_slot; /* the collision signal's slot, -1 without one */
    double h;
    /* the failure, for the Python side's message */
    int fail_slave, fail_call, fail_status;
    long long steps; /* communication steps completed */
} Loop;

/* which function failed, and how: recorded for the Python side, which raises like fmpy */
static int failed(Loop *L, int slave, int call, int status) {
    L->fail_slave = slave;
    L->fail_call = call;
    L->fail_status = status;
    return LOOP_FMI_ERROR;
}

/* inputs from the value vector: Integer rounded (np.rint), Boolean as vec > 0.5 */
static int set_inputs(Loop *L, int i) {
    Slave *s = &L->slaves[i];
    for (int t = 0; t < N_TYPES; t++) {
        Port *p = &s->in[t];
        if (!p->n) continue;
        int status;
        if (t == REAL) {
            double *real = p->buf;
            for (size_t j = 0; j < p->n; j++) real[j] = L->vec[p->slot[j]];
            status = ((set_real_t)s->set[t])(s->component, p->vr, p->n, real);
        } else {
            int *ints = p->buf;
            for (size_t j = 0; j < p->n; j++) {
                double v = L->vec[p->slot[j]];
                ints[j] = t == INTEGER ? (int)rint(v) : v > 0.5;
            }
            status = ((set_int_t)s->set[t])(s->component, p->vr, p->n, ints);
        }
        if (status > 1) return failed(L, i, CALL_SET + t, status);
    }
    return LOOP_OK;
}

static int get_outputs(Loop *L, int i) {
    Slave *s = &L->slaves[i];
    for (int t = 0; t < N_TYPES; t++) {
        Port *p = &s->out[t];
        if (!p->n) continue;
        int status;
        if (t == REAL) {
            double *real = p->buf;
            status = ((get_real_t)s->get[t])(s->component, p->vr, p->n, real);
            if (status <= 1)
                for (size_t j = 0; j < p->n; j++) L->vec[p->slot[j]] = real[j];
        } else {
            int *ints = p->buf;
            status = ((get_int_t)s->get[t])(s->component, p->vr, p->n, ints);
            if (status <= 1)
                for (size_t j = 0; j < p->n; j++) L->vec[p->slot[j]] = (double)ints[j];
        }
        if (status > 1) return failed(L, i, CALL_GET + t, status);
    }
    return LOOP_OK;
}

/* communication point t_k: FMU by FMU in step order, inputs then outputs; then the row is
 * recorded (not when an output is NaN: LOOP_NAN, the Python side names it) */
int mil_exchange(Loop *L, long long k) {
    for (long long j = 0; j < L->n_series; j++)
        L->vec[L->n_out + j] = L->series[k * L->n_series + j];
    for (int i = 0; i < L->n_slaves; i++) {
        int rc = set_inputs(L, i);
        if (rc == LOOP_OK) rc = get_outputs(L, i);
        if (rc != LOOP_OK) return rc;
    }
    for (long long j = 0; j < L->n_out; j++)
        if (isnan(L->vec[j])) return LOOP_NAN;
    for (long long j = 0; j < L->n_out; j++) L->record[k * L->n_out + j] = L->vec[j];
    return LOOP_OK;
}

/* steps k0 .. k1 - 1: every FMU does doStep(k h, h) (Jacobi), then the exchange at
 * t_(k+1); stops early at an error or at the collision signal */
int mil_advance(Loop *L, long long k0, long long k1) {
    for (long long k = k0; k < k1; k++) {
        double t_k = (double)k * L->h;
        for (int i = 0; i < L->n_slaves; i++) {
            Slave *s = &L->slaves[i];
            int status = s->do_step(s->component, t_k, L->h, 1);
            if (status > 1) return failed(L, i, CALL_DO_STEP, status);
        }
        L->steps = k + 1;
        int rc = mil_exchange(L, k + 1);
        if (rc != LOOP_OK) return rc;
        if (L->contact_slot >= 0 && L->vec[L->contact_slot] > 0.5) return LOOP_COLLISION;
    }
    return LOOP_OK;
}
