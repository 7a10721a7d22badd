"""Build the small C FMI host (tests/fmus/c_host/fmu_host.c) and run an FMU in it."""
from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

import fmpy
import numpy as np
from fmpy import read_model_description

HERE = Path(__file__).parent
CC = shutil.which("cc") or shutil.which("gcc")


def compile_host(folder: Path) -> Path:
    """Compile the host into ``folder`` with the system C compiler; its path."""
    exe = folder / "fmu_host"
    include = Path(fmpy.__file__).parent / "c-code"
    subprocess.run([CC, "-O1", "-o", str(exe), str(HERE / "c_host" / "fmu_host.c"),
                    f"-I{include}", "-ldl"], check=True)
    return exe


def run_in_c_host(host: Path, fmu: Path, tmp_path: Path, steps: int, args: list[str], *,
                  env: dict[str, str], step_size: float = 0.04, timeout: float = 60):
    """Run ``fmu`` for ``steps`` steps in the host with environment ``env``; ``args`` are
    ``init:var=value`` (``initi:`` for an Integer), ``in:var=value`` (``inb:`` for a
    Boolean) and ``out:var`` by variable name. Returns the
    finished process and its output rows (one per step, the ``out`` variables)."""
    unzip = tmp_path / fmu.stem
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(unzip)
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    argv = [str(host), str(unzip), md.coSimulation.modelIdentifier, md.guid, str(steps),
            repr(step_size)]
    for a in args:
        kind, rest = a.split(":", 1)
        var, _, value = rest.partition("=")
        argv.append(f"{kind}:{vr[var]}" + (f"={value}" if value else ""))
    proc = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=timeout)
    rows = np.array([[float(x) for x in line.split()] for line in proc.stdout.splitlines()])
    return proc, rows


#: The plant case both C-host tests run: 25 steps of 0.04 s braking at -2 m/s2 from 30 m/s.
PLANT_ARGS = ["init:v0_mps=30", "in:a_cmd_mps2=-2", "out:x_m", "out:v_mps"]


def plant_expected_rows(steps: int = 25) -> list[tuple[float, float]]:
    """(x_m, v_mps) after each step of :data:`PLANT_ARGS`, from the plant core."""
    from fmus.plant.plant_core import Plant

    plant = Plant(v0_mps=30.0)
    rows = []
    for _ in range(steps):
        plant.step(-2.0, 0.04)
        rows.append((plant.x_m, plant.v_mps))
    return rows
