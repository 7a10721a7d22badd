"""FMU state: save, step on, restore, step again -> the same outputs (every FMU)."""
from __future__ import annotations

import numpy as np
import pytest
from fmu_test_support import FmuRunner

DT = 0.04


def _plant_inputs(k):
    t = k * DT
    return {"a_cmd_mps2": -2.0 * np.sin(t), "pv_x_m": 15.0 + 26.0 * t, "pv_v_mps": 26.0,
            "pv_length_m": 4.1, "pv_in_lane": k >= 5, "leader_x_m": 80.0 + 25.0 * t,
            "leader_v_mps": 25.0, "leader_in_lane": True}


def _controller_inputs(k):
    return {"gap_m": 12.0 + 0.3 * k, "v_rel_mps": -3.0 + 0.05 * k, "v_mps": 30.0 - 0.05 * k,
            "a_mps2": -0.1 * k, "has_target": True,
            **{f"a_ref_{i}": -0.5 - 0.01 * i for i in range(1, 31)}}


def _predictor_inputs(k):
    t = k * DT
    return {"x_sv_m": 30.0 * t, "v_sv_mps": 30.0 - 0.2 * t, "a_sv_mps2": -0.2,
            "x_pv_m": 15.0 + 27.0 * t, "v_pv_mps": 27.0, "d_m": 15.0 - 3.0 * t - 4.35}


def _driver_inputs(k):
    """The CCHD perceives the PV's drift at 0.12 s: its plan ramps up over t + 1.0 s."""
    t = k * DT
    return {"gap_m": 20.0 - 2.0 * t, "v_rel_mps": -3.0, "v_mps": 28.0 - 0.1 * k,
            "pv_v_mps": 24.0, "pv_intrusion_m": -1.5 + 4.0 * t, "has_target": k > 3}


CASES = {
    "plant": (_plant_inputs, ("x_m", "v_mps", "a_mps2", "gap_m", "ttc_s", "collision"), {}),
    "controller": (_controller_inputs, ("a_cmd_mps2", "solver_status", "fallback"),
                   {"use_ref": True}),
    "predictor": (_predictor_inputs, ("a_pred_next", "a_pred_10", "a_pred_30"), {}),
    "driver": (_driver_inputs, ("a_cmd_mps2", "risk_perceived", "a_plan_10", "a_plan_30"),
               {}),
}


def _run(fmu, inputs, names, k0, k1):
    out = []
    for k in range(k0, k1):
        fmu.set(**inputs(k))
        fmu.step(DT)
        out.append(fmu.get(*names))
    return out


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("serialize", [False, True])
def test_restore_reproduces_outputs(fmu_paths, name, serialize):
    inputs, names, params = CASES[name]
    fmu = FmuRunner(fmu_paths[name], f"{name}_state").initialize(**params)
    try:
        _run(fmu, inputs, names, 0, 10)
        state = fmu.fmu.getFMUstate()
        t_saved = fmu.time
        if serialize:
            blob = fmu.fmu.serializeFMUstate(state)
            fmu.fmu.freeFMUstate(state)
            state = fmu.fmu.deSerializeFMUstate(blob)
        first = _run(fmu, inputs, names, 10, 25)
        # change the instance further so that restoring has something to undo
        _run(fmu, inputs, names, 25, 30)
        fmu.fmu.setFMUstate(state)
        fmu.time = t_saved
        again = _run(fmu, inputs, names, 10, 25)
        fmu.fmu.freeFMUstate(state)
        assert again == first
        assert first[0] != first[-1]  # the outputs did evolve
    finally:
        fmu.close()


def test_restore_covers_internal_state_not_only_variables(fmu_paths):
    """Restoring into a *fresh* instance carries the LSTM memory / MPC warm start along."""
    inputs, names, _ = CASES["predictor"]
    a = FmuRunner(fmu_paths["predictor"], "pred_a").initialize()
    b = FmuRunner(fmu_paths["predictor"], "pred_b").initialize()
    try:
        _run(a, inputs, names, 0, 20)
        blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
        b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
        assert _run(a, inputs, names, 20, 30) == _run(b, inputs, names, 20, 30)
    finally:
        a.close()
        b.close()


@pytest.mark.parametrize("name", list(CASES))
def test_final_values_readable_after_terminate(fmu_paths, name):
    """FMI 2.0 allows fmi2Get* after fmi2Terminate; the FMUs keep their final values."""
    inputs, names, params = CASES[name]
    fmu = FmuRunner(fmu_paths[name], f"{name}_final").initialize(**params)
    try:
        final = _run(fmu, inputs, names, 0, 5)[-1]
        fmu.fmu.terminate()
        assert fmu.get(*names) == final
    finally:
        fmu.close(terminate=False)
