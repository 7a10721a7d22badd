"""MPC core: limits, soft safety constraints, reference tracking, fallback, state."""
from __future__ import annotations

import numpy as np
import pytest

from fmus.controller.controller_core import (
    STATUS_FAILED,
    STATUS_SOLVED,
    MpcController,
    MpcParams,
    discretize,
)
from fmus.plant.plant_core import Plant, PlantParams

DT = 0.04


def _closed_loop(ctl, plant, pv, steps, cut_in_step=0, a_ref=None):
    """Drive the core with the plant core; pv = (x0, v, length). Returns per-step records."""
    x_pv, v_pv, len_pv = pv
    rows = []
    for i in range(steps):
        vehicle = (x_pv, v_pv, len_pv, i >= cut_in_step)
        s = plant.sense(None, vehicle)
        r = ctl.step(s.gap_m, s.v_rel_mps, plant.v_mps, plant.a_mps2, s.has_target, a_ref, DT)
        rows.append((s, r, plant.v_mps))
        plant.step(r.a_cmd_mps2, DT, None, vehicle)
        x_pv += v_pv * DT
    return rows


def _max_command_rate(cmds, start=None) -> float:
    """Largest |change of command| / time since the command last changed [m/s^3]: the MPC
    holds its command between samples, so changes come in steps of one sample period."""
    u = list(cmds) if start is None else [start, *cmds]
    rate, last = 0.0, 0
    for i in range(1, len(u)):
        if u[i] != u[i - 1]:
            rate = max(rate, abs(u[i] - u[i - 1]) / ((i - last) * DT))
            last = i
    return rate


def test_prediction_model_matches_the_plant():
    ad, bd = discretize(0.5, 0.1)
    x0 = np.array([30.0, -2.0, 25.0, 0.7])
    u = -1.5
    x1 = ad @ x0 + bd * u
    plant = Plant(PlantParams(tau_s=0.5), v0_mps=25.0, a0_mps2=0.7)
    plant.step(u, 0.1)
    assert x1[2] == pytest.approx(plant.v_mps, abs=1e-12)
    assert x1[3] == pytest.approx(plant.a_mps2, abs=1e-12)
    # gap shrinks by the SV's travel beyond the target's (target at 25 - 2 m/s)
    assert x1[0] == pytest.approx(30.0 + 23.0 * 0.1 - plant.x_m, abs=1e-12)


def test_tracks_set_speed_without_target_within_limits():
    p = MpcParams(v_set_mps=30.0)
    ctl = MpcController(p)
    plant = Plant(v0_mps=24.0)
    cmds = [r.a_cmd_mps2 for _, r, _ in _closed_loop(ctl, plant, (1e4, 30.0, 4.0), 500, 10**9)]
    assert plant.v_mps == pytest.approx(30.0, abs=0.3)
    assert max(cmds) <= p.a_max_mps2 + 1e-12
    assert _max_command_rate(cmds) <= p.jerk_max_mps3 + 1e-6


def test_cut_in_stays_feasible_and_respects_iso_limits():
    p = MpcParams()
    ctl = MpcController(p)
    plant = Plant(v0_mps=30.0)
    # PV cuts in 8 m ahead, 3 m/s slower: the safety gap (2 m + 0.8 s * v) is violated
    rows = _closed_loop(ctl, plant, (2.3 + 8.0 + 2.05, 27.0, 4.1), 250)
    statuses = {r.status for _, r, _ in rows}
    assert STATUS_FAILED not in statuses
    cmds = np.array([r.a_cmd_mps2 for _, r, _ in rows])
    assert cmds.min() >= p.a_min_mps2 - 1e-12
    assert cmds.min() < -2.0  # it does brake
    assert _max_command_rate(cmds, start=0.0) <= p.jerk_max_mps3 + 1e-6
    assert not plant.collided
    final_gap = rows[-1][0].gap_m
    assert final_gap >= p.safe_standstill_m + p.safe_time_gap_s * plant.v_mps - 0.5


def test_safety_slack_is_zero_when_the_constraint_can_be_met():
    ctl = MpcController()
    ctl.step(60.0, 0.0, 25.0, 0.0, True)
    assert np.max(ctl.predicted()["safety_slack_m"]) < 1e-3
    ctl.reset()
    ctl.step(6.0, -3.0, 30.0, 0.0, True)  # right after a close cut-in
    slack = ctl.predicted()["safety_slack_m"]
    assert slack.min() >= -1e-6 and slack.max() > 1.0


def test_reference_is_tracked_when_safe_and_ignored_when_not():
    ref = np.full(30, -1.0)
    with_ref, without = MpcController(), MpcController()
    for ctl, a_ref in ((with_ref, ref), (without, None)):
        for _ in range(60):
            r = ctl.step(200.0, 0.0, 30.0, ctl.last_command_mps2, False, a_ref)
    assert without.last_command_mps2 == pytest.approx(0.0, abs=0.05)
    assert with_ref.last_command_mps2 < -0.5  # follows the human-like deceleration
    # unsafe: a reference asking to accelerate towards a close, slower vehicle is overridden
    unsafe = MpcController()
    for _ in range(40):
        r = unsafe.step(8.0, -3.0, 30.0, unsafe.last_command_mps2, True, np.full(30, 2.0))
    assert r.a_cmd_mps2 < -1.0


def test_state_round_trip_reproduces_the_solution():
    ctl = MpcController()
    for k in range(5):
        ctl.step(30.0 - k, -2.0, 28.0, -0.5, True)
    saved = ctl.get_state()
    first = [ctl.step(25.0 - k, -2.0, 28.0, -0.6, True) for k in range(3)]
    ctl.set_state(saved)
    again = [ctl.step(25.0 - k, -2.0, 28.0, -0.6, True) for k in range(3)]
    assert [r.a_cmd_mps2 for r in first] == [r.a_cmd_mps2 for r in again]
    assert [r.status for r in first] == [r.status for r in again]


def test_solves_on_its_sample_clock_and_holds_in_between():
    ctl = MpcController()  # sample period 0.1 s, called every 0.04 s
    results = [ctl.step(40.0 - k, -1.0, 25.0, 0.0, True, None, DT) for k in range(11)]
    solved = [k for k, r in enumerate(results) if r.solved]
    assert solved == [0, 3, 5, 8, 10]  # t = 0, 0.12, 0.2, 0.32, 0.4 s: first call at/after k * 0.1 s
    for k, r in enumerate(results):
        held = results[max(i for i in solved if i <= k)]
        assert r.a_cmd_mps2 == held.a_cmd_mps2 and r.status == held.status
        assert (r.solve_time_s > 0) == r.solved
    every_call = MpcController(MpcParams(sample_period_s=0.0))
    assert all(every_call.step(40.0, -1.0, 25.0, 0.0, True, None, DT).solved for _ in range(5))


def test_state_round_trip_restores_the_sample_clock():
    ctl = MpcController()
    for k in range(4):  # saved between two samples
        ctl.step(30.0 - k, -2.0, 28.0, -0.5, True, None, DT)
    saved = ctl.get_state()
    first = [ctl.step(25.0 - k, -2.0, 28.0, -0.6, True, None, DT) for k in range(6)]
    ctl.set_state(saved)
    again = [ctl.step(25.0 - k, -2.0, 28.0, -0.6, True, None, DT) for k in range(6)]
    assert [(r.a_cmd_mps2, r.solved) for r in first] == [(r.a_cmd_mps2, r.solved) for r in again]


def test_solver_failure_falls_back_to_maximum_braking():
    p = MpcParams(max_iter=1)  # the active set cannot reach the optimum in one iteration
    ctl = MpcController(p)
    r = ctl.step(10.0, -5.0, 30.0, 0.0, True)
    assert r.status == STATUS_FAILED and r.fallback
    assert r.a_cmd_mps2 == p.a_min_mps2


def test_default_solve_is_accurate():
    r = MpcController().step(40.0, -1.0, 25.0, 0.0, True)
    assert r.status == STATUS_SOLVED and not r.fallback and r.solve_time_s > 0


@pytest.mark.parametrize("kwargs, field", [
    ({"horizon_steps": 0}, "horizon_steps"), ({"ts_s": -0.1}, "ts_s"),
    ({"jerk_max_mps3": float("nan")}, "jerk_max_mps3"), ({"a_max_mps2": -1.0}, "a_max_mps2"),
])
def test_bad_parameters_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        MpcController(MpcParams(**kwargs))


def test_bad_inputs_raise():
    ctl = MpcController()
    with pytest.raises(ValueError, match="gap_m"):
        ctl.step(float("nan"), 0.0, 20.0, 0.0, True)
    with pytest.raises(ValueError, match="a_ref"):
        ctl.step(20.0, 0.0, 20.0, 0.0, True, np.zeros(5))


def test_far_target_does_not_pull_beyond_set_speed():
    p = MpcParams(v_set_mps=28.0)
    ctl = MpcController(p)
    plant = Plant(v0_mps=27.0)
    # a faster vehicle 150 m ahead: spacing error +90 m, yet the set speed caps the SV
    rows = _closed_loop(ctl, plant, (150.0, 33.0, 4.5), 500)
    speeds = np.array([v for _, _, v in rows])
    assert speeds.max() <= p.v_set_mps + 0.05
    assert speeds[-1] == pytest.approx(p.v_set_mps, abs=0.2)


def test_update_changes_settings_and_keeps_the_command_continuous():
    p = MpcParams(v_set_mps=30.0)
    ctl = MpcController(p)
    plant = Plant(v0_mps=30.0)
    cmds = [r.a_cmd_mps2 for _, r, _ in _closed_loop(ctl, plant, (1e4, 30.0, 4.0), 50, 10**9)]
    ctl.update(v_set_mps=25.0)  # the driver lowers the set speed
    rows = _closed_loop(ctl, plant, (1e4, 30.0, 4.0), 400, 10**9)
    cmds += [r.a_cmd_mps2 for _, r, _ in rows]
    assert ctl.params.v_set_mps == 25.0
    assert plant.v_mps == pytest.approx(25.0, abs=0.3)
    assert _max_command_rate(cmds) <= p.jerk_max_mps3 + 1e-6
    with pytest.raises(ValueError, match="time_gap_s"):
        ctl.update(time_gap_s=-1.0)
