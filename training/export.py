"""Export a trained LSTM checkpoint to the predictor FMU's numpy resources."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from fmus.predictor.predictor_core import LstmPredictor, save_resources
from mil.errors import InputError


def resources_meta(ckpt: dict) -> dict:
    """meta.json content (docs/contracts.md, "Predictor") from a checkpoint."""
    return {
        "schema": "mil.predictor/1",
        "architecture": ckpt["architecture"],
        "args": dict(ckpt["args"]),
        "features": list(ckpt["features"]),
        "norm": dict(ckpt["norm"]),
        "sample_time_s": float(ckpt["sample_time_s"]),
        "horizon_s": [float(h) for h in ckpt["horizon_s"]],
        "history": int(ckpt["history"]),
        "data_hash": ckpt["data_hash"],
        "seed": int(ckpt["seed"]),
        "metrics": dict(ckpt.get("metrics", {})),
        "trained": True,
    }


def export_lstm(model, ckpt: dict, resource_dir: str | Path) -> LstmPredictor:
    """Write weights.npz + meta.json; returns the numpy predictor loaded back from them."""
    if ckpt["architecture"] != "lstm":
        raise InputError(f"only the LSTM can be exported to the predictor FMU, not "
                         f"{ckpt['architecture']!r}", field="--model")
    weights = {k: np.asarray(v) for k, v in model.numpy_weights().items()}
    save_resources(resource_dir, weights, resources_meta(ckpt))
    return LstmPredictor.load(resource_dir)
