"""Exports of mil scenarios to exchange formats: ASAM OpenSCENARIO (:mod:`mil.export.xosc`)."""
