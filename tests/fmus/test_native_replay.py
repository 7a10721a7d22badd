"""The scenario-replay FMU (fmus/native/replay.py): its outputs are the columns at the
communication points, Reals interpolated between samples, Booleans held, the last sample
held after the end; fmpy's validator reports nothing."""
from __future__ import annotations

import shutil

import numpy as np
import pytest
from fmpy.validation import validate_fmu
from fmu_test_support import FmuRunner

from fmus.native.replay import ReplayColumn, build_replay_fmu

pytestmark = pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None,
                                reason="no C compiler")
H = 0.04


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    t = np.arange(26) * H
    columns = [ReplayColumn("pv_x_m", 10.0 + 25.0 * t + 0.5 * t**2, unit="m"),
               ReplayColumn("pv_in_lane", (t >= 0.5).astype(float), "Boolean")]
    path = build_replay_fmu(columns, H, tmp_path_factory.mktemp("replay") / "scenario.fmu")
    return path, t, columns


def test_replay_fmu_is_valid(replay):
    assert validate_fmu(str(replay[0])) == []


def test_replay_outputs_the_samples_then_holds(replay):
    path, t, (x, lane) = replay
    fmu = FmuRunner(path, "scenario").initialize()
    try:
        got = [fmu.get("pv_x_m", "pv_in_lane")]
        for _ in range(30):  # 4 steps beyond the last sample
            fmu.step(H)
            got.append(fmu.get("pv_x_m", "pv_in_lane"))
    finally:
        fmu.close()
    xs = np.array([g["pv_x_m"] for g in got])
    np.testing.assert_array_equal(xs[:26], x.values)
    assert np.all(xs[26:] == x.values[-1])
    assert [bool(g["pv_in_lane"]) for g in got[:26]] == list(lane.values.astype(bool))


def test_replay_interpolates_reals_and_holds_booleans(replay):
    path, t, (x, _) = replay
    fmu = FmuRunner(path, "scenario").initialize()
    try:
        for _ in range(12):
            fmu.step(H)
        fmu.step(H / 4)  # t = 0.49 s: a quarter into the sample interval 0.48 .. 0.52
        got = fmu.get("pv_x_m", "pv_in_lane")
    finally:
        fmu.close()
    assert got["pv_x_m"] == pytest.approx(x.values[12] + 0.25 * (x.values[13] - x.values[12]))
    assert not got["pv_in_lane"]  # the sample at 0.48 s, held (it switches at 0.5 s)
