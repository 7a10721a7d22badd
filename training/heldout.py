"""Held-out test sets made with OTHER generator settings than the training data.

Each condition is a few synthetic recordings (`mil synth` with its own seeds and settings,
never used for training) extracted with cut-ins and ordinary car-following windows; `mil
evaluate` scores every predictor on each of them and prints one table per condition
(:func:`evaluate_heldout`). The sets are built on first use into ``heldout_dir/<name>/``
(reproducible from the seeds below; reused while their provenance file matches).

The conditions test what the training data does not contain:

- ``congested_cf``: congested traffic (highd profile, state congested), seed 3101;
- ``stop_and_go_cf``: stop-and-go waves, seed 3102;
- ``trucks``: dense traffic with 60 % trucks, scored on the events whose SV is a truck;
- ``cautious_drivers`` / ``sporty_drivers``: driver populations with other desired
  speeds, time gaps, accelerations and reaction times (mil.synth.profiles.DRIVER_SETS);
- ``classic_2lanes``: the classic generator on 2+2 lanes, seed 3106 (cut-ins mostly);
- ``truck_leaders_congested``: congested traffic with 50 % trucks, scored on the events
  whose PV (the vehicle followed or cutting in) is a truck, seed 3107;
- ``slow_reacting_drivers``: reaction times 1.0-1.6 s and desired time gaps 2.0-3.0 s,
  outside every training population (mil.synth.profiles.DRIVER_SETS), seed 3108.

Perturbed streams of the test split (training/perturb.py, :data:`PERTURBED`): 5 Hz
resampling, measurement noise, and a switch from the clean stream to both halfway.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from training.dataset import EventSequence, is_cutin, load_dataset

TRUCK_MIN_LENGTH_M = 8.0  # SV length above which the SV is a truck (highD: cars < 6 m)


@dataclass(frozen=True)
class Condition:
    name: str
    synth: tuple[str, ...]
    car_following: int = 30
    only: str = ""  # "" (all events), "trucks" (SV is a truck), "truck_leaders" (PV is one)
    text: str = ""


CONDITIONS: tuple[Condition, ...] = (
    Condition("congested_cf", ("--profile", "highd", "--traffic", "congested", "--drivers",
                               "default", "--seed", "3101",
                               "--recordings", "2", "--duration-s", "300"),
              text="congested traffic (bottleneck queue), car following + cut-ins"),
    Condition("stop_and_go_cf", ("--profile", "highd", "--traffic", "stop_and_go", "--drivers",
                                 "default", "--seed",
                                 "3102", "--recordings", "1", "--duration-s", "300"),
              text="stop-and-go waves, car following + cut-ins"),
    Condition("trucks", ("--profile", "highd", "--traffic", "dense", "--drivers", "default",
                         "--truck-share", "0.6",
                         "--seed", "3103", "--recordings", "1", "--duration-s", "300"),
              only="trucks", text="dense traffic, 60 % trucks; events with a truck as SV"),
    Condition("cautious_drivers", ("--profile", "highd", "--traffic", "free", "--drivers",
                                   "cautious", "--seed", "3104", "--recordings", "1",
                                   "--duration-s", "300"),
              text="free flow, cautious drivers (long gaps, slow reactions)"),
    Condition("sporty_drivers", ("--profile", "highd", "--traffic", "dense", "--drivers",
                                 "sporty", "--seed", "3105", "--recordings", "1",
                                 "--duration-s", "300"),
              text="dense flow, sporty drivers (short gaps, fast reactions)"),
    Condition("classic_2lanes", ("--lanes", "2", "--seed", "3106", "--recordings", "1",
                                 "--duration-s", "600", "--cutin-rate", "240"),
              car_following=10, text="classic generator on 2+2 lanes, cut-ins"),
    Condition("truck_leaders_congested", ("--profile", "highd", "--traffic", "congested",
                                          "--drivers", "default", "--truck-share", "0.5",
                                          "--seed", "3107", "--recordings", "2",
                                          "--duration-s", "300"),
              only="truck_leaders", text="congested traffic, 50 % trucks; events whose PV is "
                                         "a truck"),
    Condition("slow_reacting_drivers", ("--profile", "highd", "--traffic", "dense",
                                        "--drivers", "slow_reacting", "--seed", "3108",
                                        "--recordings", "1", "--duration-s", "300"),
              text="dense flow, drivers reacting in 1.0-1.6 s at 2-3 s time gaps (outside "
                   "the training ranges)"),
)
PROVENANCE_FILE = "heldout.json"
#: Perturbed streams of the test split: name -> description (training/perturb.py).
PERTURBED = {
    "resampled_5hz": "test split, every signal sampled at 5 Hz and linearly interpolated to "
                     "25 Hz (as an importer does)",
    "measurement_noise": "test split, white noise on positions (0.1 m) and speeds (0.1 m/s)",
    "switch_to_5hz_noise": "test split, clean for the first half of each stream, 5 Hz and "
                           "noisy from the middle on",
}


def _provenance(c: Condition) -> dict:
    from mil.synth import GENERATOR_VERSION

    return {"name": c.name, "synth": list(c.synth), "car_following": c.car_following,
            "generator_version": GENERATOR_VERSION}


def is_built(c: Condition, heldout_dir: Path) -> bool:
    """The condition's set is there and was made with its current settings."""
    out = Path(heldout_dir) / c.name
    marker = out / PROVENANCE_FILE
    try:
        return json.loads(marker.read_text()) == _provenance(c) and \
            (out / "events.csv").is_file()
    except (OSError, ValueError):
        return False


def build_condition(c: Condition, heldout_dir: Path, progress: bool = False) -> Path:
    """The extraction output of one condition (built unless already there and current)."""
    from mil.cli import main as mil

    out = Path(heldout_dir) / c.name
    prov = _provenance(c)
    marker = out / PROVENANCE_FILE
    if is_built(c, heldout_dir):
        return out
    rec = out / "recordings"
    quiet = [] if progress else ["--no-progress"]
    if mil(["synth", "--out", str(rec), *c.synth, *quiet]) != 0:
        raise RuntimeError(f"held-out set {c.name}: mil synth failed")
    if mil(["extract", str(rec), "--out", str(out), "--no-scenarios", "--no-cache",
            "--car-following", str(c.car_following), "--car-following-seed", "3100",
            *quiet]) != 0:
        raise RuntimeError(f"held-out set {c.name}: mil extract failed")
    for p in rec.glob("*_tracks.csv"):  # the big files are not needed any more
        p.unlink()
    marker.write_text(json.dumps(prov, indent=2) + "\n")
    return out


def condition_sequences(c: Condition, folder: Path, features: list[str]) -> list[EventSequence]:
    ds = load_dataset(folder, features)
    seqs = ds.sequences
    if c.only in ("trucks", "truck_leaders"):
        ev = pd.read_csv(folder / "events.csv")
        column = "len_sv_m" if c.only == "trucks" else "len_pv_m"
        trucks = set(ev.loc[ev[column] > TRUCK_MIN_LENGTH_M, "event_id"].astype(str))
        seqs = [s for s in seqs if s.event_id in trucks]
    return seqs


def acceptance(models: dict, name: str) -> list[dict]:
    """The issue's bar per condition: the LSTM beats persistence at every horizon >= 1 s
    and is nowhere worse than persistence by more than 10 %."""
    if "lstm" not in models or "constant_accel" not in models:
        return []
    lstm = models["lstm"]["rmse_by_horizon_s"]
    ca = models["constant_accel"]["rmse_by_horizon_s"]
    keys = [k for k in lstm if k in ca]
    late = [k for k in keys if float(k) >= 1.0 and not lstm[k]["mean"] < ca[k]["mean"]]
    worse = [k for k in keys if lstm[k]["mean"] > 1.1 * ca[k]["mean"]]
    return [{"check": f"{name}: lstm < persistence at every horizon >= 1 s",
             "failing_horizons_s": late, "pass": not late},
            {"check": f"{name}: lstm <= 1.1 x persistence at every horizon",
             "failing_horizons_s": worse, "pass": not worse}]


def perturbed_sets(test_seqs: list[EventSequence], features: list[str], horizon_s,
                   sample_time_s: float) -> dict[str, list[EventSequence]]:
    """:data:`PERTURBED` of the test split (never used for training or any choice)."""
    from training import perturb

    f, hz, dt = features, horizon_s, sample_time_s

    def both(seqs):
        return perturb.add_noise(perturb.resample(seqs, f, hz, dt), f, hz, dt, seed=3202)

    makers = {"resampled_5hz": lambda: perturb.resample(test_seqs, f, hz, dt),
              "measurement_noise": lambda: perturb.add_noise(test_seqs, f, hz, dt, seed=3201),
              "switch_to_5hz_noise": lambda: perturb.switch_halfway(test_seqs, both, f, hz, dt)}
    return {name: makers[name]() for name in PERTURBED}


def score_condition(nets: dict, baselines: dict, seqs: list[EventSequence], horizon_s,
                    sample_time_s: float, name: str, score, aggregate) -> dict:
    """Every model on one set: pooled scores, the per-horizon table after the warm-up with
    paired CIs (training/assessment_eval.py) and the acceptance checks."""
    from training.assessment_eval import assessment_checks, horizon_table

    a = np.concatenate([s.raw["a_sv_mps2"] for s in seqs])
    rng = float(a.max() - a.min()) or 1.0
    preds = {m: [fn(seqs) for fn in fns] for m, fns in nets.items()}
    preds.update({m: [fn(seqs)] for m, fn in baselines.items()})
    per = {m: [score(p, seqs, horizon_s, rng) for p in ps] for m, ps in preds.items()}
    models = {m: aggregate(v, horizon_s) for m, v in per.items()}
    table = horizon_table(preds, seqs, horizon_s, sample_time_s)
    return {"n_events": len(seqs), "n_car_following": sum(not is_cutin(s) for s in seqs),
            "models": models, "acceptance": acceptance(models, name),
            "assessment": {**table, "checks": assessment_checks(table, name)}}


def evaluate_heldout(nets: dict, baselines: dict, features: list[str], horizon_s: list[float],
                     heldout_dir: Path, score, aggregate, progress: bool = False,
                     test_seqs: list[EventSequence] | None = None, clock=None,
                     sample_time_s: float = 0.04) -> dict:
    """Score ``nets`` ({model: [(predict_fn), ...] per seed}) and ``baselines`` ({name:
    predict_fn}) on every condition and on the perturbed test split; returns {condition:
    {text, n_events, models, acceptance, assessment}}. ``score``/``aggregate`` are
    training.evaluate's; ``clock`` a training.eval_cache.StageClock."""
    out = {}
    for c in CONDITIONS:
        if clock is not None:
            clock.start(f"held-out {c.name}")
        folder = build_condition(c, heldout_dir, progress)
        seqs = condition_sequences(c, folder, features)
        if not seqs:
            out[c.name] = {"text": c.text, "n_events": 0, "models": {}, "acceptance": []}
            continue
        out[c.name] = {"text": c.text, **score_condition(nets, baselines, seqs, horizon_s,
                                                         sample_time_s, c.name, score,
                                                         aggregate)}
    if test_seqs:
        for name, seqs in perturbed_sets(test_seqs, features, horizon_s,
                                         sample_time_s).items():
            if clock is not None:
                clock.start(f"held-out {name}")
            out[name] = {"text": PERTURBED[name], **score_condition(
                nets, baselines, seqs, horizon_s, sample_time_s, name, score, aggregate)}
    return out
