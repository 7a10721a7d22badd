"""highD recordings: schema, reader (validation + normalisation) and writer.

This is the only module that knows highD's camelCase names. A recording is three files,
``XX_tracks.csv``, ``XX_tracksMeta.csv`` and ``XX_recordingMeta.csv`` (XX = two-digit id),
in the format of the highD dataset (Krajewski et al., ITSC 2018; format as in the official
tooling, summarised in DESIGN.md section 4 and docs/highd.md):

- x, y are the upper-left corner of the bounding box in image coordinates (y grows
  downwards); ``width`` is the vehicle's length, ``height`` its width;
- driving direction 1 (upper lanes) moves towards -x, direction 2 (lower lanes) towards +x;
- neighbour ``*Id`` columns are 0 when there is no such vehicle; dhw, thw, ttc and
  precedingXVelocity are 0 without a preceding vehicle, ttc is 0 where it is not defined;
- laneId counts every area between lane markings, the outer ones and the median included.

:func:`read_recording` validates a recording (every problem at once, as one
:class:`~mil.errors.ValidationError` naming file, column and lines) and normalises it once
to "along the direction of travel" (see :class:`Recording`). :func:`write_recording`
writes the three files from snake_case tables (used by ``mil synth``).
"""
from __future__ import annotations

import os
import re
import warnings
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from mil.errors import Problem, ValidationError

# ---------------------------------------------------------------------------- schema

#: highD column -> snake_case name of the raw (image-coordinate) tables the writer takes.
TRACK_FIELDS: dict[str, str] = {
    "frame": "frame",
    "id": "id",
    "x": "x",
    "y": "y",
    "width": "width",
    "height": "height",
    "xVelocity": "x_velocity",
    "yVelocity": "y_velocity",
    "xAcceleration": "x_acceleration",
    "yAcceleration": "y_acceleration",
    "frontSightDistance": "front_sight_distance",
    "backSightDistance": "back_sight_distance",
    "dhw": "dhw",
    "thw": "thw",
    "ttc": "ttc",
    "precedingXVelocity": "preceding_x_velocity",
    "precedingId": "preceding_id",
    "followingId": "following_id",
    "leftPrecedingId": "left_preceding_id",
    "leftAlongsideId": "left_alongside_id",
    "leftFollowingId": "left_following_id",
    "rightPrecedingId": "right_preceding_id",
    "rightAlongsideId": "right_alongside_id",
    "rightFollowingId": "right_following_id",
    "laneId": "lane_id",
}
TRACK_COLUMNS: tuple[str, ...] = tuple(TRACK_FIELDS)
NEIGHBOUR_COLUMNS: tuple[str, ...] = (
    "precedingId", "followingId",
    "leftPrecedingId", "leftAlongsideId", "leftFollowingId",
    "rightPrecedingId", "rightAlongsideId", "rightFollowingId",
)
TRACK_INT_COLUMNS: frozenset[str] = frozenset(("frame", "id", "laneId", *NEIGHBOUR_COLUMNS))

TRACKS_META_FIELDS: dict[str, str] = {
    "id": "id",
    "width": "width",
    "height": "height",
    "initialFrame": "initial_frame",
    "finalFrame": "final_frame",
    "numFrames": "num_frames",
    "class": "vehicle_class",
    "drivingDirection": "driving_direction",
    "traveledDistance": "traveled_distance",
    "minXVelocity": "min_x_velocity",
    "maxXVelocity": "max_x_velocity",
    "meanXVelocity": "mean_x_velocity",
    "minDHW": "min_dhw",
    "minTHW": "min_thw",
    "minTTC": "min_ttc",
    "numLaneChanges": "num_lane_changes",
}
TRACKS_META_COLUMNS: tuple[str, ...] = tuple(TRACKS_META_FIELDS)
TRACKS_META_INT_COLUMNS = frozenset(
    ("id", "initialFrame", "finalFrame", "numFrames", "drivingDirection", "numLaneChanges")
)
VEHICLE_CLASSES = ("Car", "Truck")

RECORDING_META_FIELDS: dict[str, str] = {
    "id": "id",
    "frameRate": "frame_rate",
    "locationId": "location_id",
    "speedLimit": "speed_limit",
    "month": "month",
    "weekDay": "week_day",
    "startTime": "start_time",
    "duration": "duration",
    "totalDrivenDistance": "total_driven_distance",
    "totalDrivenTime": "total_driven_time",
    "numVehicles": "num_vehicles",
    "numCars": "num_cars",
    "numTrucks": "num_trucks",
    "upperLaneMarkings": "upper_lane_markings",
    "lowerLaneMarkings": "lower_lane_markings",
}
RECORDING_META_COLUMNS: tuple[str, ...] = tuple(RECORDING_META_FIELDS)
RECORDING_META_NUMERIC = ("id", "frameRate", "locationId", "speedLimit", "duration",
                          "totalDrivenDistance", "totalDrivenTime", "numVehicles",
                          "numCars", "numTrucks")

#: Decimals written per highD column (the official files use 2 decimals).
_DECIMALS = 2

#: Normalised neighbour columns, in the order of NEIGHBOUR_COLUMNS.
NEIGHBOUR_FIELDS: tuple[str, ...] = tuple(TRACK_FIELDS[c] for c in NEIGHBOUR_COLUMNS)

_FILE_RE = re.compile(r"^(\d+)_(tracks|tracksMeta|recordingMeta)\.csv$")
_KINDS = ("tracks", "tracksMeta", "recordingMeta")
_MAX_LISTED_ROWS = 8


def recording_files(folder: str | Path, recording_id: int) -> dict[str, Path]:
    """The three file paths of recording ``recording_id`` in ``folder`` (two-digit ids)."""
    folder = Path(folder)
    return {kind: folder / f"{recording_id:02d}_{kind}.csv" for kind in _KINDS}


def list_recording_ids(folder: str | Path) -> list[int]:
    """Ids of the recordings in ``folder`` (those with an ``XX_tracks.csv``), sorted."""
    ids = set()
    for p in Path(folder).glob("*_tracks.csv"):
        m = _FILE_RE.match(p.name)
        if m:
            ids.add(int(m.group(1)))
    return sorted(ids)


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
    - ``dhw_m, thw_s, ttc_s`` (0 = no preceding vehicle / not defined, as in highD: mask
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


# ---------------------------------------------------------------------------- helpers


def _line_list(index: Iterable[int]) -> str:
    """'lines 2, 5, 9 (+3 more)' — file line numbers (header is line 1) of data rows."""
    idx = np.asarray(list(index) if not isinstance(index, np.ndarray) else index)
    lines = idx + 2
    shown = ", ".join(str(int(v)) for v in lines[:_MAX_LISTED_ROWS])
    more = len(lines) - _MAX_LISTED_ROWS
    word = "line" if len(lines) == 1 else "lines"
    return f"{word} {shown}" + (f" (+{more} more)" if more > 0 else "")


def _read_csv(path: Path, problems: list[Problem],
              dtype: dict | None = None) -> pd.DataFrame | None:
    name = str(path)
    if not path.exists():
        problems.append(Problem(name, "", "file not found", "the three files XX_tracks.csv, "
                                "XX_tracksMeta.csv, XX_recordingMeta.csv of the recording"))
        return None
    if path.stat().st_size == 0:
        problems.append(Problem(name, "", "file is empty", "a header line and data rows"))
        return None
    try:
        # pandas' default chunked C parser is the fastest here (low_memory=False or explicit
        # dtypes measured 10-40 % slower on the 45 MB tracks file); a column it cannot type
        # consistently comes back as object and is reported by _coerce_numeric.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", pd.errors.DtypeWarning)
            df = pd.read_csv(path, dtype=dtype)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        problems.append(Problem(name, "", f"not a readable CSV file ({exc})"))
        return None
    if len(df) == 0:
        problems.append(Problem(name, "", "file has no data rows", "one row per record"))
        return None
    return df


def _check_columns(df: pd.DataFrame, columns: Iterable[str], name: str,
                   problems: list[Problem]) -> list[str]:
    """Report missing columns; return the present ones."""
    present = []
    for col in columns:
        if col in df.columns:
            present.append(col)
        else:
            problems.append(Problem(name, col, "missing column",
                                    f"the highD columns {', '.join(columns)}"))
    return present


def _coerce_numeric(df: pd.DataFrame, columns: Iterable[str], int_columns: frozenset[str],
                    name: str, problems: list[Problem]) -> bool:
    """Make ``columns`` numeric in place; report unparseable values, NaN, non-integers.

    Returns True when every column is clean (numeric, finite, integral where required).
    """
    ok = True
    for col in columns:
        s = df[col]
        kind = s.dtype.kind
        # Fast paths (no copy, no column write-back): integer columns that parsed as
        # integers cannot hold NaN or fractions; float columns need only a finiteness check.
        if kind == "i" and col in int_columns:
            if s.dtype != np.int64:
                df[col] = s.to_numpy().astype(np.int64)
            continue
        if kind == "f" and col not in int_columns:
            values = s.to_numpy()
            if np.isfinite(values).all():
                if s.dtype != np.float64:
                    df[col] = values.astype(np.float64)
                continue
        if not pd.api.types.is_numeric_dtype(s) or pd.api.types.is_bool_dtype(s):
            num = pd.to_numeric(s, errors="coerce")
            bad = num.isna().to_numpy() & s.notna().to_numpy()
            if bad.any():
                sample = s[bad].iloc[0]
                problems.append(Problem(name, col, f"not a number (e.g. {sample!r})",
                                        "integer" if col in int_columns else "a number",
                                        _line_list(np.flatnonzero(bad))))
                ok = False
            s = num
        values = s.to_numpy(dtype=float)
        nan = ~np.isfinite(values)
        if nan.any():
            problems.append(Problem(name, col, "missing value (NaN/empty/inf)",
                                    "a value in every row (highD uses 0 as 'none')",
                                    _line_list(np.flatnonzero(nan))))
            ok = False
        frac = np.zeros(len(values), dtype=bool)
        if col in int_columns:
            frac = np.isfinite(values) & (values != np.round(values))
            if frac.any():
                problems.append(Problem(name, col, "not an integer", "integer",
                                        _line_list(np.flatnonzero(frac))))
                ok = False
        if col in int_columns and not (nan.any() or frac.any()):
            df[col] = values.astype(np.int64)
        else:
            df[col] = values
    return ok


def parse_lane_markings(text: object, name: str, field_name: str,
                        problems: list[Problem]) -> tuple[float, ...] | None:
    """Parse highD's ';'-joined lane marking y positions; report malformed ones."""
    expected = "at least two increasing y positions in metres joined by ';', e.g. 8.51;12.59;16.43"
    if not isinstance(text, str):
        text = "" if text is None or (isinstance(text, float) and np.isnan(text)) else str(text)
    parts = [p.strip() for p in text.split(";") if p.strip() != ""]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        problems.append(Problem(name, field_name, f"malformed lane markings {text!r}", expected))
        return None
    if len(values) < 2 or not all(np.isfinite(values)) or np.any(np.diff(values) <= 0):
        problems.append(Problem(name, field_name, f"malformed lane markings {text!r}", expected))
        return None
    return values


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
        Use the parsed-recording cache (:mod:`mil.highd_cache`; also off when the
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
        from mil import highd_cache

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
    problems: list[Problem] = []
    text = {"month": str, "weekDay": str, "startTime": str,
            "upperLaneMarkings": str, "lowerLaneMarkings": str}
    frames = {kind: _read_csv(files[kind], problems, text if kind == "recordingMeta" else None)
              for kind in _KINDS}

    rec_meta = _validate_recording_meta(frames["recordingMeta"], files["recordingMeta"], rid,
                                        problems)
    vehicles = _validate_tracks_meta(frames["tracksMeta"], files["tracksMeta"], problems)
    tracks = _validate_tracks(frames["tracks"], files["tracks"], problems)
    if tracks is not None and vehicles is not None:
        _cross_check(tracks, vehicles, files, problems)
    if tracks is not None and rec_meta is not None:
        n_lane_ids = len(rec_meta["upper_lane_markings"]) + len(rec_meta["lower_lane_markings"]) + 1
        lane = tracks["laneId"].to_numpy()
        bad = (lane < 1) | (lane > n_lane_ids)
        if bad.any():
            problems.append(Problem(str(files["tracks"]), "laneId", "outside the lane markings",
                                    f"1..{n_lane_ids} (areas between the recordingMeta lane "
                                    "markings, outer areas and median included)",
                                    _line_list(np.sort(tracks.index.to_numpy()[bad]))))
    if problems:
        raise ValidationError(problems)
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


def _validate_recording_meta(df: pd.DataFrame | None, path: Path, rid: int,
                             problems: list[Problem]) -> dict | None:
    if df is None:
        return None
    name = str(path)
    n_before = len(problems)
    present = _check_columns(df, RECORDING_META_COLUMNS, name, problems)
    if len(df) != 1:
        problems.append(Problem(name, "", f"{len(df)} data rows", "exactly one row"))
    numeric = [c for c in RECORDING_META_NUMERIC if c in present]
    _coerce_numeric(df, numeric, frozenset(("id", "numVehicles", "numCars", "numTrucks")),
                    name, problems)
    if len(problems) > n_before:
        return None
    row = df.iloc[0]
    if int(row["id"]) != rid:
        problems.append(Problem(name, "id", f"recording id {int(row['id'])} in a file named "
                                f"for recording {rid}", str(rid)))
    if not float(row["frameRate"]) > 0:
        problems.append(Problem(name, "frameRate", f"{row['frameRate']} is not positive",
                                "frames per second > 0 (highD: 25)"))
    upper = parse_lane_markings(row["upperLaneMarkings"], name, "upperLaneMarkings", problems)
    lower = parse_lane_markings(row["lowerLaneMarkings"], name, "lowerLaneMarkings", problems)
    if upper and lower and upper[-1] >= lower[0]:
        problems.append(Problem(name, "upperLaneMarkings/lowerLaneMarkings",
                                "upper lane markings overlap the lower ones",
                                "every upper marking above (smaller y than) the lower ones"))
    if len(problems) > n_before:
        return None
    meta = {RECORDING_META_FIELDS[c]: row[c] for c in RECORDING_META_COLUMNS}
    for k, v in meta.items():
        if isinstance(v, np.generic):
            meta[k] = v.item()
    meta["upper_lane_markings"], meta["lower_lane_markings"] = upper, lower
    return meta


def _check_sizes(df: pd.DataFrame, name: str, problems: list[Problem]) -> None:
    """Vehicle sizes (both files carry them) must be positive."""
    bad = (df["width"].to_numpy() <= 0) | (df["height"].to_numpy() <= 0)
    if bad.any():
        problems.append(Problem(name, "width/height", "vehicle size not positive",
                                "length (width) and width (height) > 0 m",
                                _line_list(np.flatnonzero(bad))))


def _validate_tracks_meta(df: pd.DataFrame | None, path: Path,
                          problems: list[Problem]) -> pd.DataFrame | None:
    if df is None:
        return None
    name = str(path)
    n_before = len(problems)
    present = _check_columns(df, TRACKS_META_COLUMNS, name, problems)
    numeric = [c for c in present if c != "class"]
    _coerce_numeric(df, numeric, TRACKS_META_INT_COLUMNS, name, problems)
    if len(problems) > n_before:
        return None
    bad = ~df["class"].isin(VEHICLE_CLASSES).to_numpy()
    if bad.any():
        problems.append(Problem(name, "class", f"unknown class {df['class'][bad].iloc[0]!r}",
                                " or ".join(VEHICLE_CLASSES), _line_list(np.flatnonzero(bad))))
    direction = df["drivingDirection"].to_numpy()
    bad = (direction != 1) & (direction != 2)
    if bad.any():
        problems.append(Problem(name, "drivingDirection", "not a driving direction",
                                "1 (upper lanes, towards -x) or 2 (lower lanes, towards +x)",
                                _line_list(np.flatnonzero(bad))))
    dup = df["id"].duplicated(keep="first").to_numpy()
    if dup.any():
        problems.append(Problem(name, "id", "duplicate vehicle id", "one row per vehicle",
                                _line_list(np.flatnonzero(dup))))
    _check_sizes(df, name, problems)
    return df


def _validate_tracks(df: pd.DataFrame | None, path: Path,
                     problems: list[Problem]) -> pd.DataFrame | None:
    if df is None:
        return None
    name = str(path)
    n_before = len(problems)
    present = _check_columns(df, TRACK_COLUMNS, name, problems)
    _coerce_numeric(df, present, TRACK_INT_COLUMNS, name, problems)
    if len(problems) > n_before:
        return None
    ids = df["id"].to_numpy()
    frame = df["frame"].to_numpy()
    order = None
    if not (np.all(np.diff(ids) >= 0) and np.all((np.diff(frame) > 0) | (np.diff(ids) > 0))):
        order = np.lexsort((frame, ids))
        ids, frame = ids[order], frame[order]
    rows = order if order is not None else np.arange(len(ids))
    same = np.diff(ids) == 0
    dframe = np.diff(frame)
    dup = same & (dframe == 0)
    if dup.any():
        problems.append(Problem(name, "id/frame", "duplicate (id, frame)",
                                "one row per vehicle per frame",
                                _line_list(np.sort(rows[1:][dup]))))
    gap = same & (dframe > 1)
    if gap.any():
        first = np.flatnonzero(gap)[0]
        problems.append(Problem(name, "frame",
                                f"frame gap within a track (vehicle {int(ids[first + 1])} jumps "
                                f"from frame {int(frame[first])} to {int(frame[first + 1])})",
                                "consecutive frames per vehicle",
                                _line_list(np.sort(rows[1:][gap]))))
    _check_sizes(df, name, problems)
    # Neighbours must be vehicles present in the same frame (highD semantics).
    frames_raw = df["frame"].to_numpy()
    present = _presence_test(ids, frame, contiguous=not (dup.any() or gap.any()))
    for col in NEIGHBOUR_COLUMNS:
        nid = df[col].to_numpy()
        has = nid != 0
        if not has.any():
            continue
        missing = ~present(nid[has], frames_raw[has])
        if missing.any():
            idx = np.flatnonzero(has)[missing]
            problems.append(Problem(name, col,
                                    f"unknown vehicle id {int(nid[idx[0]])} (not present in "
                                    f"frame {int(frames_raw[idx[0]])})",
                                    "0 (none) or the id of a vehicle in the same frame",
                                    _line_list(idx)))
    negative = [c for c in ("dhw", "thw", "ttc") if (df[c].to_numpy() < 0).any()]
    for c in negative:
        problems.append(Problem(name, c, "negative value", ">= 0 (0 = none / not defined)",
                                _line_list(np.flatnonzero(df[c].to_numpy() < 0))))
    # Parsed: later checks (tracksMeta consistency) still run on it and add their problems.
    if order is not None:
        df = df.iloc[order]  # the index keeps the file rows, for line numbers below
    return df


def _presence_test(ids: np.ndarray, frame: np.ndarray, contiguous: bool):
    """A function ``(vehicle ids, frames) -> bool array``: does that vehicle have a row then.

    ``ids``/``frame`` are sorted by (id, frame). When every track is contiguous (no gaps,
    no duplicates: the usual case) a vehicle is present exactly between its first and last
    frame, two table look-ups per row; otherwise one binary search per row over all
    (id, frame) keys.
    """
    if contiguous and len(ids) and ids.min() >= 0 and ids.max() < 50 * len(ids) + 1000:
        starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
        ends = np.r_[starts[1:], len(ids)] - 1
        size = int(ids.max()) + 1
        first = np.full(size, 1, dtype=np.int64)
        last = np.full(size, 0, dtype=np.int64)  # first > last: id not in the tracks
        first[ids[starts]] = frame[starts]
        last[ids[starts]] = frame[ends]

        def present(nid: np.ndarray, f: np.ndarray) -> np.ndarray:
            inside = (nid >= 0) & (nid < size)
            j = np.where(inside, nid, 0)
            return inside & (first[j] <= f) & (f <= last[j])

        return present
    key_base = int(frame.max()) + 1 if len(frame) else 1
    keys = np.sort(ids * key_base + frame)

    def present_sorted(nid: np.ndarray, f: np.ndarray) -> np.ndarray:
        k = nid * key_base + f
        pos = np.clip(np.searchsorted(keys, k), 0, len(keys) - 1)
        return keys[pos] == k

    return present_sorted


def _cross_check(tracks: pd.DataFrame, vehicles: pd.DataFrame, files: dict[str, Path],
                 problems: list[Problem]) -> None:
    name_t, name_m = str(files["tracks"]), str(files["tracksMeta"])
    ids = tracks["id"].to_numpy()
    starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
    track_ids = ids[starts]
    counts = np.diff(np.r_[starts, len(ids)])
    first = tracks["frame"].to_numpy()[starts]
    last = tracks["frame"].to_numpy()[np.r_[starts[1:], len(ids)] - 1]
    file_rows = tracks.index.to_numpy()
    meta_ids = vehicles["id"].to_numpy()
    unknown = ~np.isin(track_ids, meta_ids)
    if unknown.any():
        rows = np.sort(file_rows[starts[unknown]])
        problems.append(Problem(name_t, "id",
                                f"vehicle {int(track_ids[unknown][0])} not in tracksMeta",
                                f"every vehicle listed in {Path(name_m).name}", _line_list(rows)))
    absent = ~np.isin(meta_ids, track_ids)
    if absent.any():
        problems.append(Problem(name_m, "id", f"vehicle {int(meta_ids[absent][0])} has no "
                                "track rows", "only vehicles that appear in the tracks file",
                                _line_list(np.flatnonzero(absent))))
    # Forward motion has the sign of the driving direction (1: towards -x, 2: towards +x);
    # 1 m/s of tolerance for tracking noise near standstill.
    lut = np.zeros(int(max(ids.max(), meta_ids.max())) + 1, dtype=np.int64)
    lut[meta_ids] = vehicles["drivingDirection"].to_numpy()
    direction = lut[ids]
    vx = tracks["xVelocity"].to_numpy()
    wrong = ((direction == 1) & (vx > 1.0)) | ((direction == 2) & (vx < -1.0))
    if wrong.any():
        i = np.flatnonzero(wrong)[0]
        problems.append(Problem(name_t, "xVelocity",
                                f"sign contradicts drivingDirection {int(direction[i])} of "
                                f"vehicle {int(ids[i])} in {Path(name_m).name}",
                                "xVelocity < 0 for direction 1 (upper lanes, towards -x), "
                                "> 0 for direction 2", _line_list(np.sort(file_rows[wrong]))))
    pos = np.searchsorted(track_ids, meta_ids)
    pos = np.clip(pos, 0, len(track_ids) - 1)
    known = track_ids[pos] == meta_ids
    for col, actual in (("numFrames", counts), ("initialFrame", first), ("finalFrame", last)):
        stated = vehicles[col].to_numpy()
        bad = known & (stated != actual[pos])
        if bad.any():
            i = np.flatnonzero(bad)[0]
            problems.append(Problem(name_m, col,
                                    f"inconsistent with the tracks (vehicle {int(meta_ids[i])}: "
                                    f"{int(stated[i])}, tracks give {int(actual[pos][i])})",
                                    f"the value computed from {Path(name_t).name}",
                                    _line_list(np.flatnonzero(bad))))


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


# ---------------------------------------------------------------------------- writing


def tracks_meta_from_tracks(tracks: pd.DataFrame, vehicle_class: pd.Series,
                            driving_direction: pd.Series) -> pd.DataFrame:
    """tracksMeta (snake_case, see TRACKS_META_FIELDS) computed from raw tracks.

    ``tracks`` uses the raw snake_case names of TRACK_FIELDS (image coordinates) and is
    sorted by (id, frame); ``vehicle_class`` ("Car"/"Truck") and ``driving_direction``
    are indexed by id. Velocity statistics are of |xVelocity| (speeds); minDHW, minTHW,
    minTTC are over the frames where they are defined (> 0), -1 where never defined.
    """
    t = tracks
    ids = t["id"].to_numpy()
    starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
    ends = np.r_[starts[1:], len(ids)]
    vid = ids[starts]
    speed = np.abs(t["x_velocity"].to_numpy())
    x = t["x"].to_numpy()

    def reduce_min_positive(values: np.ndarray) -> np.ndarray:
        v = np.where(values > 0, values, np.inf)
        m = np.minimum.reduceat(v, starts)
        return np.where(np.isfinite(m), m, -1.0)

    lane = t["lane_id"].to_numpy()
    changes = np.r_[False, (lane[1:] != lane[:-1]) & (ids[1:] == ids[:-1])]
    meta = pd.DataFrame({
        "id": vid,
        "width": t["width"].to_numpy()[starts],
        "height": t["height"].to_numpy()[starts],
        "initial_frame": t["frame"].to_numpy()[starts],
        "final_frame": t["frame"].to_numpy()[ends - 1],
        "num_frames": ends - starts,
        "vehicle_class": vehicle_class.reindex(vid).to_numpy(),
        "driving_direction": driving_direction.reindex(vid).to_numpy().astype(np.int64),
        "traveled_distance": np.abs(x[ends - 1] - x[starts]),
        "min_x_velocity": np.minimum.reduceat(speed, starts),
        "max_x_velocity": np.maximum.reduceat(speed, starts),
        "mean_x_velocity": np.add.reduceat(speed, starts) / (ends - starts),
        "min_dhw": reduce_min_positive(t["dhw"].to_numpy()),
        "min_thw": reduce_min_positive(t["thw"].to_numpy()),
        "min_ttc": reduce_min_positive(t["ttc"].to_numpy()),
        "num_lane_changes": np.add.reduceat(changes.astype(np.int64), starts),
    })
    return meta


def _atomic_write_csv(df: pd.DataFrame, path: Path) -> None:
    tmp = path.with_name(path.name + ".tmp")
    df.to_csv(tmp, index=False, lineterminator="\n")
    os.replace(tmp, path)


def _to_highd(df: pd.DataFrame, fields: dict[str, str], int_columns: frozenset[str],
              keep_text: Iterable[str] = ()) -> pd.DataFrame:
    missing = [snake for snake in fields.values() if snake not in df.columns]
    if missing:
        raise ValueError(f"write_recording: missing columns {missing}")
    out = {}
    for camel, snake in fields.items():
        values = df[snake]
        if camel in int_columns:
            out[camel] = values.to_numpy().astype(np.int64)
        elif camel in keep_text:
            out[camel] = values.to_numpy()
        else:
            out[camel] = np.round(values.to_numpy(dtype=float), _DECIMALS) + 0.0  # no -0.0
    return pd.DataFrame(out)


def write_recording(folder: str | Path, recording_id: int, tracks: pd.DataFrame,
                    tracks_meta: pd.DataFrame, recording_meta: dict) -> dict[str, Path]:
    """Write the three highD files of one recording into ``folder``.

    ``tracks`` and ``tracks_meta`` use the raw snake_case names of TRACK_FIELDS and
    TRACKS_META_FIELDS (image coordinates, highD signs and sentinels); ``recording_meta``
    the snake_case keys of RECORDING_META_FIELDS with lane markings as sequences of y
    positions [m]. Columns are written in highD's order, floats with 2 decimals as in the
    official files; each file is written to a temporary name and renamed, so a failed write
    leaves no partial file. Returns the paths by kind.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    files = recording_files(folder, recording_id)
    t = _to_highd(tracks, TRACK_FIELDS, TRACK_INT_COLUMNS)
    m = _to_highd(tracks_meta, TRACKS_META_FIELDS, TRACKS_META_INT_COLUMNS, keep_text=("class",))
    rm = dict(recording_meta)
    for key in ("upper_lane_markings", "lower_lane_markings"):
        rm[key] = ";".join(f"{float(v):.2f}" for v in rm[key])
    r = pd.DataFrame([{camel: rm[snake] for camel, snake in RECORDING_META_FIELDS.items()}])
    _atomic_write_csv(r, files["recordingMeta"])
    _atomic_write_csv(m, files["tracksMeta"])
    _atomic_write_csv(t, files["tracks"])
    return files
