"""Export a trained LSTM checkpoint to the predictor FMU's numpy resources."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from fmus.predictor.predictor_core import LstmPredictor, save_resources
from mil.errors import InputError


def resources_meta(ckpt: dict) -> dict:
    """meta.json content (docs/contracts.md, "Predictor") from a checkpoint.

    Per-horizon target scales are folded into the output layer (:func:`fold_weights`), so
    the exported norm has target_mean 0, target_std 1 and the core needs no new field.
    """
    norm = dict(ckpt["norm"])
    if "target_std_h" in norm:
        norm.pop("target_mean_h")
        norm.pop("target_std_h")
        norm.update(target_mean=0.0, target_std=1.0, target_scale_folded=True)
    meta = {
        "schema": "mil.predictor/1",
        "architecture": ckpt["architecture"],
        "args": dict(ckpt["args"]),
        "features": list(ckpt["features"]),
        "norm": norm,
        "sample_time_s": float(ckpt["sample_time_s"]),
        "horizon_s": [float(h) for h in ckpt["horizon_s"]],
        "history": int(ckpt["history"]),
        "data_hash": ckpt["data_hash"],
        "seed": int(ckpt["seed"]),
        "metrics": dict(ckpt.get("metrics", {})),
        "trained": True,
    }
    if ckpt.get("domain") is not None:
        meta["domain"] = dict(ckpt["domain"])
    return meta


def fold_weights(weights: dict[str, np.ndarray], norm: dict) -> dict[str, np.ndarray]:
    """Output layer with per-horizon target scales folded in: y = W' h + b' in m/s²."""
    if "target_std_h" not in norm:
        return weights
    std = np.asarray(norm["target_std_h"], dtype=np.float64)
    mean = np.asarray(norm["target_mean_h"], dtype=np.float64)
    out = dict(weights)
    out["head.weight"] = np.asarray(weights["head.weight"], dtype=np.float64) * std[:, None]
    out["head.bias"] = np.asarray(weights["head.bias"], dtype=np.float64) * std + mean
    return out


def export_lstm(model, ckpt: dict, resource_dir: str | Path) -> LstmPredictor:
    """Write weights.npz + meta.json; returns the numpy predictor loaded back from them."""
    if ckpt["architecture"] != "lstm":
        raise InputError(f"only the LSTM can be exported to the predictor FMU, not "
                         f"{ckpt['architecture']!r}", field="--model")
    weights = fold_weights({k: np.asarray(v) for k, v in model.numpy_weights().items()},
                           ckpt["norm"])
    save_resources(resource_dir, weights, resources_meta(ckpt))
    return LstmPredictor.load(resource_dir)
