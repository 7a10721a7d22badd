"""Native (C) FMUs against the Python FMUs, side by side in one run.

    python bench/bench_native.py [--repeat 5] [--steps 2000] [--sweep-variants 4]

1. Per-step cost through fmpy (set inputs, doStep, get outputs, as mil's master does) of
   each FMU, Python vs native, interleaved blocks on the same inputs; and the cost of one
   FMI call (fmi2GetReal of one value) from C-level ctypes. Targets: predictor step
   <= 30 us native (Python: 107 us), FMI overhead per call <= 2 us.
2. MPC solve time (measured inside each FMU: the active-set solve) over the closed loop of the
   shipped scenarios (lstm_mpc), median / p99 / max. Target: median <= 0.2 ms, p99 <= 1 ms.
   Then command parity: the native loops' controller inputs into the Python core.
3. Closed-loop real-time factor per shipped system: Python FMUs and native FMUs through
   mil's master (fmpy) with its stepping loop in Python and in C (mil.sim.stepper, the
   default), and the native FMUs in libcosim (C++ master, the SSP export of the same system
   and scenario). Target: lstm_mpc native >= 500x real time on one core. Then where a
   native lstm_mpc step goes: each FMU's doStep, the QP solves, mil's master.
4. Sweep: scenarios x controller time-gap variants (mpc), 2 workers, Python vs native FMUs,
   wall time (worker start-up included). ``--sweep-variants 34`` gives 1,020 runs with the
   30 shipped scenarios.
"""
from __future__ import annotations

import argparse
import contextlib
import ctypes
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

# one BLAS thread, as in mil run's workers (before numpy loads): on a loaded machine
# OpenBLAS's thread pool makes the Python controller's small products several times slower
import mil.sim.worker_env  # noqa: E402,F401,I001

import numpy as np  # noqa: E402

from bench_fmus import FmpyFmu, _timed_blocks  # noqa: E402

SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))


def build(out: Path) -> tuple[dict[str, Path], dict[str, Path]]:
    from fmus.build import DEFAULT_PREDICTOR_RESOURCES, build_all
    from fmus.native.build import build_native_all
    from fmus.predictor.predictor_core import write_random_resources

    resources = DEFAULT_PREDICTOR_RESOURCES if (DEFAULT_PREDICTOR_RESOURCES / "weights.npz"
                                                ).is_file() \
        else write_random_resources(out / "untrained", seed=3)
    python = build_all(out / "python", predictor_resources=resources)
    native = {r.name: r.path for r in build_native_all(out / "native",
                                                       predictor_resources=resources)}
    return python, native


# -- 1. per-step cost ---------------------------------------------------------------------
def _driver(path: Path, name: str):
    fmu = FmpyFmu(path, name)
    inputs = [v.name for v in fmu.md.modelVariables if v.causality == "input"]
    outputs = [v.name for v in fmu.md.modelVariables if v.causality == "output"]
    ports = [fmu.port(inputs, "Real"), fmu.port(inputs, "Boolean"),
             fmu.port(outputs, "Real"), fmu.port(outputs, "Boolean"),
             fmu.port(outputs, "Integer")]
    return fmu, inputs, ports


def _inputs(name: str, k: int) -> dict[str, float]:
    t = (k % 250) * 0.04
    if name == "plant":
        return {"a_cmd_mps2": -np.sin(0.5 * t), "leader_x_m": 80 + 24 * t,
                "leader_v_mps": 24.0, "leader_length_m": 4.4, "pv_x_m": 30 + 25 * t,
                "pv_v_mps": 25.0, "pv_length_m": 4.1, "leader_in_lane": 1.0,
                "pv_in_lane": float(t > 2.0)}
    if name == "predictor":
        return {"x_sv_m": 30 * t, "v_sv_mps": 30.0, "a_sv_mps2": -0.3, "x_pv_m": 15 + 27 * t,
                "v_pv_mps": 27.0, "d_m": max(15.0 - 3.0 * t, 2.0)}
    return {"gap_m": max(15.0 - 2.0 * t, 3.0), "v_rel_mps": -2.0 + 0.2 * t, "v_mps": 30.0,
            "a_mps2": -0.5, "has_target": 1.0,
            **{f"a_ref_{i}": -0.5 for i in range(1, 31)}}


def step_costs(python: dict, native: dict, steps: int) -> None:
    print(f"\n1. per-step cost through fmpy (set inputs, doStep, get outputs), median of "
          f"{steps} steps, interleaved")
    print(f"{'FMU':11} {'Python us':>10} {'native us':>10} {'Python/native':>14}")
    for name in ("plant", "predictor", "controller"):
        drivers = [_driver(python[name], name), _driver(native[name], name)]

        def stepper(d, name=name):
            fmu, inputs, (r_in, b_in, r_out, b_out, i_out) = d
            reals = [n for n in inputs if fmu.vars[n].type == "Real"]
            bools = [n for n in inputs if fmu.vars[n].type == "Boolean"]

            def step(step_index):
                values = _inputs(name, step_index)
                r_in[1][:] = [values[n] for n in reals]
                if bools:
                    b_in[1][:] = [int(values[n]) for n in bools]
                fmu.exchange(r_in, b_in, r_out, b_out, i_out)
            return step

        t = _timed_blocks(steps, stepper(drivers[0]), stepper(drivers[1]))
        py, nat = (float(np.median(t[k]) * 1e6) for k in ("fmu", "core"))
        print(f"{name:11} {py:10.1f} {nat:10.1f} {py / nat:13.1f}x")
        for d in drivers:
            d[0].close()
    # one FMI call: fmi2GetReal of one value, straight through ctypes
    print(f"\n{'one fmi2GetReal call':24} {'Python us':>10} {'native us':>10}")
    costs = []
    for path in (python["plant"], native["plant"]):
        fmu = FmpyFmu(path, "plant")
        vr, buf = (ctypes.c_uint * 1)(fmu.vars["x_m"].valueReference), (ctypes.c_double * 1)()
        get, comp = fmu.fmu.fmi2GetReal, fmu.fmu.component
        n, t0 = 20000, time.perf_counter()
        for _ in range(n):
            get(comp, vr, 1, buf)
        costs.append((time.perf_counter() - t0) / n * 1e6)
        fmu.close()
    print(f"{'plant x_m':24} {costs[0]:10.2f} {costs[1]:10.2f}   (from Python through ctypes)")
    c_call_costs(native)


def _compile_c_host(source: str, exe: Path) -> bool:
    """cc bench/c/<source> into exe with the native build's compiler and FMI headers;
    False (nothing built) without a C compiler."""
    import subprocess

    from fmus.native.build import _fmi_header_dir, find_compiler

    try:
        cc = find_compiler()
    except FileNotFoundError:
        return False
    subprocess.run([cc, "-O2", "-o", str(exe), str(ROOT / "bench" / "c" / source),
                    f"-I{_fmi_header_dir()}", "-ldl"], check=True)
    return True


def c_call_costs(native: dict) -> None:
    """FMI calls timed from C (bench/c/fmi_call_cost.c), no Python in the process."""
    import subprocess
    import zipfile

    from fmpy import read_model_description

    with tempfile.TemporaryDirectory() as tmp:
        exe = Path(tmp) / "cost"
        if not _compile_c_host("fmi_call_cost.c", exe):
            print("(no C compiler: FMI calls from C not measured)")
            return
        print(f"\n{'native, called from C':24} {'set ns':>8} {'get ns':>8} {'doStep ns':>10}  (CPU time)")
        for name, vin, vout in (("plant", "a_cmd_mps2", "x_m"),
                                ("predictor", "v_sv_mps", "a_pred_10"),
                                ("controller", "gap_m", "a_cmd_mps2")):
            md = read_model_description(str(native[name]))
            vr = {v.name: v.valueReference for v in md.modelVariables}
            folder = Path(tmp) / name
            zipfile.ZipFile(native[name]).extractall(folder)
            n = 1_000_000 if name != "controller" else 20_000
            out = subprocess.run([str(exe), str(folder), md.coSimulation.modelIdentifier,
                                  md.guid, str(vr[vin]), str(vr[vout]), str(n)], env={},
                                 capture_output=True, text=True, check=True).stdout.split()
            print(f"{name:24} {float(out[0]):8.0f} {float(out[1]):8.0f} {float(out[2]):10.0f}")


# -- 2. MPC solve times, 3. closed loop ----------------------------------------------------
def _closed_loops(system_name: str, fmus: dict, scenarios: list[Path]):
    from mil.scenario import load_scenario
    from mil.sim.master import CoSimulation
    from mil.sim.system import load_system, system_path
    from mil.sim.wiring import FmuInterface

    interfaces = {n: FmuInterface.read(n, p) for n, p in fmus.items()}
    system = load_system(system_path(system_name), interfaces)
    cosim = CoSimulation(system, fmus, interfaces)
    return [cosim.bind(load_scenario(p)) for p in scenarios]


def solve_times(python: dict, native: dict, scenarios: list[Path]) -> None:
    print(f"\n2. MPC solve time in closed loop (lstm_mpc, {len(scenarios)} scenarios), "
          "measured inside each FMU (wall clock)")
    print(f"{'FMUs':8} {'solves':>7} {'median ms':>10} {'p99 ms':>8} {'max ms':>8}")
    replays = []
    for label, fmus in (("Python", python), ("native", native)):
        samples = []
        for path, binding in zip(scenarios, _closed_loops("lstm_mpc", fmus, scenarios),
                                 strict=True):
            r = binding.simulate()
            s = r.outputs["controller.solve_time_s"]
            samples += list(s[s > 0])
            if label == "native":
                replays.append((path, r.outputs))
        ms = np.array(samples) * 1e3
        print(f"{label:8} {len(ms):7d} {np.median(ms):10.3f} {np.percentile(ms, 99):8.3f} "
              f"{ms.max():8.3f}")
    replay_cpu(native["controller"], replays)
    command_parity(replays)


def command_parity(replays: list) -> None:
    """The native closed loops' controller inputs into the Python controller core (through
    its adapter, as the Python FMU calls it): |a_cmd Python - a_cmd native| per step."""
    from fmus.controller import controller_adapter
    from mil.scenario import load_scenario

    diffs = []
    for path, outputs in replays:
        v_set = load_scenario(path).sv.v_set_mps or 30.0
        step = controller_adapter.ControllerAdapter(
            controller_adapter.make_controller({"v_set_mps": v_set})).step
        refs = np.column_stack([outputs[f"predictor.a_pred_{k}"] for k in range(1, 31)])
        native_cmd = outputs["controller.a_cmd_mps2"]
        for k in range(len(native_cmd) - 1):  # inputs at step k -> command after it
            out = step(outputs["plant.gap_m"][k], outputs["plant.v_rel_mps"][k],
                       outputs["plant.v_mps"][k], outputs["plant.a_mps2"][k],
                       bool(outputs["plant.has_target"][k]), refs[k], 0.04)
            diffs.append(abs(out["a_cmd_mps2"] - native_cmd[k + 1]))
    d = np.array(diffs)
    print(f"command parity, the same inputs into the Python core ({len(d)} steps): "
          f"|a_cmd Python - native| median {np.median(d):.1e}, p99 "
          f"{np.percentile(d, 99):.1e}, max {d.max():.1e} m/s2; > 1e-6 at {int(np.sum(d > 1e-6))}")


def replay_cpu(controller: Path, replays: list) -> None:
    """The native closed loops' controller inputs replayed into the native controller from
    C (bench/c/mpc_replay.c): CPU time per solving doStep, free of preemption."""
    import subprocess
    import zipfile

    from fmpy import read_model_description

    from mil.scenario import load_scenario

    md = read_model_description(str(controller))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    reals = ["gap_m", "v_rel_mps", "v_mps", "a_mps2", *(f"a_ref_{k}" for k in range(1, 31))]
    sources = ["plant.gap_m", "plant.v_rel_mps", "plant.v_mps", "plant.a_mps2",
               *(f"predictor.a_pred_{k}" for k in range(1, 31)), "plant.has_target"]
    cpu, wall = [], []
    with tempfile.TemporaryDirectory() as tmp:
        exe, folder = Path(tmp) / "replay", Path(tmp) / "controller"
        if not _compile_c_host("mpc_replay.c", exe):
            print("(no C compiler: CPU time per solve not measured)")
            return
        zipfile.ZipFile(controller).extractall(folder)
        for i, (path, outputs) in enumerate(replays):
            v_set = load_scenario(path).sv.v_set_mps or 30.0
            rows = np.column_stack([outputs[name][:-1] for name in sources])
            text = [f"{len(reals)} " + " ".join(str(vr[n]) for n in reals),
                    f"{vr['has_target']} {vr['use_ref']} {vr['v_set_mps']} {v_set!r} "
                    f"{vr['solve_time_s']}"]
            text += [" ".join(repr(float(x)) for x in row) for row in rows]
            data = Path(tmp) / f"in{i}.txt"
            data.write_text("\n".join(text) + "\n")
            out = subprocess.run([str(exe), str(folder), md.coSimulation.modelIdentifier,
                                  md.guid, str(data)], env={}, capture_output=True,
                                 text=True, check=True).stdout.split()
            cpu += [float(x) for x in out[0::2]]
            wall += [float(x) for x in out[1::2]]
    c, w = np.array(cpu) * 1e-6, np.array(wall) * 1e-6
    print(f"{'native, replayed from C':24} {len(c):7d} solves: CPU median {np.median(c):.3f} ms, "
          f"p99 {np.percentile(c, 99):.3f}, max {c.max():.3f} | wall median "
          f"{np.median(w):.3f}, p99 {np.percentile(w, 99):.3f}")


def _libcosim_rtf(system_name: str, native: dict, scenario: Path,
                  repeat: int) -> tuple[float, float]:
    """Real-time factor of the SSP export in libcosim: by wall time and by CPU time."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    from mil.export.ssp import export_ssp
    from mil.scenario import load_scenario

    log_output_level(CosimLogLevel.ERROR)
    sc = load_scenario(scenario)
    with tempfile.TemporaryDirectory() as tmp:
        ssp = export_ssp(scenario, system_name, Path(tmp) / "x.ssp", fmu_paths=native)
        steps = int(round(sc.duration_s / sc.step_size_s))
        walls, cpus = [], []
        for _ in range(repeat):
            ex = CosimExecution.from_ssp_file(str(ssp))
            t0, c0 = time.perf_counter(), time.process_time()
            ex.step(steps)
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
    sim_s = steps * sc.step_size_s
    return sim_s / statistics.median(walls), sim_s / statistics.median(cpus)


@contextlib.contextmanager
def master_loop(mode: str):
    """Runs inside use the master's C loop (mode "c", mil.sim.stepper) or its Python loop."""
    from mil.sim import stepper

    old = os.environ.get("MIL_MASTER_LOOP")
    os.environ["MIL_MASTER_LOOP"] = mode
    stepper.reset()
    if mode == "c" and stepper.library() is None:
        raise SystemExit("no C compiler: the master's C loop is not available")
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("MIL_MASTER_LOOP", None)
        else:
            os.environ["MIL_MASTER_LOOP"] = old
        stepper.reset()


def _timed_runs(binding, mode: str, repeat: int) -> tuple[list[float], list[float]]:
    """Wall and CPU seconds of ``repeat`` runs (after a warm-up) with the given loop."""
    walls, cpus = [], []
    with master_loop(mode):
        binding.simulate()
        for _ in range(repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            r = binding.simulate()
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
            if r.status != "ok":
                raise SystemExit(f"{binding.cosim.system.name}: {r.message}")
    return walls, cpus


def closed_loop(python: dict, native: dict, scenario: Path, repeat: int) -> None:
    import yaml

    from mil.sim.system import SHIPPED_SYSTEMS, system_path

    print(f"\n3. closed loop, one scenario ({scenario.stem}), median of {repeat}, real-time "
          "factor (simulated s / wall s), interleaved")
    print("mil's master (fmpy) with its stepping loop in Python or in C (mil.sim.stepper, the "
          "default); in brackets: by the process's CPU time, which preemption does not inflate")
    print(f"{'system':16} {'Python FMUs':>12} {'native, Python loop':>20} "
          f"{'native, C loop':>18} {'ratio':>6} {'native libcosim':>18}")
    for name in SHIPPED_SYSTEMS:
        needs = {f["fmu"] for f in yaml.safe_load(system_path(name).read_text())["fmus"].values()}
        if not needs <= set(native):
            print(f"{name:16} (uses {', '.join(sorted(needs - set(native)))}: no native build)")
            continue
        [bp], [bn] = (_closed_loops(name, f, [scenario]) for f in (python, native))
        runs: dict[str, tuple[list, list]] = {k: ([], []) for k in ("py", "n_py", "n_c")}
        for _ in range(repeat):  # one run of each per round: all see the same machine load
            for key, binding, mode in (("py", bp, "python"), ("n_py", bn, "python"),
                                       ("n_c", bn, "c")):
                w, c = _timed_runs(binding, mode, 1)
                runs[key][0].extend(w)
                runs[key][1].extend(c)
        sim_s = bp.n_steps * bp.h
        rtf = {k: (sim_s / statistics.median(w), sim_s / statistics.median(c))
               for k, (w, c) in runs.items()}
        try:
            lw, lc = _libcosim_rtf(name, native, scenario, repeat)
            rl = f"{lw:9.0f}x ({lc:.0f}x)"
        except ImportError:
            rl = f"{'(no libcosimpy)':>18}"
        cols = " ".join(f"{rtf[k][0]:{w}.0f}x ({rtf[k][1]:.0f}x)"
                        for k, w in (("n_py", 11), ("n_c", 9)))
        print(f"{name:16} {rtf['py'][0]:11.0f}x {cols} {rtf['n_c'][0] / rtf['py'][0]:5.1f}x "
              f"{rl}")
    print("ratio: native FMUs with the C loop against Python FMUs (same scenario, same round)")


def step_breakdown(native: dict, scenario: Path, repeat: int) -> None:
    """Where a closed-loop step of lstm_mpc goes with the native FMUs in mil's master, with
    its Python loop (each FMU's fmi2DoStep timed around the call from Python, ~0.3 us of
    timing included; the QP solves inside the controller's, its solve_time_s; the rest is
    the master) and with its C loop (the total, and a step of the plant-only system
    `human` as the C loop's own cost)."""
    [b] = _closed_loops("lstm_mpc", native, [scenario])
    c_walls, c_cpus = _timed_runs(b, "c", repeat)
    with master_loop("python"):
        b.simulate()  # warm-up
        spent: dict[str, float] = {}
        for inst, fmu in b.cosim.system.fmus.items():
            slave = b.cosim.loaded[fmu.fmu].slave(inst)
            raw = slave.raw["fmi2DoStep"]

            def timed(*args, raw=raw, inst=inst, clock=time.perf_counter):
                t0 = clock()
                status = raw(*args)
                spent[inst] = spent.get(inst, 0.0) + clock() - t0
                return status
            slave.raw["fmi2DoStep"] = timed
        walls, solves, cpu = [], 0.0, 0.0
        try:
            for _ in range(repeat):
                t0, c0 = time.perf_counter(), time.process_time()
                r = b.simulate()
                walls.append(time.perf_counter() - t0)
                cpu += time.process_time() - c0
                solves += float(np.sum(r.outputs["controller.solve_time_s"]))
        finally:
            for inst, fmu in b.cosim.system.fmus.items():
                slave = b.cosim.loaded[fmu.fmu].slave(inst)
                slave.raw["fmi2DoStep"] = slave.fmu._functions["fmi2DoStep"]
    n = b.n_steps * repeat
    total = sum(walls)
    print(f"\nwhere a step goes, lstm_mpc native, Python loop ({b.n_steps} steps x {repeat}): "
          f"{total / n * 1e6:.0f} us per step ({cpu / n * 1e6:.0f} us of CPU), wall time:")
    for inst, t in sorted(spent.items(), key=lambda kv: -kv[1]):
        extra = f" (QP solves {solves / n * 1e6:.0f})" if inst == "controller" else ""
        print(f"  {inst + ' doStep':22} {t / n * 1e6:7.1f} us {100 * t / total:5.1f} %{extra}")
    rest = total - sum(spent.values())
    print(f"  {'master (exchange etc.)':22} {rest / n * 1e6:7.1f} us {100 * rest / total:5.1f} %")
    c_us, c_cpu_us = (statistics.median(x) / b.n_steps * 1e6 for x in (c_walls, c_cpus))
    # the C loop's own share: a step of `human` is the plant's (~0.02 us from C) and the
    # exchange of its inputs and outputs, nearly all master
    [h] = _closed_loops("human", native, [scenario])
    h_walls, _ = _timed_runs(h, "c", repeat)
    h_us = statistics.median(h_walls) / h.n_steps * 1e6
    print(f"with the C loop (median run): {c_us:.0f} us per step ({c_cpu_us:.0f} us of CPU); "
          f"a step of human (plant only, nearly all master) {h_us:.2f} us")


# -- 4. sweep -----------------------------------------------------------------------------
def sweep(python: dict, native: dict, scenarios: list[Path], variants: int) -> None:
    import yaml

    from mil.sim.plan import prepare
    from mil.sim.pool import run_jobs
    from mil.sim.system import system_path

    tmp = Path(tempfile.mkdtemp(prefix="mil-bench-native-"))
    files = []
    for tg in np.linspace(1.0, 2.0, variants):
        doc = yaml.safe_load(system_path("mpc").read_text())
        doc["name"] = f"mpc_tg{tg:.3f}".replace(".", "_")
        doc["fmus"]["controller"]["parameters"]["time_gap_s"] = float(tg)
        f = tmp / f"{doc['name']}.yaml"
        f.write_text(yaml.safe_dump(doc))
        files.append(str(f))
    print(f"\n4. sweep: {len(scenarios)} scenarios x {variants} time gaps (mpc) = "
          f"{len(scenarios) * variants} runs on 2 workers, worker start-up included")
    print(f"{'FMUs':8} {'wall s':>8} {'runs/s':>8}")
    walls = {}
    for label, fmus in (("Python", python), ("native", native)):
        plan = prepare([str(p) for p in scenarios], systems=files, fmu_paths=fmus,
                       out_dir=tmp / label)
        t0 = time.perf_counter()
        results, _ = run_jobs(plan.jobs, workers=2, progress=False)
        walls[label] = time.perf_counter() - t0
        bad = [r for r in results if r.status == "ERROR"]
        if bad:
            raise SystemExit(f"{label}: {bad[0].message}")
        print(f"{label:8} {walls[label]:8.1f} {len(results) / walls[label]:8.2f}")
    print(f"native speed-up: {walls['Python'] / walls['native']:.1f}x")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--sweep-variants", type=int, default=4,
                        help="time-gap variants in the sweep (34: 1,020 runs)")
    parser.add_argument("--skip", default="", help="parts to skip, e.g. 4 or 2,4")
    args = parser.parse_args()
    if not SCENARIOS:
        raise SystemExit("no shipped scenarios (scenarios/*.yaml)")
    skip = set(args.skip.split(","))
    with tempfile.TemporaryDirectory(prefix="mil-bench-") as tmp:
        python, native = build(Path(tmp))
        print(f"machine load average: {os.getloadavg()[0]:.1f}")
        if "1" not in skip:
            step_costs(python, native, args.steps)
        if "2" not in skip:
            solve_times(python, native, SCENARIOS)
        if "3" not in skip:
            closed_loop(python, native, SCENARIOS[0], args.repeat)
            step_breakdown(native, SCENARIOS[0], args.repeat)
        if "4" not in skip:
            sweep(python, native, SCENARIOS, args.sweep_variants)


if __name__ == "__main__":
    main()
