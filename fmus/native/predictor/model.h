/* Native predictor: the streaming LSTM of fmus/predictor/predictor_core.py in C. */
#ifndef MIL_PREDICTOR_MODEL_H
#define MIL_PREDICTOR_MODEL_H

#include "lstm_dims.h" /* generated from resources/lstm */

typedef struct {
    double h[LSTM_LAYERS][HIDDEN], c[LSTM_LAYERS][HIDDEN];
    double steps;
} ModelState;

typedef struct {
    DENSE_WEIGHT_T *w_in; double *b_in;               /* fc_in, input-major */
    float *w_cat_t[LSTM_LAYERS];                      /* [in + hidden][4 hidden], float32 */
    double *b[LSTM_LAYERS];                           /* gate bias, pre-scaled */
    DENSE_WEIGHT_T *w_mid, *w_out;                    /* head, input-major (w_out de-normalised) */
    double *b_mid, *b_out;
    void *blob;
} ModelConst;

#endif
