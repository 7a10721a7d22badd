"""mil.criteria on plain numpy time series with hand-computed answers."""
from __future__ import annotations

import math

import numpy as np
import pytest

from fmus.plant.plant_core import TIME_SENTINEL_S
from mil.criteria import CRITERIA, ERROR, FAIL, PASS, Trace, evaluate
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
        "pv_d_m": np.full(n, 30.0),
        "pv_v_mps": np.full(n, 25.0),
        "pv_in_lane": (t >= lane_change_time_s).astype(float),
        "a_human_mps2": np.zeros(n),
    }
    base.update(signals)
    return Trace(base, H, lane_change_time_s)


def judge(name: str, tr: Trace, **params):
    (v,) = evaluate(tr, {name: params})
    return v


def test_names_are_those_the_scenario_loader_accepts():
    assert set(CRITERIA) == set(KNOWN_CRITERIA)


def test_no_collision_counts_contact_samples():
    gap = np.full(101, 5.0)
    gap[60:63] = [-0.1, -0.5, -0.2]
    v = judge("no_collision", trace(gap_m=gap))
    assert (v.status, v.value) == (FAIL, 3.0)
    assert "t = 2.40 s" in v.message
    assert judge("no_collision", trace()).status == PASS


def test_min_gap_ignores_samples_without_target():
    gap = np.full(101, 20.0)
    gap[10] = 1.0
    has = np.ones(101)
    has[10] = 0.0  # no vehicle ahead there: the 1.0 is not a gap
    gap[50] = 3.5
    v = judge("min_gap_m", trace(gap_m=gap, has_target=has), threshold=2.0)
    assert (v.status, v.value, v.threshold) == (PASS, 3.5, 2.0)
    v = judge("min_gap_m", trace(gap_m=gap, has_target=has), threshold=4.0)
    assert v.status == FAIL


def test_min_ttc_treats_the_plant_sentinel_as_infinite():
    v = judge("min_ttc_s", trace(), threshold=1.5)
    assert v.status == PASS and math.isinf(v.value)
    ttc = np.full(101, TIME_SENTINEL_S)
    ttc[40:45] = [3.0, 2.0, 1.2, 1.4, 2.0]
    v = judge("min_ttc_s", trace(ttc_s=ttc), threshold=1.5)
    assert (v.status, v.value) == (FAIL, 1.2)


def test_min_thw_over_the_run():
    thw = np.full(101, 1.5)
    thw[30] = 0.25
    assert judge("min_thw_s", trace(thw_s=thw), threshold=0.3).status == FAIL
    assert judge("min_thw_s", trace(thw_s=thw), threshold=0.2).value == 0.25


def test_time_gap_recovery_from_the_lane_change():
    thw = np.full(101, 1.5)
    thw[25:60] = np.linspace(0.3, 0.79, 35)  # lane change at sample 25 (1.0 s)
    v = judge("time_gap_recovery_s", trace(thw_s=thw), threshold=10.0, time_gap_s=0.8)
    assert v.status == PASS
    assert v.value == pytest.approx((60 - 25) * H)
    never = np.where(np.arange(101) >= 25, 0.5, 1.5)
    v = judge("time_gap_recovery_s", trace(thw_s=never), threshold=10.0, time_gap_s=0.8)
    assert v.status == FAIL and math.isinf(v.value)


def test_decel_accel_and_windowed_jerk():
    a = np.zeros(101)
    a[50:] = -4.0  # a 4 m/s² step within one sample
    tr = trace(a_mps2=a)
    assert judge("max_decel_mps2", tr, threshold=3.5).status == FAIL
    assert judge("max_decel_mps2", tr, threshold=3.5).value == 4.0
    assert judge("max_accel_mps2", tr, threshold=2.0).value == 0.0
    # averaged over 1 s (25 samples) the step is 4 m/s³; over 0.04 s it is 100 m/s³
    assert judge("max_jerk_mps3", tr, threshold=5.0, window_s=1.0).value == pytest.approx(4.0)
    assert judge("max_jerk_mps3", tr, threshold=5.0, window_s=0.04).value == pytest.approx(100)


def test_human_rmse_from_the_lane_change_on():
    a = np.zeros(101)
    a[:25] = 5.0  # before the lane change: not counted
    a[25:] = 1.0
    v = judge("human_rmse_mps2", trace(a_mps2=a), threshold=1.0)
    assert v.value == pytest.approx(1.0) and v.status == PASS


def test_r157_avoidable_cutin_with_collision_fails():
    # at the lane change (1.0 s): d = 10 m, closing 5 m/s -> TTC 2 s > 5/12 + 0.35 = 0.767
    gap = np.full(101, 10.0)
    gap[80:] = -0.5
    tr = trace(pv_d_m=np.full(101, 10.0), v_mps=np.full(101, 30.0),
               pv_v_mps=np.full(101, 25.0), gap_m=gap)
    v = judge("un_r157_avoidable", tr)
    assert v.status == FAIL
    assert v.value == pytest.approx(2.0 - (5.0 / 12.0 + 0.35))


def test_r157_unavoidable_cutin_is_no_requirement():
    # d = 2 m, closing 10 m/s -> TTC 0.2 s < 10/12 + 0.35: a collision is not a failure
    tr = trace(pv_d_m=np.full(101, 2.0), v_mps=np.full(101, 30.0),
               pv_v_mps=np.full(101, 20.0), collision=np.ones(101))
    v = judge("un_r157_avoidable", tr)
    assert v.status == PASS and v.value < 0
    assert "unavoidable" in v.message


def test_missing_signal_is_an_error_not_a_pass():
    tr = trace()
    del tr.signals["a_human_mps2"]
    v = judge("human_rmse_mps2", tr, threshold=1.0)
    assert v.status == ERROR and "a_human_mps2" in v.message


def test_nan_value_fails():
    a = np.zeros(101)
    a[50] = np.nan
    assert judge("human_rmse_mps2", trace(a_mps2=a), threshold=1.0).status == FAIL
