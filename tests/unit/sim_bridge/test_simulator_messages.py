"""The bridge's preallocated, serialized messages decode, through the contract's converters, to
the readings."""

from __future__ import annotations

import numpy as np
from rclpy.serialization import deserialize_message, serialize_message

from walkman_msgs_py import conversions as cv
from walkman_msgs_py import topics
from walkman_msgs_py.records import SensorReadings
from walkman_msgs_py.time import seconds_to_nanoseconds
from walkman_sim_bridge.config import SimConfig
from walkman_sim_bridge.ros_messages import SensorMessages
from walkman_sim_bridge.simulator import MujocoSimulator


def _same(a: object, b: object) -> None:
    """Field-by-field equality of two records (arrays exactly, stamps to the nanosecond)."""
    for name, value in vars(a).items():
        other = getattr(b, name)
        if name == "t":
            assert seconds_to_nanoseconds(value) == seconds_to_nanoseconds(other)
        elif isinstance(value, np.ndarray):
            assert np.array_equal(value, other), name
        else:
            assert value == other, name


def message(msgs: SensorMessages, topic: topics.Topic) -> object:
    """The current message of `topic`, deserialized from the bytes the node publishes."""
    data = dict((t.name, d) for t, d in msgs.payloads())[topic.name]
    return deserialize_message(data, topics.message_class(topic.type))


def _check(msgs: SensorMessages, r: SensorReadings) -> None:
    def msg(topic: topics.Topic) -> object:
        return message(msgs, topic)

    t_ns = seconds_to_nanoseconds(cv.clock_from_ros(msg(topics.CLOCK)))
    assert t_ns == seconds_to_nanoseconds(r.t)
    _same(cv.joint_state_from_ros(msg(topics.JOINT_STATES)), r.joints)
    _same(cv.imu_from_ros(msg(topics.IMU)), r.imu)
    _same(cv.wrench_from_ros(msg(topics.LEFT_FT)), r.ft_left)
    _same(cv.wrench_from_ros(msg(topics.RIGHT_FT)), r.ft_right)
    assert r.ground_truth is not None
    _same(cv.ground_truth_from_ros(msg(topics.GROUND_TRUTH)), r.ground_truth)


def test_refilled_messages_round_trip_to_the_readings() -> None:
    sim = MujocoSimulator(SimConfig(publish_ground_truth=True))
    r = sim.reset()
    msgs = SensorMessages(r, serialize_message)
    _check(msgs, r)
    buffers = [p.buffer for _, p in msgs.in_order]
    for _ in range(37):
        r = sim.step(None)
    msgs.fill(r)
    assert [p.buffer for _, p in msgs.in_order] == buffers  # refilled in place, not rebuilt
    assert all(a is b for a, b in zip([p.buffer for _, p in msgs.in_order], buffers, strict=True))
    assert msgs.stamp_ns == 37_000_000
    _check(msgs, r)


def test_publication_order_puts_the_controller_inputs_first_joint_states_last_of_them() -> None:
    sim = MujocoSimulator(SimConfig())
    msgs = SensorMessages(sim.reset(), serialize_message)
    names = [topic.name for topic, _ in msgs.in_order]
    assert names == ["/imu", "/l_foot_ft", "/r_foot_ft", "/joint_states", "/clock"]
    truth = MujocoSimulator(SimConfig(publish_ground_truth=True))
    names = [topic.name for topic, _ in SensorMessages(truth.reset(), serialize_message).in_order]
    assert names[3:] == ["/joint_states", "/clock", "/ground_truth/odom"]
    for topic, data in msgs.payloads():
        assert isinstance(data, bytes)
        assert type(message(msgs, topic)) is topics.message_class(topic.type)
