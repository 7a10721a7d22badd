"""Longitudinal dynamics of the subject vehicle (SV) and its forward sensor (no FMI here).

The actuator follows the acceleration command through a first-order lag
a_act' = (u - a_act) / tau (tau = 0.5 s as in MathWorks' ACC example), integrated exactly
over each step with the command held (zero-order hold), so the result does not depend on
the step size. Optional driving resistances (rolling, grade, aerodynamic drag) are
subtracted from the actuator acceleration; with them the speed is integrated with the
resistance held at its value at the start of the step (off by default). The speed never
goes negative: if it would cross zero within a step, the vehicle stops exactly there and
stays stopped while the actuator asks for deceleration.

The sensor returns the nearest vehicle ahead in the SV's lane, bumper to bumper
(docs/contracts.md): gap = x_other - len_other/2 - (x_sv + len_sv/2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import NamedTuple

G_MPS2 = 9.80665  # standard gravity
#: Sentinel for "no finite value" of TTC and THW (FMI Reals should stay finite) [s].
TIME_SENTINEL_S = 1.0e3
#: A recorded initial speed down to this much below 0 is standstill noise (real highD reads
#: down to about -0.09 m/s) and starts the plant at 0; the same bound as the other cores.
SPEED_TOLERANCE_MPS = 0.5


class Vehicle(NamedTuple):
    """A replayed vehicle as the sensor sees it."""

    x_m: float  # centre, along the direction of travel
    v_mps: float
    length_m: float
    in_lane: bool  # occupies the SV's lane


class Sensed(NamedTuple):
    """Nearest in-lane vehicle ahead; the *_s fields are TIME_SENTINEL_S when undefined."""

    has_target: bool
    gap_m: float  # bumper to bumper; sensor range when there is no target
    v_rel_mps: float  # v_target - v_sv (positive: the gap opens); 0 without target
    ttc_s: float  # gap / closing speed when closing, else TIME_SENTINEL_S
    thw_s: float  # gap / v_sv when v_sv > 0, else TIME_SENTINEL_S
    overlap: bool  # an in-lane vehicle ahead overlaps the SV (gap <= 0): a collision


@dataclass
class PlantParams:
    """Plant settings (SI units)."""

    tau_s: float = 0.5  # actuator lag [s] (MathWorks' ACC example)
    a_min_mps2: float = -9.0  # tyre limit on dry asphalt, about 0.92 g [m/s^2]
    a_max_mps2: float = 4.0  # traction/power limit of a passenger car [m/s^2]
    length_m: float = 4.6  # SV length [m] (typical passenger car, highD's mean car ~4.5 m)
    sensor_range_m: float = 200.0  # long-range radar range [m]
    rolling_coeff: float = 0.0  # rolling resistance coefficient c_r [-] (e.g. 0.01), 0 = off
    grade_rad: float = 0.0  # road grade, positive uphill [rad]
    drag_per_m: float = 0.0  # 0.5 rho c_d A / m [1/m] (e.g. 3e-4 for a car), 0 = off

    def validate(self) -> None:
        """Raise ValueError naming every field that is out of range."""
        problems = []
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                problems.append(f"{f.name}={value!r} is not a finite number")
        if not problems:
            if self.tau_s <= 0:
                problems.append(f"tau_s={self.tau_s!r} must be > 0")
            if not self.a_min_mps2 < 0 < self.a_max_mps2:
                problems.append(f"need a_min_mps2 < 0 < a_max_mps2, got {self.a_min_mps2!r}, "
                                f"{self.a_max_mps2!r}")
            if self.length_m <= 0:
                problems.append(f"length_m={self.length_m!r} must be > 0")
            if self.sensor_range_m <= 0:
                problems.append(f"sensor_range_m={self.sensor_range_m!r} must be > 0")
            if self.rolling_coeff < 0 or self.drag_per_m < 0:
                problems.append("rolling_coeff and drag_per_m must be >= 0")
            if abs(self.grade_rad) > 0.5:
                problems.append(f"grade_rad={self.grade_rad!r} must be within [-0.5, 0.5]")
        if problems:
            raise ValueError("invalid plant parameters: " + "; ".join(problems))


def sense(x_sv_m: float, v_sv_mps: float, length_sv_m: float, others: tuple[Vehicle, ...],
          sensor_range_m: float = 200.0) -> Sensed:
    """Nearest in-lane vehicle ahead of the SV (centre ahead of the SV's centre)."""
    front_sv = x_sv_m + 0.5 * length_sv_m
    best: Vehicle | None = None
    best_gap = math.inf
    for other in others:
        if not other.in_lane or other.x_m <= x_sv_m:
            continue
        gap = other.x_m - 0.5 * other.length_m - front_sv
        if gap < best_gap:
            best, best_gap = other, gap
    if best is None or best_gap > sensor_range_m:
        return Sensed(False, sensor_range_m, 0.0, TIME_SENTINEL_S, TIME_SENTINEL_S, False)
    v_rel = best.v_mps - v_sv_mps
    closing = -v_rel
    ttc = best_gap / closing if closing > 0 and best_gap > 0 else TIME_SENTINEL_S
    thw = best_gap / v_sv_mps if v_sv_mps > 0 and best_gap > 0 else TIME_SENTINEL_S
    if best_gap <= 0:
        ttc, thw = 0.0, 0.0
    return Sensed(True, best_gap, v_rel, min(ttc, TIME_SENTINEL_S), min(thw, TIME_SENTINEL_S),
                  best_gap <= 0)


def bumper_distance_m(x_sv_m: float, length_sv_m: float, x_other_m: float,
                      length_other_m: float) -> float:
    """Signed bumper-to-bumper distance to a vehicle ahead, whatever its lane (the study's d)."""
    return x_other_m - 0.5 * length_other_m - (x_sv_m + 0.5 * length_sv_m)


class Plant:
    """SV state (x, v, actuator acceleration) advanced by :meth:`step`."""

    def __init__(self, params: PlantParams | None = None, x0_m: float = 0.0,
                 v0_mps: float = 0.0, a0_mps2: float = 0.0):
        self.params = PlantParams() if params is None else params
        self.params.validate()
        for name, value in (("x0_m", x0_m), ("v0_mps", v0_mps), ("a0_mps2", a0_mps2)):
            if not math.isfinite(value):
                raise ValueError(f"plant initial state {name}={value!r} is not finite")
        if v0_mps < -SPEED_TOLERANCE_MPS:
            raise ValueError(f"plant initial state v0_mps={v0_mps!r} must be >= "
                             f"-{SPEED_TOLERANCE_MPS} (standstill noise; lower is impossible)")
        self.x_m = float(x0_m)
        self.v_mps = max(float(v0_mps), 0.0)
        self.a_act_mps2 = float(a0_mps2)  # actuator (lag) state
        self.a_mps2 = float(a0_mps2)  # vehicle acceleration (actuator minus resistances)
        self.collided = False  # latched by step(): an in-lane vehicle ahead overlapped the SV
        self._decay_of: tuple[float, float] | None = None  # (dt, tau) of _decay
        self._decay = 1.0

    def get_state(self) -> dict[str, float]:
        """Everything :meth:`step` depends on besides its arguments."""
        return {"x_m": self.x_m, "v_mps": self.v_mps, "a_act_mps2": self.a_act_mps2,
                "a_mps2": self.a_mps2, "collided": self.collided}

    def set_state(self, state: dict[str, float]) -> None:
        """Restore what :meth:`get_state` returned."""
        self.x_m = float(state["x_m"])
        self.v_mps = float(state["v_mps"])
        self.a_act_mps2 = float(state["a_act_mps2"])
        self.a_mps2 = float(state["a_mps2"])
        self.collided = bool(state["collided"])

    def resistance_mps2(self, v_mps: float) -> float:
        """Deceleration by rolling resistance, grade and drag at speed v [m/s^2]."""
        p = self.params
        if p.rolling_coeff == 0.0 and p.grade_rad == 0.0 and p.drag_per_m == 0.0:
            return 0.0
        rolling = p.rolling_coeff * G_MPS2 * math.cos(p.grade_rad) if v_mps > 0 else 0.0
        return rolling + G_MPS2 * math.sin(p.grade_rad) + p.drag_per_m * v_mps * v_mps

    def step(self, a_cmd_mps2: float, dt_s: float, leader: Vehicle | tuple | None = None,
             pv: Vehicle | tuple | None = None) -> Sensed:
        """Advance by ``dt_s`` with the command held.

        ``leader`` / ``pv``: the replayed vehicles at the start of the step (the same
        instant as the SV's current state); an overlap with an in-lane one ahead latches
        :attr:`collided`. Returns the sensor reading at the start of the step.
        """
        sensed = self.sense(leader, pv)
        if sensed.overlap:
            self.collided = True
        self.advance(a_cmd_mps2, dt_s)
        return sensed

    def advance(self, a_cmd_mps2: float, dt_s: float) -> None:
        """:meth:`step` without the sensor and its contact latch (for a caller that has
        just sensed the same vehicles)."""
        if not math.isfinite(a_cmd_mps2):
            raise ValueError(f"plant input a_cmd_mps2={a_cmd_mps2!r} is not finite")
        if not (math.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f"plant step size dt_s={dt_s!r} must be a positive number")
        p = self.params
        u = min(max(a_cmd_mps2, p.a_min_mps2), p.a_max_mps2)  # actuator saturation
        tau = p.tau_s
        if self._decay_of != (dt_s, tau):  # the same step and lag every time: exp once
            self._decay_of, self._decay = (dt_s, tau), math.exp(-dt_s / tau)
        decay = self._decay
        a0 = self.a_act_mps2 - u  # deviation of the actuator from the command
        a_res = self.resistance_mps2(self.v_mps)
        # exact solution of a' = (u - a)/tau, v' = a - a_res, x' = v over [0, dt]
        dv = (u - a_res) * dt_s + a0 * tau * (1.0 - decay)
        dx = self.v_mps * dt_s + 0.5 * (u - a_res) * dt_s**2 \
            + a0 * tau * (dt_s - tau * (1.0 - decay))
        a_act_end = u + a0 * decay
        if self.v_mps + dv < 0.0:
            t_stop = self._stop_time_s(u - a_res, a0, dt_s)
            d_stop = math.exp(-t_stop / tau)
            dx = self.v_mps * t_stop + 0.5 * (u - a_res) * t_stop**2 \
                + a0 * tau * (t_stop - tau * (1.0 - d_stop))
            self.x_m += max(dx, 0.0)
            self.v_mps = 0.0
        else:
            self.x_m += dx
            self.v_mps += dv
        self.a_act_mps2 = a_act_end
        a_vehicle = a_act_end - self.resistance_mps2(self.v_mps)
        if self.v_mps == 0.0 and a_vehicle < 0.0:
            a_vehicle = 0.0  # standing still: the brakes hold, no backwards motion
        self.a_mps2 = a_vehicle

    def _stop_time_s(self, u_net: float, a0: float, dt_s: float) -> float:
        """Time in [0, dt] at which v(t) = v + u_net t + a0 tau (1 - e^{-t/tau}) reaches 0."""
        tau = self.params.tau_s
        lo, hi = 0.0, dt_s
        for _ in range(60):  # bisection: v(0) >= 0 > v(dt)
            mid = 0.5 * (lo + hi)
            v_mid = self.v_mps + u_net * mid + a0 * tau * (1.0 - math.exp(-mid / tau))
            if v_mid > 0.0:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    def sense(self, leader: Vehicle | tuple | None = None,
              pv: Vehicle | tuple | None = None) -> Sensed:
        """Sensor reading for the current state and the given vehicles (changes nothing)."""
        others = []
        if leader is not None:
            others.append(_checked("leader", leader))
        if pv is not None:
            others.append(_checked("pv", pv))
        return sense(self.x_m, self.v_mps, self.params.length_m, others,
                     self.params.sensor_range_m)


def _checked(label: str, o: Vehicle | tuple) -> Vehicle:
    """``o`` as a Vehicle; a value that is not finite, or a length <= 0, raises naming it."""
    if type(o) is not Vehicle:
        o = Vehicle(*o)
    if not (math.isfinite(o.x_m) and math.isfinite(o.v_mps) and math.isfinite(o.length_m)):
        for name, value in zip(("x_m", "v_mps", "length_m"), o[:3], strict=True):
            if not math.isfinite(value):
                raise ValueError(f"plant input {label}_{name}={value!r} is not finite")
    if o.length_m <= 0:
        raise ValueError(f"plant input {label}_length_m={o.length_m!r} must be > 0")
    return o
