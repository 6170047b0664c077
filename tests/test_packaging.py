"""``pip install .`` without the Makefile: the wheel holds the package, its typing marker, the
native adapters' sources, the examples and the compiled kernels (a py3-none platform wheel: one
ctypes library for every Python), and the installed copy runs on its own, on those kernels."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow  # 55-65 s, most of it compiling the kernels at -O3; `make test` runs the installed tree
def test_wheel_installs_and_runs(tmp_path: Path) -> None:
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path / "dist"),
                            str(ROOT)], capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stderr[-3000:]
    (wheel,) = (tmp_path / "dist").glob("eulerlab-*.whl")
    assert "-py3-none-" in wheel.name and not wheel.name.endswith("-any.whl"), (
        f"expected a py3-none platform wheel (with the compiled kernels), got {wheel.name}")
    site = tmp_path / "site"
    install = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site),
                              str(wheel)], capture_output=True, text=True, timeout=600)
    assert install.returncode == 0, install.stderr[-3000:]
    for part in ("eulerlab/py.typed", "eulerlab/adapters/native/rust/src/main.rs", "eulerlab/examples/notes_formula.py",
                 "eulerlab/cli/__main__.py", "eulerlab/_ckernels/kernels.c",
                 "eulerlab/_ckernels/libeulerlab_kernels.so"):
        assert (site / part).exists(), f"the wheel lacks {part}"
    probe = ("import eulerlab, importlib.metadata as m; from eulerlab import _ckernels; print(eulerlab.__file__); "
             "print(eulerlab.__version__ == m.version('eulerlab')); print(_ckernels.describe())")
    env = dict(os.environ, PYTHONPATH=str(site))
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    where, same_version, kernels = run.stdout.splitlines()
    assert where.startswith(str(site)) and same_version == "True", run.stdout
    assert kernels.startswith("compiled kernels from " + str(site)), f"the installed copy runs {kernels}"
    cli = subprocess.run([sys.executable, "-m", "eulerlab.cli", "check", "eulerlab.examples.notes_formula", "--budget",
                          "1"], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert cli.returncode == 1 and "round-trip" in cli.stdout, cli.stdout[-2000:] + cli.stderr[-2000:]
