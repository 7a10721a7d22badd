"""Test-session settings shared by every test module."""
from __future__ import annotations

import os
import shutil
import tempfile

# Keep the parsed-recording cache of mil.highd out of the user's home during tests:
# one throw-away folder per test session, removed at its end.
_CACHE_DIR = None
if "MIL_CACHE_DIR" not in os.environ:
    _CACHE_DIR = tempfile.mkdtemp(prefix="mil-test-cache-")
    os.environ["MIL_CACHE_DIR"] = _CACHE_DIR


def pytest_sessionfinish(session, exitstatus):
    if _CACHE_DIR:
        shutil.rmtree(_CACHE_DIR, ignore_errors=True)
