"""System description (schema ``mil.system/1``): which FMUs, their parameters, and the wiring.

A system file is a small YAML document::

    schema: mil.system/1
    name: lstm_mpc
    description: MPC with the LSTM's predicted SV acceleration as reference
    fmus:                                # instance name -> built FMU + parameters
      plant:
        fmu: plant                       # key of fmus.build.build_all(...)
        parameters:
          x0_m: scenario.sv.x0_m         # taken from the scenario file
          tau_s: 0.5                     # or a literal
      predictor: {fmu: predictor}
      controller: {fmu: controller, parameters: {use_ref: true}}
    connections:                         # FMU output -> FMU input
      - {from: plant.gap_m, to: controller.gap_m}
      - {from: "predictor.a_pred_{k}", to: "controller.a_ref_{k}", k: [1, 30]}
    inputs:                              # scenario -> FMU input (or a constant value)
      - {from: scenario.pv_x_m, to: [plant.pv_x_m, predictor.x_pv_m]}
      - {from: scenario.vehicles.leader.length_m, to: plant.leader_length_m, default: 4.5}
      - {value: 0.0, to: "controller.a_ref_{k}", k: [1, 30]}
    signals:                             # optional: canonical names for the criteria
      a_cmd_mps2: controller.a_cmd_mps2
    order: [predictor, controller, plant]   # optional; default: from the connection graph

``scenario.<column>`` names a trajectory column (a time series, one value per step);
``scenario.<a>.<b>`` a scalar of the scenario file (``sv``, ``vehicles``, ``source`` …).
:func:`load_system` checks the document; with the FMUs' model descriptions it also checks
the wiring (unknown variable, type or causality mismatch, input connected twice or not at
all) and reports every problem with file and field at once.
"""
from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from mil.errors import InputError, Problem, ValidationError

SCHEMA = "mil.system/1"
SYSTEMS_DIR = Path(__file__).parent / "systems"
SHIPPED_SYSTEMS = ("mpc", "lstm", "lstm_mpc", "human")

_NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_REF_RE = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\.([A-Za-z_][A-Za-z0-9_.\[\]]*)$")

#: Default sources of the canonical criteria signals (mil.criteria.SIGNALS).
DEFAULT_SIGNALS = {
    "gap_m": "plant.gap_m",
    "v_mps": "plant.v_mps",
    "a_mps2": "plant.a_mps2",
    "ttc_s": "plant.ttc_s",
    "thw_s": "plant.thw_s",
    "has_target": "plant.has_target",
    "collision": "plant.collision",
    "v_rel_mps": "plant.v_rel_mps",
    "pv_d_m": "plant.pv_d_m",
    "a_cmd_mps2": "plant.a_cmd_mps2",
    "a_human_mps2": "scenario.sv_a_mps2",
    "v_human_mps": "scenario.sv_v_mps",
    "pv_v_mps": "scenario.pv_v_mps",
    "pv_in_lane": "scenario.pv_in_lane",
}


@dataclass(frozen=True)
class Value:
    """A parameter or input value: a literal, or a reference into the scenario."""

    literal: object = None
    ref: str | None = None  # "scenario.sv.x0_m" / "scenario.pv_x_m"
    default: object = None  # used when the scenario value is absent (null)

    @property
    def is_ref(self) -> bool:
        return self.ref is not None

    def describe(self) -> str:
        return self.ref if self.ref else repr(self.literal)


@dataclass(frozen=True)
class Connection:
    src_fmu: str
    src_var: str
    dst_fmu: str
    dst_var: str
    field: str  # where in the file, for messages


@dataclass(frozen=True)
class InputBinding:
    value: Value
    dst_fmu: str
    dst_var: str
    field: str


@dataclass
class FmuSpec:
    instance: str
    fmu: str  # key in the dict of built FMUs
    parameters: dict[str, Value] = field(default_factory=dict)


@dataclass
class System:
    """A validated system description."""

    name: str
    path: Path
    description: str
    fmus: dict[str, FmuSpec]
    connections: list[Connection]
    inputs: list[InputBinding]
    signals: dict[str, str]
    order: list[str] | None = None

    def signal_source(self, name: str) -> str | None:
        return self.signals.get(name)


# --- FMU interfaces (from modelDescription.xml) -----------------------------------------


@dataclass(frozen=True)
class Variable:
    name: str
    causality: str  # input / output / parameter / local / calculatedParameter / independent
    variability: str
    type: str  # Real / Integer / Boolean / String / Enumeration
    value_reference: int
    start: object = None


@dataclass
class FmuInterface:
    """What the wiring check and the master need to know of one FMU."""

    name: str
    path: Path
    variables: dict[str, Variable]
    #: output -> inputs it depends on directly (None: not declared, i.e. all inputs)
    output_dependencies: dict[str, list[str] | None]

    @classmethod
    def read(cls, name: str, path: Path) -> FmuInterface:
        from fmpy import read_model_description

        md = read_model_description(str(path))
        variables = {
            v.name: Variable(v.name, v.causality, v.variability, v.type, v.valueReference,
                             v.start)
            for v in md.modelVariables
        }
        deps: dict[str, list[str] | None] = {}
        for unknown in md.outputs:
            d = unknown.dependencies
            deps[unknown.variable.name] = None if d is None else [x.name for x in d]
        for v in variables.values():  # outputs missing from ModelStructure: FMI default
            if v.causality == "output":
                deps.setdefault(v.name, None)
        return cls(name, Path(path), variables, deps)


# --- loading ------------------------------------------------------------------------------


def system_path(name_or_path: str | Path) -> Path:
    """A shipped system's file for a bare name (``mpc``), else the path itself."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists() or len(p.parts) > 1:
        return p
    shipped = SYSTEMS_DIR / f"{name_or_path}.yaml"
    if shipped.exists():
        return shipped
    raise InputError(
        f"unknown system {str(name_or_path)!r}: not a file and not a shipped system "
        f"(shipped: {', '.join(available_systems())})", field="--system")


def available_systems() -> list[str]:
    return sorted(p.stem for p in SYSTEMS_DIR.glob("*.yaml"))


def load_system(name_or_path: str | Path,
                interfaces: Mapping[str, FmuInterface] | None = None) -> System:
    """Read and check a system file; with ``interfaces`` (FMU name → interface) the wiring too.

    Raises :class:`~mil.errors.ValidationError` listing every problem (file, field).
    """
    path = system_path(name_or_path)
    file = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("system file not found", file=file) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read system file: {exc}", file=file) from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ValidationError([Problem(file, where, f"not valid YAML: {exc}")]) from None
    system, problems = _parse(doc, path)
    if system is not None and interfaces is not None:
        problems += check_wiring(system, interfaces)
    if problems or system is None:
        raise ValidationError(problems)
    return system


def parse_system_text(text: str, path: str | Path) -> System:
    """A system from its YAML text (as shipped to workers); the document checks only."""
    path = Path(path)
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ValidationError([Problem(str(path), "", f"not valid YAML: {exc}")]) from None
    system, problems = _parse(doc, path)
    if problems or system is None:
        raise ValidationError(problems)
    return system


def _parse(doc: object, path: Path) -> tuple[System | None, list[Problem]]:
    file = str(path)
    problems: list[Problem] = []

    def bad(fld: str, msg: str, expected: str | None = None) -> None:
        problems.append(Problem(file, fld, msg, expected))

    if not isinstance(doc, dict):
        bad("", f"expected a mapping at the top level, got {type(doc).__name__}",
            f"schema: {SCHEMA}, name, fmus, connections, inputs")
        return None, problems
    known = {"schema", "name", "description", "fmus", "connections", "inputs", "signals",
             "order"}
    for key in doc:
        if key not in known:
            bad(str(key), "unknown key", ", ".join(sorted(known)))
    if doc.get("schema") != SCHEMA:
        bad("schema", f"unsupported schema {doc.get('schema')!r}", SCHEMA)
    name = doc.get("name")
    if not isinstance(name, str) or not _NAME_RE.match(name):
        bad("name", f"missing or invalid name {name!r}", "an identifier like lstm_mpc")
        name = path.stem
    description = doc.get("description", "")
    if not isinstance(description, str):
        bad("description", "must be a string")
        description = ""

    fmus: dict[str, FmuSpec] = {}
    raw_fmus = doc.get("fmus")
    if not isinstance(raw_fmus, dict) or not raw_fmus:
        bad("fmus", "missing or empty", "a mapping instance name -> {fmu: NAME, parameters}")
        raw_fmus = {}
    for inst, spec in raw_fmus.items():
        fld = f"fmus.{inst}"
        if not isinstance(inst, str) or not _NAME_RE.match(inst) or inst == "scenario":
            bad(fld, f"invalid instance name {inst!r}", "an identifier other than 'scenario'")
            continue
        if not isinstance(spec, dict):
            bad(fld, f"expected a mapping, got {type(spec).__name__}", "{fmu: NAME}")
            continue
        for key in spec:
            if key not in ("fmu", "parameters"):
                bad(f"{fld}.{key}", "unknown key", "fmu, parameters")
        fmu = spec.get("fmu", inst)
        if not isinstance(fmu, str) or not _NAME_RE.match(fmu):
            bad(f"{fld}.fmu", f"invalid FMU name {fmu!r}", "plant, predictor or controller")
            continue
        params: dict[str, Value] = {}
        raw_params = spec.get("parameters") or {}
        if not isinstance(raw_params, dict):
            bad(f"{fld}.parameters", "expected a mapping variable -> value")
            raw_params = {}
        for var, val in raw_params.items():
            default = None
            if isinstance(val, dict):  # {value: scenario.x, default: constant}
                extra = set(val) - {"value", "default"}
                if "value" not in val or extra:
                    bad(f"{fld}.parameters.{var}", "invalid parameter mapping",
                        "a value, or {value: scenario.<key>, default: constant}")
                    continue
                val, default = val["value"], val.get("default")
            v = _parse_value(val, f"{fld}.parameters.{var}", bad, allow_series=False,
                             default=default)
            if v is not None:
                params[str(var)] = v
        fmus[inst] = FmuSpec(inst, fmu, params)

    connections: list[Connection] = []
    raw_conn = doc.get("connections") or []
    if not isinstance(raw_conn, list):
        bad("connections", "expected a list of {from: fmu.var, to: fmu.var}")
        raw_conn = []
    for i, item in enumerate(raw_conn):
        fld = f"connections[{i}]"
        for src, dsts, sub in _expand(item, fld, bad, value_key=None):
            ref = _split_ref(src)
            if ref is None or ref[0] == "scenario":
                bad(f"{fld}.from", f"invalid source {src!r}", "fmu.variable (an FMU output)")
                continue
            for dst in dsts:
                dref = _split_ref(dst)
                if dref is None or dref[0] == "scenario":
                    bad(f"{fld}.to", f"invalid destination {dst!r}", "fmu.variable")
                    continue
                connections.append(Connection(ref[0], ref[1], dref[0], dref[1], sub))

    inputs: list[InputBinding] = []
    raw_inputs = doc.get("inputs") or []
    if not isinstance(raw_inputs, list):
        bad("inputs", "expected a list of {from: scenario.column, to: fmu.var}")
        raw_inputs = []
    for i, item in enumerate(raw_inputs):
        fld = f"inputs[{i}]"
        for src, dsts, sub in _expand(item, fld, bad, value_key="value"):
            v = _parse_value(src, f"{fld}.from", bad, allow_series=True,
                             default=item.get("default") if isinstance(item, dict) else None)
            if v is None:
                continue
            if isinstance(item, dict) and "from" in item and not v.is_ref:
                bad(f"{fld}.from", f"invalid source {src!r}",
                    "scenario.<column> or scenario.<key>.<key> (use value: for constants)")
                continue
            for dst in dsts:
                dref = _split_ref(dst)
                if dref is None or dref[0] == "scenario":
                    bad(f"{fld}.to", f"invalid destination {dst!r}", "fmu.variable")
                    continue
                inputs.append(InputBinding(v, dref[0], dref[1], sub))

    signals = dict(DEFAULT_SIGNALS)
    raw_signals = doc.get("signals") or {}
    if not isinstance(raw_signals, dict):
        bad("signals", "expected a mapping canonical name -> fmu.var or scenario.column")
        raw_signals = {}
    for key, src in raw_signals.items():
        if not isinstance(src, str) or _split_ref(src) is None:
            bad(f"signals.{key}", f"invalid source {src!r}", "fmu.var or scenario.column")
            continue
        signals[str(key)] = src

    order = doc.get("order")
    if order is not None:
        if not isinstance(order, list) or sorted(map(str, order)) != sorted(fmus):
            bad("order", f"must list every FMU instance exactly once, got {order!r}",
                f"a permutation of {sorted(fmus)}")
            order = None
        else:
            order = [str(x) for x in order]

    # References to instances that do not exist (independent of the model descriptions).
    for c in connections:
        for inst, side in ((c.src_fmu, "from"), (c.dst_fmu, "to")):
            if inst not in fmus:
                bad(f"{c.field}.{side}", f"unknown FMU instance {inst!r}",
                    f"one of {sorted(fmus)}")
    for b in inputs:
        if b.dst_fmu not in fmus:
            bad(f"{b.field}.to", f"unknown FMU instance {b.dst_fmu!r}", f"one of {sorted(fmus)}")
    for key, src in list(signals.items()):
        inst = src.split(".", 1)[0]
        if inst != "scenario" and inst not in fmus:
            if key in DEFAULT_SIGNALS and key not in raw_signals:
                del signals[key]  # a default that does not apply to this system
            else:
                bad(f"signals.{key}", f"unknown FMU instance {inst!r}", f"one of {sorted(fmus)}")
    system = System(name, path, description, fmus, connections, inputs, signals, order)
    return system, problems


def _split_ref(text: object) -> tuple[str, str] | None:
    if not isinstance(text, str):
        return None
    m = _REF_RE.match(text.strip())
    return (m.group(1), m.group(2)) if m else None


def _expand(item: object, fld: str, bad, value_key: str | None):
    """Yield (source, [destinations], field) for one entry, expanding the ``k`` range form."""
    if not isinstance(item, dict):
        bad(fld, f"expected a mapping, got {type(item).__name__}", "{from: ..., to: ...}")
        return
    allowed = {"from", "to", "k", "default"} | ({value_key} if value_key else set())
    for key in item:
        if key not in allowed:
            bad(f"{fld}.{key}", "unknown key", ", ".join(sorted(allowed)))
    has_from = "from" in item
    has_value = value_key is not None and value_key in item
    if has_from == has_value:
        bad(fld, "needs exactly one source",
            "from: fmu.var" if value_key is None else "from: scenario.X or value: literal")
        return
    src = item["from"] if has_from else item[value_key]
    to = item.get("to")
    dsts = to if isinstance(to, list) else [to]
    if to is None or not dsts or not all(isinstance(d, str) for d in dsts):
        bad(f"{fld}.to", f"missing or invalid destination {to!r}", "fmu.var or a list of them")
        return
    if "k" not in item:
        if (isinstance(src, str) and "{k}" in src) or any("{k}" in d for d in dsts):
            bad(fld, "uses {k} without a range", "k: [first, last]")
            return
        yield src, dsts, fld
        return
    k = item["k"]
    if (not isinstance(k, list) or len(k) != 2
            or not all(isinstance(x, int) and not isinstance(x, bool) for x in k)
            or k[0] > k[1]):
        bad(f"{fld}.k", f"invalid range {k!r}", "[first, last] integers, first ≤ last")
        return
    if not any("{k}" in d for d in dsts):
        bad(f"{fld}.to", "a k range needs {k} in the destination", "e.g. controller.a_ref_{k}")
        return
    for j in range(k[0], k[1] + 1):
        s = src.replace("{k}", str(j)) if isinstance(src, str) else src
        yield s, [d.replace("{k}", str(j)) for d in dsts], f"{fld} (k={j})"


def _parse_value(val: object, fld: str, bad, *, allow_series: bool,
                 default: object = None) -> Value | None:
    if isinstance(val, str) and val.startswith("scenario."):
        if _split_ref(val) is None:
            bad(fld, f"invalid scenario reference {val!r}", "scenario.<key>[.<key>...]")
            return None
        return Value(ref=val, default=default)
    if isinstance(val, bool | int | float | str):
        if isinstance(val, float) and not math.isfinite(val):
            bad(fld, f"value must be finite, got {val!r}")
            return None
        return Value(literal=val)
    bad(fld, f"invalid value {val!r}", "a number, true/false, a string or scenario.<key>")
    return None


# --- wiring check against the model descriptions ----------------------------------------

_CONVERTIBLE = {  # destination type -> source types that may feed it
    "Real": {"Real", "Integer"},
    "Integer": {"Integer", "Enumeration"},
    "Boolean": {"Boolean"},
    "String": {"String"},
    "Enumeration": {"Integer", "Enumeration"},
}


def check_wiring(system: System, interfaces: Mapping[str, FmuInterface]) -> list[Problem]:
    """Every problem of the wiring against the FMUs' model descriptions."""
    file = str(system.path)
    problems: list[Problem] = []

    def bad(fld: str, msg: str, expected: str | None = None) -> None:
        problems.append(Problem(file, fld, msg, expected))

    iface: dict[str, FmuInterface] = {}
    for inst, spec in system.fmus.items():
        if spec.fmu not in interfaces:
            bad(f"fmus.{inst}.fmu", f"no built FMU named {spec.fmu!r}",
                f"one of {sorted(interfaces)}")
        else:
            iface[inst] = interfaces[spec.fmu]

    def var(inst: str, name: str, fld: str) -> Variable | None:
        if inst not in iface:
            return None
        v = iface[inst].variables.get(name)
        if v is None:
            near = [n for n in iface[inst].variables if n.split("_")[0] == name.split("_")[0]]
            hint = f"e.g. {', '.join(sorted(near)[:5])}" if near else None
            bad(fld, f"FMU {iface[inst].name!r} has no variable {name!r}", hint)
        return v

    for inst, spec in system.fmus.items():
        for pname, value in spec.parameters.items():
            fld = f"fmus.{inst}.parameters.{pname}"
            v = var(inst, pname, fld)
            if v is None:
                continue
            if v.causality not in ("parameter", "input"):
                bad(fld, f"{inst}.{pname} has causality {v.causality!r} and cannot be set",
                    "a parameter (or an input held constant)")
            elif v.variability == "constant":
                bad(fld, f"{inst}.{pname} is a constant")
            if not value.is_ref:
                msg = _literal_type_problem(value.literal, v.type)
                if msg:
                    bad(fld, msg, f"a {v.type} value")

    fed: dict[tuple[str, str], str] = {}

    def feed(inst: str, name: str, fld: str) -> None:
        key = (inst, name)
        if key in fed:
            bad(fld, f"input {inst}.{name} is already fed by {fed[key]}", "one source per input")
        else:
            fed[key] = fld

    for c in system.connections:
        src = var(c.src_fmu, c.src_var, f"{c.field}.from")
        dst = var(c.dst_fmu, c.dst_var, f"{c.field}.to")
        if src is not None and src.causality != "output":
            bad(f"{c.field}.from", f"{c.src_fmu}.{c.src_var} is not an output "
                f"(causality {src.causality!r})", "an output")
        if dst is not None:
            if dst.causality != "input":
                bad(f"{c.field}.to", f"{c.dst_fmu}.{c.dst_var} is not an input "
                    f"(causality {dst.causality!r})", "an input")
            else:
                feed(c.dst_fmu, c.dst_var, f"{c.field}.to")
        if src is not None and dst is not None and src.type not in _CONVERTIBLE.get(dst.type, ()):
            bad(c.field, f"type mismatch: {c.src_fmu}.{c.src_var} is {src.type}, "
                f"{c.dst_fmu}.{c.dst_var} is {dst.type}", f"a {dst.type} output")

    for b in system.inputs:
        dst = var(b.dst_fmu, b.dst_var, f"{b.field}.to")
        if dst is None:
            continue
        if dst.causality != "input":
            bad(f"{b.field}.to", f"{b.dst_fmu}.{b.dst_var} is not an input "
                f"(causality {dst.causality!r})", "an input")
            continue
        feed(b.dst_fmu, b.dst_var, f"{b.field}.to")
        if not b.value.is_ref:
            msg = _literal_type_problem(b.value.literal, dst.type)
            if msg:
                bad(f"{b.field}.value", msg, f"a {dst.type} value")

    for inst, spec in system.fmus.items():
        for pname in spec.parameters:
            v = iface.get(inst) and iface[inst].variables.get(pname)
            if v and v.causality == "input":
                feed(inst, pname, f"fmus.{inst}.parameters.{pname}")

    for inst in iface:
        loose = [v.name for v in iface[inst].variables.values()
                 if v.causality == "input" and (inst, v.name) not in fed]
        if loose:
            shown = ", ".join(f"{inst}.{n}" for n in loose[:6])
            more = f" and {len(loose) - 6} more" if len(loose) > 6 else ""
            bad(f"fmus.{inst}", f"input{'s' if len(loose) > 1 else ''} {shown}{more} "
                f"{'are' if len(loose) > 1 else 'is'} not connected",
                "a connection, an inputs entry or a constant under parameters")

    for key, src in system.signals.items():
        inst, name = src.split(".", 1)
        if inst == "scenario":
            continue
        v = var(inst, name, f"signals.{key}")
        if v is not None and v.causality not in ("output", "input", "parameter", "local"):
            bad(f"signals.{key}", f"{src} cannot be recorded (causality {v.causality!r})")
    return problems


def _literal_type_problem(value: object, fmi_type: str) -> str | None:
    if fmi_type == "Boolean":
        if isinstance(value, bool) or value in (0, 1):
            return None
        return f"expected true/false, got {value!r}"
    if fmi_type in ("Integer", "Enumeration"):
        if isinstance(value, int) and not isinstance(value, bool):
            return None
        return f"expected an integer, got {value!r}"
    if fmi_type == "Real":
        if isinstance(value, int | float) and not isinstance(value, bool):
            return None
        return f"expected a number, got {value!r}"
    if fmi_type == "String":
        return None if isinstance(value, str) else f"expected a string, got {value!r}"
    return None


def step_order(system: System, interfaces: Mapping[str, FmuInterface]) -> list[str]:
    """Order in which the master exchanges values at a communication point.

    At each communication point the master sets an FMU's inputs and then reads its outputs;
    an output with *direct feedthrough* (its ModelStructure ``dependencies`` name the input;
    undeclared means every input, the FMI default) is only right once the FMU feeding that
    input has been read. So FMU B comes after FMU A when an output of A feeds an input of B
    that some output of B depends on directly. Outputs computed in ``doStep`` only (empty
    dependencies, e.g. the controller's command) impose no order. The order is topological
    (ties: declaration order); an algebraic loop is broken at the FMU declared first in it,
    which then reads its loop inputs as they were at the previous communication point
    (Gauss–Seidel style).
    """
    if system.order:
        return list(system.order)
    insts = list(system.fmus)
    edges: dict[str, set[str]] = {i: set() for i in insts}  # src -> {dst}
    for c in system.connections:
        deps = interfaces[system.fmus[c.dst_fmu].fmu].output_dependencies
        feeds_through = any(d is None or c.dst_var in d for d in deps.values())
        if feeds_through and c.src_fmu != c.dst_fmu:
            edges[c.src_fmu].add(c.dst_fmu)
    indeg = {i: 0 for i in insts}
    for src in insts:
        for dst in edges[src]:
            indeg[dst] += 1
    order: list[str] = []
    remaining = list(insts)
    while remaining:
        ready = [i for i in remaining if indeg[i] == 0]
        pick = ready[0] if ready else remaining[0]  # loop: break at the first declared
        order.append(pick)
        remaining.remove(pick)
        for dst in edges[pick]:
            indeg[dst] -= 1
        if not ready:  # its loop inputs come from the previous communication point
            indeg[pick] = 0
    return order
