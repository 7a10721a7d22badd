"""Test-session settings shared by every test module."""
from __future__ import annotations

import os
import tempfile

# Keep the parsed-recording cache of mil.highd out of the user's home during tests:
# one throw-away folder per test session.
os.environ.setdefault("MIL_CACHE_DIR", tempfile.mkdtemp(prefix="mil-test-cache-"))
