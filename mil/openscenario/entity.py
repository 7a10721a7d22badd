"""An entity of a storyboard run: its mutable state in road coordinates (:class:`Ent`)
and the snapshot the views hand out (:class:`EntityState`)."""
from __future__ import annotations

import math
from typing import NamedTuple

from mil.openscenario import model as m


class EntityState(NamedTuple):
    """An entity's reference point (OpenSCENARIO: rear axle) at one time (a named tuple:
    cheap to make every step)."""

    s_m: float
    t_m: float
    x_m: float
    y_m: float
    heading_rad: float
    speed_mps: float
    accel_mps2: float
    lane_id: int
    lane_offset_m: float


class Ent:
    """An entity's mutable state in road coordinates."""

    __slots__ = ("name", "info", "is_ego", "s", "t", "v", "a", "_h", "odo", "lon", "lat",
                 "moved", "still_s", "lane_id", "half_s", "half_t", "_centre_off")

    def __init__(self, name: str, info: m.EntityInfo, is_ego: bool):
        self.name, self.info, self.is_ego = name, info, is_ego
        self.s = self.t = self.v = self.a = self.h = self.odo = self.still_s = 0.0
        self.lon = self.lat = None   # (element name, runner) of the running actions
        self.moved = False
        # The lane the entity is in, as esmini keeps it: the lane it was placed in or
        # changed to (a lane offset, however large, keeps it); found from t when a lane
        # change or a trajectory moves it.
        self.lane_id = 0

    @property
    def h(self) -> float:
        """Heading relative to the road."""
        return self._h

    @h.setter
    def h(self, h: float) -> None:
        # what the box turned by h gives, computed once per heading (it rarely changes),
        # with the same operations as per use
        self._h = h
        i, c, s = self.info, math.cos(h), math.sin(h)
        #: half the body's extent along / across the road
        self.half_s = 0.5 * (abs(i.length_m * c) + abs(i.width_m * s))
        self.half_t = 0.5 * (abs(i.length_m * s) + abs(i.width_m * c))
        self._centre_off = (i.centre_ahead_m * c, i.centre_left_m * s,
                            i.centre_ahead_m * s, i.centre_left_m * c)

    def half_extent_s(self) -> float:
        """Half the body's extent along the road (the box turned by the heading)."""
        return self.half_s

    def half_extent_t(self) -> float:
        return self.half_t

    def centre(self) -> tuple[float, float]:
        """Body centre in road coordinates (the heading relative to the road turns it)."""
        ac, ls, as_, lc = self._centre_off
        return self.s + ac - ls, self.t + as_ + lc
