/* Native plant: state of the SV (fmus/plant/plant_core.py, written once more in C and
 * tested against it to 1e-9, tests/fmus/test_native_parity.py). */
#ifndef MIL_PLANT_MODEL_H
#define MIL_PLANT_MODEL_H

typedef struct {
    double x_m, v_mps, a_act_mps2, a_mps2;
    int collided; /* latched: an in-lane vehicle ahead overlapped the SV */
} ModelState;

typedef struct {
    int unused;
} ModelConst;

#endif
