"""The fitting studies: pytest files with fixed seeds that also write their figures and tables to
``fitting/out/`` (or ``$EULERLAB_STUDY_OUT``)."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")


@pytest.fixture(scope="session")
def study_out() -> Path:
    out = Path(os.environ.get("EULERLAB_STUDY_OUT", Path(__file__).parent / "out"))
    out.mkdir(parents=True, exist_ok=True)
    return out
