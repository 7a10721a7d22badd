"""File names inside a report folder, trace CSVs and atomic writes."""
from __future__ import annotations

import hashlib
import math
import os
import re
import tempfile
from pathlib import Path

_SAFE_RE = re.compile(r"[^A-Za-z0-9_.-]+")
#: Longest slug in a report file name: with the hash and suffix a name stays far below the
#: 255-byte limit of file systems, whatever the scenario and system names.
_MAX_SLUG = 60


def _slug(text: str) -> str:
    return _SAFE_RE.sub("_", text).strip("._")[:_MAX_SLUG].strip("._") or "scenario"


def _short_hash(*parts: str) -> str:
    joined = "\0".join(parts).encode("utf-8", "surrogateescape")
    return hashlib.sha256(joined).hexdigest()[:10]


def page_name(scenario: str) -> str:
    """File name of a scenario's page: a readable slug plus a hash of the exact name, so
    distinct names (``dup``, ``.dup``, ``dup.``) never share a page."""
    return f"{_slug(scenario)}-{_short_hash(scenario)}.html"


def trace_name(scenario: str, system: str) -> str:
    """File name of a run's recorded outputs (unique per scenario × system)."""
    return f"{_slug(scenario)}.{_slug(system)}-{_short_hash(scenario, system)}.csv"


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
        # backslashreplace: a file name with undecodable bytes (kept by Python as lone
        # surrogates) is written as its escape instead of failing the whole report
        with os.fdopen(fd, "w", encoding="utf-8", errors="backslashreplace",
                       newline="\n") as f:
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
