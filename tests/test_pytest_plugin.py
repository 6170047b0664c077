"""The pytest plugin: ``pytest properties --impl TARGET`` runs the catalogue as ordinary tests."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: third-party plugins of the development environment that none of these runs uses: importing them
#: (zarr's, jaxtyping's, typeguard's) is over half of a pytest start-up's 1.2 CPU-s; eulerlab's plugin stays
OTHER_PLUGINS = ("-p", "no:zarr", "-p", "no:jaxtyping", "-p", "no:typeguard")


def _pytest(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "pytest", "properties", "-q", "-p", "no:cacheprovider", *OTHER_PLUGINS,
                           "--impl-budget", "2", "--impl-sweep", "3000", *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)


def test_a_correct_implementation_passes_the_suites() -> None:
    proc = _pytest("--impl", "tests/corpus/correct_zxz_batched.py")
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert " passed" in proc.stdout and "failed" not in proc.stdout


def test_a_buggy_implementation_fails_with_readable_ids() -> None:
    proc = _pytest("--impl", "tests/corpus/bug_no_lock_branch.py")
    assert proc.returncode == 1, proc.stdout[-3000:]
    assert "test_round_trip[ZYX-exact-lock]" in proc.stdout, proc.stdout[-3000:]
    assert "reproduce: import numpy as np" in proc.stdout


def test_seq_option_and_adapter_name() -> None:
    proc = _pytest("--impl", "eulerlab", "--seq", "zxz", "-k", "round_trip", "-rA")  # -rA: the passed tests' ids
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert "test_round_trip[zxz-" in proc.stdout, f"expected the ids to carry --seq zxz:\n{proc.stdout[-3000:]}"


def test_without_impl_everything_skips() -> None:
    proc = _pytest()
    assert proc.returncode == 0 and "skipped" in proc.stdout, proc.stdout[-2000:]


# -- the suites installed with the package (eulerlab.suites), the plugin only when asked -------------------

def _pytest_elsewhere(cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    """pytest run in ``cwd``, a folder outside the repository (no pyproject, no properties/ folder)."""
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *OTHER_PLUGINS, *args],
                          cwd=cwd, capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize(("impl", "status", "text"), [
    pytest.param("correct_zxz_batched.py", 0, " passed", id="correct-passes"),
    pytest.param("bug_no_lock_branch.py", 1, "test_round_trip[ZYX-exact-lock]", id="buggy-fails-with-ids"),
])
def test_the_installed_suites_run_with_pyargs_outside_the_repository(tmp_path: Path, impl: str, status: int,
                                                                      text: str) -> None:
    proc = _pytest_elsewhere(tmp_path, "--pyargs", "eulerlab.suites", "--impl", str(ROOT / "tests" / "corpus" / impl),
                             "--impl-budget", "2", "--impl-sweep", "3000")
    assert proc.returncode == status and text in proc.stdout, \
        f"expected exit {status} and {text!r}, got {proc.returncode}:\n{proc.stdout[-3000:]}{proc.stderr[-1000:]}"


def test_the_installed_suites_without_impl_skip_saying_why(tmp_path: Path) -> None:
    proc = _pytest_elsewhere(tmp_path, "--pyargs", "eulerlab.suites", "-rs")
    assert proc.returncode == 0 and "skipped" in proc.stdout and "pass --impl TARGET" in proc.stdout, proc.stdout


def test_a_pytest_run_that_does_not_ask_sees_neither_the_plugin_nor_eulerlab(tmp_path: Path) -> None:
    (tmp_path / "test_probe.py").write_text(
        "import sys\n\ndef test_probe():\n    loaded = sorted(m for m in sys.modules if m.startswith('eulerlab'))\n"
        "    assert not loaded, f'eulerlab was imported into an unrelated pytest run: {loaded}'\n")
    proc = _pytest_elsewhere(tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:]
    helped = _pytest_elsewhere(tmp_path, "--help")
    assert "--impl" not in helped.stdout, "the plugin's options appear in an unrelated project's pytest --help"
    asked = _pytest_elsewhere(tmp_path, "--pyargs", "eulerlab.suites", "--help")
    assert "--impl" in asked.stdout, "pytest --pyargs eulerlab.suites --help should show the plugin's options"


@pytest.mark.parametrize(("args", "expected"), [
    pytest.param(["--pyargs", "eulerlab.suites"], True, id="the-package"),
    pytest.param(["--pyargs", "eulerlab.suites.test_round_trip"], True, id="one-module"),
    pytest.param(["properties", "--impl", "x.py"], True, id="impl"),
    pytest.param(["--impl-budget=2"], True, id="an-option-with-equals"),
    pytest.param(["tests", "-k", "impl"], False, id="unrelated"),
    pytest.param(["--pyargs", "eulerlab.suitesx"], False, id="another-package"),
])
def test_what_asks_for_the_plugin(args: list[str], expected: bool) -> None:
    from _eulerlab_pytestplugin import asked

    assert asked(args) is expected, f"asked({args}) should be {expected}"
