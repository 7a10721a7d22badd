"""`mil extract` (placeholder until implemented)."""
from __future__ import annotations

HELP = "extract (not implemented yet)"


def add_arguments(parser):
    pass


def run(args) -> int:
    from mil.errors import MilError

    raise MilError("mil extract is not implemented yet")
