"""Exports to other tools' formats: a system on a scenario as SSP 1.0 (:mod:`mil.export.ssp`),
scenarios as ASAM OpenSCENARIO + OpenDRIVE (:mod:`mil.export.xosc`)."""
