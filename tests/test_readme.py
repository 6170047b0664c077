"""The README's and the documentation's examples run as written: every ``sh`` command and ``python``
block of ``README.md`` and ``docs/`` (each distinct one once), in a scratch directory holding copies
of ``examples/`` and ``properties/`` (so outputs land there), and the ``eulerlab --help`` block of
``docs/cli.md`` matches the real output. The ``bash`` Quick-start block (``make demo``, ``make
test``) is what ``.ci/run`` itself runs. The README stays a front page of at most 200 lines."""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
#: the pages whose examples run: the README, then the documentation's pages
PAGES = {"README": README, **{str(p.relative_to(ROOT / "docs").with_suffix("")): p.read_text()
                              for p in sorted((ROOT / "docs").rglob("*.md"))}}
BIN = Path(sys.executable).parent

# the examples' known findings: a check of my_euler.py or scipy fails (exit 1) by design
FAILING = ("eulerlab check", "pytest properties")
OUTPUT_OPTIONS = ("--json", "--html", "--plot", "--markdown", "--out")


def _blocks(lang: str) -> dict[str, str]:
    """Each distinct ``lang`` block of the pages, first where it appears: {block: "page-index"}."""
    out: dict[str, str] = {}
    for page, text in PAGES.items():
        for i, block in enumerate(re.findall(rf"^```{lang}\n(.*?)^```", text, flags=re.S | re.M)):
            out.setdefault(block, f"{page}-{i}")
    return out


def _commands() -> list[str]:
    out = []
    for block in _blocks("sh"):
        for line in block.splitlines():
            command = line.split("  #")[0].strip()
            if command and command not in out:
                out.append(command)
    return out


@pytest.fixture
def scratch(tmp_path: Path) -> Path:
    for name in ("examples", "properties"):
        shutil.copytree(ROOT / name, tmp_path / name, ignore=shutil.ignore_patterns("__pycache__"))
    return tmp_path


def _env() -> dict[str, str]:
    return dict(os.environ, PATH=f"{BIN}{os.pathsep}{os.environ['PATH']}", COLUMNS="100", MPLBACKEND="Agg")


def test_readme_has_examples() -> None:
    assert len(_commands()) >= 10 and len(_blocks("python")) >= 7, "the README and docs lost their examples"


def test_readme_is_a_front_page() -> None:
    lines = README.count("\n")
    assert lines <= 200, f"the README should be a front page of at most 200 lines (the rest in docs/), got {lines}"
    assert "## Install" in README and "make docs" in README, "the README should say how to install and where docs are"


@pytest.mark.parametrize("command", _commands())
def test_readme_command(command: str, scratch: Path) -> None:
    proc = subprocess.run(command, shell=True, cwd=scratch, env=_env(), capture_output=True, text=True, timeout=600)
    expected = 1 if command.startswith(FAILING) else 0
    assert proc.returncode == expected, (f"`{command}` exited {proc.returncode}, expected {expected}\n"
                                         f"stdout:\n{proc.stdout[-3000:]}\nstderr:\n{proc.stderr[-3000:]}")
    assert "Traceback" not in proc.stderr, proc.stderr
    words = shlex.split(command)
    for option, value in zip(words, words[1:]):
        if option in OUTPUT_OPTIONS:
            assert (scratch / value).exists(), f"`{command}` should have written {value}"


@pytest.mark.parametrize("code", list(_blocks("python")), ids=list(_blocks("python").values()))
def test_readme_python_block(code: str, scratch: Path) -> None:
    proc = subprocess.run([sys.executable, "-c", code], cwd=scratch, env=_env(), capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, f"python block failed:\n{code}\nstderr:\n{proc.stderr[-3000:]}"


def test_readme_help_matches_the_command() -> None:
    block = re.search(r"<!-- eulerlab --help.*?-->\n```text\n(.*?)```", PAGES["cli"], flags=re.S)
    assert block, "docs/cli.md should show `eulerlab --help`"
    proc = subprocess.run([str(BIN / "eulerlab"), "--help"], env=_env(), capture_output=True, text=True)
    assert block.group(1).rstrip() == proc.stdout.rstrip(), (
        "docs/cli.md's `eulerlab --help` block is out of date; the command prints:\n" + proc.stdout)
