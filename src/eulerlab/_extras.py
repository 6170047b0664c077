"""The optional parts of eulerlab and the pip extra that installs each.

``pip install eulerlab`` is the core: compose / decompose, the property suites and ``eulerlab check``,
the closed-form fits, ``posterior(method="exact")`` and the CLI, on numpy, scipy, Hypothesis and rich.
The rest is imported where it is used, inside :func:`needs`, so that a missing library is one line
naming the extra that brings it (:class:`~eulerlab.errors.MissingLibrary`, an ImportError and a
ValueError) instead of a traceback::

    with needs("fit", "fit(method='iterative')"):
        import jax

A library that is installed but fails to import (a broken build, a missing shared object) is not
turned into that message: its own error goes through unchanged. :func:`require` asks the same
before any work (a command checks its options first), without importing anything.
"""

from __future__ import annotations

import contextlib
import importlib.util
import types
from collections.abc import Iterator, Sequence

from .errors import MissingLibrary

__all__ = ["EXTRAS", "FIGURES", "available", "needs", "pyplot", "require"]

#: extra -> the modules it installs that eulerlab imports (pyproject.toml's [project.optional-dependencies])
EXTRAS: dict[str, tuple[str, ...]] = {
    "fit": ("jax", "optimistix", "nlopt", "emcee"),
    "plots": ("matplotlib",),
    "dask": ("dask", "distributed", "zarr", "pyarrow"),
    "ulog": ("pyulog",),
    "ros": ("rosbags",),
}
#: what the figures are, in the message of a missing extra
FIGURES = "figures (corner_plot, series_plot, swing_plot, an HTML report's plots)"
#: what those bring with them: a missing one of these is the same extra's (jax without jaxlib)
_BROUGHT = {"fit": ("jaxlib", "equinox", "lineax", "flatbuffers")}


def _message(purpose: str, library: str, extra: str) -> str:
    return f"{purpose}: {library} is not installed; pip install 'eulerlab[{extra}]'"


def _extra(extra: str) -> tuple[str, ...]:
    if extra not in EXTRAS:
        raise ValueError(f"unknown extra {extra!r}; expected one of {', '.join(EXTRAS)}")
    return EXTRAS[extra]


@contextlib.contextmanager
def needs(extra: str, purpose: str) -> Iterator[None]:
    """Turn the import of a missing library of ``extra`` inside the block into
    :class:`~eulerlab.errors.MissingLibrary`: "<purpose>: <library> is not installed; pip install
    'eulerlab[<extra>]'".

    Args:
        extra: a key of :data:`EXTRAS`.
        purpose: what the caller was doing, in the user's terms (e.g. "a robust fit (loss='huber')").
    """
    modules = _extra(extra) + _BROUGHT.get(extra, ())
    try:
        yield
    except ModuleNotFoundError as exc:
        top = (exc.name or "").partition(".")[0]
        if top not in modules:
            raise
        raise MissingLibrary(_message(purpose, top, extra), name=top) from exc


def _missing(extra: str, modules: Sequence[str] | None) -> str | None:
    """The first of ``modules`` (default: all of ``extra``'s) not found on the path; nothing is imported."""
    wanted = _extra(extra) if modules is None else modules
    return next((m for m in wanted if importlib.util.find_spec(m) is None), None)


def available(extra: str) -> bool:
    """Whether every library of ``extra`` is installed (found on the path; nothing is imported)."""
    return _missing(extra, None) is None


def require(extra: str, purpose: str, modules: Sequence[str] | None = None) -> None:
    """Raise :class:`~eulerlab.errors.MissingLibrary` naming the first library of ``extra`` (or of
    those of its ``modules`` the caller uses) that is not installed (see :func:`needs`); nothing is
    imported."""
    module = _missing(extra, modules)
    if module is not None:
        raise MissingLibrary(_message(purpose, module, extra), name=module)


def pyplot(purpose: str = FIGURES) -> types.ModuleType:
    """``matplotlib.pyplot`` on the Agg backend (files, no display), unless a backend was chosen
    already; :class:`~eulerlab.errors.MissingLibrary` naming the plots extra and ``purpose`` where
    matplotlib is not installed."""
    with needs("plots", purpose):
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
    return plt
