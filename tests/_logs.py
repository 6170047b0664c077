"""Small real logs for the tests, written here byte for byte: a PX4 ULog file (the format of
https://docs.px4.io/main/en/dev_log/ulog_file_format.html, read back with pyulog) and a ROS 2 bag
of sensor_msgs/msg/Imu (written with rosbags' own writer)."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

#: the ULog file magic and version 1
_MAGIC = b"ULog\x01\x12\x35\x01"


def _message(kind: bytes, payload: bytes) -> bytes:
    return struct.pack("<HB", len(payload), kind[0]) + payload


def write_ulog(path: Path, seconds: np.ndarray, wxyz: np.ndarray, topic: str = "vehicle_attitude") -> Path:
    """A ULog holding one topic with PX4's vehicle_attitude fields that matter here: ``timestamp``
    (us since boot) and ``q`` (float32[4], w first), one data message per row."""
    out = bytearray(_MAGIC + struct.pack("<Q", 0))
    out += _message(b"B", bytes(16) + bytes(24))  # flag bits: no compat / incompat flags, no appended data
    out += _message(b"F", f"{topic}:uint64_t timestamp;float[4] q;".encode())
    out += _message(b"A", struct.pack("<BH", 0, 0) + topic.encode())
    for t, q in zip(seconds, np.asarray(wxyz, dtype=np.float32)):
        out += _message(b"D", struct.pack("<HQ", 0, int(round(t * 1e6))) + q.tobytes())
    path.write_bytes(bytes(out))
    return path


def write_rosbag(folder: Path, seconds: np.ndarray, xyzw: np.ndarray, topic: str = "/imu") -> Path:
    """A ROS 2 bag (sqlite3 storage) of sensor_msgs/msg/Imu on ``topic``: the orientations (x, y, z,
    w) with their header stamps (the other fields zero)."""
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    t = store.types
    imu_type = "sensor_msgs/msg/Imu"
    zero3 = t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
    cov = np.zeros(9)
    with Writer(folder, version=8) as writer:
        conn = writer.add_connection(topic, imu_type, typestore=store)
        for s, (x, y, z, w) in zip(seconds, np.asarray(xyzw, dtype=float)):
            sec, nanosec = int(s), int(round((s - int(s)) * 1e9))
            header = t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec),
                                              frame_id="imu")
            msg = t[imu_type](header=header, orientation=t["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w),
                              orientation_covariance=cov, angular_velocity=zero3, angular_velocity_covariance=cov,
                              linear_acceleration=zero3, linear_acceleration_covariance=cov)
            writer.write(conn, sec * 10**9 + nanosec, store.serialize_cdr(msg, imu_type))
    return folder
