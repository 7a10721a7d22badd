"""The master's stepping loop in C (mil.sim.stepper) gives what the Python loop
(mil.sim.exchange.PythonLoop) gives, bit for bit: outputs, steps, status and message, for
Python and native FMUs, to the end, to a collision, and at an FMU error or a NaN output."""
from __future__ import annotations

import dataclasses
import shutil

import pytest
from mil_run_support import built_fmus, make_cutin, nan_predictor_fmu, systems_available

from mil.scenario import load_scenario
from mil.sim import master, stepper
from mil.sim.master import CoSimulation
from mil.sim.system import load_system

pytestmark = pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None,
                                reason="no C compiler: the master runs the Python loop")
WALL_CLOCK = {"controller.solve_time_s"}  # a measurement of wall time by definition


@pytest.fixture(scope="module")
def cutin(tmp_path_factory):
    folder = tmp_path_factory.mktemp("scenarios")
    return load_scenario(make_cutin(folder, "cutin_loops", gap_at_lc_m=12.0, v_sv_mps=28.0,
                                    v_pv_mps=24.0, duration_s=8.0))


@pytest.fixture(scope="module")
def native_fmus(tmp_path_factory):
    from fmus.native.build import build_native_all

    out = tmp_path_factory.mktemp("native")
    return {r.name: r.path for r in build_native_all(out)}


def _both_loops(binding, monkeypatch):
    """(Python loop's result, C loop's result) of one bound scenario."""
    results = []
    for mode in ("python", "c"):
        monkeypatch.setenv("MIL_MASTER_LOOP", mode)
        stepper.reset()
        assert (stepper.library() is None) == (mode == "python")
        results.append(binding.simulate())
    stepper.reset()
    return results


def _assert_same(py, c):
    assert (c.status, c.message, c.steps) == (py.status, py.message, py.steps)
    assert set(c.outputs) == set(py.outputs)
    for key in sorted(set(py.outputs) - WALL_CLOCK):
        assert c.outputs[key].tobytes() == py.outputs[key].tobytes(), key


@pytest.mark.parametrize("kind", ["python", "native"])
@pytest.mark.parametrize("name", ["mpc", "lstm_mpc", "human", "mpc_idm"])
def test_c_loop_equals_python_loop(name, kind, cutin, native_fmus, monkeypatch):
    if name not in systems_available():
        pytest.skip("the predictor FMU needs trained weights in fmus/predictor/resources")
    fmus = {**built_fmus(), **(native_fmus if kind == "native" else {})}
    py, c = _both_loops(CoSimulation(load_system(name), fmus).bind(cutin), monkeypatch)
    assert py.status == "ok", py.message
    # the recorded "human" keeps 28 m/s into the 24 m/s PV: the collision ends both runs
    assert py.steps == (150 if name == "human" else 200)
    _assert_same(py, c)


def test_an_fmu_error_in_dostep_reads_the_same(tmp_path, native_fmus, monkeypatch):
    """The predictor consumes one frame per 0.04 s: a 0.05 s step fails its first doStep."""
    sc = load_scenario(make_cutin(tmp_path, "cutin_step", duration_s=4.0))
    sc = dataclasses.replace(sc, step_size_s=0.05)
    for fmus in (built_fmus(), {**built_fmus(), **native_fmus}):
        py, c = _both_loops(CoSimulation(load_system("lstm"), fmus).bind(sc), monkeypatch)
        assert py.status == "error" and py.message.startswith("predictor: ")
        assert "fmi2DoStep" in py.message and py.steps == 0
        _assert_same(py, c)


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning",
                            "ignore:invalid value encountered:RuntimeWarning")
def test_a_nan_output_reads_the_same(tmp_path, cutin, monkeypatch):
    bad = nan_predictor_fmu(tmp_path)
    binding = CoSimulation(load_system("lstm"), {**built_fmus(), "predictor": bad}).bind(cutin)
    py, c = _both_loops(binding, monkeypatch)
    assert py.message.startswith("NaN output predictor.a_pred_next") and py.steps == 1
    _assert_same(py, c)


def test_a_stop_request_interrupts_either_loop(cutin, monkeypatch):
    binding = CoSimulation(load_system("mpc"), built_fmus()).bind(cutin)
    master.request_stop()
    try:
        py, c = _both_loops(binding, monkeypatch)
    finally:
        master.clear_stop()
    assert py.status == "interrupted" and py.message == "interrupted at t = 0.00 s"
    _assert_same(py, c)


def test_the_library_is_compiled_once_into_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MIL_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("MIL_MASTER_LOOP", raising=False)
    stepper.reset()
    assert stepper.library() is not None
    [so] = (tmp_path / "master").glob("stepper-*.so")
    stamp = so.stat().st_mtime_ns
    stepper.reset()
    assert stepper.library() is not None
    assert so.stat().st_mtime_ns == stamp  # found, not compiled again
    stepper.reset()


def test_a_library_in_the_cache_that_does_not_load_is_compiled_afresh(tmp_path, monkeypatch):
    from fmus.native.build import find_compiler

    monkeypatch.setenv("MIL_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("MIL_MASTER_LOOP", raising=False)
    broken = tmp_path / "master" / stepper.library_name(find_compiler())
    broken.parent.mkdir(parents=True)
    broken.write_bytes(b"not a shared library")  # e.g. built for another machine
    stepper.reset()
    try:
        assert stepper.library() is not None
    finally:
        stepper.reset()


def test_without_a_compiler_the_python_loop_runs(tmp_path, cutin, monkeypatch):
    monkeypatch.setenv("MIL_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", "no-such-compiler")
    stepper.reset()
    try:
        assert stepper.library() is None
        assert CoSimulation(load_system("mpc"), built_fmus()).run(cutin).status == "ok"
    finally:
        stepper.reset()
