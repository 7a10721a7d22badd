"""Drive an FMU step by step through fmpy, by variable name, capturing its log."""
from __future__ import annotations

import shutil
from pathlib import Path

from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)


def make_callbacks(log: list) -> fmi2CallbackFunctions:
    """FMI callbacks that append (status, message) of every log call to ``log``."""

    def on_log(env, name, status, category, message):
        log.append((int(status), message.decode("utf-8", "replace")))

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(on_log)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    # No fmpy.logging.addLoggerProxy here: it keeps one global slot, so several instances
    # would all log into the last list. The message arrives unformatted, which is what
    # pythonfmu passes anyway (its messages are not printf format strings).
    return cb


class FmuRunner:
    """One instance of an FMU; values get and set by name, log messages kept in ``log``."""

    def __init__(self, fmu_path: Path | str, instance_name: str = "inst", unzip_dir=None):
        self.md = read_model_description(str(fmu_path))
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.unzip_dir = extract(str(fmu_path), unzipdir=unzip_dir)
        self.log: list[tuple[int, str]] = []

        cb = make_callbacks(self.log)
        self._callbacks = cb
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip_dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=instance_name)
        self.fmu.instantiate(callbacks=cb, loggingOn=True)
        self.time = 0.0
        self._freed = False

    def initialize(self, start_time: float = 0.0, **parameters) -> FmuRunner:
        self.fmu.setupExperiment(startTime=start_time)
        self.fmu.enterInitializationMode()
        self.set(**parameters)
        self.fmu.exitInitializationMode()
        self.time = start_time
        return self

    def set(self, **values) -> None:
        for name, value in values.items():
            v = self.variables[name]
            if v.type == "Real":
                self.fmu.setReal([v.valueReference], [float(value)])
            elif v.type == "Integer":
                self.fmu.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            else:
                raise TypeError(f"{name}: unsupported type {v.type}")

    def get(self, *names: str) -> dict:
        out = {}
        for name in names:
            v = self.variables[name]
            getter = {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger,
                      "Boolean": self.fmu.getBoolean}[v.type]
            out[name] = getter([v.valueReference])[0]
        return out

    def step(self, step_size: float) -> None:
        self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=step_size)
        self.time += step_size

    def names(self, causality: str) -> list[str]:
        return [v.name for v in self.md.modelVariables if v.causality == causality]

    def close(self, terminate: bool = True) -> None:
        if self._freed:
            return
        if terminate:
            self.fmu.terminate()
        self.fmu.freeInstance()
        self._freed = True
        shutil.rmtree(self.unzip_dir, ignore_errors=True)
