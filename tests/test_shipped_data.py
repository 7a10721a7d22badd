"""The shipped data (scenarios/, training/data/) is complete, valid and current."""
from __future__ import annotations

import json
import re
from pathlib import Path

import pandas as pd

from mil.cutins.features import FEATURE_COLUMNS
from mil.scenario import load_scenarios
from mil.synth import GENERATOR_VERSION

REPO = Path(__file__).resolve().parents[1]
REGENERATE = "regenerate with `python -m mil.shipped_data` (docs/data.md) and commit"


def test_shipped_scenarios_load():
    paths = sorted((REPO / "scenarios").glob("cutin_*.yaml"))
    assert len(paths) >= 20
    loaded, errors = load_scenarios(paths)
    assert not errors, errors[:3]
    for sc in loaded:
        assert "--seed 2027" in sc.source.dataset and sc.source.kind == "synthetic"
        assert sc.duration_s >= sc.source.lane_change_time_s + 12.0 - 1e-9
        m = re.search(r"generator version (\d+)", sc.source.dataset)
        assert m and int(m.group(1)) == GENERATOR_VERSION, \
            f"{sc.path} was made by another mil synth version: {REGENERATE}"


def test_shipped_training_data():
    data = REPO / "training" / "data"
    events = pd.read_csv(data / "events.csv")
    features = pd.read_csv(data / "features.csv")
    assert len(events) >= 200 and events["event_id"].is_unique
    assert tuple(features.columns) == FEATURE_COLUMNS
    assert not features.isna().any().any()
    assert set(features["event_id"]) == set(events["event_id"])
    k = features.groupby("event_id")["k"].agg(["min", "max"])
    assert (k["min"] <= -40).all() and (k["max"] >= 40).all()
    meta = json.loads((data / "extract.json").read_text())
    assert "--seed 2026" in meta["highd_dir"]
    assert f"generator version {GENERATOR_VERSION}" in meta["highd_dir"], REGENERATE
    # training never sees the scenarios' recording (seed 2027)
    assert "--seed 2027" not in meta["highd_dir"]
