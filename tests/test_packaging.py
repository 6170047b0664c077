"""What ``make dist`` ships: an sdist of an explicit list of files, and the wheel built from it,
repaired to a manylinux tag (one ctypes library of the compiled kernels serves every Python), that
installs into a fresh venv with the core's dependencies only and runs ``eulerlab check``, ``eulerlab
fit`` and ``pytest --pyargs eulerlab.suites`` there, on its compiled kernels."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import numpy as np
import pytest

import eulerlab

ROOT = Path(__file__).resolve().parents[1]
#: the top-level entries of the sdist (pyproject's [tool.scikit-build] sdist.include, and the metadata
#: that the build adds)
SDIST_TOP = {"src", "CMakeLists.txt", "pyproject.toml", "README.md", "LICENSE", "CHANGELOG.md", "Makefile",
             "mkdocs.yml", "tests", "properties", "fitting", "examples", "benchmarks", "docs", "PKG-INFO"}


def _members(sdist: Path) -> list[str]:
    with tarfile.open(sdist) as tar:
        return [name.split("/", 1)[1] for name in tar.getnames() if "/" in name]


def test_the_sdist_holds_the_listed_files_and_nothing_the_machine_left(tmp_path: Path) -> None:
    build = subprocess.run([sys.executable, "-m", "build", "--sdist", "--outdir", str(tmp_path), str(ROOT)],
                           capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, build.stderr[-3000:]
    (sdist,) = tmp_path.glob("eulerlab-*.tar.gz")
    members = _members(sdist)
    top = {m.split("/")[0] for m in members}
    assert top == SDIST_TOP, f"the sdist's top level: expected {sorted(SDIST_TOP)}, got {sorted(top)}"
    stray = [m for m in members if re.search(r"(__pycache__|\.pyc$|\.so$|_cache/)", m)]
    assert not stray, f"the sdist holds files the machine made: {stray[:10]}"
    for needed in ("src/eulerlab/_ckernels/kernels.c", "src/_eulerlab_pytestplugin.py", "src/eulerlab/py.typed",
                   "tests/corpus/__init__.py"):
        assert needed in members, f"the sdist lacks {needed}"


@pytest.mark.slow  # 60-90 s: the kernels compiled at -O3 from the sdist, a venv, the core's dependencies
def test_the_wheel_is_manylinux_and_runs_in_a_fresh_venv_with_the_core_only(tmp_path: Path) -> None:
    dist = tmp_path / "dist"
    made = subprocess.run(["make", "-C", str(ROOT), "dist", f"DIST={dist}"], capture_output=True, text=True,
                          timeout=900)
    assert made.returncode == 0, made.stdout[-2000:] + made.stderr[-3000:]
    wheels = list(dist.glob("eulerlab-*.whl"))
    assert len(wheels) == 1 and len(list(dist.glob("eulerlab-*.tar.gz"))) == 1, sorted(p.name for p in dist.iterdir())
    wheel = wheels[0]
    assert re.search(r"-py3-none-manylinux2014_x86_64\.manylinux_2_17_x86_64\.whl$", wheel.name), \
        f"expected a py3-none manylinux_2_17 wheel (an index accepts it), got {wheel.name}"
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    for part in ("eulerlab/py.typed", "eulerlab/adapters/native/rust/src/main.rs",
                 "eulerlab/examples/notes_formula.py", "eulerlab/cli/__main__.py", "eulerlab/_ckernels/kernels.c",
                 "eulerlab/_ckernels/libeulerlab_kernels.so"):
        assert part in names, f"the wheel lacks {part}"

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    install = subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "-q", str(wheel)],
                             capture_output=True, text=True, timeout=900)
    assert install.returncode == 0, install.stderr[-3000:]
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    probe = ("import eulerlab, importlib.util as u; from eulerlab import _ckernels; print(eulerlab.__file__); "
             "print(_ckernels.describe()); print([m for m in ('jax', 'matplotlib', 'dask') if u.find_spec(m)])")
    run = subprocess.run([str(venv / "bin" / "python"), "-c", probe], capture_output=True, text=True, env=env,
                         cwd=tmp_path, timeout=300)
    assert run.returncode == 0, run.stderr
    where, kernels, extras = run.stdout.splitlines()
    assert where.startswith(str(venv)) and kernels.startswith("compiled kernels from " + str(venv)), run.stdout
    assert extras == "[]", f"the core install pulled in an extra's library: {extras}"

    np.save(tmp_path / "m.npy", eulerlab.compose(np.random.default_rng(0).uniform(-1, 1, (50, 3)), "ZYX"))
    cli = venv / "bin" / "eulerlab"
    for argv, status, text in [(["check", "scipy", "--seq", "ZYX"], 1, "precision"),
                               (["fit", "m.npy", "--seq", "ZYX"], 0, "fitted 50"),
                               (["fit", "m.npy", "--seq", "ZYX", "--loss", "huber"], 2, "pip install 'eulerlab[fit]'")]:
        proc = subprocess.run([str(cli), *argv], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
        out = proc.stdout + proc.stderr
        assert proc.returncode == status and text in out, \
            f"`eulerlab {' '.join(argv)}` in the fresh venv: expected exit {status} and {text!r}, got " \
            f"{proc.returncode}:\n{out[-3000:]}"
    # the suites travel with the package: pytest, and no properties/ folder
    subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "-q", "pytest"], check=True, timeout=900)
    suites = subprocess.run([str(venv / "bin" / "python"), "-m", "pytest", "-q", "--pyargs", "eulerlab.suites",
                             "--impl", "eulerlab", "--seq", "ZYX", "--impl-sweep", "3000"], capture_output=True,
                            text=True, env=env, cwd=tmp_path, timeout=600)
    assert suites.returncode == 0 and " passed" in suites.stdout, suites.stdout[-3000:] + suites.stderr[-2000:]
