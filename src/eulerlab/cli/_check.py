"""``eulerlab check``, ``fix``, ``matrix`` and ``adapters``: validating implementations, and the fix."""

from __future__ import annotations

import argparse
import os
import shlex
import shutil
import subprocess
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from rich.console import Console

from .._extras import require
from ..adapters import fixes, templates
from ..adapters.fixes import LANGUAGES as FIX_LANGUAGES
from ..io import atomic_write, check_outputs, say, wrote
from ..targets import QUATERNION_LAYOUTS
from ._progress import progress_bar

if TYPE_CHECKING:  # imported when a command runs: the properties pull in Hypothesis
    from ..properties import CheckOptions

Command = Callable[[str, str], argparse.ArgumentParser]


def add_commands(command: Command) -> None:
    """Declare the commands of this module on the parser."""
    p = command("check", "run the property catalogue on an Euler implementation")
    _target_options(p, "the convention to check (default: the declared one, or all an adapter offers)")
    p.add_argument("--from-quaternion", metavar="SYMBOL",
                   help="lib: the quaternion -> angles function's symbol (default from_quaternion, with "
                        "--quaternion-layout): void f(const double *q, double *angles)")
    p.add_argument("--to-quaternion", metavar="SYMBOL",
                   help="lib: the angles -> quaternion function's symbol (default to_quaternion, with "
                        "--quaternion-layout)")
    p.add_argument("--quaternion-layout", choices=QUATERNION_LAYOUTS,
                   help="lib: the order of the quaternion functions' components (w first or last)")
    p.add_argument("--degrees", action="store_true",
                   help="deprecated here: --target-degrees (in fit and explore --degrees is the unit of what you "
                        "read and write)")
    p.add_argument("--budget", type=float,
                   help="seconds per convention for scalar implementations (default 12); the check ends within "
                        "twice (budget + 3 x timeout) per convention plus 10 s, what it had no time for reported "
                        "as not run (inf: no limit)")
    p.add_argument("--samples", type=int, metavar="N",
                   help="samples per case of every property, instead of what the time budget allows: a run that "
                        "repeats exactly (with the same --seed)")
    p.add_argument("--seed", type=int, default=0, help="seed of the samples (default 0)")
    p.add_argument("--examples", metavar="DIR",
                   help="the example database: the failing inputs of a check are kept here and tried again by the "
                        "next check of the same target, where its own samples pass (default: <cache>/examples; "
                        "$EULERLAB_EXAMPLES moves it)")
    p.add_argument("--no-examples", action="store_true", help="keep no failing inputs and try none kept before")
    p.add_argument("--fail-on", metavar="KINDS", default="any",
                   help="the kinds of failure that make the exit status 1, comma-separated: wrong, imprecise, "
                        "non-canonical, fragile (default: any)")
    p.add_argument("--json", metavar="PATH", help="write the results as JSON")
    p.add_argument("--markdown", metavar="PATH", help="write the results as a Markdown table")
    p.add_argument("--html", metavar="PATH", help="write an HTML report (a directory, or a file ending in .html) "
                                                  "with the counterexamples and the round-trip error near the lock")
    p.set_defaults(func=check)
    p = command("fix", "write eulerlab's algorithm for a target's convention in its language and calling "
                       "convention, and check it")
    _target_options(p, "the convention to write (default: the one the target declares)")
    p.add_argument("--lang", choices=FIX_LANGUAGES,
                   help="the language to write (default: C for lib: targets, Python for Python targets, and for an "
                        "exec: program the language its command tells: JavaScript for node x.js, TypeScript for "
                        "x.ts, ts-node, tsx or a .js with a tsconfig.json in its folder or the one above, Java for "
                        "java ..., Go for go run, Rust for cargo run)")
    p.add_argument("-o", "--out", metavar="PATH",
                   help="the file (Python, C) or folder (the other languages: the template, filled in) to write "
                        "(default: NAME_fixed.py, NAME_fixed.c or NAME_fixed_LANG/ here, NAME the target's)")
    p.add_argument("--no-check", action="store_true", help="write the fix without building and checking it")
    p.set_defaults(func=fix)
    p = command("matrix", "run the suites over every available adapter: the conformance matrix")
    p.add_argument("--json", metavar="PATH", help="write all reports as JSON")
    p.add_argument("--markdown", metavar="PATH", help="write the matrix and the counterexamples as Markdown")
    p.add_argument("--only", nargs="*", metavar="NAME", help="only these adapters")
    p.add_argument("--workers", type=int, metavar="N",
                   help="run the (adapter, convention) cells in N processes at once (default: the number of CPU "
                        "cores; 1: one after another in this process)")
    p.add_argument("--budget", type=float, help="seconds per convention for scalar implementations (default 12)")
    p.add_argument("--samples", type=int, metavar="N",
                   help="samples per case of every property, instead of what the time budget allows: a run that "
                        "repeats exactly (with the same --seed)")
    p.add_argument("--seed", type=int, default=0, help="seed of the samples (default 0)")
    p.add_argument("--examples", metavar="DIR",
                   help="the example database: the failing inputs of a check are kept here and tried again by the "
                        "next check of the same target, where its own samples pass (default: <cache>/examples; "
                        "$EULERLAB_EXAMPLES moves it)")
    p.add_argument("--no-examples", action="store_true", help="keep no failing inputs and try none kept before")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the cells as tasks on a dask.distributed scheduler (e.g. tcp://host:8786), or 'local' "
                        "for a local cluster of --workers processes (the dask extra)")
    p.set_defaults(func=matrix)
    p = command("adapters", "list (`list`) or build (`build`) adapters, or write a template (`template LANG`)")
    p.add_argument("action", choices=["list", "build", "template"], nargs="?", default="list")
    p.add_argument("names", nargs="*", help="native adapters to build (default: all), or the template's language")
    p.add_argument("--seq", help="template: the sequence it implements (default ZYX)")
    p.add_argument("-o", "--out", "--output", dest="output", metavar="PATH",
                   help="template: the folder to write (default ./eulerlab-LANG-SEQ)")
    p.set_defaults(func=adapters)


def _outputs(args: argparse.Namespace, figures: Sequence[str] = ()) -> dict[str, str | Path | None]:
    """Every file the command will write, by option: ``--json``, ``--markdown`` and, for ``--html``,
    the page, the JSON behind it and the ``figures``."""
    from ..conformance import HtmlReport

    outputs: dict[str, str | Path | None] = {"--json": args.json, "--markdown": args.markdown}
    if getattr(args, "html", None):
        require("plots", "--html (the report's figures)")
        for role, path in HtmlReport.paths(args.html, figures, option="--html").items():
            outputs["--html" if role == "page" else f"--html ({'page data' if role == 'data' else role})"] = path
    return outputs


def check(args: argparse.Namespace, console: Console) -> int:
    """``eulerlab check TARGET``: exit 1 when a property fails. Every output path is checked
    before the target is loaded (see :func:`eulerlab.io._output.check_outputs`)."""
    from ..conformance import render, to_markdown
    from ..properties import check as run_check
    from ..properties import default_seqs, load_target, steps_per_convention

    check_outputs(_outputs(args), inputs={"TARGET": args.target})
    fail_on = _fail_on(args.fail_on)
    if not args.timeout > 0:
        raise ValueError(f"--timeout must be a positive number of seconds, got {args.timeout!r}")
    options = _check_options(args)
    target = load_target(args.target, seq=args.seq, timeout=args.timeout, compose=args.compose,
                         decompose=args.decompose, from_quaternion=args.from_quaternion,
                         to_quaternion=args.to_quaternion, quaternion_layout=args.quaternion_layout,
                         batched=args.batched)
    if args.html:  # now the figure's name is known: check it too
        from ..conformance import HtmlReport

        check_outputs(_outputs(args, [HtmlReport.lock_profile_figure(target.name)]), inputs={"TARGET": args.target})
    if args.degrees:
        say(Console(stderr=True), "warning: check --degrees is deprecated: use --target-degrees (the target's unit; "
                                  "elsewhere --degrees is the unit of the angles you read and write)", style="yellow")
    if args.target_degrees or args.degrees:
        target.degrees = True
    seqs = default_seqs(target)
    with progress_bar(console) as bar:
        total = len(seqs) * (steps_per_convention(target) + bool(args.html))
        task = bar.add_task("checking", total=total)
        done = [0]

        def advance(text: str) -> None:  # a re-run under an identified convention adds its steps
            done[0] += 1
            bar.update(task, advance=1, description=text, total=max(total, done[0] + 1))

        report = run_check(target, seqs, options, progress=advance)
        profiles = []
        if args.html:
            from ..properties import lock_profile

            for seq in seqs:
                bar.update(task, advance=1, description=f"round-trip error near the lock [{seq}]")
                profiles.append(lock_profile(target, seq))
    render(report, console)
    if args.json:
        wrote(console, report.write_json(args.json))
    if args.markdown:
        wrote(console, atomic_write(args.markdown, to_markdown(report)))
    if args.html:
        from ..conformance import HtmlReport

        page = HtmlReport(f"eulerlab check {report.target}", f"{len(seqs)} convention(s)")
        page.add_heading("Conformance")
        page.add_conformance([report])
        page.add_check(report, profiles)
        written = page.outputs(args.html)
        page.write(args.html)
        figures = f" and {len(written) - 2} figure(s)" if len(written) > 2 else ""
        say(console, f"wrote {written[0]} (with {written[1]}{figures})")
    return report.exit_code_for(fail_on)


def _fail_on(text: str) -> frozenset[str]:
    """``--fail-on`` as a set of kinds; ValueError (a usage error) naming a bad one."""
    from ..properties import parse_severities

    try:
        return frozenset(parse_severities(text))
    except ValueError as exc:
        raise ValueError(f"--fail-on: {exc}") from None


def _target_options(p: argparse.ArgumentParser, seq_help: str) -> None:
    """The options that name and load a target, as ``check`` and ``fix`` take them."""
    p.add_argument("target", help="a Python file, module, module:attr, adapter name (eulerlab, scipy, ...), "
                                  "lib:PATH.so (a C-ABI shared library) or exec:'COMMAND ARGS' (a program "
                                  "speaking the line protocol of docs/PROTOCOL.md)")
    p.add_argument("--seq", help=seq_help)
    p.add_argument("--target-degrees", action="store_true", help="the implementation takes and returns degrees")
    p.add_argument("--compose", metavar="SYMBOL", help="lib: the compose function's symbol (default compose)")
    p.add_argument("--decompose", metavar="SYMBOL", help="lib: the decompose function's symbol (default decompose)")
    p.add_argument("--batched", action="store_true",
                   help="lib: the functions take n rows per call: void f(const double *in, double *out, size_t n)")
    p.add_argument("--timeout", type=float, default=5.0,
                   help="seconds one call of the implementation may take before it counts as a hang, plus 1 ms "
                        "per row of a batch (default 5; inf: no limit)")


#: samples per case of the check ``eulerlab fix`` runs on what it wrote (a count: the same on any machine)
FIX_CHECK_SAMPLES = 4000


@dataclass(frozen=True, kw_only=True)
class _Fix:
    """A fix to write: its text, where, and how it is built, loaded and checked again."""

    out: Path  #: the file or folder written
    write: Callable[[], None]  #: writes it (and says so)
    build: Callable[[], None]  #: builds what was written (a no-op for Python)
    spec: str  #: the target that loads what was built
    load: dict[str, object]  #: the options :func:`load_target` loads it with
    commands: tuple[str, ...]  #: the lines printed: the build (a template's), then the check


def fix(args: argparse.Namespace, console: Console) -> int:
    """``eulerlab fix TARGET``: write eulerlab's algorithm for the target's convention (three-axis) in
    its language (:data:`eulerlab.adapters.fixes.LANGUAGES`; ``--lang``, else as :func:`_language`
    tells) and its calling convention (unit, batches, symbols): a Python module, a C source, or the
    language's template with its marked region filled. Build it (C: ``cc``; a template: its build
    steps), check it at :data:`FIX_CHECK_SAMPLES` samples per case, and print the build and check
    commands; exit 1 if that check fails. ``--no-check`` only writes.

    Raises:
        ValueError: a usage error (exit 2): a convention it cannot write, a bad symbol, an output that
            is there, a language it cannot tell, a missing build tool (before anything is written) or
            a build that fails (with the end of its output)."""
    from ..conformance import render, verdict
    from ..properties import CheckOptions, load_target
    from ..properties import check as run_check

    lang = args.lang or _language(args.target)
    for option, symbol in (("--compose", args.compose), ("--decompose", args.decompose)):
        if symbol is not None:
            try:
                fixes.c_symbol(symbol)
            except ValueError as exc:
                raise ValueError(f"{option}: {exc}") from None
    with load_target(args.target, seq=args.seq, timeout=args.timeout, compose=args.compose,
                     decompose=args.decompose, batched=args.batched) as target:
        seq, name = target.seq, target.name
        degrees = args.target_degrees or target.degrees
        batched = args.batched if lang == "c" else target.batched  # a lib: target is batched by its wrapper
        layout = target.quaternion_layout if target.offers_quaternions else None
    stem = _stem(name)
    if lang in fixes.TEMPLATE_LANGUAGES:
        todo = _template_fix(lang, seq, degrees, Path(args.out or f"{stem}_fixed_{lang}"), console,
                             need_tools=not args.no_check)
    elif lang == "c":
        todo = _c_fix(seq, degrees, batched, args, Path(args.out or f"{stem}_fixed.c"), name, console)
    else:
        out = Path(args.out or f"{stem}_fixed.py")
        text = fixes.write_python(seq, degrees=degrees, batched=batched, source=name, quaternion_layout=layout)
        check_outputs({"--out": out}, inputs={"TARGET": args.target})
        todo = _Fix(out=out, write=lambda: wrote(console, atomic_write(out, text)), build=lambda: None, spec=str(out),
                    load={}, commands=(f"check:   eulerlab check {out}",))
    todo.write()
    if layout is not None and lang != "python":
        say(console, f"note: {name} has quaternion functions; the {fixes.language_name(lang)} fix has compose and "
                     "decompose only (eulerlab fix writes quaternion functions in Python)")
    for line in todo.commands[:-1]:
        say(console, line)
    if args.no_check:
        say(console, todo.commands[-1])
        return 0
    todo.build()
    with load_target(todo.spec, seq=seq, **todo.load) as written:  # type: ignore[arg-type]
        written.degrees = degrees
        report = run_check(written, [seq], CheckOptions(samples=FIX_CHECK_SAMPLES))
    say(console, f"{todo.out}: eulerlab's algorithm for {seq}" + (", in degrees" if degrees else "") +
        f", checked at {FIX_CHECK_SAMPLES:,} samples per case: {verdict(report)}",
        style="bold" if report.exit_code == 0 else "bold red")
    if report.exit_code != 0:
        render(report, console)  # not expected: every convention's fix passes in the tests
    say(console, todo.commands[-1])
    return 0 if report.exit_code == 0 else 1


def _c_fix(seq: str, degrees: bool, batched: bool, args: argparse.Namespace, out: Path, name: str,
           console: Console) -> _Fix:
    """The C fix: the source at ``out``, built by ``cc`` into ``lib<out's stem>.so`` beside it."""
    library = out.with_name(f"lib{out.stem}.so")
    compose, decompose = args.compose or "compose", args.decompose or "decompose"
    text = fixes.write_c(seq, degrees=degrees, batched=batched, compose=compose, decompose=decompose, source=name)
    check_outputs({"--out": out, "--out (library)": library}, inputs={"TARGET": args.target})
    spec = f"lib:{library if library.is_absolute() or library.parent != Path() else f'./{library}'}"
    options = (" --target-degrees" if degrees else "") + (" --batched" if batched else "") + \
        f" --compose {compose} --decompose {decompose}"
    return _Fix(out=out, write=lambda: wrote(console, atomic_write(out, text)), build=lambda: _compile(out, library),
                spec=spec, load={"compose": compose, "decompose": decompose, "batched": batched},
                commands=(f"check:   cc -O2 -shared -fPIC -o {library} {out} -lm && eulerlab check {spec} --seq {seq}"
                          f"{options}",))


def _template_fix(lang: str, seq: str, degrees: bool, out: Path, console: Console, *, need_tools: bool) -> _Fix:
    """A template language's fix: the template rendered into the folder ``out``, its marked region
    filled, built by its recipe; ValueError, before anything is written, where a tool is missing."""
    body = fixes.template_body(lang, seq, degrees=degrees)
    info = templates.describe(lang, seq, out)
    if need_tools and info.missing_tools():
        raise ValueError(f"{', '.join(info.missing_tools())} not on PATH: the {fixes.language_name(lang)} fix is "
                         f"built and run with {', '.join(info.tools)}; install what is missing, or pass --no-check to "
                         "write it only (nothing was written)")

    def write() -> None:  # render refuses a folder that is not empty
        templates.fill(templates.render(lang, seq, out).source, body)
        say(console, f"wrote {out}/ (the {fixes.language_name(lang)} template for {seq}, its implementation "
                     "filled in)")

    unit = " --target-degrees" if degrees else ""
    return _Fix(out=out, write=write, build=lambda: _build(info), spec=info.target, load={},
                commands=(f"build:   {info.build_command}", f"check:   {info.check_command}{unit}"))


#: the programs an ``exec:`` command starts, by language (their file name; ``npx`` is looked past)
_LAUNCHERS = {"node": "javascript", "nodejs": "javascript", "ts-node": "typescript", "tsx": "typescript",
              "java": "java"}
#: the commands ``PROGRAM VERB ...`` that build and run a project, by language
_RUNNERS = {("go", "run"): "go", ("cargo", "run"): "rust"}
_JAVASCRIPT, _TYPESCRIPT = (".js", ".mjs", ".cjs"), (".ts", ".mts", ".cts")


def _language(spec: str) -> str:
    """The language of a target, for its fix: C for ``lib:``, Python for a target that is not ``exec:``;
    for an ``exec:`` program what its command tells: TypeScript for a ``.ts`` file, ``ts-node`` or
    ``tsx``, or a ``.js`` file with a ``tsconfig.json`` in its folder or the one above (a compiled
    project, ``dist/x.js``); JavaScript for another ``.js`` file or ``node``; Java for ``java ...``;
    Go for ``go run``; Rust for ``cargo run``. ValueError for another program (a compiled one's
    command does not tell), listing the languages ``--lang`` takes."""
    if spec.startswith("lib:"):
        return "c"
    if not spec.startswith("exec:"):
        return "python"
    words = shlex.split(spec.removeprefix("exec:"))
    words = words[1:] if words and Path(words[0]).name == "npx" else words
    program, verb = Path((words + [""])[0]).name, (words + ["", ""])[1]
    lang = _LAUNCHERS.get(program) or _RUNNERS.get((program, verb))
    scripts = [Path(w) for w in words if w.endswith(_JAVASCRIPT + _TYPESCRIPT)]
    if lang in (None, "javascript", "typescript") and scripts:
        if any(s.name.endswith(_TYPESCRIPT) for s in scripts) or lang == "typescript":
            return "typescript"
        compiled = any((folder / "tsconfig.json").is_file() for s in scripts for folder in (s.parent, s.parent.parent))
        return "typescript" if compiled else "javascript"
    if lang is not None:
        return lang
    raise ValueError(f"{spec!r} is a program whose language eulerlab cannot tell from its command: pass --lang, one "
                     f"of {', '.join(FIX_LANGUAGES)}")


def _stem(name: str) -> str:
    """A file name from a target's: ``examples/my_euler.py`` -> ``my_euler``, ``lib:./libfoo.so`` -> ``foo``,
    ``exec:node zyx.js`` -> ``zyx`` (the command's last word that is not an option, past ``go run`` or
    ``cargo run``)."""
    if name.startswith("exec:"):
        words = shlex.split(name.removeprefix("exec:"))
        words = words[2:] if tuple(words[:2]) in _RUNNERS else words
        spec = ([w for w in words if not w.startswith("-")] or ["target"])[-1]
    else:
        spec = name.removeprefix("lib:").partition(":")[0]
    stem = Path(spec).name.split(".")[0] if spec else "target"
    stem = stem.removeprefix("lib") if name.startswith("lib:") and len(stem) > 3 else stem
    return "".join(ch if ch.isalnum() or ch == "_" else "_" for ch in stem) or "target"


def _compile(source: Path, library: Path) -> None:
    """Build the shared library of a written C fix (the C compiler ``cc``; ValueError without one)."""
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc is None:
        raise ValueError(f"no C compiler (cc, gcc, clang) on PATH to build {source}; build it yourself, or pass "
                         "--no-check")
    done = subprocess.run([cc, "-O2", "-shared", "-fPIC", "-o", str(library), str(source), "-lm"],
                          capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise ValueError(f"{cc} could not build {source}: {done.stderr.strip()[-400:]}")


#: seconds one build step of a template's fix may take (``npm install`` fetches its packages)
FIX_BUILD_TIMEOUT = 600.0


def _build(info: templates.Template) -> None:
    """Build a written template's fix with its recipe's steps, in its folder; ValueError naming the
    step that failed (or ran past :data:`FIX_BUILD_TIMEOUT`), with the end of its output."""
    for step in info.build_steps:
        try:
            done = subprocess.run(step, cwd=info.path, capture_output=True, text=True, timeout=FIX_BUILD_TIMEOUT,
                                  check=False)
        except subprocess.TimeoutExpired:
            raise ValueError(f"`{shlex.join(step)}` ran past {FIX_BUILD_TIMEOUT:g} s building {info.path}; expected "
                             "it to finish (build it yourself: the build line above)") from None
        if done.returncode != 0:
            tail = (done.stdout + done.stderr).strip()[-800:]
            raise ValueError(f"`{shlex.join(step)}` exited {done.returncode} building {info.path}, expected 0: {tail}")


def _check_options(args: argparse.Namespace) -> CheckOptions:
    """The check's knobs from ``--budget``, ``--samples``, ``--seed`` (and, for ``check``,
    ``--timeout``: it and the budget set the check's deadline), refused before anything runs
    (naming the option)."""
    from ..properties import CheckOptions, examples_folder

    budget = {} if args.budget is None else {"budget": args.budget}
    timeout = getattr(args, "timeout", None)
    examples = None if args.no_examples else str(args.examples or examples_folder())
    try:
        return CheckOptions(**budget, samples=args.samples, seed=args.seed, timeout=timeout, examples=examples)
    except ValueError as exc:
        raise ValueError(f"--{exc}") from None


def matrix(args: argparse.Namespace, console: Console) -> int:
    """``eulerlab matrix``: every available adapter, one job per (adapter, convention) cell in
    ``--workers`` processes. Output paths are checked first. Exit 1 when a cell could not be run
    (its process died twice; the others are reported), else 0."""
    from .. import adapters as registry
    from ..conformance import run_matrix

    options = _check_options(args)
    check_outputs(_outputs(args))
    if args.workers is not None:
        _check_workers(args.workers)
    names = args.only or [n for n in registry.names() if n != "eulerlab"]
    with progress_bar(console) as bar:
        task = bar.add_task("matrix: loading the adapters", total=None)

        def progress(text: str, done: int, total: int) -> None:  # "<library> <seq>[ <property>]", cells done
            bar.update(task, completed=done, total=total, description=text)

        if args.scheduler is None:
            m = run_matrix(names, options, progress=progress, workers=args.workers)
        else:
            from ..conformance import connect

            client, cluster = connect(args.scheduler, args.workers)
            try:
                m = run_matrix(names, options, progress=progress, client=client)
            finally:
                client.close()
                if cluster is not None:
                    cluster.close()
    text = m.to_markdown()
    console.print(text.split("## Failures")[0], markup=False, highlight=False)
    if args.markdown:
        wrote(console, m.write_markdown(args.markdown))
    if args.json:
        wrote(console, m.write_json(args.json))
    return 1 if m.failed_cells else 0


def _check_workers(workers: int) -> None:
    """``--workers``: at least 1, and at most 16 processes per core (more is a typo, not a plan: it
    once started processes until the machine ran out)."""
    cores = os.cpu_count() or 1
    if not 1 <= workers <= 16 * cores:
        raise ValueError(f"--workers must be a number of processes from 1 to {16 * cores} (16 per core; {cores} "
                         f"cores here), got {workers}")


def adapters(args: argparse.Namespace, console: Console) -> int:
    """``eulerlab adapters [list | build NAME ...]``."""
    from rich.table import Table
    from rich.text import Text

    from .. import adapters as registry

    if args.action == "template":
        return _template(args, console)
    if args.seq is not None or args.output is not None:
        raise ValueError(f"--seq and -o/--out belong to `eulerlab adapters template LANG`, not to {args.action!r}")
    if args.action == "build":
        names = list(registry.NATIVE) if args.names == ["all"] or not args.names else args.names
        for name in names:
            if name not in registry.NATIVE:
                raise ValueError(f"unknown native adapter {name!r}; expected one of {', '.join(registry.NATIVE)} "
                                 "or all")
        failed = 0
        with progress_bar(console) as bar:
            task = bar.add_task("building", total=len(names))
            for name in names:
                bar.update(task, description=f"building {name} ...")
                try:
                    path = registry.build(name)
                    say(bar.console, f"{name}: built in {path}")
                except RuntimeError as exc:  # go on with the others; report at the end
                    say(bar.console, exc, style="red")
                    failed += 1
                bar.update(task, advance=1)
        return 1 if failed else 0
    table = Table(title="eulerlab adapters")
    for col in ("name", "language", "conventions", "status"):
        table.add_column(col)
    for name in registry.names():
        if name in registry.NATIVE:
            a = registry.NATIVE[name]
            table.add_row(*map(Text, (name, a.language, str(len(a.conventions)), registry.status(name))))
            continue
        try:
            obj = registry.load(name)
            state = "available"
        except registry.MissingLibrary as exc:
            obj, state = None, f"unavailable: {exc}"
        count = str(len(obj.conventions)) if obj is not None else "?"
        table.add_row(*map(Text, (name, "python", count, state)))  # messages may hold [brackets]
    console.print(table)
    return 0


def _template(args: argparse.Namespace, console: Console) -> int:
    """``eulerlab adapters template LANG [--seq SEQ] [-o PATH]``: write the template, print its commands."""
    if len(args.names) != 1:
        raise ValueError(f"adapters template takes one language, got {' '.join(args.names) or 'none'}; expected "
                         f"one of {', '.join(templates.LANGUAGES)}")
    info = templates.render(args.names[0], args.seq or "ZYX", args.output)
    say(console, f"wrote the {info.language} template for {info.seq} to {info.path}")
    say(console, f"fill in: {info.source} (between the lines '{templates.BEGIN_MARKER}' and "
                 f"'{templates.END_MARKER}'; quaternion functions, if you have them, below "
                 f"'{templates.QUATERNION_BEGIN_MARKER}')")
    say(console, f"build:   {info.build_command}")
    say(console, f"check:   {info.check_command}")
    if info.target.startswith("lib:"):
        say(console, "         (with the quaternion functions: add --quaternion-layout wxyz or xyzw, their order)")
    return 0
