"""File names inside a report folder, trace CSVs and atomic writes."""
from __future__ import annotations

import math
import os
import re
import tempfile
from pathlib import Path

_SAFE_RE = re.compile(r"[^A-Za-z0-9_.-]+")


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




def format_number(v: object) -> str:
    """A value for people: 3 decimals, 1 above 100, "–" for none."""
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
