"""The predictor FMU's interface on the LSTM core: inputs -> step -> outputs (no FMI here).

One place for what turns the FMU's inputs into a call of
:meth:`predictor_core.LstmPredictor.step` and its prediction into the outputs
``a_pred_next`` and ``a_pred_1..a_pred_30`` on the MPC's 0.1 s grid (exact where the core
predicts a grid point, else interpolated). The FMU wrapper (``predictor_fmu.py``) and mil's
in-process reference loop (``mil/sim/reference.py``) both call it.
"""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np

if __package__:  # in the source tree (fmus.predictor.predictor_adapter): from the package
    from . import predictor_core
else:  # a flat module inside the FMU, staged beside predictor_core.py by fmus/build.py
    import predictor_core

#: Outputs a_pred_1..a_pred_K at t + k * GRID_STEP_S (the MPC grid, docs/contracts.md).
N_PRED = 30
GRID_STEP_S = 0.1
GRID_S = GRID_STEP_S * np.arange(1, N_PRED + 1)
#: The inputs (start value 0): name -> (unit, description).
INPUTS = {
    "x_sv_m": ("m", "SV position (centre, along the direction of travel)"),
    "v_sv_mps": ("m/s", "SV speed"),
    "a_sv_mps2": ("m/s2", "SV acceleration"),
    "x_pv_m": ("m", "PV position (centre, along the direction of travel)"),
    "v_pv_mps": ("m/s", "PV speed"),
    "d_m": ("m", "bumper-to-bumper distance SV to PV (the study's d)"),
}


class PredictorAdapter:
    """One predictor step on a :class:`~predictor_core.LstmPredictor`."""

    def __init__(self, core: predictor_core.LstmPredictor):
        self.core = core
        horizon = np.asarray(core.horizon_s, dtype=float)
        order = np.argsort(horizon)
        self._horizon_sorted, self._order = horizon[order], order
        # the MPC grid as a direct index into the core's horizon when every point is in it
        idx = [int(np.flatnonzero(np.isclose(horizon, t, atol=1e-9))[0])
               if np.any(np.isclose(horizon, t, atol=1e-9)) else -1 for t in GRID_S]
        self._grid_index = np.array(idx) if min(idx) >= 0 else None

    def to_grid(self, prediction: np.ndarray) -> np.ndarray:
        """Core horizon -> MPC grid: exact where the core predicts a grid point, else linear
        interpolation (held constant beyond the core's last horizon point)."""
        if self._grid_index is not None:
            return prediction[self._grid_index]
        return np.interp(GRID_S, self._horizon_sorted, prediction[self._order])

    def step(self, inputs: Mapping[str, float], step_size_s: float
             ) -> tuple[float, np.ndarray, bool, float]:
        """(a_pred_next, a_pred_1..a_pred_30, in_domain, domain_weight) after one ``doStep``
        from ``inputs`` (by name).

        One doStep is one frame of the sequence the LSTM was trained on: a step size other
        than the model's sample time raises ValueError (so does the core for a speed below
        standstill noise)."""
        if abs(step_size_s - self.core.sample_time_s) > 1e-6:
            raise ValueError(f"communication step {step_size_s!r} s differs from the model's "
                             f"sample time {self.core.sample_time_s!r} s (resources/lstm/"
                             "meta.json): the LSTM consumes one frame per step")
        prediction = self.core.step(dict(inputs))
        return (float(prediction[0]), self.to_grid(prediction), self.core.in_domain,
                self.core.domain_weight)
