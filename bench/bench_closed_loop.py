"""Closed-loop speed: FMU loop vs in-process cores, and sweep scaling 1 vs 2 workers.

    python bench/bench_closed_loop.py [--scenario FILE] [--repeat 5] [--sweep 30]

1. Real-time factor (simulated s per wall s) of one scenario through the FMUs (mil.sim.master,
   fmpy) against the same loop calling the cores in-process (mil.sim.reference.run_in_process:
   the same schedule, the same code inside the FMUs, no FMI), per shipped system, medians
   of ``--repeat`` runs side by side, and ``mpc`` re-solving its QP at every step instead of
   on its 0.1 s sample clock. Targets: FMU loop ≥ 0.7× the in-process speed and ≥ 50× real
   time with the MPC.
2. Sweep throughput (runs per wall s) of ``--sweep`` scenario runs with 1 and 2 worker
   processes (mil.sim.pool.run_jobs, worker start-up included). Target: ≥ 1.7× with 2.

The predictor uses the shipped weights (fmus/predictor/resources) when they exist, else
untrained weights of the same shapes (same cost per step).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

# one BLAS thread, as in mil run's workers (before numpy loads): OpenBLAS's thread pool
# makes the Python controller's small products (the condensed QP's set-up) several times
# slower, and part 1 runs in this process
import mil.sim.worker_env  # noqa: E402,F401,I001


def build_fmus(out: Path) -> tuple[dict[str, Path], str]:
    from fmus.build import DEFAULT_PREDICTOR_RESOURCES, PREDICTOR_RESOURCE_FILES, build_all
    from fmus.predictor.predictor_core import write_random_resources

    trained = all((DEFAULT_PREDICTOR_RESOURCES / f).is_file() for f in PREDICTOR_RESOURCE_FILES)
    resources = None if trained else write_random_resources(out / "untrained", seed=3)
    return build_all(out, predictor_resources=resources), "trained" if trained else "untrained"


def _systems():
    """The shipped systems, plus ``mpc`` re-solving its QP at every 0.04 s step
    (``sample_period_s: 0``) as the reference for the MPC's own 0.1 s sample clock."""
    import yaml

    from mil.sim.system import SHIPPED_SYSTEMS, load_system, parse_system_text, system_path

    systems = [(name, load_system(name)) for name in SHIPPED_SYSTEMS]
    doc = yaml.safe_load(system_path("mpc").read_text())
    doc["fmus"]["controller"]["parameters"]["sample_period_s"] = 0.0
    systems.insert(1, ("mpc, QP every step", parse_system_text(yaml.safe_dump(doc), "mpc")))
    return systems


def realtime_factors(scenario_path: Path, fmus: dict[str, Path], repeat: int) -> None:
    from mil.scenario import load_scenario
    from mil.sim.master import CoSimulation
    from mil.sim.reference import run_in_process

    sc = load_scenario(scenario_path)
    print(f"\n1. one scenario: {sc.name} ({sc.duration_s:g} s at {sc.step_size_s:g} s steps), "
          f"median of {repeat}")
    print(f"{'system':19} {'FMU loop RTF':>13} {'in-process RTF':>15} {'FMU/in-process':>15}")
    for name, system in _systems():
        binding = CoSimulation(system, fmus).bind(sc)
        binding.simulate()  # warm-up: extraction, library loading, solver set-up
        run_in_process(binding)
        fmu_s, core_s = [], []
        for _ in range(repeat):  # interleaved, so both see the same machine load
            t0 = time.perf_counter()
            r = binding.simulate()
            fmu_s.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            run_in_process(binding)
            core_s.append(time.perf_counter() - t0)
            if r.status != "ok":
                raise SystemExit(f"{name}: {r.message}")
        sim_s = binding.n_steps * binding.h
        f, c = statistics.median(fmu_s), statistics.median(core_s)
        print(f"{name:19} {sim_s / f:12.1f}x {sim_s / c:14.1f}x {c / f:14.2f}x")


def sweep(scenarios: list[Path], fmus: dict[str, Path], runs: int, repeat: int) -> None:
    from mil.sim.plan import prepare
    from mil.sim.pool import run_jobs

    paths = [str(p) for p in scenarios]
    plan = prepare(paths, systems=["mpc"], fmu_paths=fmus,
                   out_dir=Path(tempfile.mkdtemp(prefix="mil-bench-")))
    jobs = (plan.jobs * (runs // len(plan.jobs) + 1))[:runs]
    for k, job in enumerate(jobs):  # distinct indices: each is its own run
        jobs[k] = type(job)(**{**job.__dict__, "index": k})
    sim_s = sum(j.scenario.duration_s for j in jobs)
    print(f"\n2. sweep: {runs} runs of the mpc system ({sim_s:.0f} simulated s), "
          f"median of {repeat}, worker start-up included")
    times: dict[int, list[float]] = {1: [], 2: []}
    cpu: dict[int, list[float]] = {1: [], 2: []}
    for _ in range(repeat):
        for workers in (1, 2):
            t0 = time.perf_counter()
            results, _ = run_jobs(jobs, workers=workers, progress=False)
            times[workers].append(time.perf_counter() - t0)
            bad = [r for r in results if r.status == "ERROR"]
            if bad:
                raise SystemExit(f"error: {bad[0].message}")
            cpu[workers] += [r.cpu_s for r in results]
    t1, t2 = statistics.median(times[1]), statistics.median(times[2])
    print(f"{'workers':>8} {'wall s':>8} {'runs/s':>8} {'CPU s per run':>14}")
    for w, t in ((1, t1), (2, t2)):
        print(f"{w:>8} {t:8.2f} {runs / t:8.2f} {statistics.median(cpu[w]):14.3f}")
    print(f"scaling 2 vs 1 workers: {t1 / t2:.2f}x (load average now "
          f"{__import__('os').getloadavg()[0]:.1f})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=None,
                        help="scenario for part 1 (default: the first shipped one)")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--sweep", type=int, default=30,
                        help="runs in the sweep (part 2; default: the 30 shipped scenarios, "
                             "the main job)")
    parser.add_argument("--sweep-repeat", type=int, default=3)
    args = parser.parse_args()
    shipped = sorted((ROOT / "scenarios").glob("*.yaml"))
    if not shipped and args.scenario is None:
        raise SystemExit("no scenarios in scenarios/; pass --scenario FILE")
    fmus, weights = build_fmus(Path(tempfile.mkdtemp(prefix="mil-bench-fmus-")))
    import os

    print(f"predictor weights: {weights}; load average {os.getloadavg()[0]:.1f} on "
          f"{os.cpu_count()} cores (scaling needs 2 idle cores)")
    realtime_factors(args.scenario or shipped[0], fmus, args.repeat)
    sweep(shipped[: max(1, min(len(shipped), args.sweep))] or [args.scenario], fmus,
          args.sweep, args.sweep_repeat)


if __name__ == "__main__":
    main()
