"""Render a page in headless Chromium over the DevTools protocol (``--remote-debugging-pipe``, no
extra packages) and collect what a person would notice: the full-page screenshot, console
errors, uncaught exceptions, failed loads and images that did not decode."""

from __future__ import annotations

import fcntl
import json
import os
import select
import shutil
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-dev-shm-usage",
         "--remote-debugging-pipe"]


def chromium_binary() -> str | None:
    """Debian's chromium (or another Chrome on PATH), None when there is none."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


@dataclass
class Rendered:
    """What the page did: ``png`` (full page), ``errors`` (console errors, exceptions, failed
    loads), ``checks`` (the values of the JavaScript expressions asked for)."""

    png: bytes
    errors: list[str] = field(default_factory=list)
    checks: dict[str, Any] = field(default_factory=dict)


class _Pipe:
    def __init__(self, proc: subprocess.Popen[bytes], write_fd: int, read_fd: int, timeout: float):
        self.proc, self.write_fd, self.read_fd = proc, write_fd, read_fd
        self.deadline = time.monotonic() + timeout
        self.buffer = b""
        self.next_id = 0
        self.events: list[dict[str, Any]] = []

    def _read_message(self) -> dict[str, Any]:
        while b"\0" not in self.buffer:
            left = self.deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("chromium did not answer in time")
            ready, _, _ = select.select([self.read_fd], [], [], left)
            if ready:
                chunk = os.read(self.read_fd, 1 << 20)
                if not chunk:
                    raise RuntimeError(f"chromium closed the pipe (exit status {self.proc.poll()})")
                self.buffer += chunk
        raw, self.buffer = self.buffer.split(b"\0", 1)
        return dict(json.loads(raw))

    def call(self, method: str, session: str | None = None, **params: Any) -> dict[str, Any]:
        self.next_id += 1
        msg: dict[str, Any] = {"id": self.next_id, "method": method, "params": params}
        if session:
            msg["sessionId"] = session
        os.write(self.write_fd, json.dumps(msg).encode() + b"\0")
        while True:
            reply = self._read_message()
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return dict(reply.get("result", {}))
            self.events.append(reply)

    def wait_for(self, method: str) -> dict[str, Any]:
        for i, ev in enumerate(self.events):
            if ev.get("method") == method:
                return self.events.pop(i)
        while True:
            ev = self._read_message()
            if ev.get("method") == method:
                return ev
            self.events.append(ev)


def _high_fd(fd: int) -> int:
    """A close-on-exec copy of ``fd`` numbered >= 100 (so moving it to 3 or 4 in the child never
    collides with the pipe's own numbers)."""
    high = fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 100)
    os.close(fd)
    return high


def _errors(events: list[dict[str, Any]]) -> list[str]:
    out = []
    for ev in events:
        method, p = ev.get("method"), ev.get("params", {})
        if method == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            out.append(f"exception: {d.get('exception', {}).get('description') or d.get('text')}")
        elif method == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            out.append("console.error: " + " ".join(str(a.get("value", a.get("description"))) for a in p["args"]))
        elif method == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            out.append(f"log: {p['entry'].get('text')} {p['entry'].get('url', '')}".strip())
        elif method == "Network.loadingFailed":
            out.append(f"load failed: {p.get('errorText')}")
    return out


def render(path: Path, *, width: int = 1280, checks: dict[str, str] | None = None, timeout: float = 90) -> Rendered:
    """Load ``path`` (a local file) in a fresh headless Chromium, wait for the load event, evaluate
    ``checks`` (name -> JavaScript expression) and take a full-page screenshot."""
    import base64

    binary = chromium_binary()
    if binary is None:
        raise FileNotFoundError("no chromium on PATH")
    cmd_r, cmd_w = (_high_fd(fd) for fd in os.pipe())
    res_r, res_w = (_high_fd(fd) for fd in os.pipe())

    # its helper processes may still write to the profile for a moment after the main one is killed
    with tempfile.TemporaryDirectory(ignore_cleanup_errors=True) as profile:
        # Chromium reads commands on fd 3 and writes replies on fd 4; bash moves the pipe there
        # (no preexec_fn: forking by hand would run JAX's at-fork warning in this process)
        script = f'exec "$0" "$@" 3<&{cmd_r} 4>&{res_w}'
        proc = subprocess.Popen(["bash", "-c", script, binary, *FLAGS, f"--user-data-dir={profile}", "about:blank"],
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                pass_fds=(cmd_r, res_w), start_new_session=True)
        os.close(cmd_r)
        os.close(res_w)
        pipe = _Pipe(proc, cmd_w, res_r, timeout)
        try:
            target = pipe.call("Target.createTarget", url="about:blank")["targetId"]
            session = pipe.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
            for domain in ("Page", "Runtime", "Log", "Network"):
                pipe.call(f"{domain}.enable", session)
            pipe.call("Emulation.setDeviceMetricsOverride", session, width=width, height=900,
                      deviceScaleFactor=1, mobile=False)
            pipe.call("Page.navigate", session, url=path.resolve().as_uri())
            pipe.wait_for("Page.loadEventFired")
            results = {}
            for name, expr in (checks or {}).items():
                value = pipe.call("Runtime.evaluate", session, expression=expr, returnByValue=True)
                results[name] = value.get("result", {}).get("value")
            height = int(pipe.call("Page.getLayoutMetrics", session)["cssContentSize"]["height"])
            pipe.call("Emulation.setDeviceMetricsOverride", session, width=width, height=min(height, 16000),
                      deviceScaleFactor=1, mobile=False)
            shot = pipe.call("Page.captureScreenshot", session, format="png")
            pipe.call("Runtime.evaluate", session, expression="0")  # drain late events
            png = base64.b64decode(shot["data"])
            return Rendered(png, _errors(pipe.events), results)
        finally:
            os.close(cmd_w)
            os.close(res_r)
            try:
                os.killpg(proc.pid, signal.SIGKILL)  # chromium and its renderer, GPU and zygote processes
            except OSError:
                proc.kill()
            proc.wait(timeout=30)
