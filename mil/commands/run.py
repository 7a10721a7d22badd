"""`mil run` (placeholder until implemented)."""
from __future__ import annotations

HELP = "run (not implemented yet)"


def add_arguments(parser):
    pass


def run(args) -> int:
    from mil.errors import MilError

    raise MilError("mil run is not implemented yet")
