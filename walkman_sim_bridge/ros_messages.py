"""The bridge's outgoing messages, serialized once and refilled in place every tick.

The messages are made by `walkman_msgs_py.conversions` from the first readings (so frame ids,
joint names and layout are the contract's) and serialized by rclpy; `fill` then only rewrites
stamps and numbers inside those CDR bytes (numpy views at offsets `walkman_msgs_py.cdr` finds),
and the node publishes the bytes: no Python message is built, converted or serialized per tick.
`tests/unit/test_simulator_messages.py` checks that the refilled bytes deserialize, through the
contract's `*_from_ros`, to the simulator's readings. Message types only: no rclpy here (the node
passes rclpy's serializer).
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from typing import Any

import numpy as np

from walkman_msgs_py import cdr, topics
from walkman_msgs_py import conversions as cv
from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.records import JointCommandRecord, SensorReadings
from walkman_msgs_py.time import seconds_to_nanoseconds
from walkman_msgs_py.validation import JointCommandValidator


class _Payload:
    """A serialized message and writable float64 views into it."""

    def __init__(self, topic: topics.Topic, data: bytes, strings: int = 0, block: int = 0) -> None:
        self.topic = topic
        self.buffer = bytearray(data)
        self.doubles = None
        if block:
            offset = cdr.double_block(self.buffer, strings)
            self.doubles = np.frombuffer(self.buffer, "<f8", block, offset)

    def arrays(self, reader: cdr.NamedArraysReader) -> list[np.ndarray]:
        offsets = reader.offsets(bytes(self.buffer))
        return [np.frombuffer(self.buffer, "<f8", n, o) for o, n in offsets]


class SensorMessages:
    """One tick's messages: /imu, /l_foot_ft, /r_foot_ft, /joint_states, /clock, /ground_truth/odom.

    Attributes:
        in_order: (topic, payload) in publication order: the sensors, /joint_states last of them,
            then /clock and the ground truth (DEVELOPERS.md, "The loop");
            `payload.buffer` holds the CDR bytes.
        stamp_ns: stamp of the last fill [ns].
    """

    def __init__(self, readings: SensorReadings, serialize: Callable[[Any], bytes]) -> None:
        """Build the messages from the first readings (names and frames stay) and serialize them
        with `serialize` (rclpy.serialization.serialize_message).
        """
        gt, ser = readings.ground_truth, serialize
        self._imu = _Payload(topics.IMU, ser(cv.imu_to_ros(readings.imu)), block=28)
        self._ft = [
            _Payload(t, ser(cv.wrench_to_ros(w)), block=6)
            for t, w in ((topics.LEFT_FT, readings.ft_left), (topics.RIGHT_FT, readings.ft_right))
        ]
        self._gt = (
            _Payload(topics.GROUND_TRUTH, ser(cv.ground_truth_to_ros(gt)), 1, block=85)
            if gt is not None
            else None
        )
        joints = _Payload(topics.JOINT_STATES, ser(cv.joint_state_to_ros(readings.joints)))
        self._q, self._v, self._tau = joints.arrays(cdr.JointStateReader())
        # the controller's inputs first, /joint_states last of them; then /clock and the ground
        # truth, which the controller does not wait for (each reader of a message costs ~35 us)
        clock = _Payload(topics.CLOCK, ser(cv.clock_to_ros(readings.t)))
        order = [self._imu, *self._ft, joints, clock, self._gt]
        self.in_order = [(p.topic, p) for p in order if p is not None]
        self.stamp_ns = -1
        self.fill(readings)

    def fill(self, r: SensorReadings) -> None:
        """Rewrite stamps and values from `r` (joint names and frames as in the first readings)."""
        self.stamp_ns = ns = seconds_to_nanoseconds(r.t)
        for _, payload in self.in_order:
            cdr.set_stamp(payload.buffer, ns)
        self._q[:], self._v[:], self._tau[:] = r.joints.q, r.joints.v, r.joints.tau
        imu = self._imu.doubles  # orientation (4), cov (9), angular velocity (3), cov (9), accel
        imu[0:4], imu[13:16], imu[25:28] = r.imu.quat_world_imu, r.imu.omega_imu, r.imu.accel_imu
        for payload, rec in zip(self._ft, (r.ft_left, r.ft_right), strict=True):
            payload.doubles[0:3], payload.doubles[3:6] = rec.force, rec.torque
        gt = r.ground_truth
        if self._gt is not None and gt is not None:
            d = self._gt.doubles  # position, orientation, cov (36), linear, angular, cov (36)
            d[0:3], d[3:7], d[43:46], d[46:49] = (
                gt.p_world_base,
                gt.quat_world_base,
                gt.v_base,
                gt.omega_base,
            )

    def payloads(self) -> list[tuple[Any, bytes]]:
        """(topic, CDR bytes) in publication order."""
        return [(topic, bytes(p.buffer)) for topic, p in self.in_order]


_READ_COMMAND = cdr.JointCommandReader()


def newest_valid_command(
    msgs: list[Any], validate: JointCommandValidator
) -> tuple[JointCommandRecord | None, list[str]]:
    """The newest of `msgs` (walkman_msgs/JointCommand, or its CDR bytes) that validates, and why
    the others failed.

    Args:
        msgs: commands in arrival order.
        validate: the driver's validator (its model's joint order and torque limits; it caches
            the reorder index of the sender's order); the record is reordered to that order.

    Returns:
        (the record or None, the rejection messages).
    """
    good, errors = None, []
    for msg in msgs:
        try:
            rec = _READ_COMMAND(msg) if isinstance(msg, bytes) else cv.joint_command_from_ros(msg)
            good = validate(rec)
        except (ContractError, ValueError, TypeError, struct.error) as exc:
            errors.append(str(exc))
    return good, errors
