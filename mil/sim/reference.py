"""In-process reference loop: the closed loop of a bound system without FMI.

The cores (fmus/*/…_core.py, the very code inside the FMUs) are called directly, with the
master's exchange/step semantics. Used by the benchmark (FMU overhead) and the parity tests
(FMU loop == in-process loop).
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from mil.errors import InputError
from mil.sim.master import RunResult, _Binding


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
        self.in_domain, self.domain_weight = True, 1.0

    def outputs(self) -> dict:
        out = {"a_pred_next": self.next, "in_domain": self.in_domain,
               "domain_weight": self.domain_weight}
        out.update({f"a_pred_{k}": float(self.pred[k - 1]) for k in range(1, self.N_PRED + 1)})
        return out

    def do_step(self, _t: float, _h: float) -> None:
        p = self.core.step(dict(self.inputs))
        self.next = float(p[0])
        self.in_domain, self.domain_weight = self.core.in_domain, self.core.domain_weight
        self.pred = (p[self.index] if self.index is not None
                     else np.interp(self.grid, self.h_sorted, p[self.order]))


class _DriverCore:
    """The driver FMU's logic (fmus/driver/driver_fmu.py) on its core."""

    N_PLAN = 30
    INPUTS = ("gap_m", "v_rel_mps", "v_mps", "pv_v_mps", "pv_intrusion_m", "has_target")

    def __init__(self, params: dict):
        from fmus.driver import driver_core

        self.model = int(params.get("model", 1))
        self.cchd = driver_core.CchdDriver()
        self.idm = driver_core.IdmDriver(v_desired_mps=float(params.get("v_desired_mps", 30.0)))
        self.times = 0.1 * np.arange(1, self.N_PLAN + 1)
        self.inputs = {"gap_m": 200.0, "v_rel_mps": 0.0, "v_mps": 25.0, "pv_v_mps": 0.0,
                       "pv_intrusion_m": -3.0, "has_target": False}
        self.inputs.update({k: v for k, v in params.items() if k in self.inputs})
        self.out = {"a_cmd_mps2": 0.0, "risk_perceived": False,
                    **{f"a_plan_{k}": 0.0 for k in range(1, self.N_PLAN + 1)}}

    def outputs(self) -> dict:
        return dict(self.out)

    def do_step(self, _t: float, h: float) -> None:
        i = self.inputs
        if self.model == 1:
            c = self.cchd
            c.observe(i["pv_intrusion_m"])
            closing = i["v_mps"] > i["pv_v_mps"]
            cmd, plan = c.command(closing), c.plan(self.times, closing)
            risk = c.risk_at_s is not None
            c.advance(h)
        else:
            args = (i["gap_m"], i["v_rel_mps"], i["v_mps"], bool(i["has_target"]))
            cmd, plan, risk = self.idm.accel(*args), self.idm.plan(self.times, *args), False
        self.out = {"a_cmd_mps2": cmd, "risk_perceived": risk,
                    **{f"a_plan_{k}": float(plan[k - 1]) for k in range(1, self.N_PLAN + 1)}}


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
        elif kind == "driver":
            cores[inst] = _DriverCore(params)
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
    contact = system.signals.get("collision", "")  # a collision ends the run (as the master)
    steps, message = n, ""
    for k in range(n):
        for inst in cosim.order:
            cores[inst].do_step(k * h, h)
        exchange(k + 1)
        if records[-1].get(contact, 0.0) > 0.5:
            steps, message = k + 1, f"the run ends at the collision at t = {(k + 1) * h:.2f} s"
            break
    names = list(records[0])
    outputs = {name: np.array([r[name] for r in records]) for name in names}
    t_s = np.arange(steps + 1) * h
    signals = binding._signals(outputs, steps + 1)
    signals["t_s"] = t_s
    return RunResult(sc.name, system.name, "ok", message, t_s, outputs, signals, [],
                     time.perf_counter() - t0, steps)
