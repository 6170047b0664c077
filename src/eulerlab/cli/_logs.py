"""The flight and robot logs that ``eulerlab fit`` and ``eulerlab identify`` read: their options
(``--ulog FILE``, ``--rosbag PATH``, ``--topic``) and the quaternions they name."""

from __future__ import annotations

import argparse
from collections.abc import Callable

from ..io import DEFAULT_CHUNK, QuaternionFile, read_rosbag, read_ulog

__all__ = ["add_log_options", "read_log"]


def add_log_options(logs: Callable[..., object], topic: Callable[..., object]) -> None:
    """Declare ``--ulog`` and ``--rosbag`` with ``logs`` (the ``add_argument`` of the parser, or of a
    group of inputs of which one is given) and ``--topic`` with ``topic``."""
    logs("--ulog", metavar="FILE",
         help="the attitude of a PX4 ULog file (pyulog: pip install 'eulerlab[ulog]'): the quaternion q of --topic "
              "(default vehicle_attitude), w first, with its timestamps (s)")
    logs("--rosbag", metavar="PATH",
         help="the orientations of a ROS 2 bag's sensor_msgs/msg/Imu messages (rosbags: pip install "
              "'eulerlab[ros]'): the folder or its .db3 / .mcap file; --topic names the Imu topic")
    topic("--topic", help="--ulog: the topic (default vehicle_attitude); --rosbag: the Imu topic (default: the only "
                          "one)")


def read_log(args: argparse.Namespace, chunk: int = DEFAULT_CHUNK) -> QuaternionFile:
    """The quaternions of ``--ulog`` or ``--rosbag`` (one of them given), in blocks of ``chunk`` rows."""
    if args.ulog is None:
        return read_rosbag(args.rosbag, topic=args.topic, chunk=chunk)
    if args.topic is None:  # the reader's default topic
        return read_ulog(args.ulog, chunk=chunk)
    return read_ulog(args.ulog, topic=args.topic, chunk=chunk)
