"""highD's schema: column names (camelCase, the only place they are spelled besides the
reader and writer of this package), integer columns, file naming."""
from __future__ import annotations

import re
from pathlib import Path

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


