"""Targets named by a word (``scipy``, ``three``, ``eigen``): found through the ``eulerlab.adapters``
entry points, so this layer never imports the packages that provide them.

A provider is any object (usually a module) with

- ``names() -> list[str]``: the adapter names it offers, in the order to list them;
- ``load(name) -> object``: the implementation object (raises :class:`~eulerlab.errors.MissingLibrary`
  when its library cannot run here);
- ``out_of_process(name) -> bool``: True when the adapter runs in a process of its own already (a
  program in another language), so it needs no worker.

eulerlab registers :mod:`eulerlab.adapters` as the provider ``eulerlab``; another distribution adds its
own with ``[project.entry-points."eulerlab.adapters"] mine = "mypackage.adapters"``. When two providers
offer one name, the first in entry-point order wins. An adapter name is a word: a spec with a path
separator, a ``.py`` suffix or a ``:`` (a file, ``module:attr``) is never looked up, so loading one
does not read the installed distributions' metadata.
"""

from __future__ import annotations

import functools
import os
from typing import Protocol

__all__ = ["GROUP", "AdapterProvider", "adapter_names", "is_adapter", "load_adapter", "out_of_process"]

#: the entry-point group that lists adapter providers
GROUP = "eulerlab.adapters"


class AdapterProvider(Protocol):
    """What an ``eulerlab.adapters`` entry point loads (see the module docstring)."""

    def names(self) -> list[str]: ...

    def load(self, name: str) -> object: ...

    def out_of_process(self, name: str) -> bool: ...


@functools.cache
def _providers() -> tuple[AdapterProvider, ...]:
    # importlib.metadata (email, zipfile, ...) is 35 ms of a worker's 210 ms start: read only when a
    # word is looked up (measured 2026-12-25)
    from importlib.metadata import entry_points

    return tuple(ep.load() for ep in sorted(entry_points(group=GROUP), key=lambda ep: ep.name != "eulerlab"))


def _provider(name: str) -> AdapterProvider | None:
    return next((p for p in _providers() if name in p.names()), None)


def adapter_names() -> list[str]:
    """Every adapter name the installed providers offer (eulerlab's first)."""
    return list(dict.fromkeys(n for p in _providers() for n in p.names()))


def _word(spec: str) -> bool:
    return not spec.endswith(".py") and not any(c in spec for c in {":", "/", os.sep, os.altsep or "/"})


def is_adapter(spec: str) -> bool:
    """True when an installed provider offers ``spec`` as an adapter name."""
    return _word(spec) and _provider(spec) is not None


def load_adapter(name: str) -> object:
    """The adapter object registered as ``name``.

    Raises:
        ValueError: no provider offers ``name`` (the message lists the names there are).
        MissingLibrary: its library cannot run here.
    """
    provider = _provider(name)
    if provider is None:
        raise ValueError(f"unknown adapter {name!r}; expected one of {', '.join(adapter_names())}")
    return provider.load(name)


def out_of_process(name: str) -> bool:
    """True when adapter ``name`` runs in a process of its own (False for unknown names)."""
    provider = _provider(name) if _word(name) else None
    return provider is not None and provider.out_of_process(name)
