"""`mil evaluate`: every predictor on the held-out events, over several seeds.

Metrics (all on the test events of the event split, never seen in training or early
stopping), pooled over every (frame, horizon) pair whose target lies inside the event's
recorded window:
- RMSE and MAE [m/s²] of the predicted SV acceleration, overall and per horizon;
- accuracy [%] = 100 · (1 − RMSE / R), R = max − min of the measured SV acceleration over
  the test events (the study quotes "accuracy" without defining it; this is our reading;
  the zero predictor's accuracy is reported beside it, because a range-based score is high
  even for a predictor that knows nothing);
- event statistics (training/stats.py): bootstrap CIs over the test events, the LSTM's
  paired RMSE difference to every other model, RMSE before/after the lane change and the
  skill score against persistence per horizon.
The networks are retrained per seed (seeds change initialisation and batch order, not the
split); deterministic baselines give one value repeated per seed (std 0).
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from mil.errors import InputError
from training import eval_cache, side_by_side
from training.assessment_eval import (
    SA_MODEL,
    format_horizon_table,
    self_assessing,
    set_assessment,
)
from training.dataset import (
    DEFAULT_FEATURE_SET,
    SPLIT_SEED,
    EventSequence,
    is_cutin,
    load_dataset,
    split_events,
)
from training.stats import event_statistics
from training.train import (
    TrainConfig,
    check_compatible,
    load_checkpoint,
    predict,
    save_checkpoint,
    train_model,
)

NET_MODELS = ("lstm", "ann")
BASELINES = ("mpc", "zero", "constant_accel", "idm")
ALL_MODELS = NET_MODELS + BASELINES
ACCURACY_DEFINITION = ("100 * (1 - RMSE / R), R = max - min of the measured SV acceleration "
                       "over the test events")
METRICS_SCHEMA = "mil.training_metrics/1"


def horizon_key(h: float) -> str:
    return str(round(float(h), 3))


def score(preds: list[np.ndarray], seqs: list[EventSequence], horizon_s: list[float],
          range_mps2: float) -> dict:
    """RMSE, MAE, accuracy and per-horizon RMSE/MAE over all valid (frame, horizon) pairs."""
    err = np.concatenate([(p - s.targets) for p, s in zip(preds, seqs, strict=True)])
    mask = np.concatenate([s.mask for s in seqs])
    e = err[mask]
    rmse = float(np.sqrt(np.mean(e ** 2)))
    by_h_rmse, by_h_mae = {}, {}
    for j, h in enumerate(horizon_s):
        ej = err[mask[:, j], j]
        by_h_rmse[horizon_key(h)] = float(np.sqrt(np.mean(ej ** 2))) if ej.size else None
        by_h_mae[horizon_key(h)] = float(np.mean(np.abs(ej))) if ej.size else None
    return {"rmse": rmse, "mae": float(np.mean(np.abs(e))),
            "accuracy_pct": 100.0 * (1.0 - rmse / range_mps2),
            "rmse_by_horizon_s": by_h_rmse, "mae_by_horizon_s": by_h_mae, "n_pairs": int(e.size)}


def _mean_std(values: list[float]) -> dict:
    arr = np.asarray(values, dtype=float)
    # Sample standard deviation over seeds (ddof = 1); 0 for a single value.
    std = float(arr.std(ddof=1)) if arr.size > 1 else 0.0
    return {"mean": float(arr.mean()), "std": std, "per_seed": [float(v) for v in arr]}


def aggregate(per_seed: list[dict], horizon_s: list[float]) -> dict:
    out = {k: _mean_std([s[k] for s in per_seed]) for k in ("rmse", "mae", "accuracy_pct")}
    out["rmse_by_horizon_s"] = {}
    out["mae_by_horizon_s"] = {}
    for h in horizon_s:
        key = horizon_key(h)
        for name in ("rmse_by_horizon_s", "mae_by_horizon_s"):
            vals = [s[name][key] for s in per_seed if s[name][key] is not None]
            if vals:
                ms = _mean_std(vals)
                out[name][key] = {"mean": ms["mean"], "std": ms["std"]}
    return out


@dataclass
class EvalConfig:
    data_dir: Path = Path("training/data")
    out_dir: Path = Path("reports/training")
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2])
    models: list[str] = field(default_factory=lambda: list(ALL_MODELS))
    features: str = DEFAULT_FEATURE_SET
    split_by: str = "event"
    split_seed: int = SPLIT_SEED
    train: TrainConfig = field(default_factory=TrainConfig)
    checkpoints_dir: Path | None = None  # reuse <model>_seed<N>.pt found here
    progress: bool = True
    n_example_events: int = 4
    heldout: bool = True  # also score on the held-out generator settings (training.heldout)
    heldout_dir: Path = Path("reports/heldout")
    model_cache: bool = True  # trained nets kept in the user cache (training/eval_cache.py)
    jobs: int = 0  # processes training nets side by side (training/side_by_side.py; 0: auto)


def acceptance_checks(models: dict) -> list[dict]:
    """The issue's acceptance criteria, evaluated on the measured means (reported, not tuned)."""
    checks = []
    if "lstm" not in models:
        return checks
    lstm = models["lstm"]
    for other in ("ann", "mpc", "zero"):
        if other in models:
            checks.append({"check": f"lstm RMSE < {other} RMSE",
                           "lstm": lstm["rmse"]["mean"], other: models[other]["rmse"]["mean"],
                           "pass": lstm["rmse"]["mean"] < models[other]["rmse"]["mean"]})
    if "constant_accel" in models:
        ca = models["constant_accel"]["rmse_by_horizon_s"]
        keys = [k for k in lstm["rmse_by_horizon_s"] if float(k) >= 1.0 and k in ca]
        if keys:
            worse = [k for k in keys if not lstm["rmse_by_horizon_s"][k]["mean"] <
                     ca[k]["mean"]]
            checks.append({"check": f"lstm RMSE < constant_accel RMSE at every horizon >= 1 s "
                                    f"({len(keys)} horizons)",
                           "lstm": {k: lstm["rmse_by_horizon_s"][k]["mean"] for k in keys},
                           "constant_accel": {k: ca[k]["mean"] for k in keys},
                           "failing_horizons_s": worse, "pass": not worse})
    return checks


def run_evaluation(cfg: EvalConfig) -> dict:
    """Train (or load) the nets per seed, run the baselines, write metrics.json + report."""
    _check_config(cfg)
    t_start = time.perf_counter()
    ds = load_dataset(cfg.data_dir, cfg.features)
    split = split_events(ds, by=cfg.split_by, seed=cfg.split_seed)
    train_seqs, test_seqs = ds.subset(split.train), ds.subset(split.test)
    a_test = np.concatenate([s.raw["a_sv_mps2"] for s in test_seqs])
    range_mps2 = float(a_test.max() - a_test.min())
    if not range_mps2 > 0:
        raise InputError("the measured SV acceleration is constant on the test events; "
                         "accuracy is undefined", file=str(cfg.data_dir))
    out = Path(cfg.out_dir)
    # Every reused checkpoint is checked before anything is written (bad input: nothing left)
    reused = _reused_checkpoints(cfg, ds, split)
    (out / "checkpoints").mkdir(parents=True, exist_ok=True)
    run = _Collected(per_seed={m: [] for m in cfg.models},
                     curves={m: {} for m in NET_MODELS if m in cfg.models})
    run.training = {m: {} for m in run.curves}
    run.net_fns = {m: [] for m in run.curves}
    hz = ds.horizon_s
    nets = [x for x in NET_MODELS if x in cfg.models]
    from training.heldout import CONDITIONS, PERTURBED, evaluate_heldout

    jobs = cfg.jobs or side_by_side.default_jobs(cfg.train.device)
    if jobs > 1:  # the cores shared out between nets trained side by side
        cfg = replace(cfg, train=replace(cfg.train, threads=side_by_side.net_threads(
            cfg.train.threads, jobs)))
    clock = eval_cache.StageClock(
        ([side_by_side.STAGE] if jobs > 1 else [])
        + [f"{m} seed {seed}" for seed in cfg.seeds for m in nets] + ["baselines"]
        + ([f"held-out {c.name}" for c in CONDITIONS] + [f"held-out {n}" for n in PERTURBED]
           if cfg.heldout else []) + ["report"], show=cfg.progress,
        remember=eval_cache.enabled(cfg.model_cache))
    trained = side_by_side.prepare(cfg, ds, split, reused, nets, jobs, clock)
    for seed in cfg.seeds:
        for m in nets:
            clock.start(f"{m} seed {seed}")
            _evaluate_net(m, seed, cfg, ds, split, reused, test_seqs, range_mps2, run,
                          trained.get((m, seed)))
    clock.start("baselines")
    if "lstm" in run.net_fns:
        _add_self_assessing(run, test_seqs, hz, ds.sample_time_s, range_mps2)
    baseline_info = _evaluate_baselines(cfg, train_seqs, test_seqs, hz, range_mps2, run)
    base_fns = _baseline_functions([m for m in cfg.models if m in ("zero", "constant_accel",
                                                                   "idm")],
                                   baseline_info, hz)
    heldout = {}
    if cfg.heldout:
        heldout = evaluate_heldout(run.net_fns, base_fns, ds.feature_names, hz,
                                   Path(cfg.heldout_dir), score, aggregate, cfg.progress,
                                   test_seqs=test_seqs, clock=clock)
    clock.start("report")
    models = {m: aggregate(v, hz) for m, v in run.per_seed.items()}
    for m in models:
        models[m]["deterministic"] = m in BASELINES
        if m in baseline_info:
            models[m]["info"] = baseline_info[m]
    metrics = {
        "schema": METRICS_SCHEMA,
        "split": split.as_dict(),
        "seeds": list(cfg.seeds),
        "data_hash": ds.data_hash,
        "data_dir": str(cfg.data_dir),
        "features": ds.feature_names,
        "horizon_s": hz,
        "accuracy_definition": ACCURACY_DEFINITION,
        "zero_predictor_accuracy_pct": models.get("zero", {}).get("accuracy_pct", {}).get("mean"),
        "event_statistics": event_statistics(run.all_preds, test_seqs, hz),
        "measured_range_mps2": range_mps2,
        "n_test_events": len(test_seqs),
        "models": models,
        "skipped": run.skipped,
        "acceptance": acceptance_checks(models),
        "assessment": set_assessment(run.all_preds, test_seqs, hz, ds.sample_time_s,
                                     "test split"),
        "subsets": _subsets(test_seqs, run.net_fns, base_fns, hz),
        "heldout": heldout,
        "training": run.training,
        "train_config": {k: v for k, v in cfg.train.__dict__.items() if k not in ("model", "seed")},
        "seconds": time.perf_counter() - t_start,
    }
    metrics["stage_seconds"] = clock.save()  # the report's writing itself not included
    _write_outputs(out, metrics, cfg, run, test_seqs)
    return metrics


def _add_self_assessing(run: _Collected, test_seqs, hz: list[float], dt: float,
                        range_mps2: float) -> None:
    """The LSTM of every seed through the FMU's self-assessment: model ``lstm_sa``."""
    run.net_fns[SA_MODEL] = [self_assessing(fn, hz, dt) for fn in run.net_fns["lstm"]]
    run.per_seed[SA_MODEL] = []
    for fn in run.net_fns[SA_MODEL]:
        preds = fn(test_seqs)
        run.per_seed[SA_MODEL].append(score(preds, test_seqs, hz, range_mps2))
        run.all_preds.setdefault(SA_MODEL, []).append(preds)
    run.examples[SA_MODEL] = run.all_preds[SA_MODEL][0]


@dataclass
class _Collected:
    """What the evaluation gathers per model while it runs (filled in place)."""

    per_seed: dict[str, list[dict]]  # model -> one score per seed
    curves: dict[str, dict[int, list[dict]]]  # net -> seed -> per-epoch history
    training: dict[str, dict[str, dict]] = field(default_factory=dict)
    examples: dict[str, list[np.ndarray]] = field(default_factory=dict)
    all_preds: dict[str, list[list[np.ndarray]]] = field(default_factory=dict)
    net_fns: dict[str, list] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)


def _check_config(cfg: EvalConfig) -> None:
    unknown = [m for m in cfg.models if m not in ALL_MODELS]
    if unknown:
        raise InputError(f"unknown model(s) {unknown} (expected some of {list(ALL_MODELS)})",
                         field="--model")
    if not cfg.seeds:
        raise InputError("at least one seed is needed", field="--seeds")


def _reused_checkpoints(cfg: EvalConfig, ds, split) -> dict:
    """(model, seed) -> (model, checkpoint) for every ``--checkpoints`` file that exists."""
    if not cfg.checkpoints_dir:
        return {}
    src = Path(cfg.checkpoints_dir)
    return {(m, seed): _reused_checkpoint(src / f"{m}_seed{seed}.pt", ds, split)
            for seed in cfg.seeds for m in NET_MODELS if m in cfg.models
            if (src / f"{m}_seed{seed}.pt").is_file()}


def _evaluate_net(m: str, seed: int, cfg: EvalConfig, ds, split, reused: dict,
                  test_seqs, range_mps2: float, run: _Collected,
                  trained: Path | None = None) -> None:
    """Train (or reuse) one net for one seed, score it on the test events, record it;
    ``trained``: its checkpoint, trained already (training/side_by_side.py)."""
    ckpt_path = Path(cfg.out_dir) / "checkpoints" / f"{m}_seed{seed}.pt"
    train_cfg = replace(cfg.train, model=m, seed=seed)
    cached = eval_cache.cached_model(ds.data_hash, split.as_dict(), train_cfg, cfg.model_cache)
    reuse = (m, seed) in reused
    if reuse:
        model, ckpt = reused[(m, seed)]
    elif trained is not None or (cached is not None and cached.is_file()):
        model, ckpt = _reused_checkpoint(trained or cached, ds, split)
    else:
        res = train_model(ds, split, train_cfg, progress=cfg.progress)
        model, ckpt = res.model, res.checkpoint
        if cached is not None:
            save_checkpoint(ckpt, cached)
    preds = predict(model, ckpt, test_seqs)
    sc = score(preds, test_seqs, ds.horizon_s, range_mps2)
    ckpt["metrics"] = {**ckpt.get("metrics", {}), "test_rmse_mps2": sc["rmse"],
                       "test_mae_mps2": sc["mae"], "test_accuracy_pct": sc["accuracy_pct"]}
    if not reuse:
        save_checkpoint(ckpt, ckpt_path)
    run.per_seed[m].append(sc)
    run.all_preds.setdefault(m, []).append(preds)
    run.net_fns[m].append(lambda seqs, model=model, ckpt=ckpt: predict(model, ckpt, seqs))
    run.curves[m][seed] = ckpt.get("train_history", [])
    run.training[m][str(seed)] = {k: ckpt["metrics"].get(k) for k in
                                  ("epochs", "best_epoch", "best_val_rmse_mps2",
                                   "stop_reason", "train_seconds", "device")}
    run.training[m][str(seed)]["validation_rmse_mps2"] = validation_rmse(
        model, ckpt, ds.subset(split.val), ds.horizon_s)
    if seed == cfg.seeds[0]:
        run.examples[m] = preds


def _evaluate_baselines(cfg: EvalConfig, train_seqs, test_seqs, hz: list[float],
                        range_mps2: float, run: _Collected) -> dict[str, dict]:
    """Score the requested baselines on the test events; returns their info (IDM params)."""
    baseline_info: dict[str, dict] = {}
    for m in [x for x in BASELINES if x in cfg.models]:
        preds = _baseline_predictions(m, train_seqs, test_seqs, hz, cfg, baseline_info,
                                      run.skipped)
        if preds is None:
            run.per_seed.pop(m)
            continue
        sc = score(preds, test_seqs, hz, range_mps2)
        run.per_seed[m] = [sc for _ in cfg.seeds]  # deterministic: same value for every seed
        run.all_preds[m] = [preds]
        run.examples[m] = preds
    return baseline_info


def _write_outputs(out: Path, metrics: dict, cfg: EvalConfig, run: _Collected,
                   test_seqs) -> None:
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, allow_nan=False) + "\n")
    from training.report import write_report

    write_report(out / "index.html", metrics, run.curves, test_seqs, run.examples,
                 n_events=cfg.n_example_events)


def _reused_checkpoint(src: Path, ds, split):
    """(model, checkpoint) of a checkpoint to reuse; InputError when it does not fit."""
    model, ckpt = load_checkpoint(src)
    check_compatible(ckpt, ds, str(src))
    # Another dataset or split could put its training events into our test set.
    if ckpt["data_hash"] != ds.data_hash or ckpt.get("split", {}).get("by") != split.by:
        raise InputError(
            f"checkpoint was trained on data {ckpt['data_hash']} split by "
            f"{ckpt.get('split', {}).get('by')}, not on {ds.data_hash} split by "
            f"{split.by}: its training events may be among the test events",
            file=str(src), field="data_hash")
    return model, ckpt


def _baseline_functions(names: list[str], info: dict, hz: list[float]) -> dict:
    """Deterministic baselines as functions of a list of sequences (IDM as fitted above)."""
    from training import baselines as b

    fns = {"zero": lambda seqs: b.zero_predict(seqs, hz),
           "constant_accel": lambda seqs: b.constant_accel_predict(seqs, hz)}
    if "idm" in info:
        params = info["idm"]["params"]
        fns["idm"] = lambda seqs: b.idm_predict(seqs, hz, params)
    return {n: fns[n] for n in names if n in fns}


def split_kinds(seqs: list[EventSequence]) -> dict[str, list[EventSequence]]:
    """A split's cut-in windows and its car-following windows (``cf_…`` event ids)."""
    return {"cutins": [s for s in seqs if is_cutin(s)],
            "car_following": [s for s in seqs if not is_cutin(s)]}


def validation_rmse(model, ckpt: dict, val_seqs: list[EventSequence],
                    hz: list[float]) -> dict[str, float]:
    """Pooled RMSE [m/s²] on the validation events, all and by kind: what model choices
    are made on (the test split is only for reporting)."""
    preds = predict(model, ckpt, val_seqs)
    out = {"all": score(preds, val_seqs, hz, 1.0)["rmse"]}
    ids = {id(s): i for i, s in enumerate(val_seqs)}
    for kind, seqs in split_kinds(val_seqs).items():
        if seqs:
            out[kind] = score([preds[ids[id(s)]] for s in seqs], seqs, hz, 1.0)["rmse"]
    return out


def _subsets(test_seqs, net_fns: dict, base_fns: dict, hz: list[float]) -> dict:
    """The test split's cut-ins and its car-following windows, scored separately."""
    out = {}
    for name, seqs in split_kinds(test_seqs).items():
        if not seqs:
            continue
        a = np.concatenate([s.raw["a_sv_mps2"] for s in seqs])
        rng = float(a.max() - a.min()) or 1.0
        per = {m: [score(fn(seqs), seqs, hz, rng) for fn in fns] for m, fns in net_fns.items()}
        per.update({m: [score(fn(seqs), seqs, hz, rng)] for m, fn in base_fns.items()})
        models = {m: aggregate(v, hz) for m, v in per.items()}
        out[name] = {"n_events": len(seqs), "models": models,
                     "acceptance": acceptance_checks(models)}
    return out


def _baseline_predictions(name, train_seqs, test_seqs, hz, cfg, info, skipped):
    from training import baselines as b

    if name == "zero":
        return b.zero_predict(test_seqs, hz)
    if name == "constant_accel":
        return b.constant_accel_predict(test_seqs, hz)
    if name == "idm":
        params = b.fit_idm(train_seqs, hz)
        info["idm"] = {"params": params, "fitted_on": "training events (least squares over "
                       "frames x horizons)"}
        return b.idm_predict(test_seqs, hz, params)
    if name == "mpc":
        reason = b.mpc_available()
        if reason:
            skipped["mpc"] = f"controller core not importable ({reason})"
            return None
        return b.mpc_predict(test_seqs, hz, progress=cfg.progress)
    raise AssertionError(name)  # unreachable: names are checked in run_evaluation


def format_table(metrics: dict) -> str:
    """Plain-text comparison tables: the test split, its subsets, each held-out condition."""
    parts = [_format_one(metrics)]
    for m, seeds in metrics.get("training", {}).items():
        for seed, t in seeds.items():
            v = t.get("validation_rmse_mps2") or {}
            if v:
                parts.append(f"validation split (where models are chosen), {m} seed {seed}: "
                             + ", ".join(f"{k} {x:.3f}" for k, x in v.items()) + " m/s²")
    for name, sub in metrics.get("subsets", {}).items():
        parts.append(f"\n== test split, {name} only ({sub['n_events']} events)\n" +
                     _format_one({**sub, "skipped": {}, "measured_range_mps2": 1.0}))
    if metrics.get("assessment"):
        parts.append("\n== test split, self-assessing predictor (lstm_sa)\n"
                     + _format_assessment(metrics["assessment"]))
    for name, h in metrics.get("heldout", {}).items():
        head = f"\n== held-out {name}: {h['text']} ({h['n_events']} events"
        head += f", {h.get('n_car_following', 0)} car following)\n"
        parts.append(head + (_format_one({**h, "skipped": {}, "measured_range_mps2": 1.0}) if h["models"] else "no events"))
        if h.get("assessment"):
            parts.append(_format_assessment(h["assessment"]))
    return "\n".join(parts)


def _format_assessment(a: dict) -> str:
    return format_horizon_table(a) + "".join(
        f"\n[{'PASS' if c['pass'] else 'FAIL'}] {c['check']}"
        + (f" (failing at {', '.join(c['failing_horizons_s'])} s)"
           if c["failing_horizons_s"] else "") for c in a.get("checks", []))


def _format_one(metrics: dict) -> str:
    keys = [k for k in ("0.04", "0.2", "0.5", "1.0", "2.0", "3.0")
            if k in next(iter(metrics["models"].values()))["rmse_by_horizon_s"]]
    head = f"{'model':<16}{'RMSE m/s²':>18}{'MAE m/s²':>16}{'accuracy %':>18}" + \
        "".join(f"{'@' + k + 's':>9}" for k in keys)
    lines = [head, "-" * len(head)]
    for name, m in sorted(metrics["models"].items(), key=lambda kv: kv[1]["rmse"]["mean"]):
        def ms(d, f=".3f"):
            return f"{d['mean']:{f}} ± {d['std']:{f}}"
        lines.append(f"{name:<16}{ms(m['rmse']):>18}{ms(m['mae']):>16}"
                     f"{ms(m['accuracy_pct'], '.2f'):>18}" +
                     "".join(f"{m['rmse_by_horizon_s'][k]['mean']:>9.3f}" for k in keys))
    ev = metrics.get("event_statistics")
    if ev:
        lines.append(f"over the {ev['n_events']} test events (bootstrap 95 % CI, "
                     f"{ev['resamples']} resamples):")
        for name, st in sorted(ev["models"].items(), key=lambda kv: kv[1]["rmse"]):
            lo, hi = st["rmse_ci95"]
            skill = st.get("skill_by_horizon_s", {})
            sk = " ".join(f"{k}s {skill[k]:+.2f}" for k in keys if k in skill)
            lines.append(f"  {name:<16} RMSE {st['rmse']:.3f} [{lo:.3f}, {hi:.3f}]  before LC "
                         f"{_f3(st['rmse_before_lc'])}  after LC {_f3(st['rmse_after_lc'])}"
                         + (f"  skill vs persistence {sk}" if sk else ""))
        for name, d in ev["paired"].items():
            lo, hi = d["ci95"]
            lines.append(f"  lstm − {name:<10} {d['rmse_diff']:+.3f} [{lo:+.3f}, {hi:+.3f}]"
                         + ("  (significant)" if d["significant"] else "  (CI contains 0)"))
    if metrics.get("zero_predictor_accuracy_pct") is not None:
        lines.append(f"accuracy = {metrics['accuracy_definition']}; the zero predictor scores "
                     f"{metrics['zero_predictor_accuracy_pct']:.1f} %")
    for c in metrics["acceptance"]:
        lines.append(f"[{'PASS' if c['pass'] else 'FAIL'}] {c['check']}")
    for name, why in metrics["skipped"].items():
        lines.append(f"skipped {name}: {why}")
    if not math.isfinite(metrics["measured_range_mps2"]):
        lines.append("warning: non-finite acceleration range")
    return "\n".join(lines)


def _f3(x: float | None) -> str:
    return "–" if x is None else f"{x:.3f}"
