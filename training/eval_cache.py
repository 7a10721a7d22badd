"""`mil evaluate`'s trained-model cache and its per-stage progress with estimates.

**Model cache.** A net trained by `mil evaluate` is kept under the user cache folder
(``mil/user_cache.py``: ``$MIL_CACHE_DIR``, default ``~/.cache/mil``) in
``training/<model>_seed<N>-<key>.pt``; ``key`` hashes everything the trained weights
depend on: the data (its hash), the split (the event lists), every training setting
(model and seed included), the torch version and the source of the training code. The
same key later loads the checkpoint instead of training (checked like ``--checkpoints``);
anything changed gives another key. ``MIL_CACHE=0`` or ``mil evaluate --no-model-cache``
turns it off.

**Progress.** :class:`StageClock` prints one line per stage with the time the same stage
took last time (kept in ``training/stage_times.json`` in the cache folder) and the sum
of those for the stages still to come: an estimate from this machine's last run, or
"unknown" on a first run; never a guess.
"""
from __future__ import annotations

import hashlib
import json
import os
import sys
import time
from dataclasses import asdict
from pathlib import Path

from mil.user_cache import cache_root

HERE = Path(__file__).resolve().parent
#: The code a trained net depends on (its hash is part of the key).
TRAINING_SOURCES = ("train.py", "models.py", "dataset.py")
STAGE_TIMES_FILE = "stage_times.json"


def enabled(flag: bool = True) -> bool:
    return flag and os.environ.get("MIL_CACHE", "1") != "0"


def cache_dir() -> Path:
    return cache_root() / "training"


def model_key(data_hash: str, split: dict, train_config) -> str:
    """Hash of everything a trained net depends on (see the module docstring)."""
    import torch

    from fmus.predictor import predictor_features

    h = hashlib.sha256()
    doc = {"data_hash": data_hash, "split": split, "config": asdict(train_config),
           "torch": torch.__version__}
    h.update(json.dumps(doc, sort_keys=True, default=str).encode())
    for path in [HERE / n for n in TRAINING_SOURCES] + [Path(predictor_features.__file__)]:
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def model_path(model: str, seed: int, key: str) -> Path:
    return cache_dir() / f"{model}_seed{seed}-{key}.pt"


def cached_model(data_hash: str, split: dict, train_config, use: bool = True) -> Path | None:
    """Where the cache keeps the net ``train_config`` trains (its model and seed set) on
    this data and split; None when the cache is off (``use`` false or MIL_CACHE=0)."""
    if not enabled(use):
        return None
    return model_path(train_config.model, train_config.seed,
                      model_key(data_hash, split, train_config))


class StageClock:
    """Per-stage progress lines with estimates from the last run on this machine."""

    def __init__(self, stages: list[str], show: bool = True, remember: bool = True):
        self.stages = stages
        self.show = show
        self.remember = remember
        self.file = cache_dir() / STAGE_TIMES_FILE
        try:
            self.last: dict[str, float] = json.loads(self.file.read_text()) if remember else {}
        except (OSError, ValueError):
            self.last = {}
        self.times: dict[str, float] = {}
        self._t0 = time.perf_counter()
        self._current: str | None = None
        self._started = 0.0

    def start(self, name: str, note: str = "") -> None:
        self.finish()
        self._current, self._started = name, time.perf_counter()
        if not self.show:
            return
        i = self.stages.index(name) + 1 if name in self.stages else 0
        rest = self.stages[i - 1:] if i else [name]
        known = [self.last[s] for s in rest if s in self.last]
        if len(known) == len(rest):
            left = f"about {_fmt(sum(known))} left (this machine's last run)"
        else:
            left = "time left unknown (first run of some stage)"
        last = f"last time {_fmt(self.last[name])}" if name in self.last else "no earlier run"
        print(f"mil evaluate: [{i}/{len(self.stages)}] {name}{note}: {last}; {left}; "
              f"{_fmt(time.perf_counter() - self._t0)} so far", file=sys.stderr, flush=True)

    def record(self, name: str, seconds: float) -> None:
        """A task's time measured elsewhere (a worker process), kept like a stage's."""
        self.times[name] = seconds

    def finish(self) -> None:
        if self._current is not None:
            self.times[self._current] = time.perf_counter() - self._started
            self._current = None

    def save(self) -> dict[str, float]:
        """Record this run's stage times (for the next run's estimates); returns them."""
        self.finish()
        if self.remember:
            try:
                self.file.parent.mkdir(parents=True, exist_ok=True)
                self.file.write_text(json.dumps({**self.last, **self.times}, indent=1))
            except OSError:
                pass  # estimates are a convenience, never a reason to fail
        return dict(self.times)


def _fmt(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min"
