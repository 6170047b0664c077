"""Flight and robot logs (issue 24): a PX4 ULog's vehicle_attitude (pyulog) and a ROS 2 bag's
sensor_msgs/msg/Imu orientation (rosbags) read with their timestamps and their format's layout,
fitted by ``eulerlab fit`` and identified by ``eulerlab identify``. The logs are written by
tests/_logs.py byte for byte (ULog) or by rosbags' own writer."""

from __future__ import annotations

import io
import json
import re
from pathlib import Path

import numpy as np
import pytest
from rich.console import Console

import eulerlab
from eulerlab.cli import main
from eulerlab.io import read_rosbag, read_ulog

from ._logs import write_rosbag, write_ulog


def _flight(n: int = 101) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t s, ZYX angles through pitch +90 deg at t = 1, (w, x, y, z) quaternions)."""
    t = np.linspace(0.0, 2.0, n)
    angles = np.column_stack([0.3 + 0.2 * t, np.pi / 2 - 0.5 * np.abs(t - 1), -0.2 + 0.1 * t])
    return t, angles, eulerlab.compose_quaternion(angles, "ZYX", scalar_first=True)


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("logs")
    t, _, q = _flight()
    return {"ulog": write_ulog(folder / "flight.ulg", t, q),
            "rosbag": write_rosbag(folder / "bag", t + 100.25, q[:, [1, 2, 3, 0]])}


def test_a_ulog_is_read_with_its_times_and_w_first(logs: dict[str, Path]) -> None:
    t, _, q = _flight()
    got = read_ulog(logs["ulog"])
    assert got.layout == "wxyz" and np.allclose(got.timestamps, t, atol=1e-6), (got.layout, got.timestamps[:3])
    assert np.allclose(got.quaternions, q, atol=1e-7), "float32 components, as PX4 logs them"


def test_a_rosbag_is_read_with_its_stamps_and_w_last(logs: dict[str, Path]) -> None:
    t, _, q = _flight()
    got = read_rosbag(logs["rosbag"])
    assert got.layout == "xyzw" and np.allclose(got.timestamps, t + 100.25, atol=1e-9), got.timestamps[:3]
    assert np.array_equal(got.quaternions, q[:, [1, 2, 3, 0]]), "ROS writes (x, y, z, w) in double"


@pytest.mark.parametrize("option", ["--ulog", "--rosbag"])
def test_the_command_fits_a_log(logs: dict[str, Path], tmp_path: Path, option: str) -> None:
    t, angles, _ = _flight()
    out = io.StringIO()
    code = main(["fit", option, str(logs[option[2:]]), "--seq", "ZYX", "--sigma", "1e-6", "--json",
                 str(tmp_path / "fit.json")], console=Console(file=out, width=200))
    assert code == 0, f"exit {code}:\n{out.getvalue()}"
    rows = json.loads((tmp_path / "fit.json").read_text())["rows"]
    got = np.array([r["angles"] for r in rows])
    away = np.abs(angles[:, 1] - np.pi / 2) > 0.05
    assert np.allclose(got[away], angles[away], atol=1e-5), "the log's angles come back"
    stamps = np.array([r["t"] for r in rows])
    assert np.allclose(stamps - stamps[0], t, atol=1e-6), "every row keeps its log time"
    assert any(r["locked"] for r in rows), "the sample at pitch +90 deg is called locked"
    title = " ".join(out.getvalue().split())
    assert f"eulerlab fit {option} {logs[option[2:]]} --seq ZYX" in title, f"the title names the log:\n{title[:300]}"


def test_identify_names_the_convention_of_a_log(logs: dict[str, Path], tmp_path: Path) -> None:
    _, angles, _ = _flight()
    np.savetxt(tmp_path / "angles.csv", np.degrees(angles), delimiter=",")
    out = io.StringIO()
    code = main(["identify", "--ulog", str(logs["ulog"]), "--angles", str(tmp_path / "angles.csv"), "--json",
                 str(tmp_path / "id.json")], console=Console(file=out, width=200))
    assert code == 0, f"exit {code}:\n{out.getvalue()}"
    found = json.loads((tmp_path / "id.json").read_text())
    assert "ZYX" in json.dumps(found), f"expected ZYX among the candidates: {out.getvalue()[-1500:]}"


@pytest.mark.parametrize("argv, expected", [
    (["--ulog", "{ulog}", "--topic", "sensor_combined"], "no topic 'sensor_combined'; the topics with a quaternion q "
                                                         "are: vehicle_attitude"),
    (["--rosbag", "{rosbag}", "--topic", "/odom"], "no sensor_msgs/msg/Imu topic '/odom'; its sensor_msgs/msg/Imu "
                                                   "topics are: /imu"),
    (["--ulog", "{ulog}", "--layout", "xyzw"], "a log's format fixes its own (ULog: w first; ROS: w last)"),
    (["--quaternions", "{ulog}", "--layout", "wxyz", "--topic", "x"], "--topic names the topic of --ulog"),
    (["--ulog", "{missing}"], "no such file"),
    (["--ulog", "{ulog}"], "pass sigma"),  # float32 quaternions are unit to 1e-7: no noise estimate
    (["--rosbag", "{rosbag}", "--scheduler", "tcp://127.0.0.1:9"], "a log is read whole, without --scheduler"),
], ids=["ulog-topic", "rosbag-topic", "layout", "topic-without-log", "no-file", "no-sigma", "on-a-scheduler"])
def test_a_log_s_mistakes_are_one_line(logs: dict[str, Path], tmp_path: Path, argv: list[str], expected: str,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    paths = {"ulog": str(logs["ulog"]), "rosbag": str(logs["rosbag"]), "missing": str(tmp_path / "none.ulg")}
    code = main(["fit", *(a.format(**paths) for a in argv), "--seq", "ZYX"])
    said = capsys.readouterr().err
    assert code == 2 and expected in said and said.count("\n") == 1, f"exit {code}, expected {expected!r}: {said!r}"


def test_a_file_that_is_no_ulog_says_so(tmp_path: Path) -> None:
    (tmp_path / "x.ulg").write_bytes(b"not a log at all")
    with pytest.raises(ValueError, match=re.escape(f"{tmp_path / 'x.ulg'}: not a ULog file pyulog can read")):
        read_ulog(tmp_path / "x.ulg")

