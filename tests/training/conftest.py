from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
from toydata import make_toy_data  # noqa: E402


@pytest.fixture(scope="session")
def toy_dir(tmp_path_factory) -> Path:
    """A small synthetic extraction output (24 events, 81 frames each)."""
    return make_toy_data(tmp_path_factory.mktemp("toy"), n_events=24, seed=0)


@pytest.fixture(scope="session")
def toy_dataset(toy_dir):
    from training.dataset import load_dataset

    return load_dataset(toy_dir)
