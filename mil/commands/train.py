"""`mil train` (placeholder until implemented)."""
from __future__ import annotations

HELP = "train (not implemented yet)"


def add_arguments(parser):
    pass


def run(args) -> int:
    from mil.errors import MilError

    raise MilError("mil train is not implemented yet")
