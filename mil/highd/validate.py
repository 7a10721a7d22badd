"""Validation of the three highD files: every problem at once, naming file, column, lines."""
from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pandas as pd

from mil.highd.schema import (
    NEIGHBOUR_COLUMNS,
    RECORDING_META_COLUMNS,
    RECORDING_META_FIELDS,
    RECORDING_META_NUMERIC,
    TRACK_COLUMNS,
    TRACK_INT_COLUMNS,
    TRACKS_META_COLUMNS,
    TRACKS_META_INT_COLUMNS,
    VEHICLE_CLASSES,
)
from mil.validation import Checker, line_list, read_csv, shorten


def _read_csv(path: Path, ck: Checker, dtype: dict | None = None) -> pd.DataFrame | None:
    # pandas' default chunked C parser is the fastest here (low_memory=False or explicit
    # dtypes measured 10-40 % slower on the 45 MB tracks file); a column it cannot type
    # consistently comes back as object and is reported by _coerce_numeric.
    expected = ("the three files XX_tracks.csv, XX_tracksMeta.csv, XX_recordingMeta.csv of "
                "the recording")
    n_before = len(ck.problems)
    df = read_csv(path, "highd", ck, expected=expected, dtype=dtype)
    if df is None or len(ck.problems) > n_before:
        return None
    if len(df) == 0:
        ck.add("", "file has no data rows", "one row per record", file=path)
        return None
    return df


def _check_columns(df: pd.DataFrame, columns: Iterable[str], name: str,
                   ck: Checker) -> list[str]:
    """Report missing columns; return the present ones."""
    present = []
    for col in columns:
        if col in df.columns:
            present.append(col)
        else:
            ck.add(col, "missing column", f"the highD columns {', '.join(columns)}", file=name)
    return present


def _coerce_numeric(df: pd.DataFrame, columns: Iterable[str], int_columns: frozenset[str],
                    name: str, ck: Checker) -> bool:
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
                ck.add(col, f"not a number (e.g. {shorten(sample)})",
                       "integer" if col in int_columns else "a number",
                       line_list(np.flatnonzero(bad)), file=name)
                ok = False
            s = num
        values = s.to_numpy(dtype=float)
        nan = ~np.isfinite(values)
        if nan.any():
            ck.add(col, "missing value (NaN/empty/inf)",
                   "a value in every row (highD uses 0 as 'none')", line_list(np.flatnonzero(nan)),
                   file=name)
            ok = False
        frac = np.zeros(len(values), dtype=bool)
        if col in int_columns:
            frac = np.isfinite(values) & (values != np.round(values))
            if frac.any():
                ck.add(col, "not an integer", "integer", line_list(np.flatnonzero(frac)), file=name)
                ok = False
        if col in int_columns and not (nan.any() or frac.any()):
            df[col] = values.astype(np.int64)
        else:
            df[col] = values
    return ok


def parse_lane_markings(text: object, name: str, field_name: str,
                        ck: Checker) -> tuple[float, ...] | None:
    """Parse highD's ';'-joined lane marking y positions; report malformed ones."""
    expected = "at least two increasing y positions in metres joined by ';', e.g. 8.51;12.59;16.43"
    if not isinstance(text, str):
        text = "" if text is None or (isinstance(text, float) and np.isnan(text)) else str(text)
    parts = [p.strip() for p in text.split(";") if p.strip() != ""]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        ck.add(field_name, f"malformed lane markings {shorten(text)}", expected, file=name)
        return None
    if len(values) < 2 or not all(np.isfinite(values)) or np.any(np.diff(values) <= 0):
        ck.add(field_name, f"malformed lane markings {shorten(text)}", expected, file=name)
        return None
    return values



def _typed_columns(df: pd.DataFrame, columns: Iterable[str], int_columns: frozenset[str],
                   name: str, ck: Checker, text_columns: tuple[str, ...] = ()) -> bool:
    """Check that ``columns`` are present and numeric (but ``text_columns``); True if clean."""
    n_before = len(ck.problems)
    present = _check_columns(df, columns, name, ck)
    _coerce_numeric(df, [c for c in present if c not in text_columns], int_columns, name, ck)
    return len(ck.problems) == n_before


def _validate_recording_meta(df: pd.DataFrame | None, path: Path, rid: int,
                             ck: Checker) -> dict | None:
    if df is None:
        return None
    name = str(path)
    n_before = len(ck.problems)
    present = _check_columns(df, RECORDING_META_COLUMNS, name, ck)
    if len(df) != 1:
        ck.add("", f"{len(df)} data rows", "exactly one row", file=name)
    numeric = [c for c in RECORDING_META_NUMERIC if c in present]
    _coerce_numeric(df, numeric, frozenset(("id", "numVehicles", "numCars", "numTrucks")),
                    name, ck)
    if len(ck.problems) > n_before:
        return None
    row = df.iloc[0]
    if int(row["id"]) != rid:
        ck.add("id", f"recording id {int(row['id'])} in a file named for recording {rid}",
               str(rid), file=name)
    if not float(row["frameRate"]) > 0:
        ck.add("frameRate", f"{row['frameRate']} is not positive",
               "frames per second > 0 (highD: 25)", file=name)
    upper = parse_lane_markings(row["upperLaneMarkings"], name, "upperLaneMarkings", ck)
    lower = parse_lane_markings(row["lowerLaneMarkings"], name, "lowerLaneMarkings", ck)
    if upper and lower and upper[-1] >= lower[0]:
        ck.add("upperLaneMarkings/lowerLaneMarkings", "upper lane markings overlap the lower ones",
               "every upper marking above (smaller y than) the lower ones", file=name)
    if len(ck.problems) > n_before:
        return None
    meta = {RECORDING_META_FIELDS[c]: row[c] for c in RECORDING_META_COLUMNS}
    for k, v in meta.items():
        if isinstance(v, np.generic):
            meta[k] = v.item()
    meta["upper_lane_markings"], meta["lower_lane_markings"] = upper, lower
    return meta


def _check_sizes(df: pd.DataFrame, name: str, ck: Checker) -> np.ndarray:
    """Vehicle sizes (both files carry them) must be positive; returns the rows that are not."""
    bad = (df["width"].to_numpy() <= 0) | (df["height"].to_numpy() <= 0)
    if bad.any():
        ck.add("width/height", "vehicle size not positive",
               "length (width) and width (height) > 0 m", line_list(np.flatnonzero(bad)),
               file=name)
    return bad


#: Physically plausible bounds of the tracks' values (highD: a ~420 m segment, speeds below
#: ~70 m/s, accelerations of a few m/s^2; the bounds are far wider, they catch garbage such
#: as 1e308 that would otherwise propagate into every derived quantity).
_TRACK_RANGES = {
    "x": (-1e5, 1e5), "y": (-1e4, 1e4), "width": (0.0, 50.0), "height": (0.0, 10.0),
    "xVelocity": (-100.0, 100.0), "yVelocity": (-50.0, 50.0),
    "xAcceleration": (-50.0, 50.0), "yAcceleration": (-50.0, 50.0),
    "precedingXVelocity": (-100.0, 100.0),
}


def _check_ranges(df: pd.DataFrame, name: str, ck: Checker, bad_size: np.ndarray) -> None:
    for col, (lo, hi) in _TRACK_RANGES.items():
        ck.rows_out_of_range(col, df[col].to_numpy(), lo, hi,
                             "value out of the plausible range", file=name,
                             already=bad_size if col in ("width", "height") else None)


def _validate_tracks_meta(df: pd.DataFrame | None, path: Path,
                          ck: Checker) -> pd.DataFrame | None:
    if df is None:
        return None
    name = str(path)
    if not _typed_columns(df, TRACKS_META_COLUMNS, TRACKS_META_INT_COLUMNS, name, ck,
                          text_columns=("class",)):
        return None
    bad = ~df["class"].isin(VEHICLE_CLASSES).to_numpy()
    if bad.any():
        ck.add("class", f"unknown class {shorten(df['class'][bad].iloc[0])}",
               " or ".join(VEHICLE_CLASSES), line_list(np.flatnonzero(bad)), file=name)
    direction = df["drivingDirection"].to_numpy()
    bad = (direction != 1) & (direction != 2)
    if bad.any():
        ck.add("drivingDirection", "not a driving direction",
               "1 (upper lanes, towards -x) or 2 (lower lanes, towards +x)",
               line_list(np.flatnonzero(bad)), file=name)
    dup = df["id"].duplicated(keep="first").to_numpy()
    if dup.any():
        ck.add("id", "duplicate vehicle id", "one row per vehicle", line_list(np.flatnonzero(dup)),
               file=name)
    _check_sizes(df, name, ck)
    return df


def _validate_tracks(df: pd.DataFrame | None, path: Path,
                     ck: Checker) -> pd.DataFrame | None:
    if df is None:
        return None
    name = str(path)
    if not _typed_columns(df, TRACK_COLUMNS, TRACK_INT_COLUMNS, name, ck):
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
        ck.add("id/frame", "duplicate (id, frame)", "one row per vehicle per frame",
               line_list(np.sort(rows[1:][dup])), file=name)
    gap = same & (dframe > 1)
    if gap.any():
        first = np.flatnonzero(gap)[0]
        ck.add("frame",
               f"frame gap within a track (vehicle {int(ids[first + 1])} jumps "
               f"from frame {int(frame[first])} to {int(frame[first + 1])})",
               "consecutive frames per vehicle", line_list(np.sort(rows[1:][gap])), file=name)
    _check_ranges(df, name, ck, _check_sizes(df, name, ck))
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
            ck.add(col,
                   f"unknown vehicle id {int(nid[idx[0]])} (not present in "
                   f"frame {int(frames_raw[idx[0]])})",
                   "0 (none) or the id of a vehicle in the same frame", line_list(idx), file=name)
    # ttc is signed in real highD (negative while the gap opens; docs/highd.md), so only
    # the distance and the time headway must be non-negative.
    negative = [c for c in ("dhw", "thw") if (df[c].to_numpy() < 0).any()]
    for c in negative:
        ck.add(c, "negative value", ">= 0 (0 = none / not defined)",
               line_list(np.flatnonzero(df[c].to_numpy() < 0)), file=name)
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
                 ck: Checker) -> None:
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
        ck.add("id", f"vehicle {int(track_ids[unknown][0])} not in tracksMeta",
               f"every vehicle listed in {Path(name_m).name}", line_list(rows), file=name_t)
    absent = ~np.isin(meta_ids, track_ids)
    if absent.any():
        ck.add("id", f"vehicle {int(meta_ids[absent][0])} has no track rows",
               "only vehicles that appear in the tracks file", line_list(np.flatnonzero(absent)),
               file=name_m)
    # Forward motion has the sign of the driving direction (1: towards -x, 2: towards +x);
    # 1 m/s of tolerance for tracking noise near standstill.
    lut = np.zeros(int(max(ids.max(), meta_ids.max())) + 1, dtype=np.int64)
    lut[meta_ids] = vehicles["drivingDirection"].to_numpy()
    direction = lut[ids]
    vx = tracks["xVelocity"].to_numpy()
    wrong = ((direction == 1) & (vx > 1.0)) | ((direction == 2) & (vx < -1.0))
    if wrong.any():
        i = np.flatnonzero(wrong)[0]
        ck.add("xVelocity",
               f"sign contradicts drivingDirection {int(direction[i])} of "
               f"vehicle {int(ids[i])} in {Path(name_m).name}",
               "xVelocity < 0 for direction 1 (upper lanes, towards -x), > 0 for direction 2",
               line_list(np.sort(file_rows[wrong])), file=name_t)
    pos = np.searchsorted(track_ids, meta_ids)
    pos = np.clip(pos, 0, len(track_ids) - 1)
    known = track_ids[pos] == meta_ids
    for col, actual in (("numFrames", counts), ("initialFrame", first), ("finalFrame", last)):
        stated = vehicles[col].to_numpy()
        bad = known & (stated != actual[pos])
        if bad.any():
            i = np.flatnonzero(bad)[0]
            ck.add(col,
                   f"inconsistent with the tracks (vehicle {int(meta_ids[i])}: "
                   f"{int(stated[i])}, tracks give {int(actual[pos][i])})",
                   f"the value computed from {Path(name_t).name}", line_list(np.flatnonzero(bad)),
                   file=name_m)


