"""The scenario-side component of an OpenSCENARIO run: the storyboard's world, stepped by the
master like an FMU, seen through the one sensor rule every scenario source shares.

Each communication step the master hands over the ego's state at t_k (the plant's distance
driven along its lane, speed, acceleration); :meth:`Traffic.step` evaluates the storyboard
at t_k against it, moves the other entities to t_(k+1) and returns what the plant's two
vehicle slots see there (the same columns a highD-derived scenario replays):

- every entity's body is measured in the ego's lane frame (``StoryboardRun.lane_frame``):
  its centre ``ds`` ahead of the ego's centre along the ego's lane, its lateral offset
  ``dt`` from the lane's centre line, its extents along and across the lane from its
  heading relative to the lane;
- its **intrusion** into the ego's lane is how far its body reaches across the lane's edge
  (negative: the distance to the edge; capped at the lane's width);
- it becomes a **target** (``in_lane``) :data:`PERCEPTION_DELAY_S` after its intrusion first
  reaches :data:`ACQUIRE_INTRUSION_M` -- the rule of ``mil run`` for highD cut-ins, UN R157's
  0.3 m -- or at once when it is already there at t = 0, and stops being one when its body
  leaves the lane; any kind of object counts (vehicles, stationary objects, pedestrians);
- the plant's ``pv`` slot holds the nearest target ahead, its ``leader`` slot the next one;
  without a target, ``pv`` is the object ahead that intrudes furthest (the predictor still
  sees the vehicle that may cut in) with ``in_lane`` 0;
- an object the Ego's front has reached whose body is laterally clear of the Ego's (a
  partially blocking one the Ego passes) is beside, not ahead: the plant's contact check is
  then the bodies' overlap.

Positions are the plant's: the ego's body centre along its lane, ``x_m`` = the start's
``x0_m`` + the distance driven.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mil.scenario.model import ACQUIRE_INTRUSION_M, PERCEPTION_DELAY_S

#: The columns :meth:`Traffic.step` fills, in order (the highD replay's names, plus the
#: slots' lengths, which change when another entity takes a slot).
COLUMNS = ("leader_x_m", "leader_v_mps", "leader_in_lane", "leader_length_m",
           "pv_x_m", "pv_v_mps", "pv_in_lane", "pv_acquired", "pv_length_m",
           "pv_intrusion_m", "threat_movement_m", "lead_accel_mps2")
_COL = {name: i for i, name in enumerate(COLUMNS)}
#: The references a system file may bind to a live column.
REFS = {**{f"scenario.{c}": c for c in COLUMNS},
        "scenario.vehicles.pv.length_m": "pv_length_m",
        "scenario.vehicles.leader.length_m": "leader_length_m"}
#: Per-entity trace columns (docs/openscenario.md: the trace CSV).
ENTITY_FIELDS = ("s_m", "t_m", "speed_mps", "lane_id")
SENSOR_RANGE_M = 200.0  # the plant's default sensor range: farther objects are not seen
_FAR_M = 1000.0  # where an empty slot parks its placeholder, beyond the sensor range


@dataclass
class _Seen:
    """What the sensor rule keeps per entity between steps."""

    reached_at_k: int | None = None  # step at which the intrusion first reached 0.3 m
    target: bool = False
    start_intrusion_m: float | None = None  # for the reference driver's lateral movement
    # the body's heading relative to the ego's lane and what it gives (see _turned)
    rel: float = math.nan
    turned: tuple[float, float, float] = (0.0, 0.0, 0.0)


class Traffic:
    """One run's world: a fresh :class:`~mil.openscenario.StoryboardRun` and the sensor.

    ``xosc``: the loaded :class:`~mil.openscenario.XoscScenario`; ``x0_m``: the ego's centre
    at t = 0 in the plant's frame; ``step_s``: the communication step; ``entity_trace``:
    keep every entity's state for :meth:`entity_outputs` (a reference driver needs none).
    """

    def __init__(self, xosc, x0_m: float, step_s: float, n_steps: int,
                 entity_trace: bool = True):
        self.xosc, self.x0_m, self.h = xosc, float(x0_m), float(step_s)
        self.run = xosc.new_run(step_s=step_s)
        self.ego = xosc.ego
        self.others = [n for n in xosc.entities if n != self.ego]
        self.info = xosc.entities
        ego = self.info[self.ego]
        self.ego_len, self.ego_half_w = float(ego.length_m), 0.5 * float(ego.width_m)
        self.ego_dt = self.run.lane_frame(self.ego)[1]  # the Ego keeps its lateral offset
        self.delay_steps = math.ceil(PERCEPTION_DELAY_S / self.h - 1e-9)
        self.seen = {n: _Seen() for n in self.others}
        self.k = 0
        self.n_rows = n_steps + 1
        # the sensor's rows and every entity's ENTITY_FIELDS each step (flat), as Python
        # lists: arrays only after the run
        self._rows: list[list[float]] = []
        self._trace: list[float] = []
        self._traced = [self.run.ents[n] for n in xosc.entities] if entity_trace else []
        self._ego_ent = self.run.ents[self.ego]
        self._sensed = [(n, self.run.ents[n], self.seen[n], self.info[n]) for n in self.others]
        self._last = {"pv": (self.x0_m + _FAR_M, 0.0, 4.5), "leader": (self.x0_m + _FAR_M,
                                                                       0.0, 4.5)}
        self._observe(0)

    @property
    def done(self) -> bool:
        """The storyboard's StopTrigger fired."""
        return bool(self.run.done)

    @property
    def row(self) -> list[float]:
        """The sensor's latest reading: one row of :data:`COLUMNS`."""
        return self._rows[-1]

    def step(self, ego_x_m: float, ego_v_mps: float, ego_a_mps2: float = 0.0) -> list[float]:
        """Storyboard at t_k with the ego at ``ego_x_m`` (plant frame), then the world and
        its sensor reading at t_(k+1): one row of :data:`COLUMNS`."""
        self.run.step(ego_x_m - self.x0_m, ego_v_mps, ego_a_mps2)
        self.k += 1
        # the engine's states are at t_(k+1), the ego's extrapolated over the step as the
        # engine does it (StoryboardRun._predict_ego); the lane frame measures from there
        h = self.h
        self._observe(self.k, ego_x_m + ego_v_mps * h + 0.5 * ego_a_mps2 * h * h)
        return self._rows[-1]

    # --- the sensor rule -----------------------------------------------------------------

    def _observe(self, k: int, ego_x_m: float | None = None) -> None:
        """The sensor at t_k: every entity at t_k (the ego extrapolated from t_(k-1) with
        its speed and acceleration, at ``ego_x_m`` in the plant's frame)."""
        run, road = self.run, self.xosc.road
        if k < self.n_rows:
            trace = self._trace
            for e in self._traced:
                trace += (e.s, e.t, e.v, e.lane_id)
        ego_x = self.x0_m if ego_x_m is None else ego_x_m
        ego_road_heading = road.heading(self._ego_ent.s)
        ahead = []  # (gap_m, name, x_m, v_mps, length_m, intrusion_m, target)
        threat = 0.0
        # the engine's own entities: no world coordinates needed here
        for name, e, seen, info in self._sensed:
            ds, dt, half_lane = run.lane_frame_of(e)
            rel = road.heading(e.s) + e.h - ego_road_heading
            if rel != seen.rel:
                seen.rel, seen.turned = rel, self._turned(info, rel)
            half_long, half_lat, cos_rel = seen.turned
            intrusion = min(2.0 * half_lane, half_lane + half_lat - abs(dt))
            self._acquire(k, seen, intrusion)
            if ds <= 0.0:  # beside or behind the ego: not a target, not a cut-in ahead
                continue
            gap = ds - half_long - 0.5 * self.ego_len
            if gap > SENSOR_RANGE_M:
                continue
            # reached, and the bodies clear of each other across the lane
            if gap <= 0.0 and abs(dt - self.ego_dt) >= half_lat + self.ego_half_w:
                continue  # alongside, bodies clear of each other: passing, not a contact
            if seen.start_intrusion_m is None:
                seen.start_intrusion_m = intrusion
            if not seen.target and intrusion > -2.0 * half_lane:  # up to the next lane
                threat = max(threat, intrusion - seen.start_intrusion_m)
            v_along = e.v * cos_rel
            ahead.append((gap, name, ego_x + ds, v_along, 2.0 * half_long, intrusion,
                          seen.target, e.a))
        targets = [a for a in ahead if a[6]]
        if targets:
            targets.sort()
            pv, leader = targets[0], (targets[1] if len(targets) > 1 else None)
        else:  # no target: the object ahead that intrudes furthest, if any
            pv = max(ahead, key=lambda a: (a[5], -a[0])) if ahead else None
            leader = None
        lx, lv, l_in, l_len = self._slot("leader", leader)
        px, pv_v, p_in, p_len = self._slot("pv", pv)
        # in COLUMNS' order; pv_acquired is pv_in_lane
        self._rows.append([lx, lv, l_in, l_len, px, pv_v, p_in, p_in, p_len,
                           pv[5] if pv is not None else -10.0, threat,
                           targets[0][7] if targets else 0.0])

    @staticmethod
    def _turned(info, rel: float) -> tuple[float, float, float]:
        """(half the body's extent along the ego's lane, across it, cos rel) for a body at
        heading ``rel`` relative to the lane (the same for +0.0 and -0.0)."""
        c, s = abs(math.cos(rel)), abs(math.sin(rel))
        return (0.5 * (info.length_m * c + info.width_m * s),
                0.5 * (info.length_m * s + info.width_m * c), math.cos(rel))

    def _acquire(self, k: int, seen: _Seen, intrusion_m: float) -> None:
        if intrusion_m <= 0.0:  # the body left the lane: no target any more
            seen.reached_at_k, seen.target = None, False
            return
        if seen.reached_at_k is None and intrusion_m >= ACQUIRE_INTRUSION_M:
            # already in the lane at the start: a target at once, as a recorded leader
            seen.reached_at_k = k - self.delay_steps if k == 0 else k
        if seen.reached_at_k is not None and k - seen.reached_at_k >= self.delay_steps:
            seen.target = True

    def _slot(self, slot: str, obj) -> tuple[float, float, float, float]:
        """(x, v, in_lane, length) of a plant slot holding ``obj``."""
        if obj is None:  # an empty slot: the last vehicle's values, out of the lane
            x, v, length = self._last[slot]
            return x, v, 0.0, length
        _, _, x, v, length, _, target, _ = obj
        self._last[slot] = (x, v, length)
        return x, v, 1.0 if target else 0.0, length

    def settled(self, ego_v_mps: float) -> bool:
        """With the ego going on at the constant speed ``ego_v_mps``, every later row is the
        latest one: the storyboard is frozen (StoryboardRun.frozen) on a straight road of
        uniform lanes and every other entity is more than a metre behind the ego (rounding
        over a run is far below that) and not faster, so it stays behind, unseen."""
        run = self.run
        if not (run.road.straight and run.road.uniform) or not run.frozen():
            return False
        return all(run.lane_frame_of(e)[0] < -1.0 and e.v <= ego_v_mps
                   for _, e, _, _ in self._sensed)

    # --- after the run -------------------------------------------------------------------

    def columns(self, rows: int) -> dict[str, np.ndarray]:
        """Every live column for the first ``rows`` steps."""
        table = np.zeros((self.n_rows, len(COLUMNS)))  # rows never observed: 0
        table[:len(self._rows)] = self._rows[:self.n_rows]
        return {name: table[:rows, i].copy() for i, name in enumerate(COLUMNS)}

    def entity_outputs(self, rows: int) -> dict[str, np.ndarray]:
        """Per entity its road position, speed and lane: ``traffic.<entity>.<field>``."""
        names = list(self.info)
        trace = np.array(self._trace, dtype=float).reshape(-1, len(names), len(ENTITY_FIELDS))
        entity_rows = {}
        for j, name in enumerate(names):
            arr = np.full((self.n_rows, len(ENTITY_FIELDS)), np.nan)
            arr[:len(trace)] = trace[:, j]
            entity_rows[name] = arr
        ego = entity_rows[self.ego]
        last = rows - 1
        if last > 0 and np.isnan(ego[last, 0]):  # the plant's last step: the engine never saw it
            ego[last] = ego[last - 1]
            ego[last, 0] += ego[last - 1, 2] * self.h
        return {f"traffic.{name}.{fld}": arr[:rows, j].copy()
                for name, arr in entity_rows.items()
                for j, fld in enumerate(ENTITY_FIELDS)}
