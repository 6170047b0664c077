"""A target's process lives as long as the target: :func:`~eulerlab.properties.check` of a spec
closes the worker or program it started, ``with load_target(...)`` and ``Target.close()`` stop it,
a target dropped without either is stopped once nothing can reach it, and a check of a target the
caller loaded leaves it to the caller. (Before, every ``check("impl.py")`` left an idle worker
process behind until the interpreter exited: a notebook that ran a hundred checks held a hundred.)"""

from __future__ import annotations

import gc
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from eulerlab.properties import CheckOptions, Target, check, load_target
from eulerlab.targets._tree import kill_tree, process_start

ROOT = Path(__file__).resolve().parents[1]
QUICK = CheckOptions(budget=0.3, sweep=500, shrink_examples=5)
#: one of each way a target runs out of this process: a Python file and an adapter in a worker, a program
SPECS = {
    "python-file": (str(ROOT / "examples" / "my_euler.py"), None),
    "adapter": ("scipy", "ZYX"),
    "exec-program": (f"exec:node {ROOT / 'examples' / 'zyx.js'}", "ZYX"),
}


def _children() -> set[int]:
    """The pids of this process's live (not zombie) descendants."""
    parents: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        state, ppid = stat[stat.rindex(")") + 2:].split()[:2]
        if state != "Z":
            parents[int(entry)] = int(ppid)
    found, frontier = set(), {os.getpid()}
    while frontier:
        frontier = {pid for pid, ppid in parents.items() if ppid in frontier} - found
        found |= frontier
    return found


def _load(case: str) -> Target:
    spec, seq = SPECS[case]
    if spec.startswith("exec:node") and shutil.which("node") is None:
        pytest.skip("node is not installed")
    return load_target(spec, seq)


@pytest.fixture
def before() -> set[int]:
    # no gc.collect() first (0.5-0.8 CPU-s in an xdist worker's heap): a process of an earlier
    # test's garbage is in this snapshot, so it never counts as left behind, whether it ends or not
    return _children()


def _left(before: set[int]) -> set[int]:
    return _children() - before


@pytest.mark.parametrize("case", ["python-file", "adapter"])
def test_a_check_of_a_spec_closes_what_it_started(case: str, before: set[int]) -> None:
    spec, seq = SPECS[case]
    report = check(spec, [seq or "ZYX"], QUICK)
    assert report.results, "the check ran nothing"
    assert not _left(before), f"check({spec!r}) left processes behind: {sorted(_left(before))}"


@pytest.mark.parametrize("case", list(SPECS))
def test_with_and_close_stop_the_process(case: str, before: set[int]) -> None:
    with _load(case) as target:
        assert _left(before), "the target should run out of this process"
        assert np.isfinite(target.decompose(np.eye(3)[None]).values).all()
    assert not _left(before), f"{case}: processes after the with block: {sorted(_left(before))}"
    target.close()  # closing again does nothing
    assert not _left(before)


@pytest.mark.parametrize("case", list(SPECS))
def test_a_dropped_target_stops_its_process(case: str, before: set[int]) -> None:
    target = _load(case)
    other = target.for_seq("XYZ") if case != "exec-program" else target  # shares the process
    del target
    gc.collect()
    assert _left(before), f"{case}: a target still reachable (for_seq's) lost its process"
    assert np.isfinite(other.decompose(np.eye(3)[None]).values).all()
    del other
    gc.collect()
    if case == "exec-program":
        # a program is kept per command, for the next target of the same command: close() stops it
        load_target(*SPECS[case]).close()
    assert not _left(before), f"{case}: processes after the last target was dropped: {sorted(_left(before))}"


def test_a_check_of_a_loaded_target_leaves_it_to_its_owner(before: set[int]) -> None:
    with _load("python-file") as target:
        check(target, ["ZYX"], QUICK)
        assert target.decompose(np.eye(3)[None]).values.shape == (1, 3), "the check closed the caller's target"
    assert not _left(before)


def test_a_reaped_childs_pid_is_no_evidence() -> None:
    """Once a child is reaped its pid may be another process's (pids are reused within seconds on a
    busy machine: the suite wraps Linux's 32,768 many times). Sweeping after a child that was reaped
    kills only what carries its token: here the pid handed in is an unrelated process's, whose own
    child must survive (it used to be killed as a descendant of "the child")."""
    code = "import subprocess, sys, time; subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)']); " \
           "time.sleep(60)"
    unrelated = subprocess.Popen([sys.executable, "-c", code], start_new_session=True)
    try:
        for _ in range(500):  # until it has started its child
            if _children_of(unrelated.pid):
                break
            time.sleep(0.02)
        kids = _children_of(unrelated.pid)
        assert kids, "the unrelated process should have started its child"
        killed = kill_tree(unrelated.pid, token="not-its-token", since=process_start(unrelated.pid),
                           spare_root=True, reaped=True)
        assert not killed and all(_alive(k) for k in kids), f"a reaped child's sweep killed {killed}"
        killed = kill_tree(unrelated.pid, token=None, since=process_start(unrelated.pid), spare_root=True)
        assert set(kids) <= killed, "a live child's sweep takes what it started (its group, its descendants)"
    finally:
        unrelated.kill()
        unrelated.wait()


def _children_of(pid: int) -> list[int]:
    out = []
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                stat = Path(f"/proc/{name}/stat").read_text()
            except OSError:
                continue
            if int(stat[stat.rfind(")") + 2:].split()[1]) == pid:
                out.append(int(name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in "ZX"
