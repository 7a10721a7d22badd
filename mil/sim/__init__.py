"""Closed-loop simulation: system files (:mod:`.system`, :mod:`.wiring`), the per-process FMU
cache (:mod:`.fmu_cache`), the fmpy co-simulation master (:mod:`.master`) and its in-process
reference loop (:mod:`.reference`); what a worker runs (:mod:`.jobs`), the worker pool and
Dask (:mod:`.pool`), and the whole `mil run` (:mod:`.plan`)."""
