"""The raw CDR readers give exactly the records of their `conversions` twins."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Imu, JointState

from walkman_msgs_py import cdr
from walkman_msgs_py import conversions as cv
from walkman_msgs_py.errors import ContractError


def _same(a: object, b: object) -> None:
    for name, x in vars(a).items():
        y = getattr(b, name)
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y)
            assert x.dtype == y.dtype and x.shape == y.shape, name
        else:
            assert x == y and type(x) is type(y), name


@pytest.mark.parametrize("frame", ["", "a", "ab", "abc", "l_foot_ft", "imu_link_long_name"])
def test_readers_match_the_conversions(frame: str) -> None:
    rng = np.random.default_rng(len(frame))
    read_joint_state = cdr.JointStateReader()
    for n, sizes in ((12, (12, 12, 12)), (3, (3, 0, 0)), (1, (1, 1, 0)), (0, (0, 0, 0))):
        m = JointState()
        m.header.stamp.sec, m.header.stamp.nanosec = int(rng.integers(0, 10**6)), 999_999_999
        m.header.frame_id = frame
        m.name = [f"j{'x' * int(k)}{k}" for k in rng.integers(0, 7, n)]
        m.position, m.velocity, m.effort = (rng.normal(size=s).tolist() for s in sizes)
        for _ in range(2):  # the second read reuses the cached names
            _same(read_joint_state(serialize_message(m)), cv.joint_state_from_ros(m))
    imu = Imu()
    imu.header.stamp.sec, imu.header.stamp.nanosec = 7, 1_000_000
    imu.header.frame_id = frame
    imu.orientation.x, imu.orientation.y, imu.orientation.z, imu.orientation.w = rng.normal(size=4)
    imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z = rng.normal(size=3)
    imu.linear_acceleration.x, imu.linear_acceleration.z = 0.25, 9.81
    imu.orientation_covariance = rng.normal(size=9).tolist()
    imu.angular_velocity_covariance = rng.normal(size=9).tolist()
    _same(cdr.imu_from_cdr(serialize_message(imu)), cv.imu_from_ros(imu))
    w = WrenchStamped()
    w.header.stamp.sec, w.header.stamp.nanosec = 3, 5
    w.header.frame_id = frame
    w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = rng.normal(size=3)
    w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z = rng.normal(size=3)
    _same(cdr.wrench_from_cdr(serialize_message(w)), cv.wrench_from_ros(w))


def test_a_big_endian_payload_is_refused() -> None:
    data = bytearray(serialize_message(WrenchStamped()))
    data[1] = 0x00  # CDR_BE
    with pytest.raises(ContractError, match="little-endian"):
        cdr.wrench_from_cdr(bytes(data))


def test_joint_command_reader_and_stamp_helpers_match() -> None:
    pytest.importorskip("walkman_msgs.msg")
    from walkman_msgs.msg import JointCommand

    rng = np.random.default_rng(3)
    m = JointCommand()
    m.header.stamp.sec, m.header.stamp.nanosec = 12, 345_000_000
    m.name = ["LHipLat", "LHipYaw", "x"]
    m.position, m.velocity, m.effort, m.kp, m.kd = (rng.normal(size=3).tolist() for _ in range(5))
    data = serialize_message(m)
    _same(cdr.JointCommandReader()(data), cv.joint_command_from_ros(m))
    assert cdr.stamp_ns(data) == 12_345_000_000
    buffer = bytearray(data)
    cdr.set_stamp(buffer, 7_000_000_001)
    assert cdr.stamp_ns(bytes(buffer)) == 7_000_000_001
    big = b"\x00\x00\x00\x00" + struct.pack(">iI", 2, 5)  # CDR_BE: the stamp still reads
    assert cdr.stamp_ns(big) == 2_000_000_005
    assert cdr.stamp_seconds(big) == 2 + 5 / 1e9


def test_the_command_writer_serializes_as_rclpy_does() -> None:
    pytest.importorskip("walkman_msgs.msg")
    from walkman_msgs_py.records import JointCommandRecord
    from walkman_msgs_py.wire import CommandWriter

    rng = np.random.default_rng(4)
    write = CommandWriter()
    for t, names in ((0.0, ("a", "bb")), (0.001, ("a", "bb")), (1.5, ("a", "bb", "ccc"))):
        n = len(names)
        r = JointCommandRecord(t, names, *(rng.normal(size=n) for _ in range(5)))
        assert write(r) == serialize_message(cv.joint_command_to_ros(r))


def test_tf_messages_are_the_bytes_mcap_ros2_encodes() -> None:
    """The recorder's /tf writer against the generic encoder (odd-length names: padding)."""
    from mcap_ros2._dynamic import serialize_dynamic

    from walkman_msgs_py import schemas

    name = "tf2_msgs/msg/TFMessage"
    encode = serialize_dynamic(name, schemas.schema_text(name))[name]
    transforms = [
        {"header": {"stamp": {"sec": 3, "nanosec": 5_000_000 + i}, "frame_id": "base" + "x" * i},
         "child_frame_id": "l" * (i + 1),
         "transform": {"translation": {"x": 0.1 * i, "y": -0.2, "z": 0.3},
                       "rotation": {"x": 0.0, "y": 0.1, "z": 0.2, "w": 0.97}}}
        for i in range(7)
    ]  # fmt: skip
    for some in (transforms, transforms[:1], []):
        assert cdr.tf_message_to_cdr(some) == encode({"transforms": some})
