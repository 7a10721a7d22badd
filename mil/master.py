"""Co-simulation master: runs one scenario through the FMUs of a system with fmpy.

Algorithm (fixed communication step h = the scenario's ``step_size_s``): a Jacobi
co-simulation whose communication points resolve direct feedthrough in dependency order.

1. Every FMU instance is instantiated, given its parameters (and constant inputs) and
   ``setupExperiment(0, duration)``; ``enterInitializationMode``; values are exchanged at
   t = 0 (below); ``exitInitializationMode``.
2. At each communication point t_k the master *exchanges*: FMU by FMU in the order of
   :func:`mil.system.step_order`, it sets the inputs (scenario columns at t_k; connected
   outputs as last read) and reads all outputs. An output with direct feedthrough (the
   plant's gap depends on the replayed vehicles' positions) is thus consistent with the
   inputs at t_k; outputs computed in ``doStep`` (the controller's command, the predictor's
   prediction) are those of the step that ended at t_k — one communication step of
   latency, like an ECU cycle. Every output is recorded at t_k.
3. Every FMU does ``doStep(t_k, h)`` from those inputs; k += 1; back to 2 until t_N.
4. Every instance is terminated and freed, also after an error.

An FMU call returning Error/Fatal, or a NaN output, ends the run with status ``error`` and
the FMU's own log message (captured through the FMI logger callback). The same inputs give
bit-identical outputs: no randomness, no wall-clock dependency, fixed order.

FMUs are extracted once per process (content-hash keyed) and their shared libraries stay
loaded; each run creates fresh instances.
"""
from __future__ import annotations

import atexit
import ctypes
import hashlib
import shutil
import tempfile
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mil.errors import InputError, Problem, ValidationError
from mil.system import FmuInterface, System, Value, step_order

_FMI_STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]
_STOP = False  # set by Ctrl-C (mil.runner): the run in progress ends as "interrupted"


def request_stop() -> None:
    global _STOP
    _STOP = True


def clear_stop() -> None:
    global _STOP
    _STOP = False


@dataclass
class RunResult:
    """The outcome of one scenario run (picklable, numpy arrays)."""

    scenario: str
    system: str
    status: str  # "ok" or "error"
    message: str
    t_s: np.ndarray
    outputs: dict[str, np.ndarray]  # "instance.variable" -> values at t_s
    signals: dict[str, np.ndarray]  # canonical criteria signal -> values at t_s
    log: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    steps: int = 0  # communication steps completed


# --- per-process FMU cache ---------------------------------------------------------------

_EXTRACT_ROOT: Path | None = None
_LOADED: dict[str, _LoadedFmu] = {}


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _cleanup_extracted() -> None:
    if _EXTRACT_ROOT is not None:
        shutil.rmtree(_EXTRACT_ROOT, ignore_errors=True)


class _LoadedFmu:
    """One FMU extracted in this process: model description, interface, reusable slaves."""

    def __init__(self, name: str, path: Path, sha: str):
        global _EXTRACT_ROOT
        from fmpy import extract, read_model_description

        if _EXTRACT_ROOT is None:
            _EXTRACT_ROOT = Path(tempfile.mkdtemp(prefix="mil-fmus-"))
            atexit.register(_cleanup_extracted)
            # worker processes of multiprocessing end with os._exit (no atexit): their
            # finalizers with an exit priority still run
            from multiprocessing import util

            util.Finalize(None, _cleanup_extracted, exitpriority=10)
        self.name, self.path, self.sha256 = name, path, sha
        self.unzip_dir = Path(extract(str(path), str(_EXTRACT_ROOT / f"{name}-{sha[:16]}")))
        self.md = read_model_description(str(self.unzip_dir))
        if self.md.coSimulation is None:
            raise InputError("FMU has no co-simulation interface", file=str(path))
        self.interface = FmuInterface.read(name, self.unzip_dir / "modelDescription.xml")
        self.slaves: dict[str, _Slave] = {}

    def slave(self, instance: str) -> _Slave:
        if instance not in self.slaves:
            self.slaves[instance] = _Slave(self, instance)
        return self.slaves[instance]


def load_fmu(name: str, path: str | Path) -> _LoadedFmu:
    """The extracted FMU at ``path`` (extracted on first use in this process)."""
    path = Path(path)
    sha = file_sha256(path)
    key = f"{name}:{sha}"
    if key not in _LOADED:
        _LOADED[key] = _LoadedFmu(name, path, sha)
    return _LOADED[key]


_LOG_SINKS: dict[str, list[tuple[int, str]]] = {}  # instance name -> its messages
_CALLBACKS = None


def _log_message(_env, name, status, _category, message) -> None:
    instance = name.decode("utf-8", "replace") if name else ""
    text = message.decode("utf-8", "replace") if message else ""
    _LOG_SINKS.setdefault(instance, []).append((int(status), text))


def _shared_callbacks():
    """One FMI callbacks struct per process, its logger dispatching by instance name.

    fmpy's native logger proxy (it formats the variadic message) forwards to the Python
    function registered last, whatever the struct: so every instance gets the same one
    and the messages are told apart by the instance name FMI passes along.
    """
    global _CALLBACKS
    if _CALLBACKS is None:
        from fmpy import calloc, free
        from fmpy.fmi2 import (
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(_log_message)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(ctypes.byref(cb))
        except Exception:  # noqa: BLE001 - without the proxy the raw format string arrives
            pass
        _CALLBACKS = cb
    return _CALLBACKS


class _Slave:
    """An fmpy FMU2Slave whose library stays loaded; instantiated afresh for every run."""

    def __init__(self, loaded: _LoadedFmu, instance: str):
        from fmpy.fmi2 import (
            FMU2Slave,
        )

        self.instance = instance
        self.fmu = FMU2Slave(
            guid=loaded.md.guid,
            unzipDirectory=str(loaded.unzip_dir),
            modelIdentifier=loaded.md.coSimulation.modelIdentifier,
            instanceName=instance,
        )
        self.messages: list[tuple[int, str]] = []
        self.callbacks = _shared_callbacks()
        self.instantiated = False
        # The per-step calls go straight to the library (fmpy's wrapper adds ~2 µs each);
        # their status is checked by _check like fmpy does.
        self.raw = {name: self.fmu._functions[name] for name in (
            "fmi2DoStep", "fmi2SetReal", "fmi2GetReal", "fmi2SetInteger", "fmi2GetInteger",
            "fmi2SetBoolean", "fmi2GetBoolean")}

    def instantiate(self) -> None:
        self.messages.clear()
        _LOG_SINKS[self.instance] = self.messages  # one run at a time per process
        self.fmu.instantiate(callbacks=self.callbacks, loggingOn=True)
        self.instantiated = True

    def release(self) -> str | None:
        """Terminate (when possible) and free the instance; returns a problem, if any."""
        if not self.instantiated:
            return None
        problem = None
        try:
            self.fmu.terminate()
        except Exception as exc:  # noqa: BLE001 - an FMU in error state may refuse
            problem = f"{self.instance}: terminate failed: {exc}"
        # fmi2FreeInstance only: fmpy's freeInstance() would also unload the library,
        # which we keep loaded for the next run in this process.
        self.fmu.fmi2FreeInstance(self.fmu.component)
        self.fmu.component = None
        self.instantiated = False
        return problem

    def last_error(self) -> str:
        """The FMU's own error message (pythonfmu adds a generic "Fatal py exception")."""
        errs = [m.strip() for s, m in self.messages if s >= 3]
        own = [m for m in errs if not m.startswith("Fatal py exception")]
        return (own or errs or [""])[0]


# --- binding a system to a scenario -----------------------------------------------------


def resolve_ref(scenario, ref: str):
    """``scenario.<column>`` → numpy array; ``scenario.a.b`` → the scalar (None if absent)."""
    parts = ref.split(".")[1:]
    traj = scenario.trajectory
    if len(parts) == 1 and parts[0] in traj.columns:
        return traj[parts[0]].to_numpy(dtype=float)
    if parts and parts[0] == "vehicles":  # the YAML spelling: vehicles.leader / vehicles.pv
        parts = parts[1:]
    obj = scenario
    for p in parts:
        if obj is None:
            return None
        if isinstance(obj, Mapping):
            if p not in obj:
                raise KeyError(ref)
            obj = obj[p]
        elif hasattr(obj, p):
            obj = getattr(obj, p)
        else:
            raise KeyError(ref)
    return obj


def _resolve_value(value: Value, scenario, system: System, fld: str, n_rows: int,
                   problems: list[Problem], *, series_ok: bool):
    if not value.is_ref:
        return value.literal
    try:
        v = resolve_ref(scenario, value.ref)
    except KeyError:
        problems.append(Problem(str(system.path), fld,
                                f"{value.ref} does not exist in scenario {scenario.name!r}",
                                "a trajectory column or a scenario key such as scenario.sv.x0_m"))
        return None
    if v is None:
        if value.default is None:
            problems.append(Problem(str(system.path), fld,
                                    f"{value.ref} is null in scenario {scenario.name!r}",
                                    "a default: value for scenarios without it"))
        return value.default
    if isinstance(v, np.ndarray):
        if not series_ok:
            problems.append(Problem(str(system.path), fld,
                                    f"{value.ref} is a time series, a parameter needs a scalar"))
            return None
        if len(v) < n_rows:
            problems.append(Problem(str(system.path), fld,
                                    f"{value.ref} has {len(v)} rows, the run needs {n_rows}"))
            return None
        return v[:n_rows]
    if isinstance(v, bool | int | float | str | np.floating | np.integer):
        return v.item() if isinstance(v, np.generic) else v
    problems.append(Problem(str(system.path), fld, f"{value.ref} is not a value ({type(v).__name__})"))
    return None


# --- the master ---------------------------------------------------------------------------


class _Port:
    """Value references of one FMU instance, grouped by type, with reusable buffers."""

    def __init__(self, vrs: list[int], ctype):
        self.n = len(vrs)
        self.vr = (ctypes.c_uint * max(self.n, 1))(*vrs)
        self.buf = (ctype * max(self.n, 1))()
        self.np = np.ctypeslib.as_array(self.buf)[: self.n]


class CoSimulation:
    """A system bound to its built FMUs; :meth:`run` simulates one scenario.

    ``fmu_paths``: FMU name (as in the system's ``fmus.<inst>.fmu``) → path of the built
    ``.fmu`` (what :func:`fmus.build.build_all` returns).
    """

    def __init__(self, system: System, fmu_paths: Mapping[str, str | Path]):
        from mil.system import check_wiring

        self.system = system
        missing = sorted({s.fmu for s in system.fmus.values()} - set(fmu_paths))
        if missing:
            raise InputError(f"no built FMU for {', '.join(missing)}", file=str(system.path))
        self.fmu_paths = {spec.fmu: Path(fmu_paths[spec.fmu]) for spec in system.fmus.values()}
        # The model descriptions are read from the archives; extracting and loading the
        # shared libraries waits for the first run (worker processes, not the parent).
        self.interfaces = {n: FmuInterface.read(n, p) for n, p in self.fmu_paths.items()}
        problems = check_wiring(system, self.interfaces)
        if problems:
            raise ValidationError(problems)
        self.order = step_order(system, self.interfaces)
        self._loaded: dict[str, _LoadedFmu] | None = None

    @property
    def loaded(self) -> dict[str, _LoadedFmu]:
        if self._loaded is None:
            self._loaded = {n: load_fmu(n, p) for n, p in self.fmu_paths.items()}
        return self._loaded

    def fmu_hashes(self) -> dict[str, str]:
        return {n: file_sha256(p) for n, p in self.fmu_paths.items()}

    # Binding ------------------------------------------------------------------------------

    def bind(self, scenario) -> _Binding:
        """Resolve every scenario reference; raises ValidationError (system file, field)."""
        return _Binding(self, scenario)

    def run(self, scenario, binding: _Binding | None = None) -> RunResult:
        binding = binding or self.bind(scenario)
        return binding.simulate()


class _Binding:
    """A system + scenario with every value resolved, ready to simulate."""

    def __init__(self, cosim: CoSimulation, scenario):
        system = cosim.system
        self.cosim, self.scenario = cosim, scenario
        h = float(scenario.step_size_s)
        self.h = h
        self.n_steps = int(round(float(scenario.duration_s) / h))
        n_rows = self.n_steps + 1
        problems: list[Problem] = []
        self.params: dict[str, list[tuple[object, object]]] = {i: [] for i in system.fmus}
        for inst, spec in system.fmus.items():
            variables = cosim.interfaces[spec.fmu].variables
            for pname, value in spec.parameters.items():
                v = _resolve_value(value, scenario, system, f"fmus.{inst}.parameters.{pname}",
                                   n_rows, problems, series_ok=False)
                if v is not None:
                    self.params[inst].append((variables[pname], v))
        # Inputs: constants go with the parameters, time series into the scenario matrix.
        self.series_names: list[str] = []
        series: list[np.ndarray] = []
        self.series_inputs: dict[str, list[tuple[object, int]]] = {i: [] for i in system.fmus}
        for b in system.inputs:
            variable = cosim.interfaces[system.fmus[b.dst_fmu].fmu].variables[b.dst_var]
            v = _resolve_value(b.value, scenario, system, f"{b.field}.from", n_rows, problems,
                               series_ok=True)
            if v is None:
                continue
            if isinstance(v, np.ndarray):
                if not np.all(np.isfinite(v)):
                    problems.append(Problem(str(scenario.path), b.value.ref,
                                            "contains NaN or inf"))
                    continue
                self.series_inputs[b.dst_fmu].append((variable, len(series)))
                self.series_names.append(b.value.ref)
                series.append(v.astype(float))
            else:
                self.params[b.dst_fmu].append((variable, v))
        if problems:
            raise ValidationError(problems)
        self.series = np.stack(series, axis=1) if series else np.zeros((n_rows, 0))

    def simulate(self) -> RunResult:
        cosim, system, sc = self.cosim, self.cosim.system, self.scenario
        t0 = time.perf_counter()
        order = cosim.order
        slaves = {i: cosim.loaded[system.fmus[i].fmu].slave(i) for i in order}
        ifaces = {i: cosim.interfaces[system.fmus[i].fmu] for i in order}

        # Global value vector: every output of every instance, by "inst.var".
        out_names: list[str] = []
        out_ports: dict[str, dict[str, tuple[_Port, np.ndarray]]] = {}
        for inst in order:
            by_type: dict[str, list] = {"Real": [], "Integer": [], "Boolean": []}
            for v in ifaces[inst].variables.values():
                if v.causality == "output" and v.type in by_type:
                    by_type[v.type].append(v)
            out_ports[inst] = {}
            for typ, vs in by_type.items():
                if not vs:
                    continue
                slots = np.arange(len(out_names), len(out_names) + len(vs))
                out_names += [f"{inst}.{v.name}" for v in vs]
                port = _Port([v.value_reference for v in vs],
                             ctypes.c_double if typ == "Real" else ctypes.c_int)
                out_ports[inst][typ] = (port, slots)
        slot_of = {name: i for i, name in enumerate(out_names)}
        n_out = len(out_names)
        n_series = self.series.shape[1]
        vec = np.zeros(n_out + n_series)  # outputs, then the scenario inputs of this step

        # Input ports: each gathers its values from the vector (outputs or scenario slots).
        in_ports: dict[str, list[tuple[_Port, np.ndarray, str]]] = {}
        for inst in order:
            feeds: dict[str, list[tuple[int, int]]] = {"Real": [], "Integer": [], "Boolean": []}
            for c in system.connections:
                if c.dst_fmu == inst:
                    v = ifaces[inst].variables[c.dst_var]
                    feeds[v.type if v.type in feeds else "Real"].append(
                        (v.value_reference, slot_of[f"{c.src_fmu}.{c.src_var}"]))
            for v, col in self.series_inputs[inst]:
                feeds[v.type if v.type in feeds else "Real"].append(
                    (v.value_reference, n_out + col))
            in_ports[inst] = []
            for typ, pairs in feeds.items():
                if pairs:
                    port = _Port([p[0] for p in pairs],
                                 ctypes.c_double if typ == "Real" else ctypes.c_int)
                    in_ports[inst].append((port, np.array([p[1] for p in pairs]), typ))

        n = self.n_steps
        record = np.full((n + 1, n_out), np.nan)
        for name, i in slot_of.items():  # outputs' start values until first read
            inst, var = name.split(".", 1)
            start = ifaces[inst].variables[var].start
            try:
                vec[i] = float(start) if start is not None else 0.0
            except (TypeError, ValueError):
                vec[i] = 1.0 if str(start).lower() == "true" else 0.0
        status, message, steps = "ok", "", 0
        current = "initialisation"

        def exchange(k: int) -> None:
            """Communication point t_k: inputs then outputs, FMU by FMU in step order."""
            nonlocal current
            vec[n_out:] = self.series[k]
            for inst in order:
                current = inst
                self._set_inputs(slaves[inst], in_ports[inst], vec)
                self._get_outputs(slaves[inst], out_ports[inst], vec)
            self._check_nan(vec[:n_out], out_names, k * self.h)
            record[k] = vec[:n_out]

        try:
            for inst in order:
                current = inst
                s = slaves[inst]
                s.instantiate()
                s.fmu.setupExperiment(startTime=0.0, stopTime=n * self.h)
                self._set_params(s, self.params[inst])
            for inst in order:
                current = inst
                slaves[inst].fmu.enterInitializationMode()
            exchange(0)  # initial values (initialisation mode)
            for inst in order:
                current = inst
                slaves[inst].fmu.exitInitializationMode()
            exchange(0)
            for k in range(n):
                if _STOP:
                    raise _Interrupted(f"interrupted at t = {k * self.h:.2f} s")
                t_k = k * self.h
                for inst in order:  # Jacobi: every FMU steps from the values at t_k
                    current = inst
                    s = slaves[inst]
                    _check("fmi2DoStep", s.raw["fmi2DoStep"](s.fmu.component, t_k, self.h, 1))
                steps = k + 1
                exchange(k + 1)
        except _NanOutput as exc:
            status, message = "error", str(exc)
        except _Interrupted as exc:
            status, message = "interrupted", str(exc)
        except Exception as exc:  # noqa: BLE001 - FMU call failures of any kind end the run
            s = slaves.get(current)
            detail = s.last_error() if s else ""
            message = f"{current}: {_describe(exc)} at t = {steps * self.h:.2f} s"
            if detail:
                message += f": {detail}"
            status = "error"
        finally:
            for inst in order:
                problem = slaves[inst].release()
                if problem and status == "ok":
                    status, message = "error", problem
        log = [f"{inst}: [{_FMI_STATUS[min(st, 5)]}] {m.strip()}"
               for inst in order for st, m in slaves[inst].messages if m.strip()]
        rows = n + 1 if status == "ok" else steps + 1  # an error row may be partial
        t_s = np.arange(n + 1) * self.h
        outputs = {name: record[:rows, i].copy() for i, name in enumerate(out_names)}
        t_s = t_s[:rows]
        signals = self._signals(outputs, rows)
        signals["t_s"] = t_s
        return RunResult(sc.name, system.name, status, message, t_s, outputs, signals, log,
                         time.perf_counter() - t0, steps)

    # Helpers ------------------------------------------------------------------------------

    @staticmethod
    def _set_params(s: _Slave, params: list[tuple[object, object]]) -> None:
        for variable, value in params:
            vr = [variable.value_reference]
            if variable.type == "Real":
                s.fmu.setReal(vr, [float(value)])
            elif variable.type in ("Integer", "Enumeration"):
                s.fmu.setInteger(vr, [int(value)])
            elif variable.type == "Boolean":
                s.fmu.setBoolean(vr, [bool(value)])
            elif variable.type == "String":
                s.fmu.setString(vr, [str(value)])

    @staticmethod
    def _set_inputs(s: _Slave, ports, vec: np.ndarray) -> None:
        c, raw = s.fmu.component, s.raw
        for port, idx, typ in ports:
            if typ == "Real":
                port.np[:] = vec[idx]
                _check("fmi2SetReal", raw["fmi2SetReal"](c, port.vr, port.n, port.buf))
            elif typ == "Integer":
                port.np[:] = np.rint(vec[idx])
                _check("fmi2SetInteger", raw["fmi2SetInteger"](c, port.vr, port.n, port.buf))
            else:
                port.np[:] = vec[idx] > 0.5
                _check("fmi2SetBoolean", raw["fmi2SetBoolean"](c, port.vr, port.n, port.buf))

    @staticmethod
    def _get_outputs(s: _Slave, ports, vec: np.ndarray) -> None:
        c, raw = s.fmu.component, s.raw
        for typ, (port, slots) in ports.items():
            name = {"Real": "fmi2GetReal", "Integer": "fmi2GetInteger"}.get(typ, "fmi2GetBoolean")
            _check(name, raw[name](c, port.vr, port.n, port.buf))
            vec[slots] = port.np

    @staticmethod
    def _check_nan(values: np.ndarray, names: list[str], t: float) -> None:
        if np.isnan(values).any():
            bad = [names[i] for i in np.flatnonzero(np.isnan(values))]
            raise _NanOutput(f"NaN output {', '.join(bad[:5])} at t = {t:.2f} s")

    def run_in_process(self) -> RunResult:
        """The same loop with the cores called directly (see :func:`run_in_process`)."""
        return run_in_process(self)

    def _signals(self, outputs: dict[str, np.ndarray], rows: int) -> dict[str, np.ndarray]:
        """Canonical criteria signals; an FMU input resolves to whatever feeds it."""
        system = self.cosim.system
        feeders: dict[str, str] = {f"{c.dst_fmu}.{c.dst_var}": f"{c.src_fmu}.{c.src_var}"
                                   for c in system.connections}
        for b in system.inputs:
            key = f"{b.dst_fmu}.{b.dst_var}"
            feeders[key] = b.value.ref if b.value.is_ref else repr(float(b.value.literal))
        signals: dict[str, np.ndarray] = {}
        for name, src in system.signals.items():
            seen = 0
            while src in feeders and src not in outputs and seen < 10:
                src, seen = feeders[src], seen + 1
            if src in outputs:
                signals[name] = outputs[src]
            elif src.startswith("scenario."):
                try:
                    v = resolve_ref(self.scenario, src)
                except KeyError:
                    continue
                if isinstance(v, np.ndarray):
                    signals[name] = v[:rows].astype(float)
            else:
                try:
                    signals[name] = np.full(rows, float(src))
                except ValueError:
                    continue
        return signals


def _check(function: str, status: int) -> None:
    """Raise like fmpy for an Error/Fatal (or illegal) status of a direct FMI call."""
    if status > 1:
        from fmpy.fmi1 import FMICallException

        raise FMICallException(function=function, status=status)


class _NanOutput(Exception):
    pass


class _Interrupted(Exception):
    pass


def _describe(exc: Exception) -> str:
    return (str(exc).strip() or type(exc).__name__).rstrip(".")


def scenario_hash(scenario) -> str:
    """SHA-256 over the scenario's YAML file and its trajectory file."""
    h = hashlib.sha256()
    path = Path(scenario.path) if scenario.path else None
    if path and path.exists():
        h.update(path.read_bytes())
        traj = path.parent / scenario.trajectory_file
        if traj.exists():
            h.update(traj.read_bytes())
    else:  # in-memory scenario: hash its content
        h.update(repr(scenario.to_dict()).encode())
        h.update(scenario.trajectory.to_csv(index=False).encode())
    return h.hexdigest()



# --- in-process reference loop ------------------------------------------------------------
#
# The same closed loop without FMI: the cores (fmus/*/…_core.py, the very code inside the
# FMUs) are called directly, with the master's exchange/step semantics. Used by the
# benchmark (FMU overhead) and the parity tests (FMU loop == in-process loop). The glue of
# each adapter mirrors its FMU wrapper (fmus/<name>/<name>_fmu.py) line for line.


class _PlantCore:
    def __init__(self, params: dict):
        from fmus.plant import plant_core

        self.m = plant_core
        fields = plant_core.PlantParams.__dataclass_fields__
        pp = plant_core.PlantParams(**{k: float(v) for k, v in params.items() if k in fields})
        self.core = plant_core.Plant(pp, float(params.get("x0_m", 0.0)),
                                     float(params.get("v0_mps", 25.0)),
                                     float(params.get("a0_mps2", 0.0)))
        self.inputs = {"a_cmd_mps2": 0.0, "leader_x_m": 1.0e4, "leader_v_mps": 0.0,
                       "leader_length_m": 4.5, "leader_in_lane": False, "pv_x_m": 1.0e4,
                       "pv_v_mps": 0.0, "pv_length_m": 4.5, "pv_in_lane": False}
        self.inputs.update({k: v for k, v in params.items() if k in self.inputs})

    def _vehicles(self):
        i, V = self.inputs, self.m.Vehicle
        return tuple(V(i[f"{w}_x_m"], i[f"{w}_v_mps"], i[f"{w}_length_m"],
                       bool(i[f"{w}_in_lane"])) for w in ("leader", "pv"))

    def outputs(self) -> dict:
        c = self.core
        s = c.sense(*self._vehicles())
        return {"x_m": c.x_m, "v_mps": c.v_mps, "a_mps2": c.a_mps2, "gap_m": s.gap_m,
                "v_rel_mps": s.v_rel_mps, "ttc_s": s.ttc_s, "thw_s": s.thw_s,
                "has_target": s.has_target, "collision": c.collided or s.overlap,
                "pv_d_m": self.m.bumper_distance_m(c.x_m, c.params.length_m,
                                                   self.inputs["pv_x_m"],
                                                   self.inputs["pv_length_m"])}

    def do_step(self, _t: float, h: float) -> None:
        self.core.step(self.inputs["a_cmd_mps2"], h, *self._vehicles())


class _ControllerCore:
    N_REF = 30

    def __init__(self, params: dict):
        from fmus.controller import controller_core

        fields = controller_core.MpcParams.__dataclass_fields__
        values = {k: v for k, v in params.items() if k in fields}
        for k in ("horizon_steps", "max_iter"):
            if k in values:
                values[k] = int(values[k])
        self.core = controller_core.MpcController(controller_core.MpcParams(**values))
        self.use_ref = bool(params.get("use_ref", False))
        self.inputs = {"gap_m": 200.0, "v_rel_mps": 0.0, "v_mps": 25.0, "a_mps2": 0.0,
                       "has_target": False,
                       **{f"a_ref_{k}": 0.0 for k in range(1, self.N_REF + 1)}}
        self.inputs.update({k: v for k, v in params.items() if k in self.inputs})
        self.out = {"a_cmd_mps2": 0.0, "solver_status": 0, "solve_time_s": 0.0,
                    "fallback": False}
        p = self.core.params
        grid = p.ts_s * np.arange(1, self.core.n + 1)
        self.ref_times = 0.1 * np.arange(1, self.N_REF + 1)
        self.identity = bool(np.array_equal(np.round(grid, 12), np.round(self.ref_times, 12)))
        self.grid = grid

    def outputs(self) -> dict:
        return dict(self.out)

    def do_step(self, _t: float, h: float) -> None:
        i = self.inputs
        ref = None
        if self.use_ref:
            ref = np.array([i[f"a_ref_{k}"] for k in range(1, self.N_REF + 1)])
            if not self.identity:
                ref = np.interp(self.grid, self.ref_times, ref)
        r = self.core.step(i["gap_m"], i["v_rel_mps"], i["v_mps"], i["a_mps2"],
                           bool(i["has_target"]), ref, h)
        self.out = {"a_cmd_mps2": r.a_cmd_mps2, "solver_status": int(r.status),
                    "solve_time_s": r.solve_time_s, "fallback": bool(r.fallback)}


class _PredictorCore:
    N_PRED = 30
    INPUTS = ("x_sv_m", "v_sv_mps", "a_sv_mps2", "x_pv_m", "v_pv_mps", "d_m")

    def __init__(self, params: dict, resource_dir: Path):
        from fmus.predictor import predictor_core

        self.core = predictor_core.LstmPredictor.load(resource_dir)
        horizon = np.asarray(self.core.horizon_s, dtype=float)
        order = np.argsort(horizon)
        self.h_sorted, self.order = horizon[order], order
        self.grid = 0.1 * np.arange(1, self.N_PRED + 1)
        idx = [int(np.flatnonzero(np.isclose(horizon, t, atol=1e-9))[0])
               if np.any(np.isclose(horizon, t, atol=1e-9)) else -1 for t in self.grid]
        self.index = np.array(idx) if min(idx) >= 0 else None
        self.inputs = {n: 0.0 for n in self.INPUTS}
        self.inputs.update({k: v for k, v in params.items() if k in self.inputs})
        self.next = 0.0
        self.pred = np.zeros(self.N_PRED)

    def outputs(self) -> dict:
        out = {"a_pred_next": self.next}
        out.update({f"a_pred_{k}": float(self.pred[k - 1]) for k in range(1, self.N_PRED + 1)})
        return out

    def do_step(self, _t: float, _h: float) -> None:
        p = self.core.step(dict(self.inputs))
        self.next = float(p[0])
        self.pred = (p[self.index] if self.index is not None
                     else np.interp(self.grid, self.h_sorted, p[self.order]))


def run_in_process(binding: _Binding) -> RunResult:
    """The binding's closed loop with the cores called directly (no FMI), same schedule."""
    cosim, system, sc = binding.cosim, binding.cosim.system, binding.scenario
    t0 = time.perf_counter()
    cores = {}
    for inst in cosim.order:
        kind = system.fmus[inst].fmu
        params = {var.name: val for var, val in binding.params[inst]}
        if kind == "plant":
            cores[inst] = _PlantCore(params)
        elif kind == "controller":
            cores[inst] = _ControllerCore(params)
        elif kind == "predictor":
            res = cosim.loaded[kind].unzip_dir / "resources" / "lstm"  # the FMU's weights
            cores[inst] = _PredictorCore(params, res)
        else:
            raise InputError(f"no in-process core for FMU {kind!r}", file=str(system.path))
    scen_cols = {inst: [(var.name, col) for var, col in binding.series_inputs[inst]]
                 for inst in cores}
    feeds = {inst: [(c.dst_var, c.src_fmu, c.src_var) for c in system.connections
                    if c.dst_fmu == inst] for inst in cores}
    values: dict[str, dict] = {inst: core.outputs() for inst, core in cores.items()}
    n, h = binding.n_steps, binding.h
    records: list[dict[str, float]] = []

    def exchange(k: int) -> None:
        row = binding.series[k]
        for inst in cosim.order:
            core = cores[inst]
            for var, col in scen_cols[inst]:
                core.inputs[var] = float(row[col])
            for var, src, out in feeds[inst]:
                core.inputs[var] = values[src][out]
            values[inst] = core.outputs()
        records.append({f"{i}.{k}": float(v) for i in cosim.order for k, v in values[i].items()})

    exchange(0)
    for k in range(n):
        for inst in cosim.order:
            cores[inst].do_step(k * h, h)
        exchange(k + 1)
    names = list(records[0])
    outputs = {name: np.array([r[name] for r in records]) for name in names}
    t_s = np.arange(n + 1) * h
    signals = binding._signals(outputs, n + 1)
    signals["t_s"] = t_s
    return RunResult(sc.name, system.name, "ok", "", t_s, outputs, signals, [],
                     time.perf_counter() - t0, n)
