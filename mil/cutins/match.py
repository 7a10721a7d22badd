"""Match detected cut-ins against a ground truth (e.g. ``injected_cutins.csv`` of mil synth).

A detection matches a true cut-in when recording, SV and PV are the same and the
lane-change frames differ by at most ``tolerance_frames``; matching is one to one.
"""
from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

KEYS = ["recording_id", "sv_id", "pv_id"]


@dataclass(frozen=True)
class MatchResult:
    """Detected events matched against the injected ground truth."""
    true_positives: int
    false_positives: int
    false_negatives: int
    matches: pd.DataFrame  # one row per matched pair (keys, frame_true, frame_detected)
    missed: pd.DataFrame  # true cut-ins not found
    spurious: pd.DataFrame  # detections without a true cut-in

    @property
    def recall(self) -> float:
        """Share of the injected cut-ins that were detected."""
        n = self.true_positives + self.false_negatives
        return self.true_positives / n if n else 1.0

    @property
    def precision(self) -> float:
        """Share of the detected cut-ins that were injected."""
        n = self.true_positives + self.false_positives
        return self.true_positives / n if n else 1.0


def match_cutins(detected: pd.DataFrame, truth: pd.DataFrame,
                 tolerance_frames: int = 25) -> MatchResult:
    """Both tables need recording_id, sv_id, pv_id, lane_change_frame."""
    d = detected[KEYS + ["lane_change_frame"]].reset_index(drop=True).rename_axis("det").reset_index()
    t = truth[KEYS + ["lane_change_frame"]].reset_index(drop=True).rename_axis("true").reset_index()
    pairs = t.merge(d, on=KEYS, suffixes=("_true", "_detected"))
    pairs["df"] = (pairs["lane_change_frame_true"] - pairs["lane_change_frame_detected"]).abs()
    pairs = pairs[pairs["df"] <= tolerance_frames].sort_values("df", kind="stable")
    pairs = pairs.drop_duplicates("true").drop_duplicates("det")
    missed = t[~t["true"].isin(pairs["true"])].drop(columns="true")
    spurious = d[~d["det"].isin(pairs["det"])].drop(columns="det")
    return MatchResult(len(pairs), len(spurious), len(missed),
                       pairs.drop(columns=["true", "det", "df"]).reset_index(drop=True),
                       missed.reset_index(drop=True), spurious.reset_index(drop=True))
