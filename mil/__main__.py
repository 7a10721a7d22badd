"""`python -m mil`: the same as the `mil` command."""
from __future__ import annotations

import sys

from mil.cli import main

sys.exit(main())
