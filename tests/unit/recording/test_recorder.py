"""The recorder's MCAP writer: sim-time stamps, ROS 2 profile read by rosbags and mcap, chunks."""

from __future__ import annotations

import pathlib
import shutil
import struct
import time

import pytest
from mcap.reader import make_reader
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from walkman_locomotion.recording.mcap_io import is_complete, recover_mcap
from walkman_locomotion.recording.recorder import McapRecorder, RecorderConfig
from walkman_locomotion.recording.run_reader import RunRecording
from walkman_msgs_py import cdr

NS = 1_000_000_000


def clock(t_ns: int) -> bytes:
    m = Clock()
    m.clock.sec, m.clock.nanosec = divmod(t_ns, NS)
    return bytes(serialize_message(m))


def joint_state(t_ns: int, q: float) -> bytes:
    m = JointState()
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(t_ns, NS)
    m.name, m.position, m.velocity, m.effort = (
        ["LHipLat", "RHipLat"],
        [q, -q],
        [0.0, 0.0],
        [1.0, 2.0],
    )
    return bytes(serialize_message(m))


def odom(t_ns: int, z: float) -> bytes:
    m = Odometry()
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(t_ns, NS)
    m.pose.pose.position.z = z
    return bytes(serialize_message(m))


def record(path: pathlib.Path, n: int = 100, chunk_size: int = 1024 * 1024) -> McapRecorder:
    rec = McapRecorder(path, chunk_size=chunk_size)
    c_clock = rec.add_channel("/clock", "rosgraph_msgs/msg/Clock")
    c_js = rec.add_channel("/joint_states", "sensor_msgs/msg/JointState")
    c_desc = rec.add_channel("/robot_description", "std_msgs/msg/String")
    for k in range(1, n + 1):
        t = k * 1_000_000  # 1 kHz
        rec.set_clock(data := clock(t))
        rec.append(c_clock, data)
        rec.append(c_js, joint_state(t, 0.001 * k))
        if k == 10:
            rec.append(c_desc, bytes(serialize_message(String(data="<robot name='walkman'/>"))))
    return rec


def test_stamps_are_sim_time_header_or_clock(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "run.mcap"
    record(path).close()
    with open(path, "rb") as f:
        reader = make_reader(f)
        assert reader.get_header().profile == "ros2"
        got = {}
        for schema, channel, message in reader.iter_messages():
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            assert message.publish_time == message.log_time
            got.setdefault(channel.topic, []).append(message.log_time)
    assert got["/clock"] == got["/joint_states"] == [k * 1_000_000 for k in range(1, 101)]
    assert got["/robot_description"] == [10_000_000]  # no header: the /clock time when received


def test_unstamped_before_the_first_clock_takes_its_time_and_none_at_all_is_zero(
    tmp_path: pathlib.Path,
) -> None:
    """DDS orders no two topics: a /cmd_vel may arrive while its tick's /clock is in repair."""
    from walkman_locomotion.recording import recorder as recorder_module

    def log_times(path: pathlib.Path) -> dict[str, list[int]]:
        with open(path, "rb") as f:
            got: dict[str, list[int]] = {}
            for _, channel, message in make_reader(f).iter_messages():
                got.setdefault(channel.topic, []).append(message.log_time)
        return got

    rec = McapRecorder(tmp_path / "late_clock.mcap")
    c_clock = rec.add_channel("/clock", "rosgraph_msgs/msg/Clock")
    c_desc = rec.add_channel("/robot_description", "std_msgs/msg/String")
    c_js = rec.add_channel("/joint_states", "sensor_msgs/msg/JointState")
    rec.append(c_desc, bytes(serialize_message(String(data="<robot/>"))))
    rec.append(c_js, joint_state(10 * NS, 0.0))  # stamped: written at once, at its stamp
    assert rec.pending() >= 1
    rec.set_clock(data := clock(10 * NS))
    rec.append(c_clock, data)
    rec.append(c_desc, bytes(serialize_message(String(data="<robot/>"))))
    rec.close()
    assert log_times(tmp_path / "late_clock.mcap") == {
        "/robot_description": [10 * NS, 10 * NS],
        "/joint_states": [10 * NS],
        "/clock": [10 * NS],
    }

    rec = McapRecorder(tmp_path / "no_clock.mcap")  # a graph without /clock: released at 0
    c_desc = rec.add_channel("/robot_description", "std_msgs/msg/String")
    n = recorder_module.PRE_CLOCK_HOLD + 5
    for _ in range(n):
        rec.append(c_desc, bytes(serialize_message(String(data="x"))))
    assert rec.pending() <= n
    rec.close()
    assert log_times(tmp_path / "no_clock.mcap") == {"/robot_description": [0] * n}


def test_rosbags_reads_the_file_and_decodes_every_message(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "run.mcap"
    record(path).close()
    with AnyReader([path]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert counts == {"/clock": 100, "/joint_states": 100, "/robot_description": 1}
        positions = [
            reader.deserialize(raw, c.msgtype).position[0]
            for c, _, raw in reader.messages()
            if c.topic == "/joint_states"
        ]
        assert positions == pytest.approx([0.001 * k for k in range(1, 101)])


def test_unfinished_file_is_readable_up_to_its_last_chunk(tmp_path: pathlib.Path) -> None:
    path, snapshot = tmp_path / "run.mcap", tmp_path / "killed.mcap"
    rec = record(path, n=3000, chunk_size=32 * 1024)
    deadline = time.monotonic() + 5.0
    while rec.pending() and time.monotonic() < deadline:
        time.sleep(0.01)
    shutil.copyfile(path, snapshot)  # what a SIGKILL would leave: no summary, open chunk lost
    rec.close()
    assert is_complete(path) and not is_complete(snapshot)
    partial = RunRecording(snapshot)
    n = partial.counts()["/joint_states"]
    assert 0.5 * 3000 < n < 3000
    assert list(partial.times("/joint_states")) == pytest.approx(
        [k * 1e-3 for k in range(1, n + 1)]
    )
    fixed = tmp_path / "fixed.mcap"
    assert recover_mcap(snapshot, fixed) == sum(partial.counts().values())
    with AnyReader([fixed]) as reader:
        assert {c.topic: c.msgcount for c in reader.connections}["/joint_states"] == n


def test_close_is_idempotent_and_counts(tmp_path: pathlib.Path) -> None:
    rec = record(tmp_path / "run.mcap", n=5)
    rec.close()
    rec.close()
    assert rec.counts == {"/clock": 5, "/joint_states": 5, "/robot_description": 0}


def test_cdr_stamp_both_endiannesses() -> None:
    assert cdr.stamp_ns(clock(3 * NS + 7)) == 3 * NS + 7
    big = b"\x00\x00\x00\x00" + struct.pack(">iI", 2, 5)
    assert cdr.stamp_ns(big) == 2 * NS + 5


def test_append_is_cheap(tmp_path: pathlib.Path) -> None:
    rec = McapRecorder(tmp_path / "run.mcap")
    cid = rec.add_channel("/ground_truth/odom", "nav_msgs/msg/Odometry")
    data = odom(1_000_000, 0.9)
    t0 = time.perf_counter()
    for _ in range(20_000):
        rec.append(cid, data)
    per_call = (time.perf_counter() - t0) / 20_000
    rec.close()
    assert rec.counts["/ground_truth/odom"] == 20_000
    assert per_call < 20e-6, f"{per_call * 1e6:.1f} us per append"


def test_config_validation() -> None:
    with pytest.raises(ValueError, match="compression"):
        RecorderConfig(compression="gzip")
    with pytest.raises(ValueError):
        RecorderConfig(chunk_size=0)
