"""Plant core: exact lag dynamics, limits, sensor."""
from __future__ import annotations

import math

import pytest

from fmus.plant.plant_core import (
    TIME_SENTINEL_S,
    Plant,
    PlantParams,
    Vehicle,
    bumper_distance_m,
    sense,
)


def _fine_euler(u, a0, v0, t_end, tau=0.5, n=200_000):
    """Independent reference: explicit Euler with a tiny step."""
    dt = t_end / n
    x, v, a = 0.0, v0, a0
    for _ in range(n):
        x += v * dt
        v += a * dt
        a += (u - a) / tau * dt
    return x, v, a


def test_lag_matches_fine_integration():
    plant = Plant(PlantParams(), x0_m=0.0, v0_mps=20.0, a0_mps2=0.5)
    plant.step(-2.0, 1.0)
    x, v, a = _fine_euler(-2.0, 0.5, 20.0, 1.0)
    assert plant.x_m == pytest.approx(x, abs=1e-4)
    assert plant.v_mps == pytest.approx(v, abs=1e-4)
    assert plant.a_mps2 == pytest.approx(a, abs=1e-4)


def test_result_does_not_depend_on_step_size():
    coarse = Plant(v0_mps=25.0)
    fine = Plant(v0_mps=25.0)
    coarse.step(1.5, 0.4)
    for _ in range(10):
        fine.step(1.5, 0.04)
    assert coarse.get_state() == pytest.approx(fine.get_state(), rel=1e-12, abs=1e-12)


def test_time_constant_is_tau():
    plant = Plant(PlantParams(tau_s=0.8), v0_mps=20.0)
    plant.step(1.0, 0.8)
    assert plant.a_mps2 == pytest.approx(1.0 - math.exp(-1.0), rel=1e-12)


def test_speed_never_negative_and_stops_exactly():
    plant = Plant(v0_mps=1.0)
    for _ in range(100):
        plant.step(-8.0, 0.04)
        assert plant.v_mps >= 0.0
    assert plant.v_mps == 0.0
    assert plant.a_mps2 == 0.0  # brakes hold at standstill
    # stopping distance from 1 m/s, bounded by the instantaneous-braking distance v^2/(2*8)
    assert plant.x_m > 1.0 / 16.0


def test_command_saturates_at_actuator_limits():
    plant = Plant(PlantParams(a_min_mps2=-6.0, a_max_mps2=3.0), v0_mps=20.0)
    for _ in range(200):
        plant.step(50.0, 0.04)
    assert plant.a_mps2 == pytest.approx(3.0, rel=1e-6)
    for _ in range(100):  # 4 s: still moving (from more than 40 m/s)
        plant.step(-50.0, 0.04)
    assert plant.v_mps > 0.0
    assert plant.a_mps2 == pytest.approx(-6.0 + 9.0 * math.exp(-4.0 / 0.5), abs=1e-6)


def test_resistances_slow_the_vehicle():
    free = Plant(v0_mps=30.0)
    loaded = Plant(PlantParams(rolling_coeff=0.01, drag_per_m=3e-4, grade_rad=0.02),
                   v0_mps=30.0)
    for _ in range(100):
        free.step(0.0, 0.04)
        loaded.step(0.0, 0.04)
    assert free.v_mps == pytest.approx(30.0)
    assert loaded.v_mps < free.v_mps - 1.0


def test_sensor_picks_nearest_in_lane_vehicle_ahead():
    leader = Vehicle(100.0, 25.0, 4.0, True)
    pv = Vehicle(50.0, 28.0, 4.0, True)
    s = sense(0.0, 30.0, 4.6, (leader, pv))
    assert s.has_target
    assert s.gap_m == pytest.approx(50.0 - 2.0 - 2.3)
    assert s.v_rel_mps == pytest.approx(-2.0)
    assert s.ttc_s == pytest.approx(s.gap_m / 2.0)
    assert s.thw_s == pytest.approx(s.gap_m / 30.0)
    # the PV in the other lane is ignored
    s2 = sense(0.0, 30.0, 4.6, (leader, pv._replace(in_lane=False)))
    assert s2.gap_m == pytest.approx(100.0 - 2.0 - 2.3)
    assert s2.v_rel_mps == pytest.approx(-5.0)


def test_sensor_without_target_and_when_opening():
    none = sense(0.0, 30.0, 4.6, (Vehicle(1e4, 30.0, 4.0, True),), sensor_range_m=200.0)
    assert not none.has_target and none.gap_m == 200.0
    assert none.ttc_s == TIME_SENTINEL_S and none.thw_s == TIME_SENTINEL_S
    opening = sense(0.0, 30.0, 4.6, (Vehicle(30.0, 35.0, 4.0, True),))
    assert opening.has_target and opening.ttc_s == TIME_SENTINEL_S


def test_collision_is_latched_by_step():
    plant = Plant(v0_mps=30.0)
    pv = Vehicle(3.0, 20.0, 4.0, True)  # overlapping the SV
    assert plant.sense(None, pv).overlap
    assert not plant.collided  # sense() changes nothing
    plant.step(0.0, 0.04, None, pv)
    assert plant.collided
    plant.step(0.0, 0.04, None, None)
    assert plant.collided


def test_bumper_distance_signed():
    assert bumper_distance_m(0.0, 4.0, 10.0, 4.0) == pytest.approx(6.0)
    assert bumper_distance_m(0.0, 4.0, -10.0, 4.0) == pytest.approx(-14.0)


@pytest.mark.parametrize("kwargs, field", [
    ({"tau_s": 0.0}, "tau_s"), ({"tau_s": float("nan")}, "tau_s"),
    ({"a_min_mps2": 1.0}, "a_min_mps2"), ({"length_m": -1.0}, "length_m"),
])
def test_bad_parameters_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        Plant(PlantParams(**kwargs))


def test_bad_inputs_raise():
    plant = Plant(v0_mps=10.0)
    with pytest.raises(ValueError, match="a_cmd_mps2"):
        plant.step(float("nan"), 0.04)
    with pytest.raises(ValueError, match="pv_x_m"):
        plant.step(0.0, 0.04, None, (float("nan"), 1.0, 4.0, True))
    with pytest.raises(ValueError, match="v0_mps"):
        Plant(v0_mps=-1.0)


def test_standstill_noise_in_the_initial_speed_starts_at_rest():
    """A recorded standstill speed of -0.09 m/s (real highD noise) starts the plant at 0;
    the bound is the one the other cores use."""
    from fmus.controller.controller_core import SPEED_TOLERANCE_MPS as controller_tol
    from fmus.plant.plant_core import SPEED_TOLERANCE_MPS as plant_tol
    from fmus.predictor.predictor_core import SPEED_TOLERANCE_MPS as predictor_tol

    assert plant_tol == controller_tol == predictor_tol == 0.5
    plant = Plant(v0_mps=-0.09)
    assert plant.v_mps == 0.0
    plant.step(-1.0, 0.04)
    assert plant.v_mps == 0.0
