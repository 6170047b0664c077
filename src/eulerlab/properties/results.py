"""Results of a check: one :class:`PropertyResult` per property, case and convention."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

import numpy as np

__all__ = ["CheckReport", "PropertyResult", "hexify"]

Status = Literal["pass", "fail", "skip"]


def hexify(x: Any) -> Any:
    """Nested lists of ``float.hex`` strings: the exact bits of an input, for reproduction."""
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0:
        return float(arr).hex()
    return [hexify(v) for v in arr]


def json_safe(x: Any) -> Any:
    """Plain Python for ``json.dump(..., allow_nan=False)``: numpy arrays and scalars become lists
    and numbers, NaN and infinities the strings ``"nan"``, ``"inf"``, ``"-inf"``."""
    if isinstance(x, np.ndarray):
        return json_safe(x.tolist())
    if isinstance(x, np.generic):
        return json_safe(x.item())
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    if isinstance(x, dict):
        return {str(k): json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [json_safe(v) for v in x]
    return x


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
        """A dict that ``json.dump`` writes as strict JSON: NaN and inf become "nan", "inf"."""
        return json_safe(asdict(self))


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
        """The report as strict-JSON-ready data (NaN and inf as strings)."""
        return {
            "target": self.target,
            "seq": self.seqs[0] if len(self.seqs) == 1 else self.seqs,
            "properties": [r.to_json() for r in self.results],
            "notes": self.notes,
            "seconds": self.seconds,
        }

    def write_json(self, path: str) -> None:
        """Write :meth:`to_json` to ``path``."""
        with open(path, "w") as fh:
            json.dump(self.to_json(), fh, indent=2, allow_nan=False)


def counterexample(inputs: Any, output: Any, error: float, **extra: Any) -> dict[str, Any]:
    """The dictionary stored in :attr:`PropertyResult.counterexample`."""
    return {"input": _plain(inputs), "input_hex": hexify(inputs), "output": _plain(output),
            "error": error if math.isfinite(error) else str(error), **extra}
