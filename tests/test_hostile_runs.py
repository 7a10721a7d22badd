"""Hostile FMUs, report folders, file names and faults of `mil run`: broken `--fmus`
archives are exit 2 naming the file before anything runs; report names never collide; a
report folder is locked, cleared of an earlier report only, and a write failure is a clear
error with a final results.json; SIGKILL leaves no process or temporary folder; a crashed
worker does not shrink the pool; the highD cache detects edited entries."""
from __future__ import annotations

import errno
import fcntl
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hostile_support import (
    alive,
    copy_fmus,
    corrupt_member,
    descendants,
    fmu_variant,
    junit_well_formed,
    mil_run,
    mil_temp_entries,
    results,
)
from mil_run_support import CrashOnUnpickle, built_fmus, make_cutin

from mil.report.names import page_name, trace_name

FIXTURE_HIGHD = Path(__file__).resolve().parent / "fixtures" / "highd"

XXE = (b'<?xml version="1.0"?><!DOCTYPE m [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
       b'<fmiModelDescription fmiVersion="2.0">&x;</fmiModelDescription>')
BOMB = (b'<?xml version="1.0"?><!DOCTYPE m [<!ENTITY a "aaaaaaaaaa">'
        + b"".join(f'<!ENTITY {c} "{("&" + p + ";") * 10}">'.encode()
                   for p, c in zip("abcdefgh", "bcdefghi", strict=True))
        + b']><fmiModelDescription fmiVersion="2.0">&i;</fmiModelDescription>')


@pytest.fixture(scope="module")
def fmus(tmp_path_factory) -> Path:
    return copy_fmus(built_fmus(), tmp_path_factory.mktemp("fmus"))


def _scenario(folder: Path, name: str = "ok", duration_s: float = 3.0) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    return make_cutin(folder, name, duration_s=duration_s, t_lc_s=1.0)


# --- prebuilt FMUs --------------------------------------------------------------------------


def _bad_fmus(folder: Path, good: Path, kind: str) -> tuple[str, ...]:
    plant = folder / "plant.fmu"
    if kind == "junk_unused":
        shutil.copy(good, plant)
        (folder / "junk.fmu").write_text("not an FMU")
        return "junk.fmu", "not a zip"
    if kind == "not_a_zip":
        plant.write_text("hello")
        return "plant.fmu", "not a zip"
    if kind == "symlink_to_text":
        (folder / "notes.txt").write_text("text")
        plant.symlink_to(folder / "notes.txt")
        return "plant.fmu", "not a zip"
    if kind == "directory":
        plant.mkdir()
        return "plant.fmu", "folder"
    if kind == "corrupt_member":
        shutil.copy(good, plant)
        corrupt_member(plant, "modelDescription.xml")
        return "plant.fmu", "corrupt"
    variants = {
        "no_model_description": ({"drop": "modelDescription.xml"}, "missing"),
        "malformed_xml": ({"replace": {"modelDescription.xml": b"<fmiModel"}}, "well-formed"),
        "xxe": ({"replace": {"modelDescription.xml": XXE}}, "DOCTYPE"),
        "xml_bomb": ({"replace": {"modelDescription.xml": BOMB}}, "DOCTYPE"),
        "absolute_member": ({"add": {"/tmp/mil-evil": b"x"}}, "outside"),
        "dotdot_member": ({"add": {"../../mil-evil": b"x"}}, "outside"),
    }
    kwargs, word = variants[kind]
    fmu_variant(good, plant, **kwargs)
    return "plant.fmu", word


@pytest.mark.parametrize("kind", ["junk_unused", "not_a_zip", "symlink_to_text", "directory",
                                  "corrupt_member", "no_model_description", "malformed_xml",
                                  "xxe", "xml_bomb", "absolute_member", "dotdot_member"])
def test_broken_fmus_are_bad_input_before_anything_runs(kind, tmp_path, fmus):
    folder = tmp_path / "fmus"
    folder.mkdir()
    names = _bad_fmus(folder, fmus / "plant.fmu", kind)
    res = mil_run([_scenario(tmp_path / "in")], folder, tmp_path / "out")
    res.check(2, names, absent=("root:",))
    assert not (tmp_path / "out").exists()


# --- report names and folders ---------------------------------------------------------------


def test_scenario_names_that_differ_only_in_dots_get_their_own_pages(tmp_path, fmus):
    names = ["dup", ".dup", "dup.", ".", ".."]
    paths = [_scenario(tmp_path / "in", n) for n in names]
    out = tmp_path / "out"
    res = mil_run(paths, fmus, out)
    assert res.rc in (0, 1), res.err
    doc = results(out)
    assert sorted(r["scenario"] for r in doc["results"]) == sorted(names)
    pages = {page_name(n) for n in names}
    traces = {trace_name(n, "human") for n in names}
    assert len(pages) == len(traces) == 5
    assert all((out / "scenarios" / p).is_file() for p in pages | traces)
    assert {r["trace_csv"] for r in doc["results"]} == {f"scenarios/{t}" for t in traces}


def test_a_240_character_name_runs_and_is_reported(tmp_path, fmus):
    name = "n" * 240
    out = tmp_path / "out"
    res = mil_run([_scenario(tmp_path / "in", name)], fmus, out)
    assert res.rc in (0, 1), res.err  # simulated fine: not an ERROR (exit 3)
    assert results(out)["results"][0]["status"] in ("PASS", "FAIL")
    assert (out / "scenarios" / page_name(name)).is_file()


def test_a_second_run_on_a_locked_out_folder_exits_2(tmp_path, fmus):
    out = tmp_path / "out"
    out.mkdir()
    with open(out / ".mil-run.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)  # as a run in progress holds it
        lock.write("4242\n")
        lock.flush()
        res = mil_run([_scenario(tmp_path / "in")], fmus, out)
    res.check(2, ("another `mil run`", "4242"))
    assert sorted(p.name for p in out.iterdir()) == [".mil-run.lock"]


def test_a_reused_out_folder_loses_the_earlier_report_but_not_other_files(tmp_path, fmus):
    out = tmp_path / "out"
    assert mil_run([_scenario(tmp_path / "a", "first")], fmus, out).rc in (0, 1)
    (out / "notes.txt").write_text("mine")
    (out / "scenarios" / "mine.csv").write_text("mine")
    res = mil_run([_scenario(tmp_path / "b", "second")], fmus, out)
    assert res.rc in (0, 1), res.err
    assert [r["scenario"] for r in results(out)["results"]] == ["second"]
    left = sorted(p.name for p in (out / "scenarios").iterdir())
    assert left == sorted(["mine.csv", page_name("second"), trace_name("second", "human")])
    assert (out / "notes.txt").read_text() == "mine"


@pytest.mark.parametrize("kind", ["a_file", "name_too_long"])
def test_an_unusable_out_is_a_clear_error(kind, tmp_path, fmus):
    out = tmp_path / ("x" * 300 if kind == "name_too_long" else "file")
    if kind == "a_file":
        out.write_text("not a folder")
    res = mil_run([_scenario(tmp_path / "in")], fmus, out)
    res.check(2, ("names a file",) if kind == "a_file" else ("file name too long",))


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EROFS, errno.EACCES])
def test_a_write_failure_mid_run_is_exit_2_with_a_final_results_json(code, tmp_path, fmus,
                                                                     monkeypatch, capsys):
    from mil.cli import main
    from mil.report import writer

    real = writer.atomic_write

    def failing(path: Path, text: str) -> None:  # the disk "fills up" at the first trace
        if path.suffix == ".csv":
            raise OSError(code, os.strerror(code), str(path))
        real(path, text)

    monkeypatch.setattr(writer, "atomic_write", failing)
    paths = [_scenario(tmp_path / "in", f"s{k}") for k in range(3)]
    out = tmp_path / "out"
    rc = main(["run", *map(str, paths), "--system", "human", "--fmus", str(fmus), "--out",
               str(out), "-j", "1", "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "cannot write the report" in err and "Traceback" not in err, err
    doc = results(out)
    assert doc["run"]["state"] == "failed" and "cannot write" in doc["run"]["error"]


def test_undecodable_bytes_in_file_and_folder_names(tmp_path, fmus):
    folder = tmp_path / os.fsdecode(b"in-\xe9")
    path = _scenario(folder, "cafe")
    renamed = folder / os.fsdecode(b"caf\xe9.yaml")
    path.rename(renamed)
    out = tmp_path / os.fsdecode(b"r\xe9port")
    res = mil_run([renamed], fmus, out)
    assert res.rc in (0, 1), res.err
    assert "Traceback" not in res.err
    assert "\\udce9" in res.out or "\\xe9" in res.out  # the printed path, escaped
    doc = results(out)
    assert doc["results"][0]["scenario"] == "cafe"
    junit_well_formed(out / "junit.xml")


def test_control_characters_in_a_file_name_keep_junit_well_formed(tmp_path, fmus):
    folder = tmp_path / "in"
    good = _scenario(folder, "good")
    bad = folder / "bad\x1b[31m\x07.yaml"
    bad.write_text("schema: nope\n")
    out = tmp_path / "out"
    res = mil_run([good, bad], fmus, out, "--keep-going")
    res.check(2, ("\\x1b[31m\\x07.yaml",))
    junit_well_formed(out / "junit.xml")
    assert [r["scenario"] for r in results(out)["results"]] == ["good"]


# --- workers ----------------------------------------------------------------------------


def test_sigkill_of_mil_run_leaves_no_process_and_no_temporary_folder(tmp_path):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    paths = [_scenario(tmp_path / "in", f"long{k}", duration_s=60.0) for k in range(4)]
    cmd = [sys.executable, "-m", "mil.cli", "run", *map(str, paths), "--system", "mpc",
           "--fmus", str(copy_fmus(built_fmus(), tmp_path / "fmus", ("plant", "controller"))),
           "--out", str(tmp_path / "out"), "-j", "2", "--no-progress"]
    proc = subprocess.Popen(cmd, env={**os.environ, "TMPDIR": str(tmp)},
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not list(tmp.glob("mil-run-*/mil-fmus-*")):
            assert proc.poll() is None, "mil run ended before its workers started"
            time.sleep(0.1)
        assert list(tmp.glob("mil-run-*/mil-fmus-*")), "no worker started"
        below = descendants(proc.pid)
        assert len(below) >= 3  # forkserver, workers, resource tracker, reaper
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and (any(map(alive, below)) or mil_temp_entries(tmp)):
            time.sleep(0.1)
        assert [p for p in below if alive(p)] == []
        assert mil_temp_entries(tmp) == []
    finally:
        if proc.poll() is None:
            proc.kill()


def test_after_a_worker_crash_the_pool_is_rebuilt_at_full_size(tmp_path, monkeypatch):
    from mil.sim import pool
    from mil.sim.plan import execute, prepare

    sizes: list[tuple[int, int]] = []
    real = pool._run_batch

    def recording(ctx, batch, n_workers, *args):
        sizes.append((len(batch), n_workers))
        return real(ctx, batch, n_workers, *args)

    monkeypatch.setattr(pool, "_run_batch", recording)
    paths = [_scenario(tmp_path / "in", f"s{k}") for k in range(6)]
    plan = prepare(list(map(str, paths)), systems=["human"], out_dir=tmp_path / "out",
                   fmu_paths={"plant": built_fmus()["plant"]})
    plan.jobs[0].crash = CrashOnUnpickle()  # the worker dies as it receives this job
    summary = execute(plan, workers=2, progress=False)
    by = {r.scenario: r.status for r in summary.results}
    assert by.pop("s0") == "ERROR" and set(by.values()) <= {"PASS", "FAIL"} and len(by) == 5
    assert sizes[0] == (6, 2)
    assert sizes[1][1] == min(2, sizes[1][0])  # the rest: a full-size pool again
    assert sizes[-1][1] == 1 and sizes[-1][0] <= 2  # only the suspects one at a time


# --- highD cache ----------------------------------------------------------------------------


def test_an_edited_cache_entry_is_rebuilt_with_a_warning(tmp_path, monkeypatch, capsys):
    from mil import highd
    from mil.highd import cache as highd_cache

    folder = tmp_path / "rec"
    shutil.copytree(FIXTURE_HIGHD, folder)
    monkeypatch.setenv("MIL_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("MIL_CACHE", raising=False)
    monkeypatch.setattr(highd_cache, "MIN_TRACKS_BYTES", 0)
    fresh = highd.read_recording(folder, 1)
    (entry,) = (tmp_path / "cache" / "highd").glob("*.npz")
    stamp = os.stat(entry)
    with np.load(entry) as npz:
        arrays = {k: npz[k].copy() for k in npz.files}
    header = json.loads(bytes(arrays["__header__"]).decode())
    speed = next(i for i, (c, _) in enumerate(header["tracks_columns"]) if c == "v_mps")
    arrays[f"t{speed}"][:] = 0.0  # an edit that keeps the header (and the stamps)
    np.savez(entry, **arrays)
    os.utime(entry, ns=(stamp.st_atime_ns, stamp.st_mtime_ns))
    capsys.readouterr()
    again = highd.read_recording(folder, 1)
    assert "does not match its content hash" in capsys.readouterr().err
    np.testing.assert_array_equal(again.tracks["v_mps"], fresh.tracks["v_mps"])
    highd.read_recording(folder, 1)  # the rebuilt entry is sound: no warning
    assert "content hash" not in capsys.readouterr().err
