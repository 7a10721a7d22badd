"""Fan scenarios × systems out to worker processes (local pool) or a Dask cluster.

A :class:`Job` is one scenario under one system. :func:`run_job` simulates it (mil.master),
judges it (mil.criteria) and returns a plain, JSON-friendly :class:`JobResult` dict; it is
what a worker executes, so everything it needs travels with the job (the scenario object,
the system file's text, the FMU paths and hashes; FMU bytes too when workers run on
other machines).

:func:`run_jobs` calls ``on_result`` in the parent as each job finishes (so the report can be
written incrementally), survives a crashing worker (its jobs become ERROR results) and on
Ctrl-C cancels what has not started and returns what finished.
"""
from __future__ import annotations

import math
import os
import tempfile
import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Signals kept for the per-scenario plots (canonical names, mil.criteria.SIGNALS).
PLOT_SIGNALS = ("t_s", "gap_m", "pv_d_m", "v_mps", "v_human_mps", "pv_v_mps", "leader_v_mps",
                "a_mps2", "a_cmd_mps2", "a_pred_mps2", "a_human_mps2", "ttc_s", "thw_s",
                "has_target", "pv_in_lane", "collision")

PASS, FAIL, ERROR = "PASS", "FAIL", "ERROR"


@dataclass
class Job:
    """One scenario under one system."""

    index: int
    scenario: object  # mil.scenario.Scenario (validated in the parent)
    scenario_hash: str
    system_name: str
    system_path: str
    system_text: str  # the system file as read by the parent
    fmu_paths: dict[str, str]
    fmu_hashes: dict[str, str]
    seed: int = 0

    @property
    def key(self) -> str:
        return f"{self.scenario.name}@{self.system_name}"


# --- executed in the worker -------------------------------------------------------------

_COSIMS: dict[tuple, object] = {}
_BLOB_DIR: Path | None = None


def _fmu_paths_here(job: Job, blobs: Mapping[str, bytes] | None) -> dict[str, str]:
    """FMU paths usable in this process: the job's, or written from shipped bytes."""
    global _BLOB_DIR
    from mil.master import file_sha256

    paths = {}
    for name, path in job.fmu_paths.items():
        sha = job.fmu_hashes[name]
        p = Path(path)
        if p.is_file() and (blobs is None or file_sha256(p) == sha):
            paths[name] = str(p)
            continue
        if blobs is None or name not in blobs:
            raise FileNotFoundError(f"FMU {name} not found at {path} on this worker")
        if _BLOB_DIR is None:
            import shutil
            from multiprocessing import util

            _BLOB_DIR = Path(tempfile.mkdtemp(prefix="mil-fmu-blobs-"))
            util.Finalize(None, shutil.rmtree, args=(str(_BLOB_DIR), True), exitpriority=10)
        q = _BLOB_DIR / f"{name}-{sha[:16]}.fmu"
        if not q.exists():
            q.write_bytes(blobs[name])
        paths[name] = str(q)
    return paths


def _cosim(job: Job, blobs: Mapping[str, bytes] | None):
    """This process's CoSimulation for the job's system (FMUs extracted once, reused)."""
    from mil.master import CoSimulation
    from mil.system import parse_system_text

    key = (job.system_path, job.system_text, tuple(sorted(job.fmu_hashes.items())))
    if key not in _COSIMS:
        system = parse_system_text(job.system_text, job.system_path)
        _COSIMS[key] = CoSimulation(system, _fmu_paths_here(job, blobs))
    return _COSIMS[key]


def run_job(job: Job, blobs: Mapping[str, bytes] | None = None) -> dict | None:
    """Simulate and judge one job; never raises for a simulation problem (status ERROR).

    None when Ctrl-C stopped the run before it finished."""
    from mil.criteria import Trace, evaluate

    t0, cpu0 = time.perf_counter(), time.process_time()
    sc = job.scenario
    base = {
        "index": job.index,
        "scenario": sc.name,
        "system": job.system_name,
        "scenario_file": str(sc.path) if sc.path else None,
        "scenario_hash": job.scenario_hash,
        "description": sc.description,
        "lane_change_time_s": float(sc.source.lane_change_time_s),
        "duration_s": float(sc.duration_s),
        "step_size_s": float(sc.step_size_s),
        "worker_pid": os.getpid(),
    }
    try:
        cosim = _cosim(job, blobs)
        res = cosim.run(sc)
    except Exception as exc:  # noqa: BLE001 - whatever broke, this job is an ERROR
        return {**base, "status": ERROR, "message": f"{type(exc).__name__}: {exc}",
                "verdicts": [_error_verdict(n, "not judged: the run did not start")
                             for n in sc.criteria],
                "metrics": {}, "series": {}, "log": traceback.format_exc().splitlines()[-20:],
                "wall_s": time.perf_counter() - t0, "sim_wall_s": 0.0, "steps": 0,
                "simulated_s": 0.0}
    if res.status == "interrupted":
        return None  # unfinished: not a result
    trace = Trace(_with_scenario_signals(res.signals, sc, len(res.t_s)), float(sc.step_size_s),
                  float(sc.source.lane_change_time_s))
    if res.status == "ok":
        verdicts = [v.to_dict() for v in evaluate(trace, sc.criteria)]
        statuses = {v["status"] for v in verdicts}
        status = ERROR if ERROR in statuses else FAIL if FAIL in statuses else PASS
        message = "; ".join(_verdict_text(v) for v in verdicts if v["status"] != PASS)
    else:
        verdicts = [_error_verdict(n, f"not judged: {res.message}") for n in sc.criteria]
        status, message = ERROR, res.message
    metrics = {v["name"]: v["value"] for v in verdicts if v["status"] != ERROR}
    return {
        **base,
        "status": status,
        "message": message,
        "verdicts": verdicts,
        "metrics": metrics,
        "series": _series_for_plot(trace.signals),
        "outputs": {"t_s": res.t_s, **res.outputs},  # every output; the report writes a CSV
        "log": res.log[-50:],
        "wall_s": time.perf_counter() - t0,
        "cpu_s": time.process_time() - cpu0,
        "sim_wall_s": res.wall_s,
        "steps": res.steps,
        "simulated_s": res.steps * float(sc.step_size_s),
    }


def _verdict_text(v: dict) -> str:
    """One line for a verdict that did not pass: name, value, requirement, note."""
    if v["status"] == ERROR:
        return f"{v['name']}: {v['message']}"
    value, thr = v["value"], v["threshold"]
    value = f"{value:.3g}" if isinstance(value, float) else str(value)
    thr = f"{thr:.3g}" if isinstance(thr, float) else str(thr)
    text = f"{v['name']} = {value} {v['unit']} (required {v['comparison']} {thr})"
    return text + (f" – {v['message']}" if v["message"] else "")


def _error_verdict(name: str, message: str) -> dict:
    return {"name": name, "status": ERROR, "value": None, "threshold": None,
            "comparison": "", "unit": "", "message": message}


def _with_scenario_signals(signals: Mapping[str, np.ndarray], sc, rows: int) -> dict:
    out = dict(signals)
    traj = sc.trajectory
    for name, col in (("leader_v_mps", "leader_v_mps"), ("pv_v_mps", "pv_v_mps"),
                      ("pv_in_lane", "pv_in_lane"), ("a_human_mps2", "sv_a_mps2"),
                      ("v_human_mps", "sv_v_mps")):
        if name not in out and col in traj.columns:
            out[name] = traj[col].to_numpy(dtype=float)[:rows]
    return out


def _series_for_plot(signals: Mapping[str, np.ndarray]) -> dict[str, list]:
    from fmus.plant.plant_core import TIME_SENTINEL_S

    out: dict[str, list] = {}
    has = signals.get("has_target")
    for name in PLOT_SIGNALS:
        if name not in signals:
            continue
        x = np.asarray(signals[name], dtype=float)
        if name in ("ttc_s", "thw_s"):  # the plant's "undefined" sentinel → no point
            x = np.where(x >= TIME_SENTINEL_S, np.nan, x)
        if name in ("gap_m", "ttc_s", "thw_s") and has is not None and len(has) == len(x):
            x = np.where(np.asarray(has) > 0.5, x, np.nan)  # no vehicle ahead: no value
        out[name] = [None if not math.isfinite(v) else round(float(v), 4) for v in x]
    return out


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
        from mil import master

        self._event.set()
        master.request_stop()  # in-process runs (workers=0) stop between steps

    def is_set(self) -> bool:
        return self._event.is_set()

    def on_sigint(self):
        import contextlib
        import signal
        import threading

        from mil import master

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


def _crash_result(job: Job, message: str) -> dict:
    sc = job.scenario
    return {
        "index": job.index, "scenario": sc.name, "system": job.system_name,
        "scenario_file": str(sc.path) if sc.path else None, "scenario_hash": job.scenario_hash,
        "description": sc.description,
        "lane_change_time_s": float(sc.source.lane_change_time_s),
        "duration_s": float(sc.duration_s), "step_size_s": float(sc.step_size_s),
        "status": ERROR, "message": message,
        "verdicts": [_error_verdict(n, f"not judged: {message}") for n in sc.criteria],
        "metrics": {}, "series": {}, "log": [], "wall_s": 0.0, "sim_wall_s": 0.0,
        "steps": 0, "simulated_s": 0.0, "worker_pid": None,
    }


def _worker_init() -> None:
    """Worker initializer: Ctrl-C is the parent's to handle (it stops the workers)."""
    import signal

    os.setpgrp()  # the terminal's Ctrl-C goes to the foreground group, not to us
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    import mil._worker_env  # noqa: F401 - for spawn; forkserver workers have it preloaded


#: What the forkserver imports once, before it forks workers: each worker then starts
#: without importing numpy, fmpy and CasADi itself (~0.15 s of its start-up).
WORKER_PRELOAD = ("mil._worker_env", "mil.runner", "mil.master", "mil.criteria", "casadi")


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
                done(_crash_result(job, f"worker failed: {type(exc).__name__}: {exc}"))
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
            done(_crash_result(left[0], "the worker process crashed while running this "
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
                    done(_crash_result(job, f"Dask task failed: {type(exc).__name__}: {exc}"))
            time.sleep(0.05)
    finally:
        client.close()


# --- the whole `mil run` ------------------------------------------------------------------


@dataclass
class RunSummary:
    out_dir: Path
    index_html: Path
    results: list[dict]
    interrupted: bool
    input_errors: list[dict]
    exit_code: int

    def text(self) -> str:
        n = len(self.results)
        c = {s: sum(r["status"] == s for r in self.results) for s in (PASS, FAIL, ERROR)}
        rate = f"{100 * c[PASS] / n:.1f} %" if n else "–"
        head = "interrupted: " if self.interrupted else ""
        extra = f", {len(self.input_errors)} bad input files" if self.input_errors else ""
        lines = [f"{head}{n} runs: {c[PASS]} passed, {c[FAIL]} failed, {c[ERROR]} errors "
                 f"(pass rate {rate}){extra}"]
        systems = sorted({r["system"] for r in self.results})
        if len(systems) > 1:
            for name in systems:
                rs = [r for r in self.results if r["system"] == name]
                k = {s: sum(r["status"] == s for r in rs) for s in (PASS, FAIL, ERROR)}
                lines.append(f"  {name}: {k[PASS]} passed, {k[FAIL]} failed, {k[ERROR]} errors "
                             f"of {len(rs)}")
        return "\n".join(lines)


def expand_patterns(patterns: list[str]) -> list[Path]:
    """Scenario files named by paths, folders (their *.yaml) or glob patterns, sorted."""
    import glob

    from mil.errors import InputError

    files: list[Path] = []
    for pat in patterns:
        p = Path(pat)
        if p.is_dir():
            found = sorted(p.glob("*.yaml")) + sorted(p.glob("*.yml"))
        elif any(ch in pat for ch in "*?["):
            found = [Path(x) for x in sorted(glob.glob(pat)) if Path(x).is_file()]
        else:
            found = [p] if p.is_file() else []
            if not found:
                raise InputError("no such scenario file", file=pat)
        if not found:
            raise InputError("matches no scenario file", file=pat)
        files += found
    seen, out = set(), []
    for f in files:
        key = f.resolve()
        if key not in seen:
            seen.add(key)
            out.append(f)
    return out


def _default_out_dir() -> Path:
    from datetime import datetime, timezone

    base = Path("reports") / datetime.now(timezone.utc).strftime("run-%Y%m%d-%H%M%S")
    out, k = base, 2
    while out.exists():
        out, k = Path(f"{base}-{k}"), k + 1
    return out


@dataclass
class Plan:
    """Everything checked and ready: the jobs, the report's header, the output folder."""

    jobs: list[Job]
    info: object  # mil.report.RunInfo
    out_dir: Path
    input_errors: list[dict]


def prepare(patterns: list[str], *, systems: list[str] | None = None,
            out_dir: str | Path | None = None, fmu_dir: str | Path | None = None,
            fmu_paths: Mapping[str, str | Path] | None = None, keep_going: bool = False,
            command: list[str] | None = None) -> Plan:
    """Load and check every input, build the FMUs the systems need, plan the jobs.

    Nothing is written but the FMU build cache: malformed scenario or system files, unknown
    systems and scenario references a system cannot resolve raise one ValidationError
    listing every problem (exit code 2), unless ``keep_going`` (malformed scenario files
    are then listed as input errors and the rest runs).
    """
    from mil.errors import Problem, ValidationError
    from mil.master import CoSimulation, file_sha256, scenario_hash
    from mil.report import RunInfo
    from mil.scenario import load_scenarios
    from mil.system import FmuInterface, load_system, system_path

    files = expand_patterns(patterns)
    scenarios, errors = load_scenarios(files)
    problems = [p for e in errors for p in e.problems]
    by_name: dict[str, str] = {}
    unique = []
    for sc in scenarios:  # names key the report pages and the JUnit test cases
        if sc.name in by_name:
            problems.append(Problem(str(sc.path), "name", f"scenario name {sc.name!r} is "
                                    f"also used by {by_name[sc.name]}", "unique names"))
        else:
            by_name[sc.name] = str(sc.path)
            unique.append(sc)
    scenarios = unique
    input_errors = [{"file": p.file, "message": str(p)} for p in problems]

    names = list(dict.fromkeys(systems)) if systems else sorted({s.controller for s in scenarios})
    sys_problems: list[Problem] = []
    parsed = {}
    for name in names:
        try:
            parsed[name] = load_system(system_path(name))  # the document alone
        except ValidationError as exc:
            sys_problems += exc.problems
        except Exception as exc:  # noqa: BLE001 - unknown system name, unreadable file
            where = "--system" if systems else "controller"
            sys_problems.append(Problem(str(name), where, str(exc)))
    seen: dict[str, str] = {}
    for s in parsed.values():
        if s.name in seen:
            sys_problems.append(Problem(str(s.path), "name", f"system name {s.name!r} is also "
                                        f"used by {seen[s.name]}", "distinct system names"))
        seen[s.name] = str(s.path)
    if sys_problems or (problems and not keep_going):
        raise ValidationError(problems + sys_problems)

    if fmu_paths is None:
        fmu_paths = _build_fmus(fmu_dir, {f.fmu for s in parsed.values()
                                          for f in s.fmus.values()})
    fmu_paths = {k: Path(v) for k, v in fmu_paths.items()}
    interfaces = {n: FmuInterface.read(n, p) for n, p in fmu_paths.items()}
    loaded = {}
    for name, s in parsed.items():
        try:
            loaded[name] = load_system(s.path, interfaces)
        except ValidationError as exc:
            sys_problems += exc.problems
    if sys_problems:
        raise ValidationError(sys_problems)

    # Bind every scenario to every system now: a reference the scenario cannot satisfy is
    # bad input, found before anything is written.
    cosims = {name: CoSimulation(s, fmu_paths) for name, s in loaded.items()}
    pairs = [(sc, name) for sc in scenarios for name in (names if systems else [sc.controller])]
    bind_problems: list[Problem] = []
    for sc, name in pairs:
        try:
            cosims[name].bind(sc)
        except ValidationError as exc:
            bind_problems += exc.problems
    if bind_problems:
        raise ValidationError(bind_problems)

    fmu_hashes = {n: file_sha256(p) for n, p in fmu_paths.items()}
    needed = {name: sorted({f.fmu for f in s.fmus.values()}) for name, s in loaded.items()}
    jobs = []
    for k, (sc, name) in enumerate(pairs):
        s = loaded[name]
        jobs.append(Job(k, sc, scenario_hash(sc), s.name, str(s.path),
                        Path(s.path).read_text(encoding="utf-8"),
                        {n: str(fmu_paths[n]) for n in needed[name]},
                        {n: fmu_hashes[n] for n in needed[name]}))
    out = Path(out_dir) if out_dir else _default_out_dir()
    used = sorted({n for ns in needed.values() for n in ns})
    fmu_info = {n: {"path": str(fmu_paths[n]), "sha256": fmu_hashes[n]} for n in used}
    predictor_meta = _predictor_meta(fmu_paths["predictor"]) if "predictor" in used else {}
    if predictor_meta:
        fmu_info["predictor"]["model"] = predictor_meta
    info = RunInfo(
        name=out.name, command=command or ["mil", "run", *map(str, patterns)],
        systems={s.name: {"path": str(s.path), "sha256": file_sha256(Path(s.path)),
                          "description": s.description} for s in loaded.values()},
        fmus=fmu_info, seed=int(predictor_meta.get("seed", 0)),
        input_errors=input_errors, planned=len(jobs))
    return Plan(jobs, info, out, input_errors)


def _predictor_meta(path: Path) -> dict:
    """Provenance of the predictor's weights (resources/lstm/meta.json inside the FMU)."""
    import json
    import zipfile

    try:
        with zipfile.ZipFile(path) as z:
            meta = json.loads(z.read("resources/lstm/meta.json"))
    except (KeyError, OSError, ValueError, zipfile.BadZipFile):
        return {}
    keep = ("architecture", "seed", "data_hash", "trained", "sample_time_s", "history")
    return {k: meta[k] for k in keep if k in meta}


def _build_fmus(out_dir: str | Path | None, names: set[str]) -> dict[str, Path]:
    """Build (or reuse, cached by content hash) just the FMUs the systems use."""
    from fmus import build

    known = [n for n in build.FMU_NAMES if n in names]
    results = build.build_all_results(None if out_dir is None else Path(out_dir), names=known)
    return {r.name: r.path for r in results}


def execute(plan: Plan, *, workers: int | None = None, scheduler: str | None = None,
            progress: bool = True, report_interval_s: float = 2.0) -> RunSummary:
    """Run a plan's jobs and write the report as they finish; the exit code of `mil run`."""
    from mil.errors import EXIT_BAD_INPUT, EXIT_ERROR, EXIT_FAIL, EXIT_INTERRUPTED, EXIT_OK
    from mil.report import ReportWriter

    if scheduler:
        _check_scheduler(scheduler)  # before anything is written
    writer = ReportWriter(plan.out_dir, plan.info, interval_s=report_interval_s)
    results, interrupted = run_jobs(plan.jobs, workers=workers, scheduler=scheduler,
                                    on_result=writer.add, progress=progress)
    index = writer.finish("interrupted" if interrupted else "complete")
    statuses = {r["status"] for r in results}
    if interrupted:
        code = EXIT_INTERRUPTED
    elif plan.input_errors:
        code = EXIT_BAD_INPUT
    elif ERROR in statuses:
        code = EXIT_ERROR
    elif FAIL in statuses:
        code = EXIT_FAIL
    else:
        code = EXIT_OK
    return RunSummary(plan.out_dir, index, results, interrupted, plan.input_errors, code)


def _check_scheduler(address: str) -> None:
    from distributed import Client

    from mil.errors import InputError

    try:
        Client(address, timeout="10s").close()
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"cannot reach the Dask scheduler at {address!r}: {exc}",
                         field="--scheduler") from None


def verify(patterns: list[str], *, systems: list[str] | None = None,
           out_dir: str | Path | None = None, workers: int | None = None,
           scheduler: str | None = None, fmu_dir: str | Path | None = None,
           fmu_paths: Mapping[str, str | Path] | None = None, keep_going: bool = False,
           progress: bool = True, command: list[str] | None = None,
           report_interval_s: float = 2.0) -> RunSummary:
    """Everything `mil run` does: :func:`prepare` (load, check, build), then :func:`execute`
    (simulate, judge, report). Arguments map 1:1 to the command's options."""
    plan = prepare(patterns, systems=systems, out_dir=out_dir, fmu_dir=fmu_dir,
                   fmu_paths=fmu_paths, keep_going=keep_going, command=command)
    return execute(plan, workers=workers, scheduler=scheduler, progress=progress,
                   report_interval_s=report_interval_s)
