"""The numpy inference core: features, streaming = batch, state, resources, bad input."""
from __future__ import annotations

import json

import numpy as np
import pytest

from fmus.predictor import predictor_core as pc


def _raw(n: int, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    v_sv = rng.uniform(15, 35, n)
    return {"x_sv_m": np.cumsum(v_sv * 0.04), "v_sv_mps": v_sv,
            "a_sv_mps2": rng.normal(0, 1, n), "x_pv_m": np.cumsum(v_sv * 0.04) + 20,
            "v_pv_mps": v_sv + rng.normal(0, 2, n), "d_m": rng.uniform(-2, 40, n)}


def test_compute_features_formulas():
    raw = {"x_sv_m": 10.0, "v_sv_mps": 0.05, "a_sv_mps2": -1.0, "x_pv_m": 30.0,
           "v_pv_mps": 2.0, "d_m": 0.02}
    f = dict(zip(pc.FEATURE_VOCABULARY, pc.compute_features(raw), strict=True))
    assert f["v_rel_mps"] == pytest.approx(1.95)
    assert f["thw_s"] == pytest.approx(0.02 / 0.1)  # v floored at 0.1 m/s
    assert f["ttc_inv_1ps"] == 0.0  # opening: no collision course
    raw.update(v_sv_mps=20.0, v_pv_mps=15.0, d_m=10.0)
    f = dict(zip(pc.FEATURE_VOCABULARY, pc.compute_features(raw), strict=True))
    assert f["thw_s"] == pytest.approx(0.5)
    assert f["ttc_inv_1ps"] == pytest.approx(0.5)
    cols = pc.compute_features(_raw(7), ["d_m", "x_sv_m"])
    assert cols.shape == (7, 2)
    np.testing.assert_array_equal(cols[:, 0], _raw(7)["d_m"])
    with pytest.raises(ValueError, match="unknown feature"):
        pc.compute_features(raw, ["gap"])


def test_contract_meta_and_size(tmp_path):
    pc.write_random_resources(tmp_path, features=pc.STUDY_FEATURES, hidden=200, seed=3)
    meta = json.loads((tmp_path / "meta.json").read_text())
    for key in ("architecture", "args", "features", "norm", "sample_time_s", "horizon_s",
                "history", "data_hash", "seed", "metrics"):
        assert key in meta
    assert meta["sample_time_s"] == 0.04
    assert meta["horizon_s"][:3] == [0.04, 0.1, 0.2] and meta["horizon_s"][-1] == 3.0
    assert len(meta["horizon_s"]) == 31
    assert (tmp_path / "weights.npz").stat().st_size < 2_000_000


def test_step_equals_predict_sequence_and_state_roundtrip(tmp_path):
    pc.write_random_resources(tmp_path, seed=1)
    p = pc.LstmPredictor.load(tmp_path)
    raw = _raw(60)
    batch = p.predict_sequence(raw)
    frames = [{k: float(v[t]) for k, v in raw.items()} for t in range(60)]
    stream = np.array([p.step(fr) for fr in frames])
    assert batch.shape == (60, 31)
    np.testing.assert_allclose(stream, batch, atol=1e-6)
    # Save after 30 steps, go on, restore, the same outputs again.
    p.reset()
    for fr in frames[:30]:
        p.step(fr)
    saved = p.get_state()
    first = np.array([p.step(fr) for fr in frames[30:]])
    p.set_state(saved)
    again = np.array([p.step(fr) for fr in frames[30:]])
    np.testing.assert_array_equal(first, again)
    p.reset()
    np.testing.assert_array_equal(p.step(frames[0]), stream[0])


def test_bad_inputs(tmp_path):
    with pytest.raises(FileNotFoundError, match="weights.npz"):
        pc.LstmPredictor.load(tmp_path)
    pc.write_random_resources(tmp_path, seed=1)
    p = pc.LstmPredictor.load(tmp_path)
    frame = {k: float(v[0]) for k, v in _raw(1).items()}
    with pytest.raises(ValueError, match="d_m"):
        p.step({**frame, "d_m": float("nan")})
    with pytest.raises(ValueError, match="missing"):
        p.step({k: v for k, v in frame.items() if k != "v_pv_mps"})
    with pytest.raises(ValueError, match="columns"):
        p.predict_sequence(np.zeros((5, 3)))
    (tmp_path / "weights.npz").write_bytes(b"not a zip file")
    with pytest.raises(ValueError, match="readable"):
        pc.LstmPredictor.load(tmp_path)
    pc.write_random_resources(tmp_path, seed=1)
    meta = json.loads((tmp_path / "meta.json").read_text())
    meta["features"] = ["d_m", "gap_m"]
    (tmp_path / "meta.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="features"):
        pc.LstmPredictor.load(tmp_path)
    meta["features"] = ["d_m"]  # valid names, but the weights were made for six
    meta["norm"]["mean"], meta["norm"]["std"] = [0.0], [1.0]
    (tmp_path / "meta.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="shape"):
        pc.LstmPredictor.load(tmp_path)
    (tmp_path / "meta.json").write_text("{not json")
    with pytest.raises(ValueError, match="JSON"):
        pc.LstmPredictor.load(tmp_path)


def test_core_does_not_import_torch_or_mil():
    import subprocess
    import sys

    code = ("import sys; import fmus.predictor.predictor_core; "
            "bad = [m for m in ('torch', 'mil') if m in sys.modules]; print(bad); "
            "sys.exit(1 if bad else 0)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


def test_domain_envelope_blends_to_persistence_outside(tmp_path):
    """Inside the stored envelope the LSTM speaks; a margin beyond it, persistence does."""
    import json

    from fmus.predictor.predictor_core import LstmPredictor, write_random_resources

    folder = write_random_resources(tmp_path, hidden=16, head_units=8)
    meta = json.loads((folder / "meta.json").read_text())
    n = len(meta["features"])
    i_v = meta["features"].index("v_sv_mps")
    lo, hi = [-1e9] * n, [1e9] * n
    lo[i_v], hi[i_v] = 10.0, 40.0
    meta["domain"] = {"min": lo, "max": hi, "margin": [1.0] * n}
    (folder / "meta.json").write_text(json.dumps(meta))
    core = LstmPredictor.load(folder)
    raw = {"x_sv_m": 0.0, "v_sv_mps": 20.0, "a_sv_mps2": -0.7, "x_pv_m": 30.0,
           "v_pv_mps": 19.0, "d_m": 25.0}
    inside = core.step(raw)
    assert core.in_domain and core.domain_weight == 1.0
    assert not np.allclose(inside, -0.7)
    core.reset()
    half = core.step({**raw, "v_sv_mps": 9.5})  # half a margin below the envelope
    assert not core.in_domain and core.domain_weight == pytest.approx(0.5)
    core.reset()
    far = core.step({**raw, "v_sv_mps": 5.0})
    assert core.domain_weight == 0.0
    np.testing.assert_allclose(far, -0.7)  # persistence
    assert np.all(np.isfinite(half))


def test_standstill_noise_is_tolerated_and_impossible_speeds_refused(tmp_path):
    from fmus.predictor.predictor_core import (
        BOUNDED_FEATURES,
        LstmPredictor,
        compute_features,
        write_random_resources,
    )

    raw = {"x_sv_m": 0.0, "v_sv_mps": -0.09, "a_sv_mps2": 0.0, "x_pv_m": 8.0,
           "v_pv_mps": -0.05, "d_m": 2.5}
    feats = compute_features(raw, BOUNDED_FEATURES)
    assert np.all(np.isfinite(feats))
    np.testing.assert_allclose(feats, compute_features({**raw, "v_sv_mps": 0.0,
                                                        "v_pv_mps": 0.0}, BOUNDED_FEATURES))
    core = LstmPredictor.load(write_random_resources(tmp_path, hidden=16, head_units=8))
    assert np.all(np.isfinite(core.step(raw)))
    with pytest.raises(ValueError, match="impossible"):
        core.step({**raw, "v_sv_mps": -0.6})


def test_bounded_features_stay_bounded_at_standstill_and_contact():
    from fmus.predictor.predictor_core import BOUNDED_FEATURES, compute_features

    v = np.array([0.0, 0.0, 30.0, 30.0, 5.0])
    d = np.array([0.0, 500.0, 0.0, 500.0, 2.0])
    f = compute_features({"x_sv_m": 0 * v, "v_sv_mps": v, "a_sv_mps2": 0 * v,
                          "x_pv_m": 0 * v, "v_pv_mps": 0 * v, "d_m": d}, BOUNDED_FEATURES)
    names = list(BOUNDED_FEATURES)
    assert f[:, names.index("d_clip_m")].max() <= 150.0
    assert f[:, names.index("thw_inv_1ps")].max() <= 4.0
    assert f[:, names.index("ttc_inv_clip_1ps")].max() <= 2.0


def _enveloped_core(tmp_path, fallback, lo_v=10.0, hi_v=40.0):
    """Random resources whose envelope bounds only v_sv_mps (margin 1), with ``fallback``."""
    folder = pc.write_random_resources(tmp_path / fallback, hidden=16, head_units=8, seed=4)
    meta = json.loads((folder / "meta.json").read_text())
    n = len(meta["features"])
    lo, hi = [-1e9] * n, [1e9] * n
    i_v = meta["features"].index("v_sv_mps")
    lo[i_v], hi[i_v] = lo_v, hi_v
    meta["domain"] = {"min": lo, "max": hi, "margin": [1.0] * n, "fallback": fallback}
    (folder / "meta.json").write_text(json.dumps(meta))
    return pc.LstmPredictor.load(folder), i_v


def _crossing_raw(n: int = 80) -> dict[str, np.ndarray]:
    """A sequence that leaves the v_sv envelope [10, 40] in the middle and comes back."""
    raw = _raw(n, seed=7)
    raw["v_sv_mps"] = np.where((np.arange(n) > 30) & (np.arange(n) < 50), 4.0, 20.0)
    return raw


@pytest.mark.parametrize("fallback", pc.FALLBACKS)
def test_every_fallback_leaves_in_domain_predictions_unchanged(tmp_path, fallback):
    ref, _ = _enveloped_core(tmp_path, "none")
    core, _ = _enveloped_core(tmp_path, fallback)
    raw = _raw(50, seed=3)
    raw["v_sv_mps"] = np.clip(raw["v_sv_mps"], 10.0, 40.0)
    np.testing.assert_array_equal(core.predict_sequence(raw), ref.predict_sequence(raw))
    assert np.all(core.domain.weight(pc.compute_features(raw, core.features)) == 1.0)


@pytest.mark.parametrize("fallback", pc.FALLBACKS)
def test_fallback_streaming_equals_batch_across_an_excursion(tmp_path, fallback):
    core, _ = _enveloped_core(tmp_path, fallback)
    raw = _crossing_raw()
    batch = core.predict_sequence(raw)
    stream = np.array([core.step({k: float(v[t]) for k, v in raw.items()})
                       for t in range(len(raw["d_m"]))])
    np.testing.assert_allclose(stream, batch, atol=1e-6)


def test_fallbacks_far_outside_the_envelope(tmp_path):
    """Weight 0: what each fallback predicts instead of the network."""
    raw = _crossing_raw()
    a = raw["a_sv_mps2"]
    t_out = np.arange(len(a))[(np.arange(len(a)) > 30) & (np.arange(len(a)) < 50)]
    none, i_v = _enveloped_core(tmp_path, "none")
    y_none = none.predict_sequence(raw)
    h = np.asarray(none.horizon_s)
    expected = {"persistence": np.repeat(a[:, None], len(h), axis=1),
                "zero": np.zeros((len(a), len(h))),
                "decay": a[:, None] * np.exp(-h / pc.DECAY_TIME_S)}
    for fb, want in expected.items():
        core, _ = _enveloped_core(tmp_path, fb)
        y = core.predict_sequence(raw)
        np.testing.assert_allclose(y[t_out], want[t_out], atol=1e-12)
        np.testing.assert_array_equal(y[:31], y_none[:31])  # before the excursion: the network
    # clip: the network is fed v_sv_mps = 10 (the envelope's edge), state included; the
    # other features are computed from the raw speed as always.
    clip, _ = _enveloped_core(tmp_path, "clip")
    feats = pc.compute_features(raw, clip.features)
    feats[:, i_v] = np.clip(feats[:, i_v], 10.0, 40.0)
    np.testing.assert_allclose(clip.predict_sequence(raw), none.predict_sequence(feats),
                               atol=1e-12)
    assert not np.allclose(clip.predict_sequence(raw)[t_out], y_none[t_out])
    assert clip.domain_weight == 1.0 and clip.step({k: float(v[40]) for k, v in raw.items()}) \
        is not None and not clip.in_domain  # in_domain still reports the excursion


def test_unknown_fallback_is_refused(tmp_path):
    with pytest.raises(ValueError, match="domain.fallback"):
        _enveloped_core(tmp_path, "magic")
