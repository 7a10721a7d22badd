"""The UN R157 careful and competent human driver (CCHD): the core's timing, the `cchd`
system through the FMUs, and the avoidability criterion on hand-made cut-ins."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from mil_run_support import built_fmus

from fmus.driver.driver_core import G_MPS2, CchdDriver, IdmDriver
from mil.criteria import FAIL, PASS, Trace
from mil.criteria.avoidability import simulate_cchd
from mil.scenario import ReplayedVehicle, Scenario, Source, SvInit, load_scenario, write_scenario
from mil.scenario.model import derived_series
from mil.sim.jobs import run_job
from mil.sim.master import CoSimulation
from mil.sim.plan import prepare
from mil.sim.system import load_system

H = 0.04
V_SV, V_PV = 30.0, 20.0
LATERAL_START_S, LATERAL_SPEED_MPS = 1.0, 1.0  # the PV starts moving over at 1 m/s
PV_WIDTH_M = 1.8
# intrusion −1.5 m + 1 m/s (t − 1 s): the centre crosses (0.9 m) at 3.4 s
LANE_CHANGE_S = LATERAL_START_S + (1.5 + 0.5 * PV_WIDTH_M) / LATERAL_SPEED_MPS


def test_cchd_core_timing_and_braking_ramp():
    c = CchdDriver()
    t = 0.0
    while t < 3.0:
        c.observe(-1.5 + LATERAL_SPEED_MPS * max(0.0, t - LATERAL_START_S))
        c.advance(H)
        t += H
    # lateral movement exceeds 0.375 m at the first sample after 1.375 s: 1.40 s
    assert c.risk_at_s == pytest.approx(1.40)
    assert c.brake_at_s == pytest.approx(1.40 + 0.4 + 0.75)
    full = 0.774 * G_MPS2
    assert c.decel_at(c.brake_at_s - 0.01) == 0.0
    assert c.decel_at(c.brake_at_s + 0.3) == pytest.approx(0.5 * full)
    assert c.decel_at(c.brake_at_s + 2.0) == pytest.approx(full)
    assert c.command(closing=False) == 0.0


def test_idm_plan_brakes_when_closing_fast():
    idm = IdmDriver(v_desired_mps=30.0)
    assert idm.accel(200.0, 0.0, 30.0, has_target=False) == pytest.approx(0.0)
    plan = idm.plan(0.1 * np.arange(1, 31), 15.0, -8.0, 30.0, has_target=True)
    assert plan[0] < -3.0 and plan.shape == (30,)


def handmade_cutin(folder: Path, name: str, gap0_m: float, brake_at_s: float,
                   decel_mps2: float = 3.5) -> Path:
    """PV at 20 m/s moving over into the lane of an SV at 30 m/s (gap ``gap0_m`` at t = 0);
    the "recorded human" brakes with ``decel_mps2`` from ``brake_at_s`` (a late braker)."""
    t = np.round(np.arange(0.0, 10.0 + H / 2, H), 6)
    n, length_m, x_sv0 = len(t), 4.5, 100.0
    pv_x = x_sv0 + length_m + gap0_m + V_PV * t
    intrusion = np.minimum(-1.5 + LATERAL_SPEED_MPS * np.maximum(0.0, t - LATERAL_START_S), 2.0)
    sv_a = np.where(t >= brake_at_s, -decel_mps2, 0.0)
    traj = pd.DataFrame({
        "t_s": t, "leader_x_m": np.full(n, x_sv0 + 1000.0), "leader_v_mps": np.full(n, V_SV),
        "leader_in_lane": np.zeros(n, dtype=int), "pv_x_m": pv_x, "pv_v_mps": np.full(n, V_PV),
        "pv_in_lane": (t >= LANE_CHANGE_S - 1e-9).astype(int),
        "sv_x_m": x_sv0 + V_SV * t, "sv_v_mps": np.full(n, V_SV), "sv_a_mps2": sv_a,
        "sv_recorded": np.ones(n, dtype=int), "pv_intrusion_m": intrusion,
    })
    sc = Scenario(
        name=name, description="hand-made cut-in for the CCHD tests",
        source=Source("synthetic", "tests/test_cchd.py", 1, 1, 2, int(LANE_CHANGE_S * 25),
                      LANE_CHANGE_S, 25.0),
        step_size_s=H, duration_s=10.0, system="human",
        sv=SvInit(x_sv0, V_SV, 0.0, length_m), trajectory_file=f"{name}.csv", leader=None,
        pv=ReplayedVehicle(2, length_m),
        criteria={"no_collision": {}, "un_r157_avoidable": {}}, trajectory=traj)
    return write_scenario(sc, Path(folder) / f"{name}.yaml")


def _run(scenario_file: Path, system: str) -> dict:
    plan = prepare([str(scenario_file)], systems=[system], fmu_paths=built_fmus(),
                   out_dir=scenario_file.parent / f"report-{system}")
    return run_job(plan.jobs[0]).to_dict()


def _verdict(result: dict, name: str) -> dict:
    return next(v for v in result["verdicts"] if v["name"] == name)


def test_a_late_braker_fails_where_the_cchd_avoids(tmp_path):
    # CCHD: risk at 1.40 s, braking from 2.55 s, ~35 m of relative travel: avoids 45 m
    file = handmade_cutin(tmp_path, "avoidable", gap0_m=45.0, brake_at_s=LANE_CHANGE_S + 0.5)
    late = _run(file, "human")
    assert late["collision"] is not None
    assert late["status"] == FAIL
    avoid = _verdict(late, "un_r157_avoidable")
    assert avoid["status"] == FAIL and avoid["severity"] == "required"
    assert "CCHD avoids" in avoid["message"]
    cchd = _run(file, "cchd")  # the reference itself, through the driver FMU
    assert cchd["collision"] is None and cchd["status"] == PASS
    assert cchd["steps"] == 250  # ran to the end


def test_where_the_cchd_cannot_avoid_a_collision_is_no_avoidability_failure(tmp_path):
    file = handmade_cutin(tmp_path, "unavoidable", gap0_m=30.0, brake_at_s=LANE_CHANGE_S + 0.5)
    late = _run(file, "human")
    assert _verdict(late, "no_collision")["status"] == FAIL
    avoid = _verdict(late, "un_r157_avoidable")
    assert avoid["status"] == PASS and "CCHD cannot avoid" in avoid["message"]
    cchd = _run(file, "cchd")
    assert cchd["collision"] is not None
    # the run ended at the contact: nothing simulated after it
    assert cchd["steps"] < 250
    assert cchd["collision"]["impact_speed_mps"] > 0


def test_the_criterion_replays_what_the_cchd_system_does(tmp_path):
    for gap0, name in ((45.0, "a"), (30.0, "b")):
        sc = load_scenario(handmade_cutin(tmp_path, name, gap0_m=gap0, brake_at_s=99.0))
        res = CoSimulation(load_system("cchd"), built_fmus()).run(sc)
        signals = {**res.signals, **{c: sc.trajectory[c].to_numpy(float) for c in
                                     ("pv_x_m", "pv_v_mps", "pv_in_lane", "pv_intrusion_m",
                                      "leader_x_m", "leader_v_mps", "leader_in_lane")},
                   "pv_acquired": derived_series(sc, "pv_acquired")}
        tr = Trace(signals, H, LANE_CHANGE_S,
                   {"sv_x0_m": 100.0, "sv_v0_mps": V_SV, "sv_a0_mps2": 0.0, "sv_length_m": 4.5,
                    "pv_length_m": 4.5})
        out = simulate_cchd(tr)
        fmu_contact = np.flatnonzero(res.outputs["plant.collision"] > 0.5)
        assert out.collided == bool(fmu_contact.size)
        if out.collided:
            assert out.contact_t_s == pytest.approx(res.t_s[fmu_contact[0]])


def test_target_acquisition_and_the_human_oracle_reference(tmp_path):
    sc = load_scenario(handmade_cutin(tmp_path, "acq", gap0_m=45.0, brake_at_s=5.0))
    acquired = derived_series(sc, "pv_acquired")
    t = sc.trajectory["t_s"].to_numpy()
    # 0.3 m intrusion at t = 1 + 1.8 = 2.8 s, + 0.3 s perception delay rounded up to whole
    # steps (8 × 0.04 s); laneId only at 3.4 s
    assert t[np.flatnonzero(acquired)[0]] == pytest.approx(3.12)
    no_lateral = load_scenario(handmade_cutin(tmp_path, "acq2", 45.0, 5.0))
    no_lateral.trajectory = no_lateral.trajectory.drop(columns="pv_intrusion_m")
    assert t[np.flatnonzero(derived_series(no_lateral, "pv_acquired"))[0]] == \
        pytest.approx(LANE_CHANGE_S)
    future = derived_series(sc, "sv_a_future_5")  # 0.5 s ahead = 12.5 → 13 rows at 0.04 s
    a = sc.trajectory["sv_a_mps2"].to_numpy()
    assert future[0] == a[13] and future[-1] == a[-1] and len(future) == len(a)
    res = CoSimulation(load_system("mpc_human"), built_fmus()).run(sc)
    assert res.status == "ok"
    # the plant sees the PV from its acquisition on (before the laneId change)
    np.testing.assert_array_equal(res.outputs["plant.has_target"][:80] > 0.5,
                                  acquired[:80] > 0.5)
