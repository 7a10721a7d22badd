"""`mil synth` (placeholder until implemented)."""
from __future__ import annotations

HELP = "synth (not implemented yet)"


def add_arguments(parser):
    pass


def run(args) -> int:
    from mil.errors import MilError

    raise MilError("mil synth is not implemented yet")
