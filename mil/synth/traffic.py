"""Microscopic highway traffic for ``mil synth``: car following, lane changes, cut-ins.

Vectorised numpy per time step over all vehicles on a road longer than the observed
segment (so tracks begin and end at the segment borders, as highD's do). Coordinates here
are "along travel": ``s`` is the centre position from the road's entry [m], ``y`` the
lateral centre position from the direction's rightmost lane marking [m] (positive left),
lane 1 the rightmost lane. Mapping to highD's image coordinates happens in mil.synth.

Models (sources):
- Car following: Intelligent Driver Model (Treiber, Hennecke, Helbing 2000) in its
  enhanced form with the constant-acceleration heuristic (Kesting et al. 2010), with per
  driver desired speed, time gap, maximum acceleration and comfortable deceleration, a
  reaction delay (0.3-0.9 s; drivers' perception-reaction times, e.g. UN R157's careful
  driver uses 0.75 s), an Ornstein-Uhlenbeck acceleration noise and a 0.2 s actuator lag.
  An emergency reflex bypasses the delay when braking harder than 4 m/s^2 is needed now.
- Discretionary lane changes: MOBIL-like incentive (Kesting, Treiber, Helbing 2007) with
  the European keep-right bias, accepted only with safe gaps: new follower THW >= 1.5 s,
  no braking beyond 1 m/s^2 required of it, and a predicted THW >= 1.35 s when the centre
  crosses the marking (the change is aborted before that otherwise). Lateral motion is a
  smooth cubic over 4-6 s.
- Aggressive cut-ins are injected at a controlled rate: a car in an adjacent lane steers
  longitudinally (minimum-effort two-point guidance) to reach a drawn THW and relative
  speed to the subject vehicle (SV) at the moment its centre crosses the marking, then
  changes lanes with a drawn peak lateral speed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

DT_S = 0.04  # highD's 25 Hz
_KEY_SCALE = 4096.0  # s + offset < this, so (group, s) fits one float64 sort key
_KEY_OFFSET = 100.0
_DELAY_SLOTS = 32  # ring buffer length for the reaction delay (> 0.9 s / 0.04 s)


@dataclass
class TrafficConfig:
    """Road, demand and behaviour of one synthetic recording (SI units)."""

    lanes_per_direction: int = 3
    lane_width_m: float = 3.9
    observed_length_m: float = 420.0  # highD: about 420 m of road per recording
    upstream_m: float = 350.0  # simulated road before the observed segment
    downstream_m: float = 250.0  # and after it, so vehicles leave it behaving normally
    duration_s: float = 900.0
    warmup_s: float = 60.0
    flow_veh_per_h: float = 1500.0  # per direction
    truck_share: float = 0.2  # highD: ~15-25 % trucks
    cutins_per_h: float = 120.0  # injected aggressive cut-ins, whole recording
    cutin_thw_s: tuple[float, float] = (0.25, 0.9)
    cutin_rel_speed_mps: tuple[float, float] = (-4.0, 2.0)  # v_pv - v_sv at the crossing
    cutin_lateral_speed_mps: tuple[float, float] = (0.8, 2.5)  # peak lateral speed
    lc_duration_s: tuple[float, float] = (4.0, 6.0)  # ordinary lane changes
    min_new_follower_thw_s: float = 1.5  # ordinary lane change gap acceptance
    max_new_follower_brake_mps2: float = 1.0
    min_thw_at_crossing_s: float = 1.35  # predicted; ordinary changes abort otherwise
    # Driver-vehicle populations (ranges of uniform draws unless said otherwise).
    car_v0_mps: tuple[float, float] = (34.0, 4.0)  # normal (mean, std), clipped to 25-45
    truck_v0_mps: tuple[float, float] = (24.0, 1.2)  # normal, clipped to 21-27
    truck_length_m: tuple[float, float] = (10.0, 18.5)
    car_time_gap_s: tuple[float, float] = (0.9, 1.8)
    car_max_accel_mps2: tuple[float, float] = (0.8, 2.0)
    reaction_time_s: tuple[float, float] = (0.3, 0.9)
    speed_limit_mps: float | None = None  # cars' desired speed capped near it (compliance)
    lc_incentive_car_mps2: float = 0.4  # MOBIL-like threshold for a change to the left
    lc_cooldown_s: tuple[float, float] = (20.0, 60.0)  # after a completed lane change
    # A bottleneck just downstream of the observed segment (congestion upstream of it):
    # drivers in it keep at most ``bottleneck_speed_mps`` (+ amplitude * sin(2 pi t / period),
    # never below 0: stop-and-go waves) and a time gap ``bottleneck_time_gap_factor`` times
    # their own (the capacity drop of queue discharge). None: no bottleneck.
    bottleneck_speed_mps: float | None = None
    bottleneck_amplitude_mps: float = 0.0
    bottleneck_period_s: float = 90.0
    bottleneck_time_gap_factor: float = 2.0
    bottleneck_offset_m: float = 20.0  # zone starts this far after the segment's end
    cutin_sv_trucks: bool = False  # trucks may be the SV of an injected cut-in
    cutin_min_speed_mps: float = 15.0  # SV and PV at least this fast at the crossing

    @property
    def road_length_m(self) -> float:
        return self.upstream_m + self.observed_length_m + self.downstream_m


@dataclass
class CutinPlan:
    """One injected cut-in as planned (uids are simulation ids, not highD ids)."""

    sv_uid: int
    pv_uid: int
    direction: int
    thw_s: float
    rel_speed_mps: float
    lateral_speed_mps: float
    t_cross_s: float
    started_lateral: bool = False
    aborted: str = ""


@dataclass
class TrafficLog:
    """Per-step samples of the vehicles inside the observed segment, plus attributes."""

    frame: np.ndarray
    uid: np.ndarray
    s_m: np.ndarray  # centre, along travel, from the observed segment's entry border
    y_m: np.ndarray  # lateral centre from the rightmost marking, positive left
    v_mps: np.ndarray
    a_mps2: np.ndarray
    vehicles: dict[str, np.ndarray]  # by uid: direction, length, width, is_truck
    cutins: list[CutinPlan] = field(default_factory=list)
    stats: dict[str, int] = field(default_factory=dict)


def eidm_accel(v, v0, T, a, b, s0, gap, v_l, a_l, has_leader):
    """Enhanced IDM ("ACC model", Kesting, Treiber, Helbing 2010, Phil. Trans. R. Soc. A).

    The IDM blended with the constant-acceleration heuristic (CAH, coolness c = 0.99), so
    that a driver reacts to a close cut-in of a faster vehicle by braking about its
    comfortable deceleration ``b`` instead of IDM's emergency braking. Vectorised.
    """
    v = np.asarray(v, dtype=float)
    # Far above the desired speed (entering a slow zone) drivers brake comfortably, not
    # with IDM's (v/v0)^4 (Treiber & Kesting, "Traffic Flow Dynamics", 2013, IIDM idea).
    free = np.maximum(a * (1.0 - (v / v0) ** 4), -b)
    gap = np.maximum(gap, 0.1)
    dv = v - v_l
    s_star = s0 + np.maximum(0.0, v * T + v * dv / (2 * np.sqrt(a * b)))
    a_idm = np.where(has_leader, free - a * (s_star / gap) ** 2, free)
    a_lt = np.minimum(a_l, a)
    cond = v_l * dv <= -2 * gap * a_lt
    denom = v_l ** 2 - 2 * gap * a_lt
    cah1 = v ** 2 * a_lt / np.where(np.abs(denom) > 1e-9, denom, 1e-9)
    cah2 = a_lt - np.maximum(dv, 0.0) ** 2 / (2 * gap)
    a_cah = np.where(cond, cah1, cah2)
    c = 0.99
    blended = (1 - c) * a_idm + c * (a_cah + b * np.tanh((a_idm - a_cah) / b))
    out = np.where(has_leader & (a_idm < a_cah), blended, a_idm)
    return np.maximum(out, -9.0)


def _hermite(y0, v0, y1, T, p):
    """Cubic from (y0, slope v0) to (y1, slope 0) over duration T; p in [0, 1]."""
    p2, p3 = p * p, p * p * p
    return ((2 * p3 - 3 * p2 + 1) * y0 + (p3 - 2 * p2 + p) * T * v0 + (-2 * p3 + 3 * p2) * y1)


def _hermite_rate(y0, v0, y1, T, p):
    p2 = p * p
    return ((6 * p2 - 6 * p) * y0 + (3 * p2 - 4 * p + 1) * T * v0 + (-6 * p2 + 6 * p) * y1) / T


class TrafficSim:
    """State of all vehicles on the road; :meth:`run` returns a :class:`TrafficLog`."""

    FLOAT = ("s", "v", "a", "y", "wander", "wander_v", "length", "width", "v0", "T", "amax", "b", "s0",
             "noise", "lc_t0", "lc_T", "lc_y0", "lc_vy0", "lc_y1", "cooldown", "lock",
             "sv_reserved", "plan_thw", "plan_dv", "plan_tcross", "plan_latstart",
             "plan_latT")
    INT = ("uid", "dirn", "delay", "lc_from", "lc_to", "plan_sv", "plan_idx")
    BOOL = ("truck", "lc", "lc_committed", "lc_cutin", "plan")

    def __init__(self, config: TrafficConfig, rng: np.random.Generator):
        self.cfg = config
        self.rng = rng
        self.f = {k: np.zeros(0) for k in self.FLOAT}
        self.i = {k: np.zeros(0, dtype=np.int64) for k in self.INT}
        self.b = {k: np.zeros(0, dtype=bool) for k in self.BOOL}
        self.abuf = np.zeros((0, _DELAY_SLOTS))
        self.next_uid = 1
        self.step_no = 0
        self.t = -config.warmup_s
        n = config.lanes_per_direction
        self.stats = {"collision_clamps": 0, "lane_changes": 0, "lane_change_aborts": 0,
                      "cutin_attempts": 0, "cutins_started": 0, "cutins_cancelled": 0,
                      "spawn_blocked_s": 0}
        # Arrivals per direction: Poisson; each arrival queued on a lane.
        self.next_arrival = {d: self._headway() + self.t for d in (1, 2)}
        self.pending = {(d, k): [] for d in (1, 2) for k in range(1, n + 1)}
        self.vehicle_attrs: dict[int, tuple[int, float, float, bool]] = {}
        self.cutins: list[CutinPlan] = []
        self.cutin_due: list[float] = []  # times of pending injection attempts
        rate = max(config.cutins_per_h, 1e-9)
        self.next_cutin_t = 3600.0 / rate * float(rng.uniform(0.0, 1.0))

    # ------------------------------------------------------------------ demand

    def _headway(self) -> float:
        return float(self.rng.exponential(3600.0 / self.cfg.flow_veh_per_h))

    def _draw_vehicle(self, direction: int) -> tuple[int, dict]:
        """A driver-vehicle unit and its lane of entry (rightmost = 1)."""
        rng, n = self.rng, self.cfg.lanes_per_direction
        truck = rng.random() < self.cfg.truck_share
        if truck:
            lane = 1 if (n == 2 or rng.random() < 0.9) else 2
            p = dict(length=rng.uniform(*self.cfg.truck_length_m), width=rng.uniform(2.4, 2.6),
                     v0=float(np.clip(rng.normal(*self.cfg.truck_v0_mps), 21.0, 27.0)),
                     T=rng.uniform(1.4, 2.2), amax=rng.uniform(0.4, 0.8),
                     b=rng.uniform(1.2, 2.0), s0=3.0)
        else:
            v0 = float(np.clip(rng.normal(*self.cfg.car_v0_mps), 25.0, 45.0))
            if self.cfg.speed_limit_mps is not None:  # most drivers keep near the limit
                v0 = min(v0, self.cfg.speed_limit_mps * float(rng.uniform(0.95, 1.15)))
            # Faster drivers enter further left (lane use on German autobahns).
            weights = np.arange(1, n + 1, dtype=float) ** (1.0 + (v0 - 30.0) / 8.0)
            lane = int(rng.choice(np.arange(1, n + 1), p=weights / weights.sum()))
            p = dict(length=rng.uniform(3.9, 5.2), width=rng.uniform(1.75, 2.05), v0=v0,
                     T=rng.uniform(*self.cfg.car_time_gap_s),
                     amax=rng.uniform(*self.cfg.car_max_accel_mps2),
                     b=rng.uniform(1.5, 2.5), s0=2.0)
        p["truck"] = truck
        p["delay"] = int(min(round(rng.uniform(*self.cfg.reaction_time_s) / DT_S),
                             _DELAY_SLOTS - 1))
        return lane, p

    def _append(self, direction: int, lane: int, p: dict, s: float, v: float) -> None:
        W = self.cfg.lane_width_m
        uid = self.next_uid
        self.next_uid += 1
        vals_f = {k: 0.0 for k in self.FLOAT}
        vals_f.update(s=s, v=v, y=(lane - 0.5) * W, length=p["length"], width=p["width"],
                      v0=p["v0"], T=p["T"], amax=p["amax"], b=p["b"], s0=p["s0"],
                      cooldown=self.t + self.rng.uniform(2.0, 8.0), lock=-1e9,
                      sv_reserved=-1e9)
        vals_i = {k: 0 for k in self.INT}
        vals_i.update(uid=uid, dirn=direction, delay=p["delay"], plan_sv=-1, plan_idx=-1)
        for k in self.FLOAT:
            self.f[k] = np.append(self.f[k], vals_f[k])
        for k in self.INT:
            self.i[k] = np.append(self.i[k], vals_i[k])
        for k in self.BOOL:
            self.b[k] = np.append(self.b[k], p["truck"] if k == "truck" else False)
        self.abuf = np.vstack([self.abuf, np.zeros((1, _DELAY_SLOTS))])
        self.vehicle_attrs[uid] = (direction, p["length"], p["width"], p["truck"])

    def _spawn(self) -> None:
        cfg = self.cfg
        for d in (1, 2):
            while self.next_arrival[d] <= self.t:
                lane, p = self._draw_vehicle(d)
                self.pending[(d, lane)].append(p)
                self.next_arrival[d] += self._headway()
        f, i = self.f, self.i
        for (d, lane), queue in self.pending.items():
            if not queue:
                continue
            p = queue[0]
            in_lane = (i["dirn"] == d) & (np.floor(f["y"] / cfg.lane_width_m).astype(int) + 1
                                          == lane)
            v_ins = p["v0"]
            if in_lane.any():
                j = np.flatnonzero(in_lane)[np.argmin(f["s"][in_lane])]
                gap = f["s"][j] - f["length"][j] / 2 - p["length"] / 2
                v_ins = min(p["v0"], f["v"][j] + 2.0) if gap < 200 else p["v0"]
                need = p["s0"] + v_ins * p["T"] + max(v_ins - f["v"][j], 0) * 2.0
                if gap < need:
                    self.stats["spawn_blocked_s"] += 1
                    if len(queue) > 20:  # the lane is saturated: drop the oldest arrival
                        queue.pop(0)
                    continue
            queue.pop(0)
            self._append(d, lane, p, s=p["length"] / 2, v=v_ins)

    def _remove_exited(self) -> None:
        keep = self.f["s"] - self.f["length"] / 2 < self.cfg.road_length_m
        if keep.all():
            return
        gone = set(self.i["uid"][~keep].tolist())
        for k in self.FLOAT:
            self.f[k] = self.f[k][keep]
        for k in self.INT:
            self.i[k] = self.i[k][keep]
        for k in self.BOOL:
            self.b[k] = self.b[k][keep]
        self.abuf = self.abuf[keep]
        for c in self.cutins:
            if not c.aborted and not c.started_lateral and (c.sv_uid in gone or c.pv_uid in gone):
                c.aborted = "left the road"
        # plan_sv holds uids; nothing else stores row indices across steps.

    # ------------------------------------------------------------------ geometry helpers

    def _centre_lane(self, y_total: np.ndarray) -> np.ndarray:
        n = self.cfg.lanes_per_direction
        k = np.floor(y_total / self.cfg.lane_width_m).astype(np.int64) + 1
        return np.minimum(np.maximum(k, 1), n)

    @staticmethod
    def _sorted_entries(veh: np.ndarray, lane: np.ndarray, dirn: np.ndarray, s: np.ndarray):
        group = dirn[veh] * 16 + lane
        key = group * _KEY_SCALE + (s[veh] + _KEY_OFFSET)
        order = np.argsort(key, kind="stable")
        return key[order], veh[order]

    @staticmethod
    def _lookup(keys, vehs, group, s, ahead: bool, exclude=None) -> np.ndarray:
        """Nearest entry ahead (or behind) of position s in lane-group ``group``; -1 if none.

        ``exclude`` (row per query) skips the querying vehicle's own entry, which can sit on
        the other side of ``s`` once positions have advanced within the step.
        """
        q = group * _KEY_SCALE + (s + _KEY_OFFSET)
        if not len(keys):
            return np.full(len(q), -1)
        if ahead:
            p = np.searchsorted(keys, q, side="right")
        else:
            p = np.searchsorted(keys, q, side="left") - 1
        top = len(keys) - 1
        if exclude is not None:
            pc = np.minimum(np.maximum(p, 0), top)  # (np.clip is slow on small arrays)
            own = (p >= 0) & (p <= top) & (vehs[pc] == exclude)
            p = np.where(own, p + (1 if ahead else -1), p)
        pc = np.minimum(np.maximum(p, 0), top)
        valid = (p >= 0) & (p < len(keys)) & (np.floor(keys[pc] / _KEY_SCALE) == group)
        return np.where(valid, vehs[pc], -1)

    def _idm(self, idx: np.ndarray, leader: np.ndarray) -> np.ndarray:
        """Car-following acceleration of vehicles ``idx`` behind ``leader`` (-1: none)."""
        f = self.f
        has = leader >= 0
        lj = np.where(has, leader, 0)
        gap = f["s"][lj] - f["length"][lj] / 2 - f["s"][idx] - f["length"][idx] / 2
        v0, T = self._v0_T
        return eidm_accel(f["v"][idx], v0[idx], T[idx], f["amax"][idx], f["b"][idx],
                          f["s0"][idx], gap, f["v"][lj], f["a"][lj], has)

    def bottleneck_speed(self, t: float) -> float:
        """The bottleneck's speed cap at time t [m/s] (inf without a bottleneck)."""
        cfg = self.cfg
        if cfg.bottleneck_speed_mps is None:
            return math.inf
        wave = cfg.bottleneck_amplitude_mps * math.sin(2 * math.pi * t / cfg.bottleneck_period_s)
        return max(cfg.bottleneck_speed_mps + wave, 0.0)

    def _effective_v0_T(self) -> tuple[np.ndarray, np.ndarray]:
        """Desired speed and time gap per vehicle now (changed inside the bottleneck)."""
        f, cfg = self.f, self.cfg
        if cfg.bottleneck_speed_mps is None:
            return f["v0"], f["T"]
        start = cfg.upstream_m + cfg.observed_length_m + cfg.bottleneck_offset_m
        inside = f["s"] + f["length"] / 2 > start
        cap = max(self.bottleneck_speed(self.t), 0.05)  # v0 > 0 for the IDM
        v0 = np.where(inside, np.minimum(f["v0"], cap), f["v0"])
        T = np.where(inside, f["T"] * cfg.bottleneck_time_gap_factor, f["T"])
        return v0, T

    def _gap(self, idx, leader) -> np.ndarray:
        f = self.f
        lj = np.where(leader >= 0, leader, 0)
        g = f["s"][lj] - f["length"][lj] / 2 - f["s"][idx] - f["length"][idx] / 2
        return np.where(leader >= 0, g, np.inf)

    # ------------------------------------------------------------------ one step

    def step(self) -> None:
        cfg, f, i, b = self.cfg, self.f, self.i, self.b
        W, n_l = cfg.lane_width_m, cfg.lanes_per_direction
        n = len(f["s"])
        if n == 0:
            self.step_no += 1
            self.t += DT_S
            return
        idx = np.arange(n)
        self._v0_T = self._effective_v0_T()  # used by every _idm call of this step
        y_tot = f["y"] + f["wander"]
        kc = self._centre_lane(y_tot)
        half_w = f["width"] / 2
        sec = np.zeros(n, dtype=np.int64)
        sec = np.where((y_tot + half_w > kc * W + 0.3) & (kc < n_l), kc + 1, sec)
        sec = np.where((y_tot - half_w < (kc - 1) * W - 0.3) & (kc > 1), kc - 1, sec)
        dirn, s = i["dirn"], f["s"]
        # Perception: a vehicle is seen in a lane once its body is 0.3 m into it (UN R157's
        # cut-in start); reservations add the target lane of every lane change.
        has_sec = np.flatnonzero(sec > 0)
        cat = np.concatenate  # (np.r_ costs more than the work here)
        vis_k, vis_v = self._sorted_entries(cat((idx, has_sec)), cat((kc, sec[has_sec])),
                                            dirn, s)
        lc_idx = np.flatnonzero(b["lc"])
        # (one entry per vehicle and lane: the target lane only where not already present)
        lc_idx = lc_idx[(i["lc_to"][lc_idx] != kc[lc_idx]) & (i["lc_to"][lc_idx] != sec[lc_idx])]
        res_k, res_v = self._sorted_entries(cat((idx, has_sec, lc_idx)),
                                            cat((kc, sec[has_sec], i["lc_to"][lc_idx])), dirn, s)
        prim_k, prim_v = self._sorted_entries(idx, kc, dirn, s)

        group = dirn * 16
        lead = self._lookup(vis_k, vis_v, group + kc, s, ahead=True)
        a_idm = self._idm(idx, lead)
        other = np.where(b["lc"] & (i["lc_to"] != kc), i["lc_to"], sec)
        oi = np.flatnonzero(other > 0)
        lead_o = np.full(n, -1)
        if len(oi):
            lead_o[oi] = self._lookup(vis_k, vis_v, group[oi] + other[oi], s[oi], ahead=True)
            a_idm[oi] = np.minimum(a_idm[oi], self._idm(oi, lead_o[oi]))

        # Reaction delay via a ring buffer of past IDM commands.
        slot = self.step_no % _DELAY_SLOTS
        self.abuf[:, slot] = a_idm
        a_del = self.abuf[idx, (self.step_no - i["delay"]) % _DELAY_SLOTS]
        # Emergency reflex: braking > 4 m/s^2 needed now to avoid a collision.
        gap = np.minimum(self._gap(idx, lead), self._gap(idx, lead_o))
        lj = np.where(lead >= 0, lead, 0)
        closing = np.maximum(f["v"] - f["v"][lj], 0.0) * (lead >= 0)
        b_kin = closing ** 2 / (2 * np.maximum(gap - 1.0, 0.1))
        emergency = (b_kin > 4.0) | (gap < 2.0)
        a_des = np.where(emergency, np.minimum(a_del, a_idm), a_del)
        tau_n = 2.0
        f["noise"] += (-f["noise"] * DT_S / tau_n
                       + 0.15 * np.sqrt(2 * DT_S / tau_n) * self.rng.standard_normal(n))
        a_des = a_des + f["noise"] * (a_des > -2.0)
        a_new = f["a"] + (a_des - f["a"]) * (DT_S / 0.2)
        # Cut-in PVs follow their plan (no delay), never beyond what IDM allows now.
        pv = np.flatnonzero(b["plan"])
        if len(pv):
            a_new[pv] = self._plan_accel(pv, a_idm[pv])
        v_old = f["v"]
        v_new = np.maximum(v_old + a_new * DT_S, 0.0)
        a_new = (v_new - v_old) / DT_S
        s_new = s + (v_old + v_new) / 2 * DT_S
        # Hard guarantee of no overlap in the centre lane (should not trigger; counted).
        lead_p = self._lookup(prim_k, prim_v, group + kc, s, ahead=True)
        hp = lead_p >= 0
        lp = np.where(hp, lead_p, 0)
        s_lead_new = s[lp] + (f["v"][lp] + np.maximum(f["v"][lp] + f["a"][lp] * DT_S, 0)) / 2 * DT_S
        limit = s_lead_new - f["length"][lp] / 2 - f["length"] / 2 - 0.3
        clamp = hp & (s_new > limit)
        if clamp.any():
            self.stats["collision_clamps"] += int(clamp.sum())
            s_new = np.where(clamp, np.maximum(limit, s), s_new)
            v_new = np.where(clamp, np.minimum(v_new, f["v"][lp]), v_new)
        f["s"], f["v"], f["a"] = s_new, v_new, a_new

        self._lateral(kc, res_k, res_v)
        self._lane_change_decisions(kc, res_k, res_v)
        self._cutins(kc, res_k, res_v)
        # Lateral wander within the lane: a damped oscillator driven by white noise, so
        # that position, lateral speed and acceleration stay smooth (std ~0.1 m, 0.05 m/s).
        f["wander_v"] += (-f["wander_v"] / 1.0 - 0.25 * f["wander"]) * DT_S \
            + 0.05 * np.sqrt(2 * DT_S) * self.rng.standard_normal(n)
        f["wander"] += f["wander_v"] * DT_S
        self.step_no += 1
        self.t += DT_S

    def _plan_accel(self, pv: np.ndarray, a_idm: np.ndarray) -> np.ndarray:
        """Two-point guidance of each cut-in PV to its target THW and relative speed."""
        f, i, t = self.f, self.i, self.t
        uid_to_row = {int(u): r for r, u in enumerate(i["uid"])}
        out = np.empty(len(pv))
        for k, r in enumerate(pv):
            sv = uid_to_row.get(int(i["plan_sv"][r]))
            if sv is None:
                self._end_plan(r, "SV left")
                out[k] = a_idm[k]
                continue
            tau = f["plan_tcross"][r] - t
            g = f["s"][r] - f["length"][r] / 2 - f["s"][sv] - f["length"][sv] / 2
            rel = f["v"][r] - f["v"][sv]
            g_star = f["plan_thw"][r] * f["v"][sv]
            dv_star = f["plan_dv"][r]
            if tau > 0.4:
                u = 6 * (g_star - g - rel * tau) / tau ** 2 - 2 * (dv_star - rel) / tau
            else:
                u = 2.0 * (dv_star - rel)
            a_plan = float(np.clip(f["a"][sv] + u, -3.5, 2.5))
            if a_idm[k] < a_plan - 1.0 and not self.b["lc"][r]:
                # Its own leader blocks the plan before the lateral move: give up.
                self._end_plan(r, "blocked by the PV's leader")
                out[k] = a_idm[k]
                continue
            out[k] = min(a_plan, a_idm[k])
            if tau <= 0:
                self._end_plan(r, "")
        return out

    def _end_plan(self, r: int, reason: str) -> None:
        c = self.cutins[int(self.i["plan_idx"][r])]
        if reason and not c.started_lateral:
            c.aborted = reason
            self.stats["cutins_cancelled"] += 1
            self.cutin_due.insert(0, self.t)  # try again with another pair: keep the rate
        self.b["plan"][r] = False
        self.abuf[r, :] = self.f["a"][r]

    def _lateral(self, kc, res_k, res_v) -> None:
        cfg, f, i, b, t = self.cfg, self.f, self.i, self.b, self.t
        W = cfg.lane_width_m
        lc = np.flatnonzero(b["lc"])
        if len(lc) == 0:
            return
        # Nobody steers into the next lane while (nearly) standing: the lateral move pauses
        # below 1 m/s (else a queue in the target lane can close up beside the changer).
        f["lc_t0"][lc[f["v"][lc] < 1.0]] += DT_S
        self._hold_if_beside(lc, res_k, res_v)
        p = np.minimum(np.maximum((t - f["lc_t0"][lc]) / f["lc_T"][lc], 0.0), 1.0)
        f["y"][lc] = _hermite(f["lc_y0"][lc], f["lc_vy0"][lc], f["lc_y1"][lc], f["lc_T"][lc], p)
        done = lc[p >= 1.0]
        if len(done):
            b["lc"][done] = False
            # Drivers settle before changing again (keeps the lane-change share of vehicles
            # seen in a 420 m segment near highD's: ~5,600 lane changes for 110,000 vehicles).
            f["cooldown"][done] = t + self.rng.uniform(*cfg.lc_cooldown_s, len(done))
        # Ordinary changes: abort before committing if the follower in the target lane
        # would have a THW below the guarantee when the centre crosses the marking, or the
        # gap ahead closes. Reservations count: a car changing into the same lane from the
        # other side is a follower / leader too.
        chk = lc[(p < 1.0) & ~b["lc_committed"][lc] & ~b["lc_cutin"][lc]]
        if len(chk) == 0:
            return
        y_tot = f["y"][chk] + f["wander"][chk]
        to, fr = i["lc_to"][chk], i["lc_from"][chk]
        marking = np.minimum(to, fr) * W
        remaining = np.abs(marking - y_tot)
        commit = remaining < 0.8
        b["lc_committed"][chk[commit]] = True
        test = chk[~commit]
        if len(test) == 0:
            return
        grp = i["dirn"][test] * 16 + i["lc_to"][test]
        fol = self._lookup(res_k, res_v, grp, f["s"][test], ahead=False, exclude=test)
        lead = self._lookup(res_k, res_v, grp, f["s"][test], ahead=True, exclude=test)
        own_gap = self._gap(test, lead)
        has = fol >= 0
        fj = np.where(has, fol, 0)
        gap = f["s"][test] - f["length"][test] / 2 - f["s"][fj] - f["length"][fj] / 2
        t_cross = f["lc_t0"][test] + f["lc_T"][test] / 2
        t_to = np.maximum(t_cross - t, 0.0)
        v_f = np.maximum(f["v"][fj], 3.0)  # floor: a gap of metres at standstill
        pred = gap + (f["v"][test] - f["v"][fj]) * t_to
        bad = has & ((gap < 1.3 * v_f) | (pred < cfg.min_thw_at_crossing_s * v_f))
        bad |= own_gap < np.maximum(0.5 * f["v"][test], 5.0)
        for r in test[bad]:
            pr = float(np.clip((t - f["lc_t0"][r]) / f["lc_T"][r], 0, 1))
            vy = float(_hermite_rate(f["lc_y0"][r], f["lc_vy0"][r], f["lc_y1"][r],
                                     f["lc_T"][r], pr))
            f["lc_y0"][r], f["lc_vy0"][r] = f["y"][r], vy
            f["lc_y1"][r] = (i["lc_from"][r] - 0.5) * W
            f["lc_t0"][r], f["lc_T"][r] = t, 3.0
            i["lc_from"][r], i["lc_to"][r] = i["lc_to"][r], i["lc_from"][r]
            b["lc_committed"][r] = True  # returning; no further checks
            self.stats["lane_change_aborts"] += 1

    def _hold_if_beside(self, lc: np.ndarray, res_k, res_v) -> None:
        """Pause the lateral move of changers (cut-in PVs too) whose centre has not crossed
        yet while a vehicle in the target lane is beside them (bodies overlapping along the
        road, 1 m margin): a last guard against overlaps in slow, dense traffic."""
        f, i, W = self.f, self.i, self.cfg.lane_width_m
        r = lc
        if len(r) == 0:
            return
        to, fr = i["lc_to"][r], i["lc_from"][r]
        marking = np.minimum(to, fr) * W
        not_crossed = np.where(to > fr, f["y"][r] < marking, f["y"][r] > marking)
        r = r[not_crossed]
        if len(r) == 0:
            return
        grp = i["dirn"][r] * 16 + i["lc_to"][r]
        beside = np.zeros(len(r), dtype=bool)
        for ahead in (True, False):
            o = self._lookup(res_k, res_v, grp, f["s"][r], ahead=ahead, exclude=r)
            oj = np.where(o >= 0, o, 0)
            reach = (f["length"][r] + f["length"][oj]) / 2 + 1.0
            beside |= (o >= 0) & (np.abs(f["s"][oj] - f["s"][r]) < reach)
        f["lc_t0"][r[beside]] += DT_S

    def _lane_change_decisions(self, kc, res_k, res_v) -> None:
        cfg, f, i, b, t = self.cfg, self.f, self.i, self.b, self.t
        n = len(f["s"])
        n_l = cfg.lanes_per_direction
        # No discretionary changes in crawling traffic (below 5 m/s): a change begun there
        # and aborted could return into a gap that has closed meanwhile.
        elig = (~b["lc"] & ~b["plan"] & (f["cooldown"] <= t) & (f["lock"] <= t)
                & (f["s"] > 30.0) & (f["s"] < cfg.road_length_m - 150.0) & (f["v"] > 5.0))
        cand = np.flatnonzero(elig & (self.rng.random(n) < DT_S / 1.0))
        if len(cand) == 0:
            return
        s, grp = f["s"][cand], i["dirn"][cand] * 16
        k = kc[cand]
        a_cur = self._idm(cand, self._lookup(res_k, res_v, grp + k, s, True, exclude=cand))
        kl = np.minimum(k + 1, n_l)
        kr = np.maximum(k - 1, 1)
        lead_l = self._lookup(res_k, res_v, grp + kl, s, True, exclude=cand)
        lead_r = self._lookup(res_k, res_v, grp + kr, s, True, exclude=cand)
        a_l = self._idm(cand, lead_l)
        a_r = self._idm(cand, lead_r)
        truck = b["truck"][cand]
        want_l = (k < n_l) & (a_l - a_cur > np.where(truck, 0.8, cfg.lc_incentive_car_mps2)) \
            & (f["v0"][cand] - f["v"][cand] > 1.5) & (~truck | (k == 1))
        want_r = (k > 1) & (a_r > a_cur - 0.1) & (a_r > 0.0)
        target = np.where(want_l, kl, np.where(want_r, kr, 0))
        go = np.flatnonzero(target > 0)
        if len(go) == 0:
            return
        c, tk = cand[go], target[go]
        lead = np.where(want_l[go], lead_l[go], lead_r[go])
        fol = self._lookup(res_k, res_v, i["dirn"][c] * 16 + tk, f["s"][c], False, exclude=c)
        v = f["v"][c]
        T_lat = self.rng.uniform(*cfg.lc_duration_s, len(c))
        own_gap = self._gap(c, lead)
        ok = (own_gap >= np.maximum(1.0 * v, 10.0)) & (self._idm(c, lead) >= -1.5)
        hf = fol >= 0
        fj = np.where(hf, fol, 0)
        gap_f = f["s"][c] - f["length"][c] / 2 - f["s"][fj] - f["length"][fj] / 2
        v_f = np.maximum(f["v"][fj], 3.0)  # floor: a gap of metres at standstill
        # The follower's IDM response to the changer as its new leader.
        brake_f = self._idm(fj, c)
        pred = gap_f + (v - f["v"][fj]) * T_lat / 2
        ok &= ~hf | ((gap_f >= cfg.min_new_follower_thw_s * v_f)
                     & (brake_f >= -cfg.max_new_follower_brake_mps2)
                     & (pred >= cfg.min_thw_at_crossing_s * v_f)
                     & (f["sv_reserved"][fj] <= t))
        for r, kt, T in zip(c[ok], tk[ok], T_lat[ok], strict=True):
            self._start_lc(int(r), int(kc[r]), int(kt), float(T), cutin=False)
            self.stats["lane_changes"] += 1

    def _start_lc(self, r: int, k_from: int, k_to: int, T: float, cutin: bool) -> None:
        f, i, b, W = self.f, self.i, self.b, self.cfg.lane_width_m
        b["lc"][r], b["lc_committed"][r], b["lc_cutin"][r] = True, False, cutin
        i["lc_from"][r], i["lc_to"][r] = k_from, k_to
        f["lc_t0"][r], f["lc_T"][r] = self.t, T
        f["lc_y0"][r], f["lc_vy0"][r] = (k_from - 0.5) * W, 0.0
        f["lc_y1"][r] = (k_to - 0.5) * W
        f["y"][r] = (k_from - 0.5) * W

    # ------------------------------------------------------------------ cut-ins

    def _cutins(self, kc, res_k, res_v) -> None:
        cfg, f, i, b, t = self.cfg, self.f, self.i, self.b, self.t
        # Start the lateral move of planned PVs.
        for r in np.flatnonzero(b["plan"] & ~b["lc"]):
            if t >= f["plan_latstart"][r]:
                c = self.cutins[int(i["plan_idx"][r])]
                sv_rows = np.flatnonzero(i["uid"] == i["plan_sv"][r])
                if len(sv_rows) == 0:
                    self._end_plan(int(r), "SV left")
                    continue
                self._start_lc(int(r), int(kc[r]), int(kc[sv_rows[0]]), float(f["plan_latT"][r]),
                               cutin=True)
                c.started_lateral = True
                self.stats["cutins_started"] += 1
        if t < 0 or cfg.cutins_per_h <= 0:
            return
        # Jittered regular attempt times (so the count per recording is close to the rate,
        # unlike Poisson); each attempt retries for up to 60 s until a pair fits.
        while self.next_cutin_t <= t:
            self.cutin_due.append(self.next_cutin_t)
            self.next_cutin_t += 3600.0 / cfg.cutins_per_h * float(self.rng.uniform(0.5, 1.5))
        if not self.cutin_due or self.step_no % 5:
            return
        q = self.cutin_due[0]
        if t - q > 60.0 or t > cfg.duration_s - 8.0:
            self.cutin_due.pop(0)
            return
        self.stats["cutin_attempts"] += 1
        if self._try_inject(kc, res_k, res_v):
            self.cutin_due.pop(0)

    def _try_inject(self, kc, res_k, res_v) -> bool:
        cfg, f, i, b, t, rng = self.cfg, self.f, self.i, self.b, self.t, self.rng
        W, n_l = cfg.lane_width_m, cfg.lanes_per_direction
        x0, x1 = cfg.upstream_m, cfg.upstream_m + cfg.observed_length_m
        busy = b["lc"] | b["plan"] | (f["lock"] > t) | (f["sv_reserved"] > t)
        sv_ok = ~busy if cfg.cutin_sv_trucks else ~busy & ~b["truck"]
        sv_cand = np.flatnonzero(sv_ok & (f["s"] > x0 - 300) & (f["s"] < x1))
        rng.shuffle(sv_cand)
        for sv in sv_cand[:12]:
            v_sv, s_sv = f["v"][sv], f["s"][sv]
            if v_sv < cfg.cutin_min_speed_mps:
                continue
            lat_speed = rng.uniform(*cfg.cutin_lateral_speed_mps)
            T_lat = 1.5 * W / lat_speed  # cubic profile: peak lateral speed 1.5 W / T
            thw, dv = self._draw_thw_dv(sv)
            if thw is None:
                continue
            k_sv = int(kc[sv])
            lanes = [k for k in (k_sv - 1, k_sv + 1) if 1 <= k <= n_l]
            grp = i["dirn"][sv] * 16
            lead = self._lookup(res_k, res_v, np.array([grp + k_sv]), np.array([s_sv]), True,
                                exclude=np.array([sv]))[0]
            if lead >= 0:
                room = self._gap(np.array([sv]), np.array([lead]))[0]
                if room < thw * v_sv + 5.2 + max(12.0, 0.6 * v_sv):
                    continue
            for k_pv in rng.permutation(lanes):
                pv_c = np.flatnonzero(~busy & ~b["truck"] & (i["dirn"] == i["dirn"][sv])
                                      & (kc == k_pv) & (np.abs(f["s"] - s_sv) < 120.0))
                for pv in rng.permutation(pv_c):
                    plan = self._feasible(sv, pv, thw, dv, T_lat, x0, x1)
                    if plan is None:
                        continue
                    t_cross = plan
                    idx = len(self.cutins)
                    self.cutins.append(CutinPlan(int(i["uid"][sv]), int(i["uid"][pv]),
                                                 int(i["dirn"][sv]), thw, dv, lat_speed,
                                                 t_cross))
                    b["plan"][pv] = True
                    # The PV's driver goes for the gap: no desired-speed cap meanwhile.
                    f["v0"][pv] = max(f["v0"][pv], f["v"][pv] + 5.0, f["v"][sv] + dv + 5.0)
                    f["T"][pv] = min(f["T"][pv], 0.6)  # and accepts short gaps ahead
                    i["plan_sv"][pv], i["plan_idx"][pv] = i["uid"][sv], idx
                    f["plan_thw"][pv], f["plan_dv"][pv] = thw, dv
                    f["plan_tcross"][pv] = t_cross
                    f["plan_latstart"][pv] = t_cross - T_lat / 2
                    f["plan_latT"][pv] = T_lat
                    f["lock"][pv] = t_cross + 8.0
                    f["lock"][sv] = t_cross + 5.0
                    f["sv_reserved"][sv] = t_cross + 1.0
                    return True
        return False

    def _draw_thw_dv(self, sv: int) -> tuple[float | None, float]:
        """THW and relative speed at the crossing such that the SV must brake clearly.

        Rejection sampling: the SV's car-following response (the same model that drives
        it) to the PV at that state is a deceleration of at least 1.5 m/s^2, and the TTC is at least 2 s (a cut-in a
        competent driver can still handle; UN R157 treats shorter ones as unavoidable).
        """
        cfg, f, rng = self.cfg, self.f, self.rng
        v, v0, a, b = f["v"][sv], f["v0"][sv], f["amax"][sv], f["b"][sv]
        T, s0 = f["T"][sv], f["s0"][sv]
        for _ in range(30):
            thw = rng.uniform(*cfg.cutin_thw_s)
            dv = rng.uniform(*cfg.cutin_rel_speed_mps)
            gap = thw * v
            if dv < 0 and gap / -dv < 2.0:
                continue
            acc = float(eidm_accel(v, v0, T, a, b, s0, gap, v + dv, 0.0, True))
            if acc <= -1.5:
                return thw, dv
        return None, 0.0

    def _feasible(self, sv, pv, thw, dv, T_lat, x0, x1) -> float | None:
        """Crossing time of a feasible plan (bounded effort, SV observed), else None."""
        f, t = self.f, self.t
        v_sv, L_sv = f["v"][sv], f["length"][sv]
        g0 = f["s"][pv] - f["length"][pv] / 2 - f["s"][sv] - L_sv / 2
        r0 = f["v"][pv] - v_sv
        v_end = v_sv + dv
        if v_end > f["v0"][pv] + 4.0 or v_end < self.cfg.cutin_min_speed_mps:
            return None
        lead = self._pv_leader(pv)
        for T_prep in (2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0):
            tau = T_prep + T_lat / 2
            if lead >= 0:
                # The PV's current leader must stay clear of where the plan takes the PV.
                s_pv_end = f["s"][sv] + v_sv * tau + L_sv / 2 + thw * v_sv + f["length"][pv] / 2
                s_lead_end = f["s"][lead] + f["v"][lead] * tau - f["length"][lead] / 2
                if s_lead_end - s_pv_end - f["length"][pv] / 2 < max(0.6 * v_end, 8.0):
                    continue
            # SV inside the segment from 3 s before to 4.5 s after the crossing (the
            # guarantee is 2 s / 3 s; the margin absorbs speed changes meanwhile).
            s_cross = f["s"][sv] + v_sv * tau
            if s_cross - v_sv * 3.0 - L_sv / 2 < x0 + 3.0:
                continue
            if s_cross + v_sv * 4.5 + L_sv / 2 > x1 - 3.0:
                return None
            g_star = thw * v_sv
            dg, dr = g_star - g0 - r0 * tau, dv - r0
            c1 = 6 * dg / tau ** 2 - 2 * dr / tau
            c2 = (6 * dr * tau - 12 * dg) / tau ** 3
            if max(abs(c1), abs(c1 + c2 * tau)) <= 1.8:
                return t + tau
        return None

    def _pv_leader(self, pv: int) -> int:
        """Nearest vehicle ahead of ``pv`` whose centre is in the PV's lane (-1: none)."""
        f, i = self.f, self.i
        W = self.cfg.lane_width_m
        lane = np.floor((f["y"] + f["wander"]) / W)
        ahead = np.flatnonzero((i["dirn"] == i["dirn"][pv]) & (lane == lane[pv])
                               & (f["s"] > f["s"][pv]))
        return int(ahead[np.argmin(f["s"][ahead])]) if len(ahead) else -1

    # ------------------------------------------------------------------ running

    def run(self) -> TrafficLog:
        cfg = self.cfg
        n_frames = int(round(cfg.duration_s / DT_S))
        x0, x1 = cfg.upstream_m, cfg.upstream_m + cfg.observed_length_m
        cap = 1 << 16
        buf = {k: np.zeros(cap, dtype=np.int64 if k in ("frame", "uid") else float)
               for k in ("frame", "uid", "s", "y", "v", "a")}
        used = 0
        warm_steps = int(round(cfg.warmup_s / DT_S))
        for _ in range(warm_steps):
            self._spawn()
            self.step()
            self._remove_exited()
        for frame in range(1, n_frames + 1):
            # Sample the state at this frame, then advance.
            f = self.f
            inside = (f["s"] - f["length"] / 2 >= x0) & (f["s"] + f["length"] / 2 <= x1)
            rows = np.flatnonzero(inside)
            m = len(rows)
            if used + m > cap:
                cap = max(cap * 2, used + m)
                for k in buf:
                    buf[k] = np.resize(buf[k], cap)
            sl = slice(used, used + m)
            buf["frame"][sl] = frame
            buf["uid"][sl] = self.i["uid"][rows]
            buf["s"][sl] = f["s"][rows] - x0
            buf["y"][sl] = f["y"][rows] + f["wander"][rows]
            buf["v"][sl] = f["v"][rows]
            buf["a"][sl] = f["a"][rows]
            used += m
            self._spawn()
            self.step()
            self._remove_exited()
        uids = np.array(sorted(self.vehicle_attrs))
        attrs = np.array([self.vehicle_attrs[u] for u in uids], dtype=float).reshape(-1, 4)
        vehicles = {"uid": uids, "direction": attrs[:, 0].astype(np.int64),
                    "length": attrs[:, 1], "width": attrs[:, 2],
                    "is_truck": attrs[:, 3].astype(bool)}
        return TrafficLog(frame=buf["frame"][:used], uid=buf["uid"][:used], s_m=buf["s"][:used],
                          y_m=buf["y"][:used], v_mps=buf["v"][:used], a_mps2=buf["a"][:used],
                          vehicles=vehicles, cutins=self.cutins, stats=dict(self.stats))
