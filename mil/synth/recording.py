"""Synthetic highD recordings (``mil synth``): traffic simulation -> the three highD files.

:func:`generate_recording` simulates one recording (mil.synth_traffic), crops it to the
observed segment, computes every highD column the way highD defines it (neighbours per
frame from lane and position, dhw/thw/ttc/precedingXVelocity with highD's sentinels,
image coordinates and signs per driving direction) and checks each injected cut-in against
the written data. :func:`synthesize` writes N recordings plus ``injected_cutins.csv``.
See docs/highd.md for what the generator guarantees.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from mil import highd
from mil.errors import InputError
from mil.synth.profiles import DRIVER_SETS, PROFILES, TRAFFIC_STATES, traffic_config
from mil.synth.traffic import DT_S, TrafficConfig, TrafficLog, TrafficSim

#: Bumped whenever the output for the same options and seed changes (data made with another
#: version must be regenerated to be reproducible; tests/test_synth.py's fixture test fails
#: when the output changes without the fixture being regenerated). 3: as of commit c79b0ac;
#: 4: signed ttc (real highD's convention), comfortable braking far above v0.
GENERATOR_VERSION = 4
FRAME_RATE_HZ = 25.0
#: Vehicles per hour and direction of the --density presets. "dense" gives a
#: full-size recording (about 350,000 track rows for 900 s on 3+3 lanes, like highD's).
DENSITY_FLOW_VEH_PER_H = {"light": 800.0, "medium": 1500.0, "dense": 2100.0}
INJECTED_CUTINS_FILE = "injected_cutins.csv"
#: Injections that were started but fail a guarantee: neither positives nor ordinary.
REJECTED_CUTINS_FILE = "injected_cutins_rejected.csv"
INJECTED_COLUMNS = ("recording_id", "sv_id", "pv_id", "lane_change_frame")

# What a recorded injected cut-in satisfies in the written data (docs/highd.md).
CUTIN_SV_OBSERVED_BEFORE_S = 2.0
CUTIN_SV_OBSERVED_AFTER_S = 3.0
CUTIN_PV_PRECEDES_FOR_S = 1.0
CUTIN_MAX_THW_S = 0.95
CUTIN_MIN_SV_DECEL_MPS2 = 1.0  # the SV brakes at least this hard within 3 s after


@dataclass
class SynthConfig:
    """Options of ``mil synth`` (one per CLI flag)."""

    recordings: int = 1
    duration_s: float = 900.0
    seed: int = 0
    lanes: int = 3  # per direction: 2 (2+2) or 3 (3+3)
    cutin_rate_per_h: float = 120.0
    density: str = "medium"
    flow_veh_per_h: float | None = None  # overrides density
    truck_share: float | None = None  # default: drawn per recording in [0.15, 0.25]
    first_id: int = 1
    #: "classic": the options above as given; "highd": calibrated to real highD's aggregate
    #: statistics (mil.synth.profiles; docs/highd.md): per recording a traffic state, flow,
    #: truck share and speed limit are drawn, and trucks can be the SV of a cut-in.
    profile: str = "classic"
    #: Force one traffic state (free, dense, congested, stop_and_go); None: the profile's.
    traffic: str | None = None
    #: Driver population: default, cautious, sporty (held-out test sets use the others).
    drivers: str = "default"

    def validate(self) -> None:
        """Raise InputError naming the first bad option (before anything is written)."""
        checks = [
            ("--recordings", self.recordings >= 1, "at least 1"),
            ("--recordings", self.first_id + self.recordings - 1 <= 99,
             "recording ids up to 99 (two-digit highD file names)"),
            ("--duration-s", 10.0 <= self.duration_s <= 7200.0, "between 10 and 7200 s"),
            ("--seed", self.seed >= 0, "a non-negative integer"),
            ("--lanes", self.lanes in (2, 3), "2 or 3 lanes per direction"),
            ("--cutin-rate", 0.0 <= self.cutin_rate_per_h <= 600.0,
             "between 0 and 600 cut-ins per hour"),
            ("--density", self.density in DENSITY_FLOW_VEH_PER_H,
             " or ".join(DENSITY_FLOW_VEH_PER_H)),
            ("--flow-vph", self.flow_veh_per_h is None or 100.0 <= self.flow_veh_per_h <= 6000.0,
             "between 100 and 6000 vehicles per hour and direction"),
            ("--truck-share", self.truck_share is None or 0.0 <= self.truck_share <= 0.6,
             "between 0 and 0.6"),
            ("--first-id", self.first_id >= 1, "at least 1"),
            ("--profile", self.profile in PROFILES, " or ".join(PROFILES)),
            ("--traffic", self.traffic is None or self.traffic in TRAFFIC_STATES,
             " or ".join(TRAFFIC_STATES)),
            ("--drivers", self.drivers in DRIVER_SETS, " or ".join(DRIVER_SETS)),
        ]
        for name, ok, expected in checks:
            if not ok:
                value = {"--recordings": self.recordings, "--duration-s": self.duration_s,
                         "--seed": self.seed, "--lanes": self.lanes,
                         "--cutin-rate": self.cutin_rate_per_h, "--density": self.density,
                         "--flow-vph": self.flow_veh_per_h, "--truck-share": self.truck_share,
                         "--first-id": self.first_id, "--profile": self.profile,
                         "--traffic": self.traffic, "--drivers": self.drivers}[name]
                raise InputError(f"{value!r} is out of range (expected {expected})", field=name)

    @property
    def flow(self) -> float:
        return self.flow_veh_per_h if self.flow_veh_per_h is not None \
            else DENSITY_FLOW_VEH_PER_H[self.density]


@dataclass
class SyntheticRecording:
    """One generated recording: raw highD tables (snake_case) and its ground truth."""

    recording_id: int
    tracks: pd.DataFrame  # raw highD columns (highd.TRACK_FIELDS), image coordinates
    tracks_meta: pd.DataFrame
    recording_meta: dict
    injected_cutins: pd.DataFrame  # INJECTED_COLUMNS, verified against the tracks
    rejected_cutins: pd.DataFrame  # started injections that failed a check, with reason
    stats: dict = field(default_factory=dict)


# ---------------------------------------------------------------------------- neighbours


def compute_neighbours(frame: np.ndarray, direction: np.ndarray, lane: np.ndarray,
                       x_m: np.ndarray, length_m: np.ndarray, ids: np.ndarray,
                       n_lanes: int) -> dict[str, np.ndarray]:
    """highD's eight neighbour columns, vectorised over all rows at once.

    Inputs are normalised: ``x_m`` the centre along travel, ``lane`` 1 = rightmost.
    Per frame and direction, vehicles are sorted by lane and x: the preceding/following
    vehicle is the next/previous one in the same lane; in the lane to the left (lane + 1)
    and right (lane - 1) the nearest vehicles ahead and behind, where one whose bounding
    box overlaps longitudinally is "alongside" (and the next one beyond it is then the
    preceding/following). Returns snake_case column -> ids (0 = none).
    """
    n = len(frame)
    group = (frame.astype(np.int64) * 4 + direction) * 16 + lane
    scale = 4096.0  # |x| < 2000 m
    key = group * scale + (x_m + 2000.0) / 2.0
    order = np.argsort(key, kind="stable")
    k_sorted, id_sorted = key[order], ids[order]
    x_sorted, len_sorted = x_m[order], length_m[order]
    g_sorted = group[order]
    out = {name: np.zeros(n, dtype=np.int64) for name in highd.NEIGHBOUR_FIELDS}
    # Same lane: neighbours in sort order.
    pos = np.empty(n, dtype=np.int64)
    pos[order] = np.arange(n)
    nxt, prv = pos + 1, pos - 1
    ok_n = (nxt < n)
    ok_n[ok_n] = g_sorted[nxt[ok_n]] == group[ok_n]
    ok_p = prv >= 0
    ok_p[ok_p] = g_sorted[prv[ok_p]] == group[ok_p]
    out["preceding_id"][ok_n] = id_sorted[nxt[ok_n]]
    out["following_id"][ok_p] = id_sorted[prv[ok_p]]

    def side(lane_shift: int, prefix: str) -> None:
        tgt_lane = lane + lane_shift
        valid = (tgt_lane >= 1) & (tgt_lane <= n_lanes)
        g = group + lane_shift
        q = g * scale + (x_m + 2000.0) / 2.0
        hi = np.searchsorted(k_sorted, q, side="left")  # first at or ahead of x

        def in_group(p):
            okp = valid & (p >= 0) & (p < n)
            pc = np.clip(p, 0, n - 1)
            okp &= g_sorted[pc] == g
            return okp, pc

        ok_a, a = in_group(hi)
        ok_b, bb = in_group(hi - 1)
        ok_a2, a2 = in_group(hi + 1)
        ok_b2, b2 = in_group(hi - 2)
        overlap_a = ok_a & (np.abs(x_sorted[a] - x_m) < (len_sorted[a] + length_m) / 2)
        overlap_b = ok_b & (np.abs(x_sorted[bb] - x_m) < (len_sorted[bb] + length_m) / 2)
        along = np.where(overlap_a, id_sorted[a], np.where(overlap_b, id_sorted[bb], 0))
        prec = np.where(overlap_a, np.where(ok_a2, id_sorted[a2], 0),
                        np.where(ok_a, id_sorted[a], 0))
        foll = np.where(~overlap_a & overlap_b, np.where(ok_b2, id_sorted[b2], 0),
                        np.where(ok_b, id_sorted[bb], 0))
        out[f"{prefix}_preceding_id"] = np.where(valid, prec, 0)
        out[f"{prefix}_alongside_id"] = np.where(valid, along, 0)
        out[f"{prefix}_following_id"] = np.where(valid, foll, 0)

    side(+1, "left")
    side(-1, "right")
    return out


def _by_track_gradient(values: np.ndarray, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """d/dt per track (central differences, one-sided at the ends; 0 for 1-frame tracks)."""
    n = len(values)
    g = np.zeros(n)
    if n < 2:
        return g
    d = np.diff(values) / DT_S
    first = np.zeros(n, dtype=bool)
    last = np.zeros(n, dtype=bool)
    first[starts] = True
    last[ends - 1] = True
    inner = ~first & ~last
    ii = np.flatnonzero(inner)
    g[ii] = (d[ii - 1] + d[ii]) / 2
    fi = np.flatnonzero(first & ~last)
    g[fi] = d[fi]
    li = np.flatnonzero(last & ~first)
    g[li] = d[li - 1]
    return g


# ---------------------------------------------------------------------------- one recording


def _road_layout(rng: np.random.Generator, lanes: int) -> tuple[float, list[float], list[float]]:
    """Lane width and highD-like marking y positions (image coords, metres, downwards)."""
    lane_w = float(rng.uniform(3.6, 4.0))
    top = float(rng.uniform(8.0, 10.0))
    median = float(rng.uniform(3.0, 4.6))
    upper = [top + k * lane_w for k in range(lanes + 1)]
    lower = [upper[-1] + median + k * lane_w for k in range(lanes + 1)]
    return lane_w, [round(v, 2) for v in upper], [round(v, 2) for v in lower]


def generate_recording(recording_id: int, config: SynthConfig) -> SyntheticRecording:
    """Simulate and assemble one recording (deterministic for (seed, recording_id))."""
    rng = np.random.default_rng([config.seed, recording_id])
    lane_w, upper, lower = _road_layout(rng, config.lanes)
    # Markings are rounded to cm in the file; the simulation uses the same lane width.
    lane_w = round(upper[1] - upper[0], 2)
    tcfg, extra = traffic_config(config, lane_w, rng)
    log = TrafficSim(tcfg, rng).run()
    rec = assemble_recording(recording_id, log, tcfg, upper, lower,
                             standstill_noise_mps=extra["standstill_noise_mps"], rng=rng)
    rec.recording_meta["speed_limit"] = extra["speed_limit"]
    rec.stats["traffic"] = extra["traffic"]
    return rec


def assemble_recording(recording_id: int, log: TrafficLog, tcfg: TrafficConfig,
                       upper: list[float], lower: list[float], *,
                       standstill_noise_mps: float = 0.0,
                       rng: np.random.Generator | None = None) -> SyntheticRecording:
    """Turn a traffic log into highD tables (raw snake_case) and verified ground truth.

    ``standstill_noise_mps``: measurement noise written on the speed of vehicles slower
    than 0.3 m/s, within +-this bound, so that standstill speeds can read slightly
    reversed as in real highD (down to about -0.09 m/s; docs/highd.md).
    """
    n_l = tcfg.lanes_per_direction
    seg = tcfg.observed_length_m
    veh = log.vehicles
    uid_max = int(veh["uid"].max()) if len(veh["uid"]) else 0
    # highD ids: 1.. in order of first appearance (then position), like the dataset.
    first_frame = np.full(uid_max + 1, np.iinfo(np.int64).max)
    np.minimum.at(first_frame, log.uid, log.frame)
    seen = np.flatnonzero(first_frame < np.iinfo(np.int64).max)
    order = np.lexsort((seen, first_frame[seen]))
    uid_to_id = np.zeros(uid_max + 1, dtype=np.int64)
    uid_to_id[seen[order]] = np.arange(1, len(seen) + 1)

    vid = uid_to_id[log.uid]
    row_order = np.lexsort((log.frame, vid))
    frame = log.frame[row_order]
    vid = vid[row_order]
    uid = log.uid[row_order]
    s = log.s_m[row_order]
    y = log.y_m[row_order]
    v = log.v_mps[row_order]
    a = log.a_mps2[row_order]
    lut_dir = np.zeros(uid_max + 1, dtype=np.int64)
    lut_len = np.zeros(uid_max + 1)
    lut_wid = np.zeros(uid_max + 1)
    lut_truck = np.zeros(uid_max + 1, dtype=bool)
    lut_dir[veh["uid"]] = veh["direction"]
    lut_len[veh["uid"]] = veh["length"]
    lut_wid[veh["uid"]] = veh["width"]
    lut_truck[veh["uid"]] = veh["is_truck"]
    direction = lut_dir[uid]
    length = np.round(lut_len[uid], 2)
    width = np.round(lut_wid[uid], 2)
    lane = np.clip(np.floor(y / tcfg.lane_width_m).astype(np.int64) + 1, 1, n_l)
    lane_id = highd.lane_id_from_index(lane, direction, n_l, n_l)

    starts = np.flatnonzero(np.r_[True, vid[1:] != vid[:-1]])
    ends = np.r_[starts[1:], len(vid)]
    vy = _by_track_gradient(y, starts, ends)
    ay = _by_track_gradient(vy, starts, ends)

    nb = compute_neighbours(frame, direction, lane, s, length, vid, n_l)
    prec = nb["preceding_id"]
    has = prec != 0
    # Row of each (preceding id, frame): tracks are sorted by (id, frame), contiguous.
    base = np.zeros(len(seen) + 2, dtype=np.int64)
    base[vid[starts]] = starts - frame[starts]
    prow = np.where(has, base[prec] + frame, 0)
    dhw = np.where(has, s[prow] - length[prow] / 2 - (s + length / 2), 0.0)
    v_pre = np.where(has, v[prow], 0.0)
    thw = np.where(has & (v > 0.01), dhw / np.maximum(v, 0.01), 0.0)
    closing = v - v_pre
    # Signed, as real highD writes it: negative while the gap opens; 0 without a preceding
    # vehicle or when the speeds are equal (closing speed within 1 mm/s).
    defined = has & (np.abs(closing) > 1e-3)
    ttc = np.where(defined, dhw / np.where(defined, closing, 1.0), 0.0)
    v_written = v
    if standstill_noise_mps > 0 and rng is not None:
        slow = v < 0.3
        noise = np.clip(rng.normal(0.0, standstill_noise_mps / 2, int(slow.sum())),
                        -standstill_noise_mps, standstill_noise_mps)
        v_written = v.copy()
        v_written[slow] = v[slow] + noise
    # Image coordinates: direction 2 towards +x in the lower lanes, direction 1 towards -x
    # in the upper lanes; y grows downwards; upper-left corner of the bounding box.
    sign = np.where(direction == 1, -1.0, 1.0)
    xc = np.where(direction == 1, seg - s, s)
    yc = np.where(direction == 1, upper[0] + y, lower[-1] - y)
    tracks = pd.DataFrame({
        "frame": frame,
        "id": vid,
        "x": xc - length / 2,
        "y": yc - width / 2,
        "width": length,
        "height": width,
        "x_velocity": sign * v_written,
        "y_velocity": -sign * vy,
        "x_acceleration": sign * a,
        "y_acceleration": -sign * ay,
        "front_sight_distance": seg - (s + length / 2),
        "back_sight_distance": s - length / 2,
        "dhw": dhw,
        "thw": thw,
        "ttc": ttc,
        "preceding_x_velocity": sign * v_pre,
        **nb,
        "lane_id": lane_id,
    })
    # Keep exact consistency after the writer's 2-decimal rounding: derived columns from
    # rounded inputs would differ by < 0.01, documented in docs/highd.md.
    ids_sorted = vid[starts]
    uid_of_id = np.zeros(len(seen) + 1, dtype=np.int64)
    uid_of_id[vid[starts]] = uid[starts]
    cls = pd.Series(np.where(lut_truck[uid_of_id[ids_sorted]], "Truck", "Car"), index=ids_sorted)
    drv = pd.Series(lut_dir[uid_of_id[ids_sorted]], index=ids_sorted)
    tracks_meta = highd.tracks_meta_from_tracks(tracks, cls, drv)
    n_frames = int(round(tcfg.duration_s / DT_S))
    recording_meta = {
        "id": recording_id,
        "frame_rate": FRAME_RATE_HZ,
        "location_id": 0,  # synthetic (highD's locations are 1-6)
        "speed_limit": -1.0,  # highD: -1 = no speed limit
        "month": "12.2026",
        "week_day": "Sun",
        "start_time": "10:00",
        "duration": round(n_frames / FRAME_RATE_HZ, 2),
        "total_driven_distance": round(float(tracks_meta["traveled_distance"].sum()), 2),
        "total_driven_time": round(float(tracks_meta["num_frames"].sum()) / FRAME_RATE_HZ, 2),
        "num_vehicles": int(len(tracks_meta)),
        "num_cars": int((tracks_meta["vehicle_class"] == "Car").sum()),
        "num_trucks": int((tracks_meta["vehicle_class"] == "Truck").sum()),
        "upper_lane_markings": upper,
        "lower_lane_markings": lower,
    }
    truth, rejected = _verify_cutins(recording_id, log, uid_to_id, tracks, starts, ends,
                                     lane_id)
    stats = dict(log.stats)
    stats.update({"rows": len(tracks), "vehicles": len(tracks_meta),
                  "cutins_recorded": len(truth), "cutins_rejected": len(rejected)})
    return SyntheticRecording(recording_id, tracks, tracks_meta, recording_meta, truth,
                              rejected, stats)


def _verify_cutins(recording_id: int, log: TrafficLog, uid_to_id: np.ndarray,
                   tracks: pd.DataFrame, starts: np.ndarray, ends: np.ndarray,
                   lane_id: np.ndarray) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Split the started injections into those that hold in the written data and the rest.

    Returns (recorded, rejected); rejected has a ``reason`` column and
    ``lane_change_frame`` 0 where the PV never entered the SV's lane while both were seen.
    """
    frame = tracks["frame"].to_numpy()
    prec = tracks["preceding_id"].to_numpy()
    thw = tracks["thw"].to_numpy()
    acc = tracks["x_acceleration"].to_numpy()
    vid = tracks["id"].to_numpy()
    sign = np.where(tracks["x_velocity"].to_numpy() < 0, -1.0, 1.0)
    id_start = {int(vid[st]): (int(st), int(en)) for st, en in zip(starts, ends, strict=True)}
    before = int(round(CUTIN_SV_OBSERVED_BEFORE_S * FRAME_RATE_HZ))
    after = int(round(CUTIN_SV_OBSERVED_AFTER_S * FRAME_RATE_HZ))
    precede = int(round(CUTIN_PV_PRECEDES_FOR_S * FRAME_RATE_HZ))
    rows, rejected = [], []

    def check(sv_id: int, pv_id: int) -> tuple[int, str]:
        if sv_id == 0 or pv_id == 0 or sv_id not in id_start or pv_id not in id_start:
            return 0, "not_observed"
        s0, s1 = id_start[sv_id]
        p0, p1 = id_start[pv_id]
        # The lane change frame: first frame the PV's laneId equals the SV's.
        pv_frames = frame[p0:p1]
        sv_first, sv_last = frame[s0], frame[s1 - 1]
        pr = np.flatnonzero((pv_frames >= sv_first) & (pv_frames <= sv_last)) + p0
        if len(pr) < 2:
            return 0, "not_observed"
        same = lane_id[pr] == lane_id[s0 + (frame[pr] - sv_first)]
        enter = np.flatnonzero(same[1:] & ~same[:-1]) + 1
        if len(enter) == 0:
            return 0, "no_lane_change"
        lc_frame = int(frame[pr[enter[0]]])
        r_sv = s0 + (lc_frame - sv_first)
        if lc_frame - before < sv_first or lc_frame + after > sv_last:
            return lc_frame, "sv_not_observed_in_window"
        if np.any(lane_id[r_sv - before:r_sv + after + 1] != lane_id[r_sv]):
            return lc_frame, "sv_changed_lane"
        if np.any(prec[r_sv:r_sv + precede + 1] != pv_id):
            return lc_frame, "pv_not_preceding"
        if not (0 < thw[r_sv] <= CUTIN_MAX_THW_S):
            return lc_frame, "thw_too_large"
        if (sign[r_sv] * acc[r_sv:r_sv + after + 1]).min() > -CUTIN_MIN_SV_DECEL_MPS2:
            return lc_frame, "sv_did_not_brake"
        return lc_frame, ""

    for c in log.cutins:
        if not c.started_lateral:
            continue
        sv_id = int(uid_to_id[c.sv_uid]) if c.sv_uid < len(uid_to_id) else 0
        pv_id = int(uid_to_id[c.pv_uid]) if c.pv_uid < len(uid_to_id) else 0
        lc_frame, reason = check(sv_id, pv_id)
        if reason:
            rejected.append((recording_id, sv_id, pv_id, lc_frame, reason))
        else:
            rows.append((recording_id, sv_id, pv_id, lc_frame))
    truth = pd.DataFrame(rows, columns=list(INJECTED_COLUMNS)).astype(np.int64)
    rej = pd.DataFrame(rejected, columns=[*INJECTED_COLUMNS, "reason"])
    return truth, rej


# ---------------------------------------------------------------------------- many


def synthesize(out_dir: str | Path, config: SynthConfig, progress: bool = True) -> dict:
    """Write ``config.recordings`` recordings and ``injected_cutins.csv`` into ``out_dir``.

    Options are validated before anything is written. Returns a summary (paths, stats).
    """
    config.validate()
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError("exists and is not a folder", file=str(out_dir), field="--out")
    from tqdm import tqdm

    ids = list(range(config.first_id, config.first_id + config.recordings))
    truths, rejects, stats = [], [], {}
    out_dir.mkdir(parents=True, exist_ok=True)
    truth = pd.DataFrame(columns=list(INJECTED_COLUMNS))
    for k, rid in enumerate(tqdm(ids, desc="mil synth", unit="rec", disable=not progress)):
        rec = generate_recording(rid, config)
        highd.write_recording(out_dir, rid, rec.tracks, rec.tracks_meta, rec.recording_meta)
        truths.append(rec.injected_cutins)
        rejects.append(rec.rejected_cutins)
        stats[rid] = rec.stats
        # Ground truth after every recording: an interrupted run leaves a consistent folder.
        done = ids[:k + 1]
        truth = _write_table(out_dir / INJECTED_CUTINS_FILE, truths, done,
                             list(INJECTED_COLUMNS))
        _write_table(out_dir / REJECTED_CUTINS_FILE, rejects, done,
                     [*INJECTED_COLUMNS, "reason"])
    path = out_dir / INJECTED_CUTINS_FILE
    return {"out_dir": out_dir, "recording_ids": ids, "injected_cutins": path,
            "n_cutins": int(len(truth)), "stats": stats}


def _write_table(path: Path, parts: list[pd.DataFrame], ids: list[int],
                 columns: list[str]) -> pd.DataFrame:
    """Write per-recording rows; rows of other recordings already in the file are kept."""
    parts = [p for p in parts if len(p)]
    table = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=columns)
    if path.exists():
        old = pd.read_csv(path)
        if list(old.columns) == columns:
            old = old[~old["recording_id"].isin(ids)]
            table = pd.concat([old, table], ignore_index=True) if len(old) else table
    table = table[columns].sort_values(["recording_id", "lane_change_frame", "sv_id"])
    tmp = path.with_name(path.name + ".tmp")
    table.to_csv(tmp, index=False, lineterminator="\n")
    os.replace(tmp, path)
    return table

