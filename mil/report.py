"""Verification reports of a run: ``index.html``, ``scenarios/<name>.html``, ``junit.xml``,
``results.json`` (all written atomically, so a crash or Ctrl-C leaves the last valid one).

The HTML is self-contained (inline CSS, JS and data; no CDN, works offline); every name and
message from a scenario or an FMU is HTML-escaped, and the embedded JSON cannot close its
``<script>`` element. ``junit.xml`` follows the Ant/Jenkins JUnit schema
(tests/data/junit.xsd): one ``testsuite`` per system, one ``testcase`` per scenario ×
criterion, ``failure`` for FAIL and ``error`` for ERROR. ``results.json`` (schema
``mil.results/1``) has every verdict and metric and the provenance (versions, FMU, system
and scenario hashes, seed).
"""
from __future__ import annotations

import html
import json
import math
import os
import platform
import re
import socket
import string
import tempfile
import time
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from datetime import datetime, timezone
from importlib import resources
from pathlib import Path
from xml.etree import ElementTree as ET

import mil

RESULTS_SCHEMA = "mil.results/1"
PASS, FAIL, ERROR = "PASS", "FAIL", "ERROR"

#: Key metrics shown in the tables (criterion names, mil.criteria).
KEY_METRICS = ("min_gap_m", "min_ttc_s", "min_thw_s", "max_decel_mps2", "max_jerk_mps3",
               "time_gap_recovery_s", "human_rmse_mps2")

_SAFE_RE = re.compile(r"[^A-Za-z0-9_.-]+")


def _esc(x: object) -> str:
    return html.escape(str(x), quote=True)


def page_name(scenario: str) -> str:
    """File name of a scenario's page (scenario names are [A-Za-z0-9_.-]+ already)."""
    safe = _SAFE_RE.sub("_", scenario).strip(".") or "scenario"
    return f"{safe}.html"


def trace_name(scenario: str, system: str) -> str:
    """File name of a run's recorded outputs."""
    return page_name(f"{scenario}.{system}")[: -len(".html")] + ".csv"


def trace_csv(outputs: dict) -> str:
    """Every recorded output of a run as CSV (t_s first, then instance.variable columns)."""
    import io

    import numpy as np

    names = ["t_s", *sorted(k for k in outputs if k != "t_s")]
    n = len(outputs["t_s"])
    table = np.column_stack([np.asarray(outputs[k], dtype=float)[:n] for k in names])
    buf = io.StringIO()
    np.savetxt(buf, table, delimiter=",", header=",".join(names), comments="", fmt="%.10g")
    return buf.getvalue()


def atomic_write(path: Path, text: str) -> None:
    """Write via a temporary file and rename: readers never see half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        os.chmod(tmp, 0o644)  # mkstemp makes it private; a report is for reading
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _template(name: str) -> str:
    return resources.files("mil").joinpath("templates", name).read_text(encoding="utf-8")


def _num(v: object) -> str:
    if v is None:
        return "–"
    if isinstance(v, str):
        return v
    v = float(v)
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if math.isnan(v):
        return "nan"
    return f"{v:.3f}" if abs(v) < 100 else f"{v:.1f}"


def _badge(status: str) -> str:
    return f'<span class="badge {_esc(status)}">{_esc(status)}</span>'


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
            text = (f"value {_num(v['value'])} {v['unit']}, required {v['comparison']} "
                    f"{_num(v['threshold'])}. {v['message']}").strip()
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


# --- HTML ---------------------------------------------------------------------------------


def _page(title: str, heading: str, subheading: str, body: str, data: dict | None) -> str:
    payload = ""
    if data is not None:
        text = json.dumps(_json_safe(data), separators=(",", ":"), allow_nan=False)
        text = text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
        payload = f'<script type="application/json" id="mil-plot-data">{text}</script>'
    return string.Template(_template("page.html")).substitute(
        version=_esc(mil.__version__), title=_esc(title), heading=_esc(heading),
        subheading=subheading, body=body, data=payload, css=_template("report.css"),
        js=_template("report.js"))


def _metric_cell(r: dict, name: str) -> str:
    v = next((v for v in r["verdicts"] if v["name"] == name), None)
    if v is None:
        return '<td class="num" data-sort="">–</td>'
    cls = "num" + (f" {v['status']}" if v["status"] != PASS else "")
    shown = _num(v["value"])
    return f'<td class="{cls}" data-sort="{_esc(shown)}">{_esc(shown)}</td>'


def index_html(info: RunInfo, results: list[dict], state: str) -> str:
    s = summarize(results)
    rate = "–" if s["pass_rate"] is None else f"{100 * s['pass_rate']:.1f} %"
    parts = []
    if state != "complete":
        parts.append(f'<div class="banner partial"><b>Partial report ({_esc(state)}).</b> '
                     f'{len(results)} of {info.planned} runs finished.</div>')
    parts.append('<section id="summary"><h2>Summary</h2><div class="cards">')
    for cls, label, num in (("", "runs", s["total"]), ("pass", "pass", s["pass"]),
                            ("fail", "fail", s["fail"]), ("error", "error", s["error"]),
                            ("", "pass rate", rate)):
        parts.append(f'<div class="card {cls}"><div class="num">{_esc(num)}</div>'
                     f'<div class="lbl">{_esc(label)}</div></div>')
    parts.append("</div>")
    parts.append(f'<p id="summary-text">{s["pass"]} passed, {s["fail"]} failed, '
                 f'{s["error"]} errors of {s["total"]} runs (pass rate {_esc(rate)}).</p>')
    parts.append("</section>")

    if info.input_errors:
        parts.append("<h2>Input errors</h2><table><tr><th>file</th><th>problem</th></tr>")
        for e in info.input_errors:
            parts.append(f"<tr><td>{_esc(e['file'])}</td><td class=\"msg\">"
                         f"{_esc(e['message'])}</td></tr>")
        parts.append("</table>")

    systems = sorted(s["by_system"])
    if len(systems) > 1:
        parts.append('<section id="comparison"><h2>Comparison across systems</h2>')
        parts.append('<table class="sortable"><thead><tr><th>system</th><th>runs</th>'
                     '<th>pass</th><th>fail</th><th>error</th><th>pass rate</th>'
                     + "".join(f"<th>median {_esc(m)}</th>" for m in KEY_METRICS[:4])
                     + "</tr></thead><tbody>")
        for name in systems:
            st = s["by_system"][name]
            rs = [r for r in results if r["system"] == name]
            cells = []
            for m in KEY_METRICS[:4]:
                vals = sorted(_float(r["metrics"].get(m)) for r in rs
                              if r["metrics"].get(m) is not None)
                med = vals[len(vals) // 2] if vals else None
                cells.append(f'<td class="num">{_esc(_num(med))}</td>')
            pr = "–" if st["pass_rate"] is None else f"{100 * st['pass_rate']:.1f} %"
            parts.append(f"<tr><td>{_esc(name)}</td><td class=\"num\">{st['total']}</td>"
                         f"<td class=\"num\">{st[PASS]}</td><td class=\"num\">{st[FAIL]}</td>"
                         f"<td class=\"num\">{st[ERROR]}</td><td class=\"num\">{_esc(pr)}</td>"
                         + "".join(cells) + "</tr>")
        parts.append("</tbody></table>")
        scen = sorted({r["scenario"] for r in results})
        by = {(r["scenario"], r["system"]): r for r in results}
        parts.append('<table class="sortable"><thead><tr><th>scenario</th>'
                     + "".join(f"<th>{_esc(n)}</th><th>{_esc(n)} min gap [m]</th>"
                               f"<th>{_esc(n)} min TTC [s]</th>" for n in systems)
                     + "</tr></thead><tbody>")
        for sc in scen:
            row = [f'<td><a href="scenarios/{_esc(page_name(sc))}">{_esc(sc)}</a></td>']
            for n in systems:
                r = by.get((sc, n))
                if r is None:
                    row.append("<td>–</td><td>–</td><td>–</td>")
                    continue
                row.append(f'<td data-sort="{_esc(r["status"])}">{_badge(r["status"])}</td>'
                           + _metric_cell(r, "min_gap_m") + _metric_cell(r, "min_ttc_s"))
            parts.append("<tr>" + "".join(row) + "</tr>")
        parts.append("</tbody></table></section>")

    parts.append('<section id="criteria"><h2>Per criterion</h2><table class="sortable">'
                 "<thead><tr><th>criterion</th><th>pass</th><th>fail</th><th>error</th>"
                 "<th>pass rate</th></tr></thead><tbody>")
    for name, c in s["by_criterion"].items():
        n = c[PASS] + c[FAIL] + c[ERROR]
        parts.append(f"<tr><td>{_esc(name)}</td><td class=\"num\">{c[PASS]}</td>"
                     f"<td class=\"num\">{c[FAIL]}</td><td class=\"num\">{c[ERROR]}</td>"
                     f"<td class=\"num\">{100 * c[PASS] / n:.1f} %</td></tr>")
    parts.append("</tbody></table></section>")

    parts.append('<section id="scenarios"><h2>Scenarios</h2>'
                 '<p class="hint">Click a column header to sort.</p>'
                 '<table class="sortable" id="scenario-table"><thead><tr><th>scenario</th>'
                 "<th>system</th><th>verdict</th>"
                 + "".join(f"<th>{_esc(m)}</th>" for m in KEY_METRICS)
                 + "<th>message</th></tr></thead><tbody>")
    for r in sorted(results, key=lambda r: (r["scenario"], r["system"])):
        parts.append(
            f'<tr><td><a href="scenarios/{_esc(page_name(r["scenario"]))}">'
            f'{_esc(r["scenario"])}</a></td><td>{_esc(r["system"])}</td>'
            f'<td data-sort="{_esc(r["status"])}">{_badge(r["status"])}</td>'
            + "".join(_metric_cell(r, m) for m in KEY_METRICS)
            + f'<td class="msg">{_esc(r["message"])}</td></tr>')
    parts.append("</tbody></table></section>")
    parts.append(_provenance_html(info))
    sub = (f"run {_esc(info.name)} · started {_esc(info.started_utc)} · "
           f"systems: {_esc(', '.join(info.systems))} · "
           '<a href="junit.xml">junit.xml</a> · <a href="results.json">results.json</a>')
    return _page(f"mil run {info.name}", f"mil verification report: {info.name}", sub,
                 "\n".join(parts), None)


def _float(v) -> float:
    if isinstance(v, str):
        return float(v)  # "inf" / "-inf" / "nan"
    return float(v)


def _provenance_html(info: RunInfo) -> str:
    p = provenance(info)
    rows = "".join(f"<tr><td>{_esc(k)}</td><td>{_esc(v)}</td></tr>"
                   for k, v in p["versions"].items())
    fmus = "".join(f"<tr><td>{_esc(k)}</td><td><code>{_esc(v.get('sha256', ''))}</code></td>"
                   f"<td>{_esc(v.get('path', ''))}</td></tr>" for k, v in info.fmus.items())
    return ("<section id=\"provenance\"><h2>Provenance</h2>"
            f"<p>Command: <code>{_esc(' '.join(info.command))}</code> · seed {info.seed}</p>"
            f"<table><tr><th>package</th><th>version</th></tr>{rows}</table>"
            f"<table><tr><th>FMU</th><th>sha256</th><th>path</th></tr>{fmus}</table></section>")


#: One colour per role in every plot (the palette of report.js): the simulated SV blue, the
#: recorded human purple and dashed, the command red, the prediction green, the PV orange.
SERIES_COLORS = {"v_mps": "#0969da", "a_mps2": "#0969da", "gap_m": "#0969da",
                 "v_human_mps": "#8250df", "a_human_mps2": "#8250df", "a_cmd_mps2": "#cf222e",
                 "a_pred_mps2": "#1a7f37", "pv_v_mps": "#bc4c00", "pv_d_m": "#bc4c00",
                 "leader_v_mps": "#57606a"}


def _plot_group(gid: str, r: dict) -> dict:
    s = r["series"]
    t = s.get("t_s", [])
    lc = r.get("lane_change_time_s")
    markers = [{"x": lc, "label": "lane change"}] if lc is not None else []

    def series(*specs):
        out = []
        for key, label, dash in specs:
            if key in s and any(v is not None for v in s[key]):
                out.append({"name": label, "y": s[key], "dash": dash,
                            **({"color": SERIES_COLORS[key]} if key in SERIES_COLORS else {})})
        return out

    thr = {v["name"]: v["threshold"] for v in r["verdicts"]}

    def hl(name, label):
        v = thr.get(name)
        return [{"y": v, "label": label}] if isinstance(v, int | float) else []

    plots = [
        {"title": "Gap", "unit": "m", "t": t, "markers": markers,
         "series": series(("gap_m", "gap to vehicle ahead (in lane)", ""),
                          ("pv_d_m", "distance to PV (any lane)", "5 3")),
         "hlines": hl("min_gap_m", "min gap")},
        {"title": "Speeds", "unit": "m/s", "t": t, "markers": markers,
         "series": series(("v_mps", "SV (simulated)", ""), ("v_human_mps", "SV (human)", "5 3"),
                          ("pv_v_mps", "PV", ""), ("leader_v_mps", "leader", "2 2"))},
        {"title": "Accelerations", "unit": "m/s²", "t": t, "markers": markers,
         "series": series(("a_mps2", "SV (simulated)", ""), ("a_cmd_mps2", "commanded", ""),
                          ("a_pred_mps2", "predicted (LSTM)", "2 2"),
                          ("a_human_mps2", "human (recorded)", "5 3"))},
        {"title": "Time to collision", "unit": "s", "t": t, "markers": markers,
         "clip": [0, 20], "series": series(("ttc_s", "TTC", "")),
         "hlines": hl("min_ttc_s", "min TTC")},
        {"title": "Time headway", "unit": "s", "t": t, "markers": markers, "clip": [0, 6],
         "series": series(("thw_s", "THW", "")), "hlines": hl("min_thw_s", "min THW")},
    ]
    return {"id": gid, "plots": [p for p in plots if p["series"]]}


def _comparison_group(gid: str, results: list[dict]) -> dict:
    """The same signal of every system in one plot (on the first run's time grid)."""
    ran = [r for r in results if r.get("series", {}).get("t_s")]
    if not ran:
        return {"id": gid, "plots": []}
    t = max((r["series"]["t_s"] for r in ran), key=len)
    lc = ran[0].get("lane_change_time_s")
    markers = [{"x": lc, "label": "lane change"}] if lc is not None else []

    def pad(y: list) -> list:
        return list(y) + [None] * (len(t) - len(y))

    plots = []
    for key, title, unit, human in (("gap_m", "Gap", "m", None),
                                    ("v_mps", "SV speed", "m/s", "v_human_mps"),
                                    ("a_mps2", "SV acceleration", "m/s²", "a_human_mps2"),
                                    ("ttc_s", "Time to collision", "s", None)):
        series = [{"name": r["system"], "y": pad(r["series"][key])}
                  for r in ran if key in r["series"]]
        if human and human in ran[0]["series"]:
            series.append({"name": "human (recorded)", "y": pad(ran[0]["series"][human]),
                           "dash": "5 3", "color": SERIES_COLORS[human]})
        if series:
            plot = {"title": title, "unit": unit, "t": t, "markers": markers, "series": series}
            if key == "ttc_s":
                plot["clip"] = [0, 20]
            plots.append(plot)
    return {"id": gid, "plots": plots}


def scenario_html(info: RunInfo, scenario: str, results: list[dict]) -> str:
    parts = []
    groups = []
    first = results[0]
    parts.append(f'<p><a href="../index.html">← all scenarios</a></p>'
                 f'<p class="msg">{_esc(first.get("description", ""))}</p>'
                 f'<p>Scenario file: <code>{_esc(first.get("scenario_file") or "")}</code> · '
                 f'sha256 <code>{_esc((first.get("scenario_hash") or "")[:16])}</code></p>')
    if len(results) > 1:
        names = [r["verdicts"] for r in results]
        crit = [v["name"] for v in names[0]]
        parts.append("<h2>Criteria by system</h2><table><tr><th>criterion</th>"
                     + "".join(f"<th>{_esc(r['system'])}</th>" for r in results) + "</tr>")
        for c in crit:
            row = f"<tr><td>{_esc(c)}</td>"
            for r in results:
                v = next((v for v in r["verdicts"] if v["name"] == c), None)
                row += ("<td>–</td>" if v is None else
                        f"<td>{_badge(v['status'])} {_esc(_num(v['value']))}</td>")
            parts.append(row + "</tr>")
        parts.append("</table>")
        group = _comparison_group("plots-all", results)
        if group["plots"]:
            parts.append('<h2>All systems</h2><p class="hint">Hover for values; drag across a '
                         'plot to zoom, double-click to reset.</p>'
                         '<div class="plots" id="plots-all"></div>')
            groups.append(group)
    for k, r in enumerate(results):
        gid = f"plots-{k}"
        parts.append(f'<section class="system" id="system-{_esc(r["system"])}">'
                     f'<h2>System {_esc(r["system"])} {_badge(r["status"])}</h2>')
        if r["message"]:
            parts.append(f'<p class="msg">{_esc(r["message"])}</p>')
        parts.append("<table><tr><th>criterion</th><th>verdict</th><th>value</th>"
                     "<th>required</th><th>unit</th><th>note</th></tr>")
        for v in r["verdicts"]:
            parts.append(f"<tr><td>{_esc(v['name'])}</td><td>{_badge(v['status'])}</td>"
                         f"<td class=\"num\">{_esc(_num(v['value']))}</td>"
                         f"<td>{_esc(v['comparison'])} {_esc(_num(v['threshold']))}</td>"
                         f"<td>{_esc(v['unit'])}</td><td class=\"msg\">{_esc(v['message'])}</td>"
                         "</tr>")
        parts.append("</table>")
        if r.get("series"):
            parts.append('<p class="hint">Hover for values; drag across a plot to zoom, '
                         'double-click to reset.</p>')
            parts.append(f'<div class="plots" id="{gid}"></div>')
            groups.append(_plot_group(gid, r))
        csv = (f' · every output: <a href="{_esc(Path(r["trace_csv"]).name)}">'
               f'{_esc(Path(r["trace_csv"]).name)}</a>' if r.get("trace_csv") else "")
        parts.append(f"<p class=\"hint\">{r['steps']} steps, {r['simulated_s']:.2f} s simulated "
                     f"in {r['sim_wall_s']:.2f} s wall{csv}.</p>")
        if r.get("log"):
            parts.append("<h3>FMU log</h3><pre class=\"log\">"
                         + _esc("\n".join(r["log"])) + "</pre>")
        parts.append("</section>")
    sub = f'run {_esc(info.name)} · <a href="../index.html">index</a>'
    return _page(f"{scenario} · mil", f"Scenario {scenario}", sub, "\n".join(parts),
                 {"groups": groups})


# --- the incremental writer ---------------------------------------------------------------


class ReportWriter:
    """Writes a run's report as results arrive; :meth:`finish` writes the final state.

    Scenario pages are written when their result arrives; ``results.json``, ``junit.xml`` and
    ``index.html`` at most every ``interval_s`` and at the end, so a killed run leaves a
    valid report of what had finished.
    """

    def __init__(self, out_dir: Path, info: RunInfo, interval_s: float = 2.0):
        self.out = Path(out_dir)
        self.info = info
        self.results: list[dict] = []
        self.interval_s = interval_s
        self._last = 0.0
        (self.out / "scenarios").mkdir(parents=True, exist_ok=True)
        self.write_summary("running")

    def add(self, result: dict) -> None:
        outputs = result.pop("outputs", None)
        if outputs:
            name = trace_name(result["scenario"], result["system"])
            atomic_write(self.out / "scenarios" / name, trace_csv(outputs))
            result["trace_csv"] = f"scenarios/{name}"
        self.results.append(result)
        same = [r for r in self.results if r["scenario"] == result["scenario"]]
        same.sort(key=lambda r: r["system"])
        atomic_write(self.out / "scenarios" / page_name(result["scenario"]),
                     scenario_html(self.info, result["scenario"], same))
        if time.monotonic() - self._last >= self.interval_s:
            self.write_summary("running")

    def ordered(self) -> list[dict]:
        return sorted(self.results, key=lambda r: r.get("index", 0))

    def write_summary(self, state: str) -> None:
        rs = self.ordered()
        write_results_json(self.out, self.info, rs, state)
        write_junit(self.out, self.info, rs)
        atomic_write(self.out / "index.html", index_html(self.info, rs, state))
        self._last = time.monotonic()

    def finish(self, state: str = "complete") -> Path:
        self.write_summary(state)
        return self.out / "index.html"


def overall_status(results: Iterable[dict]) -> str:
    statuses = {r["status"] for r in results}
    return ERROR if ERROR in statuses else FAIL if FAIL in statuses else PASS
