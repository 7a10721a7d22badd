"""Benchmark: read + detect cut-ins on a full-size highD recording, mil vs highD-style baseline.

mil: ``mil.highd.read_recording`` (validated, normalised, vectorised) + ``mil.cutins.detect.detect_cutins``.
Baseline: the way highD's own Python tooling (``read_csv.py`` of highD-dataset) reads the
same three files -- pandas ``read_csv``, ``groupby`` track id into one dict of numpy arrays
per track -- then the same cut-in rules applied with a per-track Python loop.

All run side by side in this process, medians over ``--repeats``, in three columns:
the baseline, mil cold (``read_recording(cache=False)``: parse + validate + normalise every
time) and mil warm (a hit of the parsed-recording cache, in a private temporary cache
folder). All must find the same events (checked and printed).

    python bench/bench_extract.py                      # generates a recording with mil synth
    python bench/bench_extract.py --recording DIR/01_tracks.csv
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from mil import highd
from mil.cutins.detect import CutinThresholds, detect_cutins

MIN_ROWS = 350_000  # a full highD recording (docs/references.md)


# ----------------------------------------------------------------- highD-style baseline
# Reading as highD-dataset's src/data_management/read_csv.py does.

def read_track_csv(path: Path) -> list[dict]:
    df = pd.read_csv(path)
    grouped = df.groupby(["id"], sort=False)
    tracks = [None] * grouped.ngroups
    for current, (group_id, rows) in enumerate(grouped):
        bounding_boxes = np.transpose(np.array([rows["x"].values, rows["y"].values,
                                                rows["width"].values, rows["height"].values]))
        tracks[current] = {
            "id": np.int64(group_id[0] if isinstance(group_id, tuple) else group_id),
            "frame": rows["frame"].values,
            "bbox": bounding_boxes,
            "xVelocity": rows["xVelocity"].values,
            "yVelocity": rows["yVelocity"].values,
            "xAcceleration": rows["xAcceleration"].values,
            "yAcceleration": rows["yAcceleration"].values,
            "frontSightDistance": rows["frontSightDistance"].values,
            "backSightDistance": rows["backSightDistance"].values,
            "thw": rows["thw"].values,
            "ttc": rows["ttc"].values,
            "dhw": rows["dhw"].values,
            "precedingXVelocity": rows["precedingXVelocity"].values,
            "precedingId": rows["precedingId"].values,
            "followingId": rows["followingId"].values,
            "leftFollowingId": rows["leftFollowingId"].values,
            "leftAlongsideId": rows["leftAlongsideId"].values,
            "leftPrecedingId": rows["leftPrecedingId"].values,
            "rightFollowingId": rows["rightFollowingId"].values,
            "rightAlongsideId": rows["rightAlongsideId"].values,
            "rightPrecedingId": rows["rightPrecedingId"].values,
            "laneId": rows["laneId"].values,
        }
    return tracks


def read_static_info(path: Path) -> dict[int, dict]:
    df = pd.read_csv(path)
    static = {}
    for i_row in range(df.shape[0]):
        track_id = int(df["id"][i_row])
        static[track_id] = {
            "id": track_id,
            "width": float(df["width"][i_row]),
            "height": float(df["height"][i_row]),
            "initialFrame": int(df["initialFrame"][i_row]),
            "finalFrame": int(df["finalFrame"][i_row]),
            "numFrames": int(df["numFrames"][i_row]),
            "class": str(df["class"][i_row]),
            "drivingDirection": float(df["drivingDirection"][i_row]),
            "numLaneChanges": int(df["numLaneChanges"][i_row]),
        }
    return static


def read_meta_info(path: Path) -> dict:
    df = pd.read_csv(path)
    return {"id": int(df["id"][0]), "frameRate": int(df["frameRate"][0])}


def baseline_read(folder: Path, rid: int) -> tuple[list[dict], dict, dict]:
    files = highd.recording_files(folder, rid)
    return (read_track_csv(files["tracks"]), read_static_info(files["tracksMeta"]),
            read_meta_info(files["recordingMeta"]))


def baseline_detect(data: tuple[list[dict], dict, dict],
                    crit: CutinThresholds) -> list[tuple[int, int, int]]:
    """Per-track Python loop with the same rules as mil.cutins.detect.detect_cutins."""
    tracks, static, meta = data
    fps = meta["frameRate"]
    by_id = {}
    for t in tracks:  # normalise each track to the direction of travel
        sign = -1.0 if static[int(t["id"])]["drivingDirection"] == 1 else 1.0
        length = t["bbox"][:, 2]
        t["x_along"] = sign * (t["bbox"][:, 0] + length / 2)
        t["v_along"] = sign * t["xVelocity"]
        t["a_along"] = sign * t["xAcceleration"]
        t["length"] = length
        by_id[int(t["id"])] = t
    nb, na = crit.min_frames_before, crit.min_frames_after
    decel_frames = int(round(crit.decel_window_s * fps))
    half_s = int(round(fps))
    events = []
    for pv_track in tracks:
        lanes = pv_track["laneId"]
        pv = int(pv_track["id"])
        for i in range(1, len(lanes)):
            if lanes[i] == lanes[i - 1]:
                continue
            sv = int(pv_track["followingId"][i])
            if sv == 0:
                continue
            f = int(pv_track["frame"][i])
            s = by_id[sv]
            j = f - int(s["frame"][0])
            if not (1 <= j < len(s["frame"])):
                continue
            if s["precedingId"][j] != pv or s["laneId"][j] != lanes[i] or s["precedingId"][j - 1] == pv:
                continue
            if j - nb < 0 or j + na >= len(s["frame"]) or i - nb < 0 or i + na >= len(lanes):
                continue
            if np.any(s["laneId"][j - nb:j + na + 1] != s["laneId"][j]):
                continue
            k = crit.min_pv_in_lane_frames
            if i + k - 1 >= len(lanes) or np.any(lanes[i:i + k] != lanes[i]):
                continue
            gap = (pv_track["x_along"][i] - pv_track["length"][i] / 2
                   - (s["x_along"][j] + s["length"][j] / 2))
            v_sv, v_pv = s["v_along"][j], pv_track["v_along"][i]
            thw = gap / max(v_sv, 0.1)
            ttc = gap / (v_sv - v_pv) if v_sv > v_pv else float("inf")
            min_ax = float(np.min(s["a_along"][j:j + decel_frames + 1]))
            _lat = float(np.max(np.abs(pv_track["yVelocity"][max(i - half_s, 0):i + half_s + 1])))
            if thw > crit.max_thw_s or -min_ax < crit.min_sv_decel_mps2:
                continue
            if gap <= crit.min_gap_m or v_sv < crit.min_v_sv_mps:
                continue
            if crit.max_gap_m is not None and gap > crit.max_gap_m:
                continue
            if crit.max_ttc_s is not None and ttc > crit.max_ttc_s:
                continue
            events.append((sv, pv, f))
    return sorted(events)


def mil_detect(rec, crit: CutinThresholds) -> list[tuple[int, int, int]]:
    ev = detect_cutins(rec, crit)
    return sorted(zip(ev.sv_id.tolist(), ev.pv_id.tolist(), ev.lane_change_frame.tolist(),
                      strict=True))


# ----------------------------------------------------------------------------- main


def generate(out: Path, duration_s: float, seed: int) -> tuple[Path, int]:
    cmd = [sys.executable, "-m", "mil.cli", "synth", "--out", str(out), "--recordings", "1",
           "--duration-s", str(duration_s), "--seed", str(seed), "--density", "dense",
           "--no-progress"]
    print("generating:", " ".join(cmd[2:]), flush=True)
    subprocess.run(cmd, check=True)
    return out, highd.list_recording_ids(out)[0]


def timed(fn, repeats: int):
    times, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def _cache_env(cache_root: Path):
    """Route mil's parsed-recording cache to a private folder for this run."""
    os.environ["MIL_CACHE_DIR"] = str(cache_root)
    os.environ.pop("MIL_CACHE", None)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recording", help="a recording's XX_tracks.csv (default: generate one)")
    ap.add_argument("--duration-s", type=float, default=900.0,
                    help="length of the generated recording (default 900 s)")
    ap.add_argument("--seed", type=int, default=99)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    crit = CutinThresholds()
    with tempfile.TemporaryDirectory() as tmp:
        _cache_env(Path(tmp) / "cache")  # never the user's cache, removed afterwards
        if args.recording:
            folder, rid = highd.resolve_recording(args.recording, None)
        else:
            folder, rid = generate(Path(tmp) / "data", args.duration_s, args.seed)
        tracks_file = highd.recording_files(folder, rid)["tracks"]
        t_parse, raw = timed(lambda: pd.read_csv(tracks_file), args.repeats)
        n_rows = len(raw)
        del raw
        print(f"recording {rid} in {folder}: {n_rows} track rows "
              f"({tracks_file.stat().st_size / 1e6:.0f} MB tracks file)")
        if n_rows < MIN_ROWS:
            print(f"warning: fewer than {MIN_ROWS} rows, not a full-size recording "
                  "(use a longer --duration-s)")
        t = {}
        t["base", "read"], data = timed(lambda: baseline_read(folder, rid), args.repeats)
        t["base", "detect"], ev_base = timed(lambda: baseline_detect(data, crit), args.repeats)
        t["cold", "read"], rec = timed(lambda: highd.read_recording(folder, rid, cache=False),
                                       args.repeats)
        t["cold", "detect"], ev_cold = timed(lambda: mil_detect(rec, crit), args.repeats)
        t0 = time.perf_counter()
        highd.read_recording(folder, rid)  # miss: parse, validate, store the entry
        t_store = time.perf_counter() - t0
        t["warm", "read"], rec_w = timed(lambda: highd.read_recording(folder, rid), args.repeats)
        t["warm", "detect"], ev_warm = timed(lambda: mil_detect(rec_w, crit), args.repeats)
        same_data = rec.tracks.equals(rec_w.tracks) and rec.vehicles.equals(rec_w.vehicles)
    for k in ("base", "cold", "warm"):
        t[k, "total"] = t[k, "read"] + t[k, "detect"]
    print(f"medians of {args.repeats} runs: seconds (rows/s); ratio = baseline / mil")
    print(f"{'stage':<7} {'baseline (highD-style)':>24} {'mil cold (no cache)':>24} {'ratio':>6} "
          f"{'mil warm (cache hit)':>24} {'ratio':>6}")
    for stage in ("read", "detect", "total"):
        cells = []
        for k in ("base", "cold", "warm"):
            v = t[k, stage]
            cells.append(f"{v:8.3f} ({n_rows / v:12,.0f})")
            if k != "base":
                cells.append(f"{t['base', stage] / v:5.1f}x")
        print(f"{stage:<7} {cells[0]:>24} {cells[1]:>24} {cells[2]:>6} {cells[3]:>24} "
              f"{cells[4]:>6}")
    print(f"reference: pd.read_csv of the tracks file alone {t_parse:.3f} s; first mil read "
          f"with the cache on (miss: parse + validate + store) {t_store:.3f} s")
    print("baseline: highD read_csv.py (pandas + groupby into per-track dicts, no checks) + "
          "per-track Python loop; mil cold: highd.read_recording(cache=False) (validated, "
          "normalised) + cutin.detect_cutins; mil warm: the same with the parsed-recording cache")
    for k, label in (("cold", "cold"), ("warm", "warm")):
        print(f"whole pipeline, mil {label}: {t['base', 'total'] / t[k, 'total']:.1f}x the "
              f"baseline (target >= 5x), {t[k, 'total']:.2f} s per recording (target < 5 s)")
    print(f"events: baseline {len(ev_base)}, mil cold {len(ev_cold)}, mil warm {len(ev_warm)}; "
          f"identical: {ev_base == ev_cold == ev_warm}; cached data equals fresh read: {same_data}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
