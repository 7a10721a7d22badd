/* Native driver: the careful and competent human driver's state (fmus/driver/driver_core.py,
 * CchdDriver; written once more in C and tested against it,
 * tests/fmus/test_native_parity.py). The IDM has no state. */
#ifndef MIL_DRIVER_MODEL_H
#define MIL_DRIVER_MODEL_H

typedef struct {
    double t_s;        /* the driver's clock: the sum of its steps */
    double lateral0_m; /* the cut-in vehicle's intrusion at the first step */
    double risk_at_s;  /* when its movement exceeded the wandering distance */
    int has_lateral0, has_risk;
} ModelState;

typedef struct {
    int unused;
} ModelConst;

#endif
