"""Dataset: targets, split (no leakage), normalisation on train only, bad input."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from mil.errors import InputError, ValidationError
from training.dataset import fit_norm, future_values, load_dataset, split_events


def test_targets_next_frame_and_interpolation():
    a = np.arange(10, dtype=float) ** 2
    vals, mask = future_values(a, np.array([1.0, 2.5, 5.0]))
    assert vals[0, 0] == 1.0  # 0.04 s ahead = the next frame exactly
    assert vals[0, 1] == pytest.approx(0.5 * (4 + 9))  # 0.1 s = 2.5 frames, interpolated
    assert vals[4, 2] == 81.0
    assert mask[4, 2] and not mask[5, 2]  # beyond the recorded window: masked, not invented
    assert mask[6, 1] and not mask[7, 1]


def test_dataset_shapes(toy_dataset):
    s = toy_dataset.sequences[0]
    assert s.features.shape == (81, 6) and s.targets.shape == (81, 31)
    assert toy_dataset.feature_names[0] == "d_clip_m"  # the bounded default set
    np.testing.assert_allclose(s.targets[:-1, 0], s.raw["a_sv_mps2"][1:])


@pytest.mark.parametrize("by", ["event", "recording"])
def test_no_event_in_train_and_test(toy_dataset, by):
    sp = split_events(toy_dataset, by=by, seed=5)
    train, val, test = set(sp.train), set(sp.val), set(sp.test)
    assert train and val and test
    assert not (train & test) and not (train & val) and not (val & test)
    assert train | val | test == {s.event_id for s in toy_dataset.sequences}
    key = {s.event_id: (s.split_key if by == "event" else s.recording_id)
           for s in toy_dataset.sequences}
    assert not ({key[e] for e in train} & {key[e] for e in test})
    assert split_events(toy_dataset, by=by, seed=5).test == sp.test  # fixed seed


def test_norm_fitted_on_train_only(toy_dataset):
    sp = split_events(toy_dataset)
    train = toy_dataset.subset(sp.train)
    norm = fit_norm(train)
    test = toy_dataset.subset(sp.test)
    for s in test:  # changing test data must not move the statistics
        s_features = s.features.copy()
        s.features[:] = 1e6
        assert fit_norm(train) == norm
        s.features[:] = s_features
    np.testing.assert_allclose(norm["mean"], np.concatenate([s.features for s in train]).mean(0))


def _copy(toy_dir, tmp_path):
    ev = pd.read_csv(toy_dir / "events.csv")
    ft = pd.read_csv(toy_dir / "features.csv")
    return ev, ft


def test_nan_feature_names_file_column_and_line(toy_dir, tmp_path):
    ev, ft = _copy(toy_dir, tmp_path)
    ft.loc[5, "d_m"] = np.nan
    ev.to_csv(tmp_path / "events.csv", index=False)
    ft.to_csv(tmp_path / "features.csv", index=False)
    with pytest.raises(ValidationError) as exc:
        load_dataset(tmp_path)
    msg = str(exc.value)
    assert "features.csv: d_m" in msg and "line 7" in msg and "NaN" in msg


def test_missing_column_and_empty_and_unknown_event(toy_dir, tmp_path):
    ev, ft = _copy(toy_dir, tmp_path)
    ev.to_csv(tmp_path / "events.csv", index=False)
    ft.drop(columns=["v_pv_mps"]).to_csv(tmp_path / "features.csv", index=False)
    with pytest.raises(ValidationError, match="v_pv_mps: column missing"):
        load_dataset(tmp_path)
    ft.iloc[:0].to_csv(tmp_path / "features.csv", index=False)
    with pytest.raises(InputError, match="empty"):
        load_dataset(tmp_path)
    (tmp_path / "features.csv").write_text("")
    with pytest.raises(InputError, match="empty"):
        load_dataset(tmp_path)
    ev.iloc[1:].to_csv(tmp_path / "events.csv", index=False)
    ft.to_csv(tmp_path / "features.csv", index=False)
    with pytest.raises(ValidationError, match="not listed in events.csv"):
        load_dataset(tmp_path)
    with pytest.raises(InputError, match="not found"):
        load_dataset(tmp_path / "nowhere")


def test_gap_in_frames_and_bad_feature_set(toy_dir, tmp_path):
    ev, ft = _copy(toy_dir, tmp_path)
    ev.to_csv(tmp_path / "events.csv", index=False)
    ft.drop(index=[10]).to_csv(tmp_path / "features.csv", index=False)
    with pytest.raises(ValidationError, match="not contiguous"):
        load_dataset(tmp_path)
    with pytest.raises(InputError, match="unknown feature"):
        load_dataset(toy_dir, features="fancy")


def test_too_few_events(toy_dir, tmp_path):
    ev, ft = _copy(toy_dir, tmp_path)
    keep = ev["event_id"].iloc[:2]
    ev[ev["event_id"].isin(keep)].to_csv(tmp_path / "events.csv", index=False)
    ft[ft["event_id"].isin(keep)].to_csv(tmp_path / "features.csv", index=False)
    with pytest.raises(InputError, match="at least 3"):
        split_events(load_dataset(tmp_path))
