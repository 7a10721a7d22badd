"""Pass/fail criteria of a closed-loop run: named metrics, each judged against a threshold.

A criterion is computed from a :class:`Trace`, the recorded time series of one run under
canonical signal names (``gap_m``, ``v_mps``, ``a_mps2`` … see :data:`SIGNALS`), and the
parameters given in the scenario file (``criteria: {min_ttc_s: {threshold: 1.5}}``); a
parameter left out takes the documented default. Every criterion returns a
:class:`Verdict` with its value, threshold, the comparison and PASS / FAIL; a criterion
whose signals the system did not record is an ERROR (it cannot be judged).

The list of names, their meaning and defaults is documented in docs/running.md and kept in
sync with docs/scenario.md (the scenario file's ``criteria`` block).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from fmus.plant.plant_core import TIME_SENTINEL_S

PASS, FAIL, ERROR = "PASS", "FAIL", "ERROR"

#: Canonical signal names a trace may carry (all numpy arrays over the run's time grid).
SIGNALS = {
    "t_s": "time from the scenario start [s]",
    "gap_m": "bumper-to-bumper gap to the nearest in-lane vehicle ahead [m] (plant)",
    "v_mps": "SV speed [m/s] (plant)",
    "a_mps2": "SV acceleration [m/s²] (plant)",
    "ttc_s": "time to collision, inf when not closing [s] (plant)",
    "thw_s": "time headway gap / v [s] (plant)",
    "has_target": "1 while an in-lane vehicle is ahead (plant)",
    "collision": "1 once the SV overlaps a vehicle ahead (plant)",
    "v_rel_mps": "speed of the target minus the SV's [m/s] (plant)",
    "pv_d_m": "bumper distance SV→PV whatever the PV's lane (plant, the study's d)",
    "a_cmd_mps2": "acceleration commanded to the plant [m/s²]",
    "a_pred_mps2": "predicted next SV acceleration [m/s²] (predictor), optional",
    "a_human_mps2": "recorded human SV acceleration [m/s²] (scenario sv_a_mps2)",
    "v_human_mps": "recorded human SV speed [m/s] (scenario sv_v_mps)",
    "pv_v_mps": "PV speed [m/s] (scenario)",
    "pv_in_lane": "1 while the PV occupies the SV's lane (scenario)",
}

# UN R157 (ALKS) cut-in: a collision shall be avoided when
# TTC > v_rel / (2 · 6 m/s²) + 0.35 s (DESIGN.md §5).
R157_DECEL_MPS2 = 6.0
R157_DELAY_S = 0.35


@dataclass
class Trace:
    """Recorded signals of one run plus the scenario facts the criteria need."""

    signals: Mapping[str, np.ndarray]
    step_size_s: float
    lane_change_time_s: float | None = None

    def get(self, name: str) -> np.ndarray:
        if name not in self.signals:
            raise MissingSignal(name)
        return np.asarray(self.signals[name], dtype=float)

    def cutin_index(self) -> int:
        """Sample of the cut-in: the lane change time, else the PV's first in-lane sample."""
        t = self.get("t_s")
        if self.lane_change_time_s is not None and math.isfinite(self.lane_change_time_s):
            return int(min(np.searchsorted(t, self.lane_change_time_s - 1e-9), len(t) - 1))
        in_lane = self.get("pv_in_lane")
        idx = np.flatnonzero(in_lane > 0.5)
        return int(idx[0]) if idx.size else 0


class MissingSignal(KeyError):
    """A criterion needs a signal the system did not record."""


@dataclass(frozen=True)
class Verdict:
    """Outcome of one criterion on one run."""

    name: str
    status: str  # PASS / FAIL / ERROR
    value: float | None
    threshold: float | None
    comparison: str  # ">=", "<=", "==" or a short phrase
    unit: str
    message: str = ""

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "status": self.status,
            "value": _json_number(self.value),
            "threshold": _json_number(self.threshold),
            "comparison": self.comparison,
            "unit": self.unit,
            "message": self.message,
        }


def _json_number(x: float | None) -> float | str | None:
    """JSON has no inf/nan: write them as strings, finite values rounded to 1e-9."""
    if x is None:
        return None
    x = float(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return round(x, 9)


@dataclass(frozen=True)
class Criterion:
    """A named metric with its default threshold and how the value is compared."""

    name: str
    unit: str
    comparison: str  # value must be ">=" / "<=" threshold
    default_threshold: float | None
    description: str
    compute: Callable[[Trace, dict], tuple[float, str]]  # -> value, note
    extra_params: dict = field(default_factory=dict)  # other parameters and their defaults

    def judge(self, trace: Trace, params: Mapping | None = None) -> Verdict:
        params = dict(params or {})
        threshold = params.get("threshold", self.default_threshold)
        opts = {**self.extra_params, **{k: v for k, v in params.items() if k != "threshold"}}
        try:
            value, note = self.compute(trace, opts)
        except MissingSignal as exc:
            return Verdict(self.name, ERROR, None, threshold, self.comparison, self.unit,
                           f"cannot judge: signal {exc.args[0]!r} was not recorded")
        if self.comparison == ">=":
            ok = value >= threshold
        elif self.comparison == "<=":
            ok = value <= threshold
        else:  # "==": exact (used for counts)
            ok = value == threshold
        if math.isnan(value):
            ok = False
            note = (note + "; " if note else "") + "value is NaN"
        return Verdict(self.name, PASS if ok else FAIL, value, threshold, self.comparison,
                       self.unit, note)


# --- the metrics -----------------------------------------------------------------------


def _targeted(trace: Trace, name: str, start: int = 0) -> np.ndarray:
    """Values of a signal while a vehicle is ahead in lane (from sample ``start`` on).

    TTC and THW at or above the plant's "undefined" sentinel (not closing in, standing
    still) count as +inf.
    """
    x = trace.get(name)[start:]
    has = trace.get("has_target")[start:] > 0.5
    x = x[has]
    if name in ("ttc_s", "thw_s"):
        x = np.where(x >= TIME_SENTINEL_S, math.inf, x)
    return x


def _collisions(trace: Trace, _opts: dict) -> tuple[float, str]:
    hit = trace.get("collision") > 0.5
    gap = trace.get("gap_m")
    has = trace.get("has_target") > 0.5
    hit |= has & (gap <= 0.0)
    n = int(hit.sum())
    if n:
        t = trace.get("t_s")[np.flatnonzero(hit)[0]]
        return float(n), f"collision at t = {t:.2f} s"
    return 0.0, ""


def _min_gap(trace: Trace, _opts: dict) -> tuple[float, str]:
    g = _targeted(trace, "gap_m")
    return (float(g.min()), "") if g.size else (math.inf, "no vehicle ahead")


def _min_ttc(trace: Trace, _opts: dict) -> tuple[float, str]:
    ttc = _targeted(trace, "ttc_s")
    return (float(ttc.min()), "") if ttc.size else (math.inf, "no vehicle ahead")


def _min_thw(trace: Trace, _opts: dict) -> tuple[float, str]:
    thw = _targeted(trace, "thw_s")
    return (float(thw.min()), "") if thw.size else (math.inf, "no vehicle ahead")


def _time_gap_recovery(trace: Trace, opts: dict) -> tuple[float, str]:
    """Time from the lane change until the THW first reaches ``time_gap_s`` again."""
    target = float(opts["time_gap_s"])
    start = trace.cutin_index()
    t = trace.get("t_s")
    thw = trace.get("thw_s")[start:]
    has = trace.get("has_target")[start:] > 0.5
    reached = np.flatnonzero((~has) | (thw >= target))  # no vehicle ahead: gap is open
    if not reached.size:
        return math.inf, f"THW never reached {target:g} s after the lane change"
    return float(t[start + reached[0]] - t[start]), f"time gap {target:g} s"


def _max_decel(trace: Trace, _opts: dict) -> tuple[float, str]:
    a = trace.get("a_mps2")
    return float(max(0.0, -a.min())), ""


def _max_accel(trace: Trace, _opts: dict) -> tuple[float, str]:
    a = trace.get("a_mps2")
    return float(max(0.0, a.max())), ""


def _max_jerk(trace: Trace, opts: dict) -> tuple[float, str]:
    """max |a(t + w) − a(t)| / w: jerk averaged over w (ISO 15622 averages over 1 s)."""
    a = trace.get("a_mps2")
    window_s = float(opts["window_s"])
    n = max(1, int(round(window_s / trace.step_size_s)))
    if a.size <= n:
        return 0.0, f"run shorter than the {window_s:g} s window"
    jerk = np.abs(a[n:] - a[:-n]) / (n * trace.step_size_s)
    return float(jerk.max()), f"averaged over {n * trace.step_size_s:g} s"


def _human_rmse(trace: Trace, _opts: dict) -> tuple[float, str]:
    """RMSE of the SV acceleration against the recorded human, lane change to end."""
    start = trace.cutin_index()
    a = trace.get("a_mps2")[start:]
    h = trace.get("a_human_mps2")[start:]
    return float(np.sqrt(np.mean((a - h) ** 2))), "from the lane change to the end"


class R157Criterion(Criterion):
    """UN R157 avoidability: PASS unless the cut-in was avoidable and a collision happened.

    At the lane change sample: TTC = d / (v_sv − v_pv) (d: bumper distance to the PV, inf
    when not closing), limit = max(v_sv − v_pv, 0) / (2 · 6 m/s²) + 0.35 s; the value
    reported is TTC − limit (> 0: avoidable, so a collision FAILs).
    """

    def judge(self, trace: Trace, params: Mapping | None = None) -> Verdict:
        name, unit, cmp = self.name, self.unit, self.comparison
        try:
            i = trace.cutin_index()
            d = trace.get("pv_d_m")[i]
            closing = trace.get("v_mps")[i] - trace.get("pv_v_mps")[i]  # > 0 when closing
            collisions, when = _collisions(trace, {})
        except MissingSignal as exc:
            return Verdict(name, ERROR, None, None, cmp, unit,
                           f"cannot judge: signal {exc.args[0]!r} was not recorded")
        ttc = d / closing if closing > 0 else math.inf
        limit = max(closing, 0.0) / (2 * R157_DECEL_MPS2) + R157_DELAY_S
        margin = ttc - limit
        facts = f"TTC at the lane change {ttc:.2f} s, R157 bound {limit:.2f} s"
        if not margin > 0:
            return Verdict(name, PASS, margin, 0.0, cmp, unit,
                           f"unavoidable by R157 ({facts}): no requirement"
                           + (f"; {when}" if collisions else ""))
        if collisions:
            return Verdict(name, FAIL, margin, 0.0, cmp, unit,
                           f"avoidable cut-in ({facts}), but {when}")
        return Verdict(name, PASS, margin, 0.0, cmp, unit,
                       f"avoidable cut-in ({facts}), no collision")


CRITERIA: dict[str, Criterion] = {
    c.name: c
    for c in (
        Criterion("no_collision", "count", "==", 0.0,
                  "number of samples in collision (plant `collision` or gap ≤ 0); must be 0",
                  _collisions),
        Criterion("min_gap_m", "m", ">=", 2.0,
                  "smallest bumper-to-bumper gap to the vehicle ahead in lane", _min_gap),
        Criterion("min_ttc_s", "s", ">=", 1.5,
                  "smallest time to collision while closing in (1.5 s: common criticality "
                  "threshold, DESIGN.md §5)", _min_ttc),
        Criterion("min_thw_s", "s", ">=", 0.5,
                  "smallest time headway gap / v", _min_thw),
        Criterion("time_gap_recovery_s", "s", "<=", 10.0,
                  "time from the lane change until THW first reaches time_gap_s again "
                  "(default 0.8 s, ISO 15622 τ_min); never: inf", _time_gap_recovery,
                  {"time_gap_s": 0.8}),
        Criterion("max_decel_mps2", "m/s²", "<=", 3.5,
                  "strongest SV deceleration (ISO 15622: ACC ≤ 3.5 m/s²)", _max_decel),
        Criterion("max_accel_mps2", "m/s²", "<=", 2.0,
                  "strongest SV acceleration (ISO 15622: ≤ 2 m/s² above 20 m/s)", _max_accel),
        Criterion("max_jerk_mps3", "m/s³", "<=", 5.0,
                  "largest |a(t + window_s) − a(t)| / window_s (default window 1 s)",
                  _max_jerk, {"window_s": 1.0}),
        Criterion("human_rmse_mps2", "m/s²", "<=", 1.0,
                  "RMSE of the SV acceleration vs the recorded human, lane change to end",
                  _human_rmse),
        R157Criterion("un_r157_avoidable", "s", "no collision unless margin ≤", 0.0,
                      "UN R157 cut-in: when TTC at the lane change exceeds "
                      "v_rel/(2·6 m/s²) + 0.35 s the collision must be avoided; value = TTC "
                      "minus that bound", _collisions),
    )
}

#: The names a scenario file may use under ``criteria:``.
CRITERIA_NAMES = tuple(CRITERIA)


def evaluate(trace: Trace, criteria: Mapping[str, Mapping | None]) -> list[Verdict]:
    """Judge every criterion named in a scenario's ``criteria`` block, in its order."""
    verdicts = []
    for name, params in criteria.items():
        if name in CRITERIA:
            verdicts.append(CRITERIA[name].judge(trace, params))
        else:  # the scenario loader rejects unknown names; keep the run honest anyway
            verdicts.append(Verdict(name, ERROR, None, None, "", "",
                                    f"unknown criterion; known: {', '.join(CRITERIA_NAMES)}"))
    return verdicts
