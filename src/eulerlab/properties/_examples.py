"""The example database: failing inputs kept from one check to the next.

A sampled property that fails saves its counterexample's parameters (the case's parameter vector,
exact float64 bits) under a key naming the target, the convention and the property's case. The next
check of the same target tries them again wherever its own sweep passes, so a failure found once,
by one seed or one lucky sample, is not lost to the next seed; an input that passes again is
deleted, so a fixed bug leaves nothing behind. The store is Hypothesis's
:class:`~hypothesis.database.DirectoryBasedExampleDatabase` (a file per example, safe for the
matrix's parallel cells), in ``<cache>/examples`` by default (:func:`examples_folder`).

The stored inputs never change what a sweep finds: a property that fails in the sweep is reported
as the sweep found it (and saved), one that passes is tried on the stored inputs too. Two checks
with the same ``samples`` and ``seed`` therefore write the same report whatever the store holds
from them.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from hypothesis.database import DirectoryBasedExampleDatabase

from .._cache import cache_root
from ..targets import Target
from ._root_causes import Relabelled

__all__ = ["EXAMPLES_ENV", "ExampleStore", "examples_folder"]

#: the environment variable that moves the default folder (the test suite points it at a temporary one)
EXAMPLES_ENV = "EULERLAB_EXAMPLES"
#: the most inputs tried again per (target, convention, case): the latest failures are kept
_MOST = 16


def examples_folder() -> Path:
    """Where the CLI keeps its example database.

    Returns:
        ``$EULERLAB_EXAMPLES`` if set and not empty, else ``examples`` in eulerlab's cache folder
        (``~/.cache/eulerlab/examples`` on Linux); not created here.

    Examples:
        >>> import os
        >>> from unittest.mock import patch
        >>> from eulerlab.properties import examples_folder
        >>> with patch.dict(os.environ, {"EULERLAB_EXAMPLES": "/srv/ci/examples"}):
        ...     print(examples_folder())
        /srv/ci/examples
    """
    env = os.environ.get(EXAMPLES_ENV)
    return Path(env) if env else cache_root() / "examples"


def _target_key(target: Target) -> str:
    """What names a target from one run to the next: its spec (a file's absolute path), load options
    and, for a relabelled one, the reading."""
    if isinstance(target, Relabelled):
        return f"{_target_key(target.inner)} read as {target.reading!r}"
    spec = target.name
    module, colon, attr = spec.partition(":")
    if module.endswith(".py") and Path(module).exists():
        spec = f"{Path(module).resolve()}{colon}{attr}"
    return f"{spec} {sorted(target.load_options.items())!r}"


class ExampleStore:
    """Failing parameter vectors by (target, convention, case), in a folder.

    Args:
        folder: where the examples are kept (created on the first save).
    """

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self._db = DirectoryBasedExampleDatabase(str(self.folder))

    def _key(self, target: Target, label: str) -> bytes:
        return f"{_target_key(target)}\0{target.seq}\0{label}".encode()

    def save(self, target: Target, label: str, params: np.ndarray) -> None:
        """Keep ``params`` (one parameter vector) as a failing input of ``label`` on ``target``."""
        self._db.save(self._key(target, label), np.asarray(params, dtype=np.float64).tobytes())

    def fetch(self, target: Target, label: str, width: int) -> np.ndarray:
        """The kept parameter vectors of ``label`` on ``target``, (k, width) (k <= 16; 0 rows: none).
        Values of another width (a case whose parameters changed) are dropped."""
        rows = [np.frombuffer(v, dtype=np.float64) for v in self._db.fetch(self._key(target, label))]
        kept = [r for r in rows if r.size == width][:_MOST]
        return np.stack(kept) if kept else np.empty((0, width))

    def delete(self, target: Target, label: str, params: np.ndarray) -> None:
        """Forget ``params``: it passes again."""
        self._db.delete(self._key(target, label), np.asarray(params, dtype=np.float64).tobytes())
