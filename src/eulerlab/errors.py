"""The exceptions shared across eulerlab's packages. This module imports nothing, so the
adapters, the property engine and the CLI can all import it without cycles (as Hypothesis keeps
its ``errors.py``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

__all__ = ["MissingLibrary", "ProtocolError", "RowErrors", "TargetError", "TargetFailure", "TargetValueError"]


class TargetError(ValueError):
    """The target cannot be loaded or does not look like an Euler implementation (exit status 2)."""


class MissingLibrary(ImportError, ValueError):
    """A library that an adapter or an optional part of eulerlab needs is not installed; the message
    names the pip extra that installs it. An ImportError, and a ValueError as every error the CLI
    prints as one line (exit status 2)."""


class ProtocolError(RuntimeError):
    """An isolated implementation (a worker or adapter process) crashed, hung, exited, or answered
    something that is not the protocol. The engine records it as a failure of the input that
    caused it and goes on with a fresh process."""


class TargetFailure(RuntimeError):
    """The implementation under test raised on a call made through its worker process; the
    message is the target's own exception text (type, message and where)."""


class TargetValueError(ValueError):
    """The isolated implementation raised ValueError (an acceptable answer to bad input); the
    message is its own exception text."""


class RowErrors(Exception):
    """Raised by a batched implementation that failed on some rows only: carries the values of
    the others (NaN where failed) and one message or None per row, so nothing is re-run."""

    def __init__(self, values: NDArray[np.floating], errors: list[str | None]):
        super().__init__(f"{sum(e is not None for e in errors)} of {len(errors)} rows failed")
        self.values = values
        self.errors = errors
