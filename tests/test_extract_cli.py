"""`mil extract` end to end: bad input exits 2 with a clear message and writes nothing."""
from __future__ import annotations

from pathlib import Path

import pytest

from mil.cli import main


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    try:
        code = main(list(argv))
    except SystemExit as exc:  # argparse errors
        code = exc.code
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def test_missing_folder(tmp_path: Path, capsys):
    out = tmp_path / "out"
    code, _, err = run_cli(capsys, "extract", str(tmp_path / "nope"), "--out", str(out))
    assert code == 2
    assert "nope" in err and "folder not found" in err and "Traceback" not in err
    assert not out.exists()


def test_no_recordings(tmp_path: Path, capsys):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "notes.txt").write_text("nothing here")
    out = tmp_path / "out"
    code, _, err = run_cli(capsys, "extract", str(tmp_path / "data"), "--out", str(out))
    assert code == 2 and "no highD recordings found" in err
    assert not out.exists()


@pytest.mark.parametrize("flag,value,text", [
    ("--max-thw-s", "-0.5", "max_thw_s"),
    ("--min-frames-before", "-3", "min_frames_before"),
    ("--scenario-after-s", "-1", "--scenario-after-s"),
])
def test_bad_threshold(tmp_path: Path, capsys, flag, value, text):
    (tmp_path / "data").mkdir()
    out = tmp_path / "out"
    code, _, err = run_cli(capsys, "extract", str(tmp_path / "data"), "--out", str(out), flag, value)
    assert code == 2 and text in err and "expected" in err
    assert not out.exists()


def test_threshold_not_a_number(tmp_path: Path, capsys):
    code, _, err = run_cli(capsys, "extract", str(tmp_path), "--out", str(tmp_path / "o"),
                           "--max-thw-s", "fast")
    assert code == 2 and "--max-thw-s" in err


def test_unknown_recording_id(tmp_path: Path, capsys):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "01_tracks.csv").write_text("frame,id\n")
    code, _, err = run_cli(capsys, "extract", str(tmp_path / "data"), "--out",
                           str(tmp_path / "o"), "--recordings", "1,7")
    assert code == 2 and "[7]" in err and "--recordings" in err
    assert not (tmp_path / "o").exists()


def test_malformed_recording_writes_nothing(tmp_path: Path, capsys):
    data = tmp_path / "data"
    data.mkdir()
    (data / "01_tracks.csv").write_text("frame,id,x\n1,1,abc\n")
    (data / "01_tracksMeta.csv").write_text("id\n1\n")
    (data / "01_recordingMeta.csv").write_text("id\n1\n")
    out = tmp_path / "out"
    code, _, err = run_cli(capsys, "extract", str(data), "--out", str(out))
    assert code == 2 and "01_tracks.csv" in err and "Traceback" not in err
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == ["data"]  # no temp folders left behind


FIXTURE = Path(__file__).parent / "fixtures" / "highd"  # 90 s synthetic, 4 injected cut-ins


def test_extract_fixture_end_to_end(tmp_path: Path, capsys):
    import pandas as pd

    from mil.cutins.match import match_cutins
    from mil.scenario import load_scenarios

    out = tmp_path / "out"
    code, stdout, err = run_cli(capsys, "extract", str(FIXTURE), "--out", str(out),
                                "--no-progress", "--window-before", "40", "--window-after", "40")
    assert code == 0, err
    assert "recall" in stdout
    events = pd.read_csv(out / "events.csv")
    truth = pd.read_csv(FIXTURE / "injected_cutins.csv")
    m = match_cutins(events, truth)
    assert m.false_negatives == 0 and m.false_positives == 0
    features = pd.read_csv(out / "features.csv")
    assert features["k"].between(-40, 40).all()
    assert (features.groupby("event_id").size() == 81).all()
    loaded, errors = load_scenarios(sorted((out / "scenarios").glob("*.yaml")))
    assert not errors and len(loaded) == len(events)
    assert {p.name for p in tmp_path.iterdir()} == {"out"}  # temp folders cleaned up

    # the same input gives the same bytes
    again = tmp_path / "again"
    assert run_cli(capsys, "extract", str(FIXTURE), "--out", str(again), "--no-progress",
                   "--window-before", "40", "--window-after", "40")[0] == 0
    for name in ["events.csv", "features.csv"] + [f"scenarios/{s.name}.yaml" for s in loaded]:
        assert (out / name).read_bytes() == (again / name).read_bytes(), name


def test_scenarios_dir_and_no_scenarios(tmp_path: Path, capsys):
    out, scen = tmp_path / "out", tmp_path / "elsewhere"
    code, _, err = run_cli(capsys, "extract", str(FIXTURE), "--out", str(out), "--scenarios-dir",
                           str(scen), "--recordings", "1", "--no-progress", "--system", "mpc")
    assert code == 0, err
    assert not (out / "scenarios").exists() and len(list(scen.glob("cutin_*.yaml"))) >= 1
    assert all("\nsystem: mpc\n" in p.read_text() for p in scen.glob("*.yaml"))
    old = tmp_path / "old"  # the flag's old name still works, with a warning
    code, _, err = run_cli(capsys, "extract", str(FIXTURE), "--out", str(old), "--recordings",
                           "1", "--no-progress", "--controller", "human")
    assert code == 0 and "warning: --controller is deprecated, use --system" in err
    assert all("\nsystem: human\n" in p.read_text() for p in (old / "scenarios").glob("*.yaml"))
    out2 = tmp_path / "out2"
    assert run_cli(capsys, "extract", str(FIXTURE), "--out", str(out2), "--no-scenarios",
                   "--no-progress")[0] == 0
    assert (out2 / "events.csv").is_file() and not (out2 / "scenarios").exists()
