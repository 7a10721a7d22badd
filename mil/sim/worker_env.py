"""Environment of a worker process, set before numpy loads there (the forkserver imports
this first): one worker per core, so BLAS thread pools inside a worker would only
oversubscribe the cores. A value the user set is kept."""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
