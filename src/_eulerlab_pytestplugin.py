"""eulerlab's pytest entry point (``pytest11``): loads :mod:`eulerlab.properties.pytest_plugin` only
when the run asks for it, before pytest reads its options (see :mod:`eulerlab.suites`).

A top-level module of its own, as Hypothesis's ``_hypothesis_pytestplugin``: importing anything under
``eulerlab`` would import eulerlab's core (0.15 s) into every pytest run of an environment that has
eulerlab installed, asked or not. This one imports only pytest."""

from __future__ import annotations

from collections.abc import Sequence

import pytest

__all__ = ["PLUGIN", "asked"]

PLUGIN = "eulerlab.properties.pytest_plugin"
#: the plugin's options (any of them, ``--impl-budget=2`` too, asks for it)
OPTIONS = ("--impl", "--seq", "--impl-sweep", "--impl-budget")
SUITES = "eulerlab.suites"


def asked(args: Sequence[str]) -> bool:
    """Whether a pytest command line asks for the suites: it names ``eulerlab.suites`` (or one of its
    modules) or passes one of the plugin's options."""
    return any(a.split("=", 1)[0] in OPTIONS or a == SUITES or a.startswith(SUITES + ".") for a in args)


@pytest.hookimpl(tryfirst=True)
def pytest_load_initial_conftests(early_config: pytest.Config, parser: pytest.Parser, args: list[str]) -> None:
    if asked(args):
        early_config.pluginmanager.import_plugin(PLUGIN)  # its options are added now, before parsing
