"""What a worker runs: one :class:`Job` (a scenario under a system) simulated by the master
and judged by the criteria, returned as a :class:`JobResult`.

Everything a job needs travels with it: the scenario object, the parsed system and the
interfaces of its FMUs (both checked once, in the parent: a worker neither re-reads the
system file nor re-checks the wiring), the FMU paths and hashes; FMU bytes too when workers
run on other machines.
"""
from __future__ import annotations

import math
import os
import shutil
import tempfile
import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from multiprocessing import util
from pathlib import Path

import numpy as np
import pandas as pd

from fmus.plant.plant_core import TIME_SENTINEL_S
from mil.criteria import CRITERIA, Trace, evaluate
from mil.criteria.base import (  # noqa: F401 (re-export)
    ERROR,
    FAIL,
    PASS,
    REQUIRED,
    run_status,
    verdict_text,
)
from mil.scenario.model import derived_series
from mil.sim.fmu_cache import file_sha256
from mil.sim.master import STORYBOARD_CUT, CoSimulation
from mil.sim.system import System
from mil.sim.wiring import FmuInterface

#: Signals kept for the per-scenario plots (canonical names, mil.criteria.SIGNALS).
PLOT_SIGNALS = ("t_s", "gap_m", "pv_d_m", "v_mps", "v_human_mps", "pv_v_mps", "leader_v_mps",
                "a_mps2", "a_cmd_mps2", "a_pred_mps2", "a_human_mps2", "ttc_s", "thw_s",
                "has_target", "pv_in_lane", "collision")



@dataclass
class Job:
    """One scenario under one system."""

    index: int
    scenario: object  # mil.scenario.Scenario (validated in the parent)
    scenario_hash: str
    system: System  # parsed and wiring-checked in the parent
    system_sha256: str  # of the system file: keys the worker's CoSimulation cache
    interfaces: dict[str, FmuInterface]  # FMU name -> interface the wiring was checked on
    fmu_paths: dict[str, str]
    fmu_hashes: dict[str, str]
    seed: int = 0
    #: keep the run's plot signals and every FMU output even when it passes (its trace CSV
    #: and page are written); a run that does not pass always keeps them
    keep_trace: bool = True

    @property
    def key(self) -> str:
        """``scenario@system``, unique within a run."""
        return f"{self.scenario.name}@{self.system.name}"


@dataclass
class JobResult:
    """The outcome of one job, as the report and ``results.json`` show it (:meth:`to_dict`).

    ``status`` PASS/FAIL/ERROR; ``verdicts`` one dict per criterion (mil.criteria
    ``Verdict.to_dict()``); ``metrics`` criterion name -> value of the verdicts judged;
    ``series`` the plot signals; ``outputs`` every FMU output by "instance.variable" (the
    report writes it to the trace CSV), None when the run did not get that far."""

    index: int
    scenario: str
    system: str
    scenario_file: str | None
    scenario_hash: str
    description: str
    lane_change_time_s: float
    duration_s: float
    step_size_s: float
    worker_pid: int | None
    status: str
    message: str
    verdicts: list[dict]
    warnings: list[str] = field(default_factory=list)  # advisory criteria not met
    collision: dict | None = None  # {t_s, impact_speed_mps} of the first contact
    metrics: dict[str, object] = field(default_factory=dict)
    series: dict[str, list] = field(default_factory=dict)
    outputs: dict[str, np.ndarray] | None = None
    log: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    cpu_s: float | None = None
    sim_wall_s: float = 0.0
    steps: int = 0
    simulated_s: float = 0.0
    #: OpenSCENARIO: every declared parameter's value (name -> value) and, for the runs of
    #: a variation file, its logical scenario (the file's stem); None for YAML scenarios
    parameters: dict[str, object] | None = None
    logical_scenario: str | None = None

    @classmethod
    def error(cls, job: Job, message: str, *, why_not_judged: str | None = None,
              worker_pid: int | None = None, **details) -> JobResult:
        """An ERROR result: every criterion "not judged: <why_not_judged or message>"."""
        why = why_not_judged or message
        return cls(**_job_fields(job), worker_pid=worker_pid, status=ERROR, message=message,
                   verdicts=[_error_verdict(n, f"not judged: {why}")
                             for n in job.scenario.criteria], **details)

    @classmethod
    def from_record(cls, job: Job, record: dict) -> JobResult:
        """A result read back (the fields results.json keeps) for its job: a resumed run."""
        keep = {f.name for f in fields(cls)} - set(_job_fields(job))
        return cls(**_job_fields(job), **{k: v for k, v in record.items()
                                           if k in keep and k != "index"})

    def to_dict(self) -> dict:
        """The plain, JSON-friendly dict the report writer takes (``outputs`` only when
        there are outputs)."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        for key in ("outputs", "parameters", "logical_scenario"):
            if d[key] is None:
                del d[key]
        return d


def _job_fields(job: Job) -> dict:
    """The fields of a result that come from its job."""
    sc = job.scenario
    return {"index": job.index, "scenario": sc.name, "system": job.system.name,
            "scenario_file": str(sc.path) if sc.path else None,
            "scenario_hash": job.scenario_hash, "description": sc.description,
            "lane_change_time_s": float(sc.source.lane_change_time_s),
            "duration_s": float(sc.duration_s), "step_size_s": float(sc.step_size_s),
            **_openscenario_fields(sc)}


def _openscenario_fields(sc) -> dict:
    """An OpenSCENARIO case's parameter values and logical scenario (nothing for YAML)."""
    if getattr(sc, "new_traffic", None) is None:
        return {}
    try:
        params = sc.resolved_parameters
    except Exception:  # noqa: BLE001 - an unreadable file: its error is the run's
        params = dict(sc.parameters)
    return {"parameters": params, "logical_scenario": sc.logical_scenario}


# --- executed in the worker -------------------------------------------------------------

_COSIMS: dict[tuple, CoSimulation] = {}
_BLOB_DIR: Path | None = None


def _fmu_paths_here(job: Job, blobs: Mapping[str, bytes] | None) -> dict[str, str]:
    """FMU paths usable in this process: the job's, or written from shipped bytes."""
    global _BLOB_DIR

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
            _BLOB_DIR = Path(tempfile.mkdtemp(prefix="mil-fmu-blobs-"))
            util.Finalize(None, shutil.rmtree, args=(str(_BLOB_DIR), True), exitpriority=10)
        q = _BLOB_DIR / f"{name}-{sha[:16]}.fmu"
        if not q.exists():
            q.write_bytes(blobs[name])
        paths[name] = str(q)
    return paths


def cleanup_blobs() -> None:
    """Remove this process's folder of shipped FMU bytes (if any)."""
    if _BLOB_DIR is not None:
        shutil.rmtree(_BLOB_DIR, ignore_errors=True)


def _cosim(job: Job, blobs: Mapping[str, bytes] | None) -> CoSimulation:
    """This process's CoSimulation for the job's system (FMUs extracted once, reused)."""
    key = (str(job.system.path), job.system_sha256, tuple(sorted(job.fmu_hashes.items())))
    if key not in _COSIMS:
        _COSIMS[key] = CoSimulation(job.system, _fmu_paths_here(job, blobs), job.interfaces)
    return _COSIMS[key]


def run_job(job: Job, blobs: Mapping[str, bytes] | None = None) -> JobResult | None:
    """Simulate and judge one job; never raises for a simulation problem (status ERROR).

    None when Ctrl-C stopped the run before it finished."""
    t0, cpu0 = time.perf_counter(), time.process_time()
    sc = job.scenario
    try:
        res = _cosim(job, blobs).run(sc)
    except Exception as exc:  # noqa: BLE001 - whatever broke, this job is an ERROR
        return JobResult.error(job, f"{type(exc).__name__}: {exc}",
                               why_not_judged="the run did not start", worker_pid=os.getpid(),
                               log=traceback.format_exc().splitlines()[-20:],
                               wall_s=time.perf_counter() - t0)
    if res.status == "interrupted":
        return None  # unfinished: not a result
    trace = Trace(_with_scenario_signals(res.signals, sc, len(res.t_s), res.traffic),
                  float(sc.step_size_s), float(sc.source.lane_change_time_s), _scene(sc),
                  world=_world(sc, len(res.t_s)))
    warnings: list[str] = []
    if res.status == "ok":
        verdicts = [v.to_dict() for v in evaluate(trace, sc.criteria)]
        status, warnings = run_status(verdicts)
        message = "; ".join(_verdict_text(v) for v in verdicts
                            if v["status"] != PASS and v["severity"] == REQUIRED)
    else:
        verdicts = [_error_verdict(n, f"not judged: {res.message}") for n in sc.criteria]
        status, message = ERROR, res.message
    if res.status == "ok" and res.message.startswith(STORYBOARD_CUT):
        warnings = [*warnings, res.message]  # the storyboard never ended by itself
    contact = trace.collision_facts()
    keep = job.keep_trace or status != PASS  # nobody asked for a passing run's trace
    return JobResult(
        **_job_fields(job), worker_pid=os.getpid(), status=status, message=message,
        warnings=warnings,
        collision=None if contact is None else {"t_s": contact[0],
                                                "impact_speed_mps": contact[1]},
        verdicts=verdicts,
        metrics={v["name"]: v["value"] for v in verdicts if v["status"] != ERROR},
        series=_series_for_plot(trace.signals) if keep else {},
        outputs={"t_s": res.t_s, **res.outputs} if keep else None,  # the trace CSV
        log=res.log[-50:], wall_s=time.perf_counter() - t0,
        cpu_s=time.process_time() - cpu0, sim_wall_s=res.wall_s, steps=res.steps,
        simulated_s=res.steps * float(sc.step_size_s))


def run_batch(jobs: list[Job], blobs: Mapping[str, bytes] | None = None,
              on_start: Callable[[Job], None] | None = None) -> list[JobResult]:
    """Run jobs one after the other in this process (a Dask task, a pool task): the
    process's FMU instances stay warm between them. Stops at a Ctrl-C (the unfinished job
    and those after it have no result)."""
    out = []
    for job in jobs:
        if on_start is not None:
            on_start(job)
        r = run_job(job, blobs)
        if r is None:
            break
        out.append(r)
    return out


def batches(jobs: list[Job], workers: int, *, most: int = 32) -> list[list[Job]]:
    """Consecutive jobs in batches (a scenario's systems mostly together, so a worker
    shares their reference-driver simulation): about 8 batches per worker for load
    balance, at most ``most`` runs each so results stream in as they finish."""
    size = max(1, min(most, math.ceil(len(jobs) / max(1, 8 * workers))))
    return [jobs[k:k + size] for k in range(0, len(jobs), size)]


def _verdict_text(v: dict) -> str:
    """One line for a verdict that did not pass (mil.criteria.base.verdict_text)."""
    return verdict_text(v)


def _error_verdict(name: str, message: str) -> dict:
    severity = CRITERIA[name].severity if name in CRITERIA else REQUIRED
    return {"name": name, "status": ERROR, "severity": severity, "value": None,
            "threshold": None, "comparison": "", "unit": "", "message": message}


def _scene(sc) -> dict[str, float]:
    """The scenario scalars reference drivers need (mil.criteria.Trace.scene)."""
    return {"sv_x0_m": sc.sv.x0_m, "sv_v0_mps": sc.sv.v0_mps, "sv_a0_mps2": sc.sv.a0_mps2,
            "sv_length_m": sc.sv.length_m, "pv_length_m": sc.pv.length_m,
            "leader_length_m": sc.leader.length_m if sc.leader is not None else 4.5}


def _world(sc, rows: int):
    """An OpenSCENARIO case's fresh-world factory for the reference drivers, else None."""
    if getattr(sc, "new_traffic", None) is None:
        return None
    n_steps = int(round(float(sc.duration_s) / float(sc.step_size_s)))
    factory = lambda: sc.new_traffic(n_steps, entity_trace=False)  # noqa: E731
    # the reference drivers' outcome depends on the file and its parameter values only: the
    # same for every system run on the case (mil.criteria.avoidability caches it by this)
    factory.cache_key = (sc.content_hash(), n_steps)
    return factory


def _with_scenario_signals(signals: Mapping[str, np.ndarray], sc, rows: int,
                           live: Mapping[str, np.ndarray] | None = None) -> dict:
    out = dict(signals)
    traj = pd.DataFrame(live) if live is not None else sc.trajectory
    if "pv_acquired" not in out:
        out["pv_acquired"] = traj["pv_acquired"].to_numpy(dtype=float)[:rows] \
            if "pv_acquired" in traj.columns else derived_series(sc, "pv_acquired")[:rows]
    for name, col in (("leader_v_mps", "leader_v_mps"), ("pv_v_mps", "pv_v_mps"),
                      ("pv_in_lane", "pv_in_lane"), ("a_human_mps2", "sv_a_mps2"),
                      ("v_human_mps", "sv_v_mps"), ("pv_x_m", "pv_x_m"),
                      ("leader_x_m", "leader_x_m"), ("leader_in_lane", "leader_in_lane"),
                      ("pv_intrusion_m", "pv_intrusion_m"), ("sv_recorded", "sv_recorded")):
        if name not in out and col in traj.columns:
            out[name] = traj[col].to_numpy(dtype=float)[:rows]
    return out


def _series_for_plot(signals: Mapping[str, np.ndarray]) -> dict[str, list]:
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
        # rounded for the page's size (plots only; numpy's rounding, to the nearest 1e-4)
        out[name] = np.where(np.isfinite(x), np.round(x, 4), np.nan).tolist()
        out[name] = [None if v != v else v for v in out[name]]
    return out


def crash_result(job: Job, message: str) -> JobResult:
    """The result of a job whose worker failed (crashed, or the result did not arrive)."""
    return JobResult.error(job, message)
