"""Built-in adapters map their library's conventions honestly: compose agrees with eulerlab's
reference on every convention the adapter declares (the library's other findings are the suites')."""

from __future__ import annotations

import numpy as np
import pytest

import eulerlab
from eulerlab import adapters
from eulerlab.properties import load_target
from eulerlab.targets._adapter import MissingLibrary

PYTHON_ADAPTERS = ["eulerlab", "scipy", "transforms3d", "pytransform3d", "spatialmath", "pyglm", "jaxlie",
                   "numpy-quaternion"]


def _declared(name: str) -> list[tuple[str, str]]:
    try:
        obj = adapters.load(name)
    except MissingLibrary:
        return [(name, "-")]
    return [(name, seq) for seq in obj.conventions]


CASES = [pair for name in PYTHON_ADAPTERS for pair in _declared(name)]


@pytest.mark.parametrize("name, seq", CASES, ids=[f"{n}-{s}" for n, s in CASES])
def test_compose_matches_the_reference(name: str, seq: str) -> None:
    if seq == "-":
        pytest.skip(f"{name} is not installed (pip install 'eulerlab[thirdparty]')")
    target = load_target(name, seq=seq, isolate=False)  # in this process: the mapping is tested, not the worker
    a = np.random.default_rng(0).uniform(-1.4, 1.4, (20, target.conv.n_axes))
    got = target.compose(a)
    assert not any(got.errors), got.errors[:3]
    err = float(np.max(np.abs(got.values - eulerlab.compose(a, seq))))
    assert err < 1e-12, f"{name} compose differs from eulerlab.compose(a, {seq!r}) by {err:.3g}"


def test_missing_library_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    from eulerlab.targets import _adapter

    with pytest.raises(MissingLibrary, match=r"eulerlab\[thirdparty\]"):
        _adapter.require("surely_not_installed_xyz", "surely-not-installed")


def test_unknown_adapter() -> None:
    with pytest.raises(ValueError, match="unknown adapter"):
        adapters.load("nope")


def test_missing_library_is_a_usage_error(monkeypatch: pytest.MonkeyPatch) -> None:
    import dataclasses

    from eulerlab.adapters import _transforms3d_euler
    from eulerlab.targets._load import TargetError

    fake = dataclasses.replace(_transforms3d_euler.ADAPTER, library=("surely_not_installed_xyz", "transforms3d"))
    monkeypatch.setattr(_transforms3d_euler, "ADAPTER", fake)
    with pytest.raises(TargetError, match=r"transforms3d is not installed: pip install 'eulerlab\[thirdparty\]'"):
        load_target("transforms3d", isolate=False)  # the patch lives in this process
