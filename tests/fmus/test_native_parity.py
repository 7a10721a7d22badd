"""The native (C) FMUs equal the Python cores: plant to 1e-9, predictor to 1e-5, controller
command to 1e-6 m/s^2 (the same exact QP solver in both)."""
from __future__ import annotations

import numpy as np
import pytest
from fmu_test_support import FmuRunner
from test_fmu_parity import _controller_inputs, _predictor_parity, _scenario, plant_case

from fmus.controller.controller_core import MpcController, MpcParams
from fmus.native.build import build_native_all
from fmus.plant.plant_core import Plant, PlantParams
from fmus.predictor.predictor_core import write_random_resources

DT = 0.04


def _plant_case(native_fmu_paths, params, core, sc, n, dt=DT):
    return plant_case(native_fmu_paths["plant"], params, core, sc, n, dt)


def test_native_plant_equals_core(native_fmu_paths):
    params = {"x0_m": 0.0, "v0_mps": 28.0, "a0_mps2": 0.2, "tau_s": 0.6,
              "rolling_coeff": 0.01, "drag_per_m": 3e-4}
    core = Plant(PlantParams(tau_s=0.6, rolling_coeff=0.01, drag_per_m=3e-4),
                 x0_m=0.0, v0_mps=28.0, a0_mps2=0.2)
    worst = _plant_case(native_fmu_paths, params, core, _scenario(150), 150)
    assert worst == 0.0  # the same operations in the same order: bit for bit here


@pytest.mark.parametrize("dt", [0.04, 0.013])
def test_native_plant_equals_core_braking_to_standstill(native_fmu_paths, dt):
    """Hard braking from 8 m/s on a grade: the stop-within-a-step branch and the hold."""
    n = int(round(4.0 / dt))
    sc = _scenario(n, seed=4)
    sc["a_cmd_mps2"] = np.where(np.arange(n) * dt < 1.6, -7.0, 1.5)
    params = {"v0_mps": 8.0, "grade_rad": 0.05, "rolling_coeff": 0.012}
    core = Plant(PlantParams(grade_rad=0.05, rolling_coeff=0.012), v0_mps=8.0)
    _plant_case(native_fmu_paths, params, core, sc, n, dt)
    assert core.v_mps > 0.0  # it stopped and started again (covered both branches)


def test_native_predictor_equals_core(native_fmu_paths, predictor_resources):
    _predictor_parity(native_fmu_paths["predictor"], predictor_resources)


@pytest.mark.parametrize("shape", [
    {"hidden": 32, "head_units": 16, "horizon_s": [0.04, 0.25, 0.5, 1.0, 2.0, 2.5]},
    {"hidden": 24, "head_units": 0, "lstm_layers": 2, "fc_units": 40},
])
def test_native_predictor_other_shapes(tmp_path, shape):
    """Horizons off the MPC grid (interpolated, held beyond 2.5 s); two layers, no mid head."""
    res = write_random_resources(tmp_path / "res", seed=5, **shape)
    [result] = build_native_all(tmp_path / "out", predictor_resources=res, names=["predictor"])
    _predictor_parity(result.path, res, n=20)


def test_native_predictor_with_the_shipped_weights(tmp_path):
    from fmus.build import DEFAULT_PREDICTOR_RESOURCES

    if not (DEFAULT_PREDICTOR_RESOURCES / "weights.npz").is_file():
        pytest.skip("no shipped predictor weights yet (mil train exports them)")
    [result] = build_native_all(tmp_path / "out", names=["predictor"])
    _predictor_parity(result.path, DEFAULT_PREDICTOR_RESOURCES, n=60)


def _controller_parity(path, use_ref, n=120, params=None):
    """Max |a_cmd native - a_cmd core| over an input sequence (a closed loop of the plant
    core after a cut-in; both controllers see the same inputs); the solver status and the
    sample clock (solved or held) must agree at every step."""
    params = dict(params or {})
    seq = _controller_inputs(n)
    rng = np.random.default_rng(1)
    refs = np.clip(rng.normal(-0.5, 0.8, (n, 30)), -3, 1.5)
    fmu = FmuRunner(path, "ctl").initialize(use_ref=use_ref, **params)
    core = MpcController(MpcParams(**params))
    grid = core.params.ts_s * np.arange(1, 31)
    worst = 0.0
    try:
        for k, row in enumerate(seq):
            fmu.set(**row, **{f"a_ref_{i + 1}": refs[k, i] for i in range(30)})
            fmu.step(DT)
            ref = np.interp(grid, 0.1 * np.arange(1, 31), refs[k])  # as the Python wrapper
            r = core.step(*row.values(), ref if use_ref else None, DT)
            got = fmu.get("a_cmd_mps2", "solver_status", "fallback", "solve_time_s")
            worst = max(worst, abs(got["a_cmd_mps2"] - r.a_cmd_mps2))
            assert got["solver_status"] == r.status, k
            assert bool(got["fallback"]) == r.fallback
            assert (got["solve_time_s"] > 0) == r.solved
    finally:
        fmu.close()
    return worst


#: Both controllers solve the same condensed QP exactly with the same active-set method
#: from the same warm start: the commands agree to rounding (measured: ~1e-13 m/s^2).
PARITY_MPS2 = 1e-6


@pytest.mark.parametrize("use_ref", [False, True])
def test_native_controller_solves_the_same_qp(native_fmu_paths, use_ref):
    worst = _controller_parity(native_fmu_paths["controller"], use_ref,
                               params={"time_gap_s": 1.2})
    assert worst <= PARITY_MPS2


def test_native_controller_same_qp_other_parameters(native_fmu_paths):
    """Parameters that change every part of the QP (step, lag, limits, weights, clock);
    the reference is interpolated onto the 0.08 s grid."""
    params = {"ts_s": 0.08, "tau_s": 0.4, "a_min_mps2": -5.0, "jerk_max_mps3": 4.0,
              "w_gap": 0.2, "w_jerk": 2.0, "safe_time_gap_s": 1.0, "sample_period_s": 0.0,
              "v_set_mps": 28.0, "w_slack_safety": 30.0}
    assert _controller_parity(native_fmu_paths["controller"], True, n=80,
                              params=params) <= PARITY_MPS2


def test_native_predictor_domain_and_persistence(tmp_path):
    """in_domain / domain_weight and the blend towards persistence, as the Python FMU."""
    import json

    res = write_random_resources(tmp_path / "res", hidden=16, head_units=8, seed=2)
    meta = json.loads((res / "meta.json").read_text())
    n, i_v = len(meta["features"]), meta["features"].index("v_sv_mps")
    lo, hi = [-1e9] * n, [1e9] * n
    lo[i_v], hi[i_v] = 20.0, 40.0
    meta["domain"] = {"min": lo, "max": hi, "margin": [2.0] * n}
    (res / "meta.json").write_text(json.dumps(meta))
    [result] = build_native_all(tmp_path / "out", predictor_resources=res, names=["predictor"])
    _predictor_parity(result.path, res, n=20)  # inside and outside the envelope
    fmu = FmuRunner(result.path, "pred_domain").initialize()
    raw = {"x_sv_m": 0.0, "v_sv_mps": 30.0, "a_sv_mps2": -0.4, "x_pv_m": 30.0,
           "v_pv_mps": 29.0, "d_m": 25.0}
    try:
        got = []
        for v in (30.0, 19.0, 5.0):
            fmu.set(**{**raw, "v_sv_mps": v})
            fmu.step(DT)
            got.append(fmu.get("in_domain", "domain_weight", "a_pred_10", "a_pred_30"))
    finally:
        fmu.close()
    assert got[0]["in_domain"] and got[0]["domain_weight"] == 1.0
    assert not got[1]["in_domain"] and abs(got[1]["domain_weight"] - 0.5) < 1e-9
    assert got[2]["domain_weight"] == 0.0
    assert abs(got[2]["a_pred_10"] + 0.4) < 1e-9 and abs(got[2]["a_pred_30"] + 0.4) < 1e-9


def test_native_controller_same_commands_on_jumpy_inputs(native_fmu_paths):
    """Inputs that jump every step (target appearing and vanishing, gaps from 0.5 m,
    closing at up to 15 m/s, speeds above the set speed, accelerations beyond the limits):
    warm starts from unrelated QPs, saturated soft rows; the same commands and statuses in
    both."""
    rng = np.random.default_rng(7)
    n = 150
    fmu = FmuRunner(native_fmu_paths["controller"], "jumpy").initialize(
        use_ref=True, sample_period_s=0.0)
    core = MpcController(MpcParams(sample_period_s=0.0))
    worst = 0.0
    try:
        for _ in range(n):
            row = {"gap_m": rng.uniform(0.5, 120.0), "v_rel_mps": rng.uniform(-15.0, 10.0),
                   "v_mps": rng.uniform(0.0, 40.0), "a_mps2": rng.uniform(-4.0, 2.5),
                   "has_target": bool(rng.random() < 0.7)}
            refs = rng.uniform(-4.0, 2.0, 30)
            fmu.set(**row, **{f"a_ref_{i + 1}": refs[i] for i in range(30)})
            fmu.step(DT)
            r = core.step(*row.values(), refs, DT)
            got = fmu.get("a_cmd_mps2", "solver_status")
            worst = max(worst, abs(got["a_cmd_mps2"] - r.a_cmd_mps2))
            assert got["solver_status"] == r.status
    finally:
        fmu.close()
    assert worst <= PARITY_MPS2


def _driver_inputs(n, seed):
    """A cut-in seen by the driver: the PV drifts in from 1.5 m outside the lane, speeds
    that cross (closing, then opening), a gap that closes to contact, a target that comes
    and goes."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * DT
    v = np.clip(28.0 - 1.5 * t + np.cumsum(rng.normal(0, 0.05, n)), 0.0, None)
    v[t > 1.0] = np.clip(30.0 - 1.2 * t[t > 1.0], 0.0, None)  # closing in again, to a stop
    return {"gap_m": np.clip(25.0 - 4.0 * t + rng.normal(0, 0.2, n), -1.0, None),
            "v_rel_mps": rng.normal(-2.0, 1.5, n), "v_mps": v,
            "pv_v_mps": np.where(t < 1.0, 24.0 + 0.8 * t, 22.0),
            "pv_intrusion_m": np.clip(-1.5 + 0.9 * t, -1.5, 2.0) + rng.normal(0, 0.02, n),
            "has_target": (t > 0.8) & ~((t > 3.0) & (t < 3.5))}


@pytest.mark.parametrize("model", [1, 2])
@pytest.mark.parametrize("dt", [0.04, 0.013])
def test_native_driver_equals_core(native_fmu_paths, model, dt):
    """Both models (1: CCHD, 2: IDM), as the Python FMU's adapter steps them: bit for bit."""
    from fmus.driver.driver_adapter import OUTPUT_START, DriverAdapter

    n = int(round(6.0 / dt))
    inputs = _driver_inputs(n, seed=model)
    core = DriverAdapter(model, 27.0)
    fmu = FmuRunner(native_fmu_paths["driver"], "driver").initialize(model=model,
                                                                     v_desired_mps=27.0)
    names = list(OUTPUT_START)
    braked = False
    try:
        for k in range(n):
            values = {name: inputs[name][k] for name in inputs}
            fmu.set(**values)
            fmu.step(dt)
            expected = core.step({**values, "has_target": bool(values["has_target"])}, dt)
            got = fmu.get(*names)
            for name in names:
                assert float(got[name]) == float(expected[name]), (k, name)
            braked |= expected["a_cmd_mps2"] < -5.0
    finally:
        fmu.close()
    assert braked  # the case reaches hard braking (CCHD's full deceleration, IDM's gap term)
