"""Results of a check: one :class:`PropertyResult` per property, case and convention."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from .._output import strict_json, write_json

__all__ = ["CheckReport", "PropertyResult", "hexify"]

Status = Literal["pass", "fail", "skip"]


def hexify(x: Any) -> Any:
    """Nested lists of ``float.hex`` strings: the exact bits of an input, for reproduction."""
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0:
        return float(arr).hex()
    return [hexify(v) for v in arr]


def _plain(x: Any) -> Any:
    if x is None:
        return None
    arr = np.asarray(x, dtype=float)
    return arr.tolist()


@dataclass
class PropertyResult:
    """One row of a report.

    Attributes:
        name: property id with its case, e.g. ``"round-trip[near-lock]"``.
        family: the property family.
        seq: the convention it ran on.
        status: ``"pass"``, ``"fail"`` or ``"skip"``.
        max_error: the largest error measured (None where the property has none).
        counterexample: for failures, the minimal input found: ``{"input", "input_hex", "output",
            "error"}`` (angles in radians, matrices as nested lists).
        detail: what was measured / why it failed / why skipped.
        repro: a one-line Python snippet reproducing the counterexample.
        samples: inputs tried.
        seconds: time spent.
    """

    name: str
    family: str
    seq: str
    status: Status
    max_error: float | None = None
    counterexample: dict[str, Any] | None = None
    detail: str = ""
    repro: str | None = None
    samples: int = 0
    seconds: float = 0.0

    def to_json(self) -> dict[str, Any]:
        """A dict that ``json.dump(..., allow_nan=False)`` accepts: a non-finite ``max_error`` (or
        counterexample entry) is ``None`` beside ``max_error_nonfinite`` (``"nan"``, ``"inf"``, ...)."""
        return strict_json(asdict(self))


@dataclass
class CheckReport:
    """All results of ``eulerlab check TARGET``."""

    target: str
    seqs: list[str]
    results: list[PropertyResult] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def failed(self) -> list[PropertyResult]:
        """The failing results."""
        return [r for r in self.results if r.status == "fail"]

    @property
    def exit_code(self) -> int:
        """1 when any property fails, else 0."""
        return 1 if self.failed else 0

    def failed_families(self) -> set[str]:
        """The families with at least one failing property."""
        return {r.family for r in self.failed}

    def to_json(self) -> dict[str, Any]:
        """The report as strict-JSON-ready data (non-finite numbers as ``None`` plus a
        ``<key>_nonfinite`` field saying what they were; see :mod:`eulerlab._output`)."""
        return strict_json({
            "target": self.target,
            "seq": self.seqs[0] if len(self.seqs) == 1 else self.seqs,
            "properties": [asdict(r) for r in self.results],  # made strict once, with the rest
            "notes": self.notes,
            "seconds": self.seconds,
        })

    def write_json(self, path: str | Path) -> Path:
        """Write :meth:`to_json` to ``path`` as strict JSON, atomically; returns the path."""
        return write_json(path, self.to_json(), indent=2)


def counterexample(inputs: Any, output: Any, error: float, **extra: Any) -> dict[str, Any]:
    """The dictionary stored in :attr:`PropertyResult.counterexample` (numbers as they are; a
    non-finite ``error`` or ``output`` entry is written to JSON as ``None`` plus
    ``error_nonfinite`` / ``output_nonfinite``)."""
    return {"input": _plain(inputs), "input_hex": hexify(inputs), "output": _plain(output),
            "error": float(error), **extra}
