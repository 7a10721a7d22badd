"""The master's stepping loop in C (``stepper.c``), compiled once per machine and loaded
through ctypes; the same calls in the same order as :class:`mil.sim.exchange.PythonLoop`,
so the results are the same bit for bit, at ~1 µs of master time per step instead of ~35.

The library is compiled with the C compiler the native FMUs use (``$CC``, else cc/gcc) into
``$MIL_CACHE_DIR/master`` (default ``~/.cache/mil/master``), keyed by the source's hash.
Without a compiler, or with ``MIL_MASTER_LOOP=python``, the master runs the Python loop.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import platform
import subprocess
import tempfile
from pathlib import Path

import numpy as np
from fmpy.fmi1 import FMICallException

from mil.sim.exchange import LoopState, check_nan
from mil.user_cache import cache_root

SOURCE = Path(__file__).with_name("stepper.c")
TYPES = ("Real", "Integer", "Boolean")  # stepper.c's REAL, INTEGER, BOOLEAN
#: stepper.c's CALL_* codes
CALLS = ["fmi2DoStep", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
         "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean"]
_OK, _COLLISION, _FMI_ERROR, _NAN = range(4)


class _CPort(ctypes.Structure):
    _fields_ = [("n", ctypes.c_size_t), ("vr", ctypes.c_void_p), ("slot", ctypes.c_void_p),
                ("buf", ctypes.c_void_p)]


class _CSlave(ctypes.Structure):
    _fields_ = [("component", ctypes.c_void_p), ("set", ctypes.c_void_p * 3),
                ("get", ctypes.c_void_p * 3), ("do_step", ctypes.c_void_p),
                ("inputs", _CPort * 3), ("outputs", _CPort * 3)]


class _CLoop(ctypes.Structure):
    _fields_ = [("slaves", ctypes.POINTER(_CSlave)), ("n_slaves", ctypes.c_int),
                ("vec", ctypes.c_void_p), ("n_out", ctypes.c_longlong),
                ("n_series", ctypes.c_longlong), ("series", ctypes.c_void_p),
                ("record", ctypes.c_void_p), ("contact_slot", ctypes.c_longlong),
                ("h", ctypes.c_double), ("fail_slave", ctypes.c_int),
                ("fail_call", ctypes.c_int), ("fail_status", ctypes.c_int),
                ("steps", ctypes.c_longlong)]


_LIBRARY: ctypes.CDLL | None | bool = False  # False: not looked for yet


def library() -> ctypes.CDLL | None:
    """The compiled loop (compiled on first use), None where the Python loop runs."""
    global _LIBRARY
    if _LIBRARY is False:
        _LIBRARY = None if os.environ.get("MIL_MASTER_LOOP", "").lower() == "python" \
            else _load()
    return _LIBRARY


def reset() -> None:
    """Look for the library again at the next run (after changing ``MIL_MASTER_LOOP``)."""
    global _LIBRARY
    _LIBRARY = False


def _load() -> ctypes.CDLL | None:
    from fmus.native.build import find_compiler

    try:
        cc = find_compiler()
    except FileNotFoundError:
        return None
    name = library_name(cc)
    # the user's cache, else (not writable, or a library that does not load) a folder of
    # this process's own
    for folder in (cache_root() / "master", None):
        target = _compiled(cc, folder, name)
        try:
            lib = ctypes.CDLL(str(target)) if target else None
        except OSError:
            lib = None
        if lib is not None:
            break
    else:
        return None
    for fn in (lib.mil_exchange, lib.mil_advance):
        fn.restype = ctypes.c_int
    lib.mil_exchange.argtypes = [ctypes.POINTER(_CLoop), ctypes.c_longlong]
    lib.mil_advance.argtypes = [ctypes.POINTER(_CLoop), ctypes.c_longlong, ctypes.c_longlong]
    return lib


def library_name(cc: str) -> str:
    """The compiled loop's file name: the source, the compiler and the platform hashed (a
    home folder may be shared by machines of other architectures)."""
    key = SOURCE.read_bytes() + f"{cc}|{platform.machine()}|{platform.system()}".encode()
    return f"stepper-{hashlib.sha256(key).hexdigest()[:16]}.so"


def _compiled(cc: str, folder: Path | None, name: str) -> Path | None:
    """``folder/name``, compiled now unless it is there already; None when that fails."""
    tmp = None
    try:
        folder = folder or Path(tempfile.mkdtemp(prefix="mil-master-"))
        target = folder / name
        if target.is_file():
            return target
        folder.mkdir(parents=True, exist_ok=True)
        # compiled beside the target and renamed: workers may compile at the same time
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".so")
        os.close(fd)
        subprocess.run([cc, "-O2", "-std=c99", "-fPIC", "-shared", "-o", tmp, str(SOURCE),
                        "-lm"], check=True, capture_output=True, timeout=120)
        os.replace(tmp, target)
        return target
    except (OSError, subprocess.SubprocessError):
        if tmp:
            Path(tmp).unlink(missing_ok=True)
        return None


def _address(fn) -> int:
    return ctypes.cast(fn, ctypes.c_void_p).value


class CLoop(LoopState):
    """:class:`mil.sim.exchange.PythonLoop`'s interface over ``stepper.c``."""

    chunk = 50  # 2 s of a 25 Hz scenario between two looks at Ctrl-C

    def __init__(self, lib: ctypes.CDLL, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._lib = lib
        self._keep: list = []  # the slot arrays the C structs point into
        slaves = (_CSlave * len(self.order))()
        for i, inst in enumerate(self.order):
            self._fill_slave(slaves[i], inst)
        self._series = np.ascontiguousarray(self.series, dtype=np.float64)
        loop = _CLoop(slaves=slaves, n_slaves=len(self.order), n_out=self.n_out,
                      n_series=self._series.shape[1], h=self.h,
                      contact_slot=-1 if self.contact_slot is None else self.contact_slot)
        # float64, C-contiguous (the master allocates vec and record so)
        for name, array in (("vec", self.vec), ("series", self._series),
                            ("record", self.record)):
            setattr(loop, name, array.ctypes.data)
        self._slaves, self._loop = slaves, loop

    def _fill_slave(self, c: _CSlave, inst: str) -> None:
        s = self.slaves[inst]
        c.do_step = _address(s.raw["fmi2DoStep"])
        for t, typ in enumerate(TYPES):
            c.set[t] = _address(s.raw[f"fmi2Set{typ}"])
            c.get[t] = _address(s.raw[f"fmi2Get{typ}"])
        for port, slots, typ in self.in_ports[inst]:
            self._fill_port(c.inputs[TYPES.index(typ)], port, slots)
        for typ, (port, slots) in self.out_ports[inst].items():
            self._fill_port(c.outputs[TYPES.index(typ)], port, slots)

    def _fill_port(self, c: _CPort, port, slots: np.ndarray) -> None:
        slots = np.ascontiguousarray(slots, dtype=np.int64)
        self._keep.append(slots)  # the ports themselves live in in_ports / out_ports
        c.n, c.vr, c.slot = port.n, ctypes.addressof(port.vr), slots.ctypes.data
        c.buf = ctypes.addressof(port.buf)

    def exchange(self, k: int) -> None:
        # the instances exist now (the master instantiates them after building the loop)
        for i, inst in enumerate(self.order):
            self._slaves[i].component = self.slaves[inst].fmu.component
        self._loop.steps = self.steps
        self._check(self._lib.mil_exchange(ctypes.byref(self._loop), k), k)

    def advance(self, k0: int, k1: int) -> bool:
        self._loop.steps = self.steps
        rc = self._lib.mil_advance(ctypes.byref(self._loop), k0, k1)
        self.steps = int(self._loop.steps)
        return self._check(rc, self.steps)

    def _check(self, rc: int, k: int) -> bool:
        """Raise for a failed call or a NaN output like the Python loop; True at a collision."""
        if rc == _FMI_ERROR:
            self.current = self.order[self._loop.fail_slave]
            raise FMICallException(function=CALLS[self._loop.fail_call],
                                   status=self._loop.fail_status)
        if rc == _NAN:
            check_nan(self.vec[: self.n_out], self.out_names, k * self.h)
        return rc == _COLLISION
