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
offer one name, the first in entry-point order wins.
"""

from __future__ import annotations

import functools
from importlib.metadata import entry_points
from typing import Protocol

__all__ = ["GROUP", "AdapterProvider", "adapter_names", "load_adapter", "out_of_process"]

#: the entry-point group that lists adapter providers
GROUP = "eulerlab.adapters"


class AdapterProvider(Protocol):
    """What an ``eulerlab.adapters`` entry point loads (see the module docstring)."""

    def names(self) -> list[str]: ...

    def load(self, name: str) -> object: ...

    def out_of_process(self, name: str) -> bool: ...


@functools.cache
def _providers() -> tuple[AdapterProvider, ...]:
    return tuple(ep.load() for ep in sorted(entry_points(group=GROUP), key=lambda ep: ep.name != "eulerlab"))


def _provider(name: str) -> AdapterProvider | None:
    return next((p for p in _providers() if name in p.names()), None)


def adapter_names() -> list[str]:
    """Every adapter name the installed providers offer (eulerlab's first)."""
    return list(dict.fromkeys(n for p in _providers() for n in p.names()))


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
    provider = _provider(name)
    return provider is not None and provider.out_of_process(name)
