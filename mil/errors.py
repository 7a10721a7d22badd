"""Exceptions that carry what went wrong, where, and what would be right.

The CLI turns every :class:`MilError` into one clear message and a non-zero exit code
(no traceback unless ``--debug``).
"""
from __future__ import annotations

from dataclasses import dataclass

#: Exit codes of the ``mil`` command (documented in README.md).
EXIT_OK = 0
EXIT_FAIL = 1  # a criterion failed
EXIT_BAD_INPUT = 2  # malformed file, bad option
EXIT_ERROR = 3  # a scenario could not be simulated (FMU error, NaN, crash)
EXIT_INTERRUPTED = 130


@dataclass(frozen=True)
class Problem:
    """One thing wrong with an input: where it is and what would be right."""

    file: str
    field: str
    message: str
    expected: str | None = None
    rows: str | None = None  # e.g. "rows 3, 17, 44" for tabular data

    def __str__(self) -> str:
        where = f"{self.file}: {self.field}" if self.field else self.file
        if self.rows:
            where += f" ({self.rows})"
        text = f"{where}: {self.message}"
        if self.expected:
            text += f" (expected {self.expected})"
        return text


class MilError(Exception):
    """Base class of every error mil reports to a user."""

    exit_code = EXIT_BAD_INPUT


class ValidationError(MilError):
    """An input file is malformed; carries every problem found, not just the first."""

    def __init__(self, problems: list[Problem]):
        self.problems = list(problems)
        n = len(self.problems)
        head = f"{n} problem{'s' if n != 1 else ''} found"
        super().__init__(head + ":\n" + "\n".join(f"  - {p}" for p in self.problems))


class InputError(MilError):
    """A single bad input (file missing, option out of range, ...)."""

    def __init__(self, message: str, *, file: str | None = None, field: str | None = None):
        self.file, self.field = file, field
        where = ": ".join(x for x in (file, field) if x)
        super().__init__(f"{where}: {message}" if where else message)


class SimulationError(MilError):
    """A co-simulation could not go on (FMU error status, NaN output, ...)."""

    exit_code = EXIT_ERROR
