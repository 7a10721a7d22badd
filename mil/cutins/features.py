"""The per-frame training table of detected cut-ins (vectorised).

One row per event per frame, k = frame - lane_change_frame from -window_before to
+window_after, clipped to the frames where both SV and PV are observed and the SV stays in
the lane it had at the lane change (docs/contracts.md "Extraction output").
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from mil.cutins.detect import TrackIndex
from mil.cutins.settings import DEFAULT_WINDOW_AFTER, DEFAULT_WINDOW_BEFORE

FEATURE_COLUMNS = (
    "event_id", "recording_id", "frame", "k",
    "x_sv_m", "x_pv_m", "v_sv_mps", "v_pv_mps", "d_m", "a_sv_mps2",
    "v_rel_mps", "a_pv_mps2", "pv_in_lane", "len_sv_m", "len_pv_m",
)


def cutin_features(recording, events: pd.DataFrame, window_before: int = DEFAULT_WINDOW_BEFORE,
                   window_after: int = DEFAULT_WINDOW_AFTER,
                   index: TrackIndex | None = None) -> pd.DataFrame:
    """Per-frame features of ``events`` (from :func:`mil.cutins.detect.detect_cutins`)."""
    tr = recording.tracks
    idx = index or TrackIndex(tr)
    if events.empty:
        return pd.DataFrame({c: pd.Series(dtype=float) for c in FEATURE_COLUMNS})
    sv = events["sv_id"].to_numpy(np.int64)
    pv = events["pv_id"].to_numpy(np.int64)
    f0 = events["lane_change_frame"].to_numpy(np.int64)
    r_sv0, _ = idx.rows(sv, f0)
    run = idx.run[r_sv0]
    pv_first, pv_last = idx.span(pv)
    k_lo = np.maximum.reduce([np.full_like(f0, -window_before), idx.run_first_frame[run] - f0,
                              pv_first - f0])
    k_hi = np.minimum.reduce([np.full_like(f0, window_after), idx.run_last_frame[run] - f0,
                              pv_last - f0])
    n = np.maximum(k_hi - k_lo + 1, 0)
    ev = np.repeat(np.arange(len(events)), n)
    offsets = np.cumsum(n) - n
    k = np.arange(n.sum()) - np.repeat(offsets, n) + np.repeat(k_lo, n)
    frame = f0[ev] + k
    rs, _ = idx.rows(sv[ev], frame)
    rp, _ = idx.rows(pv[ev], frame)
    x = tr["x_m"].to_numpy()
    v = tr["v_mps"].to_numpy()
    a = tr["a_mps2"].to_numpy()
    length = tr["length_m"].to_numpy()
    lane = idx.lane
    sv_lane = lane[r_sv0][ev]
    out = pd.DataFrame({
        "event_id": events["event_id"].to_numpy()[ev],
        "recording_id": events["recording_id"].to_numpy()[ev],
        "frame": frame,
        "k": k,
        "x_sv_m": x[rs],
        "x_pv_m": x[rp],
        "v_sv_mps": v[rs],
        "v_pv_mps": v[rp],
        "d_m": x[rp] - length[rp] / 2 - (x[rs] + length[rs] / 2),
        "a_sv_mps2": a[rs],
        "v_rel_mps": v[rp] - v[rs],
        "a_pv_mps2": a[rp],
        "pv_in_lane": (lane[rp] == sv_lane).astype(np.int8),
        "len_sv_m": length[rs],
        "len_pv_m": length[rp],
    }, columns=list(FEATURE_COLUMNS))
    return out
