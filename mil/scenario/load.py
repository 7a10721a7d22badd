"""Scenario files (schema ``mil.scenario/1``): a validating loader and a writer.

A scenario is a YAML file plus a trajectory CSV next to it (see docs/scenario.md for every
field, unit and criterion). :func:`load_scenario` checks everything at once and raises one
:class:`~mil.errors.ValidationError` listing every problem (file, field, what is wrong, what
would be right); :func:`load_scenarios` loads many files without letting one bad file hide
the others.
"""
from __future__ import annotations

import math
import os
import re
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from mil.criteria import SEVERITIES, SEVERITY_KEY
from mil.errors import Problem, ValidationError
from mil.scenario.model import (
    _CONTROLLER_RE,
    _IN_LANE_COLUMNS,
    _LENGTH_RANGE_M,
    _NAME_RE,
    _SPEED_COLUMNS,
    _T_TOL_S,
    KNOWN_CRITERIA,
    SCHEMA,
    SOURCE_KINDS,
    TRAJECTORY_COLUMNS,
    ReplayedVehicle,
    Scenario,
    Source,
    SvInit,
)

# --------------------------------------------------------------------------- validation


class _Checker:
    """Collects problems for one file; helpers return the value or None when invalid."""

    def __init__(self, file: str):
        self.file = file
        self.problems: list[Problem] = []

    def add(self, fieldname: str, message: str, expected: str | None = None, rows: str | None = None):
        self.problems.append(Problem(self.file, fieldname, message, expected, rows))

    def mapping(self, parent: dict, key: str, where: str, *, nullable: bool = False) -> dict | None:
        if key not in parent:
            self.add(where, "is missing", "a mapping")
            return None
        value = parent[key]
        if value is None and nullable:
            return None
        if not isinstance(value, dict):
            self.add(where, f"is {_kind(value)}", "a mapping" + (" or null" if nullable else ""))
            return None
        return value

    def string(self, parent: dict, key: str, where: str, *, pattern: re.Pattern | None = None,
               expected: str = "a non-empty string", required: bool = True) -> str | None:
        if key not in parent:
            if required:
                self.add(where, "is missing", expected)
            return None
        value = parent[key]
        if not isinstance(value, str) or not value.strip():
            self.add(where, f"is {_kind(value)}", expected)
            return None
        if pattern is not None and not pattern.match(value):
            self.add(where, f"{value!r} has characters that are not allowed", expected)
            return None
        return value

    def number(self, parent: dict, key: str, where: str, *, lo: float | None = None,
               hi: float | None = None, lo_open: bool = False, required: bool = True,
               allow_inf: bool = False, unit: str = "") -> float | None:
        expected = _range_text(lo, hi, lo_open, unit)
        if key not in parent:
            if required:
                self.add(where, "is missing", expected)
            return None
        value = parent[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.add(where, f"is {_kind(value)}", expected)
            return None
        value = float(value)
        if math.isnan(value) or (math.isinf(value) and not allow_inf):
            self.add(where, f"is {value}", "a finite number")
            return None
        if (lo is not None and (value < lo or (lo_open and value == lo))) or (
            hi is not None and value > hi
        ):
            self.add(where, f"is {value:g}{unit}, out of range", expected)
            return None
        return value

    def integer(self, parent: dict, key: str, where: str, *, lo: int = 0,
                required: bool = True) -> int | None:
        expected = f"an integer >= {lo}"
        if key not in parent:
            if required:
                self.add(where, "is missing", expected)
            return None
        value = parent[key]
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            else:
                self.add(where, f"is {_kind(value)}", expected)
                return None
        if value < lo:
            self.add(where, f"is {value}", expected)
            return None
        return int(value)


def _kind(value: Any) -> str:
    if value is None:
        return "missing a value (null)"
    if isinstance(value, bool):
        return f"a boolean ({value})"
    if isinstance(value, str):
        return f"the string {value!r}" if value.strip() else "an empty string"
    if isinstance(value, (int, float)):
        return f"the number {value}"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return f"a {type(value).__name__}"


def _range_text(lo, hi, lo_open, unit) -> str:
    if lo is None and hi is None:
        return "a number"
    if hi is None:
        return f"a number {'>' if lo_open else '>='} {lo:g}{unit}"
    if lo is None:
        return f"a number <= {hi:g}{unit}"
    return f"a number in {'(' if lo_open else '['}{lo:g}, {hi:g}]{unit}"


def _rows_text(mask: np.ndarray, limit: int = 5) -> str:
    """CSV line numbers (header is line 1) of the rows flagged in ``mask``."""
    idx = np.flatnonzero(mask)
    lines = ", ".join(str(i + 2) for i in idx[:limit])
    more = f" and {len(idx) - limit} more" if len(idx) > limit else ""
    return f"line{'s' if len(idx) > 1 else ''} {lines}{more}"


def _check_document(doc: Any, ck: _Checker) -> dict[str, Any]:
    """Validate the YAML document; returns the parsed (possibly partial) values."""
    out: dict[str, Any] = {}
    if not isinstance(doc, dict):
        ck.add("", f"the document is {_kind(doc)}", "a YAML mapping with the keys of mil.scenario/1")
        return out
    schema = doc.get("schema")
    if schema != SCHEMA:
        ck.add("schema", "is missing" if schema is None else f"is {schema!r}", repr(SCHEMA))
    known_top = {"schema", "name", "description", "source", "cutin", "step_size_s",
                 "duration_s", "controller", "sv", "trajectory", "vehicles", "criteria"}
    for key in doc:
        if key not in known_top:
            ck.add(str(key), "is not a field of mil.scenario/1",
                   "one of " + ", ".join(sorted(known_top)))
    out["name"] = ck.string(doc, "name", "name", pattern=_NAME_RE,
                            expected="a name of letters, digits, '_', '.', '-'")
    desc = doc.get("description", "")
    if not isinstance(desc, str):
        ck.add("description", f"is {_kind(desc)}", "a string")
        desc = ""
    out["description"] = desc
    out["step_size_s"] = ck.number(doc, "step_size_s", "step_size_s", lo=0.0, hi=1.0,
                                   lo_open=True, unit=" s")
    out["duration_s"] = ck.number(doc, "duration_s", "duration_s", lo=0.0, hi=3600.0,
                                  lo_open=True, unit=" s")
    out["controller"] = ck.string(doc, "controller", "controller", pattern=_CONTROLLER_RE,
                                  expected="a system name such as mpc, lstm, lstm_mpc, human")
    out["trajectory"] = ck.string(doc, "trajectory", "trajectory",
                                  expected="a CSV path relative to the YAML file")

    src = ck.mapping(doc, "source", "source")
    if src is not None:
        s: dict[str, Any] = {}
        kind = src.get("kind")
        if kind not in SOURCE_KINDS:
            ck.add("source.kind", "is missing" if kind is None else f"is {kind!r}",
                   " or ".join(SOURCE_KINDS))
        s["kind"] = kind
        s["dataset"] = ck.string(src, "dataset", "source.dataset",
                                 expected="a string naming the recording's origin")
        for key in ("recording_id", "sv_id", "pv_id"):
            s[key] = ck.integer(src, key, f"source.{key}", lo=1)
        s["leader_id"] = ck.integer(src, "leader_id", "source.leader_id", lo=0, required=False)
        s["lane_change_frame"] = ck.integer(src, "lane_change_frame", "source.lane_change_frame")
        s["start_frame"] = ck.integer(src, "start_frame", "source.start_frame", required=False)
        s["frame_rate_hz"] = ck.number(src, "frame_rate_hz", "source.frame_rate_hz", lo=0.0,
                                       hi=1000.0, lo_open=True, unit=" Hz")
        s["lane_change_time_s"] = ck.number(src, "lane_change_time_s",
                                            "source.lane_change_time_s", lo=0.0, unit=" s")
        if (s["lane_change_time_s"] is not None and out["duration_s"] is not None
                and s["lane_change_time_s"] > out["duration_s"]):
            ck.add("source.lane_change_time_s",
                   f"is {s['lane_change_time_s']:g} s, after the end of the scenario",
                   f"a time in [0, duration_s = {out['duration_s']:g}] s")
        out["source"] = s

    cut = doc.get("cutin")
    if cut is not None:
        if not isinstance(cut, dict):
            ck.add("cutin", f"is {_kind(cut)}", "a mapping of metric name to number")
        else:
            out["cutin"] = {}
            for key in cut:
                v = ck.number(cut, key, f"cutin.{key}", allow_inf=True)
                if v is not None:
                    out["cutin"][str(key)] = v

    sv = ck.mapping(doc, "sv", "sv")
    if sv is not None:
        out["sv"] = {
            "x0_m": ck.number(sv, "x0_m", "sv.x0_m", unit=" m"),
            "v0_mps": ck.number(sv, "v0_mps", "sv.v0_mps", lo=0.0, hi=80.0, unit=" m/s"),
            "a0_mps2": ck.number(sv, "a0_mps2", "sv.a0_mps2", lo=-15.0, hi=10.0, unit=" m/s^2"),
            "length_m": ck.number(sv, "length_m", "sv.length_m", lo=_LENGTH_RANGE_M[0],
                                  hi=_LENGTH_RANGE_M[1], lo_open=True, unit=" m"),
            "v_set_mps": ck.number(sv, "v_set_mps", "sv.v_set_mps", lo=0.0, hi=80.0,
                                   unit=" m/s", required=False),
        }
        for key in sv:
            if key not in out["sv"]:
                ck.add(f"sv.{key}", "is not a field of sv",
                       "x0_m, v0_mps, a0_mps2, length_m, v_set_mps")

    veh = ck.mapping(doc, "vehicles", "vehicles")
    if veh is not None:
        for key in veh:
            if key not in ("leader", "pv"):
                ck.add(f"vehicles.{key}", "is not a replayed vehicle of mil.scenario/1",
                       "leader or pv")
        for role in ("leader", "pv"):
            if role == "leader" and role in veh and veh[role] is None:
                out["leader"] = None
                continue
            m = ck.mapping(veh, role, f"vehicles.{role}", nullable=(role == "leader"))
            if m is None:
                continue
            out[role] = {
                "id": ck.integer(m, "id", f"vehicles.{role}.id", lo=1),
                "length_m": ck.number(m, "length_m", f"vehicles.{role}.length_m",
                                      lo=_LENGTH_RANGE_M[0], hi=_LENGTH_RANGE_M[1],
                                      lo_open=True, unit=" m"),
            }

    crit = ck.mapping(doc, "criteria", "criteria")
    if crit is not None:
        if not crit:
            ck.add("criteria", "is empty", "at least one criterion, e.g. no_collision: {}")
        out["criteria"] = {}
        for name, params in crit.items():
            where = f"criteria.{name}"
            if name not in KNOWN_CRITERIA:
                ck.add(where, "is not a known criterion", "one of " + ", ".join(KNOWN_CRITERIA))
                continue
            required, optional = KNOWN_CRITERIA[name]
            if params is None:
                params = {}
            if not isinstance(params, dict):
                ck.add(where, f"is {_kind(params)}",
                       "a mapping " + ("{}" if not required else "{threshold: number}"))
                continue
            values: dict[str, float | str] = {}
            severity = params.get(SEVERITY_KEY)
            if severity is not None:
                if severity in SEVERITIES:
                    values[SEVERITY_KEY] = severity
                else:
                    ck.add(f"{where}.{SEVERITY_KEY}", f"is {severity!r}", " or ".join(SEVERITIES))
            for key in params:
                if key != SEVERITY_KEY and key not in required + optional:
                    ck.add(f"{where}.{key}", "is not a parameter of this criterion",
                           ", ".join((*required, *optional, SEVERITY_KEY)))
            for key in required + optional:
                v = ck.number(params, key, f"{where}.{key}", lo=0.0, required=key in required)
                if v is not None:
                    values[key] = v
            out["criteria"][name] = values
    return out


def _read_trajectory(path: Path, ck: _Checker, step_size_s: float | None,
                     duration_s: float | None, has_leader: bool) -> pd.DataFrame | None:
    tck = _Checker(str(path))
    if not path.is_file():
        ck.add("trajectory", f"file {str(path)!r} does not exist",
               "a CSV next to the YAML file (path relative to it)")
        return None
    try:
        df = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        tck.add("", f"cannot be read as CSV: {str(exc).strip()}",
                "a CSV with a header row " + ", ".join(TRAJECTORY_COLUMNS))
        ck.problems += tck.problems
        return None
    missing = [c for c in TRAJECTORY_COLUMNS if c not in df.columns]
    for c in missing:
        tck.add(c, "column is missing", "columns " + ", ".join(TRAJECTORY_COLUMNS))
    if len(df) < 2:
        tck.add("", f"has {len(df)} data rows", "at least 2 rows (t_s = 0 and later)")
    ok = True
    for c in TRAJECTORY_COLUMNS:
        if c in missing:
            ok = False
            continue
        numeric = pd.to_numeric(df[c], errors="coerce")
        bad_text = numeric.isna() & df[c].notna()
        if bad_text.any():
            tck.add(c, "has values that are not numbers", "numbers", _rows_text(bad_text.to_numpy()))
        nan = df[c].isna() | ~np.isfinite(numeric.fillna(0.0))
        if nan.any():
            tck.add(c, "has empty, NaN or infinite values", "finite numbers",
                    _rows_text(nan.to_numpy()))
        if bad_text.any() or nan.any():
            ok = False
        df[c] = numeric
    if ok and len(df) >= 2:
        for c in _IN_LANE_COLUMNS:
            bad = ~df[c].isin((0, 1))
            if bad.any():
                tck.add(c, "has values other than 0 and 1", "0 or 1", _rows_text(bad.to_numpy()))
        for c in _SPEED_COLUMNS:
            bad = df[c] < 0
            if bad.any():
                tck.add(c, "has negative speeds", "speeds >= 0 m/s along travel",
                        _rows_text(bad.to_numpy()))
        if not has_leader and (df["leader_in_lane"] != 0).any():
            tck.add("leader_in_lane", "is 1 although vehicles.leader is null",
                    "0 everywhere when there is no leader",
                    _rows_text((df["leader_in_lane"] != 0).to_numpy()))
        t = df["t_s"].to_numpy()
        if abs(t[0]) > _T_TOL_S:
            tck.add("t_s", f"starts at {t[0]:g} s", "0 on the first row")
        if step_size_s is not None:
            dt = np.diff(t)
            bad = np.abs(dt - step_size_s) > _T_TOL_S
            if bad.any():
                tck.add("t_s", "is not a uniform grid with step step_size_s",
                        f"steps of {step_size_s:g} s", _rows_text(np.r_[False, bad]))
        if duration_s is not None and t[-1] < duration_s - _T_TOL_S:
            tck.add("t_s", f"ends at {t[-1]:g} s, before the end of the scenario",
                    f"a last value >= duration_s = {duration_s:g} s")
    ck.problems += tck.problems
    return df if not tck.problems else None


def _parse(path: Path) -> tuple[Scenario | None, list[Problem]]:
    ck = _Checker(str(path))
    if not path.is_file():
        ck.add("", "file does not exist", "a scenario YAML file")
        return None, ck.problems
    try:
        text = path.read_text(encoding="utf-8")
        doc = yaml.safe_load(text)
    except UnicodeDecodeError:
        ck.add("", "is not UTF-8 text", "a YAML file")
        return None, ck.problems
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        ck.add(where, f"is not valid YAML: {getattr(exc, 'problem', None) or exc}",
               "a YAML mapping")
        return None, ck.problems
    v = _check_document(doc, ck)
    traj = None
    if v.get("trajectory"):
        traj = _read_trajectory(path.parent / v["trajectory"], ck, v.get("step_size_s"),
                                v.get("duration_s"), v.get("leader") is not None)
    if ck.problems:
        return None, ck.problems
    s = v["source"]
    scenario = Scenario(
        name=v["name"],
        description=v["description"],
        source=Source(
            kind=s["kind"], dataset=s["dataset"], recording_id=s["recording_id"],
            sv_id=s["sv_id"], pv_id=s["pv_id"], lane_change_frame=s["lane_change_frame"],
            lane_change_time_s=s["lane_change_time_s"], frame_rate_hz=s["frame_rate_hz"],
            leader_id=s["leader_id"] or 0, start_frame=s["start_frame"],
        ),
        step_size_s=v["step_size_s"],
        duration_s=v["duration_s"],
        controller=v["controller"],
        sv=SvInit(**v["sv"]),
        trajectory_file=v["trajectory"],
        leader=None if v.get("leader") is None else ReplayedVehicle(**v["leader"]),
        pv=ReplayedVehicle(**v["pv"]),
        criteria=v["criteria"],
        trajectory=traj,
        cutin=v.get("cutin", {}),
        path=path,
    )
    return scenario, []


def load_scenario(path: str | os.PathLike) -> Scenario:
    """Load and validate one scenario; raises ValidationError listing every problem."""
    scenario, problems = _parse(Path(path))
    if problems:
        raise ValidationError(problems)
    assert scenario is not None  # internal invariant, not user input
    return scenario


def load_scenarios(paths: Iterable[str | os.PathLike]) -> tuple[list[Scenario], list[ValidationError]]:
    """Load many scenarios; returns (loaded, errors) so one bad file never hides others."""
    loaded: list[Scenario] = []
    errors: list[ValidationError] = []
    for p in paths:
        scenario, problems = _parse(Path(p))
        if problems:
            errors.append(ValidationError(problems))
        else:
            loaded.append(scenario)
    return loaded, errors


def validate_scenario(scenario: Scenario, file: str = "<scenario>") -> list[Problem]:
    """Problems of an in-memory scenario (the same checks as on load)."""
    ck = _Checker(file)
    v = _check_document(scenario.to_dict(), ck)
    traj = scenario.trajectory
    if traj is None:
        ck.add("trajectory", "has no data", "a DataFrame with " + ", ".join(TRAJECTORY_COLUMNS))
        return ck.problems
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "trajectory.csv"
        _write_trajectory(traj, p)
        _read_trajectory(p, ck, v.get("step_size_s"), v.get("duration_s"),
                         scenario.leader is not None)
    return ck.problems


def _write_trajectory(traj: pd.DataFrame, path: Path) -> None:
    cols = [c for c in TRAJECTORY_COLUMNS if c in traj.columns]
    cols += [c for c in traj.columns if c not in TRAJECTORY_COLUMNS]
    out = traj[cols].copy()
    for c in _IN_LANE_COLUMNS:
        if c in out.columns:
            out[c] = out[c].astype(int)
    out.to_csv(path, index=False, float_format="%.8g", lineterminator="\n")


def write_scenario(scenario: Scenario, path: str | os.PathLike, *, validate: bool = True) -> Path:
    """Write ``scenario`` to ``path`` (YAML) and its trajectory next to it.

    The trajectory goes to ``scenario.trajectory_file`` relative to the YAML's folder.
    With ``validate`` (default) the scenario is checked first and nothing is written when it
    is invalid (ValidationError listing every problem).
    """
    path = Path(path)
    if validate:
        problems = validate_scenario(scenario, str(path))
        if problems:
            raise ValidationError(problems)
    path.parent.mkdir(parents=True, exist_ok=True)
    traj_path = path.parent / scenario.trajectory_file
    traj_path.parent.mkdir(parents=True, exist_ok=True)
    _write_trajectory(scenario.trajectory, traj_path)
    text = yaml.safe_dump(scenario.to_dict(), sort_keys=False, allow_unicode=True, width=100)
    path.write_text(text, encoding="utf-8")
    scenario.path = path
    return path
