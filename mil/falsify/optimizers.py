"""Search strategies over the unit box [0, 1]^d: ask for a batch of points, tell their
objective values (robustness, to be minimised)."""
from __future__ import annotations

import math

import numpy as np

OPTIMIZERS = ("random", "cma")
#: CMA-ES initial step, in units of each parameter's range: a third of the box, so the
#: first generation already spreads over most of it (Hansen's advice: ~1/4-1/3 of it).
CMA_SIGMA0 = 0.3
#: Objective for a run that could not be simulated: worse than anything finite seen.
ERROR_PENALTY = 1.0e4


class RandomSearch:
    """Uniform random sampling (the ARCH-COMP falsification track's baseline)."""

    def __init__(self, dim: int, seed: int, batch: int):
        self.dim, self.batch = dim, max(1, batch)
        self.rng = np.random.default_rng(seed)

    def ask(self) -> list[np.ndarray]:
        return [self.rng.uniform(size=self.dim) for _ in range(self.batch)]

    def tell(self, points: list[np.ndarray], values: list[float]) -> None:
        pass


class CmaSearch:
    """CMA-ES (`cma`, Hansen) on the unit box, started at a seeded random point; restarts
    from a new random point when the strategy stops (converged without falsifying)."""

    def __init__(self, dim: int, seed: int, batch: int):
        self.dim = dim
        self.rng = np.random.default_rng(seed)
        self.seed = seed
        # cma's default population, whatever the batch: results must not depend on -j
        self.popsize = 4 + int(3 * math.log(max(dim, 1)))
        self.restarts = 0
        self._start()

    def _start(self) -> None:
        import warnings

        with warnings.catch_warnings():  # cma warns that matplotlib (plots) is missing
            warnings.simplefilter("ignore")
            import cma

        opts = {"bounds": [0.0, 1.0], "popsize": self.popsize, "verbose": -9,
                # cma treats seed 0 as "pick one": offset so every seed is reproducible
                "seed": 1 + self.seed + 1000 * self.restarts, "tolfun": 1e-6}
        self.es = cma.CMAEvolutionStrategy(self.rng.uniform(size=self.dim).tolist(),
                                           CMA_SIGMA0, opts)

    def ask(self) -> list[np.ndarray]:
        if self.es.stop():
            self.restarts += 1
            self._start()
        return [np.asarray(x, dtype=float) for x in self.es.ask()]

    def tell(self, points: list[np.ndarray], values: list[float]) -> None:
        clean = [ERROR_PENALTY if not math.isfinite(v) else min(v, ERROR_PENALTY)
                 for v in values]
        self.es.tell([p.tolist() for p in points], clean)


def make_optimizer(name: str, dim: int, seed: int, batch: int):
    return {"random": RandomSearch, "cma": CmaSearch}[name](dim, seed, batch)
