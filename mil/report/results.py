"""Machine-readable outputs of a run: ``results.json`` (schema ``mil.results/1``) and
``junit.xml`` (Ant/Jenkins JUnit schema, tests/data/junit.xsd: one ``testsuite`` per system,
one ``testcase`` per scenario × criterion, ``failure`` for FAIL, ``error`` for ERROR)."""
from __future__ import annotations

import json
import math
import platform
import socket
from collections import Counter
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from xml.etree import ElementTree as ET

import mil
from mil.report.names import atomic_write, format_number

RESULTS_SCHEMA = "mil.results/1"
PASS, FAIL, ERROR = "PASS", "FAIL", "ERROR"

#: Key metrics shown in the tables (criterion names, mil.criteria).
KEY_METRICS = ("min_gap_m", "min_ttc_s", "min_thw_s", "max_decel_mps2", "max_jerk_mps3",
               "time_gap_recovery_s", "human_rmse_mps2")

@dataclass
class RunInfo:
    """What a report says about the run as a whole."""

    name: str
    command: list[str]
    systems: dict[str, dict]  # name -> {path, sha256, description}
    fmus: dict[str, dict]  # name -> {path, sha256}
    seed: int = 0
    started_utc: str = field(
        default_factory=lambda: datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"))
    input_errors: list[dict] = field(default_factory=list)  # files that could not be loaded
    planned: int = 0  # number of scenario × system runs planned


def provenance(info: RunInfo) -> dict:
    versions = {"mil": mil.__version__, "python": platform.python_version()}
    for pkg in ("numpy", "pandas", "fmpy", "pythonfmu", "casadi", "dask", "distributed", "torch"):
        try:
            from importlib.metadata import version

            versions[pkg] = version(pkg)
        except Exception:  # noqa: BLE001 - not installed
            continue
    return {
        "versions": versions,
        "platform": platform.platform(),
        "fmus": info.fmus,
        "systems": info.systems,
        "seed": info.seed,
    }


def summarize(results: list[dict]) -> dict:
    counts = Counter(r["status"] for r in results)
    total = len(results)
    by_system: dict[str, dict] = {}
    for r in results:
        s = by_system.setdefault(r["system"], {"total": 0, PASS: 0, FAIL: 0, ERROR: 0})
        s["total"] += 1
        s[r["status"]] += 1
    for s in by_system.values():
        s["pass_rate"] = round(s[PASS] / s["total"], 6) if s["total"] else None
    by_criterion: dict[str, dict] = {}
    for r in results:
        for v in r["verdicts"]:
            c = by_criterion.setdefault(v["name"], {PASS: 0, FAIL: 0, ERROR: 0})
            c[v["status"]] += 1
    return {
        "total": total, "pass": counts[PASS], "fail": counts[FAIL], "error": counts[ERROR],
        "pass_rate": round(counts[PASS] / total, 6) if total else None,
        "by_system": by_system, "by_criterion": by_criterion,
    }


# --- results.json -------------------------------------------------------------------------


def results_document(info: RunInfo, results: list[dict], state: str) -> dict:
    keep = ("scenario", "system", "status", "message", "scenario_file", "scenario_hash",
            "description", "verdicts", "metrics", "steps", "simulated_s", "wall_s",
            "cpu_s", "sim_wall_s", "worker_pid", "trace_csv")
    return {
        "schema": RESULTS_SCHEMA,
        "run": {"name": info.name, "state": state, "started_utc": info.started_utc,
                "written_utc": datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
                "command": info.command, "planned": info.planned, "finished": len(results)},
        "provenance": provenance(info),
        "summary": summarize(results),
        "input_errors": info.input_errors,
        "results": [{k: r.get(k) for k in keep} for r in results],
    }


def _json_safe(x):
    if isinstance(x, float) and not math.isfinite(x):
        return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_json_safe(v) for v in x]
    return x


def write_results_json(out: Path, info: RunInfo, results: list[dict], state: str) -> Path:
    doc = _json_safe(results_document(info, results, state))
    path = out / "results.json"
    atomic_write(path, json.dumps(doc, indent=1, allow_nan=False) + "\n")
    return path


# --- junit.xml ----------------------------------------------------------------------------


def junit_document(info: RunInfo, results: list[dict]) -> ET.Element:
    root = ET.Element("testsuites")
    host = socket.gethostname() or "localhost"
    stamp = info.started_utc.rstrip("Z")
    systems = sorted({r["system"] for r in results})
    for k, system in enumerate(systems):
        rs = [r for r in results if r["system"] == system]
        cases = []
        n_fail = n_err = 0
        for r in rs:
            per = r["wall_s"] / max(len(r["verdicts"]), 1)
            for v in r["verdicts"]:
                cases.append((r, v, per))
                n_fail += v["status"] == FAIL
                n_err += v["status"] == ERROR
        suite = ET.SubElement(root, "testsuite", {
            "name": f"mil.{system}", "timestamp": stamp, "hostname": host,
            "tests": str(len(cases)), "failures": str(n_fail), "errors": str(n_err),
            "time": f"{sum(r['wall_s'] for r in rs):.3f}", "package": "mil", "id": str(k)})
        props = ET.SubElement(suite, "properties")
        sysinfo = info.systems.get(system, {})
        for name, value in (("system", system), ("system_sha256", sysinfo.get("sha256", "")),
                            ("seed", str(info.seed)), ("mil_version", mil.__version__)):
            ET.SubElement(props, "property", {"name": name, "value": value})
        for fname, f in sorted(info.fmus.items()):
            ET.SubElement(props, "property", {"name": f"fmu.{fname}.sha256",
                                              "value": f.get("sha256", "")})
        for r, v, per in cases:
            case = ET.SubElement(suite, "testcase", {
                "classname": f"{system}.{r['scenario']}", "name": v["name"],
                "time": f"{per:.4f}"})
            text = (f"value {format_number(v['value'])} {v['unit']}, required {v['comparison']} "
                    f"{format_number(v['threshold'])}. {v['message']}").strip()
            if v["status"] == FAIL:
                el = ET.SubElement(case, "failure", {"message": text, "type": "CriterionFailed"})
                el.text = text
            elif v["status"] == ERROR:
                el = ET.SubElement(case, "error", {"message": v["message"] or r["message"],
                                                   "type": "SimulationError"})
                el.text = "\n".join([r["message"], *r.get("log", [])[-20:]])
        out = ET.SubElement(suite, "system-out")
        out.text = "\n".join(f"{r['scenario']}: {r['status']} {r['message']}".strip()
                             for r in rs)
        ET.SubElement(suite, "system-err").text = ""
    for k, err in enumerate(info.input_errors, start=len(systems)):  # unreadable files
        suite = ET.SubElement(root, "testsuite", {
            "name": "mil.input", "timestamp": stamp, "hostname": host, "tests": "1",
            "failures": "0", "errors": "1", "time": "0", "package": "mil", "id": str(k)})
        ET.SubElement(suite, "properties")
        case = ET.SubElement(suite, "testcase", {"classname": "input", "name": err["file"],
                                                 "time": "0"})
        ET.SubElement(case, "error", {"message": err["message"], "type": "InputError"}).text = (
            err["message"])
        ET.SubElement(suite, "system-out").text = ""
        ET.SubElement(suite, "system-err").text = ""
    return root


def write_junit(out: Path, info: RunInfo, results: list[dict]) -> Path:
    root = junit_document(info, results)
    ET.indent(root)
    text = ET.tostring(root, encoding="unicode", xml_declaration=False)
    path = out / "junit.xml"
    atomic_write(path, '<?xml version="1.0" encoding="UTF-8"?>\n' + text + "\n")
    return path


