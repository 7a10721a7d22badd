"""What a cut-in extraction can be told, with the defaults and their sources: the detection
thresholds (:class:`CutinThresholds`) and the window of the feature table.

No pandas or numpy here: ``mil extract --help`` shows these defaults without loading them.
These are not the pass/fail criteria of a run (``mil.criteria``).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

from mil.errors import Problem, ValidationError

#: Default window of features.csv: 4 s each side at 25 Hz, so that training can build a
#: history of up to ~2 s before any frame it predicts from and targets up to 3 s ahead.
DEFAULT_WINDOW_BEFORE = 100
DEFAULT_WINDOW_AFTER = 100


@dataclass(frozen=True)
class CutinThresholds:
    """What makes a lane change an aggressive cut-in. Frames are at the recording's rate.

    Defaults and their sources:
    - ``max_thw_s = 1.0``: THW of the SV to the PV at the lane-change frame. German law
      fines a THW below 0.9 s on motorways and ISO 15622 sets the ACC's minimum
      steady-state time gap at 0.8 s (docs/references.md): a cut-in that leaves less than about
      that is one an ACC has to react to; 1.0 s adds a margin for measurement noise.
    - ``min_sv_decel_mps2 = 0.5``: the SV's strongest deceleration within
      ``decel_window_s = 4.0`` s after the lane change. "Aggressive" means the SV had to
      brake (the study screens lane changes that force a reaction); 0.5 m/s² is above
      highD's acceleration noise and coasting (engine drag ~0.3–0.5 m/s²), and 4 s covers
      perception-reaction (UN R157's model: 0.4 s + 0.75 s) plus the braking itself.
    - ``min_frames_before = min_frames_after = 40``: both vehicles observed (and the SV in
      its lane) 40 frames before and after, the study's window (1.6 s at 25 Hz).
    - ``min_pv_in_lane_frames = 25``: the PV stays in the SV's lane at least 1 s (not a
      two-lane sweep or a flicker of the lane assignment at the marking).
    - ``min_gap_m = 0.0``: the PV's rear is ahead of the SV's front at the lane change.
    - ``max_gap_m``, ``max_ttc_s``: optional further bounds (None = not used).
    - ``min_v_sv_mps = 5.0``: leave out stop-and-go crawling, where THW is meaningless.
    """

    max_thw_s: float = 1.0
    min_sv_decel_mps2: float = 0.5
    decel_window_s: float = 4.0
    min_frames_before: int = 40
    min_frames_after: int = 40
    min_pv_in_lane_frames: int = 25
    min_gap_m: float = 0.0
    max_gap_m: float | None = None
    max_ttc_s: float | None = None
    min_v_sv_mps: float = 5.0

    def problems(self, source: str = "cut-in criteria") -> list[Problem]:
        """Every invalid setting (the CLI reports them as one ValidationError)."""
        out = []
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.name in ("max_gap_m", "max_ttc_s"):
                continue
            ok_type = isinstance(value, (int, float)) and not isinstance(value, bool)
            if not ok_type or not math.isfinite(value) or value < 0:
                out.append(Problem(source, f.name, f"is {value!r}", "a finite number >= 0"))
            elif f.name.endswith("_frames") or f.name.startswith("min_frames"):
                if int(value) != value:
                    out.append(Problem(source, f.name, f"is {value!r}", "a whole number of frames"))
        if self.decel_window_s == 0:
            out.append(Problem(source, "decel_window_s", "is 0", "a window > 0 s"))
        return out

    def validate(self) -> CutinThresholds:
        """Self, or ValidationError listing every invalid setting."""
        problems = self.problems()
        if problems:
            raise ValidationError(problems)
        return self

    def as_dict(self) -> dict[str, Any]:
        """The settings by name (for extract.json)."""
        return asdict(self)
