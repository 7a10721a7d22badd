"""The `mil` subcommands, one module each (``HELP``, ``add_arguments``, ``run``)."""
from __future__ import annotations

from pathlib import Path

from mil.errors import InputError


def prebuilt_fmus(folder: str | None) -> dict[str, Path] | None:
    """``--fmus DIR``: the FMUs DIR/<name>.fmu by name; None without the option."""
    if not folder:
        return None
    path = Path(folder)
    if not path.is_dir():
        raise InputError("not a folder", file=str(path), field="--fmus")
    fmus = {p.stem: p for p in sorted(path.glob("*.fmu"))}
    if not fmus:
        raise InputError("no .fmu files in this folder", file=str(path), field="--fmus")
    return fmus
