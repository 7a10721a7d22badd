"""`mil evaluate`'s scoring of the self-assessing predictor (docs/training.md).

- :func:`self_assessing`: a net's predictions streamed through the FMU's self-assessment
  (``fmus/predictor/predictor_assessment.py``, one implementation), from a fresh state
  per event as the FMU starts each scenario;
- :func:`horizon_table`: per model and horizon, the RMSE after the warm-up (frames from
  the first realised error at that horizon on; the same frames for every model) and, per
  reported horizon, the paired difference of the self-assessing predictor to every other
  model with a bootstrap 95 % CI over events (training/stats.py's resampling);
- :func:`assessment_checks`: the acceptance bars of issue 23 on that table.
"""
from __future__ import annotations

import numpy as np

from fmus.predictor import predictor_assessment as pa
from training.stats import _ci, _resample_index

SA_MODEL = "lstm_sa"
NET = "lstm"
PERSISTENCE = "constant_accel"
REPORT_HORIZONS_S = (0.2, 0.5, 1.0, 2.0, 3.0)
MAX_RATIO_TO_PERSISTENCE = 1.05
MIN_GAIN_KEPT = 0.8  # of the net's gain over persistence, at 1 s and 2 s
GAIN_HORIZONS_S = (1.0, 2.0)


def key(h: float) -> str:
    return str(round(float(h), 3))


def self_assessing(net_fn, horizon_s, sample_time_s: float,
                   settings: pa.Settings | None = None):
    """fn(seqs) -> predictions of the net ``net_fn`` combined by the self-assessment."""
    cfg = settings or pa.Settings()

    def fn(seqs):
        return [pa.combine_sequence(s.raw["a_sv_mps2"], p, horizon_s, sample_time_s, cfg)[0]
                for s, p in zip(seqs, net_fn(seqs), strict=True)]
    return fn


def _warm_sums(preds_by_seed, seqs, horizon_s, dt) -> tuple[np.ndarray, np.ndarray]:
    """(E, H) squared-error sums (seed mean) and counts over the frames after the warm-up."""
    n = np.zeros((len(seqs), len(horizon_s)))
    for i, s in enumerate(seqs):
        n[i] = (s.mask & pa.warmup_mask(s.length, horizon_s, dt)).sum(axis=0)
    sse = np.zeros_like(n)
    for preds in preds_by_seed:
        for i, (p, s) in enumerate(zip(preds, seqs, strict=True)):
            m = s.mask & pa.warmup_mask(s.length, horizon_s, dt)
            sse[i] += np.where(m, (p - s.targets) ** 2, 0.0).sum(axis=0)
    return sse / len(preds_by_seed), n


def horizon_table(preds: dict[str, list[list[np.ndarray]]], seqs, horizon_s,
                  sample_time_s: float) -> dict:
    """{"rmse_by_horizon_s": {model: {h: rmse}}, "paired": {model: {h: {diff, ci95}}}}
    after the warm-up; ``preds``: model -> per seed -> per event."""
    sums = {m: _warm_sums(p, seqs, horizon_s, sample_time_s) for m, p in preds.items()}
    rmse = {m: {key(h): float(np.sqrt(sse[:, j].sum() / n[:, j].sum()))
                for j, h in enumerate(horizon_s) if n[:, j].sum() > 0}
            for m, (sse, n) in sums.items()}
    out = {"after_warmup": True, "n_events": len(seqs), "rmse_by_horizon_s": rmse,
           "paired": {}}
    if SA_MODEL not in sums:
        return out
    idx = _resample_index(len(seqs))
    cols = [j for j, h in enumerate(horizon_s)
            if any(abs(h - r) < 1e-9 for r in REPORT_HORIZONS_S)]
    sse_r, n_r = sums[SA_MODEL]
    for m, (sse, n) in sums.items():
        if m == SA_MODEL:
            continue
        out["paired"][m] = {}
        for j in cols:
            if not n[:, j].sum():
                continue
            boot_n = np.maximum(n[idx, j].sum(axis=1), 1.0)
            diff = np.sqrt(sse_r[idx, j].sum(axis=1) / boot_n) - \
                np.sqrt(sse[idx, j].sum(axis=1) / boot_n)
            point = rmse[SA_MODEL][key(horizon_s[j])] - rmse[m][key(horizon_s[j])]
            lo, hi = _ci(diff)
            out["paired"][m][key(horizon_s[j])] = {"diff": point, "ci95": [lo, hi]}
    return out


def assessment_checks(table: dict, name: str) -> list[dict]:
    """Issue 23's bars, per horizon after the warm-up: self-assessing <= 1.05 x persistence;
    <= the net where the net is worse than persistence; >= 80 % of the net's gain over
    persistence at 1 s and 2 s where the net beats it."""
    r = table["rmse_by_horizon_s"]
    if not all(m in r for m in (SA_MODEL, NET, PERSISTENCE)):
        return []
    sa, net, per = r[SA_MODEL], r[NET], r[PERSISTENCE]
    keys = [k for k in sa if k in net and k in per]
    over = [k for k in keys if sa[k] > MAX_RATIO_TO_PERSISTENCE * per[k]]
    above_net = [k for k in keys if net[k] > per[k] and sa[k] > net[k]]
    lost = []
    for h in GAIN_HORIZONS_S:
        k = key(h)
        if k in keys and net[k] < per[k] and \
                per[k] - sa[k] < MIN_GAIN_KEPT * (per[k] - net[k]):
            lost.append(k)
    gain = {key(h): (per[key(h)] - sa[key(h)]) / (per[key(h)] - net[key(h)])
            for h in GAIN_HORIZONS_S if key(h) in keys and net[key(h)] < per[key(h)]}
    return [{"check": f"{name}: {SA_MODEL} <= {MAX_RATIO_TO_PERSISTENCE} x persistence at "
                      f"every horizon after the warm-up", "failing_horizons_s": over,
             "pass": not over},
            {"check": f"{name}: {SA_MODEL} <= {NET} where {NET} is worse than persistence",
             "failing_horizons_s": above_net, "pass": not above_net},
            {"check": f"{name}: {SA_MODEL} keeps >= {MIN_GAIN_KEPT:.0%} of {NET}'s gain over "
                      "persistence at 1 s and 2 s", "gain_kept": gain,
             "failing_horizons_s": lost, "pass": not lost}]


def set_assessment(all_preds: dict, seqs, horizon_s, sample_time_s: float, name: str) -> dict:
    """One set's per-horizon table after the warm-up and its checks ({} without lstm_sa)."""
    if SA_MODEL not in all_preds:
        return {}
    table = horizon_table(all_preds, seqs, horizon_s, sample_time_s)
    return {**table, "checks": assessment_checks(table, name)}


def format_horizon_table(table: dict) -> str:
    """Plain text: RMSE after the warm-up per reported horizon, then the paired CIs."""
    r = table["rmse_by_horizon_s"]
    keys = [key(h) for h in REPORT_HORIZONS_S]
    lines = ["after the warm-up, RMSE m/s²: " + f"{'model':<15}" +
             "".join(f"{'@' + k + 's':>9}" for k in keys)]
    for m, by_h in sorted(r.items()):
        lines.append(" " * 30 + f"{m:<15}" + "".join(
            f"{by_h[k]:>9.3f}" if k in by_h else f"{'–':>9}" for k in keys))
    for m, by_h in table["paired"].items():
        lines.append(f"  {SA_MODEL} − {m:<14} " + "  ".join(
            f"@{k}s {d['diff']:+.3f} [{d['ci95'][0]:+.3f}, {d['ci95'][1]:+.3f}]"
            for k, d in by_h.items()))
    return "\n".join(lines)
