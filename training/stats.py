"""Statistics of `mil evaluate` over the held-out events (not over seeds).

The unit of resampling is the event: frames of one event are strongly correlated, so a
per-frame standard error would overstate the evidence, and the ± over seeds only measures
training noise on one fixed test set. Per model the squared errors are summed per event
(a network's seeds are averaged per event first); then

- ``rmse_ci95``: percentile bootstrap 95 % CI of the pooled RMSE over events;
- ``paired``: for the LSTM against every other model, the pooled RMSE difference
  LSTM − other with a paired bootstrap 95 % CI (the same resampled events for both);
- ``rmse_before_lc`` / ``rmse_after_lc``: pooled RMSE over frames before the lane change
  (k < 0) and from it on (k ≥ 0);
- ``skill_by_horizon_s``: 1 − RMSE(h) / RMSE_persistence(h) per horizon (persistence = the
  ``constant_accel`` baseline: the current acceleration held), > 0 better than persistence.
"""
from __future__ import annotations

import numpy as np

BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 0
PERSISTENCE = "constant_accel"


def event_sums(preds: list[np.ndarray], seqs: list, k_filter=None) -> tuple[np.ndarray, np.ndarray]:
    """(sum of squared errors, number of valid pairs) per event; ``k_filter(k) -> bool mask``
    keeps only some frames."""
    sse, n = np.zeros(len(seqs)), np.zeros(len(seqs))
    for i, (p, s) in enumerate(zip(preds, seqs, strict=True)):
        mask = s.mask.copy()
        if k_filter is not None:
            mask &= k_filter(s.k)[:, None]
        e = (p - s.targets)[mask]
        sse[i], n[i] = float(np.sum(e**2)), float(e.size)
    return sse, n


def seed_mean_sums(preds_by_seed: list[list[np.ndarray]], seqs: list,
                   k_filter=None) -> tuple[np.ndarray, np.ndarray]:
    sums = [event_sums(p, seqs, k_filter) for p in preds_by_seed]
    return np.mean([s[0] for s in sums], axis=0), sums[0][1]


def _resample_index(n_events: int) -> np.ndarray:
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    return rng.integers(0, n_events, size=(BOOTSTRAP_RESAMPLES, n_events))


def _pooled_rmse(sse: np.ndarray, n: np.ndarray, idx: np.ndarray | None = None):
    if idx is None:
        return float(np.sqrt(sse.sum() / n.sum()))
    return np.sqrt(sse[idx].sum(axis=1) / np.maximum(n[idx].sum(axis=1), 1.0))


def _ci(x: np.ndarray) -> list[float]:
    return [float(np.percentile(x, 2.5)), float(np.percentile(x, 97.5))]


def horizon_rmse(preds_by_seed: list[list[np.ndarray]], seqs: list, j: int) -> float | None:
    vals = []
    for preds in preds_by_seed:
        err = np.concatenate([(p - s.targets)[s.mask[:, j], j]
                              for p, s in zip(preds, seqs, strict=True)])
        if not err.size:
            return None
        vals.append(float(np.sqrt(np.mean(err**2))))
    return float(np.mean(vals))


def event_statistics(preds: dict[str, list[list[np.ndarray]]], seqs: list,
                     horizon_s: list[float], reference: str = "lstm") -> dict:
    """Every statistic of the module docstring; ``preds``: model -> per seed -> per event."""
    idx = _resample_index(len(seqs))
    sums = {m: seed_mean_sums(p, seqs) for m, p in preds.items()}
    out: dict = {"unit": "event", "n_events": len(seqs), "resamples": BOOTSTRAP_RESAMPLES,
                 "models": {}, "paired": {}}
    for m, (sse, n) in sums.items():
        before = seed_mean_sums(preds[m], seqs, lambda k: k < 0)
        after = seed_mean_sums(preds[m], seqs, lambda k: k >= 0)
        out["models"][m] = {
            "rmse": _pooled_rmse(sse, n), "rmse_ci95": _ci(_pooled_rmse(sse, n, idx)),
            "rmse_before_lc": _pooled_rmse(*before) if before[1].sum() else None,
            "rmse_after_lc": _pooled_rmse(*after) if after[1].sum() else None,
        }
    if reference in sums:
        sse_r, n_r = sums[reference]
        for m, (sse, n) in sums.items():
            if m == reference:
                continue
            diff = _pooled_rmse(sse_r, n_r, idx) - _pooled_rmse(sse, n, idx)
            point = _pooled_rmse(sse_r, n_r) - _pooled_rmse(sse, n)
            lo, hi = _ci(diff)
            out["paired"][m] = {"rmse_diff": point, "ci95": [lo, hi],
                                "significant": bool(lo > 0 or hi < 0)}
    if PERSISTENCE in preds:
        base = [horizon_rmse(preds[PERSISTENCE], seqs, j) for j in range(len(horizon_s))]
        for m in preds:
            skill = {}
            for j, h in enumerate(horizon_s):
                r = horizon_rmse(preds[m], seqs, j)
                if r is not None and base[j]:
                    skill[str(round(float(h), 3))] = 1.0 - r / base[j]
            out["models"][m]["skill_by_horizon_s"] = skill
    return out
