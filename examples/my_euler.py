"""An Euler implementation as many projects write it: yaw-pitch-roll (intrinsic ZYX), textbook
formulas, and a gimbal-lock branch past a threshold. The README's examples point eulerlab at it:
``eulerlab check examples/my_euler.py`` finds what the threshold costs near the lock."""

import math

import numpy as np

convention = "ZYX"  # R = Rz(yaw) Ry(pitch) Rx(roll), angles (yaw, pitch, roll) in radians


def compose(angles):
    yaw, pitch, roll = angles
    cy, sy = math.cos(yaw), math.sin(yaw)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cr, sr = math.cos(roll), math.sin(roll)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def decompose(r):
    r = np.asarray(r, dtype=float)
    if abs(r[2, 0]) > 0.99999:  # gimbal lock: set roll = 0
        pitch = math.copysign(math.pi / 2, -r[2, 0])
        yaw = math.atan2(-r[0, 1], r[1, 1])
        return np.array([yaw, pitch, 0.0])
    pitch = math.asin(-r[2, 0])
    return np.array([math.atan2(r[1, 0], r[0, 0]), pitch, math.atan2(r[2, 1], r[2, 2])])
