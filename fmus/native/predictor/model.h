/* Native predictor: the streaming LSTM of fmus/predictor/predictor_core.py in C. */
#ifndef MIL_PREDICTOR_MODEL_H
#define MIL_PREDICTOR_MODEL_H

#include "lstm_dims.h" /* generated from resources/lstm */

typedef struct {
    double h[LSTM_LAYERS][HIDDEN], c[LSTM_LAYERS][HIDDEN];
    double steps;
    /* self-assessment (predictor_assessment.SelfAssessment): the net's predictions and a(t)
     * of the last frames (ring buffers), weighted squared errors (net, persistence), their
     * weighted count, the weights and the frames seen */
    double sa_net_hist[SA_DEPTH][N_OUT], sa_a_hist[SA_DEPTH + 1];
    double sa_sse[3][N_OUT], sa_sw[N_OUT], sa_weight[N_OUT];
    double sa_frames;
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
