"""Ordinary car-following windows: the training data besides the cut-ins (vectorised).

A window is ``window_frames`` consecutive frames in which the SV keeps its lane and one
preceding vehicle (the PV of the window, highD's ``precedingId`` unchanged). Windows do not
overlap; per recording at most ``per_recording`` of them are drawn at random (seeded by
(seed, recording id), so the output is reproducible). They are written in the same
events.csv / features.csv format as the cut-ins (docs/contracts.md "Extraction output"),
with event ids prefixed ``cf_``, ``lane_change_frame`` the window's centre frame (k = 0
there, as at a cut-in's lane change) and the same ``split_key`` as the SV's cut-ins, so a
split by event keeps all of one SV's windows on one side.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from mil.cutins.detect import EVENT_COLUMNS, TrackIndex, event_ids
from mil.cutins.features import FEATURE_COLUMNS

CAR_FOLLOWING_PREFIX = "cf_"
#: 8 s at 25 Hz: the same length as the default cut-in window (100 frames either side).
DEFAULT_WINDOW_FRAMES = 201


def _window_starts(tracks: pd.DataFrame, window: int) -> np.ndarray:
    """First row of every non-overlapping window of constant (id, lane, precedingId)."""
    vid = tracks["id"].to_numpy(np.int64)
    prec = tracks["preceding_id"].to_numpy(np.int64)
    lane = tracks["lane"].to_numpy(np.int64)
    n = len(vid)
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    new = np.ones(n, dtype=bool)
    new[1:] = (vid[1:] != vid[:-1]) | (prec[1:] != prec[:-1]) | (lane[1:] != lane[:-1])
    seg_start = np.flatnonzero(new)
    seg_len = np.diff(np.r_[seg_start, n])
    ok = (prec[seg_start] != 0) & (lane[seg_start] > 0) & (seg_len >= window)
    seg_start, seg_len = seg_start[ok], seg_len[ok]
    count = seg_len // window
    first = np.repeat(seg_start, count)
    offset = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    return first + offset * window


def car_following_windows(recording, per_recording: int,
                          window_frames: int = DEFAULT_WINDOW_FRAMES, seed: int = 0,
                          index: TrackIndex | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(events, features) of up to ``per_recording`` car-following windows of a recording."""
    tr = recording.tracks
    rid = int(recording.recording_id)
    idx = index or TrackIndex(tr, file=f"recording {rid}")
    starts = _window_starts(tr, window_frames)
    if len(starts) > per_recording:
        rng = np.random.default_rng([seed, rid])
        starts = np.sort(rng.choice(starts, size=per_recording, replace=False))
    empty = (pd.DataFrame(columns=list(EVENT_COLUMNS)),
             pd.DataFrame({c: pd.Series(dtype=float) for c in FEATURE_COLUMNS}))
    if len(starts) == 0 or per_recording <= 0:
        return empty
    col = {c: tr[c].to_numpy() for c in ("id", "frame", "x_m", "v_mps", "a_mps2", "length_m",
                                         "preceding_id", "lane", "direction")}
    half = window_frames // 2
    sv = col["id"][starts].astype(np.int64)
    pv = col["preceding_id"][starts].astype(np.int64)
    f0 = col["frame"][starts] + half
    n_ev = len(starts)
    ev = np.repeat(np.arange(n_ev), window_frames)
    rs = np.repeat(starts, window_frames) + np.tile(np.arange(window_frames), n_ev)
    frame = col["frame"][rs]
    rp, valid = idx.rows(pv[ev], frame)
    keep_ev = np.ones(n_ev, dtype=bool)
    keep_ev[ev[~valid]] = False  # (cannot happen in valid highD: the PV is in the frame)
    x, v, a, length = col["x_m"], col["v_mps"], col["a_mps2"], col["length_m"]
    d = x[rp] - length[rp] / 2 - (x[rs] + length[rs] / 2)
    ids = [CAR_FOLLOWING_PREFIX + e for e in event_ids(rid, sv, pv, f0)]
    features = pd.DataFrame({
        "event_id": np.asarray(ids, dtype=object)[ev], "recording_id": rid, "frame": frame,
        "k": frame - f0[ev], "x_sv_m": x[rs], "x_pv_m": x[rp], "v_sv_mps": v[rs],
        "v_pv_mps": v[rp], "d_m": d, "a_sv_mps2": a[rs], "v_rel_mps": v[rp] - v[rs],
        "a_pv_mps2": a[rp], "pv_in_lane": np.int8(1), "len_sv_m": length[rs],
        "len_pv_m": length[rp],
    }, columns=list(FEATURE_COLUMNS))
    centre = starts + half
    r_pc, _ = idx.rows(pv, f0)
    gap = d.reshape(n_ev, window_frames)[:, half]
    v_sv, v_pv = v[centre], v[r_pc]
    closing = v_sv - v_pv
    with np.errstate(divide="ignore", invalid="ignore"):
        ttc = np.where(closing > 0, gap / closing, np.inf)
    sv_first, sv_last = idx.span(sv)
    pv_first, pv_last = idx.span(pv)
    events = pd.DataFrame({
        "event_id": ids, "recording_id": rid, "sv_id": sv, "pv_id": pv,
        "lane_change_frame": f0, "leader_id": 0, "gap_at_cutin_m": gap,
        "thw_at_cutin_s": gap / np.maximum(v_sv, 0.1), "ttc_at_cutin_s": ttc,
        "v_sv_mps": v_sv, "v_rel_mps": -closing,
        "min_ax_sv_mps2": a[rs].reshape(n_ev, window_frames).min(axis=1),
        "lateral_speed_mps": 0.0,
        "split_key": [f"r{rid:02d}_sv{s:04d}" for s in sv],
        "v_pv_mps": v_pv, "a_sv_at_cutin_mps2": a[centre], "len_sv_m": length[centre],
        "len_pv_m": length[r_pc], "lane": col["lane"][centre], "from_lane": col["lane"][centre],
        "direction": col["direction"][centre].astype(np.int64),
        "frame_rate_hz": float(recording.frame_rate_hz), "sv_first_frame": sv_first,
        "sv_last_frame": sv_last, "pv_first_frame": pv_first, "pv_last_frame": pv_last,
    }, columns=list(EVENT_COLUMNS))
    keep_ids = set(np.asarray(ids)[keep_ev])
    return (events[events["event_id"].isin(keep_ids)].reset_index(drop=True),
            features[features["event_id"].isin(keep_ids)].reset_index(drop=True))
