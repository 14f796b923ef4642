"""The bridge's outgoing messages, serialized once and refilled in place every tick.

The messages are made by `walkman_msgs_py.conversions` from the first readings (so frame ids,
joint names and layout are the contract's) and serialized by rclpy into a
`walkman_msgs_py.cdr_template.CdrTemplate` each; `fill` then only rewrites stamps and numbers
inside those CDR bytes (numpy views the templates give), and the node publishes the bytes: no
Python message is built, converted or serialized per tick.
`tests/unit/sim_bridge/test_simulator_messages.py` checks that the refilled bytes deserialize,
through the contract's `*_from_ros`, to the simulator's readings. The node passes rclpy's
serializer; rclpy is imported here only when the templates check their layouts.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from typing import Any

from walkman_msgs_py import cdr, topics
from walkman_msgs_py import conversions as cv
from walkman_msgs_py.cdr_template import CdrTemplate
from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.records import JointCommandRecord, SensorReadings
from walkman_msgs_py.time import seconds_to_nanoseconds
from walkman_msgs_py.validation import JointCommandValidator


class _Payload:
    """A serialized message (`buffer`, refilled in place) and its template."""

    def __init__(
        self, topic: topics.Topic, example: Any, serialize: Callable[[Any], bytes]
    ) -> None:
        self.topic = topic
        self.template = CdrTemplate(example, serialize)
        self.buffer = self.template.buffer


class SensorMessages:
    """One tick's messages: /imu, /l_foot_ft, /r_foot_ft, /joint_states, /clock, /ground_truth/odom.

    Attributes:
        in_order: (topic, payload) in publication order: the sensors, /joint_states last of them,
            then /clock and the ground truth (DEVELOPERS.md, "The loop");
            `payload.buffer` holds the CDR bytes.
        stamp_ns: stamp of the last fill [ns].
    """

    def __init__(self, readings: SensorReadings, serialize: Callable[[Any], bytes]) -> None:
        """Build the messages from the first readings (names and frames stay).

        They are serialized with `serialize` (rclpy.serialization.serialize_message).
        """
        gt, ser = readings.ground_truth, serialize
        imu = _Payload(topics.IMU, cv.imu_to_ros(readings.imu), ser)
        ft = [
            _Payload(t, cv.wrench_to_ros(w), ser)
            for t, w in ((topics.LEFT_FT, readings.ft_left), (topics.RIGHT_FT, readings.ft_right))
        ]
        ground_truth = (
            _Payload(topics.GROUND_TRUTH, cv.ground_truth_to_ros(gt), ser)
            if gt is not None
            else None
        )
        joints = _Payload(topics.JOINT_STATES, cv.joint_state_to_ros(readings.joints), ser)
        # the float64 blocks `fill` rewrites: Imu's orientation (4), covariance (9), angular
        # velocity (3), covariance (9), acceleration (3); a wrench's force and torque; Odometry's
        # position, orientation, covariance (36), linear, angular, covariance (36)
        self._imu = imu.template.view("orientation.x", 28)
        self._ft = [p.template.view("wrench.force.x", 6) for p in ft]
        self._gt = ground_truth.template.view("pose.pose.position.x", 85) if ground_truth else None
        j = readings.joints
        self._q, self._v, self._tau = (
            joints.template.view(f"{name}[0]", len(a))
            for name, a in (("position", j.q), ("velocity", j.v), ("effort", j.tau))
        )
        # the controller's inputs first, /joint_states last of them; then /clock and the ground
        # truth, which the controller does not wait for (every reader of a message costs CPU)
        clock = _Payload(topics.CLOCK, cv.clock_to_ros(readings.t), ser)
        order = [imu, *ft, joints, clock, ground_truth]
        self.in_order = [(p.topic, p) for p in order if p is not None]
        self.stamp_ns = -1
        self.fill(readings)

    def fill(self, r: SensorReadings) -> None:
        """Rewrite stamps and values from `r` (joint names and frames as in the first readings)."""
        self.stamp_ns = ns = seconds_to_nanoseconds(r.t)
        for _, payload in self.in_order:
            cdr.set_stamp(payload.buffer, ns)
        self._q[:], self._v[:], self._tau[:] = r.joints.q, r.joints.v, r.joints.tau
        imu = self._imu
        imu[0:4], imu[13:16], imu[25:28] = r.imu.quat_world_imu, r.imu.omega_imu, r.imu.accel_imu
        for d, rec in zip(self._ft, (r.ft_left, r.ft_right), strict=True):
            d[0:3], d[3:6] = rec.force, rec.torque
        gt = r.ground_truth
        if self._gt is not None and gt is not None:
            d = self._gt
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
    """The newest of `msgs` (walkman_msgs/JointCommand, or its CDR bytes) that validates.

    Also why the others failed.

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
