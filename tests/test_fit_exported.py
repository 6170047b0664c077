"""The iterative fit's on-disk caches, each checked in fresh processes: the programs kept on disk
(fitting/_exported.py), so that a fresh process that finds them runs the fit without tracing
optimistix (nor importing it) and gets the same bits, while a broken file or
EULERLAB_NO_JAX_CACHE=1 falls back to tracing, with the same result; and jax's persistent
compilation cache, used unless the user configured jax's or EULERLAB_NO_JAX_CACHE=1 refuses it.

One process per setting serves both caches (a jax import costs seconds of CPU): the default one
traces, exports and fills the compilation cache; the opt-out one writes neither."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

#: the tests share the module's fixtures (one process per setting): one xdist worker runs them
pytestmark = pytest.mark.xdist_group("fit-exported")

# jax is imported before eulerlab, as a user's script would: eulerlab still points its cache at its folder
PROBE = """
import json, sys
import jax
import numpy as np
import eulerlab
from eulerlab.fitting import fit
a = np.random.default_rng(0).uniform(-1, 1, (40, 2))
noisy = eulerlab.compose(a, "XZ") + np.random.default_rng(1).normal(0, 1e-3, (40, 3, 3))
res = fit(noisy, "XZ", method="iterative")
print(json.dumps({"angles": [v.hex() for v in res.angles.ravel().tolist()],
                  "stderr": [v.hex() for v in res.stderr.ravel().tolist()],
                  "result": list(res.result), "optimistix": "optimistix" in sys.modules,
                  "jax_cache_dir": jax.config.jax_compilation_cache_dir, "x64": bool(jax.config.jax_enable_x64)}))
"""


def _fit_in_a_fresh_process(cache: Path, **env: str) -> dict[str, Any]:
    """Run PROBE with EULERLAB_CACHE=cache and ``env`` (none of the caller's JAX_* settings nor its
    EULERLAB_NO_JAX_CACHE); return what it printed."""
    full = {k: v for k, v in os.environ.items() if not k.startswith("JAX_") and k != "EULERLAB_NO_JAX_CACHE"}
    run = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=300,
                         env={**full, "EULERLAB_CACHE": str(cache), **env})
    assert run.returncode == 0, f"the subprocess failed: {run.stderr[-3000:]}"
    result: dict[str, Any] = json.loads(run.stdout.strip().splitlines()[-1])
    return result


@pytest.fixture(scope="module")
def first(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """The first process with the default settings and an empty cache folder."""
    cache = tmp_path_factory.mktemp("cache")
    return cache, _fit_in_a_fresh_process(cache)


@pytest.fixture(scope="module")
def opted_out(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """A process with EULERLAB_NO_JAX_CACHE=1 and an empty cache folder."""
    cache = tmp_path_factory.mktemp("opted-out") / "el"
    return cache, _fit_in_a_fresh_process(cache, EULERLAB_NO_JAX_CACHE="1")


@pytest.fixture(scope="module")
def user_configured(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """A process whose user set jax's own cache folder (JAX_COMPILATION_CACHE_DIR, next to ``el``)."""
    folder = tmp_path_factory.mktemp("user-configured")
    return folder / "el", _fit_in_a_fresh_process(folder / "el", JAX_COMPILATION_CACHE_DIR=str(folder / "mine"))


def test_the_first_process_traces_and_exports(first: tuple[Path, dict[str, Any]]) -> None:
    cache, out = first
    files = sorted((cache / "jax-export").glob("*.bin"))
    assert out["optimistix"] and len(files) >= 1, f"expected the solver exported, got {files}"
    assert set(out["result"]) == {"successful"}, out["result"]


def test_a_later_process_reads_them_and_gets_the_same_bits(first: tuple[Path, dict[str, Any]]) -> None:
    cache, out = first
    again = _fit_in_a_fresh_process(cache)
    assert not again["optimistix"], "a process that found the exported programs should not import optimistix"
    assert again["angles"] == out["angles"] and again["stderr"] == out["stderr"], "exported and traced fits differ"


def test_a_broken_file_or_the_opt_out_falls_back_to_tracing(first: tuple[Path, dict[str, Any]],
                                                            opted_out: tuple[Path, dict[str, Any]],
                                                            tmp_path: Path) -> None:
    cache, out = first
    broken = tmp_path / "cache"
    (broken / "jax-export").mkdir(parents=True)
    for f in (cache / "jax-export").glob("*.bin"):
        (broken / "jax-export" / f.name).write_bytes(f.read_bytes()[:100])
    for label, got in (("truncated files", _fit_in_a_fresh_process(broken)), ("EULERLAB_NO_JAX_CACHE=1", opted_out[1])):
        assert got["optimistix"], f"with {label} the fit should trace optimistix again"
        assert got["angles"] == out["angles"], f"with {label} the fit differs from the exported one"
    assert not (opted_out[0] / "jax-export").exists(), "the opt-out must not write the export cache"


@pytest.mark.parametrize("setting", ["default", "opt-out", "user-configured"])
def test_the_persistent_jax_cache_is_used_unless_configured_or_refused(setting: str,
                                                                       request: pytest.FixtureRequest) -> None:
    fixture = {"default": "first", "opt-out": "opted_out", "user-configured": "user_configured"}[setting]
    cache, got = request.getfixturevalue(fixture)
    want = {"default": str(cache / "jax"), "opt-out": None, "user-configured": str(cache.parent / "mine")}[setting]
    assert (got["jax_cache_dir"], got["x64"]) == (want, False), \
        f"jax cache dir / x64 {got['jax_cache_dir']}, {got['x64']}, should be {want}, False"
    written = list((cache / "jax").glob("*"))
    assert (len(written) > 0) == (setting == "default"), f"files in eulerlab's jax cache: {written} [{setting}]"
