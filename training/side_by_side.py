"""`mil evaluate`'s first stage: the nets it has to train and the held-out sets it has to
build, side by side in ``jobs`` worker processes.

On a CPU, one net trained with 2 torch threads is far from twice as fast as with 1 (its
matrices are small: about 1.4x on the 2-core machine, docs/training.md "What takes how
long"), and building a held-out set (`mil synth` + `mil extract`) is single-threaded; so
``jobs`` processes, each net with ``threads // jobs`` torch threads, get through the
same work sooner. Each net is trained exactly as `mil train` trains it
(same seed, same settings, the thread count part of its cache key), so the result does
not depend on which process trained it or in what order.
"""
from __future__ import annotations

import multiprocessing
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class NetTask:
    """One net to train and where to save its checkpoint."""

    model: str
    seed: int
    train_config: object  # training.train.TrainConfig (model and seed set)
    path: Path


def net_threads(threads: int, jobs: int) -> int:
    """Torch threads per net when ``jobs`` processes share ``threads``."""
    return max(1, int(threads) // max(1, int(jobs)))


def _train(data_dir: Path, features, split_by: str, split_seed: int, task: NetTask) -> float:
    from training.dataset import load_dataset, split_events
    from training.train import save_checkpoint, train_model

    t0 = time.perf_counter()
    ds = load_dataset(data_dir, features)
    split = split_events(ds, by=split_by, seed=split_seed)
    res = train_model(ds, split, task.train_config, progress=False)
    save_checkpoint(res.checkpoint, task.path)
    return time.perf_counter() - t0


def _build(condition, heldout_dir: Path) -> float:
    from training.heldout import build_condition

    t0 = time.perf_counter()
    build_condition(condition, heldout_dir)
    return time.perf_counter() - t0


def train_name(model: str, seed: int) -> str:
    return f"train {model} seed {seed}"


def build_name(condition) -> str:
    return f"build held-out {condition.name}"


def run(nets: list[NetTask], conditions: list, heldout_dir: Path, *, data_dir: Path,
        features, split_by: str, split_seed: int, jobs: int,
        expected_s: dict[str, float] | None = None, progress: bool = True) -> dict[str, float]:
    """Train ``nets`` and build ``conditions`` (training.heldout.Condition) in ``jobs``
    processes, the longest first (``expected_s``: task name -> seconds it took last
    time; nets before held-out sets otherwise). Returns task name -> its seconds. The
    first task that fails raises its error here, after the others were cancelled."""
    expected = expected_s or {}
    tasks = [(train_name(t.model, t.seed), _train,
              (data_dir, features, split_by, split_seed, t)) for t in nets]
    tasks += [(build_name(c), _build, (c, heldout_dir)) for c in conditions]
    tasks.sort(key=lambda t: -expected.get(t[0], 1e9 if t[1] is _train else 1e8))
    done: dict[str, float] = {}
    t0 = time.perf_counter()
    # spawn, not fork: the parent has torch loaded, whose thread pools do not survive a fork
    with ProcessPoolExecutor(max_workers=min(jobs, len(tasks)),
                             mp_context=multiprocessing.get_context("spawn")) as pool:
        started = {pool.submit(fn, *args): (name, fn) for name, fn, args in tasks}
        pending = set(started)
        try:
            while pending:
                finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in finished:
                    name, _ = started[fut]
                    done[name] = fut.result()  # a worker's error is raised here
                    if progress:
                        print(f"mil evaluate:   {name}: {done[name]:.0f} s ({len(done)} of "
                              f"{len(tasks)} done, {time.perf_counter() - t0:.0f} s into "
                              f"this stage)", file=sys.stderr, flush=True)
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise
    return done


def prepare(cfg, ds, split, reused: dict, nets: list[str], jobs: int, clock) -> dict:
    """What `mil evaluate` must train or build before scoring, side by side when ``jobs``
    > 1 and there are two tasks or more; returns (model, seed) -> checkpoint path of each
    net trained here (the cached path when the model cache is on)."""
    from dataclasses import replace

    from training import eval_cache
    from training.heldout import CONDITIONS, is_built

    todo: list[NetTask] = []
    for seed in cfg.seeds:
        for m in nets:
            if (m, seed) in reused:
                continue
            train_cfg = replace(cfg.train, model=m, seed=seed)
            cached = eval_cache.cached_model(ds.data_hash, split.as_dict(), train_cfg,
                                             cfg.model_cache)
            if cached is None:  # no cache: where the evaluation keeps its checkpoints
                todo.append(NetTask(m, seed, train_cfg, Path(cfg.out_dir) / "checkpoints"
                                    / f"{m}_seed{seed}.pt"))
            elif not cached.is_file():
                todo.append(NetTask(m, seed, train_cfg, cached))
    builds = [c for c in CONDITIONS if not is_built(c, cfg.heldout_dir)] if cfg.heldout else []
    if jobs < 2 or len(todo) + len(builds) < 2:
        return {}  # nothing to share out: trained and built in turn, as they come
    clock.start(STAGE, f" ({len(todo)} nets, {len(builds)} held-out sets, {jobs} processes)")
    times = run(todo, builds, cfg.heldout_dir, data_dir=cfg.data_dir, features=cfg.features,
                split_by=cfg.split_by, split_seed=cfg.split_seed, jobs=jobs,
                expected_s=clock.last, progress=cfg.progress)
    for name, seconds in times.items():
        clock.record(name, seconds)
    return {(t.model, t.seed): t.path for t in todo}


STAGE = "training and held-out sets"


def default_jobs(device: str) -> int:
    """Processes for :func:`prepare`: every core on a CPU; one on a GPU."""
    import os

    from training.train import pick_device

    return 1 if str(pick_device(device)) != "cpu" else max(1, os.cpu_count() or 1)
