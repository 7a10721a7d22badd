"""UN R157 cut-in avoidability judged against the careful and competent human driver (CCHD).

The CCHD model is implemented once, in ``fmus/driver/driver_core.py`` (the driver FMU and
the ``cchd`` system run it in the loop); this criterion replays the same model with the
plant core on the scenario's vehicles, with the master's exchange/step schedule (the
command computed from the values at t_k is applied from t_{k+1}), so its outcome is the
``cchd`` system's. The CCHD reacts to the PV only; the original leader is replayed as well,
so a contact with either counts.

Rule (UN R157 §5.2.5.2 with Annex 4 Appendix 3, as we read them): where the CCHD avoids the
collision, the system under test must avoid it too (FAIL otherwise); where the CCHD cannot,
a collision of the system is reported (``no_collision``) but is no avoidability failure.
The message adds R157's own TTC test at 0.3 m lateral intrusion (§5.2.5.2: avoidance
required when TTC > v_rel / (2 · 6 m/s²) + 0.35 s) for reference.
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass

import numpy as np

from fmus.driver.driver_core import CchdDriver, CchdParams
from fmus.plant.plant_core import Plant, PlantParams, Vehicle
from mil.criteria.base import Trace

#: The plant lag of the reference drivers: the model's command is the vehicle's
#: deceleration (its 0.6 s ramp is the brake build-up), as for the recorded human.
REFERENCE_TAU_S = 0.001
R157_INTRUSION_M = 0.3  # §5.2.5.2: TTC taken at this lateral intrusion
R157_DECEL_MPS2 = 6.0
R157_DELAY_S = 0.35


@dataclass(frozen=True)
class CchdOutcome:
    collided: bool
    contact_t_s: float | None
    impact_speed_mps: float | None
    min_gap_to_pv_m: float
    brake_at_s: float | None  # when the CCHD started braking (None: never perceived a risk)


def simulate_cchd(trace: Trace, params: CchdParams | None = None) -> CchdOutcome:
    """The CCHD driving the scenario of ``trace`` (from its scenario signals and scene).

    The outcome depends on the scenario's signals only, not on the system under test: every
    system run on the same scenario (same rows) gets it from a small per-process cache,
    keyed by the exact bytes of its inputs. An OpenSCENARIO run's storyboard is driven in
    closed loop instead (:func:`simulate_cchd_world`)."""
    if trace.world is not None:
        key = getattr(trace.world, "cache_key", None)
        if key is None:
            return simulate_cchd_world(trace.world(), trace.scene, float(trace.step_size_s),
                                       params)
        key = hashlib.blake2b(repr((key, sorted(trace.scene.items()), trace.step_size_s,
                                    params)).encode(), digest_size=16).digest()
        return _cached(key, lambda: simulate_cchd_world(
            trace.world(), trace.scene, float(trace.step_size_s), params))
    lane_signal = "pv_acquired" if "pv_acquired" in trace.signals else "pv_in_lane"
    names = ("t_s", "pv_x_m", "pv_v_mps", lane_signal, "pv_intrusion_m", "leader_x_m",
             "leader_v_mps", "leader_in_lane")
    series = [trace.full(n) for n in names]
    sc = trace.scene
    scene = tuple(float(sc[k]) for k in ("sv_x0_m", "sv_v0_mps", "sv_a0_mps2",
                                         "sv_length_m", "pv_length_m")) \
        + (float(sc.get("leader_length_m", 4.5)), float(trace.step_size_s))
    digest = hashlib.blake2b(repr((scene, params)).encode(), digest_size=16)
    for x in series:
        digest.update(np.ascontiguousarray(x).tobytes())
        digest.update(b"|")
    return _cached(digest.digest(), lambda: _simulate_cchd(series, scene, params))


def _cached(key: bytes, compute) -> CchdOutcome:
    if key not in _CCHD_CACHE:
        if len(_CCHD_CACHE) >= _CCHD_CACHE_SIZE:
            _CCHD_CACHE.pop(next(iter(_CCHD_CACHE)))  # oldest first
        _CCHD_CACHE[key] = compute()
    return _CCHD_CACHE[key]


_CCHD_CACHE: dict[bytes, CchdOutcome] = {}
_CCHD_CACHE_SIZE = 256  # scenarios; a worker's batch holds one scenario's systems together


def _simulate_cchd(series: list[np.ndarray], scene: tuple[float, ...],
                   params: CchdParams | None) -> CchdOutcome:
    # Python floats, not numpy scalars: the same IEEE operations, several times faster
    t, pv_x, pv_v, pv_lane, intrusion, ld_x, ld_v, ld_lane = (x.tolist() for x in series)
    sv_x0, sv_v0, sv_a0, sv_len, pv_len, ld_len, h = scene
    plant = Plant(PlantParams(tau_s=REFERENCE_TAU_S, length_m=sv_len), sv_x0, sv_v0, sv_a0)
    driver = CchdDriver(params)
    a_out, min_gap = 0.0, math.inf
    for k in range(len(t)):
        leader = Vehicle(ld_x[k], ld_v[k], ld_len, ld_lane[k] > 0.5)
        pv = Vehicle(pv_x[k], pv_v[k], pv_len, pv_lane[k] > 0.5)
        sensed = plant.sense(leader, pv)
        if pv.in_lane:
            min_gap = min(min_gap, pv.x_m - 0.5 * pv_len - plant.x_m
                          - 0.5 * plant.params.length_m)
        if sensed.overlap:
            return CchdOutcome(True, float(t[k]), max(0.0, -sensed.v_rel_mps), min_gap,
                               driver.brake_at_s)
        if k == len(t) - 1:
            break
        driver.observe(float(intrusion[k]))
        command = driver.command(plant.v_mps > pv_v[k])
        driver.advance(h)
        plant.step(a_out, h, leader, pv)
        a_out = command
    return CchdOutcome(False, None, None, min_gap, driver.brake_at_s)


#: R157's risk from a leading vehicle's braking: perceived once it decelerates at this rate
#: (the reference player's reference driver uses the same 5 m/s²).
LEAD_DECEL_RISK_MPS2 = 5.0


def simulate_cchd_world(world, scene, step_s: float,
                        params: CchdParams | None = None) -> CchdOutcome:
    """The CCHD driving an OpenSCENARIO storyboard in closed loop: the world
    (:class:`mil.sim.traffic.Traffic`) is stepped from the CCHD's own motion, so triggers
    on the ego fire as they would for it. Risk: an object ahead moving ``wander_m`` towards
    the ego's lane (cut-in, crossing pedestrian), the target ahead decelerating at
    :data:`LEAD_DECEL_RISK_MPS2` (lead vehicle braking), or the CCHD closing in on a target
    in its lane (a stationary obstacle, a slower vehicle, one revealed by a cut-out: R157
    §5.2.5.1 asks for a stop behind those); then R157's perception, reaction and braking
    schedule while faster than the vehicle ahead (the target, else the object that may cut
    in while it is still ahead of the CCHD)."""
    from mil.sim.traffic import COLUMNS

    ld_x, ld_v, ld_len, ld_in, pv_x, pv_v, pv_len, pv_in, threat, lead_a = (
        COLUMNS.index(n) for n in ("leader_x_m", "leader_v_mps", "leader_length_m",
                                   "leader_in_lane", "pv_x_m", "pv_v_mps", "pv_length_m",
                                   "pv_in_lane", "threat_movement_m", "lead_accel_mps2"))
    plant = Plant(PlantParams(tau_s=REFERENCE_TAU_S, length_m=float(scene["sv_length_m"])),
                  float(scene["sv_x0_m"]), float(scene["sv_v0_mps"]), 0.0)
    driver = CchdDriver(params)
    row, a_out, min_gap = world.row, 0.0, math.inf
    n = world.n_rows - 1
    for k in range(n + 1):
        leader = Vehicle(row[ld_x], row[ld_v], row[ld_len], row[ld_in] > 0.5)
        pv = Vehicle(row[pv_x], row[pv_v], row[pv_len], row[pv_in] > 0.5)
        sensed = plant.sense(leader, pv)
        if sensed.has_target:
            min_gap = min(min_gap, sensed.gap_m)
        if sensed.overlap:
            return CchdOutcome(True, k * step_s, max(0.0, -sensed.v_rel_mps), min_gap,
                               driver.brake_at_s)
        if k == n or world.done:
            break
        driver.observe(float(row[threat]))
        if row[lead_a] <= -LEAD_DECEL_RISK_MPS2 or (
                sensed.has_target and sensed.v_rel_mps < 0.0):
            driver.perceive()
        if sensed.has_target:
            closing = sensed.v_rel_mps < 0.0
        else:
            # no target: the pv slot's object (the one that may cut in) counts only while it
            # is ahead; an empty slot keeps the last object's values, and braking towards
            # the old speed of a vehicle the CCHD has passed let that vehicle, replayed
            # without reacting, run into the CCHD from behind
            closing = row[pv_x] > plant.x_m and plant.v_mps > row[pv_v]
        command = driver.command(closing)
        if k % _SETTLED_EVERY == 0 and command == 0.0 and a_out == 0.0 and \
                _settled(world, row, plant, driver):
            break  # nothing left that could change the outcome
        driver.advance(step_s)
        row = world.step(plant.x_m, plant.v_mps, plant.a_mps2)
        plant.advance(a_out, step_s)  # the step's sensing is ``sensed`` (no overlap)
        a_out = command
    return CchdOutcome(False, None, None, min_gap, driver.brake_at_s)


#: How often (steps) simulate_cchd_world asks whether the rest of the run is settled.
_SETTLED_EVERY = 25


def _settled(world, row, plant: Plant, driver: CchdDriver) -> bool:
    """The CCHD's outcome can no longer change (its commands being 0): it drives on at a
    constant speed (no actuator or vehicle acceleration, no resistance), every later row
    is this one (Traffic.settled), and this row has no object in the lane (no target, no
    contact), no braking lead vehicle and no lateral movement that makes the driver
    perceive a risk, so the driver never brakes."""
    from mil.sim.traffic import COLUMNS

    col = COLUMNS.index
    return (driver.risk_at_s is None and plant.a_act_mps2 == 0.0
            and plant.a_mps2 == 0.0 and plant.resistance_mps2(plant.v_mps) == 0.0
            and row[col("pv_in_lane")] == 0.0 and row[col("leader_in_lane")] == 0.0
            and row[col("lead_accel_mps2")] > -LEAD_DECEL_RISK_MPS2
            and driver.lateral0_m is not None
            and row[col("threat_movement_m")] - driver.lateral0_m <= driver.params.wander_m
            and world.settled(plant.v_mps))


def r157_ttc_note(trace: Trace) -> str:
    """R157 §5.2.5.2's TTC at 0.3 m intrusion against its bound, as a sentence."""
    intrusion = trace.full("pv_intrusion_m")
    idx = np.flatnonzero(intrusion >= R157_INTRUSION_M)
    if not idx.size:
        return "the PV never intrudes 0.3 m"
    i = int(idx[0])
    d = trace.full("pv_d_m")[i] if "pv_d_m" in trace.signals else math.nan
    closing = trace.full("v_mps")[i] - trace.full("pv_v_mps")[i]
    ttc = d / closing if closing > 0 else math.inf
    bound = max(closing, 0.0) / (2 * R157_DECEL_MPS2) + R157_DELAY_S
    verdict = "avoidance required" if ttc > bound else "no avoidance required"
    return f"R157 TTC at 0.3 m intrusion {ttc:.2f} s vs {bound:.2f} s: {verdict}"


def cchd_avoidability(trace: Trace, _opts: dict) -> tuple[float, str, dict]:
    """1 when the CCHD avoids a collision the system under test has, else 0; the details
    say whether the CCHD collided (``cchd_collided``: the report's CCHD-preventable region
    is where it did not)."""
    cchd = simulate_cchd(trace)
    note = r157_ttc_note(trace)
    facts = trace.collision_facts()
    if cchd.collided:
        what = (f"CCHD cannot avoid (contact at t = {cchd.contact_t_s:.2f} s, "
                f"{cchd.impact_speed_mps:.2f} m/s): no avoidability requirement")
        if facts:
            what += f"; the system collided at t = {facts[0]:.2f} s"
        return 0.0, f"{what}; {note}", {"cchd_collided": True}
    braking = (f"braking from t = {cchd.brake_at_s:.2f} s" if cchd.brake_at_s is not None
               else "no risk perceived")
    what = f"CCHD avoids (min gap to the PV {cchd.min_gap_to_pv_m:.2f} m, {braking})"
    if facts:
        return 1.0, f"{what}, but the system collided at t = {facts[0]:.2f} s " \
                    f"({facts[1]:.2f} m/s); {note}", {"cchd_collided": False}
    return 0.0, f"{what}; the system avoids it too; {note}", {"cchd_collided": False}
