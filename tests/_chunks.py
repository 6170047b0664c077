"""The chunks ``eulerlab fit`` reads and fits its input in, set by a test and watched.

A test that shrinks :data:`eulerlab.cli._fit.CHUNK` to put chunk edges where it wants them also
records each matrix fit the command makes, so it can assert that its chunks were the ones fitted:
a patch the command no longer reads would otherwise leave the test passing on one whole chunk.
"""

from __future__ import annotations

from typing import Any

import pytest

from eulerlab.cli import _fit


def fit_in_chunks(monkeypatch: pytest.MonkeyPatch, rows: int) -> list[int]:
    """Make ``eulerlab fit`` read and fit matrices ``rows`` at a time; the list it returns fills
    with the number of rows of each fit the command then makes, in order."""
    sizes: list[int] = []
    fit = _fit.run_fit

    def counting(matrices: Any, *args: Any, **kwargs: Any) -> Any:
        sizes.append(len(matrices))
        return fit(matrices, *args, **kwargs)

    monkeypatch.setattr(_fit, "CHUNK", rows)
    monkeypatch.setattr(_fit, "run_fit", counting)
    return sizes


def chunk_sizes(total: int, rows: int) -> list[int]:
    """The chunks ``total`` rows read ``rows`` at a time make: whole ones, then the rest."""
    return [rows] * (total // rows) + ([total % rows] if total % rows else [])
