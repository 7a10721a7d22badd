"""OpenDRIVE (1.4-1.8) road reading for scenario playback: one road, its reference line
(line / arc / spiral geometry) and its lanes (width polynomials, lane sections, lane offset).

Coordinates are OpenDRIVE's road coordinates: ``s`` along the reference line, ``t`` across
it (positive to the left). What the road does not hold is refused (several roads,
junctions, ``poly3``/``paramPoly3`` geometry, lane ``border`` records) naming the element and
its line, as the scenario reader does.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mil.errors import InputError
from mil.openscenario.xmlsafe import Node, file_key, finite, parse_xml, unsupported

# 8-point Gauss-Legendre nodes and weights on [0, 1]: the suite's 100 m clothoids to
# < 1e-12 m, a 200 m one turning by 2 rad to ~1e-7 m (pure Python: numpy's per-call
# overhead on 8 numbers is 3x the arithmetic).
_GL = [((float(x) + 1.0) / 2.0, float(w) / 2.0) for x, w in zip(*np.polynomial.legendre.leggauss(8),
                                                                strict=True)]


@dataclass(frozen=True)
class Geometry:
    s0: float
    x0: float
    y0: float
    hdg: float
    length: float
    k0: float   # curvature at the start (line: 0)
    dk: float   # curvature change per metre (spiral; line and arc: 0)

    def point(self, u: float) -> tuple[float, float, float]:
        """x, y, heading ``u`` metres into the geometry."""
        k0, dk = self.k0, self.dk
        h = self.hdg + k0 * u + 0.5 * dk * u * u
        if dk == 0.0:
            if abs(k0) < 1e-12:
                return self.x0 + u * math.cos(self.hdg), self.y0 + u * math.sin(self.hdg), h
            return (self.x0 + (math.sin(h) - math.sin(self.hdg)) / k0,
                    self.y0 - (math.cos(h) - math.cos(self.hdg)) / k0, h)
        cx = cy = 0.0
        h0, half = self.hdg, 0.5 * dk
        for x, w in _GL:
            uu = x * u
            hh = h0 + uu * (k0 + half * uu)
            cx += w * math.cos(hh)
            cy += w * math.sin(hh)
        return self.x0 + u * cx, self.y0 + u * cy, h


@dataclass(frozen=True)
class Lane:
    id: int
    type: str
    widths: tuple[tuple[float, float, float, float, float], ...]  # (sOffset, a, b, c, d)

    def width(self, ds: float) -> float:
        """Width ``ds`` metres into the lane section."""
        w = self.widths
        i = len(w) - 1
        while i > 0 and w[i][0] > ds:
            i -= 1
        o, a, b, c, d = w[i]
        u = ds - o
        return a + u * (b + u * (c + u * d))


@dataclass(frozen=True)
class LaneSection:
    s0: float
    left: tuple[Lane, ...]    # ids 1, 2, ... (inner to outer)
    right: tuple[Lane, ...]   # ids -1, -2, ...


class Road:
    """One OpenDRIVE road: reference line and lanes (see the module docstring)."""

    def __init__(self, file: str, road_id: str, length: float, geoms: list[Geometry],
                 sections: list[LaneSection], offsets: list[tuple[float, float, float, float, float]]):
        self.file, self.id, self.length = file, road_id, length
        self.geoms, self.sections, self.offsets = geoms, sections, offsets
        self._gs = [g.s0 for g in geoms]
        self._last = geoms[0]
        self._samples: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self.straight = all(g.k0 == 0.0 and g.dk == 0.0 for g in geoms)
        # one line: heading(s) is its hdg at every finite s (hdg + 0 u + 0 u^2 adds zeros,
        # which leave any hdg but -0.0 as it is)
        g0 = geoms[0]
        self._hdg = g0.hdg if len(geoms) == 1 and self.straight and \
            not (g0.hdg == 0.0 and math.copysign(1.0, g0.hdg) < 0.0) else None
        self._ls = [sec.s0 for sec in sections]
        self._os = [o[0] for o in offsets]
        self.lane_ids = sorted({ln.id for sec in sections for ln in sec.left + sec.right})
        #: every lane as wide everywhere and no lane offset: t fixes the lane offset
        self.uniform = len(sections) == 1 and not offsets and all(
            len(ln.widths) == 1 and ln.widths[0][2:] == (0.0, 0.0, 0.0)
            for ln in sections[0].left + sections[0].right)
        self._bounds: dict[int, tuple[float, float]] | None = None
        if self.uniform:  # the same everywhere: computed once
            self._bounds = {i: self.lane_bounds(0.0, i) for i in self.lane_ids}

    # ------------------------------------------------------------------ reference line
    def _geom(self, s: float) -> Geometry:
        g = self._last
        if g.s0 <= s < g.s0 + g.length:  # entities move little per step: mostly the same one
            return g
        self._last = g = self.geoms[max(bisect.bisect_right(self._gs, s) - 1, 0)]
        return g

    def ref(self, s: float) -> tuple[float, float, float]:
        """x, y, heading of the reference line at ``s`` (extrapolated straight beyond it)."""
        g = self._geom(s)
        return g.point(s - g.s0)

    def heading(self, s: float) -> float:
        if self._hdg is not None and s - s == 0.0:  # s finite
            return self._hdg
        g = self._geom(s)
        u = s - g.s0
        return g.hdg + g.k0 * u + 0.5 * g.dk * u * u

    def curvature(self, s: float) -> float:
        if self.straight:
            return 0.0
        g = self._geom(s)
        return g.k0 + g.dk * min(max(s - g.s0, 0.0), g.length)

    def xy(self, s: float, t: float) -> tuple[float, float]:
        x, y, h = self.ref(s)
        return x - t * math.sin(h), y + t * math.cos(h)

    # ------------------------------------------------------------------ lanes
    def _section(self, s: float) -> LaneSection:
        return self.sections[max(bisect.bisect_right(self._ls, s) - 1, 0)]

    def lane_offset(self, s: float) -> float:
        if not self.offsets:
            return 0.0
        i = bisect.bisect_right(self._os, s) - 1
        if i < 0:
            return 0.0
        o, a, b, c, d = self.offsets[i]
        u = s - o
        return a + u * (b + u * (c + u * d))

    def _lanes(self, s: float, lane_id: int) -> tuple[LaneSection, tuple[Lane, ...]]:
        sec = self._section(s)
        side = sec.left if lane_id > 0 else sec.right
        if lane_id == 0 or abs(lane_id) > len(side):
            raise InputError(f"road {self.id} has no lane {lane_id} at s = {s:.1f} m (lanes: "
                             f"{', '.join(str(ln.id) for ln in sec.left + sec.right)})",
                             file=self.file, field="laneId")
        return sec, side

    def lane_bounds(self, s: float, lane_id: int) -> tuple[float, float]:
        """t of the lane's inner and outer border."""
        if self._bounds is not None:
            b = self._bounds.get(lane_id)
            if b is not None:
                return b
        sec, side = self._lanes(s, lane_id)
        ds = s - sec.s0
        inner = self.lane_offset(s)
        sign = 1.0 if lane_id > 0 else -1.0
        for lane in side[:abs(lane_id) - 1]:
            inner += sign * lane.width(ds)
        return inner, inner + sign * side[abs(lane_id) - 1].width(ds)

    def lane_centre_t(self, s: float, lane_id: int) -> float:
        a, b = self.lane_bounds(s, lane_id)
        return 0.5 * (a + b)

    def lane_width(self, s: float, lane_id: int) -> float:
        a, b = self.lane_bounds(s, lane_id)
        return abs(b - a)

    def lane_at(self, s: float, t: float) -> int:
        """The id of the lane holding lateral position ``t`` (the outermost lane when ``t``
        is beyond the road)."""
        sec = self._section(s)
        ds = s - sec.s0
        edge = self.lane_offset(s)
        if t >= edge:
            for lane in sec.left:
                edge += lane.width(ds)
                if t < edge:
                    return lane.id
            return sec.left[-1].id if sec.left else -1
        for lane in sec.right:
            edge -= lane.width(ds)
            if t >= edge:
                return lane.id
        return sec.right[-1].id if sec.right else 1

    def st(self, x: float, y: float) -> tuple[float, float]:
        """Road coordinates of the world point (x, y): the nearest reference-line point."""
        if self._samples is None:  # the reference line every metre, for the first guess
            ss = np.linspace(0.0, self.length, max(int(self.length) + 1, 2))
            pts = np.array([self.ref(float(v))[:2] for v in ss])
            self._samples = (ss, pts[:, 0].copy(), pts[:, 1].copy())
        ss, px, py = self._samples
        s = float(ss[int(np.argmin((px - x) ** 2 + (py - y) ** 2))])
        for _ in range(20):  # Newton on the along-line component of the offset
            rx, ry, h = self.ref(s)
            step = (x - rx) * math.cos(h) + (y - ry) * math.sin(h)
            s = min(max(s + step, 0.0), self.length)
            if abs(step) < 1e-9:
                break
        rx, ry, h = self.ref(s)
        return s, -(x - rx) * math.sin(h) + (y - ry) * math.cos(h)


def _f(node: Node, attr: str, default: float | None = None) -> float:
    raw = node.attrib.get(attr)
    if raw is None and default is not None:
        return default
    return finite(node, attr, raw, str(raw))


def _geometry(g: Node) -> Geometry:
    s0, x0, y0, hdg, length = (_f(g, a) for a in ("s", "x", "y", "hdg", "length"))
    kind = g.only_child()
    if kind.tag == "line":
        return Geometry(s0, x0, y0, hdg, length, 0.0, 0.0)
    if kind.tag == "arc":
        return Geometry(s0, x0, y0, hdg, length, _f(kind, "curvature"), 0.0)
    if kind.tag == "spiral":
        k0, k1 = _f(kind, "curvStart"), _f(kind, "curvEnd")
        return Geometry(s0, x0, y0, hdg, length, k0, (k1 - k0) / length if length > 0 else 0.0)
    raise unsupported(kind, "geometry is not supported (supported: line, arc, spiral)")


def _lane(node: Node) -> Lane:
    for c in node.children:
        if c.tag in ("border",):
            raise unsupported(c, "(lane borders instead of widths) is not supported")
    widths = tuple((_f(w, "sOffset", 0.0), _f(w, "a"), _f(w, "b", 0.0), _f(w, "c", 0.0),
                    _f(w, "d", 0.0)) for w in node.all("width"))
    if not widths:
        raise InputError(f"<lane id={node.attrib.get('id')}> at line {node.line} has no <width>",
                         file=node.file, field="lane")
    return Lane(int(_f(node, "id")), node.attrib.get("type", "driving"), widths)


def _section(sec: Node) -> LaneSection:
    left = sorted((_lane(n) for n in (sec.child("left") or Node("", {}, 0, "")).all("lane")),
                  key=lambda ln: ln.id)
    right = sorted((_lane(n) for n in (sec.child("right") or Node("", {}, 0, "")).all("lane")),
                   key=lambda ln: -ln.id)
    for side, sign in ((left, 1), (right, -1)):
        if [ln.id for ln in side] != [sign * (i + 1) for i in range(len(side))]:
            raise InputError(f"<laneSection> at line {sec.line}: lane ids must run "
                             f"{sign}, {2 * sign}, ... without gaps", file=sec.file, field="lane")
    return LaneSection(_f(sec, "s", 0.0), tuple(left), tuple(right))


_ROADS: dict[tuple[str, int, int], Road] = {}


def load_road(path: Path) -> Road:
    """The single road of the OpenDRIVE file ``path`` (an unchanged file is read once)."""
    key = file_key(path)
    if key is not None and key in _ROADS:
        return _ROADS[key]
    road = _read_road(path)
    if key is not None:
        if len(_ROADS) >= 16:
            _ROADS.pop(next(iter(_ROADS)))
        _ROADS[key] = road
    return road


def _read_road(path: Path) -> Road:
    root = parse_xml(path, "OpenDRIVE")
    for j in root.all("junction"):
        raise unsupported(j, "(junctions) is not supported: mil plays scenarios on one road")
    roads = root.all("road")
    if len(roads) != 1:
        raise InputError(f"has {len(roads)} <road> elements; mil plays scenarios on exactly one "
                         "road", file=str(path), field="road")
    rd = roads[0]
    pv = rd.need("planView")
    geoms = [_geometry(g) for g in pv.all("geometry")]
    if not geoms:
        raise InputError(f"<planView> at line {pv.line} has no <geometry>", file=str(path),
                         field="planView")
    lanes = rd.need("lanes")
    sections = [_section(s) for s in lanes.all("laneSection")]
    offsets = [(_f(o, "s", 0.0), _f(o, "a", 0.0), _f(o, "b", 0.0), _f(o, "c", 0.0),
                _f(o, "d", 0.0)) for o in lanes.all("laneOffset")]
    if not sections:
        raise InputError(f"<lanes> at line {lanes.line} has no <laneSection>", file=str(path),
                         field="lanes")
    return Road(str(path), rd.attrib.get("id", "0"), _f(rd, "length"), geoms,
                sorted(sections, key=lambda s: s.s0), sorted(offsets))
