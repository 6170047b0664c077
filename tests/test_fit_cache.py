"""The cache folder of the fit's exported programs (and the built adapters): EULERLAB_CACHE first,
then the platform's user cache folder (XDG_CACHE_HOME honoured on Linux)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from eulerlab._cache import cache_root

CASES = {
    "EULERLAB_CACHE wins": ({"EULERLAB_CACHE": "/tmp/el-cache", "XDG_CACHE_HOME": "/tmp/xdg"}, "/tmp/el-cache"),
    "XDG_CACHE_HOME": ({"EULERLAB_CACHE": "", "XDG_CACHE_HOME": "/tmp/xdg"}, "/tmp/xdg/eulerlab"),
    "the default": ({"EULERLAB_CACHE": None, "XDG_CACHE_HOME": None}, "HOME/.cache/eulerlab"),
}


@pytest.mark.skipif(sys.platform != "linux", reason="the XDG layout is Linux's")
@pytest.mark.parametrize("env, want", CASES.values(), ids=CASES.keys())
def test_the_cache_folder(env: dict[str, str | None], want: str, tmp_path: Path,
                          monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HOME", str(tmp_path))
    for name, value in env.items():
        if value is None:
            monkeypatch.delenv(name, raising=False)
        else:
            monkeypatch.setenv(name, value)
    expected = Path(want.replace("HOME", str(tmp_path)))
    assert cache_root() == expected, f"cache_root() = {cache_root()}, but should be {expected} [{env}]"
