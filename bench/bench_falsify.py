"""CMA-ES against uniform random search: simulations to the first falsification.

For one system (default the shipped `mpc`) and one property (default the shipped cut-in
safety spec), both optimizers run with the same budget on the same seeds, side by side
in one run; prints per seed the simulations to the first falsification, then the
falsification rate and the median (unfalsified runs count as "more than the budget"),
and the ratio random / CMA-ES. Each search runs in-process (workers=0, no pool start-up
per batch); the searches themselves are spread over ``--procs`` processes.

    python bench/bench_falsify.py --budget 150 --seeds 10
"""
from __future__ import annotations

import argparse
import math
import statistics
import time
from concurrent.futures import ProcessPoolExecutor


def _one(task: tuple[str, str | None, str, int, int]) -> tuple[str, int, int | None, float, float]:
    from mil.falsify.search import falsify

    system, spec, optimizer, seed, budget = task
    t0 = time.perf_counter()
    r = falsify(system, spec=spec, budget=budget, optimizer=optimizer, seed=seed,
                workers=0, write=False, progress=False)
    return optimizer, seed, r.first_falsified, r.min_robustness, time.perf_counter() - t0


def _median(firsts: list[int | None], budget: int) -> float:
    """Median simulations to the first falsification; an unfalsified run is > budget."""
    return statistics.median([f if f is not None else math.inf for f in firsts])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--system", default="mpc")
    ap.add_argument("--spec", default=None, help="spec file (default: the shipped one)")
    ap.add_argument("--budget", type=int, default=150)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--procs", type=int, default=2)
    args = ap.parse_args(argv)

    from mil.falsify.runner import SystemRunner

    SystemRunner.load(args.system)  # build the FMUs once, before the processes start
    tasks = [(args.system, args.spec, opt, seed, args.budget)
             for seed in range(args.seeds) for opt in ("random", "cma")]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.procs) as pool:
        rows = list(pool.map(_one, tasks))
    wall = time.perf_counter() - t0
    res = {(o, s): (f, m, w) for o, s, f, m, w in rows}
    print(f"system {args.system}, spec {args.spec or 'default'}, budget {args.budget}, "
          f"{args.seeds} seeds, {wall:.0f} s wall")
    print(f"{'seed':>4}  {'random: sims':>12} {'min rob':>8}  {'cma: sims':>10} {'min rob':>8}")
    for s in range(args.seeds):
        fr, mr, _ = res[("random", s)]
        fc, mc, _ = res[("cma", s)]
        print(f"{s:>4}  {fr if fr else '-':>12} {mr:>8.3f}  {fc if fc else '-':>10} {mc:>8.3f}")
    summary = {}
    for opt in ("random", "cma"):
        firsts = [res[(opt, s)][0] for s in range(args.seeds)]
        n_f = sum(f is not None for f in firsts)
        med = _median(firsts, args.budget)
        summary[opt] = med
        shown = f"> {args.budget}" if math.isinf(med) else f"{med:g}"
        print(f"{opt:>6}: falsified {n_f}/{args.seeds} ({100 * n_f / args.seeds:.0f} %), median "
              f"simulations to first falsification {shown}")
    r, c = summary["random"], summary["cma"]
    if math.isinf(c):
        print("ratio random / cma: undefined (CMA-ES falsified fewer than half the seeds)")
    elif math.isinf(r):
        print(f"ratio random / cma: > {args.budget / c:.2f} (random falsified fewer than half "
              f"the seeds)")
    else:
        print(f"ratio random / cma: {r / c:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
