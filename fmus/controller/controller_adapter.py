"""The controller FMU's interface on the MPC core: inputs -> step -> outputs (no FMI here).

One place for what turns the FMU's variables into a call of
:meth:`controller_core.MpcController.step` and its result back into outputs, including
the interpolation of the reference inputs ``a_ref_1..a_ref_30`` (the predictor's 0.1 s grid)
onto the MPC's own grid. The FMU wrapper (``controller_fmu.py``) and mil's in-process
reference loop (``mil/sim/reference.py``) both call it, so the two cannot drift apart.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

if __package__:  # in the source tree (fmus.controller.controller_adapter): from the package
    from . import controller_core
else:  # a flat module inside the FMU, staged beside controller_core.py by fmus/build.py
    import controller_core

#: Reference inputs a_ref_1..a_ref_K at t + k * REF_STEP_S (the predictor's MPC grid).
N_REF = 30
REF_STEP_S = 0.1
REF_TIMES_S = REF_STEP_S * np.arange(1, N_REF + 1)
REF_NAMES = tuple(f"a_ref_{k}" for k in range(1, N_REF + 1))
#: Start values of the inputs (no target 200 m ahead, 25 m/s) and of the outputs.
INPUT_START: dict[str, float | bool] = {
    "gap_m": 200.0, "v_rel_mps": 0.0, "v_mps": 25.0, "a_mps2": 0.0, "has_target": False,
    **{name: 0.0 for name in REF_NAMES}}
OUTPUT_START: dict[str, float | int | bool] = {
    "a_cmd_mps2": 0.0, "solver_status": 0, "solve_time_s": 0.0, "fallback": False}


def make_controller(values: Mapping[str, object]) -> controller_core.MpcController:
    """An MPC from parameter values by name (names that are no MpcParams field are ignored),
    typed as the FMU holds them: the int fields (FMI Integer parameters) int, the others
    float."""
    fields = controller_core.MpcParams.__dataclass_fields__
    typed = {k: int(v) if fields[k].type in ("int", int) else float(v)
             for k, v in values.items() if k in fields}
    return controller_core.MpcController(controller_core.MpcParams(**typed))


class ControllerAdapter:
    """One controller step on an :class:`~controller_core.MpcController`."""

    def __init__(self, core: controller_core.MpcController):
        self.core = core
        grid = core.params.ts_s * np.arange(1, core.n + 1)
        # the reference on the MPC's own grid: linear interpolation, held beyond 3 s
        self._identity = bool(np.array_equal(np.round(grid, 12), np.round(REF_TIMES_S, 12)))
        self._grid = grid

    def reference(self, a_ref: Sequence[float]) -> np.ndarray:
        """``a_ref_1..a_ref_30`` (at t + 0.1 k s) on the MPC's horizon grid."""
        ref = np.array(a_ref)
        if self._identity:
            return ref
        return np.interp(self._grid, REF_TIMES_S, ref)

    def step(self, gap_m: float, v_rel_mps: float, v_mps: float, a_mps2: float,
             has_target: bool, a_ref: Sequence[float] | None, step_size_s: float) -> dict:
        """The outputs after one ``doStep`` from these inputs; ``a_ref`` None: no reference
        tracked (``use_ref`` off). Raises ValueError for an input the MPC cannot use."""
        if v_mps < -controller_core.SPEED_TOLERANCE_MPS:
            raise ValueError(f"input v_mps={v_mps!r} must be >= "
                             f"-{controller_core.SPEED_TOLERANCE_MPS} (measurement noise at "
                             "standstill reads as 0; lower is impossible)")
        ref = None if a_ref is None else self.reference(a_ref)
        result = self.core.step(gap_m, v_rel_mps, max(v_mps, 0.0), a_mps2, bool(has_target),
                                ref, step_size_s)
        return {"a_cmd_mps2": result.a_cmd_mps2, "solver_status": int(result.status),
                "solve_time_s": result.solve_time_s, "fallback": bool(result.fallback)}
