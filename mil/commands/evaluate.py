"""`mil evaluate` (placeholder until implemented)."""
from __future__ import annotations

HELP = "evaluate (not implemented yet)"


def add_arguments(parser):
    pass


def run(args) -> int:
    from mil.errors import MilError

    raise MilError("mil evaluate is not implemented yet")
