"""``pip install .`` without the Makefile: the wheel holds the package, its typing marker, the
native adapters' sources and the examples, and the installed copy runs on its own."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_wheel_installs_and_runs(tmp_path: Path) -> None:
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path / "dist"),
                            str(ROOT)], capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stderr[-3000:]
    (wheel,) = (tmp_path / "dist").glob("eulerlab-*.whl")
    site = tmp_path / "site"
    install = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site),
                              str(wheel)], capture_output=True, text=True, timeout=600)
    assert install.returncode == 0, install.stderr[-3000:]
    for part in ("eulerlab/py.typed", "eulerlab/adapters/native/rust/src/main.rs", "eulerlab/examples/notes_formula.py",
                 "eulerlab/cli/__main__.py"):
        assert (site / part).exists(), f"the wheel lacks {part}"
    probe = ("import eulerlab, importlib.metadata as m; print(eulerlab.__file__); print(eulerlab.__version__ == "
             "m.version('eulerlab'))")
    env = dict(os.environ, PYTHONPATH=str(site))
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    where, same_version = run.stdout.split()
    assert where.startswith(str(site)) and same_version == "True", run.stdout
    cli = subprocess.run([sys.executable, "-m", "eulerlab.cli", "check", "eulerlab.examples.notes_formula", "--budget",
                          "1"], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert cli.returncode == 1 and "round-trip" in cli.stdout, cli.stdout[-2000:] + cli.stderr[-2000:]
