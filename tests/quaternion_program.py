"""An ``exec:`` program speaking protocol version 2 with quaternion ops only (for
tests/test_quaternion_targets.py; not a Python target): ZYX from_quaternion and to_quaternion on
(x, y, z, w), declared in its hello. ``python quaternion_program.py [reads]``: ``reads`` is the
layout it really reads and writes (default ``xyzw``, as declared; ``wxyz`` is a layout bug).

from_quaternion normalises (refusing the zero and non-finite quaternions with ``!message``) and
decomposes the matrix of q / |q| threshold-free; to_quaternion multiplies the half-angle
quaternions. Standard library only, as a user's program might be.
"""

from __future__ import annotations

import math
import sys


def _angles(w: float, x: float, y: float, z: float) -> list[float]:
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if not (n > 0 and math.isfinite(n)):
        raise ValueError("no rotation")
    w, x, y, z = w / n, x / n, y / n, z / n
    r00, r01, r02 = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
    r10, r11, r12 = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
    r20, r21, r22 = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
    a2 = math.atan2(-r20, math.sqrt(0.5 * (r00 * r00 + r10 * r10 + r21 * r21 + r22 * r22)))
    c, s = (r22, r21) if (r22, r21) != (0.0, 0.0) else (1.0, 0.0)
    m = max(abs(c), abs(s))
    c, s = c / m, s / m
    if -r20 >= 0:
        yy, xx = r12 - r01, r11 + r02
        a1 = math.atan2(yy * c + xx * s, xx * c - yy * s)
    else:
        yy, xx = -(r12 + r01), r11 - r02
        a1 = math.atan2(yy * c - xx * s, xx * c + yy * s)
    return [a1, a2, math.atan2(s, c)]


def _quaternion(a1: float, a2: float, a3: float) -> list[float]:
    c1, s1, c2, s2 = math.cos(a1 / 2), math.sin(a1 / 2), math.cos(a2 / 2), math.sin(a2 / 2)
    c3, s3 = math.cos(a3 / 2), math.sin(a3 / 2)
    return [c1 * c2 * c3 + s1 * s2 * s3, c1 * c2 * s3 - s1 * s2 * c3, c1 * s2 * c3 + s1 * c2 * s3,
            s1 * c2 * c3 - c1 * s2 * s3]  # w, x, y, z


def main() -> None:
    w_first = (sys.argv[1] if len(sys.argv) > 1 else "xyzw") == "wxyz"
    print("hello eulerlab-protocol 2 name=quaternion-program conventions=ZYX ops=from_quaternion,to_quaternion "
          "quaternion_layout=xyzw", flush=True)
    for line in sys.stdin:
        op, _, count, *numbers = line.split()
        values = [float(v) for v in numbers]
        width = 4 if op == "from_quaternion" else 3
        rows = []
        for i in range(int(count)):
            row = values[width * i: width * (i + 1)]
            try:
                if op == "from_quaternion":
                    w, x, y, z = row if w_first else (row[3], *row[:3])
                    out = _angles(w, x, y, z)
                else:
                    w, x, y, z = _quaternion(*row)
                    out = [w, x, y, z] if w_first else [x, y, z, w]
                rows.append(" ".join(repr(v) for v in out))
            except ValueError as exc:
                rows.append("!" + str(exc).replace(" ", "_"))
        print(f"ok {count} " + " ".join(rows), flush=True)


if __name__ == "__main__":
    main()
