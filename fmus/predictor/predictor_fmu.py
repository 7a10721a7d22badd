"""FMI 2.0 co-simulation wrapper of the LSTM predictor (delegates to predictor_core).

Built by ``fmus/build.py`` into ``predictor.fmu``; inside the FMU this file is
``mil_predictor_fmu.py`` and imports the flat modules ``predictor_core`` and
``mil_predictor_fmi`` (a copy of ``fmus/fmi_base.py``); the weights are in the FMU's
``resources/lstm/`` (``weights.npz`` + ``meta.json``). Each ``doStep`` feeds the inputs at
the step's start to the streaming LSTM (one frame; the model's sample time is 0.04 s) and
publishes its predictions. Variables: docs/fmus.md.
"""
from __future__ import annotations

from pathlib import Path

import mil_predictor_fmi as fmi_base
import numpy as np
import predictor_core

#: Outputs a_pred_1..a_pred_K at t + k * GRID_STEP_S (the MPC grid, docs/contracts.md).
N_PRED = 30
GRID_STEP_S = 0.1
GRID_S = GRID_STEP_S * np.arange(1, N_PRED + 1)
RESOURCE_SUBDIR = "lstm"

INPUTS = {
    "x_sv_m": ("m", "SV position (centre, along the direction of travel)"),
    "v_sv_mps": ("m/s", "SV speed"),
    "a_sv_mps2": ("m/s2", "SV acceleration"),
    "x_pv_m": ("m", "PV position (centre, along the direction of travel)"),
    "v_pv_mps": ("m/s", "PV speed"),
    "d_m": ("m", "bumper-to-bumper distance SV to PV (the study's d)"),
}


class MilPredictor(fmi_base.DeclaredSlave):
    description = ("LSTM predictor of the subject vehicle's human-like acceleration during a "
                   "cut-in (numpy inference of the weights in resources/lstm)")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        folder = Path(self.resources or ".") / RESOURCE_SUBDIR
        # FileNotFoundError / ValueError name the missing or bad file: instantiate fails
        # with that message (pythonfmu logs the exception).
        self._core = predictor_core.LstmPredictor.load(folder)
        horizon = np.asarray(self._core.horizon_s, dtype=float)
        order = np.argsort(horizon)
        self._horizon_sorted, self._order = horizon[order], order
        # the MPC grid as a direct index into the core's horizon when every point is in it
        idx = [int(np.flatnonzero(np.isclose(horizon, t, atol=1e-9))[0])
               if np.any(np.isclose(horizon, t, atol=1e-9)) else -1 for t in GRID_S]
        self._grid_index = np.array(idx) if min(idx) >= 0 else None

        for name in INPUTS:
            setattr(self, name, 0.0)
        self.a_pred_next = 0.0
        self.in_domain = True
        self.domain_weight = 1.0
        self._pred = np.zeros(N_PRED)
        d = self._decl = fmi_base.Declarations(self)
        for name, (unit, text) in INPUTS.items():
            d.real_input(name, text, unit)
        d.real_output("a_pred_next", f"predicted SV acceleration {horizon[0]:g} s ahead "
                      "(the model's first horizon point)", "m/s2")
        d.boolean_output("in_domain", "true while every input feature lies inside the "
                         "training envelope (resources/lstm/meta.json domain); outside it the "
                         "predictions blend towards persistence (docs/fmus.md)")
        d.real_output("domain_weight", "weight of the LSTM in the blend with persistence: 1 "
                      "inside the envelope, 0 a margin beyond it", "1")
        for k in range(1, N_PRED + 1):
            d.real_output(f"a_pred_{k}", f"predicted SV acceleration at t + {k * GRID_STEP_S:.1f}"
                          " s", "m/s2", getter=lambda i=k - 1: float(self._pred[i]))

    def to_xml(self, model_options=None):
        root = super().to_xml(model_options or {})
        deps = {name: () for name in self._decl.outputs}  # computed in doStep only
        return fmi_base.complete_model_description(root, self._decl.units, deps, deps)

    def _to_grid(self, prediction: np.ndarray) -> np.ndarray:
        """Core horizon -> MPC grid: exact where the core predicts a grid point, else linear
        interpolation (held constant beyond the core's last horizon point)."""
        if self._grid_index is not None:
            return prediction[self._grid_index]
        return np.interp(GRID_S, self._horizon_sorted, prediction[self._order])

    # -- FMI (every method C calls is an fmi_entry: errors are logged, then fmi2Fatal) ----
    # set_/get_* and terminate: fmi_base.DeclaredSlave
    @fmi_base.fmi_entry
    def do_step(self, current_time, step_size):
        # one doStep = one frame of the sequence the LSTM was trained on
        if abs(step_size - self._core.sample_time_s) > 1e-6:
            raise ValueError(f"communication step {step_size!r} s differs from the model's "
                             f"sample time {self._core.sample_time_s!r} s (resources/lstm/"
                             "meta.json): the LSTM consumes one frame per step")
        raw = {name: getattr(self, name) for name in INPUTS}
        # speeds down to -SPEED_TOLERANCE_MPS are standstill noise; lower ones raise here
        prediction = self._core.step(raw)
        self.a_pred_next = float(prediction[0])
        self.domain_weight = self._core.domain_weight
        self.in_domain = self._core.in_domain
        self._pred = self._to_grid(prediction)
        return True

    @fmi_base.fmi_entry
    def _get_fmu_state(self):
        return {"vars": self._decl.values(self._decl.inputs), "core": self._core.get_state(),
                "a_pred_next": self.a_pred_next, "pred": self._pred.copy(),
                "in_domain": self.in_domain, "domain_weight": self.domain_weight}

    @fmi_base.fmi_entry
    def _set_fmu_state(self, state):
        self._restore_vars(state)
        self._core.set_state(state["core"])
        self.a_pred_next = float(state["a_pred_next"])
        self._pred = np.array(state["pred"], dtype=float)
        self.in_domain = bool(state.get("in_domain", True))
        self.domain_weight = float(state.get("domain_weight", 1.0))
