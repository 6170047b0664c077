"""The iterative fit's programs kept on disk (fitting/_exported.py): a fresh process that finds
them runs the fit without tracing optimistix (nor importing it) and gets the same bits; a broken
file or EULERLAB_NO_JAX_CACHE=1 falls back to tracing, with the same result."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

#: the tests share the module's fixture (a first process that traces and exports): one xdist worker runs them
pytestmark = pytest.mark.xdist_group("fit-exported")

PROBE = """
import json, sys
import numpy as np
import eulerlab
from eulerlab.fitting import fit
a = np.random.default_rng(0).uniform(-1, 1, (40, 2))
noisy = eulerlab.compose(a, "XZ") + np.random.default_rng(1).normal(0, 1e-3, (40, 3, 3))
res = fit(noisy, "XZ", method="iterative")
print(json.dumps({"angles": [v.hex() for v in res.angles.ravel().tolist()],
                  "stderr": [v.hex() for v in res.stderr.ravel().tolist()],
                  "result": list(res.result), "optimistix": "optimistix" in sys.modules}))
"""


def _fit_in_a_fresh_process(cache: Path, **env: str) -> dict:
    run = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=300,
                         env={**os.environ, "EULERLAB_CACHE": str(cache), **env})
    assert run.returncode == 0, run.stderr[-3000:]
    return json.loads(run.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def first(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    cache = tmp_path_factory.mktemp("cache")
    return cache, _fit_in_a_fresh_process(cache)


def test_the_first_process_traces_and_exports(first: tuple[Path, dict]) -> None:
    cache, out = first
    files = sorted((cache / "jax-export").glob("*.bin"))
    assert out["optimistix"] and len(files) >= 1, f"expected the solver exported, got {files}"
    assert set(out["result"]) == {"successful"}, out["result"]


def test_a_later_process_reads_them_and_gets_the_same_bits(first: tuple[Path, dict]) -> None:
    cache, out = first
    again = _fit_in_a_fresh_process(cache)
    assert not again["optimistix"], "a process that found the exported programs should not import optimistix"
    assert again["angles"] == out["angles"] and again["stderr"] == out["stderr"], "exported and traced fits differ"


def test_a_broken_file_or_the_opt_out_falls_back_to_tracing(first: tuple[Path, dict], tmp_path: Path) -> None:
    cache, out = first
    broken = tmp_path / "cache"
    (broken / "jax-export").mkdir(parents=True)
    for f in (cache / "jax-export").glob("*.bin"):
        (broken / "jax-export" / f.name).write_bytes(f.read_bytes()[:100])
    opted_out = _fit_in_a_fresh_process(tmp_path / "none", EULERLAB_NO_JAX_CACHE="1")
    for label, got in (("truncated files", _fit_in_a_fresh_process(broken)), ("EULERLAB_NO_JAX_CACHE=1", opted_out)):
        assert got["optimistix"], f"with {label} the fit should trace optimistix again"
        assert got["angles"] == out["angles"], f"with {label} the fit differs from the exported one"
    assert not (tmp_path / "none" / "jax-export").exists(), "the opt-out must not write the export cache"
