"""training/stats.py: event-level statistics on hand-made predictions."""
from __future__ import annotations

import numpy as np
import pytest

from training.dataset import EventSequence
from training.stats import event_statistics


def _seq(event_id: str, k: np.ndarray, targets: np.ndarray) -> EventSequence:
    t = len(k)
    return EventSequence(event_id, 1, event_id, k, {}, np.zeros((t, 1)), targets,
                         np.ones(targets.shape, dtype=bool))


def test_pooled_rmse_split_at_the_lane_change_skill_and_paired_difference():
    k = np.array([-2, -1, 0, 1])
    targets = np.zeros((4, 2))
    seqs = [_seq("a", k, targets), _seq("b", k, targets)]
    # lstm: error 1 everywhere; persistence: error 2 at horizon 0, 4 at horizon 1;
    # ann: error 1 before the lane change, 3 from it on
    lstm = [np.ones((4, 2)), np.ones((4, 2))]
    pers = [np.array([[2.0, 4.0]] * 4)] * 2
    ann = [np.array([[1.0, 1.0], [1.0, 1.0], [3.0, 3.0], [3.0, 3.0]])] * 2
    st = event_statistics({"lstm": [lstm, lstm], "constant_accel": [pers], "ann": [ann]},
                          seqs, [0.04, 1.0])
    m = st["models"]
    assert m["lstm"]["rmse"] == pytest.approx(1.0)
    assert m["lstm"]["rmse_ci95"] == pytest.approx([1.0, 1.0])
    assert m["ann"]["rmse_before_lc"] == pytest.approx(1.0)
    assert m["ann"]["rmse_after_lc"] == pytest.approx(3.0)
    assert m["ann"]["rmse"] == pytest.approx(np.sqrt(5.0))
    assert m["lstm"]["skill_by_horizon_s"] == pytest.approx({"0.04": 0.5, "1.0": 0.75})
    assert m["constant_accel"]["skill_by_horizon_s"]["1.0"] == pytest.approx(0.0)
    d = st["paired"]["ann"]
    assert d["rmse_diff"] == pytest.approx(1.0 - np.sqrt(5.0))
    assert d["significant"] and d["ci95"][1] < 0
    assert st["n_events"] == 2 and st["unit"] == "event"


def test_the_bootstrap_spreads_with_the_events():
    rng = np.random.default_rng(1)
    k = np.arange(-3, 3)
    seqs = [_seq(str(i), k, np.zeros((6, 1))) for i in range(20)]
    preds = [[np.full((6, 1), rng.uniform(0.5, 1.5)) for _ in seqs]]
    st = event_statistics({"lstm": preds}, seqs, [0.04])
    lo, hi = st["models"]["lstm"]["rmse_ci95"]
    assert lo < st["models"]["lstm"]["rmse"] < hi
