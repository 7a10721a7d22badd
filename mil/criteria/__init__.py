"""Pass/fail criteria of a closed-loop run: named metrics, each judged against a threshold.

A criterion is computed from a :class:`Trace`, the recorded time series of one run under
canonical signal names (:data:`SIGNALS`), and the parameters given in the scenario file
(``criteria: {min_ttc_s: {threshold: 1.5, severity: advisory}}``); a parameter left out
takes the documented default. Every criterion returns a :class:`Verdict` with its value,
threshold, comparison, severity and PASS / FAIL / ERROR (base.py defines the vocabulary
and how a run's status follows from its verdicts).

:data:`CRITERIA` is the one registry: the scenario loader's list of names and parameters
(:func:`criteria_parameters`) and docs/criteria.md (formula, threshold, source, severity)
follow it.
"""
from __future__ import annotations

from collections.abc import Mapping

from mil.criteria import avoidability, iso15622, safety
from mil.criteria.base import (
    ADVISORY,
    ERROR,
    FAIL,
    PASS,
    REQUIRED,
    SEVERITIES,
    SEVERITY_KEY,
    SIGNALS,
    STATUSES,
    Criterion,
    MissingSignal,
    NotJudged,
    Trace,
    Verdict,
    run_status,
)

__all__ = ["ADVISORY", "CRITERIA", "CRITERIA_NAMES", "ERROR", "FAIL", "PASS", "REQUIRED",
           "SEVERITIES", "SEVERITY_KEY", "SIGNALS", "STATUSES", "Criterion", "MissingSignal",
           "NotJudged", "Trace", "Verdict", "criteria_parameters", "evaluate", "run_status"]

_ISO = "ISO 15622:2018 (as we read it), performance limits of automatic acceleration"

CRITERIA: dict[str, Criterion] = {
    c.name: c
    for c in (
        Criterion("no_collision", "count", "==", 0.0,
                  "1 if the SV touched a vehicle ahead (plant `collision` or gap ≤ 0; the "
                  "run ends there, time and impact speed in the message), else 0",
                  safety.collision, source="—", threshold_param=False),
        Criterion("un_r157_avoidable", "count", "==", 0.0,
                  "1 if the UN R157 careful and competent human driver avoids a collision "
                  "that the system has, else 0",
                  avoidability.cchd_avoidability, threshold_param=False,
                  source="UN R157 §5.2.5.2 and Annex 4 Appendix 3 (as we read them)"),
        Criterion("min_gap_m", "m", ">=", 2.0,
                  "smallest bumper-to-bumper gap to the vehicle ahead in lane", safety.min_gap,
                  source="team choice (a 2 m standstill margin)"),
        Criterion("min_ttc_s", "s", ">=", 1.5,
                  "smallest time to collision while closing in", safety.min_ttc,
                  source="common criticality threshold 1.5 s (e.g. Hayward 1972; "
                         "van der Horst 1990)"),
        Criterion("min_thw_s", "s", ">=", 0.5, "smallest time headway gap / v",
                  safety.min_thw, source="team choice; scenario files lower it to half the "
                                         "cut-in's own THW"),
        Criterion("time_gap_recovery_s", "s", "<=", 10.0,
                  "time from the lane change after which THW stays ≥ time_gap_s (default "
                  "0.8 s) to the end of the run; inf if it is below at the end",
                  safety.time_gap_recovery, {"time_gap_s": 0.8},
                  source="ISO 15622:2018 τ_min = 0.8 s (as we read it); 10 s: team choice"),
        Criterion("iso15622_decel_mps2", "m/s²", "<=", 0.0,
                  "largest excess of the 2 s mean deceleration over the speed-dependent "
                  "limit (5 m/s² at ≤ 5 m/s … 3.5 m/s² at ≥ 20 m/s)", iso15622.iso_decel,
                  source=_ISO, threshold_param=False),
        Criterion("iso15622_neg_jerk_mps3", "m/s³", "<=", 0.0,
                  "largest excess of the 1 s mean negative jerk over the speed-dependent "
                  "limit (5 m/s³ at ≤ 5 m/s … 2.5 m/s³ at ≥ 20 m/s)", iso15622.iso_neg_jerk,
                  source=_ISO, threshold_param=False),
        Criterion("iso15622_accel_mps2", "m/s²", "<=", 0.0,
                  "largest excess of the acceleration over the speed-dependent limit "
                  "(4 m/s² at ≤ 5 m/s … 2 m/s² at ≥ 20 m/s)", iso15622.iso_accel,
                  source=_ISO, threshold_param=False),
        Criterion("tet_s", "s", "<=", 1.0,
                  "time exposed to TTC below ttc_s (default 1.5 s) while a vehicle is ahead",
                  safety.time_exposed_ttc, {"ttc_s": 1.5}, severity=ADVISORY,
                  source="TET, Minderhoud & Bovy 2001; 1 s: team choice"),
        Criterion("drac_mps2", "m/s²", "<=", safety.EMERGENCY_DECEL_MPS2,
                  "largest deceleration rate to avoid a crash, closing speed² / (2 gap)",
                  safety.max_drac, severity=ADVISORY,
                  source="DRAC, Cooper & Ferguson 1976; 5 m/s² emergency level"),
        Criterion("max_decel_mps2", "m/s²", "<=", 3.5,
                  "strongest instantaneous SV deceleration (comfort; the ISO limit is "
                  "iso15622_decel_mps2)", iso15622.max_decel, severity=ADVISORY,
                  source="comfort; 3.5 m/s² borrowed from ISO 15622's 2 s average"),
        Criterion("max_accel_mps2", "m/s²", "<=", 2.0,
                  "strongest instantaneous SV acceleration (comfort)", iso15622.max_accel,
                  severity=ADVISORY, source="comfort; 2 m/s² as ISO 15622 above 20 m/s"),
        Criterion("max_jerk_mps3", "m/s³", "<=", 5.0,
                  "largest |a(t + window_s) − a(t)| / window_s, both signs (default window "
                  "1 s; comfort)", iso15622.max_jerk, {"window_s": 1.0}, severity=ADVISORY,
                  source="comfort; twice ISO 15622's 2.5 m/s³ negative-jerk limit"),
        Criterion("human_rmse_mps2", "m/s²", "<=", 1.0,
                  "RMSE of the SV acceleration vs the recorded human, lane change to end, "
                  "recorded frames only", iso15622.human_rmse, severity=ADVISORY,
                  source="the study's human-likeness; 1 m/s²: team choice"),
    )
}

#: The names a scenario file may use under ``criteria:``.
CRITERIA_NAMES = tuple(CRITERIA)


def criteria_parameters() -> dict[str, tuple[tuple[str, ...], tuple[str, ...]]]:
    """Criterion name -> (numeric parameters required, numeric parameters optional); every
    criterion also takes ``severity: required | advisory``."""
    return {name: c.parameters() for name, c in CRITERIA.items()}


def evaluate(trace: Trace, criteria: Mapping[str, Mapping | None]) -> list[Verdict]:
    """Judge every criterion named in a scenario's ``criteria`` block, in its order."""
    verdicts = []
    for name, params in criteria.items():
        if name in CRITERIA:
            verdicts.append(CRITERIA[name].judge(trace, params))
        else:  # the scenario loader rejects unknown names; keep the run honest anyway
            verdicts.append(Verdict(name, ERROR, None, None, "", "",
                                    f"not judged: unknown criterion; known: "
                                    f"{', '.join(CRITERIA_NAMES)}"))
    return verdicts
