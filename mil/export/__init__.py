"""Export of mil systems to other tools' formats (SSP 1.0: :mod:`mil.export.ssp`)."""
