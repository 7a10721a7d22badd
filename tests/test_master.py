"""mil.sim.master: the fmpy co-simulation against the in-process loop of the same cores."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mil_run_support import built_fmus, make_cutin, nan_predictor_fmu, systems_available

from mil.errors import ValidationError
from mil.scenario import load_scenario
from mil.sim.fmu_cache import load_fmu
from mil.sim.master import CoSimulation
from mil.sim.reference import run_in_process
from mil.sim.system import SYSTEMS_DIR, load_system

WALL_CLOCK = {"controller.solve_time_s"}  # a measurement of wall time by definition


@pytest.fixture(scope="module")
def cutin(tmp_path_factory) -> object:
    folder = tmp_path_factory.mktemp("scenarios")
    return load_scenario(make_cutin(folder, "cutin_master", gap_at_lc_m=12.0, v_sv_mps=28.0,
                                    v_pv_mps=24.0, duration_s=8.0))


@pytest.mark.parametrize("name", ["mpc", "human", "lstm", "lstm_mpc", "cchd", "mpc_idm",
                                  "mpc_cchd", "mpc_human", "mpc_persistence"])
def test_fmu_loop_equals_in_process_loop(name, cutin):
    if name not in systems_available():
        pytest.skip("the predictor FMU needs trained weights in fmus/predictor/resources")
    binding = CoSimulation(load_system(name), built_fmus()).bind(cutin)
    fmu = binding.simulate()
    ref = run_in_process(binding)
    assert fmu.status == "ok", fmu.message
    assert fmu.steps == ref.steps
    # the recorded "human" keeps 28 m/s into the 24 m/s PV: the collision ends both runs
    assert fmu.steps == (150 if name == "human" else 200), fmu.message
    assert fmu.message == ref.message
    assert set(fmu.outputs) == set(ref.outputs)
    for key in sorted(set(fmu.outputs) - WALL_CLOCK):
        np.testing.assert_array_equal(fmu.outputs[key], ref.outputs[key], err_msg=key)
    # the loop is closed: the SV reacts to the cut-in (not a replay of its start speed)
    if name != "human":
        assert fmu.outputs["plant.v_mps"].min() < 27.0


def test_same_inputs_give_the_same_bytes(cutin):
    cosim = CoSimulation(load_system("mpc"), built_fmus())
    a, b = cosim.run(cutin), cosim.run(cutin)
    for key in sorted(set(a.outputs) - WALL_CLOCK):
        assert a.outputs[key].tobytes() == b.outputs[key].tobytes(), key


def test_fmus_are_extracted_once_per_process():
    paths = built_fmus()
    first = load_fmu("plant", paths["plant"])
    assert load_fmu("plant", paths["plant"]) is first
    c1 = CoSimulation(load_system("mpc"), paths)
    c2 = CoSimulation(load_system("human"), paths)
    assert c1.loaded["plant"] is c2.loaded["plant"]


def _tau_from_scenario_system(tmp_path: Path) -> Path:
    """The mpc system with the plant's actuator lag taken from the scenario file."""
    text = (SYSTEMS_DIR / "mpc.yaml").read_text()
    text = text.replace("      length_m: scenario.sv.length_m\n",
                        "      length_m: scenario.sv.length_m\n"
                        "      tau_s: scenario.cutin.plant_tau_s\n", 1)
    path = tmp_path / "mpc_tau.yaml"
    path.write_text(text.replace("name: mpc", "name: mpc_tau"))
    return path


def test_fmu_error_ends_the_run_with_the_fmus_message(tmp_path):
    system = load_system(_tau_from_scenario_system(tmp_path))
    cosim = CoSimulation(system, built_fmus())
    bad = load_scenario(make_cutin(tmp_path, "cutin_bad_tau", cutin={"plant_tau_s": 0.0}))
    good = load_scenario(make_cutin(tmp_path, "cutin_good_tau", cutin={"plant_tau_s": 0.5}))
    res = cosim.run(bad)
    assert res.status == "error"
    assert res.message.startswith("plant:")
    assert "tau_s" in res.message and "> 0" in res.message  # the plant's own ValueError
    assert res.steps == 0
    # the failed instances were terminated and freed: the next run works
    ok = cosim.run(good)
    assert ok.status == "ok", ok.message
    assert ok.steps == int(round(good.duration_s / good.step_size_s))


def test_a_reference_the_scenario_lacks_is_reported_with_system_file_and_field(tmp_path):
    system = load_system(_tau_from_scenario_system(tmp_path))
    cosim = CoSimulation(system, built_fmus())
    scenario = load_scenario(make_cutin(tmp_path, "cutin_no_tau"))  # no cutin.plant_tau_s
    with pytest.raises(ValidationError) as info:
        cosim.bind(scenario)
    (problem,) = info.value.problems
    assert problem.file == str(system.path)
    assert problem.field == "fmus.plant.parameters.tau_s"
    assert "scenario.cutin.plant_tau_s" in problem.message


def test_absent_leader_uses_the_declared_default(tmp_path):
    scenario = load_scenario(make_cutin(tmp_path, "cutin_no_leader", leader=False))
    res = CoSimulation(load_system("mpc"), built_fmus()).run(scenario)
    assert res.status == "ok", res.message
    # before the lane change nothing is ahead in lane
    assert res.signals["has_target"][0] == 0


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning",
                            "ignore:invalid value encountered:RuntimeWarning")
def test_nan_output_ends_the_run_as_an_error(tmp_path, cutin):
    """Finite weights that overflow float32 in the LSTM gates: inf - inf = NaN predictions."""
    bad = nan_predictor_fmu(tmp_path)
    fmus = {**built_fmus(), "predictor": bad}
    result = CoSimulation(load_system("lstm"), fmus).run(cutin)
    assert result.status == "error"
    assert result.message.startswith("NaN output predictor.a_pred_next")
    assert "at t = 0.04 s" in result.message
    assert result.steps == 1
    # the instances were freed: the same process runs the good predictor afterwards
    assert CoSimulation(load_system("lstm"), built_fmus()).run(cutin).status == "ok"
