"""What a worker runs: one :class:`Job` (a scenario under a system) simulated by the master
and judged by the criteria, returned as a plain, JSON-friendly result dict.

Everything a job needs travels with it (the scenario object, the system file's text, the
FMU paths and hashes; FMU bytes too when workers run on other machines).
"""
from __future__ import annotations

import math
import os
import tempfile
import time
import traceback
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mil.criteria.base import ERROR, FAIL, PASS, REQUIRED, run_status  # noqa: F401 (re-export)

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
    from mil.sim.fmu_cache import file_sha256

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


def cleanup_blobs() -> None:
    """Remove this process's folder of shipped FMU bytes (if any)."""
    if _BLOB_DIR is not None:
        import shutil

        shutil.rmtree(_BLOB_DIR, ignore_errors=True)


def _cosim(job: Job, blobs: Mapping[str, bytes] | None):
    """This process's CoSimulation for the job's system (FMUs extracted once, reused)."""
    from mil.sim.master import CoSimulation
    from mil.sim.system import parse_system_text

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
                "warnings": [], "collision": None,
                "verdicts": [_error_verdict(n, "not judged: the run did not start")
                             for n in sc.criteria],
                "metrics": {}, "series": {}, "log": traceback.format_exc().splitlines()[-20:],
                "wall_s": time.perf_counter() - t0, "sim_wall_s": 0.0, "steps": 0,
                "simulated_s": 0.0}
    if res.status == "interrupted":
        return None  # unfinished: not a result
    trace = Trace(_with_scenario_signals(res.signals, sc, len(res.t_s)), float(sc.step_size_s),
                  float(sc.source.lane_change_time_s), _scene(sc))
    warnings: list[str] = []
    if res.status == "ok":
        verdicts = [v.to_dict() for v in evaluate(trace, sc.criteria)]
        status, warnings = run_status(verdicts)
        message = "; ".join(_verdict_text(v) for v in verdicts
                            if v["status"] != PASS and v["severity"] == REQUIRED)
    else:
        verdicts = [_error_verdict(n, f"not judged: {res.message}") for n in sc.criteria]
        status, message = ERROR, res.message
    metrics = {v["name"]: v["value"] for v in verdicts if v["status"] != ERROR}
    contact = trace.collision_facts()
    return {
        **base,
        "status": status,
        "message": message,
        "warnings": warnings,
        "collision": None if contact is None else {"t_s": contact[0],
                                                   "impact_speed_mps": contact[1]},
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
    from mil.criteria import CRITERIA

    severity = CRITERIA[name].severity if name in CRITERIA else REQUIRED
    return {"name": name, "status": ERROR, "severity": severity, "value": None,
            "threshold": None, "comparison": "", "unit": "", "message": message}


def _scene(sc) -> dict[str, float]:
    """The scenario scalars reference drivers need (mil.criteria.Trace.scene)."""
    return {"sv_x0_m": sc.sv.x0_m, "sv_v0_mps": sc.sv.v0_mps, "sv_a0_mps2": sc.sv.a0_mps2,
            "sv_length_m": sc.sv.length_m, "pv_length_m": sc.pv.length_m,
            "leader_length_m": sc.leader.length_m if sc.leader is not None else 4.5}


def _with_scenario_signals(signals: Mapping[str, np.ndarray], sc, rows: int) -> dict:
    out = dict(signals)
    traj = sc.trajectory
    if "pv_acquired" not in out:
        from mil.scenario.model import derived_series

        out["pv_acquired"] = derived_series(sc, "pv_acquired")[:rows]
    for name, col in (("leader_v_mps", "leader_v_mps"), ("pv_v_mps", "pv_v_mps"),
                      ("pv_in_lane", "pv_in_lane"), ("a_human_mps2", "sv_a_mps2"),
                      ("v_human_mps", "sv_v_mps"), ("pv_x_m", "pv_x_m"),
                      ("leader_x_m", "leader_x_m"), ("leader_in_lane", "leader_in_lane"),
                      ("pv_intrusion_m", "pv_intrusion_m"), ("sv_recorded", "sv_recorded")):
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


def crash_result(job: Job, message: str) -> dict:
    sc = job.scenario
    return {
        "index": job.index, "scenario": sc.name, "system": job.system_name,
        "scenario_file": str(sc.path) if sc.path else None, "scenario_hash": job.scenario_hash,
        "description": sc.description,
        "lane_change_time_s": float(sc.source.lane_change_time_s),
        "duration_s": float(sc.duration_s), "step_size_s": float(sc.step_size_s),
        "status": ERROR, "message": message, "warnings": [], "collision": None,
        "verdicts": [_error_verdict(n, f"not judged: {message}") for n in sc.criteria],
        "metrics": {}, "series": {}, "log": [], "wall_s": 0.0, "sim_wall_s": 0.0,
        "steps": 0, "simulated_s": 0.0, "worker_pid": None,
    }


