"""`mil build` (placeholder until implemented)."""
from __future__ import annotations

HELP = "build (not implemented yet)"


def add_arguments(parser):
    pass


def run(args) -> int:
    from mil.errors import MilError

    raise MilError("mil build is not implemented yet")
