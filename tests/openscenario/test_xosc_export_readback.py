"""mil's own OpenSCENARIO export read back: the replay plays the recorded trajectories."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("scenariogeneration")

from mil_run_support import SHIPPED_SCENARIOS  # noqa: E402

from mil.export.xosc import export_scenario, read_polyline  # noqa: E402
from mil.openscenario import load_xosc  # noqa: E402
from mil.scenario import load_scenario  # noqa: E402


def test_exported_replay_plays_the_recorded_trajectories(tmp_path: Path) -> None:
    _, replay, parametric = export_scenario(load_scenario(SHIPPED_SCENARIOS[0]), tmp_path)
    # the export assigns no controller: the entity named Ego is the ego
    sc = load_xosc(replay)
    assert sc.ego == "Ego" and load_xosc(replay, ego="PV").ego == "PV"
    assert set(sc.entities) == {"Ego", "PV", "Leader"}
    times, xs, ys = read_polyline(replay, "PV")
    run = sc.new_run(0.04)
    v0 = run.ego_start.speed_mps
    got = []
    while not run.done:
        st = run.states()["PV"]
        got.append((run.t_s, st.x_m, st.y_m))
        run.step(v0 * run.t_s, v0)
    t, x, y = np.array(got).T
    inside = t <= times[-1]
    assert np.abs(x[inside] - np.interp(t[inside], times, xs)).max() < 1e-6
    assert np.abs(y[inside] - np.interp(t[inside], times, ys)).max() < 1e-6
    assert run.ignored_ego_actions  # the ego's own replay is the system's to drive


def test_exported_parametric_variant_follows_the_recorded_speeds(tmp_path: Path) -> None:
    """Its SpeedProfileActions played: the PV's speed is the recorded one (the profile's
    0.2 s entries, linear in between), and the cut-in starts at $LaneChangeTime."""
    from mil.openscenario import constant_speed_table

    scenario = load_scenario(SHIPPED_SCENARIOS[0])
    _, _, parametric = export_scenario(scenario, tmp_path)
    sc = load_xosc(parametric)
    table = constant_speed_table(sc, step_s=0.04)
    pv = table[table["entity"] == "PV"]
    tr = scenario.trajectory
    recorded = np.interp(pv["t_s"], tr["t_s"], tr["pv_v_mps"])
    assert np.abs(pv["speed_mps"].to_numpy() - recorded).max() < 0.1
    lane = pv["lane_id"].to_numpy()
    t_change = float(pv["t_s"].to_numpy()[np.argmax(lane != lane[0])])
    start, duration = (float(sc.parameters[k]) for k in ("LaneChangeTime", "LaneChangeDuration"))
    assert start < t_change < start + duration
    faster = load_xosc(parametric, parameters={"PvSpeedOffset": "1"})
    pv1 = constant_speed_table(faster, step_s=0.04).query("entity == 'PV'")
    assert np.allclose(pv1["speed_mps"].to_numpy(), pv["speed_mps"].to_numpy() + 1, atol=1e-9)
