"""Training and inference benchmark for the LSTM predictor (side by side, medians).

1. Training time to convergence on the shipped dataset (training/data) with the default
   configuration (Adam lr 1e-4, half-MSE, early stopping patience 5), 2 torch threads;
   target ≤ 10 min on the 2-core CPU. Side by side: the median epoch time with 1 thread.
2. Streaming inference per step: the numpy core (fmus/predictor/predictor_core.py) against
   the same torch model stepped one frame at a time with its state carried; target
   ≤ 200 µs per step for the shipped LSTM.

    python bench/bench_training.py            # full (minutes)
    python bench/bench_training.py --quick    # a few epochs + a short inference run
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fmus.predictor.predictor_core import RAW_INPUTS  # noqa: E402
from training.dataset import load_dataset, split_events  # noqa: E402
from training.export import export_lstm  # noqa: E402
from training.train import TrainConfig, train_model  # noqa: E402


def bench_training(data: Path, quick: bool) -> tuple:
    ds = load_dataset(data)
    split = split_events(ds)
    frames = sum(s.length for s in ds.subset(split.train))
    print(f"dataset {data}: {len(ds.sequences)} events ({len(split.train)} train, "
          f"{len(split.val)} val, {len(split.test)} test), {frames} training frames, "
          f"hash {ds.data_hash}")
    cfg = TrainConfig(max_epochs=3 if quick else 300)
    epoch_times = {}
    for threads in (1, 2):
        res = train_model(ds, split, replace(cfg, threads=threads, max_epochs=3),
                          progress=False)
        t = [res.history[0]["seconds"]] + [b["seconds"] - a["seconds"] for a, b in
                                           zip(res.history, res.history[1:], strict=False)]
        epoch_times[threads] = statistics.median(t)
    print(f"median epoch time: 1 thread {epoch_times[1]:.2f} s, 2 threads "
          f"{epoch_times[2]:.2f} s (ratio {epoch_times[1] / epoch_times[2]:.2f}x)")
    res = train_model(ds, split, replace(cfg, threads=2), progress=True)
    m = res.checkpoint["metrics"]
    verdict = "within" if res.seconds <= 600 else "OVER"
    print(f"training to convergence{' (quick: capped at 3 epochs)' if quick else ''}: "
          f"{res.seconds:.1f} s for {m['epochs']} epochs (best epoch {m['best_epoch']}, "
          f"val RMSE {m['best_val_rmse_mps2']:.4f} m/s², {m['stop_reason']}); "
          f"{verdict} the 10 min target ({res.seconds / 600:.2f} of it)")
    return res, ds


def _median_us(fn, n: int, repeats: int = 5) -> float:
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        runs.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(runs)


def bench_inference(model, ckpt, ds, n: int) -> None:
    torch.set_num_threads(1)  # the FMU runs single-threaded per instance
    with tempfile.TemporaryDirectory() as tmp:
        core = export_lstm(model, ckpt, tmp)
    seq = ds.sequences[0]
    frames = [{k: float(seq.raw[k][t]) for k in RAW_INPUTS} for t in range(seq.length)]
    mean = torch.tensor(ckpt["norm"]["mean"], dtype=torch.float32)
    std = torch.tensor(ckpt["norm"]["std"], dtype=torch.float32)
    feats = torch.tensor(seq.features, dtype=torch.float32)
    model.eval()
    i = [0]
    core.reset()

    def np_step():
        core.step(frames[i[0] % len(frames)])
        i[0] += 1

    state = [None]

    def torch_step():
        x = ((feats[i[0] % len(frames)] - mean) / std).view(1, 1, -1)
        with torch.no_grad():
            z = torch.relu(model.fc_in(x))
            z, state[0] = model.lstm(z, state[0])
            if model.head_mid is not None:
                z = torch.relu(model.head_mid(z))
            model.head(z)
        i[0] += 1

    np_us = _median_us(np_step, n)
    torch_us = _median_us(torch_step, n)
    verdict = "within" if np_us <= 200 else "OVER"
    print(f"streaming inference per step (median of 5 × {n}): numpy {np_us:.1f} µs, torch "
          f"{torch_us:.1f} µs, torch/numpy {torch_us / np_us:.2f}x; numpy {verdict} the "
          f"200 µs target")
    # Parity on the same sequence, for the record.
    core.reset()
    stream = np.array([core.step(f) for f in frames])
    from training.train import predict

    ref = predict(model, ckpt, [seq])[0]
    print(f"parity numpy stream vs torch on {seq.length} frames: max |diff| "
          f"{np.max(np.abs(stream - ref)):.2e} m/s²")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=ROOT / "training" / "data")
    ap.add_argument("--quick", action="store_true", help="3 epochs, short inference run")
    args = ap.parse_args(argv)
    print("note: this machine's 2 cores are shared with other work; times are pessimistic")
    res, ds = bench_training(args.data, args.quick)
    bench_inference(res.model, res.checkpoint, ds, n=300 if args.quick else 2000)
    return 0


if __name__ == "__main__":
    sys.exit(main())
