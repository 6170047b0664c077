"""Conformance across many targets, and the reports a person reads.

* :func:`run_matrix`: every adapter x every convention, in parallel processes or on a Dask cluster
  (:func:`connect`; ``distributed`` is imported only then);
* :func:`render` (terminal), :func:`to_markdown` and :class:`HtmlReport` (a self-contained page for
  checks, fits, series and posteriors); :func:`verdict`, a check's one line.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ._html import HtmlReport
from ._matrix import run_matrix
from ._report import render, to_markdown, verdict

if TYPE_CHECKING:
    from distributed import Client, LocalCluster

__all__ = ["HtmlReport", "connect", "render", "run_matrix", "to_markdown", "verdict"]


def connect(address: str | None, workers: int | None) -> tuple[Client, LocalCluster | None]:
    """A Dask client of the scheduler at ``address``, or (``"local"`` or None) of a new ``LocalCluster`` of
    ``workers`` processes, for :func:`run_matrix`: (client, the cluster to close or None). Imports
    ``distributed`` only when called.

    Raises:
        ValueError: no scheduler answers at ``address``.
    """
    from ._distributed import connect as connect_client  # distributed is heavy and optional

    return connect_client(address, workers)
