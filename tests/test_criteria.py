"""mil.criteria on plain numpy time series with hand-computed answers."""
from __future__ import annotations

import math

import numpy as np
import pytest

from fmus.plant.plant_core import TIME_SENTINEL_S
from mil.criteria import (
    ADVISORY,
    CRITERIA,
    ERROR,
    FAIL,
    PASS,
    REQUIRED,
    Trace,
    evaluate,
    run_status,
)
from mil.scenario import KNOWN_CRITERIA

H = 0.04


def trace(n: int = 101, lane_change_time_s: float = 1.0, **signals) -> Trace:
    t = np.arange(n) * H
    base = {
        "t_s": t,
        "gap_m": np.full(n, 30.0),
        "v_mps": np.full(n, 25.0),
        "a_mps2": np.zeros(n),
        "ttc_s": np.full(n, TIME_SENTINEL_S),
        "thw_s": np.full(n, 1.2),
        "has_target": np.ones(n),
        "collision": np.zeros(n),
        "v_rel_mps": np.zeros(n),
        "pv_d_m": np.full(n, 30.0),
        "pv_v_mps": np.full(n, 25.0),
        "pv_in_lane": (t >= lane_change_time_s).astype(float),
        "a_human_mps2": np.zeros(n),
        "sv_recorded": np.ones(n),
    }
    base.update(signals)
    return Trace(base, H, lane_change_time_s)


def judge(name: str, tr: Trace, **params):
    (v,) = evaluate(tr, {name: params})
    return v


def test_names_and_parameters_are_those_the_scenario_loader_accepts():
    assert set(CRITERIA) == set(KNOWN_CRITERIA)
    assert KNOWN_CRITERIA["max_jerk_mps3"] == (("threshold",), ("window_s",))
    assert KNOWN_CRITERIA["iso15622_decel_mps2"] == ((), ())


def test_severity_defaults_safety_required_human_likeness_advisory():
    for name in ("no_collision", "un_r157_avoidable", "min_gap_m", "min_ttc_s",
                 "iso15622_decel_mps2", "iso15622_neg_jerk_mps3", "iso15622_accel_mps2"):
        assert CRITERIA[name].severity == REQUIRED
    for name in ("human_rmse_mps2", "tet_s", "drac_mps2", "max_jerk_mps3"):
        assert CRITERIA[name].severity == ADVISORY


def test_collision_ends_the_trace_and_reports_time_and_impact_speed():
    gap = np.linspace(20.0, -20.0, 101)  # contact where the gap reaches 0: sample 50
    v_rel = np.full(101, -5.0)
    a = np.zeros(101)
    a[51:] = 50.0  # after contact: must not count anywhere
    tr = trace(gap_m=gap, v_rel_mps=v_rel, a_mps2=a)
    assert tr.contact == 50
    v = judge("no_collision", tr)
    assert (v.status, v.value) == (FAIL, 1.0)
    assert "t = 2.00 s" in v.message and "impact speed 5.00 m/s" in v.message
    assert judge("min_gap_m", tr, threshold=2.0).value == pytest.approx(0.0, abs=1e-9)
    assert judge("max_accel_mps2", tr, threshold=2.0).value == 0.0
    rec = judge("time_gap_recovery_s", tr, threshold=10.0)
    assert rec.status == ERROR and "not judged" in rec.message
    assert judge("no_collision", trace()).value == 0.0


def test_min_gap_ignores_samples_without_target():
    gap = np.full(101, 20.0)
    gap[10] = 1.0
    has = np.ones(101)
    has[10] = 0.0  # no vehicle ahead there: the 1.0 is not a gap
    gap[50] = 3.5
    v = judge("min_gap_m", trace(gap_m=gap, has_target=has), threshold=2.0)
    assert (v.status, v.value, v.threshold) == (PASS, 3.5, 2.0)
    assert judge("min_gap_m", trace(gap_m=gap, has_target=has), threshold=4.0).status == FAIL


def test_min_ttc_treats_the_plant_sentinel_as_infinite():
    v = judge("min_ttc_s", trace(), threshold=1.5)
    assert v.status == PASS and math.isinf(v.value)
    ttc = np.full(101, TIME_SENTINEL_S)
    ttc[40:45] = [3.0, 2.0, 1.2, 1.4, 2.0]
    v = judge("min_ttc_s", trace(ttc_s=ttc), threshold=1.5)
    assert (v.status, v.value) == (FAIL, 1.2)


def test_time_gap_recovery_must_last():
    thw = np.full(101, 1.5)
    thw[25:50] = 0.5  # lane change at sample 25 (1.0 s); up at sample 50 (2.0 s) ...
    v = judge("time_gap_recovery_s", trace(thw_s=thw), threshold=10.0, time_gap_s=0.8)
    assert v.status == PASS and v.value == pytest.approx(1.0)
    thw[75:85] = 0.7  # ... down again 3.0-3.36 s, up for good at sample 85 (3.4 s)
    v = judge("time_gap_recovery_s", trace(thw_s=thw), threshold=10.0, time_gap_s=0.8)
    assert v.value == pytest.approx(85 * H - 1.0)
    assert judge("time_gap_recovery_s", trace(thw_s=thw), threshold=2.0).status == FAIL
    never = np.where(np.arange(101) >= 25, 0.5, 1.5)
    v = judge("time_gap_recovery_s", trace(thw_s=never), threshold=10.0, time_gap_s=0.8)
    assert v.status == FAIL and math.isinf(v.value)


def test_iso_deceleration_is_averaged_over_2_s_and_speed_dependent():
    a = np.full(101, -4.0)  # 4 m/s² for 4 s
    assert judge("iso15622_decel_mps2", trace(a_mps2=a)).value == pytest.approx(0.5)  # 25 m/s
    slow = trace(a_mps2=a, v_mps=np.full(101, 3.0))  # ≤ 5 m/s: limit 5
    assert judge("iso15622_decel_mps2", slow).value == pytest.approx(-1.0)
    mid = trace(a_mps2=a, v_mps=np.full(101, 12.5))  # midway: limit 4.25
    assert judge("iso15622_decel_mps2", mid).value == pytest.approx(-0.25)
    # 6 m/s² for 1 s: instantaneously above 3.5, but a 2 s window holds half of it
    pulse = np.zeros(101)
    pulse[40:65] = -6.0  # 25 samples: 24 full steps + two half steps = 25 steps of -6 → 3
    tr = trace(a_mps2=pulse)
    v = judge("iso15622_decel_mps2", tr)
    assert v.status == PASS and v.value == pytest.approx(3.0 - 3.5)
    assert judge("max_decel_mps2", tr, threshold=3.5).status == FAIL


def test_iso_negative_jerk_is_one_sided_and_averaged_over_1_s():
    onset = np.zeros(101)
    onset[25:50] = -3.0 * (np.arange(25) + 1) / 25  # 0 → -3 m/s² within 1 s: 3 m/s³
    onset[50:] = -3.0
    v = judge("iso15622_neg_jerk_mps3", trace(a_mps2=onset))
    assert v.status == FAIL and v.value == pytest.approx(3.0 - 2.5)
    release = -3.0 - onset  # -3 → 0: positive jerk, not limited
    assert judge("iso15622_neg_jerk_mps3", trace(a_mps2=release)).status == PASS
    assert judge("max_jerk_mps3", trace(a_mps2=release), threshold=2.5,
                 window_s=1.0).value == pytest.approx(3.0)
    slow = trace(a_mps2=onset, v_mps=np.full(101, 4.0))  # limit 5 m/s³ at ≤ 5 m/s
    assert judge("iso15622_neg_jerk_mps3", slow).value == pytest.approx(-2.0)


def test_iso_acceleration_limit_is_speed_dependent():
    a = np.full(101, 3.0)
    assert judge("iso15622_accel_mps2", trace(a_mps2=a)).value == pytest.approx(1.0)
    assert judge("iso15622_accel_mps2", trace(a_mps2=a, v_mps=np.full(101, 5.0))).value == \
        pytest.approx(-1.0)


def test_a_window_longer_than_the_run_is_not_judged():
    short = trace(n=20)  # 0.76 s
    for name, params in (("max_jerk_mps3", {"threshold": 5.0, "window_s": 1.0}),
                         ("iso15622_neg_jerk_mps3", {}), ("iso15622_decel_mps2", {})):
        v = judge(name, short, **params)
        assert v.status == ERROR and v.value is None and "not judged" in v.message


def test_tet_and_drac():
    ttc = np.full(101, TIME_SENTINEL_S)
    ttc[30:40] = 1.0  # 10 samples below 1.5 s
    assert judge("tet_s", trace(ttc_s=ttc), threshold=1.0).value == pytest.approx(0.4)
    v_rel = np.full(101, -5.0)
    gap = np.full(101, 10.0)
    assert judge("drac_mps2", trace(v_rel_mps=v_rel, gap_m=gap),
                 threshold=5.0).value == pytest.approx(1.25)
    v_rel[60] = -10.0
    gap[60] = 5.0
    v = judge("drac_mps2", trace(v_rel_mps=v_rel, gap_m=gap), threshold=5.0)
    assert (v.status, v.value, v.severity) == (FAIL, pytest.approx(10.0), ADVISORY)


def test_human_rmse_over_recorded_frames_from_the_lane_change():
    a = np.zeros(101)
    a[:25] = 5.0  # before the lane change: not counted
    a[25:] = 1.0
    a[80:] = 9.0  # where the scenario extends the human's track: not counted
    recorded = (np.arange(101) < 80).astype(float)
    v = judge("human_rmse_mps2", trace(a_mps2=a, sv_recorded=recorded), threshold=1.0)
    assert v.value == pytest.approx(1.0) and v.status == PASS
    none = judge("human_rmse_mps2", trace(sv_recorded=np.zeros(101)), threshold=1.0)
    assert none.status == ERROR


def test_run_status_only_required_failures_fail():
    thw = np.full(101, 1.5)
    a = np.full(101, 2.0)  # human recorded 0: RMSE 2 > 1 (advisory)
    tr = trace(thw_s=thw, a_mps2=a)
    crit = {"min_thw_s": {"threshold": 0.5}, "human_rmse_mps2": {"threshold": 1.0}}
    assert run_status(evaluate(tr, crit)) == (PASS, ["human_rmse_mps2"])
    crit["human_rmse_mps2"]["severity"] = REQUIRED  # a scenario file may override
    assert run_status(evaluate(tr, crit)) == (FAIL, [])
    crit = {"min_thw_s": {"threshold": 0.5},
            "max_jerk_mps3": {"threshold": 5.0, "window_s": 10.0}}  # advisory, not judged
    assert run_status(evaluate(tr, crit)) == (PASS, ["max_jerk_mps3"])
    crit["max_jerk_mps3"]["severity"] = REQUIRED
    assert run_status(evaluate(tr, crit))[0] == ERROR


def test_missing_signal_is_an_error_not_a_pass():
    tr = trace()
    del tr.signals["a_human_mps2"]
    v = judge("human_rmse_mps2", tr, threshold=1.0)
    assert v.status == ERROR and "a_human_mps2" in v.message


def test_nan_value_fails():
    a = np.zeros(101)
    a[50] = np.nan
    assert judge("human_rmse_mps2", trace(a_mps2=a), threshold=1.0).status == FAIL


def test_avoidability_without_lateral_data_is_not_judged():
    v = judge("un_r157_avoidable", trace())  # no pv_intrusion_m, no scene: cannot replay
    assert v.status == ERROR and "pv_" in v.message and v.severity == REQUIRED
