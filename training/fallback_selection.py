"""Choosing the predictor's out-of-domain fallback on data that no score is reported on.

`python -m training.fallback_selection [--resources DIR] [--out DIR]` builds the
*fallback-selection set* (synthetic recordings with their own seeds and settings, used
neither for training, nor validation, nor any test or held-out table), scores every
candidate fallback of the predictor core (``predictor_features.FALLBACKS``) on it and on
the validation split, applies :data:`RULE` and writes ``selection.json``.

Why a separate set: the fallback acts only on frames outside the training envelope, and
the test split's verdict was already known when the fallback was questioned; a choice made
there would be tuned on the test set. The validation split has almost no out-of-envelope
frames (one event, 12 frames), so it cannot decide either; the selection set is made to
contain many: hard emergency cut-ins in dense classic traffic at a high cut-in rate, and
congested / stop-and-go / free traffic driven by the calibrated ``highd`` driver population
(training used the ``default`` population, the held-out conditions ``default``,
``cautious`` and ``sporty``).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from fmus.predictor.predictor_core import FALLBACKS, LstmPredictor, read_resources
from fmus.predictor.predictor_features import DomainEnvelope
from training.dataset import EventSequence, load_dataset, split_events
from training.heldout import Condition, build_condition, condition_sequences

#: Seeds 4101–4106 are used nowhere else (training 2026, scenarios 2027, held-out 3101–3106).
SELECTION_CONDITIONS: tuple[Condition, ...] = (
    Condition("emergency_cutins", ("--lanes", "3", "--density", "dense", "--cutin-rate", "360",
                                   "--seed", "4101", "--recordings", "6", "--duration-s", "600"),
              car_following=10, text="classic generator, dense, 360 cut-ins/h"),
    Condition("congested_cautious", ("--profile", "highd", "--traffic", "congested",
                                     "--drivers", "cautious", "--seed", "4106",
                                     "--recordings", "3", "--duration-s", "300"),
              text="congested traffic, cautious drivers"),
    Condition("stop_and_go_highd_drivers", ("--profile", "highd", "--traffic", "stop_and_go",
                                            "--drivers", "highd", "--seed", "4103",
                                            "--recordings", "3", "--duration-s", "300"),
              text="stop-and-go waves, calibrated highd drivers"),
    Condition("free_highd_drivers", ("--profile", "highd", "--traffic", "free", "--drivers",
                                     "highd", "--seed", "4104", "--recordings", "1",
                                     "--duration-s", "300"),
              text="free flow, calibrated highd drivers"),
    Condition("sporty_classic_cutins", ("--lanes", "3", "--density", "dense", "--drivers",
                                        "sporty", "--cutin-rate", "360", "--seed", "4105",
                                        "--recordings", "2", "--duration-s", "600"),
              car_following=10, text="classic generator, dense, sporty drivers, 360 cut-ins/h"),
)

#: The candidates: the core's fallbacks plus ``idm`` (blend towards the IDM fitted on the
#: training split, training/baselines.py), scored here offline; the core implements it only
#: if it is chosen.
CANDIDATES: tuple[str, ...] = (*FALLBACKS, "idm")
CURRENT = "persistence"
BAR = 1.10  # the bar: never more than 10 % above persistence at any horizon
VALIDATION_TOLERANCE_MPS2 = 0.005
MIN_GAIN = 0.01  # a replacement must be > 1 % better than the current fallback
#: Written down (and committed) before any candidate was scored, and before the test split
#: was looked at again; :func:`choose` implements exactly this.
RULE = (
    "1. Eligible: a candidate that, on every selection condition and at every horizon, "
    "stays within 1.1 x the RMSE of the persistence predictor (a(t+h) = a(t)), except "
    "where the current fallback (persistence) fails that bar too; and whose overall RMSE on "
    "the validation split is at most 0.005 m/s^2 above the current fallback's. "
    "2. Chosen: the eligible candidate with the lowest RMSE pooled over the (frame, horizon) "
    "pairs of all selection conditions; it replaces the current fallback only if it is more "
    "than 1 % below the current fallback's pooled RMSE, otherwise the current one stays.")


def _rmse(preds: list[np.ndarray], seqs: list[EventSequence], frames=None) -> dict:
    err = np.concatenate([p - s.targets for p, s in zip(preds, seqs, strict=True)])
    mask = np.concatenate([s.mask for s in seqs])
    if frames is not None:
        mask = mask & frames[:, None]
    by_h = [float(np.sqrt(np.mean(err[mask[:, j], j] ** 2))) if mask[:, j].any() else None
            for j in range(err.shape[1])]
    sq = float(np.sum(err[mask] ** 2))
    n = int(mask.sum())
    return {"rmse": float(np.sqrt(sq / n)) if n else None, "sq_sum": sq, "n_pairs": n,
            "rmse_by_horizon": by_h}


def candidate_predictions(weights: dict, meta: dict, seqs: list[EventSequence],
                          idm_params: dict) -> tuple[dict[str, list[np.ndarray]], list[np.ndarray]]:
    """{candidate: predictions per sequence} and the domain weight of every frame per sequence.

    The network runs twice, as fed under ``none`` and under ``clip`` (the only fallback that
    changes its input); the blending fallbacks are ``none``'s output through the core's own
    :meth:`DomainEnvelope.apply`, the call that ends :meth:`LstmPredictor.predict_sequence`."""
    from training.baselines import constant_accel_predict, idm_predict

    out = {}
    for fb in ("none", "clip"):
        core = LstmPredictor(weights, {**meta, "domain": {**meta["domain"], "fallback": fb}})
        out[fb] = [core.predict_sequence(s.raw) for s in seqs]
    w = [core.domain.weight(s.features) for s in seqs]  # the same for every fallback
    for fb in FALLBACKS:
        if fb not in out:
            blend = DomainEnvelope({**meta["domain"], "fallback": fb}, len(meta["features"]))
            out[fb] = [blend.apply(p, wi, s.raw["a_sv_mps2"], core.horizon_s)
                       for p, wi, s in zip(out["none"], w, seqs, strict=True)]
    idm = idm_predict(seqs, core.horizon_s, idm_params)
    out["idm"] = [wi[:, None] * p + (1.0 - wi[:, None]) * q
                  for wi, p, q in zip(w, out["none"], idm, strict=True)]
    out["persistence_predictor"] = constant_accel_predict(seqs, core.horizon_s)
    return {fb: out[fb] for fb in (*FALLBACKS, "idm", "persistence_predictor")}, w


def score_set(weights: dict, meta: dict, seqs: list[EventSequence], idm_params: dict) -> dict:
    preds, w_per_seq = candidate_predictions(weights, meta, seqs, idm_params)
    w = np.concatenate(w_per_seq)
    res = {"n_events": len(seqs), "n_frames": int(w.size), "n_frames_out": int((w < 1).sum()),
           "n_events_out": int(sum(bool((wi < 1).any()) for wi in w_per_seq)), "models": {}}
    for name, p in preds.items():
        res["models"][name] = {"all": _rmse(p, seqs), "out_of_envelope": _rmse(p, seqs, w < 1)}
    return res


def choose(results: dict) -> dict:
    """Apply :data:`RULE` to ``results`` ({"selection": {condition: score_set}, "validation":
    score_set}); returns the eligibility of each candidate and the choice."""
    sel = results["selection"]
    val = results["validation"]["models"]
    report = {}
    for cand in CANDIDATES:
        bar_fail = []
        for cond, r in sel.items():
            base = r["models"]["persistence_predictor"]["all"]["rmse_by_horizon"]
            mine = r["models"][cand]["all"]["rmse_by_horizon"]
            cur = r["models"][CURRENT]["all"]["rmse_by_horizon"]
            for j, (b, m, c) in enumerate(zip(base, mine, cur, strict=True)):
                if b is not None and m > BAR * b and not c > BAR * b:
                    bar_fail.append(f"{cond}@{j}")
        val_diff = val[cand]["all"]["rmse"] - val[CURRENT]["all"]["rmse"]
        sq = sum(r["models"][cand]["all"]["sq_sum"] for r in sel.values())
        n = sum(r["models"][cand]["all"]["n_pairs"] for r in sel.values())
        report[cand] = {"pooled_selection_rmse": float(np.sqrt(sq / n)),
                        "bar_failures": bar_fail, "validation_minus_current": val_diff,
                        "eligible": not bar_fail and val_diff <= VALIDATION_TOLERANCE_MPS2}
    eligible = [c for c in CANDIDATES if report[c]["eligible"]]
    best = min(eligible, key=lambda c: report[c]["pooled_selection_rmse"]) if eligible else CURRENT
    cur = report[CURRENT]["pooled_selection_rmse"]
    chosen = best if report[best]["pooled_selection_rmse"] < (1.0 - MIN_GAIN) * cur else CURRENT
    return {"rule": RULE, "candidates": report, "best_eligible": best, "chosen": chosen}


def run_selection(resources: Path, data_dir: Path, selection_dir: Path,
                  progress: bool = False) -> dict:
    from training.baselines import fit_idm

    weights, meta = read_resources(resources)
    if "domain" not in meta:
        raise ValueError(f"{resources}: meta.json has no domain envelope")
    features = list(meta["features"])
    ds = load_dataset(data_dir, features)
    split = split_events(ds)
    idm_file = selection_dir / f"idm_params_{ds.data_hash}.json"
    if idm_file.is_file():
        idm_params = json.loads(idm_file.read_text())
    else:
        idm_params = fit_idm(ds.subset(split.train), ds.horizon_s)
        selection_dir.mkdir(parents=True, exist_ok=True)
        idm_file.write_text(json.dumps(idm_params, indent=2) + "\n")
    results = {"resources": str(resources), "data_hash": ds.data_hash,
               "idm_params": idm_params, "selection": {}}
    for c in SELECTION_CONDITIONS:
        folder = build_condition(c, selection_dir, progress)
        results["selection"][c.name] = {"text": c.text, "synth": list(c.synth),
                                        **score_set(weights, meta,
                                                    condition_sequences(c, folder, features),
                                                    idm_params)}
    results["validation"] = score_set(weights, meta, ds.subset(split.val), idm_params)
    results["choice"] = choose(results)
    return results


def format_results(results: dict) -> str:
    lines = []
    sets = {**results["selection"], "validation": results["validation"]}
    for name, r in sets.items():
        lines.append(f"{name}: {r['n_events']} events, {r['n_frames_out']} of {r['n_frames']} "
                     f"frames outside the envelope ({r['n_events_out']} events)")
        for cand, m in r["models"].items():
            o = m["out_of_envelope"]["rmse"]
            lines.append(f"  {cand:<22} RMSE {m['all']['rmse']:.4f}   out of envelope "
                         + ("–" if o is None else f"{o:.3f}"))
    ch = results["choice"]
    lines.append("rule: " + ch["rule"])
    for cand, c in ch["candidates"].items():
        lines.append(f"  {cand:<12} pooled selection RMSE {c['pooled_selection_rmse']:.4f}  "
                     f"validation - current {c['validation_minus_current']:+.4f}  bar failures "
                     f"{len(c['bar_failures'])}  {'eligible' if c['eligible'] else 'not eligible'}")
    lines.append(f"chosen: {ch['chosen']} (best eligible: {ch['best_eligible']})")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m training.fallback_selection",
                                 description="choose the predictor's out-of-domain fallback on "
                                             "the fallback-selection set")
    ap.add_argument("--resources", type=Path, default=Path("fmus/predictor/resources"))
    ap.add_argument("--data", type=Path, default=Path("training/data"))
    ap.add_argument("--selection-dir", type=Path, default=Path("reports/fallback_selection"))
    ap.add_argument("--out", type=Path, default=None,
                    help="selection.json (default: SELECTION_DIR/selection.json)")
    args = ap.parse_args(argv)
    results = run_selection(args.resources, args.data, args.selection_dir)
    out = args.out or args.selection_dir / "selection.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2) + "\n")
    print(format_results(results))
    print(f"written: {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
