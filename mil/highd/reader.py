"""highD recordings: schema, reader (validation + normalisation) and writer.

This is the only module that knows highD's camelCase names. A recording is three files,
``XX_tracks.csv``, ``XX_tracksMeta.csv`` and ``XX_recordingMeta.csv`` (XX = two-digit id),
in the format of the highD dataset (Krajewski et al., ITSC 2018; format as in the official
tooling, summarised in docs/highd.md):

- x, y are the upper-left corner of the bounding box in image coordinates (y grows
  downwards); ``width`` is the vehicle's length, ``height`` its width;
- driving direction 1 (upper lanes) moves towards -x, direction 2 (lower lanes) towards +x;
- neighbour ``*Id`` columns are 0 when there is no such vehicle; dhw, thw, ttc and
  precedingXVelocity are 0 without a preceding vehicle, ttc is 0 where it is not defined
  and signed (negative while the gap to the preceding vehicle opens);
- laneId counts every area between lane markings, the outer ones and the median included.

:func:`read_recording` validates a recording (every problem at once, as one
:class:`~mil.errors.ValidationError` naming file, column and lines) and normalises it once
to "along the direction of travel" (see :class:`Recording`). :func:`write_recording`
writes the three files from snake_case tables (used by ``mil synth``).
"""
from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from mil.errors import Problem, ValidationError
from mil.highd.schema import (
    _FILE_RE,
    _KINDS,
    NEIGHBOUR_COLUMNS,
    NEIGHBOUR_FIELDS,
    TRACKS_META_FIELDS,
    list_recording_ids,
    recording_files,
)
from mil.highd.validate import (
    _cross_check,
    _read_csv,
    _validate_recording_meta,
    _validate_tracks,
    _validate_tracks_meta,
)
from mil.validation import Checker, line_list

# ---------------------------------------------------------------------------- result


@dataclass
class Recording:
    """One highD recording, validated and normalised to the direction of travel.

    ``tracks`` (one row per vehicle per frame, sorted by ``(id, frame)``) has the columns
    ``frame, id`` and, normalised so that both driving directions look alike:

    - ``x_m``: bounding-box centre along the direction of travel [m]; direction 2 keeps the
      image x, direction 1 is mirrored about ``x_extent_m`` (``x_extent_m - x_centre``), so
      both increase from the entry border of the observed segment;
    - ``y_m``: lateral centre position [m], positive to the left of travel, measured from
      the direction's outermost (rightmost) lane marking;
    - ``length_m, width_m``; ``v_mps, a_mps2``: speed and acceleration along travel
      (braking negative); ``vy_mps, ay_mps2``: lateral, positive to the left;
    - ``lane``: lane index within the direction, 1 = rightmost driving lane (0 when the
      vehicle is outside the driving lanes: shoulder or median area); ``direction`` (1/2);
    - neighbour ids ``preceding_id, following_id, left_preceding_id, left_alongside_id,
      left_following_id, right_preceding_id, right_alongside_id, right_following_id``
      (0 = none; highD already defines left/right relative to the direction of travel);
    - ``dhw_m, thw_s, ttc_s`` (ttc signed: negative while the gap opens; 0 = no preceding
      vehicle / not defined, as in highD: mask
      on ``preceding_id``), ``preceding_v_mps`` (preceding vehicle's speed along travel,
      0 when none), ``lane_id`` (highD's raw laneId).

    ``vehicles`` is tracksMeta (snake_case, index ``id``), ``meta`` recordingMeta as a
    dict (snake_case; lane markings as tuples of floats).
    """

    recording_id: int
    frame_rate_hz: float
    meta: dict
    vehicles: pd.DataFrame
    tracks: pd.DataFrame
    folder: Path | None = None
    upper_lane_markings_m: tuple[float, ...] = ()
    lower_lane_markings_m: tuple[float, ...] = ()
    x_extent_m: float = 0.0
    files: dict[str, Path] = field(default_factory=dict)

    @property
    def lanes_per_direction(self) -> dict[int, int]:
        """Number of driving lanes per driving direction (1: upper, 2: lower)."""
        return {1: len(self.upper_lane_markings_m) - 1, 2: len(self.lower_lane_markings_m) - 1}

    @property
    def dt_s(self) -> float:
        return 1.0 / self.frame_rate_hz


# ---------------------------------------------------------------------------- reading


def _resolve(path: str | Path, recording_id: int | None) -> tuple[Path, int]:
    path = Path(path)
    m = _FILE_RE.match(path.name)
    if m and not path.is_dir():
        rid = int(m.group(1))
        if recording_id is not None and recording_id != rid:
            raise ValidationError([Problem(str(path), "recording_id",
                                           f"file is recording {rid}, not {recording_id}")])
        return path.parent, rid
    if recording_id is None:
        if not path.is_dir():
            raise ValidationError([Problem(str(path), "", "not found",
                                           "a highD folder or one of its XX_*.csv files")])
        ids = list_recording_ids(path)
        if len(ids) != 1:
            raise ValidationError([Problem(
                str(path), "recording_id",
                f"folder holds {len(ids)} recordings ({', '.join(map(str, ids)) or 'none'})",
                "a recording id, or a folder with exactly one recording")])
        return path, ids[0]
    return path, int(recording_id)


def resolve_recording(path: str | Path, recording_id: int | None = None) -> tuple[Path, int]:
    """(folder, recording id) for a folder (+ id) or one of a recording's files."""
    return _resolve(path, recording_id)


def read_recording(path: str | Path, recording_id: int | None = None, *,
                   cache: bool = True) -> Recording:
    """Read, validate and normalise one highD recording.

    Parameters
    ----------
    path:
        A folder (then ``recording_id`` selects the recording; it may be omitted when the
        folder holds exactly one) or any of the recording's three files.
    recording_id:
        The recording's number (``XX`` in the file names).
    cache:
        Use the parsed-recording cache (:mod:`mil.highd.cache`; also off when the
        environment sets ``MIL_CACHE=0``): files whose path, size, mtime and inode match a
        stored entry are loaded from it without parsing or validating again (they passed
        validation when stored); otherwise a successful read is stored for next time.

    Raises :class:`~mil.errors.ValidationError` listing every problem found (file,
    column, file lines): missing files or columns, empty files, unparseable values, NaN,
    duplicate ``(id, frame)``, frame gaps within a track, neighbour ids that do not exist
    in that frame, laneIds outside the lane markings, tracksMeta inconsistent with the
    tracks, bad recordingMeta (frameRate, lane markings).
    """
    folder, rid = _resolve(path, recording_id)
    files = recording_files(folder, rid)
    stamps = None
    if cache:
        from mil.highd import cache as highd_cache

        stamps = highd_cache.file_stamps(files) if highd_cache.enabled_by_env() else None
        if highd_cache.wants_cache(stamps):
            hit = highd_cache.load(stamps)
            if hit is not None:
                return Recording(folder=folder, files=files, **hit)
        else:
            stamps = None
    rec = _read_validated(folder, rid, files)
    if stamps is not None and highd_cache.file_stamps(files) == stamps:  # unchanged meanwhile
        highd_cache.store(rec, stamps)
    return rec


def _read_validated(folder: Path, rid: int, files: dict[str, Path]) -> Recording:
    ck = Checker(folder)
    text = {"month": str, "weekDay": str, "startTime": str,
            "upperLaneMarkings": str, "lowerLaneMarkings": str}
    frames = {kind: _read_csv(files[kind], ck, text if kind == "recordingMeta" else None)
              for kind in _KINDS}

    rec_meta = _validate_recording_meta(frames["recordingMeta"], files["recordingMeta"], rid,
                                        ck)
    vehicles = _validate_tracks_meta(frames["tracksMeta"], files["tracksMeta"], ck)
    tracks = _validate_tracks(frames["tracks"], files["tracks"], ck)
    if tracks is not None and vehicles is not None:
        _cross_check(tracks, vehicles, files, ck)
    if tracks is not None and rec_meta is not None:
        n_lane_ids = len(rec_meta["upper_lane_markings"]) + len(rec_meta["lower_lane_markings"]) + 1
        lane = tracks["laneId"].to_numpy()
        bad = (lane < 1) | (lane > n_lane_ids)
        if bad.any():
            ck.add("laneId", "outside the lane markings",
                   f"1..{n_lane_ids} (areas between the recordingMeta lane "
                   "markings, outer areas and median included)",
                   line_list(np.sort(tracks.index.to_numpy()[bad])), file=str(files["tracks"]))
    if ck.problems:
        raise ValidationError(ck.problems)
    return _normalise(rid, folder, files, tracks, vehicles, rec_meta)


def read_recordings(folder: str | Path, ids: Iterable[int] | None = None,
                    progress: bool = True, *, cache: bool = True) -> list[Recording]:
    """Read every recording in ``folder`` (or those in ``ids``), with a tqdm progress bar.

    Problems of all recordings are collected and raised together as one
    :class:`~mil.errors.ValidationError`.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise ValidationError([Problem(str(folder), "", "folder not found",
                                       "a folder with highD recordings XX_tracks.csv, ...")])
    id_list = list_recording_ids(folder) if ids is None else [int(i) for i in ids]
    if not id_list:
        raise ValidationError([Problem(str(folder), "", "no highD recordings found",
                                       "files named XX_tracks.csv, XX_tracksMeta.csv, "
                                       "XX_recordingMeta.csv")])
    from tqdm import tqdm

    recordings, problems = [], []
    for rid in tqdm(id_list, desc="reading highD", unit="rec", disable=not progress):
        try:
            recordings.append(read_recording(folder, rid, cache=cache))
        except ValidationError as exc:
            problems.extend(exc.problems)
    if problems:
        raise ValidationError(problems)
    return recordings


# ---------------------------------------------------------------------------- normalising


def lane_index(lane_id: np.ndarray, direction: np.ndarray, n_upper: int,
               n_lower: int) -> np.ndarray:
    """Lane within the direction, 1 = rightmost in travel; 0 outside the driving lanes.

    highD's laneId counts from the top of the image: 1 is the area above the first upper
    marking, 2..n_upper+1 the upper lanes (direction 1, towards -x, so laneId 2 is its
    rightmost lane), n_upper+2 the median, then the lower lanes (direction 2, towards +x,
    so the largest is its rightmost lane) and the outer area below.
    """
    lane_id = np.asarray(lane_id)
    up = lane_id - 1
    top_lower = n_upper + 3
    low = (n_upper + n_lower + 3) - lane_id
    lane = np.where(direction == 1, up, low)
    valid = np.where(direction == 1, (lane_id >= 2) & (lane_id <= n_upper + 1),
                     (lane_id >= top_lower) & (lane_id <= n_upper + n_lower + 2))
    return np.where(valid, lane, 0).astype(np.int64)


def lane_id_from_index(lane: np.ndarray, direction: np.ndarray, n_upper: int,
                       n_lower: int) -> np.ndarray:
    """Inverse of :func:`lane_index` for driving lanes (lane >= 1)."""
    lane = np.asarray(lane)
    return np.where(direction == 1, lane + 1, (n_upper + n_lower + 3) - lane).astype(np.int64)


def _normalise(rid: int, folder: Path, files: dict[str, Path], raw: pd.DataFrame,
               vehicles: pd.DataFrame, meta: dict) -> Recording:
    upper, lower = meta["upper_lane_markings"], meta["lower_lane_markings"]
    ids = raw["id"].to_numpy()
    lut = np.zeros(int(max(ids.max(), vehicles["id"].max())) + 1, dtype=np.int64)
    lut[vehicles["id"].to_numpy()] = vehicles["drivingDirection"].to_numpy()
    direction = lut[ids]
    sign = np.where(direction == 1, -1.0, 1.0)
    x, y = raw["x"].to_numpy(), raw["y"].to_numpy()
    length, width = raw["width"].to_numpy(), raw["height"].to_numpy()
    x_extent = float(np.max(x + length))
    xc, yc = x + length / 2.0, y + width / 2.0
    preceding = raw["precedingId"].to_numpy()
    out = {
        "frame": raw["frame"].to_numpy(),
        "id": ids,
        "x_m": np.where(direction == 1, x_extent - xc, xc),
        "y_m": np.where(direction == 1, yc - upper[0], lower[-1] - yc),
        "length_m": length,
        "width_m": width,
        "v_mps": sign * raw["xVelocity"].to_numpy() + 0.0,
        "vy_mps": -sign * raw["yVelocity"].to_numpy() + 0.0,
        "a_mps2": sign * raw["xAcceleration"].to_numpy() + 0.0,
        "ay_mps2": -sign * raw["yAcceleration"].to_numpy() + 0.0,
        "lane": lane_index(raw["laneId"].to_numpy(), direction, len(upper) - 1, len(lower) - 1),
        "direction": direction,
    }
    for col, snake in zip(NEIGHBOUR_COLUMNS, NEIGHBOUR_FIELDS, strict=True):
        out[snake] = raw[col].to_numpy()
    out["dhw_m"] = raw["dhw"].to_numpy()
    out["thw_s"] = raw["thw"].to_numpy()
    out["ttc_s"] = raw["ttc"].to_numpy()
    out["preceding_v_mps"] = np.where(preceding != 0,
                                      sign * raw["precedingXVelocity"].to_numpy() + 0.0, 0.0)
    out["front_sight_m"] = raw["frontSightDistance"].to_numpy()
    out["back_sight_m"] = raw["backSightDistance"].to_numpy()
    out["lane_id"] = raw["laneId"].to_numpy()
    tracks = pd.DataFrame(out, copy=False)  # fresh arrays: skip pandas' block copy
    veh = vehicles.rename(columns=TRACKS_META_FIELDS).set_index("id")
    return Recording(
        recording_id=rid,
        frame_rate_hz=float(meta["frame_rate"]),
        meta=meta,
        vehicles=veh,
        tracks=tracks,
        folder=folder,
        upper_lane_markings_m=tuple(upper),
        lower_lane_markings_m=tuple(lower),
        x_extent_m=x_extent,
        files=files,
    )


