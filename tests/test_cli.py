"""The command line: help texts, usage errors (one line, exit 2, no traceback), the console script."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from eulerlab.cli import build_parser, main


def _subcommands() -> dict[str, str]:
    """command -> its one-line summary, as the parser declares them."""
    action = next(a for a in build_parser()._actions if a.dest == "command")
    return {c.dest: c.help for c in action._choices_actions}


def _flat(text: str) -> str:
    return " ".join(text.split())


def test_top_level_help_lists_every_command(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["--help"])
    assert exit_.value.code == 0
    out = _flat(capsys.readouterr().out)
    for name, summary in _subcommands().items():
        assert f"{name} {_flat(summary)}" in out, f"`eulerlab --help` should list {name!r}: {summary!r}"


@pytest.mark.parametrize("name", sorted(_subcommands()))
def test_command_help_matches_the_summary(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main([name, "--help"])
    assert exit_.value.code == 0
    out = _flat(capsys.readouterr().out)
    summary = _subcommands()[name]
    assert out.startswith(f"usage: eulerlab {name}"), out[:80]
    assert _flat(summary[0].upper() + summary[1:]) in out, f"`eulerlab {name} --help` should say {summary!r}"
    for option in re.findall(r"\[(--[a-z-]+)", out):
        assert option in out.split("options:")[-1], f"{option} is in the usage line but not described"


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    from importlib.metadata import version

    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out.strip() == f"eulerlab {version('eulerlab')}"


def test_conventions_lists_all(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["conventions"]) == 0
    out = capsys.readouterr().out
    for seq in ("XYZ", "zxz", "aerospace"):
        assert seq in out


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("files")
    np.save(d / "two.npy", np.stack([np.eye(3), np.eye(3)]))
    (d / "bad.csv").write_text("1,0,0,0,1,0,0,0\n")
    (d / "notes.txt").write_text("not matrices\n")
    return d


USAGE_ERRORS = {
    "conventions-bad-seq": (["conventions", "XXY"], "XXY"),
    "check-no-module": (["check", "no_such_module_xyz"], "no_such_module_xyz"),
    "check-bad-seq": (["check", "scipy", "--seq", "ZZZ"], "ZZZ"),
    "fit-missing-file": (["fit", "{d}/missing.npy", "--seq", "ZYX"], "missing.npy"),
    "fit-bad-columns": (["fit", "{d}/bad.csv", "--seq", "ZYX"], "line 1: 8 columns"),
    "fit-unknown-type": (["fit", "{d}/notes.txt", "--seq", "ZYX"], ".txt"),
    "fit-bad-seq": (["fit", "{d}/two.npy", "--seq", "ZQX"], "ZQX"),
    "fit-bad-sigma": (["fit", "{d}/two.npy", "--seq", "ZYX", "--sigma", "-1"], "-1"),
    "posterior-row": (["posterior", "{d}/two.npy", "--seq", "ZYX", "--sigma", "0.01", "--row", "5"], "--row 5"),
    "posterior-two-axes": (["posterior", "{d}/two.npy", "--seq", "XZ", "--sigma", "0.01"], "'XZ'"),
    "explore-two-axes": (["explore", "--seq", "XZ", "--middle", "1"], "'XZ'"),
    "adapters-unknown": (["adapters", "build", "no-such-adapter"], "no-such-adapter"),
    "demo-unknown-library": (["demo", "--library", "no-such-lib", "--out", "{d}/r"], "no-such-lib"),
    "demo-negative-seed": (["demo", "--seed", "-1", "--out", "{d}/r"], "--seed must be"),
    "check-negative-seed": (["check", "eulerlab", "--seed", "-2"], "--seed must be"),
    "check-html-unwritable": (["check", "eulerlab", "--seq", "ZYX", "--html", "/proc/eulerlab/r.html"], "/proc"),
    "check-nan-budget": (["check", "eulerlab", "--budget", "nan"], "--budget (seconds per convention) must be"),
    "check-negative-budget": (["check", "eulerlab", "--budget", "-3"], "got -3.0"),
    "matrix-zero-budget": (["matrix", "--only", "scipy", "--budget", "0"], "--budget (seconds per convention)"),
    "matrix-nan-budget": (["matrix", "--only", "scipy", "--budget", "nan"], "got nan"),  # inf: no limit
}


@pytest.mark.parametrize("argv, expected", USAGE_ERRORS.values(), ids=USAGE_ERRORS.keys())
def test_usage_error_is_one_line(argv: list[str], expected: str, files: Path,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    args = [a.format(d=files) for a in argv]
    assert main(args) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), f"expected one 'error:' line, got {captured.err!r}"
    assert expected in lines[0], f"the message should name {expected!r}: {lines[0]!r}"
    assert "Traceback" not in captured.out + captured.err


def test_debug_shows_the_traceback() -> None:
    with pytest.raises(ValueError, match="XXY"):
        main(["--debug", "conventions", "XXY"])
    with pytest.raises(ValueError, match="XXY"):
        main(["conventions", "XXY", "--debug"])


def test_console_script() -> None:
    proc = subprocess.run([sys.executable, "-m", "eulerlab.cli", "--help"], capture_output=True, text=True)
    assert proc.returncode == 0 and "demo" in proc.stdout, proc.stderr


# -- mistyped and abbreviated options ----------------------------------------------------------------

MISTYPED = [
    # (argv, what stderr must say): the mistyped option named, with the closest real one first, before a
    # missing required one
    pytest.param(["fit", "m.csv", "--sqe", "ZYX"], "unknown option --sqe (did you mean --seq", id="fit-sqe"),
    pytest.param(["check", "scipy", "--budegt", "1"], "unknown option --budegt (did you mean --budget",
                 id="check-budegt"),
    pytest.param(["posterior", "m.npy", "--seq", "ZYX", "--sigam", "0.01"],
                 "unknown option --sigam (did you mean --sigma", id="posterior-sigam"),
    pytest.param(["--debgu", "conventions"], "unknown option --debgu (did you mean --debug", id="top-level-debgu"),
    pytest.param(["check", "scipy", "--zzzz"], "unknown option --zzzz", id="nothing-close"),
    # abbreviations are refused, not expanded: a later option must not change an old command line
    pytest.param(["explore", "--seq", "ZYX", "--mid", "1"], "unknown option --mid (did you mean --middle",
                 id="abbreviation-refused"),
]


@pytest.mark.parametrize("argv, says", MISTYPED)
def test_a_mistyped_option_is_named_first(argv: list[str], says: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    err = _flat(capsys.readouterr().err)
    assert exit_.value.code == 2, f"eulerlab {' '.join(argv)}: expected exit 2, got {exit_.value.code}"
    assert says in err, f"eulerlab {' '.join(argv)}: expected {says!r} on stderr, got {err!r}"
    assert "required" not in err, f"the mistyped option must be named, not a missing one: {err!r}"


def test_a_missing_required_option_is_still_named(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["fit", "m.csv", "--degrees"])
    err = _flat(capsys.readouterr().err)
    assert exit_.value.code == 2 and "the following arguments are required: --seq" in err, err


@pytest.mark.parametrize("argv, says", [
    pytest.param(["check", "scipy", "--seq", "ZYx"], "invalid Euler sequence 'ZYx': mixes upper case", id="malformed"),
    pytest.param(["check", "scipy", "--seq", "XZ"], "scipy does not offer 'XZ'; it offers XYZ, XZY", id="not-offered"),
    pytest.param(["check", "pyglm", "--seq", "ZYX"], "pyglm does not offer 'ZYX'; it offers xyz", id="scalar-library"),
])
def test_a_sequence_an_adapter_lacks_is_named_with_the_library(argv: list[str], says: str,
                                                                capsys: pytest.CaptureFixture[str]) -> None:
    code = main(argv)
    err = _flat(capsys.readouterr().err)
    assert code == 2 and says in err, f"eulerlab {' '.join(argv)}: expected exit 2 and {says!r}, got {code}: {err!r}"
    assert "Adapter" not in err, f"a message must name the library, not a class: {err!r}"


@pytest.mark.parametrize("option, parse", [
    pytest.param("--json", lambda out: len(json.loads(out)["rows"]) == 4 or None, id="json"),
    pytest.param("--plot", lambda out: out.startswith("\x89PNG") or None, id="plot"),
])
def test_dash_writes_to_standard_output(option: str, parse: Any, tmp_path: Path) -> None:
    """``-`` names standard output where a command writes a file (it wrote a file named ``-``); the
    messages then go to stderr, so what stdout holds is the result alone."""
    if option == "--json":
        np.save(tmp_path / "m.npy", np.eye(3)[None].repeat(4, axis=0))
        argv = ["fit", "m.npy", "--seq", "ZYX", "--json", "-"]
    else:
        argv = ["explore", "--seq", "ZYX", "--middle", "1.5", "--plot", "-"]
    proc = subprocess.run([sys.executable, "-m", "eulerlab.cli", *argv], cwd=tmp_path, capture_output=True,
                          timeout=120, env={**os.environ, "MPLBACKEND": "Agg"})
    assert proc.returncode == 0, f"eulerlab {' '.join(argv)} exited {proc.returncode}: {proc.stderr.decode()[-1500:]}"
    assert parse(proc.stdout.decode("latin-1")) is not None, f"stdout is not the result: {proc.stdout[:200]!r}"
    assert not (tmp_path / "-").exists(), "a file named '-' was written"


_DEGREES_TARGET = '''
import numpy as np
import eulerlab
convention = "ZYX"
def compose(a):
    return eulerlab.compose(np.asarray(a), "ZYX", degrees=True)
def decompose(m):
    return eulerlab.decompose(np.asarray(m), "ZYX", degrees=True)
'''


@pytest.mark.parametrize("flag, warns", [pytest.param("--target-degrees", False, id="target-degrees"),
                                         pytest.param("--degrees", True, id="deprecated-degrees")])
def test_check_names_the_target_unit_target_degrees(flag: str, warns: bool, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    """``check``'s option for a target in degrees is ``--target-degrees``: ``--degrees`` means the
    unit of what the user reads and writes elsewhere, so here it still works but says so."""
    (tmp_path / "in_degrees.py").write_text(_DEGREES_TARGET)
    code = main(["check", str(tmp_path / "in_degrees.py"), flag, "--budget", "0.3", "--json", str(tmp_path / "r.json")])
    err = _flat(capsys.readouterr().err)
    failed = [p["name"] for p in json.loads((tmp_path / "r.json").read_text())["properties"] if p["status"] == "fail"]
    assert code == 0 and not failed, f"a degrees target checked with {flag} should pass, got exit {code}: {failed}"
    assert ("--degrees is deprecated: use --target-degrees" in err) is warns, f"{flag}: stderr was {err!r}"


@pytest.mark.parametrize("argv, dest", [
    pytest.param(["fit", "m.npy", "--seq", "ZYX"], "out", id="fit"),
    pytest.param(["demo"], "out", id="demo"),
    pytest.param(["adapters", "template", "c"], "output", id="adapters-template"),
])
@pytest.mark.parametrize("option", ["-o", "--out"])
def test_every_folder_or_store_option_is_o_or_out(argv: list[str], dest: str, option: str) -> None:
    """One spelling for "write it there": ``-o`` / ``--out`` on every command that writes a folder or
    a store (``adapters template`` had only ``-o`` / ``--output``, ``fit`` and ``demo`` only ``--out``)."""
    args = build_parser().parse_args([*argv, option, "there"])
    assert getattr(args, dest) == "there", f"eulerlab {' '.join(argv)} {option} there: {dest} = {getattr(args, dest)!r}"


@pytest.mark.parametrize("argv, code, says", [
    pytest.param(["--angles", "10,89.9,-20", "--degrees"], 0, "angles 10.0, 89.9, -20.0 (deg), 0.1 deg from the lock",
                 id="degrees"),
    pytest.param(["--angles", "0.2,1.5707,0.3"], 0, "angles 0.2, 1.5707, 0.3 (rad), 0.005519 deg from the lock",
                 id="radians"),
    pytest.param(["--middle", "1.5"], 0, "middle angle 1.5 (rad)", id="middle-only"),
    pytest.param(["--angles", "10,89.9,-20"], 2, "got 10.0; for degrees add --degrees", id="degrees-as-radians"),
    pytest.param(["--angles", "1,2"], 2, "--angles takes three comma-separated numbers", id="two-numbers"),
    pytest.param(["--angles", "1,x,2"], 2, "got '1,x,2'", id="not-a-number"),
])
def test_explore_takes_all_three_angles(argv: list[str], code: int, says: str, tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    got = main(["explore", "--seq", "ZYX", *argv, "--plot", str(tmp_path / "e.png")])
    printed = capsys.readouterr()
    text = _flat(printed.out if code == 0 else printed.err)
    assert got == code and says in text, (f"explore {' '.join(argv)}: expected exit {code} and {says!r}, "
                                          f"got {got}: {text[:300]!r}")


def _without_seconds(value: Any) -> Any:
    """A check's JSON less its timings (``seconds``), the one thing two runs may differ in."""
    if isinstance(value, dict):
        return {k: _without_seconds(v) for k, v in value.items() if k != "seconds"}
    if isinstance(value, list):
        return [_without_seconds(v) for v in value]
    return value


def test_check_with_samples_and_seed_repeats_exactly(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Under a count budget (--samples) two checks of a scalar target find the same, to the bit: the
    time budget alone gives as many samples as the machine's speed allows that day."""
    target = str(Path(__file__).resolve().parents[1] / "examples" / "my_euler.py")
    runs = {}
    for name, seed in (("first", "3"), ("again", "3"), ("other-seed", "4")):
        code = main(["check", target, "--samples", "150", "--seed", seed, "--json", str(tmp_path / f"{name}.json")])
        assert code == 1, f"my_euler.py has findings: expected exit 1, got {code}"
        runs[name] = _without_seconds(json.loads((tmp_path / f"{name}.json").read_text()))
    capsys.readouterr()
    assert runs["first"] == runs["again"], "two runs with --samples 150 --seed 3 should write the same JSON"
    samples = {p["samples"] for p in runs["first"]["properties"] if p.get("samples", 0) > 1}
    assert 150 in samples, f"--samples 150 should be the sampled properties' count per case, got {sorted(samples)}"
    assert runs["first"] != runs["other-seed"], "another --seed should draw other samples"


@pytest.mark.parametrize("command", [["check", "scipy", "--seq", "ZYX"], ["matrix", "--only", "scipy"], ["demo"]],
                         ids=["check", "matrix", "demo"])
@pytest.mark.parametrize("value", ["0", "-5", "1.5"])
def test_a_bad_sample_count_is_refused_before_any_work(command: list[str], value: str, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str],
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # the demo's report would go to ./report
    try:
        code = main([*command, "--samples", value])
    except SystemExit as exc:  # argparse's own refusal (not an integer)
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and "--samples" in err and value in err, f"expected exit 2 naming --samples {value}: {code}, {err}"
