"""The native (C) FMUs equal the Python cores: plant to 1e-9, predictor to 1e-5, controller
command to 1e-3 m/s^2 (different QP solver: docs/fmus.md)."""
from __future__ import annotations

import numpy as np
import pytest
from fmu_test_support import FmuRunner
from test_fmu_parity import PLANT_OUTPUTS, _predictor_parity, _scenario

from fmus.native.build import build_native_all
from fmus.plant.plant_core import Plant, PlantParams, bumper_distance_m
from fmus.predictor.predictor_core import write_random_resources

DT = 0.04


def _plant_case(native_fmu_paths, params, core, sc, n, dt=DT):
    fmu = FmuRunner(native_fmu_paths["plant"], "plant").initialize(**params)
    worst = 0.0
    try:
        for k in range(n):
            inputs = {name: sc[name][k] for name in sc}
            fmu.set(**inputs)
            leader = (inputs["leader_x_m"], inputs["leader_v_mps"], inputs["leader_length_m"],
                      bool(inputs["leader_in_lane"]))
            pv = (inputs["pv_x_m"], inputs["pv_v_mps"], inputs["pv_length_m"],
                  bool(inputs["pv_in_lane"]))
            s = core.sense(leader, pv)
            expected = {"x_m": core.x_m, "v_mps": core.v_mps, "a_mps2": core.a_mps2,
                        "gap_m": s.gap_m, "v_rel_mps": s.v_rel_mps, "ttc_s": s.ttc_s,
                        "thw_s": s.thw_s, "has_target": s.has_target,
                        "collision": core.collided or s.overlap,
                        "pv_d_m": bumper_distance_m(core.x_m, core.params.length_m, pv[0],
                                                    pv[2])}
            got = fmu.get(*PLANT_OUTPUTS)
            for name in PLANT_OUTPUTS:
                a, b = float(got[name]), float(expected[name])
                err = abs(a - b) / max(abs(a), abs(b), 1.0)
                assert err <= 1e-9, (k, name, a, b)
                worst = max(worst, err)
            fmu.step(dt)
            core.step(inputs["a_cmd_mps2"], dt, leader, pv)
    finally:
        fmu.close()
    return worst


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
