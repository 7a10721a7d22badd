"""The incremental report writer: pages as results arrive, summaries at intervals."""
from __future__ import annotations

import time
from pathlib import Path

from mil.report.html import index_html, scenario_html
from mil.report.names import atomic_write, page_name, trace_csv, trace_name
from mil.report.results import RunInfo, write_junit, write_results_json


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
