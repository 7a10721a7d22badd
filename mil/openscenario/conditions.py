"""Trigger and condition evaluation (OR of condition groups, AND within a group), with
``delay`` and ``conditionEdge`` as the reference player applies them.

Distances are measured in road coordinates (s along the reference line, t across it),
which is what esmini's ``entity``/``road`` coordinate systems give on the suite's roads;
``freespace`` distances are between the bodies (boxes turned by their heading relative to
the road) and, as in esmini, longitudinal and lateral distances are unsigned.
"""
from __future__ import annotations

import math

from mil.openscenario import model as m

_INF = math.inf


def compare(a: float, rule: str, b: float) -> bool:
    if rule == "greaterThan":
        return a > b
    if rule == "lessThan":
        return a < b
    if rule == "greaterOrEqual":
        return a >= b
    if rule == "lessOrEqual":
        return a <= b
    if rule == "equalTo":
        return abs(a - b) < 1e-9
    return abs(a - b) >= 1e-9


def gaps(a, b) -> tuple[float, float, float, float]:
    """(ds, dt) between the centres of ``b`` and ``a`` and the free gaps along / across."""
    sa, ta = a.centre()
    sb, tb = b.centre()
    ds, dt = sb - sa, tb - ta
    free_s = max(abs(ds) - a.half_s - b.half_s, 0.0)
    free_t = max(abs(dt) - a.half_t - b.half_t, 0.0)
    return ds, dt, free_s, free_t


def entity_value(c: m.EntityCond, run, e) -> float:
    """The measured quantity of condition ``c`` for triggering entity ``e``."""
    kind = c.kind
    if kind == "speed":
        return e.v
    if kind == "travelled":
        return e.odo
    if kind == "standstill":
        return e.still_s
    if kind == "reach":
        s, t, _ = run.resolve(c.pos, e)
        x, y = run.road.xy(s, t)
        ex, ey = run.road.xy(e.s, e.t)
        return math.hypot(ex - x, ey - y)
    o = run.ents[c.ref]
    if kind == "relspeed":
        return e.v - o.v
    ds, dt, free_s, free_t = gaps(e, o)
    if kind == "reldist":
        if c.distance_type == "longitudinal":
            return free_s if c.freespace else abs(o.s - e.s)
        if c.distance_type == "lateral":
            return free_t if c.freespace else abs(o.t - e.t)
        if c.freespace:
            return math.hypot(free_s, free_t)
        (x1, y1), (x2, y2) = run.road.xy(e.s, e.t), run.road.xy(o.s, o.t)
        return math.hypot(x2 - x1, y2 - y1)
    ahead = ds > 0
    gap = free_s if c.freespace else abs(o.s - e.s)
    if kind == "headway":
        return gap / e.v if ahead and e.v > 0 else _INF
    # ttc: only when the other is ahead and the gap closes
    closing = e.v - o.v
    return gap / closing if ahead and closing > 0 else _INF


class ConditionRun:
    """One condition's evaluation state: edge memory and delayed firings."""

    __slots__ = ("c", "last", "pending", "history", "_kind", "_state")

    def __init__(self, c: m.Condition):
        self.c = c
        self.last = False
        self.pending: list[float] = []
        self.history: list[tuple[float, bool]] = []
        w = c.what  # what raw() measures, sorted out once
        self._kind = "time" if isinstance(w, m.SimTimeCond) else \
            "entity" if not isinstance(w, m.StateCond) else \
            "state" if w.state.endswith("State") else "transition"
        self._state = w.state[:-5] if self._kind == "state" else getattr(w, "state", "")

    @staticmethod
    def trigger(tr: m.Trigger | None) -> TriggerRun | None:
        return None if tr is None else TriggerRun(tr)

    def never(self, run, dead: set) -> bool:
        """True when the condition can never be true in ``run``, so that :meth:`value` is
        False every time whatever its edge and delay: a distance (never negative) below
        a value <= 0 or at most a value < 0, or a state other than standby of an element in
        ``dead`` (events and actions that can never start)."""
        w, kind = self.c.what, self._kind
        if kind == "entity":
            return bool(w.entities) and w.kind == "reldist" and (
                (w.rule == "lessThan" and w.value <= 0.0)
                or (w.rule == "lessOrEqual" and w.value < 0.0))
        if kind == "state":
            return run.elements[w.ref] in dead and self._state != "standby"
        if kind == "transition":
            return run.elements[w.ref] in dead and self._state.endswith("Transition")
        return False

    def raw(self, run) -> bool:
        w, kind = self.c.what, self._kind
        if kind == "time":
            return compare(run.t_s, w.rule, w.value)
        if kind == "state":
            return run.elements[w.ref].state == self._state
        if kind == "transition":
            el = run.elements[w.ref]
            return el.transition == self._state and el.trans_frame == run.frame - 1
        if len(w.entities) == 1:
            return self._entity(w, run, run.ents[w.entities[0]])
        vals = [self._entity(w, run, run.ents[n]) for n in w.entities]
        return all(vals) if w.all_ else any(vals)

    @staticmethod
    def _entity(w: m.EntityCond, run, e) -> bool:
        v = entity_value(w, run, e)
        if w.kind == "reach":
            return v <= w.value
        if w.kind in ("travelled", "standstill"):
            return v >= w.value - 1e-9
        return compare(v, w.rule, w.value)

    def value(self, run) -> bool:
        now = self.raw(run)
        edge = self.c.edge
        if edge == "none":
            fired = now
        elif edge == "rising":
            fired = now and not self.last
        elif edge == "falling":
            fired = self.last and not now
        else:
            fired = now != self.last
        self.last = now
        delay = self.c.delay
        if delay <= 0:
            return fired
        t = run.t_s
        if edge == "none":  # the value the condition had ``delay`` seconds ago
            self.history.append((t, fired))
            past = [v for (ti, v) in self.history if ti <= t - delay + 1e-9]
            while len(self.history) > 1 and self.history[1][0] <= t - delay + 1e-9:
                self.history.pop(0)
            return bool(past and past[-1])
        if fired:
            self.pending.append(t + delay)
        if self.pending and t >= self.pending[0] - 1e-9:
            self.pending.pop(0)
            return True
        return False


class TriggerRun:
    """A trigger: OR over condition groups, AND within one. Every condition is evaluated
    each time (so that edges are tracked even when another group already decides)."""

    __slots__ = ("groups", "dead")

    def __init__(self, tr: m.Trigger):
        self.groups = [[ConditionRun(c) for c in g] for g in tr.groups]
        self.dead = False  # can never fire (see never()): value() skips the evaluation

    def never(self, run, dead: set) -> bool:
        """Every group is empty or holds a condition that is never true."""
        return all(not g or any(c.never(run, dead) for c in g) for g in self.groups)

    def value(self, run) -> bool:
        if self.dead:  # what evaluating would say; the conditions' memory stays unread
            return False
        result = False
        for g in self.groups:
            ok = bool(g)
            for c in g:
                if not c.value(run):
                    ok = False
            result = result or ok
        return result
