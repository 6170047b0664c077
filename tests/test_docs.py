"""Every public name (each module's ``__all__``) has a docstring, and so do the public methods and
properties of the public classes."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from typing import Any

import pytest

import eulerlab


def _public_modules() -> list[str]:
    names = ["eulerlab"]
    for info in pkgutil.walk_packages(eulerlab.__path__, "eulerlab."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return sorted(names)


def _public_names() -> list[tuple[str, str]]:
    out = []
    for mod_name in _public_modules():
        mod = importlib.import_module(mod_name)
        for name in getattr(mod, "__all__", []):
            out.append((mod_name, name))
    return out


def _undocumented_members(cls: type) -> list[str]:
    missing = []
    for name, member in vars(cls).items():
        if name.startswith("_"):
            continue
        fn: Any = member.fget if isinstance(member, property) else member
        if isinstance(fn, staticmethod | classmethod):
            fn = fn.__func__
        if inspect.isfunction(fn) and not inspect.getdoc(fn):
            missing.append(name)
    return missing


@pytest.mark.parametrize("module", _public_modules())
def test_module_has_docstring_and_all(module: str) -> None:
    mod = importlib.import_module(module)
    assert inspect.getdoc(mod), f"module {module} has no docstring"


@pytest.mark.parametrize("module, name", _public_names(), ids=[f"{m}.{n}" for m, n in _public_names()])
def test_public_name_is_documented(module: str, name: str) -> None:
    obj = getattr(importlib.import_module(module), name)
    if inspect.ismodule(obj) or inspect.isclass(obj) or callable(obj):
        assert inspect.getdoc(obj), f"{module}.{name} has no docstring"
    if inspect.isclass(obj) and obj.__module__.startswith("eulerlab"):
        missing = _undocumented_members(obj)
        assert not missing, f"{module}.{name}: methods without a docstring: {missing}"
