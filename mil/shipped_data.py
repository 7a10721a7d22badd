"""Reproduce the shipped data from committed seeds: ``python -m mil.shipped_data [--only X]``.

- ``scenarios/``: the closed-loop cut-in scenarios, from one synthetic recording with seed
  2027 (900 s, 3+3 lanes) that training never sees;
- ``training/data/``: ``events.csv`` + ``features.csv`` (+ ``extract.json``) from recordings
  with seed 2026: 12 classic recordings (the cut-ins) plus one highd-profile recording per
  entry of :data:`TRAINING_TRAFFIC` (free, dense, congested and stop-and-go traffic, trucks
  as SV), extracted with :data:`TRAINING_CAR_FOLLOWING` ordinary car-following windows per
  recording besides the cut-ins.

Each is exactly ``mil synth`` (several calls into one folder) followed by ``mil extract``
(docs/data.md lists the commands); this script runs them in a temporary folder and moves
the results into place.
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from pathlib import Path

from mil.cli import main as mil
from mil.synth import GENERATOR_VERSION
from mil.synth.recording import (
    INJECTED_COLUMNS,
    INJECTED_CUTINS_FILE,
    REJECTED_CUTINS_FILE,
    write_table,
)

REPO = Path(__file__).resolve().parents[1]

SCENARIO_SYNTH = ["--recordings", "1", "--duration-s", "900", "--seed", "2027", "--lanes", "3"]
TRAINING_SYNTH = ["--recordings", "12", "--duration-s", "900", "--seed", "2026", "--lanes", "3"]
#: (traffic state, recording id) of the highd-profile training recordings, 240 s each
TRAINING_TRAFFIC = (("free", 13), ("dense", 14), ("congested", 15), ("congested", 16),
                    ("stop_and_go", 17), ("stop_and_go", 18))
TRAINING_CAR_FOLLOWING = ["--car-following", "20", "--car-following-seed", "2026"]


def training_synth_calls() -> list[list[str]]:
    """The `mil synth` argument lists that make the training recordings, in order."""
    calls = [TRAINING_SYNTH]
    for state, rid in TRAINING_TRAFFIC:
        calls.append(["--profile", "highd", "--traffic", state, "--drivers", "default",
                      "--recordings", "1",
                      "--duration-s", "240", "--seed", "2026", "--lanes", "3",
                      "--first-id", str(rid)])
    return calls


def _dataset(*calls: list[str]) -> str:
    """Provenance text: the commands and the generator version that made the recordings."""
    return "; ".join(f"mil synth {' '.join(a)}" for a in calls) + \
        f" (generator version {GENERATOR_VERSION})"


def _synth(out: Path, args: list[str]) -> None:
    if mil(["synth", "--out", str(out), *args, "--no-progress"]) != 0:
        raise SystemExit("mil synth failed")


def _synth_in_parallel(out: Path, calls: list[list[str]], jobs: int = 6) -> None:
    """Run the `mil synth` calls as separate processes (``jobs`` at once) into one folder.

    Each recording depends only on (seed, id), so this writes what the calls one after
    another would: every call writes to its own side folder, whose recordings and ground
    truth are then merged into ``out``.
    """
    import subprocess

    import pandas as pd

    script = ("import sys; from mil.cli import main\n"
              "sys.exit(main(['synth', '--out', sys.argv[1], *sys.argv[2:], '--no-progress']))")
    sides = [out.with_name(f"{out.name}_{k}") for k in range(len(calls))]
    running: list[subprocess.Popen] = []
    for side, args in zip(sides, calls, strict=True):
        while len([p for p in running if p.poll() is None]) >= jobs:
            running[[p.poll() is None for p in running].index(True)].wait()
        running.append(subprocess.Popen([sys.executable, "-c", script, str(side), *args]))
    failed = [args for p, args in zip(running, calls, strict=True) if p.wait() != 0]
    if failed:  # every call waited for: none is left writing into the folder being removed
        raise SystemExit("mil synth failed: " + "; ".join(" ".join(a) for a in failed))
    out.mkdir(parents=True, exist_ok=True)
    for name, columns in ((INJECTED_CUTINS_FILE, list(INJECTED_COLUMNS)),
                          (REJECTED_CUTINS_FILE, [*INJECTED_COLUMNS, "reason"])):
        parts = [pd.read_csv(side / name) for side in sides]
        ids = sorted({int(i) for p in parts for i in p["recording_id"]})
        write_table(out / name, parts, ids, columns)  # as one `mil synth` call writes it
    for side in sides:
        for p in side.glob("*_*.csv"):
            if p.name not in (INJECTED_CUTINS_FILE, REJECTED_CUTINS_FILE):
                shutil.move(str(p), out / p.name)


def training_synth_jobs() -> list[list[str]]:
    """:func:`training_synth_calls` cut into one call per three classic recordings (the
    same recordings: recording i depends only on (seed, i))."""
    first, *rest = training_synth_calls()
    n = int(first[first.index("--recordings") + 1])
    base = [a for k, a in enumerate(first) if k not in (first.index("--recordings"),
                                                         first.index("--recordings") + 1)]
    chunks = [[*base, "--recordings", str(min(3, n - i)), "--first-id", str(i + 1)]
              for i in range(0, n, 3)]
    return chunks + rest


def make_scenarios(dest: Path = REPO / "scenarios") -> None:
    """Regenerate ``scenarios/`` (seed 2027) with `mil synth` + `mil extract`."""
    with tempfile.TemporaryDirectory() as tmp:
        data, out = Path(tmp) / "highd", Path(tmp) / "out"
        _synth(data, SCENARIO_SYNTH)
        dataset = _dataset(SCENARIO_SYNTH)
        if mil(["extract", str(data), "--out", str(out), "--dataset", dataset,
                "--no-progress"]) != 0:
            raise SystemExit("mil extract failed")
        dest.mkdir(parents=True, exist_ok=True)
        for old in list(dest.glob("cutin_*.yaml")) + list(dest.glob("cutin_*.csv")):
            old.unlink()
        for p in sorted((out / "scenarios").iterdir()):
            shutil.move(str(p), dest / p.name)
    print(f"scenarios: {len(list(dest.glob('cutin_*.yaml')))} in {dest}")


def make_training(dest: Path = REPO / "training" / "data") -> None:
    """Regenerate ``training/data/`` (seed 2026) with `mil synth` + `mil extract`."""
    with tempfile.TemporaryDirectory() as tmp:
        data, out = Path(tmp) / "highd", Path(tmp) / "out"
        _synth_in_parallel(data, training_synth_jobs())
        if mil(["extract", str(data), "--out", str(out), "--no-scenarios", "--no-progress",
                "--no-cache", *TRAINING_CAR_FOLLOWING]) != 0:
            raise SystemExit("mil extract failed")
        dest.mkdir(parents=True, exist_ok=True)
        for name in ("events.csv", "features.csv"):
            shutil.copy(out / name, dest / name)
        # provenance without the temporary folder's name, so reruns give the same bytes
        meta = json.loads((out / "extract.json").read_text())
        meta["highd_dir"] = _dataset(*training_synth_calls())
        meta["scenario_options"]["dataset"] = meta["highd_dir"]
        (dest / "extract.json").write_text(json.dumps(meta, indent=2) + "\n")
    print(f"training data in {dest}")


def main(argv: list[str] | None = None) -> int:
    """``python -m mil.shipped_data [--only scenarios|training]``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=("scenarios", "training"), help="only one of the two")
    args = ap.parse_args(argv)
    if args.only in (None, "scenarios"):
        make_scenarios()
    if args.only in (None, "training"):
        make_training()
    return 0


if __name__ == "__main__":
    sys.exit(main())
