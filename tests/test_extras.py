"""``pip install eulerlab`` is the core; the extras add the rest, and a missing one is one line naming it.

The core is simulated exactly: a folder of links to the installed distributions that the core's
requirements bring (numpy, scipy, Hypothesis, rich and what they need, found from the installed
metadata), on ``sys.path`` of an interpreter started without its site-packages. In it ``check``, the
closed-form fits, ``posterior(method="exact")``, ``explore`` and the readers work; each path of an extra
fails before any work with one line, exit status 2, that names the extra (``make test-all`` also
installs the real wheel into a fresh venv: ``tests/test_packaging.py``)."""

from __future__ import annotations

import importlib.metadata as md
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from packaging.requirements import Requirement

import eulerlab
from eulerlab._extras import EXTRAS, needs
from eulerlab.errors import MissingLibrary

from ._logs import write_ulog

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"


def _key(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _closure(names: list[str]) -> set[str]:
    """The distributions ``names`` need, themselves included (requirements without an extra marker)."""
    seen: set[str] = set()
    todo = list(names)
    while todo:
        name = todo.pop()
        if _key(name) in seen:
            continue
        seen.add(_key(name))
        try:
            requires = md.distribution(name).requires or []
        except md.PackageNotFoundError:
            continue
        todo += [r.name for r in map(Requirement, requires) if r.marker is None or r.marker.evaluate({"extra": ""})]
    return seen


CORE = _closure([Requirement(r).name for r in md.requires("eulerlab") or [] if "extra ==" not in r])


@pytest.fixture(scope="module")
def core_site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder of links to the top-level modules of the core's distributions, and eulerlab's metadata
    (its entry points); eulerlab itself comes from ``src``."""
    site = tmp_path_factory.mktemp("core-site")
    for module, dists in md.packages_distributions().items():
        if any(_key(d) in CORE for d in dists):
            for dist in dists:
                for file in md.distribution(dist).files or []:
                    top = file.parts[0]
                    source = Path(str(file.locate())).parents[len(file.parts) - 1] / top
                    if (top == module or top.startswith((module + ".", module + "-"))) and not (site / top).exists():
                        (site / top).symlink_to(source)
    info = next(f for f in md.distribution("eulerlab").files or [] if f.parts[0].endswith(".dist-info"))
    (site / info.parts[0]).symlink_to(Path(str(info.locate())).parent)  # its entry points: the adapters
    return site


def _run(site: Path, code: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(SRC), str(site)]), "MPLBACKEND": "Agg", "COLUMNS": "200"}
    return subprocess.run([sys.executable, "-S", "-c", code], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=300)


def _cli(site: Path, argv: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return _run(site, f"import sys; from eulerlab.cli import main; sys.exit(main({argv!r}))", cwd)


def test_the_core_site_holds_the_core_and_no_extra(core_site: Path) -> None:
    proc = _run(core_site, "import importlib.util as u, json; print(json.dumps({m: u.find_spec(m) is not None for m "
                           f"in {sorted({m for ms in EXTRAS.values() for m in ms} | {'numpy', 'scipy', 'rich'})!r}}}))",
                core_site)
    found = json.loads(proc.stdout)
    assert found.pop("numpy") and found.pop("scipy") and found.pop("rich"), f"the core is missing: {proc.stderr}"
    assert not any(found.values()), f"an extra's library is importable in the core site: {found}"


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("extras")
    rng = np.random.default_rng(3)
    m = eulerlab.compose(rng.uniform(-1, 1, (20, 3)), "ZYX") + 1e-3 * rng.standard_normal((20, 3, 3))
    np.save(folder / "m.npy", m)
    write_ulog(folder / "a.ulg", np.arange(3) * 0.01, np.tile([1.0, 0.0, 0.0, 0.0], (3, 1)))
    (folder / "bag").mkdir()  # the reader asks for rosbags before it reads a bag
    return folder


# what works in the core: (id, argv, the exit status, a text the output holds)
CORE_COMMANDS = [
    ("check-scipy", ["check", "scipy", "--seq", "ZYX", "--samples", "2000", "--json", "c.json"], 1, "precision"),
    ("fit-closed-form", ["fit", "m.npy", "--seq", "ZYX", "--json", "f.json"], 0, "fitted 20"),
    ("explore-without-a-figure", ["explore", "--seq", "ZYX", "--middle", "1.5"], 0,
     "no figure (explore.png): matplotlib is not installed; pip install 'eulerlab[plots]'"),
    ("conventions", ["conventions", "ZYX"], 0, "ZYX"),
]


@pytest.mark.parametrize(("argv", "status", "text"), [c[1:] for c in CORE_COMMANDS], ids=[c[0] for c in CORE_COMMANDS])
def test_the_core_commands_run_without_any_extra(core_site: Path, files: Path, argv: list[str], status: int,
                                                 text: str) -> None:
    proc = _cli(core_site, argv, files)
    out = proc.stdout + proc.stderr
    assert proc.returncode == status and text in out, \
        f"`eulerlab {' '.join(argv)}` in the core: expected exit {status} and {text!r}, got {proc.returncode}:\n{out}"
    assert "Traceback" not in out, out


# what needs an extra: (id, argv, the extra named)
EXTRA_COMMANDS = [
    ("fit-huber", ["fit", "m.npy", "--seq", "ZYX", "--loss", "huber"], "fit"),
    ("fit-two-axes", ["fit", "m.npy", "--seq", "XZ"], "fit"),
    ("posterior", ["posterior", "m.npy", "--seq", "ZYX", "--sigma", "0.01"], "fit"),
    ("check-html", ["check", "scipy", "--seq", "ZYX", "--html", "r.html"], "plots"),
    ("explore-plot", ["explore", "--seq", "ZYX", "--middle", "1.5", "--plot", "e.png"], "plots"),
    ("demo", ["demo", "--out", "d"], "fit"),
    ("fit-zarr", ["fit", "m.zarr", "--seq", "ZYX"], "dask"),
    ("fit-out-parquet", ["fit", "m.npy", "--seq", "ZYX", "--out", "r.parquet"], "dask"),
    ("fit-scheduler", ["fit", "m.npy", "--seq", "ZYX", "--scheduler", "tcp://127.0.0.1:9"], "dask"),
    ("fit-ulog", ["fit", "--ulog", "a.ulg", "--seq", "ZYX", "--sigma", "1e-3"], "ulog"),
    ("fit-rosbag", ["fit", "--rosbag", "bag", "--seq", "ZYX", "--sigma", "1e-3"], "ros"),
    ("identify-ulog", ["identify", "--ulog", "a.ulg", "--angles", "m.npy"], "ulog"),
]


@pytest.mark.parametrize(("argv", "extra"), [c[1:] for c in EXTRA_COMMANDS], ids=[c[0] for c in EXTRA_COMMANDS])
def test_a_missing_extra_is_one_line_naming_it(core_site: Path, files: Path, argv: list[str], extra: str) -> None:
    (files / "m.zarr").mkdir(exist_ok=True)
    proc = _cli(core_site, argv, files)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and f"pip install 'eulerlab[{extra}]'" in lines[0], \
        f"`eulerlab {' '.join(argv)}` in the core: expected exit 2 and one line naming eulerlab[{extra}], got " \
        f"{proc.returncode}:\n{proc.stderr}"
    assert not any((files / name).exists() for name in ("r.html", "e.png", "d", "r.parquet")), \
        "nothing may be written when an extra is missing"


# the Python API: (id, code that raises MissingLibrary, the extra named)
API_CALLS = [
    ("fit-iterative", "fit(m, 'ZYX', method='iterative')", "fit"),
    ("fit-bounds", "fit(m, 'ZYX', bounds=[(-3, 3), (-1.5, 1.5), (-3, 3)])", "fit"),
    ("posterior-emcee", "posterior(m, 'ZYX', sigma=0.01)", "fit"),
    ("corner-plot", "corner_plot(posterior(m, 'ZYX', sigma=0.01, method='exact', n_samples=100), 'c.png')", "plots"),
]


@pytest.mark.parametrize(("call", "extra"), [c[1:] for c in API_CALLS], ids=[c[0] for c in API_CALLS])
def test_the_api_raises_missing_library_naming_the_extra(core_site: Path, files: Path, call: str, extra: str) -> None:
    code = ("import numpy as np, eulerlab\nfrom eulerlab.errors import MissingLibrary\n"
            "from eulerlab.fitting import fit, posterior, corner_plot\n"
            "m = eulerlab.compose([0.1, 0.2, 0.3], 'ZYX')\n"
            "print('exact', posterior(m, 'ZYX', sigma=0.01, method='exact', n_samples=100).samples.shape)\n"
            f"try:\n    {call}\nexcept MissingLibrary as exc:\n"
            "    print('missing', isinstance(exc, ImportError), exc)\n")
    proc = _run(core_site, code, files)
    assert proc.returncode == 0, proc.stderr
    assert "exact (100, 3)" in proc.stdout, f"posterior(method='exact') should work in the core: {proc.stdout}"
    assert "missing True" in proc.stdout and f"pip install 'eulerlab[{extra}]'" in proc.stdout, \
        f"{call}: expected a MissingLibrary (an ImportError) naming eulerlab[{extra}], got:\n{proc.stdout}{proc.stderr}"


def test_needs_passes_other_import_errors_through() -> None:
    """A library of the extra that is installed but broken, or a module of no extra, keeps its own error."""
    with pytest.raises(ModuleNotFoundError, match="not_a_module_of_any_extra"), needs("fit", "x"):
        import not_a_module_of_any_extra  # type: ignore[import-not-found]  # noqa: F401
    with pytest.raises(MissingLibrary, match=r"x: jaxlib is not installed; pip install 'eulerlab\[fit\]'"), \
            needs("fit", "x"):
        raise ModuleNotFoundError("No module named 'jaxlib'", name="jaxlib")
    with pytest.raises(ImportError, match="undefined symbol"), needs("fit", "x"):
        raise ImportError("jaxlib/xla_extension.so: undefined symbol", name="jaxlib")
    with pytest.raises(ValueError, match="unknown extra 'fitting'; expected one of fit, plots, dask"), \
            needs("fitting", "x"):
        pass


def test_with_the_plots_extra_explore_draws_its_default_figure(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    from eulerlab.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["explore", "--seq", "ZYX", "--middle", "1.5"]) == 0, capsys.readouterr()
    assert (tmp_path / "explore.png").stat().st_size > 0, "explore should write explore.png where matplotlib is"
