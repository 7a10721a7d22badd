"""Helpers of the hostile-input tests: run `mil` in a subprocess and measure it.

``python tests/hostile_support.py RESULT.json ARGS...`` runs ``mil ARGS...`` in that process
and writes its exit code and peak resident memory (``resource.getrusage``: the process
itself, and its waited-for children) to RESULT.json.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from dataclasses import dataclass
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

#: Bounds every hostile case is held to (inputs here are all under 10 MB).
MAX_PEAK_MB = 500
MAX_STDERR_CHARS = 20_000


@dataclass
class Outcome:
    rc: int
    out: str
    err: str
    peak_mb: float

    def check(self, code: int = 2, names: tuple[str, ...] = (), absent: tuple[str, ...] = (),
              max_stderr: int = MAX_STDERR_CHARS) -> None:
        """The exit code, no traceback, every name in stderr, bounded output and memory."""
        text = self.out + self.err
        assert self.rc == code, f"exit {self.rc}, expected {code}\n{text[-3000:]}"
        assert "Traceback" not in text, text[-3000:]
        for name in names:
            assert name in self.err, f"{name!r} not named in:\n{self.err[-3000:]}"
        for name in absent:
            assert name not in text, f"{name!r} should not appear:\n{text[-3000:]}"
        assert len(self.err) < max_stderr, f"{len(self.err)} characters of stderr"
        assert "\x1b" not in text, "a raw control character reached the terminal"
        assert self.peak_mb < MAX_PEAK_MB, f"peak memory {self.peak_mb:.0f} MB"


def run_mil(args: list[str | os.PathLike], *, env: dict | None = None, cwd: Path | None = None,
            timeout: float = 180) -> Outcome:
    """``mil ARGS`` in a fresh interpreter; its exit code, output and peak memory."""
    result = Path(os.environ.get("TMPDIR", "/tmp")) / f"mil-probe-{os.getpid()}-{id(args)}.json"
    full_env = {**os.environ, **(env or {})}
    cmd = [sys.executable, str(Path(__file__).resolve()), str(result), *map(os.fsdecode, args)]
    proc = subprocess.run(cmd, capture_output=True, env=full_env, cwd=cwd, timeout=timeout)
    try:
        info = json.loads(result.read_text())
        result.unlink()
    except (OSError, ValueError):
        info = {"peak_mb": float("nan")}
    log = os.environ.get("MIL_HOSTILE_PEAKS")  # optional: collect the measured peaks
    if log:
        with open(log, "a", encoding="utf-8") as f:
            f.write(f"{info['peak_mb']:.0f} MB  {os.environ.get('PYTEST_CURRENT_TEST', '')}\n")
    return Outcome(proc.returncode, proc.stdout.decode("utf-8", "backslashreplace"),
                   proc.stderr.decode("utf-8", "backslashreplace"), info["peak_mb"])


def mil_run(patterns: list, fmus: Path, out: Path, *extra, env: dict | None = None,
            system: str = "human") -> Outcome:
    return run_mil(["run", *patterns, "--system", system, "--fmus", fmus, "--out", out,
                    "-j", "1", "--no-progress", *extra], env=env)


def results(out: Path) -> dict:
    return json.loads((out / "results.json").read_text())


def junit_well_formed(path: Path) -> None:
    from lxml import etree

    etree.fromstring(path.read_bytes())  # raises on a document that is not well-formed


# --- hostile files --------------------------------------------------------------------------


def alias_bomb(levels: int = 9, width: int = 9) -> str:
    """A ~1 KB YAML document whose alias ``*z`` expands to width**levels strings."""
    lines = ['a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    prev = "a"
    for k in range(levels):
        name = f"b{k}"
        lines.append(f"{name}: &{name} [" + ", ".join([f"*{prev}"] * width) + "]")
        prev = name
    return "\n".join(lines) + f"\nbomb: *{prev}\n"


def with_field(yaml_path: Path, key_path: list[str], value: object) -> Path:
    """Set one field of a scenario or system YAML (keys along ``key_path``)."""
    doc = yaml.safe_load(yaml_path.read_text())
    node = doc
    for key in key_path[:-1]:
        node = node.setdefault(key, {})
    node[key_path[-1]] = value
    yaml_path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return yaml_path


def replace_top_field_with_bomb(yaml_path: Path, key: str) -> Path:
    """The scenario with ``key:`` bound to an alias bomb."""
    doc = yaml.safe_load(yaml_path.read_text())
    doc.pop(key, None)
    text = alias_bomb().replace("bomb:", f"{key}:")
    yaml_path.write_text(text + yaml.safe_dump(doc, sort_keys=False))
    return yaml_path


def edit_csv_column(csv_path: Path, column: str, row: int, value: str) -> None:
    lines = csv_path.read_text().splitlines()
    header = lines[0].split(",")
    cells = lines[row + 1].split(",")
    cells[header.index(column)] = value
    lines[row + 1] = ",".join(cells)
    csv_path.write_text("\n".join(lines) + "\n")


def fmu_variant(good: Path, out: Path, *, drop: str | None = None,
                replace: dict[str, bytes] | None = None, add: dict[str, bytes] | None = None
                ) -> Path:
    """A copy of the FMU ``good`` with members dropped, replaced or added (any names)."""
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(out, "w") as dst:
        for info in src.infolist():
            if info.filename == drop:
                continue
            data = (replace or {}).get(info.filename, src.read(info))
            dst.writestr(info.filename, data)
        for name, data in (add or {}).items():
            dst.writestr(zipfile.ZipInfo(name), data)
    return out


def corrupt_member(fmu: Path, member: str) -> None:
    """Flip one byte inside a stored member's data (its CRC no longer matches)."""
    with zipfile.ZipFile(fmu) as z:
        info = z.getinfo(member)
    data = bytearray(fmu.read_bytes())
    name_len = int.from_bytes(data[info.header_offset + 26:info.header_offset + 28], "little")
    extra_len = int.from_bytes(data[info.header_offset + 28:info.header_offset + 30], "little")
    start = info.header_offset + 30 + name_len + extra_len
    data[start + info.compress_size // 2] ^= 0xFF
    fmu.write_bytes(bytes(data))


def descendants(pid: int) -> set[int]:
    """Every process below ``pid`` (from /proc)."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        children.setdefault(ppid, []).append(int(entry.name))
    found, todo = set(), [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            if c not in found:
                found.add(c)
                todo.append(c)
    return found


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


def mil_temp_entries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if re.match(r"(mil-|pymp-)", p.name))


def copy_fmus(built: dict[str, Path], folder: Path, names=("plant",)) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for n in names:
        shutil.copy(built[n], folder / f"{n}.fmu")
    return folder


def _probe(result: str, argv: list[str]) -> int:
    import resource

    from mil.cli import main

    try:
        rc = main(argv)
    except SystemExit as exc:
        rc = exc.code if isinstance(exc.code, int) else 2
    peak_kb = max(_own_peak_kb(), resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
    Path(result).write_text(json.dumps({"rc": rc, "peak_mb": peak_kb / 1024}))
    return rc


def _own_peak_kb() -> int:
    """This process's peak RSS. getrusage's ru_maxrss survives execve, so it would report
    the forking pytest process's size; /proc's VmHWM belongs to this image alone."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    except OSError:
        pass
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


if __name__ == "__main__":
    sys.exit(_probe(sys.argv[1], sys.argv[2:]))
