"""docs/extending.md: the worked example (your own controller FMU), run exactly as written."""
from __future__ import annotations

import csv
import json
import os
import re
import subprocess
import sys
from pathlib import Path

from fmpy import read_model_description
from fmpy.validation import validate_fmu

REPO = Path(__file__).resolve().parents[1]
MARKER = "<!-- worked example: tests/test_extending.py runs the next block as it is -->"


def worked_example() -> str:
    text = (REPO / "docs" / "extending.md").read_text(encoding="utf-8")
    after = text.split(MARKER, 1)[1]
    block = re.match(r"\s*```sh\n(.*?)```", after, re.S)
    assert block, "the marker must be followed by a ```sh block"
    return block.group(1)


def final_thw_s(trace: Path) -> float:
    rows = list(csv.DictReader(trace.open()))
    return float(rows[-1]["plant.thw_s"])


def test_worked_example_builds_wires_and_runs_your_own_controller(tmp_path):
    # The repository's layout, as the user sees it from its root, without writing into it.
    for name in ("fmus", "mil", "scenarios"):
        (tmp_path / name).symlink_to(REPO / name)
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    done = subprocess.run(["bash", "-e", "-c", worked_example()], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr  # as the page says: both pass
    out = tmp_path / "my_fmus"
    assert sorted(p.name for p in (out / "gentle").iterdir()) == [
        "gentle_active_set.py", "gentle_adapter.py", "gentle_core.py", "gentle_fmu.py",
        "gentle_qp.py"]
    fmu = out / "build" / "gentle.fmu"
    assert validate_fmu(str(fmu)) == []
    md = read_model_description(str(fmu))
    assert md.modelName == "GentleController"
    assert float({v.name: v.start for v in md.modelVariables}["time_gap_s"]) == 2.0
    doc = json.loads((out / "report" / "results.json").read_text())
    runs = {r["system"]: r for r in doc["results"]}
    assert set(runs) == {"mpc", "gentle_mpc"}
    assert all(r["status"] in ("PASS", "FAIL") for r in runs.values())
    assert set(doc["provenance"]["fmus"]) == {"plant", "controller", "gentle"}
    assert f"sha256 {doc['provenance']['fmus']['gentle']['sha256']}" in done.stdout
    # the change did what it says: the gentler ACC keeps a longer time headway
    gentle = final_thw_s(out / "report" / runs["gentle_mpc"]["trace_csv"])
    shipped = final_thw_s(out / "report" / runs["mpc"]["trace_csv"])
    assert gentle > shipped + 0.2, (gentle, shipped)
