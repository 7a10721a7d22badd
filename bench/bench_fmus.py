"""Benchmark of the three FMUs: FMI cost per step against the cores in-process, and the
MPC's solve-time distribution in closed loop over the shipped scenarios.

    python bench/bench_fmus.py [--steps 2000] [--scenarios 'scenarios/*.yaml']

1. Per-step cost: each FMU driven through fmpy the way a master does (set all inputs,
   doStep, get all outputs) and its core called in-process on the same inputs,
   interleaved step by step so that both see the same machine load; medians, ratio
   FMU / core and the FMI overhead (FMU - core). Targets: overhead <= 30 us per FMU,
   predictor <= 200 us per step.
2. MPC solve time (the active-set solve's wall time inside the core) over the closed loop of the controller
   core with the plant core along each scenario's replayed vehicles, with and without
   the predictor's reference: median, p99, max. Target: median <= 1 ms, p99 <= 3 ms at a
   horizon of 3 s. Without shipped scenarios it falls back to a grid of synthetic cut-ins
   (and says so).
"""
from __future__ import annotations

import argparse
import glob
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

# one BLAS thread, as in mil run's workers (before numpy loads): on a loaded machine
# OpenBLAS's thread pool makes the controller's small products several times slower
import mil.sim.worker_env  # noqa: E402,F401,I001

import numpy as np  # noqa: E402

from fmus.build import DEFAULT_PREDICTOR_RESOURCES, build_all  # noqa: E402
from fmus.controller.controller_core import MpcController, MpcParams  # noqa: E402
from fmus.plant.plant_core import Plant, PlantParams, bumper_distance_m  # noqa: E402
from fmus.predictor.predictor_core import (  # noqa: E402
    LstmPredictor,
    write_random_resources,
)

DT = 0.04


class FmpyFmu:
    """fmpy co-simulation driver the way mil's master drives FMUs: the FMI functions of
    fmpy's FMU2Slave called with ctypes buffers prepared once (no per-call conversion)."""

    def __init__(self, path: Path, name: str):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.md = read_model_description(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=extract(str(path)),
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.t = 0.0

    def port(self, names, kind):
        """(value references, buffer) for the variables of one FMI type."""
        from ctypes import c_double, c_int, c_uint

        vrs = [self.vars[n].valueReference for n in names if self.vars[n].type == kind]
        ctype = {"Real": c_double, "Boolean": c_int, "Integer": c_int}[kind]
        return (c_uint * len(vrs))(*vrs), (ctype * len(vrs))(), len(vrs)

    def exchange(self, real_in, bool_in, real_out, bool_out, int_out=None):
        """set inputs, doStep, get outputs: one master step (buffers filled by the caller)."""
        f, c = self.fmu, self.fmu.component
        if real_in[2]:
            f.fmi2SetReal(c, real_in[0], real_in[2], real_in[1])
        if bool_in[2]:
            f.fmi2SetBoolean(c, bool_in[0], bool_in[2], bool_in[1])
        f.fmi2DoStep(c, self.t, DT, 1)
        self.t += DT
        if real_out[2]:
            f.fmi2GetReal(c, real_out[0], real_out[2], real_out[1])
        if bool_out[2]:
            f.fmi2GetBoolean(c, bool_out[0], bool_out[2], bool_out[1])
        if int_out is not None and int_out[2]:
            f.fmi2GetInteger(c, int_out[0], int_out[2], int_out[1])

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def _median_us(samples) -> float:
    return float(np.median(samples) * 1e6)


BLOCK = 100  # steps per block; FMU and core blocks alternate over the same inputs


def _timed_blocks(n, fmu_step, core_step) -> dict:
    """Time fmu_step(k) and core_step(k) for k = 0..n-1 in alternating blocks, so that both
    run under the same machine load, each with its own warm caches."""
    t_fmu, t_core = np.zeros(n), np.zeros(n)
    clock = time.perf_counter
    for start in range(0, n, BLOCK):
        ks = range(start, min(n, start + BLOCK))
        for k in ks:
            t0 = clock()
            fmu_step(k)
            t_fmu[k] = clock() - t0
        for k in ks:
            t0 = clock()
            core_step(k)
            t_core[k] = clock() - t0
    return {"fmu": t_fmu, "core": t_core}


def bench_plant(path: Path, steps: int) -> dict:
    fmu = FmpyFmu(path, "plant")
    inputs = ["a_cmd_mps2", "leader_x_m", "leader_v_mps", "leader_length_m", "pv_x_m",
              "pv_v_mps", "pv_length_m", "leader_in_lane", "pv_in_lane"]
    outputs = ["x_m", "v_mps", "a_mps2", "gap_m", "v_rel_mps", "ttc_s", "thw_s", "pv_d_m",
               "has_target", "collision"]
    r_in, b_in = fmu.port(inputs, "Real"), fmu.port(inputs, "Boolean")
    r_out, b_out = fmu.port(outputs, "Real"), fmu.port(outputs, "Boolean")
    core = Plant(PlantParams(), 0.0, 25.0, 0.0)
    seq = []
    for k in range(steps):
        t = k * DT
        seq.append((-1.0 * np.sin(0.5 * t), (80.0 + 24.0 * t, 24.0, 4.4, True),
                    (30.0 + 25.0 * t, 25.0, 4.1, t > 2.0)))

    def fmu_step(k):
        u, leader, pv = seq[k]
        r_in[1][:] = [u, *leader[:3], *pv[:3]]
        b_in[1][:] = [leader[3], pv[3]]
        fmu.exchange(r_in, b_in, r_out, b_out)

    def core_step(k):  # the same work: read the sensor (all outputs), then step
        u, leader, pv = seq[k]
        s = core.sense(leader, pv)
        _ = (core.x_m, core.v_mps, core.a_mps2, s, core.collided,
             bumper_distance_m(core.x_m, 4.6, pv[0], pv[2]))
        core.step(u, DT, leader, pv)

    result = _timed_blocks(steps, fmu_step, core_step)
    fmu.close()
    return result


def bench_controller(path: Path, steps: int) -> dict:
    fmu = FmpyFmu(path, "controller")
    refs_names = [f"a_ref_{k}" for k in range(1, 31)]
    inputs = ["gap_m", "v_rel_mps", "v_mps", "a_mps2", *refs_names, "has_target"]
    outputs = ["a_cmd_mps2", "solve_time_s", "fallback", "solver_status"]
    r_in, b_in = fmu.port(inputs, "Real"), fmu.port(inputs, "Boolean")
    r_out, b_out, i_out = (fmu.port(outputs, k) for k in ("Real", "Boolean", "Integer"))
    # inputs: closed loop of a reference controller core with the plant, a cut-in every 20 s
    ref_ctl, plant, seq = MpcController(), Plant(v0_mps=30.0), []
    x_pv = 2.3 + 15.0 + 2.05
    for k in range(steps):
        vehicle = (x_pv, 27.0, 4.1, (k % 500) > 25)
        s = plant.sense(None, vehicle)
        seq.append((s.gap_m, s.v_rel_mps, plant.v_mps, plant.a_mps2, s.has_target))
        plant.step(ref_ctl.step(*seq[-1], None, DT).a_cmd_mps2, DT, None, vehicle)
        x_pv += 27.0 * DT
        if k % 500 == 499:
            plant, x_pv = Plant(v0_mps=30.0), 2.3 + 15.0 + 2.05
    core = MpcController()
    cmd_fmu, cmd_core = np.zeros(steps), np.zeros(steps)
    solve_fmu, solve_core = np.zeros(steps), np.zeros(steps)

    def fmu_step(k):
        r_in[1][:4] = seq[k][:4]
        b_in[1][0] = seq[k][4]
        fmu.exchange(r_in, b_in, r_out, b_out, i_out)
        cmd_fmu[k], solve_fmu[k] = r_out[1][0], r_out[1][1]

    def core_step(k):
        r = core.step(*seq[k], None, DT)
        cmd_core[k], solve_core[k] = r.a_cmd_mps2, r.solve_time_s

    result = _timed_blocks(steps, fmu_step, core_step)
    fmu.close()
    if np.max(np.abs(cmd_fmu - cmd_core)) > 1e-9:
        raise RuntimeError("controller FMU and core commands differ")
    result.update(solve_fmu=solve_fmu, solve=solve_core)
    return result


def bench_predictor(path: Path, resources: Path, steps: int) -> dict:
    fmu = FmpyFmu(path, "predictor")
    inputs = ["x_sv_m", "v_sv_mps", "a_sv_mps2", "x_pv_m", "v_pv_mps", "d_m"]
    outputs = ["a_pred_next"] + [f"a_pred_{k}" for k in range(1, 31)]
    r_in, b_in = fmu.port(inputs, "Real"), fmu.port(inputs, "Boolean")
    r_out, b_out = fmu.port(outputs, "Real"), fmu.port(outputs, "Boolean")
    core = LstmPredictor.load(resources)
    grid = 0.1 * np.arange(1, 31)
    seq = []
    for k in range(steps):
        t = (k % 200) * DT
        seq.append({"x_sv_m": 30.0 * t, "v_sv_mps": 30.0, "a_sv_mps2": -0.3,
                    "x_pv_m": 15 + 27.0 * t, "v_pv_mps": 27.0, "d_m": 15.0 - 3.0 * t})

    def fmu_step(k):
        r_in[1][:] = list(seq[k].values())
        fmu.exchange(r_in, b_in, r_out, b_out)

    def core_step(k):  # prediction plus the mapping onto the MPC grid, as the FMU does
        p = core.step(seq[k])
        _ = np.interp(grid, core.horizon_s, p)

    result = _timed_blocks(steps, fmu_step, core_step)
    fmu.close()
    return result


# -- MPC over scenarios --------------------------------------------------------------------
def _scenario_cases(pattern: str):
    """(name, sv init, per-step leader/pv tuples) from shipped scenarios, or a synthetic grid."""
    files = sorted(glob.glob(str(ROOT / pattern))) or sorted(glob.glob(pattern))
    if files:
        from mil.errors import MilError
        from mil.scenario import load_scenario

        for f in files:
            try:
                sc = load_scenario(f)
            except MilError as exc:  # e.g. being regenerated right now
                print(f"  (skipped {f}: {str(exc).splitlines()[-1].strip()})")
                continue
            tr = sc.trajectory
            n = len(tr)
            leader_len = sc.leader.length_m if sc.leader is not None else 4.5
            leaders = list(zip(tr["leader_x_m"], tr["leader_v_mps"], [leader_len] * n,
                               tr["leader_in_lane"].astype(bool), strict=True))
            pvs = list(zip(tr["pv_x_m"], tr["pv_v_mps"], [sc.pv.length_m] * n,
                           tr["pv_in_lane"].astype(bool), strict=True))
            yield sc.name, (sc.sv.x0_m, sc.sv.v0_mps, sc.sv.a0_mps2, sc.sv.length_m), \
                leaders, pvs, "shipped"
        return
    for gap0 in (6.0, 10.0, 15.0, 25.0):
        for dv in (-6.0, -3.0, 0.0, 2.0):
            n = 300
            t = np.arange(n) * DT
            v_sv = 30.0
            pv_x = v_sv * 0 + 2.3 + gap0 + 2.05 + (v_sv + dv) * t
            pvs = [(x, v_sv + dv, 4.1, ti >= 1.0) for x, ti in zip(pv_x, t, strict=True)]
            leaders = [(120.0 + 28.0 * ti, 28.0, 4.5, True) for ti in t]
            yield f"synthetic_gap{gap0:g}_dv{dv:g}", (0.0, v_sv, 0.0, 4.6), leaders, pvs, \
                "synthetic"


def mpc_over_scenarios(pattern: str, resources: Path, use_ref: bool):
    """Closed loop controller core + plant core (+ predictor core for the reference)."""
    solve, cpu, statuses, kinds, names = [], [], [], set(), []
    predictor = LstmPredictor.load(resources) if use_ref else None
    for name, sv, leaders, pvs, kind in _scenario_cases(pattern):
        kinds.add(kind)
        names.append(name)
        plant = Plant(PlantParams(length_m=sv[3]), sv[0], sv[1], sv[2])
        ctl = MpcController(MpcParams())
        if predictor is not None:
            predictor.reset()
        for leader, pv in zip(leaders, pvs, strict=True):
            s = plant.sense(leader, pv)
            a_ref = None
            if predictor is not None:
                d = bumper_distance_m(plant.x_m, sv[3], pv[0], pv[2])
                p = predictor.step({"x_sv_m": plant.x_m, "v_sv_mps": plant.v_mps,
                                    "a_sv_mps2": plant.a_mps2, "x_pv_m": pv[0],
                                    "v_pv_mps": pv[1], "d_m": d})
                a_ref = np.interp(0.1 * np.arange(1, 31), predictor.horizon_s, p)
            c0 = time.thread_time()
            r = ctl.step(s.gap_m, s.v_rel_mps, plant.v_mps, plant.a_mps2, s.has_target,
                         a_ref, DT)
            if r.solved:  # between samples the command is only held
                cpu.append(time.thread_time() - c0)
                solve.append(r.solve_time_s)
                statuses.append(r.status)
            plant.step(r.a_cmd_mps2, DT, leader, pv)
    return np.array(solve), np.array(cpu), np.array(statuses), kinds, names


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="steps per FMU benchmark")
    parser.add_argument("--scenarios", default="scenarios/*.yaml",
                        help="scenario files for the MPC solve-time distribution")
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory() as tmp:
        resources = DEFAULT_PREDICTOR_RESOURCES
        weights = "shipped weights"
        if not (resources / "weights.npz").is_file():
            resources = write_random_resources(Path(tmp) / "res", seed=0)
            weights = "untrained weights of the default shape (no shipped weights)"
        paths = build_all(Path(tmp) / "fmus", predictor_resources=resources)
        print(f"FMUs built in {tmp} (predictor: {weights})\n")

        results = {
            "plant": bench_plant(paths["plant"], args.steps),
            "controller": bench_controller(paths["controller"], args.steps),
            "predictor": bench_predictor(paths["predictor"], resources, args.steps),
        }
        print(f"per step (median of {args.steps}; FMU: fmpy's FMI functions with prepared "
              "buffers, set inputs + doStep + get outputs; core: in-process on the same "
              f"inputs; alternating blocks of {BLOCK} steps):")
        print(f"  {'FMU':<11} {'core us':>9} {'FMU us':>9} {'ratio':>7} {'FMI overhead us':>16}")
        for name, r in results.items():
            core_us, fmu_us = _median_us(r["core"]), _median_us(r["fmu"])
            overhead = fmu_us - core_us
            note = ""
            if name == "controller":  # QP times vary more than the overhead: subtract them
                overhead = _median_us(r["fmu"] - r["solve_fmu"]) \
                    - _median_us(r["core"] - r["solve"])
                note = "  (medians of step minus its QP solve)"
            print(f"  {name:<11} {core_us:9.1f} {fmu_us:9.1f} {fmu_us / core_us:7.2f} "
                  f"{overhead:16.1f}{note}")
        print("  targets: FMI overhead <= 30 us per FMU; predictor <= 200 us per step\n")

        p = MpcParams()
        print(f"MPC solve time (active-set wall time inside the core; horizon {p.horizon_steps} x "
              f"{p.ts_s} s = {p.horizon_steps * p.ts_s:g} s), closed loop with the plant core; "
              "cpu = thread CPU time of the whole MPC step (insensitive to other processes):")
        for use_ref in (False, True):
            solve, cpu, statuses, kinds, names = mpc_over_scenarios(args.scenarios, resources,
                                                                    use_ref)
            ms, cpu_ms = solve * 1e3, cpu * 1e3
            label = "with predictor reference" if use_ref else "without reference"
            print(f"  {label}: {len(names)} {'/'.join(sorted(kinds))} scenarios, "
                  f"{len(ms)} solves; solved {np.mean(statuses == 0):.1%}, inaccurate "
                  f"{np.mean(statuses == 1):.1%}, failed {np.mean(statuses == 2):.1%}")
            print(f"    wall: median {np.median(ms):.3f} ms, p99 {np.percentile(ms, 99):.3f} ms,"
                  f" max {ms.max():.3f} ms")
            print(f"    cpu:  median {np.median(cpu_ms):.3f} ms, p99 "
                  f"{np.percentile(cpu_ms, 99):.3f} ms, max {cpu_ms.max():.3f} ms")
        print("  targets: median <= 1 ms, p99 <= 3 ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
