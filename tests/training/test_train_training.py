"""Training: loss falls, early stopping fires, best restore, checkpoints, parity, CLI."""
from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from fmus.predictor.predictor_core import LstmPredictor
from mil.cli import main
from mil.errors import InputError
from training.dataset import load_dataset, split_events
from training.export import export_lstm
from training.train import (
    TrainConfig,
    _evaluate_loss,
    check_compatible,
    load_checkpoint,
    predict,
    save_checkpoint,
    train_model,
)


@pytest.fixture(scope="module")
def trained(toy_dataset):
    split = split_events(toy_dataset)
    # High lr and a tiny set: it overfits within a few dozen epochs, so patience fires.
    # Scalar target scale: the toy's next-frame changes are white noise, which per-horizon
    # scaling would weigh like the learnable far horizons (test_residual_model_parity
    # covers the per-horizon default).
    cfg = TrainConfig(lr=3e-3, max_epochs=150, patience=3, batch_size=4, seed=1,
                      per_horizon_norm=False,
                      model_args={"fc_units": 32, "hidden": 32, "head_units": 16})
    return split, train_model(toy_dataset, split, cfg, progress=False)


@pytest.mark.slow  # long end-to-end: .ci/run runs it (-m slow)
def test_loss_falls_and_early_stopping_fires(trained, toy_dataset):
    split, res = trained
    hist = res.history
    assert res.stop_reason.startswith("early stopping")
    assert len(hist) < 150
    assert res.best_epoch == len(hist) - 3  # patience 3 after the best epoch
    best = hist[res.best_epoch - 1]
    m = res.checkpoint["metrics"]
    assert best["train_loss"] < 0.7 * m["initial_train_loss"]
    assert best["val_loss"] < 0.8 * m["initial_val_loss"]
    assert best["val_loss"] == min(h["val_loss"] for h in hist)
    # The model returned is the best epoch's, not the last one's.
    from training.dataset import fit_norm, to_arrays

    norm = res.checkpoint["norm"]
    assert norm == fit_norm(toy_dataset.subset(split.train), residual=norm["residual"])
    x, y, m = to_arrays(toy_dataset.subset(split.val), norm)
    assert _evaluate_loss(res.model, x, y, m, "cpu") == pytest.approx(best["val_loss"], rel=1e-5)


def test_ann_trains(toy_dataset):
    split = split_events(toy_dataset)
    res = train_model(toy_dataset, split, TrainConfig(model="ann", lr=1e-3, max_epochs=4,
                                                      model_args={"units": 32}), progress=False)
    assert res.history[-1]["train_loss"] < res.history[0]["train_loss"] * 1.5
    preds = predict(res.model, res.checkpoint, toy_dataset.subset(split.test))
    assert preds[0].shape == (81, 31) and np.all(np.isfinite(preds[0]))


@pytest.mark.slow  # long end-to-end: .ci/run runs it (-m slow)
def test_progress_bar_counts_towards_early_stopping(toy_dataset, capsys):
    split = split_events(toy_dataset)
    cfg = TrainConfig(model="ann", lr=1e-3, max_epochs=300, patience=2,
                      model_args={"units": 8})
    res = train_model(toy_dataset, split, cfg, progress=True)
    err = capsys.readouterr().err
    assert "/2 epochs without validation improvement" in err  # the bar ends at the stop
    assert f"epoch={len(res.history)}/300" in err  # the epoch count beside it
    assert "/300 [" not in err  # no bar (nor ETA) towards the 300-epoch maximum


@pytest.mark.slow  # long end-to-end: .ci/run runs it (-m slow)
def test_torch_numpy_parity(trained, toy_dataset, tmp_path):
    split, res = trained
    core = export_lstm(res.model, res.checkpoint, tmp_path)
    seqs = toy_dataset.subset(split.test)
    torch_pred = predict(res.model, res.checkpoint, seqs)
    for s, tp in zip(seqs, torch_pred, strict=True):
        core.reset()
        stream = np.array([core.step({k: float(v[t]) for k, v in s.raw.items()})
                           for t in range(s.length)])
        assert np.max(np.abs(stream - tp)) < 1e-5
    again = LstmPredictor.load(tmp_path)
    assert again.meta["data_hash"] == toy_dataset.data_hash and again.meta["trained"]


@pytest.mark.slow  # long end-to-end: .ci/run runs it (-m slow)
def test_checkpoint_roundtrip_and_bad_checkpoints(trained, toy_dir, tmp_path):
    _, res = trained
    path = save_checkpoint(res.checkpoint, tmp_path / "lstm.pt")
    model, ckpt = load_checkpoint(path)
    for key in ("architecture", "args", "features", "norm", "horizon_s", "sample_time_s",
                "data_hash", "seed", "metrics"):
        assert key in ckpt
    x = torch.randn(2, 10, 6)
    torch.testing.assert_close(model(x), res.model(x))
    with pytest.raises(InputError, match="not found"):
        load_checkpoint(tmp_path / "missing.pt")
    bad = tmp_path / "bad.pt"
    bad.write_bytes(path.read_bytes()[:500])
    with pytest.raises(InputError, match="bad.pt: not a readable checkpoint"):
        load_checkpoint(bad)
    study = load_dataset(toy_dir, features="study")
    with pytest.raises(InputError, match="feature set mismatch"):
        check_compatible(ckpt, study, str(path))


@pytest.mark.slow  # long end-to-end: .ci/run runs it (-m slow)
def test_cli_train_and_evaluate(toy_dir, tmp_path, capsys):
    out = tmp_path / "train"
    rc = main(["train", "--data", str(toy_dir), "--out", str(out), "--lr", "1e-3",
               "--max-epochs", "2", "--no-progress"])
    assert rc == 0
    assert (out / "lstm_seed0.pt").is_file() and (out / "predictor" / "weights.npz").is_file()
    ev = tmp_path / "eval"
    rc = main(["evaluate", "--data", str(toy_dir), "--out", str(ev), "--seeds", "0,1",
               "--model", "lstm,zero,constant_accel,idm,mpc", "--lr", "1e-3", "--max-epochs", "2",
               "--no-progress", "--no-heldout"])
    metrics = json.loads((ev / "metrics.json").read_text())
    failed = [c for c in metrics["acceptance"] if not c["pass"]]
    assert rc == (1 if failed else 0)  # a failed acceptance check is exit code 1
    printed = capsys.readouterr().out
    assert ("[FAIL]" in printed) == bool(failed)
    # the validation split's RMSE (where models are chosen) per net and seed, by kind
    val = metrics["training"]["lstm"]["0"]["validation_rmse_mps2"]
    assert 0 < val["all"] < 10 and set(val) <= {"all", "cutins", "car_following"}
    assert val.get("cutins", val["all"]) > 0
    assert "validation split (where models are chosen), lstm seed 1: all " in printed
    assert {"split", "seeds", "data_hash", "models"} <= set(metrics)
    assert metrics["seeds"] == [0, 1]
    lstm = metrics["models"]["lstm"]
    assert len(lstm["rmse"]["per_seed"]) == 2 and {"mean", "std"} <= set(lstm["mae"])
    assert set(lstm["rmse_by_horizon_s"]["1.0"]) == {"mean", "std"}
    assert metrics["models"]["zero"]["rmse"]["std"] == 0.0
    assert {"idm", "mpc"} <= set(metrics["models"])
    assert metrics["models"]["idm"]["info"]["params"]["time_gap_s"] > 0
    st = metrics["event_statistics"]
    assert st["unit"] == "event" and set(st["paired"]) == {"zero", "constant_accel", "idm", "mpc",
                                                           "lstm_sa"}
    # the self-assessing predictor: scored per seed, per horizon after the warm-up, checked
    assert len(metrics["models"]["lstm_sa"]["rmse"]["per_seed"]) == 2
    table = metrics["assessment"]
    # (the toy events are 81 frames long: nothing is left after a 2 s warm-up + 2 s ahead)
    assert table["after_warmup"] and {"0.2", "0.5", "1.0"} <= set(table["paired"]["constant_accel"])
    assert len(table["checks"]) == 3 and "== test split, self-assessing predictor" in printed
    assert st["models"]["constant_accel"]["skill_by_horizon_s"]["1.0"] == 0.0
    lo, hi = st["models"]["lstm"]["rmse_ci95"]
    assert lo <= st["models"]["lstm"]["rmse"] <= hi
    assert metrics["zero_predictor_accuracy_pct"] == metrics["models"]["zero"]["accuracy_pct"]["mean"]
    assert metrics["heldout"] == {} and metrics["subsets"]["cutins"]["n_events"] > 0
    page = (ev / "index.html").read_text()
    assert "held-out events (bootstrap" in page and "the zero predictor scores" in page
    assert "<svg" in page and "http" not in page.replace("http://www.w3.org/2000/svg", "")
    # Reusing the checkpoints with another feature set is refused clearly.
    rc = main(["evaluate", "--data", str(toy_dir), "--out", str(tmp_path / "e2"), "--seeds", "0",
               "--model", "lstm", "--features", "study", "--checkpoints", str(ev / "checkpoints")])
    assert rc == 2
    assert "feature set mismatch" in capsys.readouterr().err
    assert main(["evaluate", "--data", str(toy_dir), "--model", "gpt"]) == 2
    rc = main(["evaluate", "--data", str(toy_dir), "--out", str(tmp_path / "e3"), "--seeds", "0",
               "--model", "lstm", "--split", "recording", "--checkpoints", str(ev / "checkpoints")])
    assert rc == 2 and "may be among the test events" in capsys.readouterr().err


def test_residual_model_parity(toy_dataset, tmp_path):
    """A model that predicts the change from the current acceleration: same parity."""
    split = split_events(toy_dataset)
    res = train_model(toy_dataset, split, TrainConfig(lr=1e-3, max_epochs=2, residual=True,
                                                      model_args={"hidden": 48}),
                      progress=False)
    core = export_lstm(res.model, res.checkpoint, tmp_path)
    assert core.residual and core.meta["norm"]["target_scale_folded"]  # per-horizon default
    assert core.domain.enabled
    s = toy_dataset.subset(split.test)[0]
    ref = predict(res.model, res.checkpoint, [s])[0]
    stream = np.array([core.step({k: float(v[t]) for k, v in s.raw.items()})
                       for t in range(s.length)])
    assert np.max(np.abs(stream - ref)) < 1e-5
    assert np.max(np.abs(core.predict_sequence(s.features) - ref)) < 1e-5


def test_cli_nan_features_is_a_clear_error(toy_dir, tmp_path, capsys):
    import pandas as pd

    ft = pd.read_csv(toy_dir / "features.csv")
    ft.loc[3, "v_sv_mps"] = float("nan")
    ft.to_csv(tmp_path / "features.csv", index=False)
    (tmp_path / "events.csv").write_bytes((toy_dir / "events.csv").read_bytes())
    assert main(["train", "--data", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "features.csv: v_sv_mps (line 5)" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()  # nothing written


@pytest.mark.slow  # long end-to-end: .ci/run runs it (-m slow)
def test_evaluate_scores_each_heldout_condition_in_its_own_table(toy_dir, tmp_path, capsys,
                                                               monkeypatch):
    """A held-out set from other generator settings is built, scored, and tabled apart."""
    from training import heldout

    tiny = heldout.Condition("tiny_2lanes", ("--lanes", "2", "--seed", "9", "--recordings", "1",
                                             "--duration-s", "60", "--cutin-rate", "600"),
                             car_following=5, text="a tiny classic 2+2 recording")
    monkeypatch.setattr(heldout, "CONDITIONS", (tiny,))
    hd = tmp_path / "heldout"
    rc = main(["evaluate", "--data", str(toy_dir), "--out", str(tmp_path / "ev"), "--seeds", "0",
               "--model", "lstm,zero,constant_accel", "--lr", "1e-3", "--max-epochs", "2",
               "--no-progress", "--heldout-dir", str(hd)])
    assert rc == 0
    out = capsys.readouterr().out
    assert "== held-out tiny_2lanes: a tiny classic 2+2 recording" in out
    metrics = json.loads((tmp_path / "ev" / "metrics.json").read_text())
    h = metrics["heldout"]["tiny_2lanes"]
    assert h["n_events"] >= 1 and set(h["models"]) == {"lstm", "lstm_sa", "zero",
                                                        "constant_accel"}
    assert {"resampled_5hz", "measurement_noise", "switch_to_5hz_noise"} <= set(metrics["heldout"])
    assert [c["check"] for c in h["assessment"]["checks"]][0] == (
        "tiny_2lanes: lstm_sa <= 1.05 x persistence at every horizon after the warm-up")
    assert [c["check"].split(": ")[1] for c in h["acceptance"]] == [
        "lstm < persistence at every horizon >= 1 s", "lstm <= 1.1 x persistence at every horizon"]
    assert (hd / "tiny_2lanes" / "heldout.json").is_file()
    assert "Held-out tiny_2lanes" in (tmp_path / "ev" / "index.html").read_text()


@pytest.mark.slow  # long end-to-end: .ci/run runs it (-m slow)
@pytest.mark.parametrize("fallback", ["clip", "decay"])
def test_evaluation_applies_the_cores_fallback(trained, toy_dataset, tmp_path, fallback):
    """`mil evaluate` (training.train.predict) scores the LSTM with the fallback its
    meta.json names, exactly as the core streams it, out of the envelope too."""
    split, res = trained
    ckpt = dict(res.checkpoint)
    s = toy_dataset.subset(split.test)[0]
    dom = dict(ckpt["domain"])
    # Shrink the envelope so that part of the event lies outside it.
    mid = np.median(s.features, axis=0)
    dom.update(min=np.minimum(mid, s.features.max(axis=0)).tolist(),
               max=np.maximum(mid, s.features.min(axis=0)).tolist(), fallback=fallback)
    ckpt["domain"] = dom
    core = export_lstm(res.model, ckpt, tmp_path)
    assert core.domain.fallback == fallback
    assert np.any(core.domain.weight(s.features) < 1.0)
    ref = predict(res.model, ckpt, [s])[0]
    stream = np.array([core.step({k: float(v[t]) for k, v in s.raw.items()})
                       for t in range(s.length)])
    assert np.max(np.abs(stream - ref)) < 1e-5
    plain = predict(res.model, {**ckpt, "domain": None}, [s])[0]
    assert np.max(np.abs(ref - plain)) > 1e-3  # the fallback did act


def test_evaluate_reuses_cached_nets_until_a_setting_changes(toy_dir, tmp_path, monkeypatch):
    """The second run with the same data and settings trains nothing and scores the same;
    another learning rate trains again."""
    from training import evaluate

    monkeypatch.setenv("MIL_CACHE_DIR", str(tmp_path / "cache"))
    args = ["evaluate", "--data", str(toy_dir), "--seeds", "0", "--model", "lstm,constant_accel",
            "--max-epochs", "2", "--no-progress", "--no-heldout"]
    assert main([*args, "--lr", "1e-3", "--out", str(tmp_path / "a")]) in (0, 1)
    assert list((tmp_path / "cache" / "training").glob("lstm_seed0-*.pt"))
    calls = []
    real = evaluate.train_model
    monkeypatch.setattr(evaluate, "train_model", lambda *a, **k: calls.append(1) or real(*a, **k))
    assert main([*args, "--lr", "1e-3", "--out", str(tmp_path / "b")]) in (0, 1)
    assert calls == []
    first, again = (json.loads((tmp_path / d / "metrics.json").read_text()) for d in "ab")
    assert first["models"]["lstm"]["rmse"] == again["models"]["lstm"]["rmse"]
    assert main([*args, "--lr", "2e-3", "--out", str(tmp_path / "c")]) in (0, 1)
    assert calls == [1]
    assert main([*args, "--lr", "1e-3", "--out", str(tmp_path / "d"), "--no-model-cache"]) in (0, 1)
    assert calls == [1, 1]


def test_nets_trained_side_by_side_equal_nets_trained_in_turn(toy_dir, tmp_path, monkeypatch):
    """--jobs 2 trains the two nets in two processes (one torch thread each of --threads
    2): the same checkpoints' scores as training them in turn with one thread."""
    monkeypatch.setenv("MIL_CACHE", "0")
    args = ["evaluate", "--data", str(toy_dir), "--seeds", "0,1", "--model",
            "lstm,constant_accel", "--max-epochs", "2", "--lr", "1e-3", "--no-progress",
            "--no-heldout"]
    assert main([*args, "--jobs", "2", "--threads", "2", "--out", str(tmp_path / "a")]) in (0, 1)
    assert main([*args, "--jobs", "1", "--threads", "1", "--out", str(tmp_path / "b")]) in (0, 1)
    side, turn = (json.loads((tmp_path / d / "metrics.json").read_text()) for d in "ab")
    assert side["train_config"]["threads"] == turn["train_config"]["threads"] == 1
    assert side["models"]["lstm"]["rmse"] == turn["models"]["lstm"]["rmse"]
    assert side["training"]["lstm"]["1"]["epochs"] == 2
    assert (tmp_path / "a" / "checkpoints" / "lstm_seed1.pt").is_file()
    assert main([*args, "--jobs", "-1"]) == 2
