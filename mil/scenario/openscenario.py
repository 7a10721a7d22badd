"""An OpenSCENARIO concrete scenario as a ``mil run`` scenario (the second reader of the one
scenario model): the same fields the master, the criteria and the report read from a
highD-derived YAML, taken from the storyboard, with the traffic stepped live in the loop
(:mod:`mil.sim.traffic`) instead of replayed from a trajectory file.

A case is cheap to hold (a path and its parameter values): the file is read on first use
and not pickled with the case, so a campaign of 50,000 permutations travels to the workers
as paths and numbers and each worker reads a template once (docs/openscenario.md).
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import replace
from functools import lru_cache
from pathlib import Path
from typing import Any

import pandas as pd

from mil.scenario.model import ReplayedVehicle, Source, SvInit

STEP_SIZE_S = 0.04  # the system's communication step (highD's 25 Hz), as for YAML scenarios
#: The longest run when no StopTrigger bounds the storyboard by time (the suite's longest,
#: 4.1.1 free driving, stops at 300 s).
MAX_DURATION_S = 300.0
#: R157 judges a collision by whether the careful and competent human driver could have
#: prevented it: a collision is a failure exactly where ``un_r157_avoidable`` says so. Comfort
#: and ISO 15622 ACC limits are reported as warnings (ALKS may brake harder than an ACC).
DEFAULT_CRITERIA: dict[str, dict[str, Any]] = {
    "no_collision": {"severity": "advisory"},
    "un_r157_avoidable": {},
    "min_ttc_s": {"threshold": 1.5, "severity": "advisory"},
    "iso15622_decel_mps2": {"severity": "advisory"},
    "iso15622_neg_jerk_mps3": {"severity": "advisory"},
    "max_decel_mps2": {"threshold": 3.5, "severity": "advisory"},
}
DEFAULT_SYSTEM = "lstm_mpc"


@lru_cache(maxsize=8)
def _load(path: str, params: tuple[tuple[str, str], ...], allow: tuple[str, ...]):
    from mil.openscenario import load_xosc  # the reader, on first use only

    return load_xosc(Path(path), parameters=dict(params), allow_paths=[Path(a) for a in allow])


class OpenScenarioCase:
    """One concrete OpenSCENARIO run: ``path`` with ``parameters`` (overrides, as strings).

    ``name``: unique in a run (a variation's runs are ``<logical>-<index>``);
    ``logical_scenario``: the variation file's stem, or None for a single concrete file.
    """

    trajectory_file = None
    road = None
    cutin: dict[str, float] = {}

    def __init__(self, path: str | Path, parameters: dict[str, str] | None = None, *,
                 name: str | None = None, logical_scenario: str | None = None,
                 system: str = DEFAULT_SYSTEM, allow_paths: tuple[str, ...] = (),
                 criteria: dict[str, dict[str, Any]] | None = None):
        self.path = path if isinstance(path, Path) else Path(path)
        self.parameters = {str(k): str(v) for k, v in (parameters or {}).items()}
        self.name = name or self.path.stem
        self.logical_scenario = logical_scenario
        self.system = system
        self.allow_paths = tuple(str(a) for a in allow_paths)
        self.criteria = dict(criteria or DEFAULT_CRITERIA)
        self.step_size_s = STEP_SIZE_S

    # --- the storyboard, read on first use --------------------------------------------

    @property
    def xosc(self):
        """The loaded :class:`mil.openscenario.XoscScenario` (read once per process)."""
        key = self.__dict__.get("_cached_key")
        if key is None:  # resolved in each process (its own folder), once: ~0.7 ms a time
            key = self._cached_key = (str(self.path.resolve()),
                                      tuple(sorted(self.parameters.items())), self.allow_paths)
        return _load(*key)

    def __getstate__(self) -> dict:
        # no loaded file travels with the case: each process reads its own
        return {k: v for k, v in self.__dict__.items() if not k.startswith("_cached")}

    @property
    def description(self) -> str:
        try:
            return self.xosc.description or f"OpenSCENARIO {self.path.name}"
        except Exception:  # noqa: BLE001 - an unreadable file: its error is the run's
            return f"OpenSCENARIO {self.path.name}"

    @property
    def resolved_parameters(self) -> dict[str, Any]:
        """Every declared parameter's value in this run (defaults and overrides)."""
        return dict(self.xosc.parameters)

    @property
    def duration_s(self) -> float:
        return float(self.xosc.duration_s or MAX_DURATION_S)

    @property
    def duration_capped(self) -> bool:
        """No time in the StopTrigger: the run is cut at :data:`MAX_DURATION_S` if the
        storyboard has not stopped by then."""
        return self.xosc.duration_s is None

    def constant_speed_duration_s(self) -> float:
        """When the storyboard stops with the Ego at its initial speed (the length of the run
        of an inactive system; a system that brakes may take longer): --dry-run's estimate."""
        run = self.xosc.new_run(step_s=self.step_size_s)
        v0 = float(run.ego_start.speed_mps)
        n = int(round(self.duration_s / self.step_size_s))
        for k in range(n):
            if run.done:
                return k * self.step_size_s
            run.step(v0 * k * self.step_size_s, v0)
        return self.duration_s

    @property
    def sv(self) -> SvInit:
        """The ego after Init: its body centre on its lane, its speed (also the set speed:
        an ALKS keeps the speed it was engaged at)."""
        if "_cached_sv" not in self.__dict__:
            xosc = self.xosc
            ego = xosc.entities[xosc.ego]
            start = xosc.new_run(step_s=self.step_size_s).ego_start
            v0 = float(start.speed_mps)
            self._cached_sv = SvInit(x0_m=float(start.s_m) + float(ego.centre_ahead_m),
                                     v0_mps=v0, a0_mps2=0.0, length_m=float(ego.length_m),
                                     v_set_mps=v0)
        return self._cached_sv

    @property
    def source(self) -> Source:
        return Source(kind="openscenario", dataset=str(self.path), recording_id=0, sv_id=0,
                      pv_id=0, lane_change_frame=0, lane_change_time_s=0.0,
                      frame_rate_hz=1.0 / self.step_size_s)

    @property
    def leader(self) -> ReplayedVehicle:
        return ReplayedVehicle(0, 4.5)  # the slots' lengths are live columns

    @property
    def pv(self) -> ReplayedVehicle:
        return ReplayedVehicle(0, 4.5)

    @property
    def trajectory(self) -> pd.DataFrame:
        """Empty: nothing is replayed, the traffic is stepped live (one frame per case)."""
        frame = self.__dict__.get("_cached_trajectory")
        if frame is None:
            frame = self._cached_trajectory = pd.DataFrame()
        return frame

    def new_traffic(self, n_steps: int, entity_trace: bool = True):
        """A fresh world for one run (:class:`mil.sim.traffic.Traffic`)."""
        from mil.sim.traffic import Traffic

        return Traffic(self.xosc, self.sv.x0_m, self.step_size_s, n_steps, entity_trace)

    def to_dict(self) -> dict[str, Any]:
        return {"schema": "openscenario", "name": self.name, "file": str(self.path),
                "parameters": dict(sorted(self.parameters.items())),
                "logical_scenario": self.logical_scenario, "system": self.system,
                "criteria": self.criteria}

    def content_hash(self) -> str:
        """SHA-256 over the file and the parameter values (the report's scenario hash)."""
        h = hashlib.sha256(_file_digest(str(self.path.resolve())).encode())
        h.update(json.dumps(sorted(self.parameters.items())).encode())
        return h.hexdigest()


@lru_cache(maxsize=64)
def _file_digest(path: str) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


# --- what `mil run` reads from .xosc files -------------------------------------------------

#: FileHeader properties of mil's own export (docs/openscenario.md): the criteria and the
#: default system of the scenario the file was written from.
CRITERIA_PROPERTY = "mil.criteria"
SYSTEM_PROPERTY = "mil.system"


def file_judgement(path: Path) -> tuple[dict[str, dict[str, Any]], str]:
    """The criteria and default system of the runs of ``path``: those its header carries
    (mil's export), else the R157 ones (:data:`DEFAULT_CRITERIA`) and lstm_mpc.
    ValidationError naming the file and the property when they are malformed."""
    from mil.errors import ValidationError
    from mil.openscenario.scenario import header_properties
    from mil.scenario.load import _check_criteria
    from mil.validation import Checker

    props = header_properties(path)
    criteria, system = dict(DEFAULT_CRITERIA), props.get(SYSTEM_PROPERTY) or DEFAULT_SYSTEM
    text = props.get(CRITERIA_PROPERTY)
    if text is not None:
        ck = Checker(path)
        try:
            doc = json.loads(text)
        except ValueError as exc:
            ck.add(f"FileHeader/Properties/{CRITERIA_PROPERTY}", f"is not JSON ({exc})",
                   "a JSON object like {\"no_collision\": {}}")
            raise ValidationError(ck.problems) from None
        out: dict[str, Any] = {}
        _check_criteria({"criteria": doc}, ck, out)
        if ck.problems:
            where = f"FileHeader/Properties/{CRITERIA_PROPERTY}"
            raise ValidationError([replace(p, field=f"{where}: {p.field}") for p in ck.problems])
        criteria = out["criteria"]
    return criteria, system


class LogicalCount:
    """One file's expansion: how many runs within and outside the constraints."""

    def __init__(self, file: str, logical: str | None, within: int, outside: int):
        self.file, self.logical, self.within, self.outside = file, logical, within, outside


def load_cases(paths, *, parameters: dict[str, str] | None = None,
               allow_paths: tuple[str, ...] = (), seed: int | None = None):
    """The runs of the given .xosc files: a concrete scenario is one case (with the
    ``--param`` overrides), a variation file one case per permutation within its template's
    constraints. Returns (cases, problems, counts); one bad file never hides the others.

    Each concrete file, and each variation's first permutation, is read here, so malformed
    or unsupported content is bad input before anything runs; a permutation whose own
    values make the template unreadable ends as an ERROR run."""
    from mil.errors import InputError, Problem, ValidationError
    from mil.openscenario.variation import expand, is_variation_file, load_variation

    cases: list[OpenScenarioCase] = []
    problems: list[Problem] = []
    counts: list[LogicalCount] = []
    overrides = dict(parameters or {})
    for path in paths:
        path = Path(path)
        try:
            if is_variation_file(path):
                var = load_variation(path, [Path(a) for a in allow_paths])
                perms = expand(var, seed)
                inside = [p for p in perms if not p.violations]
                counts.append(LogicalCount(str(path), var.logical_name, len(inside),
                                           len(perms) - len(inside)))
                width = max(5, len(str(len(perms) - 1)))
                logical = var.logical_name
                criteria, system = file_judgement(Path(var.template))
                new = [OpenScenarioCase(var.template, {**p.parameters, **overrides},
                                        name=f"{logical}-{p.index:0{width}d}",
                                        logical_scenario=logical, system=system,
                                        allow_paths=allow_paths, criteria=criteria)
                       for p in inside]
            else:
                criteria, system = file_judgement(path)
                new = [OpenScenarioCase(path, overrides, allow_paths=allow_paths,
                                        criteria=criteria, system=system)]
                broken = new[0].xosc.constraint_violations()
                if broken:
                    raise InputError("the parameter values break the declared constraints: "
                                     + "; ".join(broken), file=str(path),
                                     field="ParameterDeclarations")
                counts.append(LogicalCount(str(path), None, 1, 0))
            if new:
                new[0].sv  # noqa: B018 - reads the file now: bad input before any run
            cases += new
        except ValidationError as exc:
            problems += exc.problems
        except InputError as exc:
            problems.append(Problem(exc.file or str(path), exc.field or "", exc.message))
    return cases, problems, counts
