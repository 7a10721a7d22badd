"""Build the three FMUs once per test session (untrained predictor weights of the shipped
shapes, so the tests do not depend on training having run)."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))  # fmu_test_support

from fmus.build import build_all  # noqa: E402
from fmus.predictor.predictor_core import write_random_resources  # noqa: E402


@pytest.fixture(scope="session")
def predictor_resources(tmp_path_factory) -> Path:
    return write_random_resources(tmp_path_factory.mktemp("predictor_resources"), seed=3)


@pytest.fixture(scope="session")
def fmu_paths(tmp_path_factory, predictor_resources) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("fmus")
    return build_all(out, predictor_resources=predictor_resources)


@pytest.fixture(scope="session")
def native_fmu_paths(tmp_path_factory, predictor_resources) -> dict[str, Path]:
    """The native (C) FMUs, built once per session with the same predictor weights."""
    from fmus.native.build import build_native_all, find_compiler

    try:
        find_compiler()
    except FileNotFoundError as exc:
        pytest.skip(str(exc))
    out = tmp_path_factory.mktemp("fmus_native")
    results = build_native_all(out, predictor_resources=predictor_resources)
    return {r.name: r.path for r in results}
