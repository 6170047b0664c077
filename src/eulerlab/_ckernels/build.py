"""Compile ``kernels.c`` into the shared library that :mod:`eulerlab._ckernels` loads.

Run by the wheel's build hook (``hatch_build.py``, so ``pip install`` builds it, editable installs
included) and usable by hand: ``python src/eulerlab/_ckernels/build.py``. Standard library only:
the hook imports this file by path, before eulerlab or its dependencies are installed.

The compiler is ``$CC``, else sysconfig's, else ``cc``. The flags keep IEEE semantics:
``-ffp-contract=off`` (no fused multiply-adds, so results do not depend on the CPU or the clone
picked), ``-fno-math-errno`` and ``-fno-trapping-math`` (they only let loops vectorise: no value
changes). On x86-64 Linux with GCC the kernels are cloned for x86-64-v4 / v3 / baseline and the
loader picks one per CPU; where that fails the build is retried without clones. A build that fails
altogether is reported and leaves eulerlab on its numpy kernels, which give the same results.
"""

from __future__ import annotations

import hashlib
import os
import shlex
import subprocess
import sys
import sysconfig
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "kernels.c"
LIBRARY_NAME = "libeulerlab_kernels.dll" if sys.platform == "win32" else "libeulerlab_kernels.so"
LIBRARY = HERE / LIBRARY_NAME
FLAGS = ("-O3", "-ffp-contract=off", "-fno-math-errno", "-fno-trapping-math", "-fPIC", "-shared")


def source_hash(source: Path = SOURCE) -> str:
    """The first 16 hex digits of the source's sha256: built into the library, checked on load."""
    return hashlib.sha256(source.read_bytes()).hexdigest()[:16]


def compiler() -> list[str]:
    cc = os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc"
    return shlex.split(cc)


def build(target: Path = LIBRARY, source: Path = SOURCE) -> tuple[bool, str]:
    """Compile ``source`` into ``target``; returns (ok, what happened)."""
    define = f'-DEL_SOURCE_HASH="{source_hash(source)}"'
    tmp = target.with_name(target.name + ".tmp")
    tried = []
    for extra in ((), ("-DEULERLAB_NO_CLONES",)):
        cmd = [*compiler(), *FLAGS, *extra, define, "-o", str(tmp), str(source), "-lm"]
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=300, check=False)
        except (OSError, subprocess.TimeoutExpired) as exc:
            tried.append(f"{shlex.join(cmd)}: {exc}")
            continue
        if done.returncode == 0:
            os.replace(tmp, target)
            return True, f"built {target} with {shlex.join(cmd[:1] + list(extra))}"
        tried.append(f"{shlex.join(cmd)}: exit {done.returncode}: {done.stderr.strip()[-600:]}")
    tmp.unlink(missing_ok=True)
    return False, "could not compile eulerlab's kernels (eulerlab uses its numpy kernels):\n" + "\n".join(tried)


if __name__ == "__main__":
    ok, message = build()
    print(message)
    sys.exit(0 if ok else 1)
