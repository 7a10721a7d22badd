"""Detection of aggressive cut-ins in a normalised highD recording (vectorised).

A cut-in is a lane change of a vehicle (the PV) into the lane of a vehicle behind it (the
SV) such that the SV's ``preceding_id`` becomes the PV at the lane-change frame (the first
frame with the PV's centre in the new lane, highD's ``laneId`` convention). It is
*aggressive* when it leaves the SV a short time headway and the SV has to brake
(:class:`CutinThresholds`, every threshold documented with its source).

Everything works on whole columns (numpy fancy indexing through :class:`TrackIndex`), never
on one row at a time: a full highD recording (~350,000 rows) is screened in ~10 ms.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from mil.cutins.settings import CutinThresholds
from mil.errors import InputError

#: Columns of the events table, in order (docs/contracts.md "Extraction output").
EVENT_COLUMNS = (
    "event_id", "recording_id", "sv_id", "pv_id", "lane_change_frame", "leader_id",
    "gap_at_cutin_m", "thw_at_cutin_s", "ttc_at_cutin_s", "v_sv_mps", "v_rel_mps",
    "min_ax_sv_mps2", "lateral_speed_mps", "split_key",
    # extras
    "v_pv_mps", "a_sv_at_cutin_mps2", "len_sv_m", "len_pv_m", "lane", "from_lane",
    "direction", "frame_rate_hz", "sv_first_frame", "sv_last_frame", "pv_first_frame",
    "pv_last_frame",
)


class TrackIndex:
    """Positional index into ``tracks`` sorted by (id, frame) with contiguous frames.

    ``rows(ids, frames)`` gives the row of each (id, frame) in O(1), fully vectorised; lane
    runs (maximal stretches of one vehicle in one lane) are numbered for "stays in the lane"
    checks.
    """

    def __init__(self, tracks: pd.DataFrame, file: str = "tracks"):
        vid = tracks["id"].to_numpy(np.int64)
        frame = tracks["frame"].to_numpy(np.int64)
        lane = tracks["lane"].to_numpy(np.int64)
        n = len(vid)
        if n and np.any(np.diff(vid) < 0):
            raise InputError("tracks are not sorted by (id, frame)", file=file, field="id")
        self.ids, self.start, counts = np.unique(vid, return_index=True, return_counts=True)
        self.first_frame = frame[self.start]
        self.last_frame = frame[self.start + counts - 1]
        if np.any(self.last_frame - self.first_frame + 1 != counts):
            bad = self.ids[self.last_frame - self.first_frame + 1 != counts][:5]
            raise InputError(f"frames are not contiguous for vehicles {bad.tolist()}",
                             file=file, field="frame")
        self.vid, self.frame, self.lane = vid, frame, lane
        new_run = np.ones(n, dtype=bool)
        if n:
            new_run[1:] = (vid[1:] != vid[:-1]) | (lane[1:] != lane[:-1])
        self.run = np.cumsum(new_run) - 1  # run number per row
        run_starts = np.flatnonzero(new_run)
        run_ends = np.r_[run_starts[1:], n] - 1
        self.run_first_frame = frame[run_starts] if n else frame[:0]
        self.run_last_frame = frame[run_ends] if n else frame[:0]

    def _slot(self, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ids = np.asarray(ids, dtype=np.int64)
        slot = np.searchsorted(self.ids, ids)
        slot_c = np.minimum(slot, max(len(self.ids) - 1, 0))
        known = (len(self.ids) > 0) & (self.ids[slot_c] == ids) if len(self.ids) else np.zeros(
            ids.shape, dtype=bool)
        return slot_c, known

    def rows(self, ids: np.ndarray, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(row, valid) for each (id, frame); invalid rows are set to 0."""
        ids = np.asarray(ids, dtype=np.int64)
        frames = np.asarray(frames, dtype=np.int64)
        slot, known = self._slot(ids)
        if not len(self.ids):
            return np.zeros(np.broadcast(ids, frames).shape, dtype=np.int64), known
        first = self.first_frame[slot]
        valid = known & (frames >= first) & (frames <= self.last_frame[slot])
        row = np.where(valid, self.start[slot] + frames - first, 0)
        return row, valid

    def span(self, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(first_frame, last_frame) per vehicle id (ids must be known)."""
        slot, _ = self._slot(ids)
        return self.first_frame[slot], self.last_frame[slot]


def event_ids(recording_id: int, sv: np.ndarray, pv: np.ndarray, frame: np.ndarray) -> list[str]:
    """Event ids like ``r01_sv0123_pv0456_f01234`` (docs/contracts.md)."""
    return [f"r{recording_id:02d}_sv{s:04d}_pv{p:04d}_f{f:05d}"
            for s, p, f in zip(sv, pv, frame, strict=True)]


def _window_reduce(values: np.ndarray, index: TrackIndex, ids: np.ndarray,
                   frames: np.ndarray, lo: int, hi: int, how: str) -> np.ndarray:
    """min/max of ``values`` over frames [frames+lo, frames+hi] of each vehicle, clipped."""
    offsets = np.arange(lo, hi + 1)
    f2 = frames[:, None] + offsets[None, :]
    rows, valid = index.rows(np.broadcast_to(ids[:, None], f2.shape), f2)
    fill = np.inf if how == "min" else -np.inf
    vals = np.where(valid, values[rows], fill)
    out = vals.min(axis=1) if how == "min" else vals.max(axis=1)
    return np.where(valid.any(axis=1), out, np.nan)


def lane_changes(tracks: pd.DataFrame) -> pd.DataFrame:
    """Every lane change: row (first row in the new lane), id, frame, from_lane, lane."""
    vid = tracks["id"].to_numpy(np.int64)
    lane = tracks["lane"].to_numpy(np.int64)
    r = np.flatnonzero((vid[1:] == vid[:-1]) & (lane[1:] != lane[:-1])) + 1
    return pd.DataFrame({
        "row": r, "id": vid[r], "frame": tracks["frame"].to_numpy(np.int64)[r],
        "from_lane": lane[r - 1], "lane": lane[r],
    })


def _cut_ins(lc: pd.DataFrame, idx: TrackIndex, col: dict[str, np.ndarray],
             crit: CutinThresholds) -> tuple[np.ndarray, ...]:
    """The lane changes that are cut-ins in front of an SV observed long enough: rows and
    ids of SV and PV, frame, new and old lane, and the SV's row one frame before."""
    r_pv = lc["row"].to_numpy()
    pv = lc["id"].to_numpy()
    f = lc["frame"].to_numpy()
    new_lane = lc["lane"].to_numpy()

    # The SV: the vehicle behind the PV in its new lane, whose leader becomes the PV now.
    sv = col["following_id"][r_pv].astype(np.int64)
    r_sv, ok = idx.rows(sv, f)
    ok &= sv > 0
    ok &= col["preceding_id"][r_sv].astype(np.int64) == pv
    ok &= idx.lane[r_sv] == new_lane
    r_sv_prev, ok_prev = idx.rows(sv, f - 1)
    ok &= ok_prev & (col["preceding_id"][r_sv_prev].astype(np.int64) != pv)

    # Observed long enough, SV in its lane throughout, PV stays in the lane.
    nb, na = int(crit.min_frames_before), int(crit.min_frames_after)
    r_a, va = idx.rows(sv, f - nb)
    r_b, vb = idx.rows(sv, f + na)
    ok &= va & vb & (idx.run[r_a] == idx.run[r_sv]) & (idx.run[r_b] == idx.run[r_sv])
    _, vpa = idx.rows(pv, f - nb)
    _, vpb = idx.rows(pv, f + na)
    ok &= vpa & vpb
    r_pin, vpin = idx.rows(pv, f + int(crit.min_pv_in_lane_frames) - 1)
    ok &= vpin & (idx.run[r_pin] == idx.run[r_pv])

    keep = np.flatnonzero(ok)
    return (r_sv[keep], r_pv[keep], sv[keep], pv[keep], f[keep], new_lane[keep],
            lc["from_lane"].to_numpy()[keep], r_sv_prev[keep])


def detect_cutins(recording, criteria: CutinThresholds | None = None,
                  index: TrackIndex | None = None) -> pd.DataFrame:
    """The aggressive cut-ins of one recording, one row per event (columns EVENT_COLUMNS).

    ``recording`` is a :class:`mil.highd.Recording` (or anything with ``recording_id``,
    ``frame_rate_hz`` and normalised ``tracks``).
    """
    crit = (criteria or CutinThresholds()).validate()
    tr = recording.tracks
    rid = int(recording.recording_id)
    fps = float(recording.frame_rate_hz)
    idx = index or TrackIndex(tr, file=f"recording {rid}")
    col = {c: tr[c].to_numpy() for c in ("x_m", "v_mps", "a_mps2", "vy_mps", "length_m",
                                         "preceding_id", "following_id", "direction")}
    r_sv, r_pv, sv, pv, f, new_lane, from_lane, r_sv_prev = _cut_ins(lane_changes(tr), idx,
                                                                     col, crit)

    x_sv, x_pv = col["x_m"][r_sv], col["x_m"][r_pv]
    len_sv, len_pv = col["length_m"][r_sv], col["length_m"][r_pv]
    v_sv, v_pv = col["v_mps"][r_sv], col["v_mps"][r_pv]
    gap = x_pv - len_pv / 2 - (x_sv + len_sv / 2)
    thw = gap / np.maximum(v_sv, 0.1)
    closing = v_sv - v_pv
    with np.errstate(divide="ignore", invalid="ignore"):
        ttc = np.where(closing > 0, gap / closing, np.inf)
    decel_frames = int(round(crit.decel_window_s * fps))
    min_ax = _window_reduce(col["a_mps2"], idx, sv, f, 0, decel_frames, "min")
    half_s = int(round(fps))  # the PV's peak lateral speed within +-1 s of the crossing
    lat = _window_reduce(np.abs(col["vy_mps"]), idx, pv, f, -half_s, half_s, "max")

    agg = (thw <= crit.max_thw_s) & (-min_ax >= crit.min_sv_decel_mps2)
    agg &= (gap > crit.min_gap_m) & (v_sv >= crit.min_v_sv_mps)
    if crit.max_gap_m is not None:
        agg &= gap <= crit.max_gap_m
    if crit.max_ttc_s is not None:
        agg &= ttc <= crit.max_ttc_s
    sel = np.flatnonzero(agg)

    sv_first, sv_last = idx.span(sv[sel])
    pv_first, pv_last = idx.span(pv[sel])
    events = pd.DataFrame({
        "event_id": event_ids(rid, sv[sel], pv[sel], f[sel]),
        "recording_id": rid,
        "sv_id": sv[sel],
        "pv_id": pv[sel],
        "lane_change_frame": f[sel],
        "leader_id": col["preceding_id"][r_sv_prev[sel]].astype(np.int64),
        "gap_at_cutin_m": gap[sel],
        "thw_at_cutin_s": thw[sel],
        "ttc_at_cutin_s": ttc[sel],
        "v_sv_mps": v_sv[sel],
        "v_rel_mps": -closing[sel],
        "min_ax_sv_mps2": min_ax[sel],
        "lateral_speed_mps": lat[sel],
        # Events of one SV share a key: their windows may overlap, so a split by event
        # must keep them on the same side (no leakage between train and test).
        "split_key": [f"r{rid:02d}_sv{s:04d}" for s in sv[sel]],
        "v_pv_mps": v_pv[sel],
        "a_sv_at_cutin_mps2": col["a_mps2"][r_sv[sel]],
        "len_sv_m": len_sv[sel],
        "len_pv_m": len_pv[sel],
        "lane": new_lane[sel],
        "from_lane": from_lane[sel],
        "direction": col["direction"][r_sv[sel]].astype(np.int64),
        "frame_rate_hz": fps,
        "sv_first_frame": sv_first,
        "sv_last_frame": sv_last,
        "pv_first_frame": pv_first,
        "pv_last_frame": pv_last,
    }, columns=list(EVENT_COLUMNS))
    return events.sort_values(["lane_change_frame", "sv_id"], kind="stable").reset_index(drop=True)
