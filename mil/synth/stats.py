"""Aggregate tracksMeta statistics of a folder of recordings, beside real highD's.

``mil synth --stats DIR`` prints :func:`format_stats` of :func:`recording_stats`: the 5 /
25 / 50 / 75 / 95 % quantiles of the quantities the ``highd`` profile is calibrated on,
next to the same figures measured on 30 real highD recordings (47,108 vehicles; the
recordings themselves are not part of the project, only these aggregates).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from mil import highd
from mil.errors import InputError

QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)

#: Real highD (30 recordings, 47,108 vehicles): quantiles, shares [%] or medians.
HIGHD_TARGET: dict[str, tuple[float, ...]] = {
    "vehicles_per_hour": (3739, 3895, 4808, 7298, 10218),
    "truck_share_pct": (17.3,),
    "mean_speed_car_mps": (16.4, 26.1, 30.9, 34.4, 40.2),
    "mean_speed_truck_mps": (18.0, 23.0, 23.9, 24.8, 26.4),
    "slow_share_pct": (7.3, 1.8),
    "lane_changer_share_pct": (11.6, 11.1, 0.5),
    "min_thw_s": (0.44, 0.82, 1.32, 2.46, 6.33),
    "min_thw_defined_pct": (98.0,),
    "min_thw_lane_changers_s": (0.27, 0.55, 0.97, 1.85, 5.43),
    "min_dhw_m": (10.2, 21.3, 36.1, 70.6, 195.5),
    "min_ttc_s": (5.1, 13.5, 26.3, 60.1, 299.6),
    "min_ttc_defined_pct": (75.0,),
    "length_median_car_truck_m": (4.65, 16.67),
    "duration_s": (581, 913, 1007, 1114, 1211),
}

LABELS = {
    "vehicles_per_hour": "vehicles per hour, both directions, per recording",
    "truck_share_pct": "truck share, %",
    "mean_speed_car_mps": "mean speed, cars, m/s",
    "mean_speed_truck_mps": "mean speed, trucks, m/s",
    "slow_share_pct": "vehicles with mean speed < 20 / < 10 m/s, %",
    "lane_changer_share_pct": "vehicles with >= 1 lane change (1 / 2+), %",
    "min_thw_s": "minTHW, s",
    "min_thw_defined_pct": "minTHW defined, %",
    "min_thw_lane_changers_s": "minTHW of lane changers, s",
    "min_dhw_m": "minDHW, m",
    "min_ttc_s": "minTTC, s",
    "min_ttc_defined_pct": "minTTC defined, %",
    "length_median_car_truck_m": "vehicle length, median cars / trucks, m",
    "duration_s": "recording duration, s",
}


def _read_meta(folder: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    ids = highd.list_recording_ids(folder)
    if not ids:
        raise InputError("no highD recordings found (expected XX_tracksMeta.csv, "
                         "XX_recordingMeta.csv)", file=str(folder), field="--stats")
    vehicles, recordings = [], []
    for rid in ids:
        files = highd.recording_files(folder, rid)
        try:
            tm = pd.read_csv(files["tracksMeta"]).rename(columns=highd.TRACKS_META_FIELDS)
            rm = pd.read_csv(files["recordingMeta"]).rename(columns=highd.RECORDING_META_FIELDS)
        except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
            raise InputError(f"not readable ({exc})", file=str(files["tracksMeta"])) from None
        missing = [c for c in ("vehicle_class", "mean_x_velocity", "min_thw", "min_dhw",
                               "min_ttc", "num_lane_changes", "width") if c not in tm.columns]
        if missing or "duration" not in rm.columns:
            raise InputError(f"columns missing: {missing or ['duration']}",
                             file=str(files["tracksMeta"]))
        vehicles.append(tm.assign(recording_id=rid))
        recordings.append(rm.iloc[:1].assign(n_vehicles=len(tm)))
    return pd.concat(vehicles, ignore_index=True), pd.concat(recordings, ignore_index=True)


def _q(values: np.ndarray) -> tuple[float, ...]:
    if len(values) == 0:
        return tuple(float("nan") for _ in QUANTILES)
    return tuple(float(v) for v in np.quantile(values, QUANTILES))


def recording_stats(folder: str | Path) -> dict[str, tuple[float, ...]]:
    """The quantities of :data:`HIGHD_TARGET`, measured on the recordings in ``folder``."""
    veh, rec = _read_meta(Path(folder))
    car = veh["vehicle_class"] == "Car"
    truck = veh["vehicle_class"] == "Truck"
    v = veh["mean_x_velocity"].abs().to_numpy()
    lc = veh["num_lane_changes"].to_numpy()
    thw, dhw, ttc = (veh[c].to_numpy() for c in ("min_thw", "min_dhw", "min_ttc"))
    ok_thw, ok_ttc, ok_dhw = thw > 0, ttc > 0, dhw > 0
    n = len(veh)
    return {
        "vehicles_per_hour": _q(rec["n_vehicles"].to_numpy() / rec["duration"].to_numpy()
                                * 3600.0),
        "truck_share_pct": (100.0 * truck.mean(),),
        "mean_speed_car_mps": _q(v[car.to_numpy()]),
        "mean_speed_truck_mps": _q(v[truck.to_numpy()]),
        "slow_share_pct": (100.0 * (v < 20).mean(), 100.0 * (v < 10).mean()),
        "lane_changer_share_pct": (100.0 * (lc >= 1).mean(), 100.0 * (lc == 1).mean(),
                                   100.0 * (lc >= 2).mean()),
        "min_thw_s": _q(thw[ok_thw]),
        "min_thw_defined_pct": (100.0 * ok_thw.sum() / n,),
        "min_thw_lane_changers_s": _q(thw[ok_thw & (lc >= 1)]),
        "min_dhw_m": _q(dhw[ok_dhw]),
        "min_ttc_s": _q(ttc[ok_ttc]),
        "min_ttc_defined_pct": (100.0 * ok_ttc.sum() / n,),
        "length_median_car_truck_m": (float(veh["width"][car].median()),
                                      float(veh["width"][truck].median())),
        "duration_s": _q(rec["duration"].to_numpy()),
    }


def format_stats(stats: dict[str, tuple[float, ...]], n_recordings: int | None = None) -> str:
    """A Markdown table: each quantity, synthetic beside real highD."""
    def fmt(values: tuple[float, ...]) -> str:
        return " / ".join(f"{x:.3g}" if abs(x) < 100 else f"{x:.0f}" for x in values)

    head = "synthetic" + (f" ({n_recordings} recordings)" if n_recordings else "")
    lines = [f"| quantity (5 / 25 / 50 / 75 / 95 % where five) | {head} | real highD |",
             "|---|---|---|"]
    for key, label in LABELS.items():
        lines.append(f"| {label} | {fmt(stats[key])} | {fmt(HIGHD_TARGET[key])} |")
    return "\n".join(lines)
