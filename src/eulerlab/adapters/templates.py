"""Starting points for an Euler implementation in another language: ``eulerlab adapters template LANG``.

Each template under ``eulerlab/templates/<lang>/`` is a complete, buildable project: a program that
speaks eulerlab's line protocol (checked with ``eulerlab check exec:'COMMAND'``) or, for C, a
shared library with a C ABI (``eulerlab check lib:PATH.so``). The protocol plumbing is done (parsing,
number formatting that round-trips doubles, ``NaN`` / ``Infinity`` tokens, per-row ``!message``
refusals, the ``hello`` line declaring the sequence and the functions offered); one marked region,
between :data:`BEGIN_MARKER` and :data:`END_MARKER`, holds the ``compose`` / ``decompose`` functions
the user fills in. As shipped they refuse every row ("not implemented"), so the template builds and
runs and ``eulerlab check`` fails honestly until they are written.

A second, optional region (:data:`QUATERNION_BEGIN_MARKER` ... :data:`QUATERNION_END_MARKER`) holds
``from_quaternion`` / ``to_quaternion`` (protocol version 2, ``docs/PROTOCOL.md``). As shipped they
are not offered: a program offers them once its region names their component order
(``QUATERNION_LAYOUT`` = ``"wxyz"`` or ``"xyzw"``), and may then stop offering the matrix pair
(``MATRICES`` = false: a quaternion-only target). The C library exports them always;
``eulerlab check lib:... --quaternion-layout wxyz|xyzw`` checks them.

:func:`render` copies a template, substituting the sequence (``{{SEQ}}``, and its kind, formula and
angle ranges in comments), and returns a :class:`Template` with the build and check commands;
:func:`describe` gives the same record for a folder already written.
"""

from __future__ import annotations

import shlex
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from ..conventions import SEQUENCES, Convention, convention

__all__ = ["BEGIN_MARKER", "END_MARKER", "LANGUAGES", "QUATERNION_BEGIN_MARKER", "QUATERNION_END_MARKER", "REGIONS",
           "Template", "describe", "fill", "render"]

SOURCES = Path(__file__).resolve().parent.parent / "templates"

#: The text on the line that opens the region the user fills in (and, below, the one that closes it).
BEGIN_MARKER = "==== eulerlab: your implementation below ===="
END_MARKER = "==== eulerlab: end of your implementation ===="
#: The lines around the optional region of the quaternion functions.
QUATERNION_BEGIN_MARKER = "==== eulerlab: your quaternion functions below (optional) ===="
QUATERNION_END_MARKER = "==== eulerlab: end of your quaternion functions ===="
#: region name (as :func:`fill` takes it) -> its (begin, end) markers
REGIONS: dict[str, tuple[str, str]] = {"implementation": (BEGIN_MARKER, END_MARKER),
                                       "quaternion": (QUATERNION_BEGIN_MARKER, QUATERNION_END_MARKER)}


@dataclass(frozen=True, kw_only=True)
class _Recipe:
    """How one language's template is built and run (paths relative to the template folder)."""

    kind: Literal["exec", "lib"]
    source: str  # the file that holds the marked region
    tools: tuple[str, ...]  # executables the build and the run need on PATH
    build: tuple[tuple[str, ...], ...]  # argv of each build step, run in the template folder
    run: tuple[str, ...]  # the program (exec) or the library file (lib); "{dir}/" marks a path in the folder


_RECIPES: dict[str, _Recipe] = {
    "c": _Recipe(kind="lib", source="euler.c", tools=("make", "cc"), build=(("make",),), run=("{dir}/libeuler.so",)),
    "cpp": _Recipe(kind="exec", source="main.cpp", tools=("cmake", "c++"),
                   build=(("cmake", "-S", ".", "-B", "build", "-DCMAKE_BUILD_TYPE=Release"),
                          ("cmake", "--build", "build")),
                   run=("{dir}/build/eulerlab-adapter",)),
    "rust": _Recipe(kind="exec", source="src/main.rs", tools=("cargo",), build=(("cargo", "build", "--release"),),
                    run=("{dir}/target/release/eulerlab-adapter",)),
    "javascript": _Recipe(kind="exec", source="adapter.js", tools=("node",), build=(),
                          run=("node", "{dir}/adapter.js")),
    "typescript": _Recipe(kind="exec", source="src/adapter.ts", tools=("node", "npm", "npx"),
                          build=(("npm", "install", "--no-audit", "--no-fund"), ("npx", "tsc")),
                          run=("node", "{dir}/dist/adapter.js")),
    "java": _Recipe(kind="exec", source="src/main/java/EulerlabAdapter.java", tools=("mvn", "java"),
                    build=(("mvn", "-q", "-B", "package"),),
                    run=("java", "-cp", "{dir}/target/classes", "EulerlabAdapter")),
    "go": _Recipe(kind="exec", source="main.go", tools=("go",), build=(("go", "build", "-o", "eulerlab-adapter", "."),),
                  run=("{dir}/eulerlab-adapter",)),
}

#: The template languages, as ``eulerlab adapters template LANG`` spells them.
LANGUAGES: tuple[str, ...] = tuple(_RECIPES)


@dataclass(frozen=True, kw_only=True)
class Template:
    """A rendered template and how to build and check it.

    Attributes:
        language: one of :data:`LANGUAGES`.
        seq: the sequence it implements (one of the 24 three-axis sequences).
        path: the folder it was written to (absolute).
        files: the files written (absolute paths).
        source: the file with the marked region to fill in.
        tools: the executables the build and the run need on PATH.
        build_steps: the argv of each build step, run in ``path`` (empty: nothing to build).
        target: the target for ``eulerlab check``: ``exec:COMMAND`` or ``lib:PATH``.
    """

    language: str
    seq: str
    path: Path
    files: tuple[Path, ...]
    source: Path
    tools: tuple[str, ...]
    build_steps: tuple[tuple[str, ...], ...]
    target: str

    @property
    def build_command(self) -> str:
        """The build as one shell line (``cd PATH && ...``), or a sentence when nothing is to be built."""
        if not self.build_steps:
            return f"nothing to build (the program runs from {shlex.quote(str(self.path))})"
        return " && ".join([f"cd {shlex.quote(str(self.path))}", *(shlex.join(step) for step in self.build_steps)])

    @property
    def check_args(self) -> tuple[str, ...]:
        """The arguments of ``eulerlab`` that check the built template (for :func:`eulerlab.cli.main`)."""
        return ("check", self.target, "--seq", self.seq)

    @property
    def check_command(self) -> str:
        """The check as one shell line: ``eulerlab check exec:'COMMAND' --seq SEQ``."""
        kind, _, rest = self.target.partition(":")
        return shlex.join(["eulerlab", "check"]) + f" {kind}:{shlex.quote(rest)} " + shlex.join(["--seq", self.seq])

    def missing_tools(self) -> list[str]:
        """The executables of :attr:`tools` that are not on PATH."""
        return [t for t in self.tools if shutil.which(t) is None]


def _substitutions(conv: Convention) -> dict[str, str]:
    """The text substituted into a template for ``conv``: ``{{SEQ}}``, ``{{KIND}}``, ``{{FORMULA}}``, ``{{RANGES}}``."""
    names = [conv.seq[k].lower() for k in range(3)]
    factors = [f"R{axis}(a{k + 1})" for k, axis in enumerate(names)]
    formula = "R = " + " ".join(factors if conv.intrinsic else factors[::-1])
    kind = ("intrinsic " if conv.intrinsic else "extrinsic ") + ("proper Euler" if conv.is_proper else "Tait-Bryan")
    middle = "[0, pi]" if conv.is_proper else "[-pi/2, pi/2]"
    return {"{{SEQ}}": conv.seq, "{{KIND}}": kind, "{{FORMULA}}": formula,
            "{{RANGES}}": f"a1, a3 in [-pi, pi], a2 in {middle}"}


def _sources(lang: str) -> list[Path]:
    root = SOURCES / lang
    return sorted(f for f in root.rglob("*") if f.is_file() and "__pycache__" not in f.parts)


def _validate(lang: str, seq: str) -> None:
    if lang not in _RECIPES:
        raise ValueError(f"unknown template language {lang!r}; expected one of {', '.join(LANGUAGES)}")
    if seq not in SEQUENCES:
        raise ValueError(f"a template implements a three-axis sequence; got {seq!r}, expected one of "
                         f"{', '.join(SEQUENCES)}")


def describe(lang: str, seq: str, path: str | Path) -> Template:
    """The :class:`Template` of the folder ``path`` that :func:`render` wrote for ``lang`` and ``seq``
    (its files, build and check commands); nothing is read or written.

    Raises:
        ValueError: an unknown language or sequence (the message lists the allowed values).
    """
    _validate(lang, seq)
    recipe = _RECIPES[lang]
    out = Path(path).absolute()
    files = tuple(out / f.relative_to(SOURCES / lang) for f in _sources(lang))
    run = [part.replace("{dir}", str(out)) for part in recipe.run]
    spec = run[0] if recipe.kind == "lib" else shlex.join(run)
    return Template(language=lang, seq=seq, path=out, files=files, source=out / recipe.source,
                    tools=recipe.tools, build_steps=recipe.build, target=f"{recipe.kind}:{spec}")


def render(lang: str, seq: str = "ZYX", dest: str | Path | None = None) -> Template:
    """Write the template for ``lang`` implementing ``seq`` into the folder ``dest``.

    Args:
        lang: one of :data:`LANGUAGES`.
        seq: one of the 24 three-axis sequences (``"ZYX"`` intrinsic, ``"xyz"`` extrinsic, ``"ZXZ"``...).
        dest: the folder to create (default ``./eulerlab-<lang>-<seq>``); it may exist only if empty.

    Returns:
        The :class:`Template`: where it is, the file to fill in, the build and the check commands.

    Raises:
        ValueError: an unknown language or sequence (the message lists the allowed values), or
            ``dest`` is a file or a folder that is not empty (nothing is overwritten).
    """
    _validate(lang, seq)
    out = Path(dest if dest is not None else f"eulerlab-{lang}-{seq}").absolute()
    if out.is_dir() and any(out.iterdir()):
        raise ValueError(f"{str(out)!r} is a folder that is not empty; expected a new or empty folder "
                         "(nothing was written: pass -o with another path)")
    if out.exists() and not out.is_dir():
        raise ValueError(f"{str(out)!r} is a file; expected a new or empty folder for the template")
    info = describe(lang, seq, out)
    subs = _substitutions(convention(seq))
    out.mkdir(parents=True, exist_ok=True)
    for f, target in zip(_sources(lang), info.files):
        text = f.read_text(encoding="utf-8")
        for key, value in subs.items():
            text = text.replace(key, value)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text, encoding="utf-8")
        target.chmod(f.stat().st_mode & 0o777 | 0o600)
    return info


def fill(source: str | Path, body: str, region: str = "implementation") -> None:
    """Replace the lines between the markers of ``region`` in a rendered template's ``source`` file
    with ``body`` (what a user does by hand; the tests and benchmarks splice in known bodies).

    Args:
        source: the template's :attr:`Template.source` file.
        body: the new lines of the region (the markers stay).
        region: one of :data:`REGIONS`: ``"implementation"`` (compose and decompose) or
            ``"quaternion"`` (the optional quaternion functions).

    Raises:
        ValueError: an unknown region, or the file does not hold exactly one such marked region.
    """
    if region not in REGIONS:
        raise ValueError(f"unknown template region {region!r}; expected one of {', '.join(REGIONS)}")
    begin_marker, end_marker = REGIONS[region]
    path = Path(source)
    lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    begin = [i for i, line in enumerate(lines) if begin_marker in line]
    end = [i for i, line in enumerate(lines) if end_marker in line]
    if len(begin) != 1 or len(end) != 1 or begin[0] > end[0]:
        raise ValueError(f"{path}: expected one marked region ({begin_marker!r} ... {end_marker!r}), found begin "
                         f"markers on lines {[i + 1 for i in begin]} and end markers on lines {[i + 1 for i in end]}")
    path.write_text("".join(lines[: begin[0] + 1]) + body + "".join(lines[end[0]:]), encoding="utf-8")
