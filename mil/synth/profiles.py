"""Generator settings of ``mil synth``: the profiles, traffic states and driver populations.

:func:`traffic_config` turns the user's :class:`mil.synth.SynthConfig` into the
:class:`mil.synth.traffic.TrafficConfig` of one recording, drawing what the profile draws
per recording. The ``highd`` profile is calibrated against aggregate statistics of real
highD recordings (30 recordings, 47,108 vehicles; the target table and what the generator
reaches are in docs/highd.md, measured with ``mil synth --stats``): per direction and
recording a traffic state is drawn,

- ``free``: flow 1,800-3,000 veh/h, no bottleneck;
- ``dense``: flow 3,000-4,500 veh/h (near the capacity of the IDM drivers);
- ``congested``: flow as dense; a bottleneck just downstream of the observed segment holds
  drivers to 4-10 m/s with 1.3-1.7 times their time gap (the capacity drop of queue
  discharge), so a queue grows upstream through the segment;
- ``stop_and_go``: the same bottleneck's speed oscillates (4-8 m/s +- 6-10 m/s, period
  60-150 s, never below 0), sending stop-and-go waves upstream;

with the truck share drawn in 10-25 % (highD: 17.3 % of vehicles), a speed limit of none,
120 or 130 km/h (highD's speedLimit -1, 33.33, 36.11), trucks 14-19 m long (highD's
median 16.67 m), trucks allowed as the SV of
injected cut-ins, cut-ins down to 12 m/s and measurement noise on standstill speeds.
"""
from __future__ import annotations

import numpy as np

from mil.synth.traffic import TrafficConfig

PROFILES = ("classic", "highd")
TRAFFIC_STATES = ("free", "dense", "congested", "stop_and_go")
#: Probability of each traffic state per recording in the highd profile (chosen so that
#: about 7 % of the vehicles average below 20 m/s, as in real highD).
HIGHD_STATE_WEIGHTS = {"free": 0.55, "dense": 0.25, "congested": 0.12, "stop_and_go": 0.08}
#: Flow per direction [veh/h] of each state, drawn uniformly.
STATE_FLOW_VEH_PER_H = {"free": (1800.0, 3000.0), "dense": (3000.0, 4500.0),
                        "congested": (3000.0, 4500.0), "stop_and_go": (3000.0, 4500.0)}
#: Speed limits of the highd profile and their probabilities (-1: none, as highD writes it).
HIGHD_SPEED_LIMITS_MPS = ((-1.0, 0.6), (33.33, 0.2), (36.11, 0.2))
#: Warm-up before recording in a bottleneck state: the queue has to reach the segment.
CONGESTED_WARMUP_S = 240.0
STANDSTILL_NOISE_MPS = 0.09  # the most reversed standstill speed seen in real highD

#: Driver populations (TrafficConfig fields). "default" is the one the shipped predictor is
#: trained on; the others make held-out test sets with other driver parameters.
DRIVER_SETS: dict[str, dict] = {
    "default": {},
    "cautious": {"car_v0_mps": (30.0, 3.0), "car_time_gap_s": (1.5, 2.5),
                 "car_max_accel_mps2": (0.6, 1.2), "reaction_time_s": (0.6, 1.2)},
    "sporty": {"car_v0_mps": (38.0, 4.0), "car_time_gap_s": (0.6, 1.2),
               "car_max_accel_mps2": (1.5, 3.0), "reaction_time_s": (0.2, 0.6)},
}


def _state_settings(state: str, rng: np.random.Generator) -> dict:
    lo, hi = STATE_FLOW_VEH_PER_H[state]
    out: dict = {"flow_veh_per_h": float(rng.uniform(lo, hi))}
    if state == "congested":
        out.update(bottleneck_speed_mps=float(rng.uniform(4.0, 10.0)),
                   bottleneck_time_gap_factor=float(rng.uniform(1.3, 1.7)),
                   warmup_s=CONGESTED_WARMUP_S)
    elif state == "stop_and_go":
        out.update(bottleneck_speed_mps=float(rng.uniform(4.0, 8.0)),
                   bottleneck_amplitude_mps=float(rng.uniform(6.0, 10.0)),
                   bottleneck_period_s=float(rng.uniform(60.0, 150.0)),
                   bottleneck_time_gap_factor=1.3, warmup_s=CONGESTED_WARMUP_S)
    return out


def traffic_config(config, lane_width_m: float,
                   rng: np.random.Generator) -> tuple[TrafficConfig, dict]:
    """The TrafficConfig of one recording and what goes into its files besides the tracks.

    ``config`` is a :class:`mil.synth.SynthConfig`. Returns (TrafficConfig, extra) with
    extra = {"traffic": state, "speed_limit": m/s or -1, "standstill_noise_mps": bound}.
    The classic profile draws exactly what it always drew (the truck share, if not given).
    """
    base = {"lanes_per_direction": config.lanes, "lane_width_m": lane_width_m,
            "duration_s": config.duration_s, "cutins_per_h": config.cutin_rate_per_h,
            **DRIVER_SETS[config.drivers]}
    if config.profile == "classic":
        truck_share = config.truck_share if config.truck_share is not None \
            else float(rng.uniform(0.15, 0.25))
        state = config.traffic or "free"
        settings = _state_settings(state, rng) if config.traffic else {}
        settings["flow_veh_per_h"] = config.flow if config.traffic is None or \
            config.flow_veh_per_h is not None else settings["flow_veh_per_h"]
        tcfg = TrafficConfig(**base, truck_share=truck_share, **settings)
        return tcfg, {"traffic": state, "speed_limit": -1.0, "standstill_noise_mps": 0.0}
    names = list(HIGHD_STATE_WEIGHTS)
    weights = np.array([HIGHD_STATE_WEIGHTS[n] for n in names])
    state = config.traffic or str(rng.choice(names, p=weights / weights.sum()))
    settings = _state_settings(state, rng)
    if config.flow_veh_per_h is not None:
        settings["flow_veh_per_h"] = config.flow_veh_per_h
    truck_share = config.truck_share if config.truck_share is not None \
        else float(rng.uniform(0.10, 0.25))
    limits = [v for v, _ in HIGHD_SPEED_LIMITS_MPS]
    probs = np.array([p for _, p in HIGHD_SPEED_LIMITS_MPS])
    speed_limit = float(limits[int(rng.choice(len(limits), p=probs / probs.sum()))])
    tcfg = TrafficConfig(**base, truck_share=truck_share, **settings,
                         speed_limit_mps=None if speed_limit < 0 else speed_limit,
                         cutin_sv_trucks=True, cutin_min_speed_mps=12.0,
                         truck_length_m=(14.0, 19.0))
    return tcfg, {"traffic": state, "speed_limit": speed_limit,
                  "standstill_noise_mps": STANDSTILL_NOISE_MPS}
