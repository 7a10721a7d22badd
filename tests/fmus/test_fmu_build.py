"""Build: model descriptions valid by fmpy's validator, content-hash cache, CLI."""
from __future__ import annotations

import hashlib
import shutil
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmus.build import build_all_results
from fmus.predictor.predictor_core import write_random_resources
from mil.cli import main


@pytest.mark.parametrize("name", ["plant", "predictor", "controller", "driver"])
def test_fmu_passes_fmpy_validation(fmu_paths, name):
    assert validate_fmu(str(fmu_paths[name])) == []


@pytest.mark.parametrize("name", ["plant", "predictor", "controller", "driver"])
def test_model_description_is_complete(fmu_paths, name):
    md = read_model_description(str(fmu_paths[name]))
    assert md.coSimulation.canGetAndSetFMUstate
    assert md.coSimulation.canSerializeFMUstate
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert {u.variable.name for u in md.outputs} == {v.name for v in outputs}
    assert {u.variable.name for u in md.initialUnknowns} == {v.name for v in outputs}
    for u in md.outputs:
        assert u.dependencies is not None  # explicit, so importers see no algebraic loop
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit, v.name
        else:
            assert v.variability in ("fixed", "tunable", "discrete"), v.name


def test_controller_and_predictor_outputs_have_no_feedthrough(fmu_paths):
    for name in ("controller", "predictor", "driver"):
        md = read_model_description(str(fmu_paths[name]))
        assert all(u.dependencies == [] for u in md.outputs)
    plant = read_model_description(str(fmu_paths["plant"]))
    deps = {u.variable.name: {d.name for d in u.dependencies} for u in plant.outputs}
    assert deps["x_m"] == set() and deps["v_mps"] == set() and deps["a_mps2"] == set()
    assert "a_cmd_mps2" not in set().union(*deps.values())  # no loop with the controller
    assert deps["pv_d_m"] == {"pv_x_m", "pv_length_m"}
    assert "leader_x_m" in deps["gap_m"]


def test_module_names_are_unique_per_fmu(fmu_paths):
    seen: dict[str, str] = {}
    for name, path in fmu_paths.items():
        with zipfile.ZipFile(path) as zf:
            names = zf.namelist()
            module = zf.read("resources/slavemodule.txt").decode().strip()
        assert module == f"mil_{name}_fmu"
        top = {n.split("/")[1] for n in names if n.startswith("resources/")
               and n.count("/") == 1 and n.endswith(".py")}
        for mod in top:
            assert mod not in seen, f"{mod} in both {seen.get(mod)} and {name}"
            seen[mod] = name
    assert {"plant_core.py", "controller_core.py", "predictor_core.py"} <= set(seen)


def test_predictor_weights_are_inside_the_fmu(fmu_paths):
    with zipfile.ZipFile(fmu_paths["predictor"]) as zf:
        assert {"resources/lstm/weights.npz", "resources/lstm/meta.json"} <= set(zf.namelist())


def test_cache_reuses_unchanged_and_rebuilds_changed(tmp_path):
    res = write_random_resources(tmp_path / "res", hidden=16, head_units=0, seed=1)
    out = tmp_path / "out"
    first = {r.name: r for r in build_all_results(out, predictor_resources=res)}
    assert all(r.rebuilt for r in first.values())
    again = {r.name: r for r in build_all_results(out, predictor_resources=res)}
    assert not any(r.rebuilt for r in again.values())
    write_random_resources(res, hidden=16, head_units=0, seed=2)  # new weights
    third = {r.name: r for r in build_all_results(out, predictor_resources=res)}
    assert third["predictor"].rebuilt and third["predictor"].digest != first["predictor"].digest
    assert not third["plant"].rebuilt and not third["controller"].rebuilt
    forced = build_all_results(out, force=True, predictor_resources=res, names=["plant"])
    assert forced[0].rebuilt


def test_missing_predictor_resources_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="weights.npz"):
        build_all_results(tmp_path / "out", predictor_resources=tmp_path / "nothing")


def test_mil_build_command(tmp_path, capsys, predictor_resources):
    res = tmp_path / "res"
    shutil.copytree(predictor_resources, res)
    out = tmp_path / "fmus"
    assert main(["build", "--out", str(out), "--predictor-resources", str(res)]) == 0
    text = capsys.readouterr().out
    assert text.count("built ") == 4
    assert main(["build", "--out", str(out), "--predictor-resources", str(res)]) == 0
    assert capsys.readouterr().out.count("reused") == 4
    assert sorted(p.name for p in out.glob("*.fmu")) == ["controller.fmu", "driver.fmu",
                                                         "plant.fmu", "predictor.fmu"]
    assert main(["build", "--out", str(out), "--predictor-resources",
                 str(tmp_path / "missing")]) == 2
    assert "weights.npz" in capsys.readouterr().err


def test_two_forced_builds_give_byte_identical_fmus(tmp_path, capsys, predictor_resources):
    out = tmp_path / "fmus"
    args = ["build", "--force", "--out", str(out), "--predictor-resources",
            str(predictor_resources)]
    assert main(args) == 0
    first = {p.name: p.read_bytes() for p in out.glob("*.fmu")}
    printed = capsys.readouterr().out
    assert main(args) == 0
    second = {p.name: p.read_bytes() for p in out.glob("*.fmu")}
    assert capsys.readouterr().out == printed  # the same SHA-256 printed
    assert sorted(first) == ["controller.fmu", "driver.fmu", "plant.fmu", "predictor.fmu"]
    assert first == second
    for name, data in first.items():  # what is printed is the file's SHA-256
        assert f"sha256 {hashlib.sha256(data).hexdigest()}" in printed, name
    with zipfile.ZipFile(out / "plant.fmu") as zf:
        names = zf.namelist()
        assert names == sorted(names)
        assert {i.date_time for i in zf.infolist()} == {(1980, 1, 1, 0, 0, 0)}
