"""Fan jobs out to local worker processes or a Dask cluster (the parent's side).

:func:`run_jobs` calls ``on_result`` in the parent as each job finishes (so the report can be
written incrementally), survives a crashing worker (its jobs become ERROR results) and on
Ctrl-C cancels what has not started and returns what finished.
"""
from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path

from mil.sim.jobs import Job, crash_result, run_job

# --- executed in the parent -------------------------------------------------------------


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def run_jobs(jobs: list[Job], *, workers: int | None = None, scheduler: str | None = None,
             on_result: Callable[[dict], None] | None = None,
             progress: bool = True) -> tuple[list[dict], bool]:
    """Run every job; returns (results in job order, interrupted?).

    ``workers``: local worker processes (default: all cores); 0 runs the jobs in this
    process (no isolation: a crash or Ctrl-C reaches the models).
    ``scheduler``: address of a Dask scheduler (``tcp://host:8786``) to run on instead.
    """
    from tqdm import tqdm

    results: dict[int, dict] = {}
    bar = tqdm(total=len(jobs), unit="run", disable=not progress, dynamic_ncols=True)

    def done(r: dict) -> None:
        results[r["index"]] = r
        bar.update(1)
        bar.set_postfix_str(f"{r['scenario']} {r['status']}", refresh=False)
        if on_result is not None:
            on_result(r)

    stop = _StopFlag()
    try:
        with stop.on_sigint():
            if scheduler:
                _run_dask(jobs, scheduler, done, stop)
            elif workers == 0:  # in this process (debugging, benchmarks)
                for job in jobs:
                    r = None if stop.is_set() else run_job(job)
                    if r is None:
                        break
                    done(r)
            else:
                _run_pool(jobs, workers or default_workers(), done, stop)
    except KeyboardInterrupt:  # a second Ctrl-C, or one outside the main thread's handler
        stop.set()
    finally:
        bar.close()
    return [results[j.index] for j in jobs if j.index in results], stop.is_set()


class _StopFlag:
    """Ctrl-C asks the run to stop: finished results are kept, nothing new is started.

    Ctrl-C must not reach the models: the FMUs run Python code in the interpreter that
    hosts them (pythonfmu), where a KeyboardInterrupt becomes an FMU error, and OSQP
    catches SIGINT itself and fails the solve. So the simulations run in worker processes
    in their own process group (the terminal's Ctrl-C does not reach them), and in this
    process SIGINT only sets this flag: the first stops the run (the workers are
    terminated, finished results kept), a second one raises KeyboardInterrupt.
    """

    def __init__(self):
        import threading

        self._event = threading.Event()

    def set(self) -> None:
        from mil.sim import master

        self._event.set()
        master.request_stop()  # in-process runs (workers=0) stop between steps

    def is_set(self) -> bool:
        return self._event.is_set()

    def on_sigint(self):
        import contextlib
        import signal
        import threading

        from mil.sim import master

        @contextlib.contextmanager
        def guard():
            if threading.current_thread() is not threading.main_thread():
                yield
                return

            def on_int(_sig, _frame):
                if self.is_set():
                    raise KeyboardInterrupt
                self.set()

            previous = signal.signal(signal.SIGINT, on_int)
            try:
                yield
            finally:
                signal.signal(signal.SIGINT, previous)
                master.clear_stop()

        return guard()


def _worker_init() -> None:
    """Worker initializer: Ctrl-C is the parent's to handle (it stops the workers)."""
    import signal

    os.setpgrp()  # the terminal's Ctrl-C goes to the foreground group, not to us
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    import mil.sim.worker_env  # noqa: F401 - for spawn; forkserver workers have it preloaded


#: What the forkserver imports once, before it forks workers: each worker then starts
#: without importing numpy, fmpy and CasADi itself (~0.15 s of its start-up).
WORKER_PRELOAD = ("mil.sim.worker_env", "mil.sim.jobs", "mil.sim.master", "mil.criteria",
                  "casadi")


def _run_pool(jobs: list[Job], workers: int, done: Callable[[dict], None],
              stop: _StopFlag) -> None:
    """Local process pool; a crashed worker costs only the job it was running.

    A worker that dies (segfault, os._exit, OOM kill) breaks the whole pool and fails every
    unfinished future, so the culprit is unknown. The unfinished jobs are then rerun in a
    one-worker pool, where jobs run in order: when that one breaks, the first unfinished
    job is the one that crashed it (reported as ERROR) and the rest go on.
    """
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    # forkserver: workers start from a clean process (no threads or FMU libraries of the
    # parent inherited) and cheaper than spawn.
    methods = mp.get_all_start_methods()
    ctx = mp.get_context("forkserver" if "forkserver" in methods else "spawn")
    if ctx.get_start_method() == "forkserver":
        ctx.set_forkserver_preload(list(WORKER_PRELOAD))  # no effect once it runs
    pending, isolate = list(jobs), False
    while pending:
        pool = ProcessPoolExecutor(max_workers=1 if isolate else min(workers, len(pending)),
                                   mp_context=ctx, initializer=_worker_init)
        futures = [(pool.submit(run_job, job), job) for job in pending]
        job_of = {fut: job for fut, job in futures}
        reported: set[int] = set()
        broken = False

        def report(fut, job, reported: set[int] = reported) -> bool:
            """Report a finished future; False when it died with the pool."""
            try:
                done(fut.result())
            except BrokenProcessPool:
                return False
            except Exception as exc:  # noqa: BLE001 - e.g. a result that does not unpickle
                done(crash_result(job, f"worker failed: {type(exc).__name__}: {exc}"))
            reported.add(job.index)
            return True

        waiting = set(job_of)
        while waiting and not broken and not stop.is_set():
            finished, waiting = wait(waiting, timeout=0.2, return_when=FIRST_COMPLETED)
            for fut in sorted(finished, key=lambda f: job_of[f].index):
                if not report(fut, job_of[fut]):
                    broken = True
        if stop.is_set():  # Ctrl-C: keep what finished, stop the workers now
            procs = list((getattr(pool, "_processes", None) or {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for proc in procs:
                proc.terminate()
            for proc in procs:
                proc.join(timeout=5)
            return
        pool.shutdown(wait=True, cancel_futures=True)
        if not broken:
            return
        for fut, job in futures:  # results that arrived before the break still count
            if job.index not in reported and fut.done() and fut.exception() is None:
                report(fut, job)
        left = [job for _, job in futures if job.index not in reported]
        if isolate and left:
            done(crash_result(left[0], "the worker process crashed while running this "
                                        "scenario (segfault, kill or os._exit)"))
            left = left[1:]
        pending, isolate = left, True


def _run_dask(jobs: list[Job], address: str, done: Callable[[dict], None],
              stop: _StopFlag) -> None:
    from distributed import Client, as_completed

    client = Client(address, timeout="20s")
    try:
        # Ship the FMUs' bytes once, for workers on machines that do not share this file
        # system (used only where a path is missing or differs).
        blobs = {n: Path(p).read_bytes() for job in jobs for n, p in job.fmu_paths.items()}
        blob_future = client.scatter(blobs, broadcast=True) if blobs else None
        futures = [client.submit(run_job, job, blob_future, key=f"mil-{job.index}-{job.key}",
                                 pure=False) for job in jobs]
        by_key = {f.key: j for f, j in zip(futures, jobs, strict=True)}
        pending = as_completed(futures)
        while not pending.is_empty():
            if stop.is_set():
                client.cancel(futures)
                return
            for fut in pending.next_batch(block=False):
                job = by_key[fut.key]
                try:
                    done(fut.result())
                except Exception as exc:  # noqa: BLE001 - a worker died or the task failed
                    done(crash_result(job, f"Dask task failed: {type(exc).__name__}: {exc}"))
            time.sleep(0.05)
    finally:
        client.close()


