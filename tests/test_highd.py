"""mil.highd: round trip, direction normalisation, consistency, and malformed files."""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from mil import highd
from mil.errors import ValidationError
from mil.highd import reader as highd_reader

FIXTURE = Path(__file__).parent / "fixtures" / "highd"
UPPER = [8.5, 12.4, 16.3]  # 2+2 lanes: laneIds 2, 3 | median 4 | 5, 6
LOWER = [20.5, 24.4, 28.3]


# ----------------------------------------------------------------------------- helpers


def _raw_row(**values) -> dict:
    row = {snake: 0 if camel in highd.TRACK_INT_COLUMNS else 0.0
           for camel, snake in highd.TRACK_FIELDS.items()}
    row.update(values)
    return row


def _two_vehicle_recording(direction: int) -> tuple[pd.DataFrame, pd.Series, pd.Series]:
    """A follower (id 1) behind a leader (id 2) in one lane, hand-made in image coords.

    Both vehicles move along travel at 30 and 28 m/s; the follower brakes at 0.5 m/s^2 and
    drifts left at 0.2 m/s. Direction 2 moves towards +x in the lower lanes; direction 1
    is the exact mirror image (x -> 400 - x - width, y mirrored about the median centre).
    """
    rows = []
    median_c = (UPPER[-1] + LOWER[0]) / 2
    for f in range(1, 11):
        t = (f - 1) * 0.04
        for vid, x_rear, v, a, length, w in ((1, 100.0, 30.0, -0.5, 4.5, 1.8),
                                             (2, 130.0, 28.0, 0.0, 12.0, 2.5)):
            xr = x_rear + v * t + a * t * t / 2
            vel = v + a * t
            y_c = 27.0 - (0.2 * t if vid == 1 else 0.0)  # rightmost lower lane, drifting left
            x_img, y_img = xr, y_c - w / 2
            vy = -0.2 if vid == 1 else 0.0
            sign = 1.0
            if direction == 1:
                x_img = 400.0 - xr - length
                y_img = 2 * median_c - y_c - w / 2
                sign = -1.0
                vy = -vy
            rows.append(_raw_row(frame=f, id=vid, x=x_img, y=y_img, width=length, height=w,
                                 x_velocity=sign * vel, y_velocity=vy,
                                 x_acceleration=sign * a,
                                 lane_id=6 if direction == 2 else 2))
    df = pd.DataFrame(rows).sort_values(["id", "frame"]).reset_index(drop=True)
    # Neighbours and headway columns as highD defines them.
    lead = df[df.id == 2].set_index("frame")
    fol = df.id == 1
    gap = np.abs(lead.loc[df.frame[fol], "x"].to_numpy() - df.x[fol].to_numpy()) - np.where(
        direction == 2, 4.5, 12.0)
    v_f = np.abs(df.x_velocity[fol].to_numpy())
    v_l = np.abs(lead.loc[df.frame[fol], "x_velocity"].to_numpy())
    df.loc[fol, "preceding_id"] = 2
    df.loc[df.id == 2, "following_id"] = 1
    df.loc[fol, "dhw"] = gap
    df.loc[fol, "thw"] = gap / v_f
    df.loc[fol, "ttc"] = gap / (v_f - v_l)
    df.loc[fol, "preceding_x_velocity"] = lead.loc[df.frame[fol], "x_velocity"].to_numpy()
    cls = pd.Series({1: "Car", 2: "Truck"})
    drv = pd.Series({1: direction, 2: direction})
    return df, cls, drv


def _meta(rid: int, n_vehicles: int = 2) -> dict:
    return dict(id=rid, frame_rate=25.0, location_id=0, speed_limit=-1, month="12.2026",
                week_day="Sun", start_time="10:00", duration=0.4, total_driven_distance=1.0,
                total_driven_time=1.0, num_vehicles=n_vehicles, num_cars=1, num_trucks=1,
                upper_lane_markings=UPPER, lower_lane_markings=LOWER)


def _write(folder: Path, rid: int, direction: int) -> pd.DataFrame:
    tracks, cls, drv = _two_vehicle_recording(direction)
    meta = highd.tracks_meta_from_tracks(tracks, cls, drv)
    highd.write_recording(folder, rid, tracks, meta, _meta(rid))
    return tracks


@pytest.fixture()
def bad(tmp_path: Path):
    """Copy of the fixture recording to edit; yields (folder, paths by kind)."""
    folder = tmp_path / "rec"
    shutil.copytree(FIXTURE, folder)
    return folder, highd.recording_files(folder, 1)


def _problems(folder: Path) -> str:
    before = sorted(p.name for p in folder.iterdir())
    with pytest.raises(ValidationError) as info:
        highd.read_recording(folder, 1)
    assert sorted(p.name for p in folder.iterdir()) == before  # reading writes nothing
    return str(info.value)


# ----------------------------------------------------------------------------- round trip


def test_round_trip_gives_the_values_written(tmp_path):
    written = _write(tmp_path, 7, direction=2)
    files = highd.recording_files(tmp_path, 7)
    raw = pd.read_csv(files["tracks"])
    assert tuple(raw.columns) == highd.TRACK_COLUMNS  # highD's order
    for camel, snake in highd.TRACK_FIELDS.items():
        np.testing.assert_allclose(raw[camel].to_numpy(), np.round(written[snake], 2), atol=1e-9,
                                   err_msg=camel)
    meta = pd.read_csv(files["tracksMeta"])
    assert tuple(meta.columns) == highd.TRACKS_META_COLUMNS
    assert meta["minDHW"].tolist()[1] == -1.0  # the leader never has a preceding vehicle
    assert meta["numFrames"].tolist() == [10, 10]
    rec_meta = pd.read_csv(files["recordingMeta"], dtype=str)
    assert rec_meta["upperLaneMarkings"][0] == "8.50;12.40;16.30"

    rec = highd.read_recording(files["tracks"])  # any of the three files works
    assert rec.recording_id == 7 and rec.frame_rate_hz == 25.0
    assert rec.meta["lower_lane_markings"] == tuple(LOWER)
    t = rec.tracks
    leader = t[t.id == 2]
    # Sentinels survive: no preceding vehicle -> ids and headways are 0.
    assert (leader[["preceding_id", "dhw_m", "thw_s", "ttc_s", "preceding_v_mps"]] == 0).all().all()
    fol = t[t.id == 1]
    np.testing.assert_allclose(fol.v_mps, np.round(30.0 - 0.5 * 0.04 * np.arange(10), 2))
    np.testing.assert_allclose(fol.a_mps2, -0.5)
    np.testing.assert_allclose(fol.x_m, np.round(written.x[written.id == 1], 2) + 2.25)
    assert (fol.preceding_id == 2).all() and (leader.following_id == 1).all()
    assert (t.lane == 1).all() and (t.direction == 2).all()  # laneId 6 = rightmost lower lane
    np.testing.assert_allclose(fol.vy_mps, 0.2)  # drifting left of travel (upwards)
    assert rec.vehicles.loc[2, "vehicle_class"] == "Truck"


def test_mirrored_directions_give_the_same_normalised_motion(tmp_path):
    _write(tmp_path / "d2", 1, direction=2)
    _write(tmp_path / "d1", 1, direction=1)
    t2 = highd.read_recording(tmp_path / "d2").tracks
    t1 = highd.read_recording(tmp_path / "d1").tracks
    assert (t1.direction == 1).all() and (t2.direction == 2).all()
    offset = t1.x_m.to_numpy() - t2.x_m.to_numpy()
    assert np.ptp(offset) < 0.011  # equal up to the choice of origin (2-decimal rounding)
    for col in ("y_m", "v_mps", "a_mps2", "vy_mps", "lane", "length_m", "width_m",
                "preceding_id", "following_id", "dhw_m", "thw_s", "ttc_s", "preceding_v_mps"):
        np.testing.assert_allclose(t1[col].to_numpy(), t2[col].to_numpy(), atol=0.011,
                                   err_msg=col)
    assert (t1.v_mps > 0).all()  # forward motion is positive after normalisation


def test_lane_index_counts_outer_areas_and_median():
    # 2+2: laneIds 2, 3 (direction 1) and 5, 6 (direction 2); 3+3: 2-4 and 6-8.
    d = np.array([1, 1, 2, 2])
    assert highd.lane_index(np.array([2, 3, 5, 6]), d, 2, 2).tolist() == [1, 2, 2, 1]
    d3 = np.array([1, 1, 1, 2, 2, 2])
    assert highd.lane_index(np.array([2, 3, 4, 6, 7, 8]), d3, 3, 3).tolist() == [1, 2, 3, 3, 2, 1]
    assert highd.lane_index(np.array([1, 4, 7]), np.array([1, 1, 2]), 2, 2).tolist() == [0, 0, 0]
    lanes = np.array([1, 2, 3, 1, 2, 3])
    assert highd.lane_id_from_index(lanes, d3, 3, 3).tolist() == [2, 3, 4, 8, 7, 6]


def test_fixture_neighbours_and_headways_are_consistent():
    rec = highd.read_recording(FIXTURE, 1)
    t = rec.tracks
    assert len(t) > 5000 and set(t.direction) == {1, 2}
    idx = pd.Series(np.arange(len(t)), index=pd.MultiIndex.from_arrays([t.id, t.frame]))
    has = t.preceding_id.to_numpy() != 0
    p = idx.loc[list(zip(t.preceding_id[has], t.frame[has], strict=True))].to_numpy()
    me = t[has]
    pre = t.iloc[p]
    # The preceding vehicle is ahead in the same lane and direction, and follows back.
    assert (pre.lane.to_numpy() == me.lane.to_numpy()).all()
    assert (pre.direction.to_numpy() == me.direction.to_numpy()).all()
    assert (pre.x_m.to_numpy() > me.x_m.to_numpy()).all()
    assert (pre.following_id.to_numpy() == me.id.to_numpy()).all()
    gap = pre.x_m.to_numpy() - pre.length_m.to_numpy() / 2 - me.x_m.to_numpy() - me.length_m / 2
    np.testing.assert_allclose(me.dhw_m, gap, atol=0.03)
    assert (me.dhw_m > 0).all()  # no collisions
    np.testing.assert_allclose(me.thw_s, me.dhw_m / me.v_mps, atol=0.011)
    np.testing.assert_allclose(me.preceding_v_mps, pre.v_mps.to_numpy(), atol=1e-9)
    closing = me.v_mps.to_numpy() - pre.v_mps.to_numpy()
    fast = closing > 0.5
    np.testing.assert_allclose(me.ttc_s[fast], me.dhw_m[fast] / closing[fast], rtol=0.05)
    # Signed, as real highD writes it: negative while the gap opens.
    opening = closing < -0.5
    assert opening.any()
    np.testing.assert_allclose(me.ttc_s[opening], me.dhw_m[opening] / closing[opening], rtol=0.05)
    none = t[~has]
    assert (none[["dhw_m", "thw_s", "ttc_s", "preceding_v_mps"]] == 0).all().all()
    # Left neighbours are in the lane to the left of travel (lane + 1) and really ahead /
    # alongside / behind.
    for side, shift in (("left", 1), ("right", -1)):
        for kind in ("preceding", "alongside", "following"):
            col = f"{side}_{kind}_id"
            h = t[col].to_numpy() != 0
            q = idx.loc[list(zip(t[col][h], t.frame[h], strict=True))].to_numpy()
            other, mine = t.iloc[q], t[h]
            assert (other.lane.to_numpy() == mine.lane.to_numpy() + shift).all(), col
            dx = other.x_m.to_numpy() - mine.x_m.to_numpy()
            reach = (other.length_m.to_numpy() + mine.length_m.to_numpy()) / 2
            if kind == "alongside":
                assert (np.abs(dx) <= reach + 0.02).all(), col
            elif kind == "preceding":
                assert (dx > 0).all(), col
            else:
                assert (dx < 0).all(), col
    # tracksMeta agrees with the tracks.
    counts = t.groupby("id").size()
    assert (rec.vehicles.loc[counts.index, "num_frames"] == counts).all()
    min_dhw = t[has].groupby("id").dhw_m.min()
    np.testing.assert_allclose(rec.vehicles.loc[min_dhw.index, "min_dhw"], min_dhw, atol=1e-9)


def test_read_recordings_reads_a_folder_with_progress(tmp_path, capsys):
    _write(tmp_path, 3, direction=2)
    _write(tmp_path, 4, direction=1)
    recs = highd.read_recordings(tmp_path, progress=True)
    assert [r.recording_id for r in recs] == [3, 4]
    assert "reading highD" in capsys.readouterr().err
    assert [r.recording_id for r in highd.read_recordings(tmp_path, ids=[4], progress=False)] == [4]


# ----------------------------------------------------------------------------- bad input


def _edit_csv(path: Path, fn) -> None:
    df = pd.read_csv(path, dtype=str, keep_default_na=False)
    df = fn(df)
    df.to_csv(path, index=False)


def _set_cells(path: Path, *edits) -> None:
    """Overwrite cells of a CSV file: each edit is (row or rows, column, text)."""
    def edit(d):
        for rows, column, text in edits:
            d.loc[rows, column] = text
        return d
    _edit_csv(path, edit)


def test_missing_file(bad):
    folder, files = bad
    files["tracksMeta"].unlink()
    msg = _problems(folder)
    assert "01_tracksMeta.csv: file not found" in msg


def test_missing_column(bad):
    folder, files = bad
    _edit_csv(files["tracks"], lambda d: d.drop(columns=["xVelocity"]))
    msg = _problems(folder)
    assert "01_tracks.csv: xVelocity: missing column" in msg


def test_unparseable_value_names_column_and_line(bad):
    folder, files = bad

    _set_cells(files["tracks"], (41, "y", "abc"))
    msg = _problems(folder)
    assert "01_tracks.csv: y (line 43): not a number (e.g. 'abc')" in msg


def test_nan_value(bad):
    folder, files = bad

    _set_cells(files["tracks"], ([9, 10], "dhw", ""))
    msg = _problems(folder)
    assert "01_tracks.csv: dhw (lines 11, 12): missing value" in msg


def test_non_integer_id(bad):
    folder, files = bad

    _set_cells(files["tracks"], (5, "precedingId", "2.5"))
    msg = _problems(folder)
    assert "01_tracks.csv: precedingId (line 7): not an integer" in msg


def test_empty_files(bad):
    folder, files = bad
    header = files["tracks"].read_text().splitlines()[0]
    files["tracks"].write_text(header + "\n")
    files["tracksMeta"].write_text("")
    msg = _problems(folder)
    assert "01_tracks.csv: file has no data rows" in msg
    assert "01_tracksMeta.csv: file is empty" in msg


def test_frame_gap_within_a_track(bad):
    folder, files = bad
    _edit_csv(files["tracks"], lambda d: d.drop(index=20))
    msg = _problems(folder)
    assert "01_tracks.csv: frame (line 22): frame gap within a track (vehicle 1 jumps" in msg
    # tracksMeta still says the old numFrames: reported too, in the same error.
    assert "01_tracksMeta.csv: numFrames" in msg and "inconsistent with the tracks" in msg


def test_duplicate_id_frame(bad):
    folder, files = bad
    _edit_csv(files["tracks"], lambda d: pd.concat([d.iloc[:31], d.iloc[30:]]))
    msg = _problems(folder)
    assert "01_tracks.csv: id/frame (line 33): duplicate (id, frame)" in msg


def test_unknown_neighbour_id(bad):
    folder, files = bad

    _set_cells(files["tracks"], ([3, 4], "leftFollowingId", "9999"))
    msg = _problems(folder)
    assert "01_tracks.csv: leftFollowingId (lines 5, 6): unknown vehicle id 9999" in msg


def test_tracks_meta_inconsistent_and_bad_values(bad):
    folder, files = bad

    _set_cells(files["tracksMeta"],
               (2, "numFrames", "5"),
               (3, "drivingDirection", "3"),
               (4, "class", "Bus"))
    msg = _problems(folder)
    assert "01_tracksMeta.csv: class (line 6): unknown class 'Bus'" in msg
    assert "01_tracksMeta.csv: drivingDirection (line 5): not a driving direction" in msg
    assert "01_tracksMeta.csv: numFrames (line 4): inconsistent with the tracks (vehicle 3" in msg


def test_bad_recording_meta(bad):
    folder, files = bad

    _set_cells(files["recordingMeta"],
               (0, "frameRate", "0"),
               (0, "upperLaneMarkings", "8.5;abc;16.3"),
               (0, "lowerLaneMarkings", "30.1;25.0"))
    msg = _problems(folder)
    assert "01_recordingMeta.csv: frameRate: 0.0 is not positive" in msg
    assert "01_recordingMeta.csv: upperLaneMarkings: malformed lane markings '8.5;abc;16.3'" in msg
    assert "01_recordingMeta.csv: lowerLaneMarkings: malformed lane markings '30.1;25.0'" in msg


def test_lane_id_outside_markings(bad):
    folder, files = bad

    _set_cells(files["tracks"], (7, "laneId", "12"))
    msg = _problems(folder)
    assert "01_tracks.csv: laneId (line 9): outside the lane markings (expected 1..9" in msg


def test_every_problem_of_every_file_at_once(bad):
    folder, files = bad
    _edit_csv(files["tracks"], lambda d: d.drop(columns=["laneId"]))
    _edit_csv(files["tracksMeta"], lambda d: d.drop(columns=["numLaneChanges"]))

    _set_cells(files["recordingMeta"], (0, "frameRate", "-25"))
    with pytest.raises(ValidationError) as info:
        highd.read_recording(folder, 1)
    fields = {(Path(p.file).name, p.field) for p in info.value.problems}
    assert {("01_tracks.csv", "laneId"), ("01_tracksMeta.csv", "numLaneChanges"),
            ("01_recordingMeta.csv", "frameRate")} <= fields
    assert str(info.value).startswith("3 problems found")


def test_folder_errors(tmp_path):
    with pytest.raises(ValidationError, match="folder not found"):
        highd.read_recordings(tmp_path / "nope")
    with pytest.raises(ValidationError, match="no highD recordings found"):
        highd.read_recordings(tmp_path)
    with pytest.raises(ValidationError, match="folder holds 0 recordings"):
        highd.read_recording(tmp_path)


def test_read_recordings_collects_problems_of_all_recordings(tmp_path):
    for rid in (1, 2):
        for p in FIXTURE.glob("01_*.csv"):
            shutil.copy(p, tmp_path / p.name.replace("01_", f"{rid:02d}_"))
    for rid in (1, 2):
        path = tmp_path / f"{rid:02d}_recordingMeta.csv"
        path.write_text(path.read_text().replace("\n1,", f"\n{rid},", 1))
    (tmp_path / "02_tracksMeta.csv").unlink()
    with pytest.raises(ValidationError) as info:
        highd.read_recordings(tmp_path, progress=False)
    assert [Path(p.file).name for p in info.value.problems] == ["02_tracksMeta.csv"]


def test_column_order_extra_columns_and_row_order_do_not_matter(bad):
    folder, files = bad
    reference = highd.read_recording(FIXTURE, 1).tracks
    df = pd.read_csv(files["tracks"])
    df["note"] = "extra"
    df = df[list(reversed(df.columns))].sample(frac=1.0, random_state=0)
    df.to_csv(files["tracks"], index=False)
    pd.testing.assert_frame_equal(highd.read_recording(folder, 1).tracks, reference)


def test_velocity_sign_must_match_driving_direction(bad):
    folder, files = bad

    def f(d):
        d.loc[0, "drivingDirection"] = "2" if d.loc[0, "drivingDirection"] == "1" else "1"
        return d
    _edit_csv(files["tracksMeta"], f)
    msg = _problems(folder)
    assert "01_tracks.csv: xVelocity (lines 2, 3, 4" in msg
    assert "sign contradicts drivingDirection" in msg and "of vehicle 1 in 01_tracksMeta.csv" in msg


def test_line_numbers_refer_to_the_file_even_when_rows_are_unsorted(bad):
    folder, files = bad
    df = pd.read_csv(files["tracks"])
    df = df.iloc[::-1]
    df.iloc[0, df.columns.get_loc("laneId")] = 12  # the file's first data row (line 2)
    df.to_csv(files["tracks"], index=False)
    msg = _problems(folder)
    assert "01_tracks.csv: laneId (line 2): outside the lane markings" in msg


# ----------------------------------------------------------------------------- cache


@pytest.fixture()
def cached(tmp_path: Path, monkeypatch):
    """The fixture recording with the parsed-recording cache in tmp_path/cache, on for
    small files too; yields (data folder, cache folder)."""
    from mil.highd import cache as highd_cache

    folder = tmp_path / "rec"
    shutil.copytree(FIXTURE, folder)
    monkeypatch.setenv("MIL_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("MIL_CACHE", raising=False)
    monkeypatch.setattr(highd_cache, "MIN_TRACKS_BYTES", 0)
    return folder, tmp_path / "cache" / "highd"


def _assert_same_recording(a: highd.Recording, b: highd.Recording) -> None:
    pd.testing.assert_frame_equal(a.tracks, b.tracks, check_exact=True)
    pd.testing.assert_frame_equal(a.vehicles, b.vehicles, check_exact=True)
    for name in ("recording_id", "frame_rate_hz", "meta", "upper_lane_markings_m",
                 "lower_lane_markings_m", "x_extent_m", "folder", "files"):
        assert getattr(a, name) == getattr(b, name), name


def _entries(cache: Path) -> list[Path]:
    if not cache.is_dir():
        return []
    return sorted(p for p in cache.glob("*.npz") if not p.name.startswith(".tmp"))


def _no_parsing(monkeypatch) -> None:
    def fail(*_args):
        raise AssertionError("parsed although the cache entry is valid")
    monkeypatch.setattr(highd_reader, "_read_validated", fail)


def test_cache_hit_returns_the_data_of_a_fresh_read_without_parsing(cached, monkeypatch):
    folder, cache = cached
    fresh = highd.read_recording(folder, 1, cache=False)
    assert _entries(cache) == []
    stored = highd.read_recording(folder, 1)
    assert len(_entries(cache)) == 1
    _no_parsing(monkeypatch)
    hit = highd.read_recording(folder, 1)
    _assert_same_recording(hit, fresh)
    _assert_same_recording(stored, fresh)
    assert not any(p.name.startswith(".tmp") for p in cache.iterdir())  # atomic writes


def test_cache_modified_file_is_read_again(cached):
    folder, cache = cached
    files = highd.recording_files(folder, 1)
    before = highd.read_recording(folder, 1)
    st = files["tracks"].stat()
    _edit_csv(files["tracks"], lambda df: df.assign(frontSightDistance="123.45"))
    os.utime(files["tracks"], ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))  # a later edit
    after = highd.read_recording(folder, 1)
    assert (after.tracks["front_sight_m"] == 123.45).all()
    assert not (before.tracks["front_sight_m"] == 123.45).all()
    assert len(_entries(cache)) == 1  # the stale entry was replaced, not kept beside
    _assert_same_recording(highd.read_recording(folder, 1, cache=False), after)
    # An edit that breaks the file is reported, never served from the cache.
    _edit_csv(files["tracks"], lambda df: df.assign(xVelocity="fast"))
    os.utime(files["tracks"], ns=(st.st_atime_ns, st.st_mtime_ns + 2 * 10**9))
    with pytest.raises(ValidationError, match="xVelocity"):
        highd.read_recording(folder, 1)


@pytest.mark.parametrize("damage", ["garbage", "truncated", "empty"])
def test_cache_corrupted_entry_is_ignored_and_rewritten(cached, monkeypatch, damage):
    folder, cache = cached
    fresh = highd.read_recording(folder, 1)
    (entry,) = _entries(cache)
    data = entry.read_bytes()
    entry.write_bytes({"garbage": b"not an npz" * 50, "truncated": data[: len(data) // 2],
                       "empty": b""}[damage])
    _assert_same_recording(highd.read_recording(folder, 1), fresh)
    _no_parsing(monkeypatch)  # rewritten: the next read is a hit again
    _assert_same_recording(highd.read_recording(folder, 1), fresh)


def test_cache_off_never_writes(cached, monkeypatch, tmp_path):
    folder, cache = cached
    highd.read_recording(folder, 1, cache=False)
    highd.read_recordings(folder, progress=False, cache=False)
    monkeypatch.setenv("MIL_CACHE", "0")
    highd.read_recording(folder, 1)
    assert not cache.exists()


def test_cache_skips_small_files_and_survives_an_unusable_cache_folder(bad, monkeypatch,
                                                                        tmp_path):
    folder, _ = bad
    monkeypatch.setenv("MIL_CACHE_DIR", str(tmp_path / "cache"))
    highd.read_recording(folder, 1)  # the fixture is far below MIN_TRACKS_BYTES
    assert not (tmp_path / "cache").exists()
    from mil.highd import cache as highd_cache

    monkeypatch.setattr(highd_cache, "MIN_TRACKS_BYTES", 0)
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("x")
    monkeypatch.setenv("MIL_CACHE_DIR", str(blocker))
    rec = highd.read_recording(folder, 1)  # cannot store: still returns the recording
    assert len(rec.tracks) > 0 and blocker.read_text() == "x"


def test_cache_drops_entries_of_deleted_recordings(cached, tmp_path):
    folder, cache = cached
    other = tmp_path / "other"
    shutil.copytree(FIXTURE, other)
    highd.read_recording(other, 1)
    shutil.rmtree(other)
    (cache / ".tmp-in-progress.npz").write_bytes(b"another process is writing")
    highd.read_recording(folder, 1)  # a miss: stores, then prunes
    (entry,) = _entries(cache)
    assert entry == highd_cache_entry(folder)
    assert (cache / ".tmp-in-progress.npz").exists()


def highd_cache_entry(folder: Path) -> Path:
    from mil.highd import cache as highd_cache

    return highd_cache.entry_path(highd_cache.file_stamps(highd.recording_files(folder, 1)))


def test_a_non_positive_size_is_reported_once_and_an_oversized_one_by_the_range(bad):
    folder, files = bad
    _set_cells(files["tracks"], (0, "width", "-4.5"), (1, "width", "80"))
    with pytest.raises(ValidationError) as info:
        highd.read_recording(folder, 1, cache=False)
    width = [p for p in info.value.problems if p.field in ("width", "width/height")]
    assert [(p.field, p.rows) for p in width] == [("width/height", "line 2"), ("width", "line 3")]
