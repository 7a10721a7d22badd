"""Writing highD recordings from snake_case tables (used by ``mil synth``)."""
from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pandas as pd

from mil.highd.schema import (
    _DECIMALS,
    RECORDING_META_FIELDS,
    TRACK_FIELDS,
    TRACK_INT_COLUMNS,
    TRACKS_META_FIELDS,
    TRACKS_META_INT_COLUMNS,
    recording_files,
)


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
