"""The master's value exchange: ports, the value vector, and the stepping loop in Python.

Every output of every instance has a slot in one value vector, followed by the scenario
inputs of the current step; an input port gathers its values from the slots that feed it.
:class:`PythonLoop` is the reference implementation of the per-step loop;
:mod:`mil.sim.stepper` runs the same loop, call for call, in C.
"""
from __future__ import annotations

import ctypes
from collections.abc import Mapping

import numpy as np

from mil.sim.fmu_cache import _Slave, check_status
from mil.sim.wiring import FmuInterface


class Port:
    """Value references of one FMU instance, grouped by type, with reusable buffers."""

    def __init__(self, vrs: list[int], ctype):
        self.n = len(vrs)
        self.vr = (ctypes.c_uint * max(self.n, 1))(*vrs)
        self.buf = (ctype * max(self.n, 1))()
        self.np = np.ctypeslib.as_array(self.buf)[: self.n]
        self.dst = self.buf  # where fmi2GetReal writes: see write_into

    def write_into(self, vec: np.ndarray, first: int) -> None:
        """Let output reads land directly in ``vec[first:first + n]`` (no copy per step)."""
        self.dst = (ctypes.c_double * self.n).from_buffer(vec, first * vec.itemsize)


#: per instance, its input ports: (port, slots it gathers from, FMI type)
InPorts = dict[str, list[tuple[Port, np.ndarray, str]]]
#: per instance, its output ports by FMI type: (port, slots they fill)
OutPorts = dict[str, dict[str, tuple[Port, np.ndarray]]]


class NanOutput(Exception):
    pass


def output_ports(order: list[str], ifaces: Mapping[str, FmuInterface]
                 ) -> tuple[list[str], OutPorts]:
    """Every output of every instance as "inst.var" (its slot in the value vector is its
    index), and per instance its output ports by type with their slots."""
    out_names: list[str] = []
    out_ports: OutPorts = {}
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
            port = Port([v.value_reference for v in vs],
                        ctypes.c_double if typ == "Real" else ctypes.c_int)
            out_ports[inst][typ] = (port, slots)
    return out_names, out_ports


def start_values(out_names: list[str], ifaces: Mapping[str, FmuInterface]) -> np.ndarray:
    """The outputs' start values from the model descriptions (booleans as 0/1)."""
    values = np.zeros(len(out_names))
    for i, name in enumerate(out_names):
        inst, var = name.split(".", 1)
        start = ifaces[inst].variables[var].start
        try:
            values[i] = float(start) if start is not None else 0.0
        except (TypeError, ValueError):
            values[i] = 1.0 if str(start).lower() == "true" else 0.0
    return values


def check_nan(values: np.ndarray, names: list[str], t: float) -> None:
    if np.isnan(values).any():
        bad = [names[i] for i in np.flatnonzero(np.isnan(values))]
        raise NanOutput(f"NaN output {', '.join(bad[:5])} at t = {t:.2f} s")


class LoopState:
    """What every stepping loop shares: the instances in step order, the value vector, the
    recorded rows; ``current`` is the instance being called (for an error message) and
    ``steps`` the communication steps completed."""

    chunk = 1  # steps per advance() call: the master checks for Ctrl-C in between

    def __init__(self, order: list[str], slaves: Mapping[str, _Slave], in_ports: InPorts,
                 out_ports: OutPorts, out_names: list[str], vec: np.ndarray,
                 series: np.ndarray, record: np.ndarray, contact_slot: int | None, h: float):
        self.order, self.slaves = order, slaves
        self.in_ports, self.out_ports, self.out_names = in_ports, out_ports, out_names
        self.vec, self.series, self.record = vec, series, record
        self.n_out = len(out_names)
        self.contact_slot, self.h = contact_slot, h
        self.current = "initialisation"
        self.steps = 0


class PythonLoop(LoopState):
    """The stepping loop in Python: the reference for :mod:`mil.sim.stepper`."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        for ports in self.out_ports.values():  # Real outputs land in their slots
            if "Real" in ports:
                ports["Real"][0].write_into(self.vec, int(ports["Real"][1][0]))

    def exchange(self, k: int) -> None:
        """Communication point t_k: inputs then outputs, FMU by FMU in step order."""
        vec, n_out = self.vec, self.n_out
        vec[n_out:] = self.series[k]
        for inst in self.order:
            self.current = inst
            _set_inputs(self.slaves[inst], self.in_ports[inst], vec)
            _get_outputs(self.slaves[inst], self.out_ports[inst], vec)
        check_nan(vec[:n_out], self.out_names, k * self.h)
        self.record[k] = vec[:n_out]

    def advance(self, k0: int, k1: int) -> bool:
        """Steps k0 .. k1 - 1 (Jacobi: every FMU steps from the values at t_k), each followed
        by the exchange at t_(k+1); True at the collision signal (the run ends there)."""
        h, slot = self.h, self.contact_slot
        for k in range(k0, k1):
            t_k = k * h
            for inst in self.order:
                self.current = inst
                s = self.slaves[inst]
                check_status("fmi2DoStep", s.raw["fmi2DoStep"](s.fmu.component, t_k, h, 1))
            self.steps = k + 1
            self.exchange(k + 1)
            if slot is not None and self.vec[slot] > 0.5:
                return True
        return False


def _set_inputs(s: _Slave, ports, vec: np.ndarray) -> None:
    c, raw = s.fmu.component, s.raw
    for port, idx, typ in ports:
        if typ == "Real":
            np.take(vec, idx, out=port.np)
            check_status("fmi2SetReal", raw["fmi2SetReal"](c, port.vr, port.n, port.buf))
        elif typ == "Integer":
            port.np[:] = np.rint(vec[idx])
            check_status("fmi2SetInteger", raw["fmi2SetInteger"](c, port.vr, port.n, port.buf))
        else:
            port.np[:] = vec[idx] > 0.5
            check_status("fmi2SetBoolean", raw["fmi2SetBoolean"](c, port.vr, port.n, port.buf))


def _get_outputs(s: _Slave, ports, vec: np.ndarray) -> None:
    c, raw = s.fmu.component, s.raw
    for typ, (port, slots) in ports.items():
        if typ == "Real":  # straight into the value vector (Port.write_into)
            check_status("fmi2GetReal", raw["fmi2GetReal"](c, port.vr, port.n, port.dst))
            continue
        name = "fmi2GetInteger" if typ == "Integer" else "fmi2GetBoolean"
        check_status(name, raw[name](c, port.vr, port.n, port.buf))
        vec[slots] = port.np
