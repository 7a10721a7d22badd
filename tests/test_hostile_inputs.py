"""Hostile scenario, trajectory, system and highD files, bad predictor weights and
checkpoints: each is a clear error (exit 2) naming the file and the field, no traceback,
bounded output and memory (measured in the subprocess), and valid runs beside the bad
files are all reported (one `--keep-going` run over every bad scenario at once)."""
from __future__ import annotations

import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
import yaml
from hostile_support import (
    alias_bomb,
    copy_fmus,
    edit_csv_column,
    junit_well_formed,
    mil_run,
    replace_top_field_with_bomb,
    results,
    run_mil,
    with_field,
)
from mil_run_support import built_fmus, make_cutin

FIXTURE_HIGHD = Path(__file__).resolve().parent / "fixtures" / "highd"


@pytest.fixture(scope="module")
def fmus(tmp_path_factory) -> Path:
    """A --fmus folder with the plant (the `human` system needs nothing else)."""
    return copy_fmus(built_fmus(), tmp_path_factory.mktemp("fmus"))


def _scenario(folder: Path, name: str) -> Path:
    return make_cutin(folder, name, duration_s=3.0, t_lc_s=1.0)


@dataclass
class Case:
    """A bad scenario: ``make(folder)`` writes it and returns the expected names."""

    make: Callable[[Path], tuple[str, ...]]
    env: dict = field(default_factory=dict)
    extra: tuple[str, ...] = ()
    batch: bool = True  # also part of the --keep-going run beside valid scenarios
    absent: tuple[str, ...] = ()


def _bomb_in(key: str):
    def make(folder: Path) -> tuple[str, ...]:
        p = replace_top_field_with_bomb(_scenario(folder, f"bomb_{key}"), key)
        return p.name, "line", "aliases"
    return make


def _field(keys: list[str], value, *names: str):
    def make(folder: Path) -> tuple[str, ...]:
        p = with_field(_scenario(folder, "field_" + "_".join(keys)), keys, value)
        return (p.name, *names)
    return make


def _huge_name(n: int):
    def make(folder: Path) -> tuple[str, ...]:
        p = with_field(_scenario(folder, f"huge_{n}"), ["name"], "<" * n)
        return (p.name, "MIL_MAX_SCENARIO_MB") if n > 2**20 else (p.name, "name", "characters")
    return make


def _raw(text: str | bytes, *names: str):
    def make(folder: Path) -> tuple[str, ...]:
        p = folder / "raw.yaml"
        (p.write_bytes if isinstance(text, bytes) else p.write_text)(text)
        return ("raw.yaml", *names)
    return make


def _special(kind: str):
    def make(folder: Path) -> tuple[str, ...]:
        p = folder / f"{kind}.yaml"
        if kind == "fifo":
            os.mkfifo(p)
            return p.name, "FIFO"
        if kind == "zero":
            p.symlink_to("/dev/zero")
            return p.name, "character device"
        p.mkdir()
        return p.name, "folder"
    return make


def _trajectory(where: str):
    def make(folder: Path) -> tuple[str, ...]:
        p = _scenario(folder, f"traj_{where}")
        csv = p.with_suffix(".csv")
        outside = folder.parent / f"outside_{where}.csv"
        shutil.copy(csv, outside)
        target = {"dotdot": f"../{outside.name}", "absolute": "/etc/passwd",
                  "symlink": "link.csv", "fifo": "fifo.csv", "zero": "/dev/zero"}[where]
        if where == "symlink":
            (folder / "link.csv").symlink_to(outside)
        if where == "fifo":
            os.mkfifo(folder / "fifo.csv")
        with_field(p, ["trajectory"], target)
        if where == "fifo":
            return p.name, "fifo.csv", "FIFO"
        if where == "zero":
            return "/dev/zero", "character device"
        return p.name, "trajectory", "outside the scenario's folder"
    return make


def _cell(column: str, value: str, *names: str):
    def make(folder: Path) -> tuple[str, ...]:
        p = _scenario(folder, f"cell_{column}_{len(value)}")
        edit_csv_column(p.with_suffix(".csv"), column, 3, value)
        return (p.with_suffix(".csv").name, column, *names)
    return make


CASES = {
    "schema_alias_bomb": Case(_bomb_in("schema")),
    "name_alias_bomb": Case(_bomb_in("name")),
    "name_5mb_over_the_size_limit": Case(_huge_name(5 * 2**20)),
    "name_500kb_shortened": Case(_huge_name(500_000)),
    "name_with_control_characters": Case(_field(["name"], "cut\x1b[31min", "name", "\\x1b")),
    "nested_1000_levels": Case(_raw("criteria: " + "[" * 1000 + "]" * 1000 + "\n",
                                    "nested deeper")),
    "recursive_alias": Case(_raw("description: &d [*d]\n", "aliases")),
    "not_utf8": Case(_raw(b"name: \xff\xfe\n", "UTF-8")),
    "fifo_scenario": Case(_special("fifo")),
    "dev_zero_scenario": Case(_special("zero")),
    "folder_named_yaml": Case(_special("dir")),
    "trajectory_dotdot": Case(_trajectory("dotdot")),
    "trajectory_absolute": Case(_trajectory("absolute"), absent=("root:",)),
    "trajectory_symlink_out": Case(_trajectory("symlink")),
    "trajectory_fifo": Case(_trajectory("fifo")),
    "trajectory_dev_zero_even_when_allowed": Case(
        _trajectory("zero"), extra=("--allow-external-trajectories",), batch=False),
    "trajectory_over_the_size_limit": Case(
        lambda f: (_scenario(f, "big").with_suffix(".csv").name, "MIL_MAX_TRAJECTORY_MB"),
        env={"MIL_MAX_TRAJECTORY_MB": "0.001"}, batch=False),
    "trajectory_300kb_cell_shortened": Case(_cell("pv_x_m", "x" * 300_000, "characters")),
    "trajectory_speed_1e6": Case(_cell("pv_v_mps", "1e6", "out of range")),
    "trajectory_position_1e308": Case(_cell("sv_x_m", "1e308", "out of range")),
    "sv_x0_1e308": Case(_field(["sv", "x0_m"], 1e308, "sv.x0_m", "out of range")),
    "sv_speed_1e6": Case(_field(["sv", "v0_mps"], 1e6, "sv.v0_mps", "out of range")),
    "cutin_metric_1e300": Case(_field(["cutin", "gap_m"], 1e300, "cutin.gap_m")),
    "criterion_threshold_1e300": Case(_field(["criteria", "min_gap_m", "threshold"], 1e300,
                                             "criteria.min_gap_m.threshold")),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_scenario_is_a_clear_error(name, tmp_path, fmus):
    case = CASES[name]
    folder = tmp_path / "in"
    folder.mkdir()
    names = case.make(folder)
    res = mil_run([folder], fmus, tmp_path / "out", *case.extra, env=case.env)
    res.check(2, names, case.absent)
    assert not (tmp_path / "out").exists()  # bad input: nothing written


def test_valid_runs_beside_every_bad_scenario_are_all_reported(tmp_path, fmus):
    patterns, bad_files = [], 0
    for name, case in sorted(CASES.items()):
        if case.batch:
            folder = tmp_path / name
            folder.mkdir()
            case.make(folder)
            patterns.append(folder)
            bad_files += 1
    good = tmp_path / "good"
    good.mkdir()
    patterns += [_scenario(good, "valid_a"), _scenario(good, "valid_b")]
    out = tmp_path / "out"
    res = mil_run(patterns, fmus, out, "--keep-going")
    res.check(2)
    doc = results(out)
    assert sorted(r["scenario"] for r in doc["results"]) == ["valid_a", "valid_b"]
    assert all(r["status"] in ("PASS", "FAIL") for r in doc["results"])
    assert len({e["file"] for e in doc["input_errors"]}) == bad_files
    assert doc["run"]["state"] == "complete"
    junit_well_formed(out / "junit.xml")  # control characters of a bad name escaped


def test_an_external_trajectory_runs_when_the_user_allows_it(tmp_path, fmus):
    folder = tmp_path / "in"
    folder.mkdir()
    _trajectory("dotdot")(folder)
    res = mil_run([folder], fmus, tmp_path / "out", "--allow-external-trajectories")
    assert res.rc in (0, 1), res.err
    assert [r["scenario"] for r in results(tmp_path / "out")["results"]] == ["traj_dotdot"]


# --- system files ---------------------------------------------------------------------------


def _system_file(folder: Path, edit: str) -> tuple[Path, tuple[str, ...]]:
    from mil.sim.system import SYSTEMS_DIR

    p = folder / "sys.yaml"
    if edit == "fifo":
        os.mkfifo(p)
        return p, ("sys.yaml", "FIFO")
    text = (SYSTEMS_DIR / "human.yaml").read_text()
    if edit == "order_bomb":
        doc = yaml.safe_load(text)
        doc.pop("order", None)
        p.write_text(alias_bomb().replace("bomb:", "order:") + yaml.safe_dump(doc))
        return p, ("sys.yaml", "aliases")
    if edit == "long_name":
        doc = yaml.safe_load(text)
        doc["name"] = "x-" * 400_000
        p.write_text(yaml.safe_dump(doc))
        return p, ("sys.yaml", "name", "characters")
    p.write_text(text)
    return p, ("sys.yaml", "MIL_MAX_SYSTEM_MB")


@pytest.mark.parametrize("edit", ["dev_zero", "fifo", "order_bomb", "long_name", "over_limit"])
def test_bad_system_file_is_a_clear_error(edit, tmp_path, fmus):
    scenario = _scenario(tmp_path, "ok")
    if edit == "dev_zero":
        system, names = Path("/dev/zero"), ("/dev/zero", "character device")
    else:
        system, names = _system_file(tmp_path, edit)
    env = {"MIL_MAX_SYSTEM_MB": "0.0001"} if edit == "over_limit" else None
    res = mil_run([scenario], fmus, tmp_path / "out", system=str(system), env=env)
    res.check(2, names)


# --- highD recordings -----------------------------------------------------------------------


def _highd(tmp_path: Path, edit: str) -> tuple[Path, tuple[str, ...], dict]:
    folder = tmp_path / "highd"
    shutil.copytree(FIXTURE_HIGHD, folder)
    tracks = next(folder.glob("*_tracks.csv"))
    if edit == "over_limit":
        return folder, (tracks.name, "MIL_MAX_HIGHD_MB"), {"MIL_MAX_HIGHD_MB": "0.01"}
    if edit == "fifo":
        meta = next(folder.glob("*_tracksMeta.csv"))
        meta.unlink()
        os.mkfifo(meta)
        return folder, (meta.name, "FIFO"), {}
    value = {"huge_field": "y" * 300_000, "velocity_1e308": "1e308"}[edit]
    edit_csv_column(tracks, "xVelocity", 5, value)
    names = ("characters",) if edit == "huge_field" else ("plausible range",)
    return folder, (tracks.name, "xVelocity", *names), {}


@pytest.mark.parametrize("edit", ["over_limit", "fifo", "huge_field", "velocity_1e308"])
def test_bad_highd_recording_is_a_clear_error(edit, tmp_path):
    folder, names, env = _highd(tmp_path, edit)
    res = run_mil(["extract", folder, "--out", tmp_path / "out", "--no-cache"], env=env)
    res.check(2, names)


# --- predictor weights and checkpoints ------------------------------------------------------


def test_object_array_weights_are_a_clear_error_and_nothing_is_built(tmp_path):
    from fmus.build import DEFAULT_PREDICTOR_RESOURCES

    resources = tmp_path / "res"
    resources.mkdir()
    np.savez(resources / "weights.npz", w=np.array([{"a": 1}, None], dtype=object))
    meta = DEFAULT_PREDICTOR_RESOURCES / "meta.json"
    (resources / "meta.json").write_text(meta.read_text() if meta.is_file() else "{}")
    res = run_mil(["build", "--out", tmp_path / "out", "--predictor-resources", resources])
    res.check(2, ("--predictor-resources", "res"))
    assert not (tmp_path / "out").exists()


def test_bad_checkpoint_is_a_clear_error_and_nothing_is_written(tmp_path):
    ckpts = tmp_path / "ckpts"
    ckpts.mkdir()
    (ckpts / "lstm_seed0.pt").write_bytes(b"PK\x03\x04 not a checkpoint" * 10)
    res = run_mil(["evaluate", "--out", tmp_path / "out", "--checkpoints", ckpts,
                   "--model", "lstm", "--seeds", "0", "--no-progress"])
    res.check(2, ("lstm_seed0.pt",))
    assert not (tmp_path / "out").exists()
