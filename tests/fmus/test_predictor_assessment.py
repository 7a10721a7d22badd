"""The predictor's self-assessment: error timing, warm-up, combination, FMU state, C twin."""
from __future__ import annotations

import numpy as np
import pytest
from fmu_test_support import FmuRunner
from test_fmu_parity import _predictor_parity, _raw_sequence

from fmus.predictor import predictor_assessment as pa
from fmus.predictor.predictor_core import DEFAULT_HORIZON_S, write_random_resources

DT = 0.04
HZ = list(DEFAULT_HORIZON_S)


def _future(a: np.ndarray, t: int) -> np.ndarray:
    """The true a at t + h (linear between frames, as the training targets), held at the end."""
    pos = np.minimum(t + np.array([round(h / DT, 9) for h in HZ]), len(a) - 1)
    return np.interp(pos, np.arange(len(a)), a)


def test_an_oracle_net_has_zero_realised_error_and_takes_the_weight():
    """The errors are matched to the right past predictions (lag and interpolation): a net
    that predicts the future exactly has zero error at every horizon, and wins."""
    a = np.sin(0.07 * np.arange(1000)) * 2.0
    sa = pa.SelfAssessment(HZ, DT)
    for t in range(220):
        sa.step(a[t], _future(a, t))
    rmse_net, rmse_per = sa.recent_rmse()
    assert np.max(rmse_net) < 1e-12
    assert np.all(rmse_per > 1e-3)
    w_early = sa.weight.copy()
    assert np.all(w_early > sa.prior)
    for t in range(220, 900):  # evidence builds up over the forgetting time (16 s)
        sa.step(a[t], _future(a, t))
    assert np.all(sa.weight > np.maximum(w_early, 0.93))


def test_warm_up_gives_the_prior_weight_until_the_first_realised_error():
    prior = 0.6
    sa = pa.SelfAssessment(HZ, DT, pa.Settings(prior_weight=prior))
    a = np.linspace(0.0, -3.0, 100)
    lag, _ = pa.horizon_lags(HZ, DT)
    mask = pa.warmup_mask(100, HZ, DT)
    for t in range(100):
        comb = sa.step(a[t], np.full(len(HZ), 1.0))  # a net far off a falling a
        cold = ~mask[t]
        assert np.array_equal(cold, t < lag)
        np.testing.assert_allclose(sa.weight[cold], prior)
        np.testing.assert_allclose(comb[cold], prior * 1.0 + (1 - prior) * a[t])
        assert np.array_equal(sa.warmed_up(), mask[t])
        assert np.all(sa.weight[~cold] < prior)  # its errors are known there: trusted less
    assert lag[0] == 1 and lag[HZ.index(0.1)] == 3 and lag[-1] == 75


def test_a_net_far_worse_than_persistence_is_dropped():
    rng = np.random.default_rng(1)
    a = np.cumsum(rng.normal(0.0, 0.02, 400))  # slowly drifting: persistence is good
    sa = pa.SelfAssessment(HZ, DT)
    comb = np.array([sa.step(a[t], a[t] + rng.normal(0.0, 2.0, len(HZ))) for t in range(400)])
    # the evidence floor grows with h: up to 1 s ahead the net is dropped, at 3 s it keeps
    # a fifth after 16 s of noise (docs/fmus.md "Self-assessment")
    assert np.all(sa.weight[np.array(HZ) <= 1.0] < 0.05) and np.all(sa.weight < 0.25)
    err_comb = np.abs(comb[200:] - a[200:, None]).mean()
    assert err_comb < 0.2  # the net alone is off by ~1.6 m/s² on average


def test_state_round_trip_reproduces_the_stream():
    rng = np.random.default_rng(3)
    sa = pa.SelfAssessment(HZ, DT)
    a, net = rng.normal(size=200), rng.normal(size=(200, len(HZ)))
    for t in range(90):
        sa.step(a[t], net[t])
    saved = sa.get_state()
    first = [sa.step(a[t], net[t]) for t in range(90, 200)]
    sa.reset()
    sa.set_state(saved)
    again = [sa.step(a[t], net[t]) for t in range(90, 200)]
    np.testing.assert_array_equal(first, again)
    with pytest.raises(ValueError, match="sse"):
        sa.set_state({**saved, "sse": np.zeros(3)})


def test_settings_from_meta():
    assert pa.Settings.from_meta({}) == pa.Settings()
    s = pa.Settings.from_meta({"self_assessment": {"tau_s": 2.0, "prior_weight": 0.5}})
    assert (s.tau_s, s.prior_weight, s.floor_mps2) == (2.0, 0.5, pa.FLOOR_MPS2)
    with pytest.raises(ValueError, match="tau_s"):
        pa.Settings.from_meta({"self_assessment": {"tau_s": 0}})
    with pytest.raises(ValueError, match="prior_weight"):
        pa.Settings.from_meta({"self_assessment": {"prior_weight": 1.5}})


def test_the_weight_is_the_shrunk_least_squares_combination():
    """w minimises the recent squared error of w net + (1 - w) persistence plus
    F (w - w0)^2: checked against a brute-force search over w on the same sums."""
    rng = np.random.default_rng(7)
    a = np.cumsum(rng.normal(0.0, 0.05, 300))
    net = a[:, None] + rng.normal(0.0, 0.3, (300, len(HZ)))
    sa = pa.SelfAssessment(HZ, DT)
    for t in range(300):
        sa.step(a[t], net[t])
    s_nn, s_pp, s_np = sa.sse
    grid = np.linspace(0.0, 1.0, 20001)[:, None]
    cost = (grid ** 2 * s_nn + (1 - grid) ** 2 * s_pp + 2 * grid * (1 - grid) * s_np
            + sa.floor * (grid - sa.prior) ** 2)
    np.testing.assert_allclose(sa.weight, grid[np.argmin(cost, axis=0), 0], atol=1e-4)


def test_a_net_whose_errors_follow_persistence_but_smaller_gets_the_whole_weight():
    """Correlated errors: where the net misses the same changes as persistence, only less,
    persistence adds nothing and the net takes w = 1 (inverse-MSE weights would not)."""
    rng = np.random.default_rng(5)
    a = np.cumsum(rng.normal(0.0, 0.3, 600))
    sa = pa.SelfAssessment(HZ, DT)
    lag, frac = pa.horizon_lags(HZ, DT)
    for t in range(600):
        future = _future(a, t)
        sa.step(a[t], future + 0.5 * (a[t] - future))  # half of persistence's error
    assert np.all(sa.weight[lag < 500] == 1.0)


NAMES = ("a_pred_next", "a_pred_10", "a_pred_30", "net_weight_1s", "net_weight_3s",
         "rmse_net_1s_mps2", "rmse_persistence_1s_mps2")


def _stream(fmu, seq, k0, k1):
    out = []
    for k in range(k0, k1):
        fmu.set(**{name: float(v[k]) for name, v in seq.items()})
        fmu.step(DT)
        out.append(fmu.get(*NAMES))
    return out


@pytest.mark.parametrize("native", [False, True])
def test_fmu_state_round_trip_after_the_warm_up(fmu_paths, native_fmu_paths, native):
    """Saved after 3 s (every horizon warm), serialised, restored: the same combined
    predictions and assessment outputs, bit for bit."""
    path = (native_fmu_paths if native else fmu_paths)["predictor"]
    seq = _raw_sequence(160)
    seq["a_sv_mps2"] = -0.4 + 0.8 * np.sin(0.1 * np.arange(160))
    fmu = FmuRunner(path, f"pred_sa_state_{native}").initialize()
    try:
        _stream(fmu, seq, 0, 100)
        state = fmu.fmu.deSerializeFMUstate(fmu.fmu.serializeFMUstate(fmu.fmu.getFMUstate()))
        first = _stream(fmu, seq, 100, 160)
        fmu.fmu.setFMUstate(state)
        again = _stream(fmu, seq, 100, 160)
    finally:
        fmu.close()
    assert first == again
    assert first[-1]["rmse_persistence_1s_mps2"] > 0.0
    w = first[-1]["net_weight_1s"]
    assert 0.0 <= w <= 1.0 and w != pa.PRIOR_WEIGHT  # the errors have moved it


def test_native_equals_python_within_1e_6(tmp_path):
    """The C twin of the net and its self-assessment, against the Python adapter."""
    from fmus.native.build import build_native_all

    res = write_random_resources(tmp_path / "res", hidden=24, head_units=12, seed=11)
    [result] = build_native_all(tmp_path / "out", predictor_resources=res, names=["predictor"])
    _predictor_parity(result.path, res, n=120, tol=1e-6)
