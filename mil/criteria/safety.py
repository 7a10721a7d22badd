"""Safety metrics: collision, gap, TTC, THW, lasting time-gap recovery, TET and DRAC.

All of them read the trace up to the first contact (``Trace.get``). Sources and thresholds:
docs/criteria.md.
"""
from __future__ import annotations

import math

import numpy as np

from fmus.plant.plant_core import TIME_SENTINEL_S
from mil.criteria.base import MissingSignal, NotJudged, Trace

#: Deceleration beyond which a situation counts as an emergency (DRAC's reference level).
EMERGENCY_DECEL_MPS2 = 5.0


def targeted(trace: Trace, name: str, start: int = 0) -> np.ndarray:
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


def collision(trace: Trace, _opts: dict) -> tuple[float, str]:
    """1 if the SV touched a vehicle ahead (the run ends there), else 0."""
    if "collision" not in trace.signals and "gap_m" not in trace.signals:
        raise MissingSignal("collision")
    facts = trace.collision_facts()
    if facts is None:
        return 0.0, ""
    t, impact = facts
    return 1.0, f"collision at t = {t:.2f} s, impact speed {impact:.2f} m/s"


def min_gap(trace: Trace, _opts: dict) -> tuple[float, str]:
    g = targeted(trace, "gap_m")
    return (float(g.min()), "") if g.size else (math.inf, "no vehicle ahead")


def min_ttc(trace: Trace, _opts: dict) -> tuple[float, str]:
    ttc = targeted(trace, "ttc_s")
    return (float(ttc.min()), "") if ttc.size else (math.inf, "no vehicle ahead")


def min_thw(trace: Trace, _opts: dict) -> tuple[float, str]:
    thw = targeted(trace, "thw_s")
    return (float(thw.min()), "") if thw.size else (math.inf, "no vehicle ahead")


def time_gap_recovery(trace: Trace, opts: dict) -> tuple[float, str]:
    """Time from the lane change until the THW is at or above ``time_gap_s`` for good.

    The value is the time after which the THW never again falls below the target (no
    vehicle ahead counts as an open gap); inf when it is below at the end of the run. A run
    that ended at a contact cannot show a recovery: not judged (the collision criterion
    reports it).
    """
    target = float(opts["time_gap_s"])
    if trace.collided:
        raise NotJudged("the run ended at a collision")
    start = trace.cutin_index()
    t = trace.get("t_s")
    thw = trace.get("thw_s")[start:]
    has = trace.get("has_target")[start:] > 0.5
    below = np.flatnonzero(has & (thw < target))
    if not below.size:
        return 0.0, f"THW ≥ {target:g} s throughout after the lane change"
    last = int(below[-1])
    if start + last + 1 >= len(t):
        return math.inf, f"THW still below {target:g} s at the end of the run"
    return float(t[start + last + 1] - t[start]), f"THW ≥ {target:g} s from then on"


def time_exposed_ttc(trace: Trace, opts: dict) -> tuple[float, str]:
    """TET: total time with TTC < ``ttc_s`` while a vehicle is ahead (Minderhoud &
    Bovy 2001, Accid. Anal. Prev. 33(1))."""
    limit = float(opts["ttc_s"])
    ttc = targeted(trace, "ttc_s")
    exposed = int(np.count_nonzero(ttc < limit))
    return exposed * float(trace.step_size_s), f"time with TTC below {limit:g} s"


def max_drac(trace: Trace, _opts: dict) -> tuple[float, str]:
    """DRAC: the largest deceleration needed to match the speed of the vehicle ahead before
    reaching it, (closing speed)² / (2 gap) (Cooper & Ferguson 1976; Archer 2005)."""
    gap = trace.get("gap_m")
    closing = -trace.get("v_rel_mps")
    has = trace.get("has_target") > 0.5
    ok = has & (closing > 0) & (gap > 0)
    if not ok.any():
        return 0.0, "never closing in on a vehicle ahead"
    drac = closing[ok] ** 2 / (2.0 * gap[ok])
    n_emergency = int(np.count_nonzero(drac > EMERGENCY_DECEL_MPS2))
    note = f"{n_emergency} samples above the {EMERGENCY_DECEL_MPS2:g} m/s² emergency level" \
        if n_emergency else ""
    return float(drac.max()), note
