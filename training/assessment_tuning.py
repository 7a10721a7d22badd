"""Choose the self-assessment's settings (tau_s, prior_weight, floor_mps2) on the
VALIDATION split only.

``python -m training.assessment_tuning [--data DIR] [--resources DIR]``: the shipped
predictor on the validation events of the training data, as they are and perturbed
(training/perturb.py: 5 Hz resampling, measurement noise, a switch to both halfway), and
each again with the net replaced by its own prediction made 1 s earlier (a net gone
wrong). For every candidate, per (set, horizon) after the warm-up, the bars `mil evaluate`
reports (training/assessment_eval.py): combined <= 1.05 x persistence, <= the net where
the net is worse than persistence, >= 80 % of the net's gain kept at 1 s and 2 s where it
has one. The rule, fixed before any candidate was scored: the fewest bars missed over
every set and horizon; ties to the largest worst gain kept at 1 s and 2 s, then to the
smallest worst ratio of the combined RMSE to the better of net and persistence. No test
split and no held-out condition of `mil evaluate` is used.
"""
from __future__ import annotations

import argparse
import itertools
from pathlib import Path

import numpy as np

from fmus.predictor import predictor_assessment as pa
from fmus.predictor.predictor_core import LstmPredictor
from training import perturb
from training.dataset import load_dataset, split_events

#: The candidates (tau_s, prior_weight, floor_mps2) of the shrunk least-squares weights
#: (fmus/predictor/predictor_assessment.py; docs/training.md "Self-assessment: settings").
GRID = tuple(pa.Settings(*c) for c in itertools.product((4.0, 8.0, 16.0), (0.8, 0.9, 1.0),
                                                          (0.3, 0.4, 0.5, 0.6)))
GAIN_KEPT = 0.8  # the bars of training/assessment_eval.py
WORSE = 1.05
GAIN_HORIZONS_S = (1.0, 2.0)
STALE_S = 1.0  # the stand-in for a net gone wrong: its own prediction made 1 s earlier


def net_predictions(core: LstmPredictor, seqs) -> list[np.ndarray]:
    return [core.predict_sequence(s.raw) for s in seqs]


def rmse_after_warmup(preds, seqs, horizon_s, dt: float) -> np.ndarray:
    """Per-horizon RMSE over valid targets of frames after the warm-up."""
    se, n = np.zeros(len(horizon_s)), np.zeros(len(horizon_s))
    for p, s in zip(preds, seqs, strict=True):
        m = s.mask & pa.warmup_mask(s.length, horizon_s, dt)
        se += np.where(m, (p - s.targets) ** 2, 0.0).sum(axis=0)
        n += m.sum(axis=0)
    return np.sqrt(se / np.maximum(n, 1))


def validation_sets(data: Path) -> tuple[dict, list[float], float, list[str]]:
    ds = load_dataset(data)
    split = split_events(ds)
    val = ds.subset(split.val)
    f, hz, dt = ds.feature_names, ds.horizon_s, ds.sample_time_s
    sets = {"validation": val,
            "validation_5hz": perturb.resample(val, f, hz, dt),
            "validation_noise": perturb.add_noise(val, f, hz, dt, seed=5101),
            "validation_switch": perturb.switch_halfway(
                val, lambda s: perturb.add_noise(perturb.resample(s, f, hz, dt), f, hz, dt,
                                                 seed=5102), f, hz, dt)}
    return sets, hz, dt, f


def stale(net: np.ndarray, frames: int) -> np.ndarray:
    """The prediction made ``frames`` earlier (the first one held before that)."""
    idx = np.maximum(np.arange(net.shape[0]) - frames, 0)
    return net[idx]


def scored_sets(core: LstmPredictor, data: Path) -> tuple[dict, list[float], float]:
    """{name: (seqs, net predictions, net RMSE, persistence RMSE)} after the warm-up."""
    sets, hz, dt, _ = validation_sets(data)
    out = {}
    for name, seqs in sets.items():
        net = net_predictions(core, seqs)
        per = [np.repeat(s.raw["a_sv_mps2"][:, None], len(hz), axis=1) for s in seqs]
        r_per = rmse_after_warmup(per, seqs, hz, dt)
        bad = [stale(p, round(STALE_S / dt)) for p in net]
        out[name] = (seqs, net, rmse_after_warmup(net, seqs, hz, dt), r_per)
        out[name + "_stale_net"] = (seqs, bad, rmse_after_warmup(bad, seqs, hz, dt), r_per)
    return out, hz, dt


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=Path("training/data"))
    ap.add_argument("--resources", type=Path, default=Path("fmus/predictor/resources"))
    args = ap.parse_args(argv)
    sets, hz, dt = scored_sets(LstmPredictor.load(args.resources), args.data)
    for name, (_, _, r_net, r_per) in sets.items():
        print(f"{name}: net / persistence RMSE @0.2 s {r_net[2]:.3f} / {r_per[2]:.3f}, "
              f"@1 s {r_net[10]:.3f} / {r_per[10]:.3f}, @2 s {r_net[20]:.3f} / {r_per[20]:.3f}")
    gain_at = [int(np.argmin(np.abs(np.asarray(hz) - h))) for h in GAIN_HORIZONS_S]
    results = {}
    for cand in GRID:
        missed, worst_kept, worst_ratio = 0, np.inf, 0.0
        for seqs, net, r_net, r_per in sets.values():
            comb = [pa.combine_sequence(s.raw["a_sv_mps2"], p, hz, dt, cand)[0]
                    for s, p in zip(seqs, net, strict=True)]
            r = rmse_after_warmup(comb, seqs, hz, dt)
            missed += int(np.sum((r > WORSE * r_per) | ((r_net > r_per) & (r > r_net))))
            for j in gain_at:
                if r_net[j] < r_per[j]:
                    kept = (r_per[j] - r[j]) / (r_per[j] - r_net[j])
                    missed += int(kept < GAIN_KEPT)
                    worst_kept = min(worst_kept, kept)
            worst_ratio = max(worst_ratio, float(np.max(r / np.minimum(r_net, r_per))))
        results[cand] = (missed, -worst_kept, worst_ratio)
        print(f"{cand}: bars missed {missed}, worst gain kept {worst_kept:.2f}, "
              f"worst ratio {worst_ratio:.3f}", flush=True)
    print(f"chosen: {min(results, key=results.get)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
