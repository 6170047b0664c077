"""A protocol adapter that misbehaves on purpose (for the isolation tests): a correct ZYX compose
and decompose, except that rows whose first value is exactly 0.5 make it crash, hang, print
garbage or raise, depending on argv[1]; "raise-zero" raises on rows whose first value is 0.0
(frequent in the suites' boundary and lock cases)."""

import math
import os
import sys
import time

MODE = sys.argv[1]


def compose(a):
    c1, c2, c3 = (math.cos(v) for v in a)
    s1, s2, s3 = (math.sin(v) for v in a)
    return [c1 * c2, c1 * s2 * s3 - s1 * c3, c1 * s2 * c3 + s1 * s3, s1 * c2, s1 * s2 * s3 + c1 * c3,
            s1 * s2 * c3 - c1 * s3, -s2, c2 * s3, c2 * c3]


def decompose(r):
    return [math.atan2(r[3], r[0]), math.asin(max(-1.0, min(1.0, -r[6]))), math.atan2(r[7], r[8])]


for line in sys.stdin:
    t = line.split()
    op, n = t[0], int(t[2])
    width = 3 if op == "compose" else 9
    out = ["ok", str(n)]
    for i in range(n):
        row = [float(v) for v in t[3 + i * width: 3 + (i + 1) * width]]
        if MODE == "raise-zero" and row[0] == 0.0:
            out.append("!ValueError:_zero_refused")
            continue
        if row[0] == 0.5:
            if MODE == "crash":
                os._exit(3)
            if MODE == "hang":
                time.sleep(3600)
            if MODE == "garbage":
                print("this is not the protocol", flush=True)
                break
            if MODE == "raise":
                out.append("!ValueError:_row_0.5_refused")
                continue
        out.append(" ".join(repr(v) for v in (compose(row) if op == "compose" else decompose(row))))
    else:
        print(" ".join(out), flush=True)
