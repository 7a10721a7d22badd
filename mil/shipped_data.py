"""Reproduce the shipped data from committed seeds: ``python -m mil.shipped_data [--only X]``.

- ``scenarios/``: the closed-loop cut-in scenarios, from one synthetic recording with seed
  2027 (900 s, 3+3 lanes) that training never sees;
- ``training/data/``: ``events.csv`` + ``features.csv`` (+ ``extract.json``) from recordings
  with seed 2026.

Each is exactly ``mil synth`` followed by ``mil extract`` (docs/data.md lists the commands);
this script runs them in a temporary folder and moves the results into place.
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from pathlib import Path

from mil.cli import main as mil

REPO = Path(__file__).resolve().parents[1]

SCENARIO_SYNTH = ["--recordings", "1", "--duration-s", "900", "--seed", "2027", "--lanes", "3"]
TRAINING_SYNTH = ["--recordings", "12", "--duration-s", "900", "--seed", "2026", "--lanes", "3"]


def _dataset(args: list[str]) -> str:
    """Provenance text: the command and the generator version that made the recordings."""
    from mil.synth import GENERATOR_VERSION

    return f"mil synth {' '.join(args)} (generator version {GENERATOR_VERSION})"


def _synth(out: Path, args: list[str]) -> None:
    if mil(["synth", "--out", str(out), *args, "--no-progress"]) != 0:
        raise SystemExit("mil synth failed")


def make_scenarios(dest: Path = REPO / "scenarios") -> None:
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
    with tempfile.TemporaryDirectory() as tmp:
        data, out = Path(tmp) / "highd", Path(tmp) / "out"
        _synth(data, TRAINING_SYNTH)
        if mil(["extract", str(data), "--out", str(out), "--no-scenarios", "--no-progress"]) != 0:
            raise SystemExit("mil extract failed")
        dest.mkdir(parents=True, exist_ok=True)
        for name in ("events.csv", "features.csv"):
            shutil.copy(out / name, dest / name)
        # provenance without the temporary folder's name, so reruns give the same bytes
        meta = json.loads((out / "extract.json").read_text())
        meta["highd_dir"] = _dataset(TRAINING_SYNTH)
        (dest / "extract.json").write_text(json.dumps(meta, indent=2) + "\n")
    print(f"training data in {dest}")


def main(argv: list[str] | None = None) -> int:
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
