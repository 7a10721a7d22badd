"""The driver FMU's interface on the driver models: inputs -> step -> outputs (no FMI here).

One place for what turns the FMU's inputs into a step of the chosen model
(:class:`driver_core.CchdDriver` or :class:`driver_core.IdmDriver`) and its command and plan
on the 0.1 s grid back into outputs. The FMU wrapper (``driver_fmu.py``) and mil's
in-process reference loop (``mil/sim/reference.py``) both call it.
"""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np

if __package__:  # in the source tree (fmus.driver.driver_adapter): from the package
    from . import driver_core
else:  # a flat module inside the FMU, staged beside driver_core.py by fmus/build.py
    import driver_core

MODEL_CCHD, MODEL_IDM = 1, 2
#: Outputs a_plan_1..a_plan_K at t + k * PLAN_STEP_S (the MPC's reference grid).
N_PLAN = 30
PLAN_STEP_S = 0.1
PLAN_TIMES_S = PLAN_STEP_S * np.arange(1, N_PLAN + 1)
PLAN_NAMES = tuple(f"a_plan_{k}" for k in range(1, N_PLAN + 1))
#: Start values of the inputs (no target 200 m ahead, the PV 3 m outside the lane) and
#: of the outputs.
INPUT_START: dict[str, float | bool] = {
    "gap_m": 200.0, "v_rel_mps": 0.0, "v_mps": 25.0, "pv_v_mps": 0.0, "pv_intrusion_m": -3.0,
    "has_target": False}
OUTPUT_START: dict[str, float | bool] = {
    "a_cmd_mps2": 0.0, "risk_perceived": False, **dict.fromkeys(PLAN_NAMES, 0.0)}


class DriverAdapter:
    """One driver step of model 1 (CCHD) or 2 (IDM); ``cchd``: the CCHD's state to carry
    on (a fresh one if None)."""

    def __init__(self, model: int, v_desired_mps: float,
                 cchd: driver_core.CchdDriver | None = None):
        if int(model) not in (MODEL_CCHD, MODEL_IDM):
            raise ValueError(f"parameter model={model!r} must be 1 (CCHD) or 2 (IDM)")
        self.model = int(model)
        self.cchd = cchd if cchd is not None else driver_core.CchdDriver()
        self.idm = driver_core.IdmDriver(v_desired_mps=float(v_desired_mps))

    def step(self, inputs: Mapping[str, object], step_size_s: float) -> dict:
        """The outputs after one ``doStep`` from ``inputs`` (by name)."""
        if self.model == MODEL_CCHD:
            c = self.cchd
            c.observe(inputs["pv_intrusion_m"])
            closing = inputs["v_mps"] > inputs["pv_v_mps"]
            cmd, plan = c.command(closing), c.plan(PLAN_TIMES_S, closing)
            risk = c.risk_at_s is not None
            c.advance(step_size_s)
        else:
            args = (inputs["gap_m"], inputs["v_rel_mps"], inputs["v_mps"],
                    bool(inputs["has_target"]))
            cmd, plan, risk = self.idm.accel(*args), self.idm.plan(PLAN_TIMES_S, *args), False
        return {"a_cmd_mps2": cmd, "risk_perceived": risk,
                **{name: float(plan[k]) for k, name in enumerate(PLAN_NAMES)}}
