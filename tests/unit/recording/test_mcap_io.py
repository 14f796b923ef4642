"""mcap_io against files written by an independent writer (rosbags' rosbag2 MCAP) and back."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from walkman_locomotion.recording import mcap_io
from walkman_msgs_py.time import message_stamp_nanoseconds

TS = get_typestore(Stores.ROS2_JAZZY)
Time = TS.types["builtin_interfaces/msg/Time"]
Header = TS.types["std_msgs/msg/Header"]
JointState = TS.types["sensor_msgs/msg/JointState"]
Clock = TS.types["rosgraph_msgs/msg/Clock"]
String = TS.types["std_msgs/msg/String"]
NAMES = ["LHipLat", "LHipYaw", "LHipSag"]
N = 20


def _joint_state(k: int) -> object:
    stamp = Time(sec=5 + k // 10, nanosec=(k % 10) * 100_000_000)
    return JointState(
        header=Header(stamp=stamp, frame_id=""),
        name=NAMES,
        position=np.array([0.1 * k, -0.2 * k, 1.5], dtype=np.float64),
        velocity=np.zeros(3),
        effort=np.array([k, 2.0 * k, 3.0 * k], dtype=np.float64),
    )


@pytest.fixture(scope="module")
def rosbag2_mcap(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A rosbag2 MCAP bag (directory with metadata.yaml), as `ros2 bag record -s mcap` writes it."""
    bag = tmp_path_factory.mktemp("bags") / "bag"
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        desc = writer.add_connection("/robot_description", "std_msgs/msg/String", typestore=TS)
        clock = writer.add_connection("/clock", "rosgraph_msgs/msg/Clock", typestore=TS)
        joints = writer.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=TS)
        writer.write(desc, 1_000, TS.serialize_cdr(String(data="<robot/>"), "std_msgs/msg/String"))
        for k in range(N):
            t = 1_000_000 + k * 1_000_000  # log times [ns], 1 ms apart
            writer.write(
                clock,
                t,
                TS.serialize_cdr(Clock(clock=Time(sec=k, nanosec=0)), "rosgraph_msgs/msg/Clock"),
            )
            writer.write(
                joints, t + 10, TS.serialize_cdr(_joint_state(k), "sensor_msgs/msg/JointState")
            )
    (file,) = bag.glob("*.mcap")
    return file


def test_topics_reports_types_counts_and_schemas(rosbag2_mcap: Path) -> None:
    info = mcap_io.topics(rosbag2_mcap)
    assert set(info) == {"/robot_description", "/clock", "/joint_states"}
    assert info["/joint_states"].type == "sensor_msgs/msg/JointState"
    assert (
        info["/clock"].count,
        info["/joint_states"].count,
        info["/robot_description"].count,
    ) == (N, N, 1)
    assert info["/joint_states"].message_encoding == "cdr"
    assert info["/joint_states"].schema_encoding == "ros2msg"
    assert b"float64[] position" in info["/joint_states"].schema
    assert mcap_io.time_range(rosbag2_mcap) == (1_000, 1_000_000 + (N - 1) * 1_000_000 + 10)


def test_iter_raw_is_in_log_time_order_filters_and_windows(rosbag2_mcap: Path) -> None:
    all_msgs = list(mcap_io.iter_raw(rosbag2_mcap))
    assert len(all_msgs) == 2 * N + 1
    times = [m.log_time for m in all_msgs]
    assert times == sorted(times)
    clock_only = list(mcap_io.iter_raw(rosbag2_mcap, ["/clock"]))
    assert [m.topic for m in clock_only] == ["/clock"] * N
    window = list(mcap_io.iter_raw(rosbag2_mcap, ["/joint_states"], start=3_000_000, end=6_000_010))
    assert [m.log_time for m in window] == [3_000_010, 4_000_010, 5_000_010]
    # the bytes are the writer's bytes, untouched
    assert window[0].data == bytes(TS.serialize_cdr(_joint_state(2), "sensor_msgs/msg/JointState"))


def test_iter_decoded_gives_fields_stamps_and_numeric_paths(rosbag2_mcap: Path) -> None:
    decoded = list(mcap_io.iter_decoded(rosbag2_mcap, ["/joint_states", "/clock"]))
    states = [msg for raw, msg in decoded if raw.topic == "/joint_states"]
    clocks = [msg for raw, msg in decoded if raw.topic == "/clock"]
    assert list(states[3].name) == NAMES
    assert list(states[3].position) == pytest.approx([0.3, -0.6, 1.5])
    assert message_stamp_nanoseconds(states[13]) == 6_300_000_000
    assert message_stamp_nanoseconds(clocks[7]) == 7_000_000_000
    fields = mcap_io.numeric_fields(states[4])
    assert fields["position[1]"] == pytest.approx(-0.8)
    assert fields["effort[2]"] == pytest.approx(12.0)
    assert fields["header.stamp.sec"] == 5.0
    assert not any(k.startswith("name") or "frame_id" in k for k in fields)  # strings skipped


def test_numeric_fields_of_rclpy_messages_matches_decoded_paths() -> None:
    from geometry_msgs.msg import Vector3, WrenchStamped

    msg = WrenchStamped()
    msg.wrench.force = Vector3(x=1.0, y=2.0, z=3.0)
    fields = mcap_io.numeric_fields(msg)
    assert fields["wrench.force.z"] == 3.0
    assert fields["wrench.torque.x"] == 0.0
    assert message_stamp_nanoseconds(msg) == 0


def test_raw_writer_round_trip_is_readable_by_rosbags(rosbag2_mcap: Path, tmp_path: Path) -> None:
    out = tmp_path / "copy.mcap"
    source = list(mcap_io.iter_raw(rosbag2_mcap))
    with mcap_io.RawWriter(out) as writer:
        for raw in source:
            writer.write(raw)
            if raw.topic == "/joint_states":
                writer.write(raw, topic="/rerun/joint_states", log_time=raw.log_time + 1)
    assert writer.count == len(source) + N
    with Reader(out) as reader:  # independent reader
        by_topic: dict[str, list[tuple[int, bytes]]] = {}
        for conn, t, data in reader.messages():
            by_topic.setdefault(conn.topic, []).append((t, bytes(data)))
        types = {c.topic: c.msgtype for c in reader.connections}
    assert types["/rerun/joint_states"] == "sensor_msgs/msg/JointState"
    original = [(m.log_time, m.data) for m in source if m.topic == "/joint_states"]
    assert by_topic["/joint_states"] == original
    assert by_topic["/rerun/joint_states"] == [(t + 1, d) for t, d in original]
    msg = TS.deserialize_cdr(by_topic["/rerun/joint_states"][5][1], "sensor_msgs/msg/JointState")
    assert msg.position[0] == pytest.approx(0.5)
    assert mcap_io.topics(out)["/rerun/joint_states"].count == N


def test_normalize_type_accepts_both_spellings() -> None:
    assert mcap_io.normalize_type("sensor_msgs/JointState") == "sensor_msgs/msg/JointState"
    assert mcap_io.normalize_type("sensor_msgs/msg/JointState") == "sensor_msgs/msg/JointState"
