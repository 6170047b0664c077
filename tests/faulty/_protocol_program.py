"""An ``exec:`` program that speaks the line protocol (ZYX compose and decompose by the textbook
formulas) and misbehaves as argv[1] says, as a careless user's program might (for
tests/test_finite_runs.py; not a Python target, hence the underscore):

* ``exit-at-5``: exits (status 0) at its fifth request;
* ``die-every-3``: dies (``os._exit(1)``) on every third request;
* ``half-line``: answers its first two requests (the checks eulerlab makes when it loads a
  program), then writes half an answer and stalls;
* ``stop-reading``: answers its first two requests, then stops reading its input;
* ``slow``: answers every request correctly, 0.5 s after it arrives.

The counts are per process: a program started again counts from one. When argv[2] is given, the
program appends its pid to that file first. Run as a program only (importing it does nothing).
"""

from __future__ import annotations

import math
import os
import sys
import time


def compose(a: list[float]) -> list[float]:
    (c1, c2, c3), (s1, s2, s3) = [math.cos(v) for v in a], [math.sin(v) for v in a]
    return [c1 * c2, c1 * s2 * s3 - s1 * c3, c1 * s2 * c3 + s1 * s3, s1 * c2, s1 * s2 * s3 + c1 * c3,
            s1 * s2 * c3 - c1 * s3, -s2, c2 * s3, c2 * c3]


def decompose(r: list[float]) -> list[float]:
    return [math.atan2(r[3], r[0]), math.asin(max(-1.0, min(1.0, -r[6]))), math.atan2(r[7], r[8])]


def answer(line: str) -> str:
    t = line.split()
    op, n = t[0], int(t[2])
    width = 3 if op == "compose" else 9
    rows = [[float(v) for v in t[3 + width * i: 3 + width * (i + 1)]] for i in range(n)]
    fn = compose if op == "compose" else decompose
    return f"ok {n} " + " ".join(repr(v) for row in rows for v in fn(row))


def main() -> None:
    mode = sys.argv[1]
    if len(sys.argv) > 2:
        with open(sys.argv[2], "a") as f:
            f.write(f"{os.getpid()}\n")
    for count, line in enumerate(sys.stdin, start=1):
        if mode == "exit-at-5" and count == 5:
            sys.exit(0)
        if mode == "die-every-3" and count % 3 == 0:
            os._exit(1)
        if mode in ("half-line", "stop-reading") and count > 2:
            if mode == "half-line":
                text = answer(line)
                sys.stdout.write(text[: len(text) // 2])
                sys.stdout.flush()
            while True:
                time.sleep(3600)
        if mode == "slow":
            time.sleep(0.5)
        print(answer(line), flush=True)


if __name__ == "__main__":
    main()
