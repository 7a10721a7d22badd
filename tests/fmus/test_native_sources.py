"""The native FMUs carry complete sources: FMPy's build_platform_binary (CMake) compiles
the FMU's sources/ alone into a binary that gives the shipped binary's results."""
from __future__ import annotations

import os
import shutil
import sys
import zipfile
from pathlib import Path

import pytest
from fmu_test_support import FmuRunner
from test_fmu_state import CASES, _run

pytestmark = pytest.mark.skipif(shutil.which("cmake") is None
                                and not (Path(sys.executable).parent / "cmake").exists(),
                                reason="no CMake")


def _rebuilt_from_sources(fmu: Path, tmp: Path) -> Path:
    from fmpy.build import build_platform_binary

    unzip = tmp / f"{fmu.stem}_src"
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(unzip)
    shutil.rmtree(unzip / "binaries")
    path = os.environ.get("PATH", "")
    os.environ["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{path}"  # pip's cmake
    build_dir = tmp / f"{fmu.stem}_build"
    build_dir.mkdir()
    try:
        build_platform_binary(unzip.resolve(), build_dir=build_dir)
    finally:
        os.environ["PATH"] = path
    out = tmp / f"{fmu.stem}_rebuilt.fmu"
    with zipfile.ZipFile(out, "w") as zf:
        for f in sorted(unzip.rglob("*")):
            if f.is_file():
                zf.write(f, f.relative_to(unzip).as_posix())
    return out


@pytest.mark.parametrize("name", ["plant", "controller"])
def test_sources_build_with_fmpy_into_the_same_fmu(native_fmu_paths, tmp_path, name):
    rebuilt = _rebuilt_from_sources(native_fmu_paths[name], tmp_path)
    inputs, names, params = CASES[name]
    results = []
    for path in (native_fmu_paths[name], rebuilt):
        fmu = FmuRunner(path, name).initialize(**params)
        try:
            results.append(_run(fmu, inputs, names, 0, 25))
        finally:
            fmu.close()
    assert results[0] == results[1]
