"""Configuration and output records of the traffic model (mil.synth.traffic), SI units.

:class:`TrafficConfig` is the road, demand and behaviour of one recording (what the
profiles in mil.synth.profiles draw); :class:`TrafficLog` is what a run returns;
:class:`CutinPlan` is one injected cut-in as planned.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

DT_S = 0.04  # highD's 25 Hz
DELAY_SLOTS = 32  # ring buffer length for the reaction delay (> 0.9 s / 0.04 s)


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
    #: (direction 1, direction 2) flows [veh/h] where they differ; None: flow_veh_per_h both
    flow_by_direction_veh_per_h: tuple[float, float] | None = None
    truck_share: float = 0.2  # highD: ~15-25 % trucks
    cutins_per_h: float = 120.0  # injected aggressive cut-ins, whole recording
    cutin_thw_s: tuple[float, float] = (0.25, 0.9)
    cutin_rel_speed_mps: tuple[float, float] = (-4.0, 2.0)  # v_pv - v_sv at the crossing
    cutin_lateral_speed_mps: tuple[float, float] = (0.8, 2.5)  # peak lateral speed
    lc_duration_s: tuple[float, float] = (4.0, 6.0)  # ordinary lane changes
    min_new_follower_thw_s: float = 1.5  # ordinary lane change gap acceptance
    max_new_follower_brake_mps2: float = 1.0
    min_thw_at_crossing_s: float = 1.35  # predicted; ordinary changes abort otherwise
    min_own_thw_at_change_s: float = 1.0  # the changer's own gap ahead in the target lane
    # Driver-vehicle populations (ranges of uniform draws unless said otherwise).
    car_v0_mps: tuple[float, float] = (34.0, 4.0)  # normal (mean, std), clipped to ...
    car_v0_range_mps: tuple[float, float] = (25.0, 45.0)
    truck_v0_mps: tuple[float, float] = (24.0, 1.2)  # normal, clipped to 21-27
    truck_length_m: tuple[float, float] = (10.0, 18.5)
    car_time_gap_s: tuple[float, float] = (0.9, 1.8)
    truck_time_gap_s: tuple[float, float] = (1.4, 2.2)
    car_max_accel_mps2: tuple[float, float] = (0.8, 2.0)
    reaction_time_s: tuple[float, float] = (0.3, 0.9)
    speed_limit_mps: float | None = None  # cars' desired speed capped near it (compliance)
    lc_incentive_car_mps2: float = 0.4  # MOBIL-like threshold for a change to the left
    lc_cooldown_s: tuple[float, float] = (20.0, 60.0)  # after a completed lane change
    #: After a change to the left (an overtaking) drivers return right sooner (the keep-right
    #: rule, StVO section 2): cooldown range then. None: lc_cooldown_s after every change.
    lc_cooldown_after_left_s: tuple[float, float] | None = None
    #: Car following on the improved IDM (equilibrium gap s0 + v T near v0 too) instead of
    #: the IDM (mil.synth.driver_models); the highd drivers use it.
    improved_idm: bool = False
    #: Standard deviation of the drivers' Ornstein-Uhlenbeck acceleration noise (2 s
    #: correlation time): imperfect speed keeping, so followers drift closer and back.
    accel_noise_std_mps2: float = 0.15
    #: Mean size of the platoons that arrive together in one lane (1: single vehicles,
    #: Poisson arrivals). Above 1, arrivals are compound Poisson: each event brings
    #: 1 + Geometric vehicles, the slowest in front (platoons formed upstream behind slow
    #: drivers; the simulated 350 m before the segment are too short to form them).
    platoon_mean_size: float = 1.0
    # A bottleneck just downstream of the observed segment (congestion upstream of it):
    # drivers in it keep at most ``bottleneck_speed_mps`` (+ amplitude * sin(2 pi t / period),
    # never below 0: stop-and-go waves) and a time gap ``bottleneck_time_gap_factor`` times
    # their own (the capacity drop of queue discharge). None: no bottleneck.
    bottleneck_speed_mps: float | None = None
    bottleneck_amplitude_mps: float = 0.0
    bottleneck_period_s: float = 90.0
    bottleneck_time_gap_factor: float = 2.0
    bottleneck_offset_m: float = 20.0  # zone starts this far after the segment's end
    bottleneck_directions: tuple[int, ...] = (1, 2)  # the driving directions it acts on
    cutin_sv_trucks: bool = False  # trucks may be the SV of an injected cut-in
    cutin_min_speed_mps: float = 15.0  # SV and PV at least this fast at the crossing

    @property
    def road_length_m(self) -> float:
        return self.upstream_m + self.observed_length_m + self.downstream_m

    def flow_of(self, direction: int) -> float:
        """Demand of one driving direction (1 or 2) [veh/h]."""
        if self.flow_by_direction_veh_per_h is None:
            return self.flow_veh_per_h
        return self.flow_by_direction_veh_per_h[direction - 1]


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
