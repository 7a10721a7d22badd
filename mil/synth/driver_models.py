"""Driver models of the traffic simulation: car following, lateral profile, populations.

- Car following: Intelligent Driver Model (Treiber, Hennecke, Helbing 2000) in its
  enhanced form with the constant-acceleration heuristic (Kesting et al. 2010).
- Lateral motion of a lane change: a cubic (Hermite) profile.
- Driver-vehicle units: per driver desired speed, time gap, maximum acceleration and
  comfortable deceleration, reaction delay, drawn from the ranges of a TrafficConfig.
"""
from __future__ import annotations

import numpy as np

from mil.synth.traffic_config import DELAY_SLOTS, DT_S, TrafficConfig


def eidm_accel(v, v0, T, a, b, s0, gap, v_l, a_l, has_leader, improved=False):
    """Enhanced IDM ("ACC model", Kesting, Treiber, Helbing 2010, Phil. Trans. R. Soc. A).

    The IDM blended with the constant-acceleration heuristic (CAH, coolness c = 0.99), so
    that a driver reacts to a close cut-in of a faster vehicle by braking about its
    comfortable deceleration ``b`` instead of IDM's emergency braking. Vectorised.
    ``improved``: the IIDM as the base (:func:`_iidm`) instead of the IDM.
    """
    v = np.asarray(v, dtype=float)
    # Far above the desired speed (entering a slow zone) drivers brake comfortably, not
    # with IDM's (v/v0)^4 (Treiber & Kesting, "Traffic Flow Dynamics", 2013, IIDM idea).
    free = np.maximum(a * (1.0 - (v / v0) ** 4), -b)
    gap = np.maximum(gap, 0.1)
    dv = v - v_l
    s_star = s0 + np.maximum(0.0, v * T + v * dv / (2 * np.sqrt(a * b)))
    if improved:
        a_idm = np.where(has_leader, _iidm(v, v0, a, free, s_star / gap), free)
    else:
        a_idm = np.where(has_leader, free - a * (s_star / gap) ** 2, free)
    a_lt = np.minimum(a_l, a)
    cond = v_l * dv <= -2 * gap * a_lt
    if improved:
        # A leader standing still (v_l = a_l = 0) meets the first case's condition with
        # 0 <= 0, where its formula is 0 / 0 (read as 0: "no braking needed"); the second
        # case's -v^2 / (2 gap) is the kinematic answer. (The classic path keeps the
        # original behaviour for reproducibility; there the emergency reflex catches it.)
        cond &= a_lt < 0.0
    denom = v_l ** 2 - 2 * gap * a_lt
    cah1 = v ** 2 * a_lt / np.where(np.abs(denom) > 1e-9, denom, 1e-9)
    cah2 = a_lt - np.maximum(dv, 0.0) ** 2 / (2 * gap)
    a_cah = np.where(cond, cah1, cah2)
    c = 0.99
    blended = (1 - c) * a_idm + c * (a_cah + b * np.tanh((a_idm - a_cah) / b))
    out = np.where(has_leader & (a_idm < a_cah), blended, a_idm)
    return np.maximum(out, -9.0)


def _iidm(v, v0, a, free, z):
    """Improved IDM (Treiber & Kesting, "Traffic Flow Dynamics", 2013, sec. 11.3.5).

    With the IDM a follower near its desired speed keeps a gap of (s0 + v T) /
    sqrt(1 - (v/v0)^4), e.g. 2.2 times its time gap behind a leader at 34 m/s with
    v0 = 36 m/s; the IIDM's equilibrium gap is s0 + v T at every speed below v0, as
    drivers who follow a slightly slower leader actually keep. ``z`` = s* / gap.
    """
    below = v <= v0
    close = z >= 1.0
    interaction = a * (1.0 - z ** 2)
    with np.errstate(divide="ignore", over="ignore"):
        expo = 2.0 * a / np.maximum(free, 1e-6)
        relaxed = free * (1.0 - np.power(np.minimum(z, 1.0), np.minimum(expo, 700.0)))
    return np.where(below, np.where(close, interaction, relaxed),
                    np.where(close, free + interaction, free))


def hermite(y0, v0, y1, T, p):
    """Cubic from (y0, slope v0) to (y1, slope 0) over duration T; p in [0, 1]."""
    p2, p3 = p * p, p * p * p
    return ((2 * p3 - 3 * p2 + 1) * y0 + (p3 - 2 * p2 + p) * T * v0 + (-2 * p3 + 3 * p2) * y1)


def hermite_rate(y0, v0, y1, T, p):
    """d/dt of :func:`hermite`."""
    p2 = p * p
    return ((6 * p2 - 6 * p) * y0 + (3 * p2 - 4 * p + 1) * T * v0 + (-6 * p2 + 6 * p) * y1) / T


def draw_vehicle(cfg: TrafficConfig, rng: np.random.Generator) -> tuple[int, dict]:
    """A driver-vehicle unit and its lane of entry (rightmost = 1)."""
    n = cfg.lanes_per_direction
    truck = rng.random() < cfg.truck_share
    if truck:
        lane = 1 if (n == 2 or rng.random() < 0.9) else 2
        p = dict(length=rng.uniform(*cfg.truck_length_m), width=rng.uniform(2.4, 2.6),
                 v0=float(np.clip(rng.normal(*cfg.truck_v0_mps), 21.0, 27.0)),
                 T=rng.uniform(*cfg.truck_time_gap_s), amax=rng.uniform(0.4, 0.8),
                 b=rng.uniform(1.2, 2.0), s0=3.0)
    else:
        v0 = float(np.clip(rng.normal(*cfg.car_v0_mps), *cfg.car_v0_range_mps))
        if cfg.speed_limit_mps is not None:  # most drivers keep near the limit
            v0 = min(v0, cfg.speed_limit_mps * float(rng.uniform(0.95, 1.15)))
        # Faster drivers enter further left (lane use on German autobahns).
        weights = np.arange(1, n + 1, dtype=float) ** (1.0 + (v0 - 30.0) / 8.0)
        lane = int(rng.choice(np.arange(1, n + 1), p=weights / weights.sum()))
        p = dict(length=rng.uniform(3.9, 5.2), width=rng.uniform(1.75, 2.05), v0=v0,
                 T=rng.uniform(*cfg.car_time_gap_s),
                 amax=rng.uniform(*cfg.car_max_accel_mps2),
                 b=rng.uniform(1.5, 2.5), s0=2.0)
    p["truck"] = truck
    p["delay"] = int(min(round(rng.uniform(*cfg.reaction_time_s) / DT_S),
                         DELAY_SLOTS - 1))
    return lane, p
