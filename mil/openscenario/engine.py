"""Plays a loaded scenario's storyboard step by step around an externally driven ego.

One :meth:`StoryboardRun.step` is one frame of the reference player (esmini 3.6, fixed
step): the ego's state at the current time is set from the caller, every trigger is
evaluated against the states at the current time, storyboard elements start and end,
then every other entity moves by one step. Changes of element state are seen by the
conditions of the next frame (a StoryboardElementStateCondition on ``endTransition`` is
true in the frame after the action ended).
"""
from __future__ import annotations

import math

from mil.errors import InputError
from mil.openscenario import model as m
from mil.openscenario.conditions import ConditionRun, gaps
from mil.openscenario.entity import Ent, EntityState
from mil.openscenario.motion import RUNNERS, lane_shift

_POSITION_TAGS = {m.LanePos: "LanePosition", m.RelLanePos: "RelativeLanePosition",
                  m.WorldPos: "WorldPosition"}
_ACTION_TAGS = {m.Speed: "SpeedAction", m.SpeedProfile: "SpeedProfileAction",
                m.LaneChange: "LaneChangeAction",
                m.LaneOffset: "LaneOffsetAction", m.Trajectory: "FollowTrajectoryAction"}


class _Element:
    __slots__ = ("name", "kind", "data", "state", "count", "children", "parent", "transition",
                 "trans_frame")

    def __init__(self, name: str, kind: str, data, parent):
        self.name, self.kind, self.data, self.parent = name, kind, data, parent
        self.state, self.count, self.children = "standby", 0, []
        self.transition, self.trans_frame = "", -1


class StoryboardRun:
    """A fresh world at t = 0 after Init (see the module docstring)."""

    def __init__(self, sc, step_s: float = 0.04):
        if not step_s > 0:
            raise InputError(f"step_s must be > 0, got {step_s}", field="step_s")
        self.sc, self.road, self.dt = sc, sc.road, float(step_s)
        self.t_s, self.frame, self.done = 0.0, 0, False
        self.ents = {n: Ent(n, info, n == sc.ego) for n, info in sc.entities.items()}
        self.ego = self.ents[sc.ego]
        self.movers = [e for e in self.ents.values() if not e.is_ego]
        self.ego_travelled = 0.0
        self.ego_controller_active = False
        self.ignored_ego_actions: list[str] = []
        self.elements: dict[str, _Element] = {}
        self.acts: list[_Element] = []
        self._build()
        self.stop = ConditionRun.trigger(sc.storyboard.stop)
        self._find_dead()
        for name, actions in sc.storyboard.init:
            for act in actions:
                self._init_action(self.ents[name], act)
        self.ego_lane = self.ego.lane_id
        self.ego_offset = self.ego.t - self.road.lane_centre_t(self.ego.s, self.ego_lane)
        # a straight road of uniform lanes: the ego lane's centre and half width are the same
        # everywhere and the curvature 0 (lane_frame's factor 1 - t k is exactly 1)
        self._flat_lane = (self.road.lane_centre_t(0.0, self.ego_lane),
                           0.5 * self.road.lane_width(0.0, self.ego_lane)) \
            if self.road.uniform and self.road.straight else None
        self._ego_s, self._ego_odo = self.ego.s, 0.0
        self.ego_start = self.state_of(self.ego)

    # -------------------------------------------------------------- setup
    def _build(self) -> None:
        for story in self.sc.storyboard.stories:
            st = self._el(story.name, "story", story, None)
            for act in story.acts:
                a = self._el(act.name, "act", act, st)
                a.data = (act, ConditionRun.trigger(act.start), ConditionRun.trigger(act.stop))
                self.acts.append(a)
                for g in act.groups:
                    ge = self._el(g.name, "maneuverGroup", g, a)
                    for man in g.maneuvers:
                        me = self._el(man.name, "maneuver", man, ge)
                        for ev in man.events:
                            ee = self._el(ev.name, "event", (ev, ConditionRun.trigger(ev.start)), me)
                            for ac in ev.actions:
                                self._el(ac.name, "action", ac, ee)

    def _find_dead(self) -> None:
        """Mark the triggers that can never fire (TriggerRun.never): an event starts only
        when its trigger fires, so the event of such a trigger and its actions stay in
        standby, which in turn can make state conditions on them never true."""
        events = [e for e in self.elements.values() if e.kind == "event"]
        dead: set[_Element] = set()
        grew = True
        while grew:
            grew = False
            for ev in events:
                trig = ev.data[1]
                if ev not in dead and trig is not None and trig.never(self, dead):
                    dead.add(ev)
                    dead.update(ev.children)
                    grew = True
        triggers = [ev.data[1] for ev in events] + [self.stop] + \
            [t for a in self.acts for t in a.data[1:]]
        for trig in triggers:
            if trig is not None:
                trig.dead = trig.never(self, dead)

    def _el(self, name: str, kind: str, data, parent) -> _Element:
        e = _Element(name, kind, data, parent)
        self.elements[name] = e
        if parent is not None:
            parent.children.append(e)
        return e

    def resolve(self, pos: m.Position, ent: Ent) -> tuple[float, float, float | None]:
        """(s, t, heading relative to the road or None) of a position."""
        return self.resolve_lane(pos)[:3]

    def resolve_lane(self, pos: m.Position) -> tuple[float, float, float | None, int]:
        """(s, t, heading relative to the road or None, lane id) of a position; a lane the
        road does not have there is an error naming the position's line."""
        try:
            return self._resolve_lane(pos)
        except InputError as exc:
            tag = _POSITION_TAGS[type(pos)]
            raise InputError(f"<{tag}> at line {pos.line}: {exc.message}",
                             file=str(self.sc.path), field=tag) from None

    def _resolve_lane(self, pos: m.Position) -> tuple[float, float, float | None, int]:
        road = self.road
        if isinstance(pos, m.LanePos):
            return (pos.s, road.lane_centre_t(pos.s, pos.lane_id) + pos.offset, pos.h,
                    pos.lane_id)
        if isinstance(pos, m.RelLanePos):
            ref = self.ents[pos.ref]
            lane = lane_shift(ref.lane_id, pos.d_lane)
            s = ref.s + pos.ds
            return s, road.lane_centre_t(s, lane) + pos.offset, pos.h, lane
        s, t = road.st(pos.x, pos.y)
        return (s, t, None if pos.h is None else pos.h - road.heading(s), road.lane_at(s, t))

    def _init_action(self, ent: Ent, act: m.PrivateAct) -> None:
        if isinstance(act, m.Teleport):
            ent.s, ent.t, h, ent.lane_id = self.resolve_lane(act.pos)
            ent.h = h or 0.0
        elif isinstance(act, m.LongDistance):
            self._place(ent, act)
        elif isinstance(act, m.ActivateController):
            if ent.is_ego:
                self.ego_controller_active = True
        else:
            runner = self._runner(act, ent)
            if not runner.step(self, ent, 0.0):
                raise InputError(f"the Init action at line {act.line} does not complete at once "
                                 "(mil plays Init actions with step dynamics only)",
                                 file=str(self.sc.path), field=type(act).__name__)
            ent.a = 0.0

    def _place(self, ent: Ent, act: m.LongDistance) -> None:
        """LongitudinalDistanceAction without constraints: put ``ent`` at the distance."""
        ref = self.ents[act.ref]
        # esmini: a time gap is the actor's own speed times the gap; the actor takes the
        # reference entity's speed
        d = act.distance if act.distance is not None else act.time_gap * ent.v
        ent.v = ref.v
        sign = 1.0 if act.leading else -1.0
        if act.freespace:
            rc, ec = ref.centre()[0] - ref.s, ent.centre()[0] - ent.s
            d_centre = d + ref.half_extent_s() + ent.half_extent_s()
            ent.s = ref.s + rc + sign * d_centre - ec
        else:
            ent.s = ref.s + sign * d

    # -------------------------------------------------------------- stepping
    def step(self, ego_travelled_m: float, ego_speed_mps: float, ego_accel_mps2: float = 0.0) -> None:
        """One frame; see the module docstring."""
        if self.done:
            return
        self._set_ego(ego_travelled_m, ego_speed_mps, ego_accel_mps2)
        if self.stop is not None and self.stop.value(self):
            self.done = True
            return
        self._triggers()
        self._move()
        self._predict_ego()
        self.frame += 1
        self.t_s = self.frame * self.dt

    def _set_ego(self, travelled: float, v: float, a: float) -> None:
        e = self.ego
        d = travelled - self.ego_travelled
        e.s = self._ego_s = self._along_lane(self._ego_s, d)
        if not self.road.uniform:
            e.t = self.road.lane_centre_t(e.s, self.ego_lane) + self.ego_offset
        e.odo = self._ego_odo = self._ego_odo + abs(d)
        self.ego_travelled = travelled
        e.v, e.a = v, a

    def _along_lane(self, s: float, d: float) -> float:
        """``s`` after ``d`` metres along the ego's lane: ds = d / (1 - t kappa), with the
        curvature at the midpoint."""
        if not d:
            return s
        k = self.road.curvature(s + 0.5 * d)
        return s + d / (1.0 - self.ego.t * k) if k else s + d

    def _predict_ego(self) -> None:
        """Between two steps the ego is extrapolated with its speed and acceleration, so
        that :meth:`states` is at ``t_s``; the next :meth:`step` replaces it."""
        e, dt = self.ego, self.dt
        d = e.v * dt + 0.5 * e.a * dt * dt
        e.s = self._along_lane(self._ego_s, d)
        if not self.road.uniform:
            e.t = self.road.lane_centre_t(e.s, self.ego_lane) + self.ego_offset
        e.odo = self._ego_odo + abs(d)

    def _mark(self, el: _Element, state: str, transition: str) -> None:
        el.state, el.transition, el.trans_frame = state, transition, self.frame

    def _triggers(self) -> None:
        for act in self.acts:
            data, start, stop = act.data
            if act.state == "standby" and (start is None or start.value(self)):
                self._start_act(act)
            elif act.state == "running" and stop is not None and stop.value(self):
                self._end(act, "stopTransition")
        for act in self.acts:
            if act.state != "running":
                continue
            for g in act.children:
                for man in g.children:
                    if man.state != "running":
                        continue
                    for ev in man.children:
                        if ev.state == "standby":
                            trig = ev.data[1]
                            if trig is None or trig.value(self):
                                self._start_event(ev, man)

    def _start_act(self, act: _Element) -> None:
        self._mark(act, "running", "startTransition")
        if act.parent.state == "standby":
            self._mark(act.parent, "running", "startTransition")
        for g in act.children:
            self._start_group(g)

    def _start_group(self, g: _Element) -> None:
        g.count += 1
        self._mark(g, "running", "startTransition")
        for man in g.children:
            self._mark(man, "running", "startTransition")
            for ev in man.children:
                ev.state, ev.count = "standby", 0
                for a in ev.children:
                    a.state = "standby"

    def _start_event(self, ev: _Element, man: _Element) -> None:
        event: m.EventEl = ev.data[0]
        running = [o for o in man.children if o is not ev and o.state == "running"]
        if running and event.priority == "skip":
            return
        if event.priority == "override":
            for o in running:
                self._end(o, "stopTransition")
        ev.count += 1
        self._mark(ev, "running", "startTransition")
        actors = ev.parent.parent.data.actors
        for a in ev.children:
            self._mark(a, "running", "startTransition")
            self._start_action(a, actors)

    def _start_action(self, a: _Element, actors: tuple[str, ...]) -> None:
        act = a.data.act
        runners = []
        for name in actors:
            ent = self.ents[name]
            if ent.is_ego:
                if isinstance(act, m.ActivateController):
                    self.ego_controller_active = True
                else:
                    self.ignored_ego_actions.append(a.name)
                continue
            if isinstance(act, (m.Teleport, m.LongDistance, m.ActivateController)):
                self._init_action(ent, act)
                continue
            runner = self._runner(act, ent)
            for dom in (("lon", "lat") if runner.domain == "both" else (runner.domain,)):
                old = getattr(ent, dom)
                if old is not None and old[0] is not a:
                    self._end(old[0], "stopTransition")
                setattr(ent, dom, (a, runner))
            runners.append(ent)
        a.children = runners  # the entities the action still moves
        if not runners:
            self._end(a, "endTransition")

    def _runner(self, act: m.PrivateAct, ent: Ent):
        """The running form of ``act`` on ``ent``; a target the road lacks names the line."""
        try:
            return RUNNERS[type(act)](act, self, ent)
        except InputError as exc:
            tag = _ACTION_TAGS[type(act)]
            raise InputError(f"<{tag}> at line {act.line} (for {ent.name}): {exc.message}",
                             file=str(self.sc.path), field=tag) from None

    def _end(self, el: _Element, transition: str) -> None:
        """``el`` (and what runs below it) ends; its parents complete when all ended."""
        if el.state != "running":
            return
        if el.kind == "action":
            for ent in el.children:
                for dom in ("lon", "lat"):
                    cur = getattr(ent, dom)
                    if cur is not None and cur[0] is el:
                        setattr(ent, dom, None)
                        if dom == "lat":  # stopped mid-way: it goes on along the lane
                            ent.h = 0.0
            el.children = []
        else:
            for c in el.children:
                self._end(c, transition if transition == "stopTransition" else "endTransition")
        self._mark(el, "complete", transition)
        parent = el.parent
        if parent is None or parent.state != "running":
            return
        if el.kind == "event":
            ev: m.EventEl = el.data[0]
            if transition == "endTransition" and el.count < ev.max_exec:
                el.state = "standby"   # may run again
                for a in el.children:
                    a.state = "standby"
        if all(c.state == "complete" for c in parent.children):
            if parent.kind == "maneuverGroup" and parent.count < parent.data.max_exec:
                self._start_group(parent)
            else:
                self._end(parent, "endTransition")

    def _move(self) -> None:
        dt, road = self.dt, self.road
        straight = road.straight
        for ent in self.movers:
            lon, lat = ent.lon, ent.lat  # the runners' steps leave these alone
            if ent.v == 0.0 and lon is None and lat is None:
                ent.still_s += dt  # standing, nothing to do
                continue
            ent.moved = False
            done = []
            if lon is not None and lon[1].step(self, ent, dt):
                done.append(lon[0])
            # an action of both domains (a trajectory) steps once
            if lat is not None and (lon is None or lat[1] is not lon[1]) \
                    and lat[1].step(self, ent, dt):
                done.append(lat[0])
            if not ent.moved:
                # along the lane (a lane offset leaves the speed along the lane alone)
                d = ent.v * dt
                runner = lat[1] if lat is not None else None
                if runner is not None and runner.slows:  # the lateral part of the travel
                    ds = math.copysign(math.sqrt(max(d * d - runner.d_lat * runner.d_lat, 0.0)),
                                       d)
                else:
                    ds = d
                k = 0.0 if straight else road.curvature(ent.s)
                if road.uniform or lat is not None:
                    ent.s += ds / (1.0 - ent.t * k) if k else ds
                else:  # keep the offset from the lane centre where lane widths change
                    off = ent.t - road.lane_centre_t(ent.s, ent.lane_id)
                    ent.s += ds / (1.0 - ent.t * k) if k else ds
                    ent.t = road.lane_centre_t(ent.s, ent.lane_id) + off
                ent.odo += abs(ent.v) * dt
            ent.still_s = ent.still_s + dt if abs(ent.v) < 1e-9 else 0.0
            for a in done:
                self._finish_action(a, ent)
        if abs(self.ego.v) < 1e-9:
            self.ego.still_s += dt
        else:
            self.ego.still_s = 0.0

    def _finish_action(self, a: _Element, ent: Ent) -> None:
        for dom in ("lon", "lat"):
            cur = getattr(ent, dom)
            if cur is not None and cur[0] is a:
                setattr(ent, dom, None)
        if ent in a.children:
            a.children.remove(ent)
        if not a.children:
            self._end(a, "endTransition")

    def frozen(self) -> bool:
        """Nothing but the entities' travel along their lanes at their speeds can change any
        more (the StopTrigger aside, which only ends the run): no action runs and no trigger
        that could start or end an element can ever fire (TriggerRun.dead)."""
        if any(e.lon is not None or e.lat is not None for e in self.movers):
            return False
        for act in self.acts:
            _, start, stop = act.data
            if act.state == "standby" and (start is None or not start.dead):
                return False
            if act.state != "running":
                continue
            if stop is not None and not stop.dead:
                return False
            for g in act.children:
                for man in g.children:
                    for ev in man.children:
                        trig = ev.data[1]
                        if ev.state == "running" or (man.state == "running" and ev.state ==
                                                     "standby" and (trig is None or not trig.dead)):
                            return False
        return True

    # -------------------------------------------------------------- views
    def state_of(self, e: Ent) -> EntityState:
        road = self.road
        x, y = road.xy(e.s, e.t)
        lane = e.lane_id
        return EntityState(e.s, e.t, x, y, road.heading(e.s) + e.h, e.v, e.a, lane,
                           e.t - road.lane_centre_t(e.s, lane))

    def states(self) -> dict[str, EntityState]:
        """Every entity at ``t_s`` (the ego included)."""
        return {n: self.state_of(e) for n, e in self.ents.items()}

    def lane_frame(self, name: str) -> tuple[float, float, float]:
        """The entity's body centre relative to the ego's: (distance along the ego's lane,
        positive ahead; lateral offset from the ego lane's centre line, positive left; half
        the ego lane's width there)."""
        return self.lane_frame_of(self.ents[name])

    def lane_frame_of(self, ent: Ent) -> tuple[float, float, float]:
        """:meth:`lane_frame` of the entity ``ent``."""
        road = self.road
        es, _ = self.ego.centre()
        cs, ct = ent.centre()
        if self._flat_lane is not None:
            centre_t, half = self._flat_lane
            return cs - es, ct - centre_t, half
        mid = 0.5 * (es + cs)
        ds = (cs - es) * (1.0 - (road.lane_centre_t(mid, self.ego_lane)) * road.curvature(mid))
        half = 0.5 * road.lane_width(cs, self.ego_lane)
        return ds, ct - road.lane_centre_t(cs, self.ego_lane), half

    def free_space(self, name: str, other: str | None = None) -> tuple[float, float]:
        """(free gap along the road, free gap across it) between the bodies of ``name`` and
        ``other`` (default: the ego), as the freespace conditions measure them; both 0: the
        boxes overlap (a collision)."""
        a = self.ents[other if other is not None else self.sc.ego]
        return gaps(a, self.ents[name])[2:]

    def element_states(self) -> dict[str, str]:
        return {n: e.state for n, e in self.elements.items()}
