"""Verification reports of a run: ``index.html``, ``scenarios/<page>.html``, ``junit.xml``,
``results.json`` (all written atomically, so a crash or Ctrl-C leaves the last valid one).

The HTML is self-contained (inline CSS, JS and data; no CDN, works offline); every name and
message from a scenario or an FMU is HTML-escaped, and the embedded JSON cannot close its
``<script>`` element.
"""
from __future__ import annotations

from mil.report.results import RESULTS_SCHEMA, RunInfo, results_document, summarize
from mil.report.writer import ReportWriter

__all__ = ["RESULTS_SCHEMA", "ReportWriter", "RunInfo", "results_document", "summarize"]
