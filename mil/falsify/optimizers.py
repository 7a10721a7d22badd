"""Search strategies over the unit box [0, 1]^d: ask for a batch of points, tell their
objective values (robustness, to be minimised)."""
from __future__ import annotations

import math

import numpy as np

#: CMA-ES initial step, in units of each parameter's range: a third of the box, so the
#: first generation already spreads over most of it (Hansen's advice: ~1/4-1/3 of it).
CMA_SIGMA0 = 0.3
#: Objective for a run that could not be simulated: worse than anything finite seen.
ERROR_PENALTY = 1.0e4


class RandomSearch:
    """Uniform random sampling (the ARCH-COMP falsification track's baseline)."""

    log_scale = False  # uniform in the box itself

    def __init__(self, dim: int, seed: int, batch: int):
        self.dim, self.batch = dim, max(1, batch)
        self.rng = np.random.default_rng(seed)

    def ask(self) -> list[np.ndarray]:
        return [self.rng.uniform(size=self.dim) for _ in range(self.batch)]

    def tell(self, points: list[np.ndarray], values: list[float],
             formulas: list[list[float]] | None = None) -> None:
        pass


class RandomLogSearch(RandomSearch):
    """Uniform random sampling in the model-based optimizers' coordinates (gaps
    log-uniform): what their coordinates alone, without a model, are worth."""

    log_scale = True


class CmaSearch:
    """CMA-ES (`cma`, Hansen) on the unit box, started at a seeded random point; restarts
    from a new random point when the strategy stops (converged without falsifying)."""

    log_scale = True  # gaps in log coordinates (mil.falsify.cutin.LOG_SCALE_PARAMS)

    def __init__(self, dim: int, seed: int, batch: int = 0):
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

    def tell(self, points: list[np.ndarray], values: list[float],
             formulas: list[list[float]] | None = None) -> None:
        self.es.tell([p.tolist() for p in points], [_clean(v) for v in values])


def _clean(value: float) -> float:
    return ERROR_PENALTY if not math.isfinite(value) else min(value, ERROR_PENALTY)


class CmaBandit:
    """One CMA-ES per formula of the property, a UCB1 bandit choosing which one proposes
    the next generation (Zhang, Hasuo, Arcaini: "Multi-armed bandits for Boolean
    connectives in hybrid system falsification", CAV 2019).

    The property is a conjunction, so it is falsified as soon as any one formula is. Its
    robustness, the minimum over the formulas, is steered by whichever formula has the
    smallest margin even where that margin is flat (the ACC's settled time gap keeps the
    time-gap formula near one value over most of the box) while another formula's margin
    falls steadily towards a collision. Here each formula has its own CMA-ES on its own
    robustness; an arm's reward for a generation is the fraction of that formula's
    remaining margin (its best robustness so far, found by any arm: every simulation scores
    every formula) that the generation removed, in [0, 1] and free of the formula's unit,
    so the bandit plays the formulas whose search closes in on a violation.
    """

    log_scale = True

    def __init__(self, dim: int, seed: int, batch: int, n_formulas: int):
        self.arms = [CmaSearch(dim, seed + 7919 * k) for k in range(max(1, n_formulas))]
        self.pulls = [0] * len(self.arms)
        self.wins = [0.0] * len(self.arms)
        self.best = [math.inf] * len(self.arms)
        self.current = 0

    def _choose(self) -> int:
        for k, n in enumerate(self.pulls):
            if n == 0:
                return k  # play every arm once first
        total = sum(self.pulls)
        ucb = [w / n + math.sqrt(2.0 * math.log(total) / n)
               for w, n in zip(self.wins, self.pulls, strict=True)]
        return int(np.argmax(ucb))  # ties: the first formula

    def ask(self) -> list[np.ndarray]:
        self.current = self._choose()
        return self.arms[self.current].ask()

    def tell(self, points: list[np.ndarray], values: list[float],
             formulas: list[list[float]] | None = None) -> None:
        per_formula = formulas or [[v] * len(self.arms) for v in values]
        k = self.current
        before = self.best[k]
        for j in range(len(self.arms)):
            finite = [f[j] for f in per_formula if math.isfinite(f[j])]
            self.best[j] = min([self.best[j], *finite])
        self.pulls[k] += 1
        if math.isfinite(before) and before > 0:
            self.wins[k] += min(1.0, max(0.0, (before - self.best[k]) / before))
        self.arms[k].tell(points, [f[k] for f in per_formula])


def make_optimizer(name: str, dim: int, seed: int, batch: int, n_formulas: int = 1):
    if name == "cma_bandit":
        return CmaBandit(dim, seed, batch, n_formulas)
    return {"random": RandomSearch, "random_log": RandomLogSearch,
            "cma": CmaSearch}[name](dim, seed, batch)
