"""Killing a child process with every process it started (Linux; elsewhere its process group).

A child may start processes that leave its process group (``setsid``) or its lineage (a double
fork reparents the grandchild). A process counts as the child's when it started no earlier than
the child and is the child itself, in the child's process group, a descendant of it, or carries
the child's token in its environment (:data:`TOKEN_ENV`, an environment variable every descendant
inherits unless it deliberately clears it). Each found process is stopped (SIGSTOP, so it cannot
fork again; the search waits until each one has stopped, since a signal is delivered
asynchronously and a process still running could fork after the next pass) and the search
repeats until it finds no new one; then all of them get SIGKILL.
Imports nothing of ours.
"""

from __future__ import annotations

import contextlib
import os
import signal
import time

__all__ = ["TOKEN_ENV", "kill_tree", "process_start"]

#: the environment variable that marks every process started under one child (see :func:`kill_tree`)
TOKEN_ENV = "EULERLAB_CHILD_TOKEN"
_PROC = "/proc"
#: seconds :func:`kill_tree` waits for the kernel to finish the processes it killed (a SIGKILLed
#: process may run for a moment more, stopped or exiting, on a loaded machine)
EXIT_WAIT = 2.0


def _stat(pid: str) -> tuple[int, int, str, int] | None:
    """(ppid, process group, state letter, start time in clock ticks after boot) of ``pid``, or None."""
    try:
        with open(f"{_PROC}/{pid}/stat", "rb") as f:
            text = f.read()
    except OSError:
        return None
    fields = text[text.rfind(b")") + 2 :].split()  # the command name may hold spaces and parentheses
    try:
        return int(fields[1]), int(fields[2]), fields[0].decode(), int(fields[19])
    except (IndexError, ValueError):
        return None


def process_start(pid: int) -> int | None:
    """When ``pid`` started, in clock ticks after boot (Linux), or None where that cannot be read."""
    info = _stat(str(pid))
    return info[3] if info else None


def _has_token(pid: int, marker: bytes) -> bool:
    try:
        with open(f"{_PROC}/{pid}/environ", "rb") as f:
            env = f.read()
    except OSError:  # gone, or not ours
        return False
    return env.startswith(marker) or b"\0" + marker in env


def _members(root: int, token: str | None, since: int, known: set[int], by_pid: bool = True) -> set[int]:
    """The processes :func:`kill_tree` counts as ``root``'s (one pass over /proc); without ``by_pid``
    only those carrying ``token`` (and their descendants), not ``root``'s pid, group or children."""
    table: dict[int, tuple[int, int, str, int]] = {}
    for name in os.listdir(_PROC):
        if name.isdigit():
            info = _stat(name)
            if info is not None and info[3] >= since:
                table[int(name)] = info
    me = os.getpid()
    marker = f"{TOKEN_ENV}={token}\0".encode() if token else None
    found = {pid for pid, (ppid, pgrp, _, _) in table.items()
             if (by_pid and (pid == root or pgrp == root)) or pid in known
             or (marker is not None and pid != me and _has_token(pid, marker))}
    children: dict[int, list[int]] = {}
    for pid, (ppid, _, _, _) in table.items():
        children.setdefault(ppid, []).append(pid)
    todo = list(found)
    while todo:  # descendants of everything found (a stopped process's children included)
        for child in children.get(todo.pop(), []):
            if child not in found:
                found.add(child)
                todo.append(child)
    found.discard(me)
    return {pid for pid in found if pid in table and table[pid][2] not in "ZX"}


def kill_tree(root: int, *, token: str | None = None, since: int | None = None, spare_root: bool = False,
              reaped: bool = False, rounds: int = 50) -> set[int]:
    """SIGKILL ``root`` and every process it started (see the module docstring); the pids signalled.

    Call it before ``root`` is reaped (while it runs or is a zombie), so that its pid, and its
    process group's id, cannot have been reused by an unrelated process.

    Args:
        root: the child's pid (its process group's id too when it leads one).
        token: the value of :data:`TOKEN_ENV` in the child's environment, or None.
        since: the child's :func:`process_start`; older processes are never touched. None: read it now.
        spare_root: kill only what ``root`` started, not ``root`` itself (a process cleaning up
            after itself passes its own pid).
        reaped: ``root`` has been reaped, so its pid, and its group's id once the group is empty,
            may be another process's by now (pids are reused, on a busy machine within seconds):
            only what carries ``token`` is killed, never by pid, group or parentage of ``root``.
        rounds: passes over /proc at most (each stops what it finds; one that finds nothing new ends).
    """
    if since is None:
        since = process_start(root)
    if reaped and (token is None or since is None or not os.path.isdir(_PROC)):
        return set()  # nothing is known to be its any more
    if since is None or not os.path.isdir(_PROC):  # no /proc: the process group is all we can find
        with contextlib.suppress(OSError):
            os.killpg(root, signal.SIGKILL)
        if not spare_root:
            with contextlib.suppress(OSError):
                os.kill(root, signal.SIGKILL)
        return {root}
    stopped: set[int] = set()
    for _ in range(rounds):
        new = _members(root, token, since, stopped, by_pid=not reaped) - stopped
        if spare_root:
            new.discard(root)
        if not new:
            break
        for pid in new:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGSTOP)
        _await_state(new, "TtZX")
        stopped |= new
    for pid in stopped:
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGKILL)
    _await_exit(stopped)
    return stopped


def _state(pid: int) -> str:
    """``pid``'s state letter (R running, T stopped, Z zombie, ...), or "X" when it is gone."""
    try:
        with open(f"{_PROC}/{pid}/stat", encoding="ascii", errors="replace") as f:
            return f.read().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return "X"


def _await_state(pids: set[int], states: str) -> None:
    """Return once every process in ``pids`` is in one of ``states`` (letters; a gone process
    counts as "X"), or after :data:`EXIT_WAIT` seconds."""
    deadline = time.monotonic() + EXIT_WAIT
    left = set(pids)
    while left and time.monotonic() < deadline:
        left = {pid for pid in left if _state(pid) not in states}
        if left:
            time.sleep(0.001)


def _await_exit(pids: set[int]) -> None:
    """Return once every process in ``pids`` is gone or a zombie, or after :data:`EXIT_WAIT`
    seconds: when :func:`kill_tree` returns, nothing it killed still runs."""
    _await_state(pids, "ZX")
