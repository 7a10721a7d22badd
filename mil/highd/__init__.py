"""highD recordings: schema, reader (validation + normalisation), writer and parse cache.

This package is the only place that knows highD's camelCase names. A recording is three
files, ``XX_tracks.csv``, ``XX_tracksMeta.csv`` and ``XX_recordingMeta.csv`` (docs/highd.md).
"""
from __future__ import annotations

from mil.highd.reader import (
    Recording,
    lane_id_from_index,
    lane_index,
    read_recording,
    read_recordings,
    resolve_recording,
)
from mil.highd.schema import (
    NEIGHBOUR_COLUMNS,
    NEIGHBOUR_FIELDS,
    RECORDING_META_COLUMNS,
    RECORDING_META_FIELDS,
    TRACK_COLUMNS,
    TRACK_FIELDS,
    TRACK_INT_COLUMNS,
    TRACKS_META_COLUMNS,
    TRACKS_META_FIELDS,
    VEHICLE_CLASSES,
    list_recording_ids,
    recording_files,
)
from mil.highd.writer import tracks_meta_from_tracks, write_recording

__all__ = [
    "NEIGHBOUR_COLUMNS", "NEIGHBOUR_FIELDS", "RECORDING_META_COLUMNS", "RECORDING_META_FIELDS",
    "TRACK_COLUMNS", "TRACK_FIELDS", "TRACK_INT_COLUMNS", "TRACKS_META_COLUMNS",
    "TRACKS_META_FIELDS", "VEHICLE_CLASSES", "Recording", "lane_id_from_index", "lane_index",
    "list_recording_ids", "read_recording", "read_recordings", "recording_files",
    "resolve_recording", "tracks_meta_from_tracks", "write_recording",
]
