"""Specifications in Signal Temporal Logic (rtamt): the objective of `mil falsify`.

A spec file (schema ``mil.spec/1``, YAML) names one property, a conjunction of STL formulas
over the run's signals (:data:`SIGNALS`), each optionally paired with the scenario
criterion it mirrors (written into every generated scenario, so `mil run` judges a
falsifying scenario by the same requirement), and optionally the search box (``bounds``).
The property's robustness is the minimum of its formulas' robustness at t = 0 (rtamt's
discrete-time semantics at the scenario step), each divided by the formula's ``scale`` so
that margins in metres and in seconds compare; negative means falsified.
The shipped default is ``mil/falsify/default_spec.yaml``.
"""
from __future__ import annotations

import logging
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from mil.errors import Problem, ValidationError

SCHEMA = "mil.spec/1"
DEFAULT_SPEC = Path(__file__).with_name("default_spec.yaml")
#: The plant's sensor range: the gap it reports when nothing is ahead in lane [m].
NO_TARGET_GAP_M = 200.0

#: STL signal -> (canonical trace signal of mil.criteria, meaning). ``lane_change`` is 1 at
#: the lane-change sample only, so `lane_change >= 0.5 -> ...` anchors a formula there.
SIGNALS = {
    "gap": ("gap_m", "bumper-to-bumper gap to the in-lane vehicle ahead [m] (200 m: none)"),
    "ttc": ("ttc_s", "time to collision [s] (1000 s: not closing or nothing ahead)"),
    "thw": ("thw_s", "time headway gap / v [s] (1000 s: nothing ahead)"),
    "v": ("v_mps", "SV speed [m/s]"),
    "a": ("a_mps2", "SV acceleration [m/s²]"),
    "a_cmd": ("a_cmd_mps2", "commanded acceleration [m/s²]"),
    "pv_d": ("pv_d_m", "bumper distance SV -> PV whatever its lane [m]"),
    "pv_v": ("pv_v_mps", "PV speed [m/s]"),
    "pv_in_lane": ("pv_in_lane", "1 while the PV is in the SV's lane"),
    "has_target": ("has_target", "1 while a vehicle is ahead in the SV's lane"),
    "lane_change": ("", "1 at the lane-change sample, else 0"),
}
_KEYWORDS = {"always", "eventually", "historically", "once", "since", "until", "precedes",
             "and", "or", "not", "implies", "iff", "xor", "rise", "fall", "abs", "sqrt", "exp",
             "pow", "next", "prev", "true", "false", "G", "F", "H", "O", "U", "S", "s", "ms",
             "us", "ns", "min", "max"}
_IDENT = re.compile(r"(?<![0-9.])\b[A-Za-z_][A-Za-z0-9_]*\b")


@dataclass
class Formula:
    name: str
    stl: str
    criterion: dict[str, dict[str, float]] = field(default_factory=dict)
    scale: float = 1.0  # robustness is divided by it (formulas in m and s become comparable)


@dataclass
class Spec:
    """A property: formulas (all must hold), the criteria they mirror, the search box."""

    name: str
    description: str
    formulas: list[Formula]
    bounds: dict
    path: Path | None = None
    _monitors: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def criteria(self) -> dict[str, dict[str, float]]:
        out: dict[str, dict[str, float]] = {}
        for f in self.formulas:
            out.update(f.criterion)
        return out or {"no_collision": {}}

    def __getstate__(self) -> dict:  # parsed monitors stay in their process
        return {**self.__dict__, "_monitors": {}}

    def monitors(self, step_s: float) -> list:
        """The formulas' parsed rtamt monitors for a sample period, parsed once per period
        (parsing costs milliseconds; offline evaluation keeps no state between runs)."""
        if step_s not in self._monitors:
            self._monitors[step_s] = [_monitor(f.stl, step_s) for f in self.formulas]
        return self._monitors[step_s]


def load_spec(path: str | Path | None = None) -> Spec:
    """Read and check a spec file (default: the shipped one); every problem at once."""
    path = Path(path) if path is not None else DEFAULT_SPEC
    file = str(path)
    if not path.is_file():
        raise ValidationError([Problem(file, "", "file does not exist", "a mil.spec/1 YAML")])
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise ValidationError([Problem(file, "", f"is not valid YAML: {exc}",
                                       "a YAML mapping")]) from None
    problems: list[Problem] = []
    if not isinstance(doc, dict):
        raise ValidationError([Problem(file, "", "is not a mapping", "schema, name, specs")])
    if doc.get("schema") != SCHEMA:
        problems.append(Problem(file, "schema", f"is {doc.get('schema')!r}", repr(SCHEMA)))
    for key in doc:
        if key not in ("schema", "name", "description", "specs", "bounds"):
            problems.append(Problem(file, str(key), "is not a field of mil.spec/1",
                                    "schema, name, description, specs, bounds"))
    name = doc.get("name")
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        problems.append(Problem(file, "name", f"is {name!r}", "a name of letters, digits, _.-"))
    formulas = _formulas(doc.get("specs"), file, problems)
    bounds = doc.get("bounds") or {}
    if not isinstance(bounds, dict):
        problems.append(Problem(file, "bounds", f"is {type(bounds).__name__}",
                                "a mapping parameter -> [lo, hi]"))
        bounds = {}
    if problems:
        raise ValidationError(problems)
    return Spec(name, str(doc.get("description", "")), formulas, bounds, path)


def _formulas(specs: object, file: str, problems: list[Problem]) -> list[Formula]:
    from mil.scenario import KNOWN_CRITERIA

    if not isinstance(specs, dict) or not specs:
        problems.append(Problem(file, "specs", "is missing or empty",
                                "a mapping name -> {stl: formula, criterion: {...}}"))
        return []
    out = []
    for fname, entry in specs.items():
        where = f"specs.{fname}"
        if isinstance(entry, str):
            entry = {"stl": entry}
        if not isinstance(entry, dict) or not isinstance(entry.get("stl"), str):
            problems.append(Problem(file, where, "has no STL formula",
                                    "{stl: 'always (gap > 0)'}"))
            continue
        stl = entry["stl"]
        crit = entry.get("criterion") or {}
        if not isinstance(crit, dict) or any(c not in KNOWN_CRITERIA for c in crit):
            problems.append(Problem(file, f"{where}.criterion", f"is {crit!r}",
                                    "a mapping of scenario criteria: "
                                    + ", ".join(KNOWN_CRITERIA)))
            crit = {}
        crit = {c: dict(v or {}) for c, v in crit.items()}
        scale = entry.get("scale", 1.0)
        if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not scale > 0 \
                or not math.isfinite(scale):
            problems.append(Problem(file, f"{where}.scale", f"is {scale!r}",
                                    "a number > 0 (the formula's robustness is divided by it)"))
            continue
        unknown = sorted({w for w in _IDENT.findall(stl)} - set(SIGNALS) - _KEYWORDS)
        if unknown:
            problems.append(Problem(file, f"{where}.stl", "uses unknown signal"
                                    + ("s " if len(unknown) > 1 else " ")
                                    + ", ".join(repr(u) for u in unknown),
                                    "signals " + ", ".join(SIGNALS)))
            continue
        try:
            _monitor(stl, 0.04)
        except Exception as exc:  # noqa: BLE001 - rtamt raises plain Exceptions on syntax
            problems.append(Problem(file, f"{where}.stl", f"is not valid STL: {_short(exc)}",
                                    "rtamt STL, e.g. always (ttc >= 1.5)"))
            continue
        out.append(Formula(str(fname), stl, crit, float(scale)))
    return out


def _short(exc: Exception) -> str:
    text = " ".join(str(exc).split())
    return text.replace("RTAMT Exception: ", "")[:200]


def _monitor(stl: str, step_s: float):
    import rtamt

    logging.getLogger().setLevel(max(logging.getLogger().level, logging.ERROR))
    spec = rtamt.StlDiscreteTimeSpecification()
    for name in SIGNALS:
        spec.declare_var(name, "float")
    spec.set_sampling_period(step_s, "s", 0.1)
    spec.spec = stl
    spec.parse()
    return spec


def stl_signals(series: dict, lane_change_time_s: float) -> dict[str, np.ndarray]:
    """The STL signals of one run from its result's canonical ``series``.

    The report's series leave out gap, TTC and THW while nothing is ahead; here they take
    the plant's "none" values (sensor range, 1000 s), so formulas see a finite signal.
    """
    from fmus.plant.plant_core import TIME_SENTINEL_S

    t = np.asarray(series["t_s"], dtype=float)
    fill = {"gap_m": NO_TARGET_GAP_M, "ttc_s": TIME_SENTINEL_S, "thw_s": TIME_SENTINEL_S}
    out = {}
    for stl_name, (canonical, _) in SIGNALS.items():
        if not canonical:
            continue
        raw = series.get(canonical)
        if raw is None:
            out[stl_name] = np.zeros_like(t)
            continue
        x = np.array([np.nan if v is None else v for v in raw], dtype=float)
        out[stl_name] = np.where(np.isnan(x), fill.get(canonical, 0.0), x)
    lc = np.zeros_like(t)
    if t.size:
        lc[int(min(np.searchsorted(t, lane_change_time_s - 1e-9), t.size - 1))] = 1.0
    out["lane_change"] = lc
    out["time"] = t
    return out


def robustness(spec: Spec, signals: dict[str, np.ndarray], step_s: float) -> dict[str, float]:
    """Robustness at t = 0 of each formula (name -> value) and of the property (key "")."""
    mons = spec.monitors(step_s)
    t = signals["time"]
    # rtamt's discrete-time time stamps are sample indices times the period
    data = {"time": list(np.arange(len(t)) * step_s)}
    data.update({k: v.tolist() for k, v in signals.items() if k != "time"})
    out = {}
    for f, mon in zip(spec.formulas, mons, strict=True):
        value = float(mon.evaluate(data)[0][1]) / f.scale
        out[f.name] = value if math.isfinite(value) else (math.inf if value > 0 else -math.inf)
    out[""] = min(out.values())
    return out
