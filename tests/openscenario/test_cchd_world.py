"""The CCHD replayed in closed loop on an OpenSCENARIO storyboard (simulate_cchd_world).

Uses the R157 suite's 4.4.1 cut-in template (../shared/alks-scenarios); skipped without it.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from mil.criteria.avoidability import simulate_cchd_world
from mil.scenario.openscenario import OpenScenarioCase
from mil.sim.jobs import _scene, _world

SUITE = Path(__file__).resolve().parents[2] / ".." / "shared" / "alks-scenarios"
TEMPLATE = (SUITE / "logical_scenarios" / "concrete_scenarios"
            / "alks_scenario_4_4_1_cut_in_no_collision_template.xosc")

pytestmark = pytest.mark.skipif(not TEMPLATE.is_file(), reason="../shared/alks-scenarios is absent")


def _cchd(parameters: dict[str, str]):
    case = OpenScenarioCase(TEMPLATE, parameters)
    rows = int(round(case.duration_s / case.step_size_s)) + 1
    return simulate_cchd_world(_world(case, rows)(), _scene(case), case.step_size_s)


def test_the_cchd_stops_braking_for_a_cut_in_vehicle_it_has_passed():
    # A slow motorbike starts its cut-in 10 m ahead; the CCHD (60 km/h, 40 km/h faster)
    # perceives the risk but passes the motorbike before it is in the lane. The CCHD
    # then has nothing ahead: it must not keep braking towards the motorbike's old speed
    # (it did, down to 6.3 m/s, and the replayed motorbike ran into it from behind at
    # t = 15.04 s, counted as a CCHD collision at 0 m/s).
    out = _cchd({"Ego_InitSpeed_Ve0_kph": "60.0", "CutInVehicle_Model": "motorbike",
                 "CutInVehicle_InitPosition_RelativeLaneId": "-1",
                 "CutInVehicle_RelativeInitSpeed_Ve0_Vo0_kph": "-40.0",
                 "CutInVehicle_HeadwayDistanceTrigger_dx0_m": "10.0",
                 "CutInVehicle_LaneChange_MaxLateralVelocity_Vy_mps": "1.5",
                 "CutInVehicle_Acceleration_Rate_mps2": "-1.5"})
    assert out.brake_at_s is not None  # the risk was perceived
    assert not out.collided


def test_the_cchd_still_cannot_avoid_the_unavoidable_cut_in_defaults():
    # 4.4.1's template with 4.4.2's defaults (cut-in 10 m ahead at 3 m/s, 20 km/h slower)
    out = _cchd({"CutInVehicle_InitPosition_RelativeLaneId": "1",
                 "CutInVehicle_HeadwayDistanceTrigger_dx0_m": "10.0",
                 "CutInVehicle_LaneChange_MaxLateralVelocity_Vy_mps": "3.0"})
    assert out.collided and out.impact_speed_mps > 4.0


def test_a_settled_world_ends_the_cchd_early_with_the_same_outcome(monkeypatch):
    # dx0 = 0: the cut-in never starts (a freespace distance below 0) and the CCHD passes
    # the slower vehicle; from then on nothing can change its outcome, so the 300 s run
    # ends once that is so, with what the whole run gives
    from mil.criteria import avoidability

    params = {"CutInVehicle_HeadwayDistanceTrigger_dx0_m": "0.0",
              "CutInVehicle_RelativeInitSpeed_Ve0_Vo0_kph": "-20.0"}
    calls = []
    real = avoidability._settled
    monkeypatch.setattr(avoidability, "_settled", lambda *a: calls.append(real(*a)) or calls[-1])
    early = _cchd(params)
    assert calls[-1] and len(calls) < 100  # ended after a fraction of the 7,500 steps
    monkeypatch.setattr(avoidability, "_settled", lambda *a: False)
    assert early == _cchd(params)
