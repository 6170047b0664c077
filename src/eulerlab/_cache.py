"""eulerlab's cache folder (built native adapters, jax's compiled programs): one place that reads
``EULERLAB_CACHE``, so every user of the folder agrees on it."""

from __future__ import annotations

import os
from pathlib import Path

import platformdirs

__all__ = ["cache_root"]


def cache_root() -> Path:
    """``$EULERLAB_CACHE`` if set and not empty, else the platform's user cache folder for
    eulerlab (:func:`platformdirs.user_cache_dir`: ``$XDG_CACHE_HOME/eulerlab``, by default
    ``~/.cache/eulerlab``, on Linux); not created here."""
    env = os.environ.get("EULERLAB_CACHE")
    return Path(env) if env else Path(platformdirs.user_cache_dir("eulerlab", appauthor=False))
