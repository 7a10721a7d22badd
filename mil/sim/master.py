"""Co-simulation master: runs one scenario through the FMUs of a system with fmpy.

Algorithm (fixed communication step h = the scenario's ``step_size_s``): a Jacobi
co-simulation whose communication points resolve direct feedthrough in dependency order.

1. Every FMU instance is instantiated, given its parameters (and constant inputs) and
   ``setupExperiment(0, duration)``; ``enterInitializationMode``; values are exchanged at
   t = 0 (below); ``exitInitializationMode``.
2. At each communication point t_k the master *exchanges*: FMU by FMU in the order of
   :func:`mil.sim.wiring.step_order`, it sets the inputs (scenario columns at t_k; connected
   outputs as last read) and reads all outputs. An output with direct feedthrough (the
   plant's gap depends on the replayed vehicles' positions) is thus consistent with the
   inputs at t_k; outputs computed in ``doStep`` (the controller's command, the predictor's
   prediction) are those of the step that ended at t_k — one communication step of
   latency, like an ECU cycle. Every output is recorded at t_k.
3. Every FMU does ``doStep(t_k, h)`` from those inputs; k += 1; back to 2 until t_N, or
   until the system's ``collision`` signal is set (a collision ends the run).
4. Every instance is terminated and freed, also after an error.

An FMU call returning Error/Fatal, or a NaN output, ends the run with status ``error`` and
the FMU's own log message (captured through the FMI logger callback). The same inputs give
bit-identical outputs: no randomness, no wall-clock dependency, fixed order.

Steps 2 and 3 run in C where a C compiler is at hand (:mod:`mil.sim.stepper`: the same
calls in the same order as the Python loop of :mod:`mil.sim.exchange`, so the same results
bit for bit, at ~1 µs of master time per step instead of ~35 µs).

FMUs are extracted once per process (content-hash keyed) and their shared libraries stay
loaded; after a run that ended well the instances are kept and ``fmi2Reset`` for the next
run (same state as a fresh ``fmi2Instantiate``, without reloading resources); after an error
they are freed and the next run instantiates anew.
"""
from __future__ import annotations

import ctypes
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mil.errors import InputError, Problem, ValidationError
from mil.scenario.model import derived_series, is_derived
from mil.sim import stepper, traffic
from mil.sim.exchange import (
    InPorts,
    LoopState,
    NanOutput,
    Port,
    PythonLoop,
    output_ports,
    start_values,
)
from mil.sim.fmu_cache import FMI_STATUS, _LoadedFmu, _Slave, file_sha256, load_fmu
from mil.sim.system import System, Value
from mil.sim.wiring import FmuInterface, check_wiring, step_order

_LIVE = object()  # resolve_ref's answer for a column the live traffic fills
#: An OpenSCENARIO run whose StopTrigger has no time and did not fire: cut at the cap
#: (mil.scenario.openscenario.MAX_DURATION_S); the run's warning says so.
STORYBOARD_CUT = "storyboard cut: no StopTrigger fired within"
_STOP = False  # set by Ctrl-C (mil.sim.pool): the run in progress ends as "interrupted"


def request_stop() -> None:
    """Ask the run in progress to stop at its next step (status interrupted)."""
    global _STOP
    _STOP = True


def clear_stop() -> None:
    """Forget a stop request (before the next run)."""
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
    #: an OpenSCENARIO run's live scenario columns (mil.sim.traffic.COLUMNS), else None
    traffic: dict[str, np.ndarray] | None = None


# --- binding a system to a scenario -----------------------------------------------------


def resolve_ref(scenario, ref: str):
    """``scenario.<column>`` → numpy array; ``scenario.a.b`` → the scalar (None if absent)."""
    if getattr(scenario, "new_traffic", None) is not None and ref in traffic.REFS:
        return _LIVE  # filled step by step from the storyboard (mil.sim.traffic)
    parts = ref.split(".")[1:]
    traj = scenario.trajectory
    if len(parts) == 1 and parts[0] in traj.columns:
        return traj[parts[0]].to_numpy(dtype=float)
    if len(parts) == 1 and is_derived(parts[0]):
        return derived_series(scenario, parts[0])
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
    if v is _LIVE:
        return np.zeros(n_rows) if series_ok else _live_parameter(value, scenario, system,
                                                                  fld, problems)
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


def _live_parameter(value: Value, scenario, system: System, fld: str,
                    problems: list[Problem]):
    problems.append(Problem(str(system.path), fld,
                            f"{value.ref} changes during an OpenSCENARIO run "
                            f"({scenario.name!r}): a parameter needs a constant",
                            "bind it as an input"))
    return None


# --- the master ---------------------------------------------------------------------------


class CoSimulation:
    """A system bound to its built FMUs; :meth:`run` simulates one scenario.

    ``fmu_paths``: FMU name (as in the system's ``fmus.<inst>.fmu``) → path of the built
    ``.fmu`` (what :func:`fmus.build.build_all` returns). ``interfaces``: the FMUs'
    interfaces the system's wiring was already checked against (``mil run`` checks once, in
    the parent, and ships them with each job); without them the model descriptions are read
    from the archives and the wiring is checked here.
    """

    def __init__(self, system: System, fmu_paths: Mapping[str, str | Path],
                 interfaces: Mapping[str, FmuInterface] | None = None):
        self.system = system
        missing = sorted({s.fmu for s in system.fmus.values()} - set(fmu_paths))
        if missing:
            raise InputError(f"no built FMU for {', '.join(missing)}", file=str(system.path))
        self.fmu_paths = {spec.fmu: Path(fmu_paths[spec.fmu]) for spec in system.fmus.values()}
        if interfaces is None:
            # Extracting and loading the shared libraries waits for the first run (worker
            # processes, not the parent).
            interfaces = {n: FmuInterface.read(n, p) for n, p in self.fmu_paths.items()}
            problems = check_wiring(system, interfaces)
            if problems:
                raise ValidationError(problems)
        self.interfaces = {n: interfaces[n] for n in self.fmu_paths}
        self.order = step_order(system, self.interfaces)
        self._loaded: dict[str, _LoadedFmu] | None = None

    @property
    def loaded(self) -> dict[str, _LoadedFmu]:
        """The FMUs extracted and loaded in this process (on first use)."""
        if self._loaded is None:
            self._loaded = {n: load_fmu(n, p) for n, p in self.fmu_paths.items()}
        return self._loaded

    def fmu_hashes(self) -> dict[str, str]:
        """FMU name -> SHA-256 of its file."""
        return {n: file_sha256(p) for n, p in self.fmu_paths.items()}

    # Binding ------------------------------------------------------------------------------

    def bind(self, scenario) -> _Binding:
        """Resolve every scenario reference; raises ValidationError (system file, field)."""
        return _Binding(self, scenario)

    def run(self, scenario, binding: _Binding | None = None) -> RunResult:
        """Simulate one scenario (bound now unless ``binding`` is given)."""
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
        # OpenSCENARIO: (series column, traffic column) of every input the storyboard feeds
        self.live = getattr(scenario, "new_traffic", None) is not None
        self.live_refs = traffic.REFS if self.live else {}
        self.live_cols: list[tuple[int, int]] = []
        self.series_inputs: dict[str, list[tuple[object, int]]] = {i: [] for i in system.fmus}
        for b in system.inputs:
            variable = cosim.interfaces[system.fmus[b.dst_fmu].fmu].variables[b.dst_var]
            v = _resolve_value(b.value, scenario, system, f"{b.field}.from", n_rows, problems,
                               series_ok=True)
            if v is None:
                continue
            if b.value.is_ref and b.value.ref in self.live_refs:
                self.live_cols.append((len(series), traffic.COLUMNS.index(
                    traffic.REFS[b.value.ref])))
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
        # C-contiguous float64: the C loop reads this very array (the live traffic writes it)
        self.series = np.ascontiguousarray(np.stack(series, axis=1) if series
                                           else np.zeros((n_rows, 0)), dtype=np.float64)
        if self.live:
            self._ego_slots_ok(problems)
            if problems:
                raise ValidationError(problems)

    def _ego_slots_ok(self, problems: list[Problem]) -> None:
        """The live traffic reads the ego's state from the plant's outputs."""
        system = self.cosim.system
        for sig in ("x_m", "v_mps", "a_mps2"):
            src = system.signals.get(sig, "")
            inst, _, var = src.partition(".")
            if inst not in system.fmus or var not in self.cosim.interfaces[
                    system.fmus[inst].fmu].variables:
                problems.append(Problem(str(system.path), f"signals.{sig}",
                                        "an OpenSCENARIO run needs the ego's position, speed "
                                        "and acceleration from the system",
                                        "plant.x_m, plant.v_mps, plant.a_mps2"))

    def simulate(self) -> RunResult:
        """Run the bound scenario through the FMUs (algorithm: the module docstring)."""
        cosim, system, sc = self.cosim, self.cosim.system, self.scenario
        t0 = time.perf_counter()
        order = cosim.order
        slaves = {i: cosim.loaded[system.fmus[i].fmu].slave(i) for i in order}
        ifaces = {i: cosim.interfaces[system.fmus[i].fmu] for i in order}
        out_names, out_ports = output_ports(order, ifaces)
        n_out = len(out_names)
        slot_of = {name: i for i, name in enumerate(out_names)}
        in_ports = self._input_ports(order, ifaces, slot_of)
        # a collision ends the run: nothing after the contact is simulated or judged
        contact_slot = slot_of.get(system.signals.get("collision", ""))
        # the value vector: every output of every instance, then this step's scenario inputs
        vec = np.zeros(n_out + self.series.shape[1])
        vec[:n_out] = start_values(out_names, ifaces)  # until first read
        n = self.n_steps
        record = np.full((n + 1, n_out), np.nan)
        lib = stepper.library()
        world = self._start_traffic(slot_of) if self.live else None
        args = (order, slaves, in_ports, out_ports, out_names, vec, self.series, record,
                contact_slot, self.h)
        loop = stepper.CLoop(lib, *args) if lib else PythonLoop(*args)
        status, message, steps = self._run_loop(loop, world)
        log = [f"{inst}: [{FMI_STATUS[min(st, 5)]}] {m.strip()}"
               for inst in order for st, m in slaves[inst].messages if m.strip()]
        rows = steps + 1  # an error row may be partial; a collision ends the run early
        t_s = np.arange(n + 1) * self.h
        outputs = {name: record[:rows, i].copy() for i, name in enumerate(out_names)}
        t_s = t_s[:rows]
        live = world[0].columns(rows) if world else None
        signals = self._signals(outputs, rows, live)
        signals["t_s"] = t_s
        if world:
            outputs.update(world[0].entity_outputs(rows))
        return RunResult(sc.name, system.name, status, message, t_s, outputs, signals, log,
                         time.perf_counter() - t0, steps, live)

    def _start_traffic(self, slot_of: Mapping[str, int]):
        """A fresh storyboard world, its t = 0 row in the scenario matrix; (world, the
        value-vector slots of the ego's x, v, a, the series/traffic column pairs)."""
        world = self.scenario.new_traffic(self.n_steps)
        sig = self.cosim.system.signals
        ego_slots = [slot_of[sig[n]] for n in ("x_m", "v_mps", "a_mps2")]
        first = self.series[0]
        for c, i in self.live_cols:
            first[c] = world.row[i]
        return world, ego_slots, self.live_cols

    def _run_loop(self, loop: LoopState, world=None) -> tuple[str, str, int]:
        """Initialise, then step and exchange to the end or to a collision; (status, message,
        steps done). Every instance is released, also after an error. ``world``: an
        OpenSCENARIO run's traffic, stepped before each step (it fills the next row of the
        scenario inputs from the ego's state now, like an FMU of the Jacobi step)."""
        order, slaves = loop.order, loop.slaves
        n, k = self.n_steps, 0
        status, message = "ok", ""
        try:
            for inst in order:
                loop.current = inst
                s = slaves[inst]
                s.instantiate()
                s.fmu.setupExperiment(startTime=0.0, stopTime=n * self.h)
                self._set_params(s, self.params[inst])
            for inst in order:
                loop.current = inst
                slaves[inst].fmu.enterInitializationMode()
            loop.exchange(0)  # initial values (initialisation mode)
            for inst in order:
                loop.current = inst
                slaves[inst].fmu.exitInitializationMode()
            loop.exchange(0)
            while k < n:
                if _STOP:
                    raise _Interrupted(f"interrupted at t = {k * self.h:.2f} s")
                if world is not None:
                    if self._step_traffic(world, loop.vec, k):
                        message = f"the storyboard stopped at t = {k * self.h:.2f} s"
                        break
                    if loop.advance(k, k + 1):
                        message = (f"the run ends at the collision at t = "
                                   f"{loop.steps * self.h:.2f} s")
                        break
                    k = loop.steps
                    continue
                if loop.advance(k, min(n, k + loop.chunk)):
                    message = f"the run ends at the collision at t = {loop.steps * self.h:.2f} s"
                    break
                k = loop.steps
            else:
                if world is not None and getattr(self.scenario, "duration_capped", False):
                    message = f"{STORYBOARD_CUT} {n * self.h:.0f} s"
        except NanOutput as exc:
            status, message = "error", str(exc)
        except _Interrupted as exc:
            status, message = "interrupted", str(exc)
        except Exception as exc:  # noqa: BLE001 - FMU call failures of any kind end the run
            s = slaves.get(loop.current)
            detail = s.last_error() if s else ""
            message = f"{loop.current}: {_describe(exc)} at t = {loop.steps * self.h:.2f} s"
            if detail:
                message += f": {detail}"
            status = "error"
        finally:
            for inst in order:  # a run that ended well keeps its instances warm
                problem = slaves[inst].release(keep=status == "ok")
                if problem and status == "ok":
                    status, message = "error", problem
        return status, message, loop.steps

    def _step_traffic(self, world, vec: np.ndarray, k: int) -> bool:
        """The storyboard at t_k from the ego's state in the value vector, its world at
        t_(k+1) into the scenario matrix; True when its StopTrigger has fired."""
        traffic_, (sx, sv, sa), cols = world
        if traffic_.done:
            return True
        row = traffic_.step(vec.item(sx), vec.item(sv), vec.item(sa))
        series = self.series[k + 1]
        for c, i in cols:  # a handful: cheaper than numpy's fancy indexing
            series[c] = row[i]
        return False

    def _input_ports(self, order: list[str], ifaces: Mapping[str, FmuInterface],
                     slot_of: Mapping[str, int]) -> InPorts:
        """Per instance, its input ports by type; each gathers its values from the value
        vector (connected outputs, or the scenario slots after the outputs)."""
        system, n_out = self.cosim.system, len(slot_of)
        in_ports: InPorts = {}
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
                    port = Port([p[0] for p in pairs],
                                 ctypes.c_double if typ == "Real" else ctypes.c_int)
                    in_ports[inst].append((port, np.array([p[1] for p in pairs]), typ))
        return in_ports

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

    def _signals(self, outputs: dict[str, np.ndarray], rows: int,
                 live: Mapping[str, np.ndarray] | None = None) -> dict[str, np.ndarray]:
        """Canonical criteria signals; an FMU input resolves to whatever feeds it (an
        OpenSCENARIO run's live columns: ``live``)."""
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
            elif live is not None and src in traffic.REFS:
                signals[name] = live[traffic.REFS[src]]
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


class _Interrupted(Exception):
    pass


def _describe(exc: Exception) -> str:
    return (str(exc).strip() or type(exc).__name__).rstrip(".")
