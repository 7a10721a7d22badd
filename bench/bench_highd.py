"""Benchmark of the highD reader and the generator's neighbour computation.

Side by side in one run, medians of --repeats:

1. read + validate + normalise one full-size recording with ``mil.highd.read_recording``
   (cold: ``cache=False``; warm: a hit of the parsed-recording cache) vs a baseline that reads the same files the way highD's own Python tooling does
   (pandas, then group by track into one dict of arrays per vehicle), without validation;
2. highD's eight neighbour columns for all rows: ``mil.synth.compute_neighbours``
   (one sort of the whole table) vs a per-frame Python loop over the vehicles of each
   frame (on a slice of frames, scaled to rows per second);
3. generation time of the recording itself (``mil synth``), absolute.

    python bench/bench_highd.py                   # generates a dense 900 s 3+3 recording
    python bench/bench_highd.py --recording DIR/01_tracks.csv
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
from bench_extract import timed  # same folder: run as python bench/bench_highd.py

from mil import highd
from mil.synth import SynthConfig, compute_neighbours, synthesize


def baseline_read(folder: Path, rid: int) -> dict:
    """highD tooling style: pandas read, then per-track dicts of numpy arrays."""
    files = highd.recording_files(folder, rid)
    df = pd.read_csv(files["tracks"])
    tracks = {}
    for vid, group in df.groupby("id", sort=False):
        tracks[vid] = {col: group[col].to_numpy() for col in df.columns if col != "id"}
    meta = pd.read_csv(files["tracksMeta"]).set_index("id").to_dict(orient="index")
    rec_meta = pd.read_csv(files["recordingMeta"]).iloc[0].to_dict()
    return {"tracks": tracks, "meta": meta, "recording": rec_meta}


def baseline_neighbours(t: pd.DataFrame, n_lanes: int) -> dict[str, np.ndarray]:
    """Per frame, per vehicle: scan the other vehicles of the frame (plain Python)."""
    out = {name: np.zeros(len(t), dtype=np.int64) for name in highd.NEIGHBOUR_FIELDS}
    for _, rows in t.groupby("frame", sort=False).indices.items():
        frame_rows = [(int(r), int(t.direction.iat[r]), int(t.lane.iat[r]), float(t.x_m.iat[r]),
                       float(t.length_m.iat[r]), int(t.id.iat[r])) for r in rows]
        for r, d, lane, x, length, _vid in frame_rows:
            best = {}
            for r2, d2, lane2, x2, l2, vid2 in frame_rows:
                if r2 == r or d2 != d:
                    continue
                shift = lane2 - lane
                if shift not in (-1, 0, 1):
                    continue
                side = {0: "", 1: "left_", -1: "right_"}[shift]
                dx = x2 - x
                overlap = shift != 0 and abs(dx) < (l2 + length) / 2
                kind = "alongside" if overlap else ("preceding" if dx > 0 else "following")
                key = side + kind
                if key not in best or abs(dx) < best[key][0]:
                    best[key] = (abs(dx), vid2)
            for key, (_, vid2) in best.items():
                out[key + "_id"][r] = vid2
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recording", help="a recording's XX_tracks.csv (default: generate one)")
    ap.add_argument("--duration-s", type=float, default=900.0)
    ap.add_argument("--seed", type=int, default=31)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--baseline-frames", type=int, default=500,
                    help="frames for the per-frame Python neighbour baseline (default 500)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        if args.recording:
            folder, rid = highd.resolve_recording(args.recording)
        else:
            folder, rid = Path(tmp), 1
            t0 = time.perf_counter()
            summary = synthesize(folder, SynthConfig(duration_s=args.duration_s, seed=args.seed,
                                                     density="dense"), progress=False)
            gen_s = time.perf_counter() - t0
            st = summary["stats"][1]
            print(f"generate: mil synth --density dense --duration-s {args.duration_s:g} "
                  f"--seed {args.seed}: {gen_s:.1f} s for {st['rows']} rows, "
                  f"{st['vehicles']} vehicles, {st['cutins_recorded']} cut-ins "
                  f"({args.duration_s / gen_s:.0f}x real time)")
        t_mil, rec = timed(lambda: highd.read_recording(folder, rid, cache=False),
                           args.repeats)
        t_base, _ = timed(lambda: baseline_read(folder, rid), args.repeats)
        os.environ["MIL_CACHE_DIR"] = str(Path(tmp) / "cache")  # private, removed afterwards
        os.environ.pop("MIL_CACHE", None)
        highd.read_recording(folder, rid)  # store the entry
        t_warm, _ = timed(lambda: highd.read_recording(folder, rid), args.repeats)
        n = len(rec.tracks)
        print(f"read {n} rows: baseline (pandas + per-track dicts, no checks) {t_base:.3f} s "
              f"({n / t_base:,.0f} rows/s) | mil.highd cold (parse + validate + normalise) "
              f"{t_mil:.3f} s ({n / t_mil:,.0f} rows/s), ratio {t_base / t_mil:.2f}x | "
              f"mil.highd warm (cache hit) {t_warm:.3f} s ({n / t_warm:,.0f} rows/s), "
              f"ratio {t_base / t_warm:.1f}x")

        t = rec.tracks
        n_lanes = max(rec.lanes_per_direction.values())
        args_nb = (t.frame.to_numpy(), t.direction.to_numpy(), t.lane.to_numpy(),
                   t.x_m.to_numpy(), t.length_m.to_numpy(), t.id.to_numpy(), n_lanes)
        t_vec, nb = timed(lambda: compute_neighbours(*args_nb), args.repeats)
        frames = np.sort(t.frame.unique())[:args.baseline_frames]
        sub = t[t.frame.isin(frames)].reset_index(drop=True)
        t_loop, nb_loop = timed(lambda: baseline_neighbours(sub, n_lanes), 1)
        vec_rate, loop_rate = n / t_vec, len(sub) / t_loop
        # Same answer on the slice (alongside ties aside, the definitions agree).
        mask = t.frame.isin(frames).to_numpy()
        agree = np.mean([np.mean(nb[k][mask] == nb_loop[k]) for k in ("preceding_id",
                                                                      "following_id")])
        print(f"neighbours: vectorised {t_vec:.3f} s for {n} rows ({vec_rate:,.0f} rows/s) | "
              f"per-frame Python loop {t_loop:.2f} s for {len(sub)} rows "
              f"({loop_rate:,.0f} rows/s) | ratio {vec_rate / loop_rate:.0f}x "
              f"(preceding/following agree on {agree:.1%} of the slice)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
