"""The whole `mil run`: expand the patterns, load and check every input, build the FMUs,
plan the jobs (:func:`prepare`), run them and write the report (:func:`execute`)."""
from __future__ import annotations

import glob
import hashlib
import json
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from mil.errors import (
    EXIT_BAD_INPUT,
    EXIT_ERROR,
    EXIT_FAIL,
    EXIT_INTERRUPTED,
    EXIT_OK,
    InputError,
    Problem,
    ValidationError,
    printable,
)
from mil.report import ReportWriter, RunInfo
from mil.report.writer import Campaign
from mil.scenario import load_scenarios
from mil.scenario.model import scenario_hash
from mil.sim.fmu_cache import file_sha256
from mil.sim.fmu_sources import build_fmus, resolve_fmus  # noqa: F401 - build_fmus: API
from mil.sim.jobs import ERROR, FAIL, PASS, Job, JobResult
from mil.sim.master import CoSimulation
from mil.sim.pool import default_workers, run_jobs
from mil.sim.system import System, load_system, system_path
from mil.sim.wiring import FmuInterface, check_wiring

# --- the whole `mil run` ------------------------------------------------------------------


@dataclass
class RunSummary:
    """What `mil run` did: the report, every result, and its exit code."""

    out_dir: Path
    index_html: Path
    results: list[JobResult]
    interrupted: bool
    input_errors: list[dict]
    exit_code: int

    def text(self) -> str:
        """The summary `mil run` prints: counts per status, per system when several."""
        n = len(self.results)
        c = {s: sum(r.status == s for r in self.results) for s in (PASS, FAIL, ERROR)}
        rate = f"{100 * c[PASS] / n:.1f} %" if n else "–"
        head = "interrupted: " if self.interrupted else ""
        n_bad = len({e["file"] for e in self.input_errors})
        extra = f", {n_bad} bad input file{'s' if n_bad != 1 else ''}" if n_bad else ""
        lines = [f"{head}{n} runs: {c[PASS]} passed, {c[FAIL]} failed, {c[ERROR]} errors "
                 f"(pass rate {rate}){extra}"]
        systems = sorted({r.system for r in self.results})
        if len(systems) > 1:
            for name in systems:
                rs = [r for r in self.results if r.system == name]
                k = {s: sum(r.status == s for r in rs) for s in (PASS, FAIL, ERROR)}
                lines.append(f"  {name}: {k[PASS]} passed, {k[FAIL]} failed, {k[ERROR]} errors "
                             f"of {len(rs)}")
        return "\n".join(lines + failure_lines(self.results))


#: The most failing runs the terminal summary names (the report lists them all).
SUMMARY_FAILURES = 10


def failure_lines(results: list[JobResult], limit: int = SUMMARY_FAILURES) -> list[str]:
    """What failed, for the terminal: each failing run (scenario, system, the required
    criteria not passed), then the advisory criteria that warned and in how many runs."""
    bad = [r for r in results if r.status != PASS]
    failed = {id(r): [v["name"] for v in r.verdicts
                      if v.get("severity") != "advisory" and v["status"] != PASS] for r in bad}
    per: dict[str, int] = {}
    for names in failed.values():
        for name in names:
            per[name] = per.get(name, 0) + 1
    lines = [f"failed ({len(bad)}): " + ", ".join(
        f"{name} in {n} run{'s' if n != 1 else ''}" for name, n in sorted(per.items()))] \
        if bad else []
    for r in bad[:limit]:
        lines.append(f"  {r.status} {r.scenario} [{r.system}]: "
                     + (", ".join(failed[id(r)]) or printable(r.message, 120)))
    if len(bad) > limit:
        lines.append(f"  … and {len(bad) - limit} more (see the report)")
    warned: dict[str, int] = {}
    for r in results:
        for name in r.warnings:
            warned[name] = warned.get(name, 0) + 1
    if warned:
        lines.append("warnings (advisory, do not fail a run): " + ", ".join(
            f"{name} in {n} run{'s' if n != 1 else ''}" for name, n in sorted(warned.items())))
    return lines


def expand_patterns(patterns: list[str]) -> list[Path]:
    """Scenario files named by paths, folders (their *.yaml) or glob patterns, sorted."""
    files: list[Path] = []
    for pat in patterns:
        p = Path(pat)
        if p.is_dir():
            found = sorted(p.glob("*.yaml")) + sorted(p.glob("*.yml")) + sorted(p.glob("*.xosc"))
        elif any(ch in pat for ch in "*?["):
            found = [Path(x) for x in sorted(glob.glob(pat)) if Path(x).is_file()]
        else:
            found = [p] if p.is_file() else []
            if not found:
                raise InputError("not a regular file" if p.exists() else "no such scenario file",
                                 file=pat)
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
    base = Path("reports") / datetime.now(timezone.utc).strftime("run-%Y%m%d-%H%M%S")
    out, k = base, 2
    while out.exists():
        out, k = Path(f"{base}-{k}"), k + 1
    return out


#: Scenarios whose pages and traces `mil run` writes even when all their runs pass.
TRACE_SAMPLE = 10
TRACE_CHOICES = ("sample", "failing", "all")


@dataclass
class Plan:
    """Everything checked and ready: the jobs, the report's header, the output folder."""

    jobs: list[Job]
    info: object  # mil.report.RunInfo
    out_dir: Path
    input_errors: list[dict]
    campaign: Campaign | None = None  # what the report writer knows in advance


def prepare(patterns: list[str], *, systems: list[str] | None = None,
            out_dir: str | Path | None = None, fmu_dir: str | Path | None = None,
            fmu_paths: Mapping[str, str | Path] | None = None, keep_going: bool = False,
            command: list[str] | None = None,
            allow_external_trajectories: bool | None = None, native: bool = False,
            parameters: Mapping[str, str] | None = None, allow_paths: tuple[str, ...] = (),
            seed: int | None = None, traces: str = "sample",
            trace_sample: int = TRACE_SAMPLE) -> Plan:
    """Load and check every input, build the FMUs the systems need, plan the jobs.

    ``traces``: whose trace CSVs and scenario pages are written: ``"sample"`` those of
    every scenario with a run that did not pass and of ``trace_sample`` scenarios spread
    evenly over the rest (all of them when there are no more), ``"failing"`` only the
    former, ``"all"`` every one.

    ``native``: build and use the native (C) FMUs (``fmus/native``) instead of the
    Python ones; with ``fmu_paths`` (prebuilt FMUs, used as they are) the shipped FMUs are
    native builds and the others the prebuilt ones (:func:`mil.sim.fmu_sources.resolve_fmus`).

    Nothing is written but the FMU build cache: malformed scenario or system files, unknown
    systems and scenario references a system cannot resolve raise one ValidationError
    listing every problem (exit code 2), unless ``keep_going`` (malformed scenario files
    are then listed as input errors and the rest runs). Prebuilt ``fmu_paths`` are checked
    as archives first (:func:`mil.sim.fmu_check.check_fmus`). A trajectory outside its
    scenario's folder is an error unless ``allow_external_trajectories``. Each system file
    is read once and its wiring checked once, here; the jobs carry the result.

    OpenSCENARIO files (``.xosc``, docs/openscenario.md): ``parameters`` overrides declared
    parameters (``--param``), ``allow_paths`` widens where catalogs and roads may be read
    from, ``seed`` draws a stochastic variation file's permutations.
    """
    scenarios, problems = _load_scenarios(patterns, allow_external_trajectories, parameters,
                                          allow_paths, seed)
    input_errors = [{"file": p.file, "message": str(p)} for p in problems]
    names = list(dict.fromkeys(systems)) if systems else sorted({s.system for s in scenarios})
    parsed, sys_problems = _load_systems(names, "--system" if systems else "system")
    if sys_problems or (problems and not keep_going):
        raise ValidationError(problems + sys_problems)

    # --fmus DIR as they are, the shipped FMUs they lack built (natively with --native)
    fmu_paths = resolve_fmus(parsed.values(), prebuilt=fmu_paths, fmu_dir=fmu_dir,
                             native=native).paths
    interfaces = read_interfaces(fmu_paths)
    wiring = [p for s in parsed.values() for p in check_wiring(s, interfaces)]
    if wiring:
        raise ValidationError(wiring)

    # Bind every scenario to every system now: a reference the scenario cannot satisfy is
    # bad input, found before anything is written.
    cosims = {name: CoSimulation(s, fmu_paths, interfaces) for name, s in parsed.items()}
    pairs = [(sc, name) for sc in scenarios for name in (names if systems else [sc.system])]
    bind_problems: list[Problem] = []
    bound: set[tuple] = set()
    for sc, name in pairs:
        # the runs of one OpenSCENARIO template bind alike: the first one stands for all
        key = (str(sc.path), name) if hasattr(sc, "new_traffic") else (id(sc), name)
        if key in bound:
            continue
        bound.add(key)
        try:
            cosims[name].bind(sc)
        except ValidationError as exc:
            bind_problems += exc.problems
    if bind_problems:
        raise ValidationError(bind_problems)

    fmu_hashes = {n: file_sha256(p) for n, p in fmu_paths.items()}
    system_hashes = {name: file_sha256(Path(s.path)) for name, s in parsed.items()}
    needed = {name: sorted({f.fmu for f in s.fmus.values()}) for name, s in parsed.items()}
    jobs = [Job(k, sc, scenario_hash(sc), parsed[name], system_hashes[name],
                {n: interfaces[n] for n in needed[name]},
                {n: str(fmu_paths[n]) for n in needed[name]},
                {n: fmu_hashes[n] for n in needed[name]})
            for k, (sc, name) in enumerate(pairs)]
    campaign = _campaign(jobs, scenarios, traces, trace_sample)
    out = Path(out_dir) if out_dir else _default_out_dir()
    used = sorted({n for ns in needed.values() for n in ns})
    fmu_info = {n: {"path": str(fmu_paths[n]), "sha256": fmu_hashes[n]} for n in used}
    predictor_meta = _predictor_meta(fmu_paths["predictor"]) if "predictor" in used else {}
    if predictor_meta:
        fmu_info["predictor"]["model"] = predictor_meta
    info = RunInfo(
        name=out.name, command=command or ["mil", "run", *map(str, patterns)],
        systems={s.name: {"path": str(s.path), "sha256": system_hashes[name],
                          "description": s.description, "fmus": needed[name]}
                 for name, s in parsed.items()},
        fmus=fmu_info, seed=int(predictor_meta.get("seed", 0)),
        input_errors=input_errors, planned=len(jobs))
    return Plan(jobs, info, out, input_errors, campaign)


def _campaign(jobs: list[Job], scenarios: list, traces: str, trace_sample: int) -> Campaign:
    """The writer's view of the plan; marks the jobs whose traces are kept even if they
    pass (``Job.keep_trace``)."""
    if traces not in TRACE_CHOICES:
        raise InputError(f"unknown choice {traces!r}", field="--traces",
                         expected=" | ".join(TRACE_CHOICES))
    names = [sc.name for sc in scenarios]
    n = 0 if traces == "failing" else max(0, trace_sample)
    if traces == "all" or n >= len(names):
        sampled = None
    else:  # evenly spread: the first, the last and between
        sampled = {names[round(k * (len(names) - 1) / max(1, n - 1))] for k in range(n)}
    per: dict[str, int] = {}
    for job in jobs:
        job.keep_trace = sampled is None or job.scenario.name in sampled
        per[job.scenario.name] = per.get(job.scenario.name, 0) + 1
    runs = hashlib.sha256("\n".join(f"{j.key}:{j.scenario_hash}:{j.system_sha256}"
                                     for j in jobs).encode()).hexdigest()
    fingerprint = {"runs": runs, "fmus": {n: h for j in jobs for n, h in j.fmu_hashes.items()}}
    return Campaign(per, sorted({c for sc in scenarios for c in sc.criteria}), sampled,
                    fingerprint)


def _load_scenarios(patterns: list[str], allow_external_trajectories: bool | None,
                    parameters: Mapping[str, str] | None = None,
                    allow_paths: tuple[str, ...] = (), seed: int | None = None
                    ) -> tuple[list, list[Problem]]:
    """The scenarios the patterns name, each name once, and the problems of the others
    (YAML scenarios and OpenSCENARIO files, in the order named)."""
    files = expand_patterns(patterns)
    xosc = [f for f in files if f.suffix.lower() == ".xosc"]
    yaml_files = [f for f in files if f.suffix.lower() != ".xosc"]
    scenarios, errors = load_scenarios(yaml_files,
                                       allow_external_trajectories=allow_external_trajectories)
    problems = [p for e in errors for p in e.problems]
    if parameters and not xosc:
        problems.append(Problem("--param", "--param", "applies to OpenSCENARIO files only",
                                "a .xosc scenario among the patterns"))
    if xosc:
        from mil.scenario.openscenario import load_cases

        cases, xosc_problems, _ = load_cases(xosc, parameters=dict(parameters or {}),
                                             allow_paths=allow_paths, seed=seed)
        scenarios, problems = scenarios + cases, problems + xosc_problems
    by_name: dict[str, str] = {}
    unique = []
    for sc in scenarios:  # names key the report pages and the JUnit test cases
        if sc.name in by_name:
            problems.append(Problem(str(sc.path), "name", f"scenario name {sc.name!r} is "
                                    f"also used by {by_name[sc.name]}", "unique names"))
        else:
            by_name[sc.name] = str(sc.path)
            unique.append(sc)
    return unique, problems


def read_interfaces(fmu_paths: Mapping[str, Path]) -> dict[str, FmuInterface]:
    """Every FMU's interface; a model description fmpy cannot read is bad input (one
    problem per finding of fmpy's validator)."""
    from fmpy.model_description import ValidationError as FmpyValidationError

    interfaces, problems = {}, []
    for name, path in fmu_paths.items():
        try:
            interfaces[name] = FmuInterface.read(name, path)
        except FmpyValidationError as exc:
            problems += [Problem(str(path), "modelDescription.xml", f"FMI 2.0 (fmpy's "
                                 f"validator): {printable(p, 300)}", "see `mil check FMU`")
                         for p in exc.problems]
        except Exception as exc:  # noqa: BLE001 - fmpy raises whatever its parser meets
            problems.append(Problem(str(path), "modelDescription.xml",
                                    f"cannot be read: {printable(exc, 200)}",
                                    "an FMI 2.0 model description"))
    if problems:
        raise ValidationError(problems)
    return interfaces


_read_interfaces = read_interfaces  # the name other modules used


def _load_systems(names: list[str], where: str) -> tuple[dict[str, System], list[Problem]]:
    """Each named system's file read and checked (the document; the wiring needs the FMUs).

    ``where``: the field a bad name is reported under (``--system`` or the scenarios'
    ``system``)."""
    problems: list[Problem] = []
    parsed: dict[str, System] = {}
    for name in names:
        try:
            parsed[name] = load_system(system_path(name))
        except ValidationError as exc:
            problems += exc.problems
        except InputError as exc:  # unknown system name, unreadable file
            problems.append(Problem(exc.file or str(name), where, exc.message))
        except Exception as exc:  # noqa: BLE001 - an unreadable file, whatever the reason
            problems.append(Problem(str(name), where, str(exc)))
    seen: dict[str, str] = {}
    for s in parsed.values():
        if s.name in seen:
            problems.append(Problem(str(s.path), "name", f"system name {s.name!r} is also "
                                    f"used by {seen[s.name]}", "distinct system names"))
        seen[s.name] = str(s.path)
    return parsed, problems


def _predictor_meta(path: Path) -> dict:
    """Provenance of the predictor's weights (resources/lstm/meta.json inside the FMU)."""
    try:
        with zipfile.ZipFile(path) as z:
            meta = json.loads(z.read("resources/lstm/meta.json"))
    except (KeyError, OSError, ValueError, zipfile.BadZipFile):
        return {}
    keep = ("architecture", "seed", "data_hash", "trained", "sample_time_s", "history")
    return {k: meta[k] for k in keep if k in meta}


def execute(plan: Plan, *, workers: int | None = None, scheduler: str | None = None,
            progress: bool = True, report_interval_s: float = 2.0,
            resume: bool = False, keep_series: bool = False) -> RunSummary:
    """Run a plan's jobs and write the report as they finish; the exit code of `mil run`.

    ``resume``: the plan's folder holds an interrupted run of the same plan (its journal,
    mil.report.campaign): its results are kept and only the jobs without one run."""
    if scheduler:
        plan.info.executor = {"kind": "dask", "scheduler": _check_scheduler(scheduler)}
    else:
        plan.info.executor = {"kind": "processes" if workers != 0 else "in-process",
                              "workers": workers if workers is not None
                              else default_workers()}
    # The writer locks the folder and clears an earlier report (or, resuming, takes its
    # results); a write failure stops the run and finish() raises it (OutputError, exit
    # code 2) after recording it if it can.
    writer = ReportWriter(plan.out_dir, plan.info, interval_s=report_interval_s,
                          campaign=plan.campaign, resume=resume)
    by_key = {(j.scenario.name, j.system.name): j for j in plan.jobs}
    earlier = [JobResult.from_record(by_key[(r["scenario"], r["system"])], r)
               for r in writer.resumed]
    done = {(r.scenario, r.system) for r in earlier}

    def report(result: JobResult) -> None:
        writer.add(result.to_dict())
        # in the trace CSV and the page now: not kept in memory for the whole run (the
        # plot signals only when the caller reads them: mil falsify's confirmation)
        result.outputs = None
        if not keep_series:
            result.series = {}
        if result.status == PASS:
            result.log = []

    results, interrupted = run_jobs([j for j in plan.jobs if (j.scenario.name, j.system.name)
                                     not in done], workers=workers, scheduler=scheduler,
                                    on_result=report, progress=progress,
                                    should_stop=lambda: writer.failed)
    results = sorted(earlier + results, key=lambda r: r.index)
    index = writer.finish("interrupted" if interrupted else "complete")
    statuses = {r.status for r in results}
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


def _check_scheduler(address: str) -> str:
    """The scheduler's address as it reports it (checked before anything is written)."""
    from distributed import Client  # optional, heavy: only for --scheduler

    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"cannot reach the Dask scheduler at {address!r}: {exc}",
                         field="--scheduler") from None
    try:
        return str(client.scheduler_info().get("address") or address)
    finally:
        client.close()


def verify(patterns: list[str], *, systems: list[str] | None = None,
           out_dir: str | Path | None = None, workers: int | None = None,
           scheduler: str | None = None, fmu_dir: str | Path | None = None,
           fmu_paths: Mapping[str, str | Path] | None = None, keep_going: bool = False,
           progress: bool = True, command: list[str] | None = None,
           report_interval_s: float = 2.0,
           allow_external_trajectories: bool | None = None,
           native: bool = False, parameters: Mapping[str, str] | None = None,
           allow_paths: tuple[str, ...] = (), seed: int | None = None, traces: str = "sample",
           trace_sample: int = TRACE_SAMPLE, resume: bool = False,
           keep_series: bool = False) -> RunSummary:
    """Everything `mil run` does: :func:`prepare` (load, check, build), then :func:`execute`
    (simulate, judge, report). Arguments map 1:1 to the command's options."""
    plan = prepare(patterns, systems=systems, out_dir=out_dir, fmu_dir=fmu_dir,
                   fmu_paths=fmu_paths, keep_going=keep_going, command=command,
                   allow_external_trajectories=allow_external_trajectories,
                   native=native, parameters=parameters, allow_paths=allow_paths, seed=seed,
                   traces=traces, trace_sample=trace_sample)
    return execute(plan, workers=workers, scheduler=scheduler, progress=progress,
                   report_interval_s=report_interval_s, resume=resume, keep_series=keep_series)


#: Real-time factors per worker behind --dry-run's estimate, whole campaigns on the quiet
#: 2-core machine (2026-12-25, main dbd4535, -j 2; docs/running.md "Benchmark: campaigns"):
#: the 300-run job of all shipped systems ran at 148x (Python FMUs) and 818x (native) in
#: all, so 74x and 409x per worker, rounded down. A loaded machine is slower.
DRY_RUN_XRT = {"python": 70.0, "native": 400.0}
#: OpenSCENARIO runs cost a worker DRY_RUN_XOSC_RUN_S each (loading the permutation's
#: storyboard, binding, the criteria) plus their simulated time at DRY_RUN_XRT_XOSC, the
#: speed of the storyboard, the sensor and the CCHD reference played in Python each step,
#: with native FMUs (with the Python FMUs their step cost adds): fitted to R157 4.3.2's
#: 1,225 runs (23,957 simulated s, 28.6 s wall) and 4.4.1's 29,750 runs (1,828,089 s,
#: 835.7 s) with native mpc, -j 2, 2026-12-25 at a4f3042 (docs/running.md).
DRY_RUN_XOSC_RUN_S = 0.042
DRY_RUN_XRT_XOSC = 4400.0
#: Runs per file whose constant-speed length stands for all (spread over the file).
DRY_RUN_SAMPLE = 24


def dry_run(patterns: list[str], *, systems: list[str] | None = None,
            parameters: Mapping[str, str] | None = None, allow_paths: tuple[str, ...] = (),
            seed: int | None = None, workers: int | None = None, native: bool = False) -> str:
    """What `mil run --dry-run` prints: the runs the patterns expand to and a time estimate
    (nothing built, simulated or written)."""
    import os

    import numpy as np

    from mil.scenario.openscenario import load_cases

    files = expand_patterns(patterns)
    xosc = [f for f in files if f.suffix.lower() == ".xosc"]
    yaml_files = [f for f in files if f.suffix.lower() != ".xosc"]
    scenarios, errors = load_scenarios(yaml_files)
    problems = [p for e in errors for p in e.problems]
    cases, xosc_problems, counts = load_cases(xosc, parameters=dict(parameters or {}),
                                              allow_paths=allow_paths, seed=seed)
    if problems or xosc_problems:
        raise ValidationError(problems + xosc_problems)
    n_sys = len(set(systems)) if systems else 1
    lines = [f"{'file':<60} {'runs':>8} {'outside':>8}"]
    if yaml_files:
        lines.append(f"{'mil scenarios (' + str(len(yaml_files)) + ' files)':<60} "
                     f"{len(scenarios):>8} {0:>8}")
    durations = {}
    for c in counts:
        lines.append(f"{printable(c.logical or Path(c.file).name, 60):<60} {c.within:>8} "
                     f"{c.outside:>8}")
    by_file: dict[tuple, list] = {}
    for case in cases:
        by_file.setdefault((str(case.path), case.logical_scenario), []).append(case)
    for key, group in by_file.items():  # a few runs spread over the file: their mean length
        sample = [group[int(i)] for i in np.linspace(0, len(group) - 1, min(len(group), DRY_RUN_SAMPLE))]
        durations[key] = float(np.mean([c.constant_speed_duration_s() for c in sample]))
    sim_yaml = sum(float(s.duration_s) for s in scenarios)
    sim_xosc = sum(durations[k] * len(g) for k, g in by_file.items())
    simulated = sim_yaml + sim_xosc
    total = (len(scenarios) + len(cases)) * n_sys
    kind = "native" if native else "python"
    w = workers or os.cpu_count() or 1
    # the Python FMUs' step cost adds to the storyboard's (the native ones' is in the fit)
    xrt_xosc = 1.0 / (1.0 / DRY_RUN_XRT_XOSC + (0.0 if native else 1.0 / DRY_RUN_XRT[kind]))
    est = n_sys * (sim_yaml / DRY_RUN_XRT[kind] + sim_xosc / xrt_xosc
                   + len(cases) * DRY_RUN_XOSC_RUN_S) / w
    lines.append(f"total: {total} runs ({n_sys} system{'s' if n_sys != 1 else ''}), "
                 f"{sum(c.outside for c in counts)} outside the constraints (not run), "
                 f"about {simulated * n_sys:,.0f} simulated s (the mean length of {DRY_RUN_SAMPLE} runs per "
                 "file with the Ego at constant speed)")
    lines.append(f"estimate: about {est / 60:.1f} min on {w} worker{'s' if w != 1 else ''} "
                 f"with {kind} FMUs (at {DRY_RUN_XRT[kind]:.0f}x real time per worker, "
                 f"OpenSCENARIO runs at {xrt_xosc:.0f}x plus {DRY_RUN_XOSC_RUN_S * 1000:.0f} ms "
                 "each)")
    return "\n".join(lines)
