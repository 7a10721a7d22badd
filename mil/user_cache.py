"""The user's cache folder: ``$MIL_CACHE_DIR``, default ``~/.cache/mil``."""
from __future__ import annotations

import os
from pathlib import Path


def cache_root() -> Path:
    root = os.environ.get("MIL_CACHE_DIR")
    return Path(root).expanduser() if root else Path.home() / ".cache" / "mil"
