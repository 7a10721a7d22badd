"""mil: an open FMI model-in-the-loop toolchain for ACC under aggressive cut-ins."""
from __future__ import annotations

__version__ = "0.1.0"
