"""Cut-in detection, features and scenarios on small hand-built normalised tracks."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from mil.cutins.detect import CutinThresholds, TrackIndex, detect_cutins, lane_changes
from mil.cutins.features import cutin_features
from mil.cutins.scenarios import ScenarioOptions, cutin_scenario
from mil.errors import ValidationError
from mil.scenario import load_scenario, validate_scenario, write_scenario

FPS = 25.0
NEIGHBOURS = ("left_preceding_id", "left_alongside_id", "left_following_id",
              "right_preceding_id", "right_alongside_id", "right_following_id")


def vehicle(vid, first, n, x0, v0, lane, *, length=4.5, accel=None, lane_at=None):
    """One track: constant speed v0 unless ``accel`` (array per frame) is given;
    ``lane_at`` = [(frame, lane), ...] lane changes."""
    frame = np.arange(first, first + n)
    a = np.zeros(n) if accel is None else np.asarray(accel, dtype=float)
    v = v0 + np.concatenate([[0.0], np.cumsum(a[:-1]) / FPS])
    x = x0 + np.concatenate([[0.0], np.cumsum(v[:-1]) / FPS])
    ln = np.full(n, lane)
    for f, new in lane_at or []:
        ln[frame >= f] = new
    return pd.DataFrame({"frame": frame, "id": vid, "x_m": x, "v_mps": v, "a_mps2": a,
                         "lane": ln, "length_m": length})


def recording(*vehicles, rid=1):
    """Normalised tracks with preceding/following computed per (frame, lane), as highD."""
    df = pd.concat(vehicles, ignore_index=True)
    df = df.sort_values(["frame", "lane", "x_m"]).reset_index(drop=True)
    g = df.groupby(["frame", "lane"])["id"]
    df["preceding_id"] = g.shift(-1).fillna(0).astype(int)
    df["following_id"] = g.shift(1).fillna(0).astype(int)
    for c in NEIGHBOURS:
        df[c] = 0
    df["y_m"] = df["lane"] * 3.75
    df["width_m"] = 1.8
    df["vy_mps"] = 0.0
    # lateral speed while crossing: 1 m/s during the 25 frames around each lane change
    for _, lc in lane_changes(df.sort_values(["id", "frame"]).reset_index(drop=True)).iterrows():
        m = (df["id"] == lc["id"]) & (abs(df["frame"] - lc["frame"]) <= 12)
        df.loc[m, "vy_mps"] = 1.0
    df["direction"] = 2
    df["lane_id"] = df["lane"] + 4
    df["dhw_m"] = df["thw_s"] = df["ttc_s"] = df["preceding_v_mps"] = 0.0
    df = df.sort_values(["id", "frame"]).reset_index(drop=True)
    return SimpleNamespace(recording_id=rid, frame_rate_hz=FPS, tracks=df, meta={},
                           vehicles=pd.DataFrame())


def braking(n, start, frames, decel=2.0):
    a = np.zeros(n)
    a[start:start + frames] = -decel
    return a


def cutin_recording(pv_gap_m=7.0, sv_brakes=True, pv_v=28.0, pv_back_after=None, rid=1):
    """SV (1) at 30 m/s in lane 2 behind leader (2); PV (3) from lane 3 cuts in at frame 200
    leaving ``pv_gap_m`` bumper to bumper; the SV brakes 2 m/s^2 for 1.5 s from 0.8 s later."""
    n = 500
    sv = vehicle(1, 0, n, 0.0, 30.0, 2, accel=braking(n, 220, 38) if sv_brakes else None)
    leader = vehicle(2, 0, n, 80.0, 30.0, 2, length=4.2)
    # PV position at frame 200 = SV's x at frame 200 + len/2 + gap + len/2
    x_sv_200 = sv.loc[200, "x_m"]
    pv_x0 = x_sv_200 + 4.5 + pv_gap_m - 200 * pv_v / FPS
    lane_at = [(200, 2)] + ([(200 + pv_back_after, 3)] if pv_back_after else [])
    pv = vehicle(3, 0, n, pv_x0, pv_v, 3, length=4.5, lane_at=lane_at)
    return recording(sv, leader, pv, rid=rid)


def test_detects_aggressive_cutin_with_metrics():
    rec = cutin_recording()
    ev = detect_cutins(rec)
    assert len(ev) == 1
    e = ev.iloc[0]
    assert (e.sv_id, e.pv_id, e.leader_id, e.lane_change_frame) == (1, 3, 2, 200)
    assert e.event_id == "r01_sv0001_pv0003_f00200"
    assert e.gap_at_cutin_m == pytest.approx(7.0)
    assert e.thw_at_cutin_s == pytest.approx(7.0 / 30.0)
    assert e.ttc_at_cutin_s == pytest.approx(7.0 / 2.0)
    assert e.v_rel_mps == pytest.approx(-2.0)
    assert e.min_ax_sv_mps2 == pytest.approx(-2.0)
    assert e.lateral_speed_mps == pytest.approx(1.0)
    assert (e.lane, e.from_lane) == (2, 3)


def test_large_gap_is_an_ordinary_lane_change():
    # THW 1.3 s (an ordinary lane change) is not aggressive even though the SV brakes
    assert detect_cutins(cutin_recording(pv_gap_m=39.0)).empty
    # ... but it is with a looser THW bound
    assert len(detect_cutins(cutin_recording(pv_gap_m=39.0), CutinThresholds(max_thw_s=1.5))) == 1


def test_sv_that_does_not_brake_is_not_aggressive():
    assert detect_cutins(cutin_recording(sv_brakes=False)).empty
    assert len(detect_cutins(cutin_recording(sv_brakes=False),
                             CutinThresholds(min_sv_decel_mps2=0.0))) == 1


def test_pv_returning_at_once_is_not_a_cutin():
    assert detect_cutins(cutin_recording(pv_back_after=10)).empty
    assert len(detect_cutins(cutin_recording(pv_back_after=60))) == 1


def test_faster_pv_has_infinite_ttc():
    e = detect_cutins(cutin_recording(pv_v=31.0)).iloc[0]
    assert np.isinf(e.ttc_at_cutin_s) and e.v_rel_mps == pytest.approx(1.0)


def test_needs_observation_before_and_after():
    n = 500
    sv = vehicle(1, 0, n, 0.0, 30.0, 2, accel=braking(n, 220, 38))
    # the PV appears only 20 frames before its lane change (study window is 40)
    pv = vehicle(3, 180, 200, sv.loc[180, "x_m"] + 11.5, 29.0, 3, lane_at=[(200, 2)])
    assert detect_cutins(recording(sv, pv)).empty
    assert len(detect_cutins(recording(sv, pv), CutinThresholds(min_frames_before=20))) == 1


def test_no_vehicle_behind_means_no_cutin():
    n = 300
    pv = vehicle(3, 0, n, 100.0, 29.0, 3, lane_at=[(150, 2)])
    other = vehicle(4, 0, n, 300.0, 29.0, 2)
    assert detect_cutins(recording(pv, other)).empty


def test_max_gap_and_ttc_bounds():
    rec = cutin_recording()
    assert detect_cutins(rec, CutinThresholds(max_gap_m=5.0)).empty
    assert detect_cutins(rec, CutinThresholds(max_ttc_s=3.0)).empty
    assert len(detect_cutins(rec, CutinThresholds(max_gap_m=8.0, max_ttc_s=4.0))) == 1


def test_bad_criteria_are_reported_together():
    with pytest.raises(ValidationError) as info:
        detect_cutins(cutin_recording(), CutinThresholds(max_thw_s=-1.0, min_frames_before=2.5))
    assert {p.field for p in info.value.problems} == {"max_thw_s", "min_frames_before"}


def test_track_index_rows():
    rec = cutin_recording()
    idx = TrackIndex(rec.tracks)
    rows, valid = idx.rows(np.array([3, 3, 9, 1]), np.array([0, 499, 5, 600]))
    assert valid.tolist() == [True, True, False, False]
    tr = rec.tracks
    assert tr.loc[rows[0], ["id", "frame"]].tolist() == [3, 0]
    assert tr.loc[rows[1], ["id", "frame"]].tolist() == [3, 499]


def test_features_window_and_values():
    rec = cutin_recording()
    ev = detect_cutins(rec)
    ft = cutin_features(rec, ev, window_before=40, window_after=40)
    assert ft["k"].tolist() == list(range(-40, 41))
    assert (ft["frame"] - ft["k"] == 200).all()
    row0 = ft[ft["k"] == 0].iloc[0]
    assert row0.d_m == pytest.approx(7.0)
    assert row0.v_rel_mps == pytest.approx(-2.0)
    assert ft["pv_in_lane"].tolist() == [0] * 40 + [1] * 41
    assert ft["a_sv_mps2"].min() == pytest.approx(-2.0)
    assert not ft.isna().any().any()


def test_features_clipped_to_observation():
    rec = cutin_recording()
    ev = detect_cutins(rec)
    ft = cutin_features(rec, ev, window_before=1000, window_after=1000)
    assert ft["k"].min() == -200 and ft["k"].max() == 299  # tracks span frames 0..499


def test_scenario_from_event(tmp_path):
    rec = cutin_recording()
    ev = detect_cutins(rec).iloc[0]
    sc = cutin_scenario(rec, ev, ScenarioOptions(dataset="hand-built"))
    assert validate_scenario(sc) == []
    tr = sc.trajectory
    assert sc.step_size_s == pytest.approx(0.04)
    assert sc.source.lane_change_time_s == pytest.approx(4.0)
    assert sc.duration_s == pytest.approx(16.0) and len(tr) == 401
    assert sc.leader.id == 2 and sc.leader.length_m == pytest.approx(4.2)
    # PV occupies the SV's lane from the lane change on; the leader all the time
    lc = tr["t_s"] >= 4.0 - 1e-9
    assert (tr.loc[lc, "pv_in_lane"] == 1).all() and (tr.loc[~lc, "pv_in_lane"] == 0).all()
    assert (tr["leader_in_lane"] == 1).all()
    # SV's initial state = recorded state 4 s before the lane change
    assert sc.sv.x0_m == pytest.approx(rec.tracks.query("id == 1 and frame == 100")["x_m"].item())
    assert sc.sv.v0_mps == pytest.approx(30.0)
    # tracks end at frame 499 = t 15.96 s: extended at constant speed, and said so
    assert "extended" in sc.description.lower() and "15.96" in sc.description
    dx = np.diff(tr["pv_x_m"].to_numpy()[-3:])
    assert dx == pytest.approx([28.0 * 0.04] * 2)
    # gap at the lane change
    row = tr[lc].iloc[0]
    assert row.pv_x_m - 2.25 - (row.sv_x_m + 2.25) == pytest.approx(7.0)
    # criteria relative to the event: THW 0.233 s -> min_thw 0.11
    assert sc.criteria["min_thw_s"]["threshold"] == pytest.approx(0.11)
    assert sc.criteria["max_decel_mps2"]["threshold"] == 3.5
    back = load_scenario(write_scenario(sc, tmp_path / f"{sc.name}.yaml"))
    assert back.name == sc.name and len(back.trajectory) == 401


def test_scenario_without_leader():
    n = 500
    sv = vehicle(1, 0, n, 0.0, 30.0, 2, accel=braking(n, 220, 38))
    pv = vehicle(3, 0, n, sv.loc[200, "x_m"] + 11.5 - 200 * 29.0 / FPS, 29.0, 3,
                 lane_at=[(200, 2)])
    rec = recording(sv, pv)
    ev = detect_cutins(rec).iloc[0]
    assert ev.leader_id == 0
    sc = cutin_scenario(rec, ev)
    assert sc.leader is None and (sc.trajectory["leader_in_lane"] == 0).all()
    assert validate_scenario(sc) == []


def test_match_cutins_one_to_one_with_tolerance():
    from mil.cutins.match import match_cutins

    truth = pd.DataFrame({"recording_id": [1, 1, 1, 2], "sv_id": [5, 5, 7, 5],
                          "pv_id": [6, 6, 8, 6], "lane_change_frame": [100, 400, 300, 100]})
    det = pd.DataFrame({"recording_id": [1, 1, 1, 1, 2], "sv_id": [5, 5, 7, 9, 5],
                        "pv_id": [6, 6, 8, 8, 6], "lane_change_frame": [110, 112, 326, 300, 75]})
    m = match_cutins(det, truth, tolerance_frames=25)
    # (1,5,6,100) matches 110 (nearest), 112 is a duplicate; 326 is 26 frames off;
    # sv 9 is another vehicle; recording 2 at 75 is exactly 25 frames off -> match
    assert (m.true_positives, m.false_positives, m.false_negatives) == (2, 3, 2)
    assert m.recall == pytest.approx(0.5) and m.precision == pytest.approx(0.4)
    assert sorted(m.matches["lane_change_frame_detected"]) == [75, 110]
