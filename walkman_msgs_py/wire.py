"""The planners' and the controller's 1 kHz messages straight to and from CDR bytes.

Per tick the wbc writes /joint_command, /estimated_state and /wbc/diagnostics and reads
/wbc/reference; the MPC planner reads /estimated_state and writes /wbc/reference. Instead of
rclpy's Python messages and `conversions`, these wires lay the records' numbers into a
`CdrTemplate` of the message. The messages are those of rclpy's serialization of
`conversions.*_to_ros` and the records those of `conversions.*_from_ros`
(tests/contract/test_cdr_template.py, tests/contract/test_cdr.py); a message of another shape
(another frame_id, another status text) takes the `conversions` path.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from walkman_msgs_py import conversions as cv
from walkman_msgs_py.cdr import stamp_seconds
from walkman_msgs_py.cdr_template import CdrTemplate
from walkman_msgs_py.records import (
    EstimatedStateRecord,
    FootTarget,
    JointCommandRecord,
    LocomotionReferenceRecord,
    Pose,
    WbcDiagnosticsRecord,
)
from walkman_msgs_py.time import seconds_to_nanoseconds


def _deserialize(data: bytes, type_name: str) -> Any:
    from rclpy.serialization import deserialize_message

    from walkman_msgs_py.topics import message_class

    return deserialize_message(data, message_class(type_name))


def _pose(v: np.ndarray) -> Pose:
    return Pose(v[:3], v[3:7])


class ReferenceWire:
    """LocomotionReferenceRecord <-> walkman_msgs/LocomotionReference CDR."""

    def __init__(self) -> None:
        """Build the template (frame odom, as `conversions.reference_to_ros`)."""
        z3 = np.zeros(3)
        example = LocomotionReferenceRecord(
            0.0,
            z3,
            z3,
            z3,
            z3,
            np.array([0.0, 0.0, 0.0, 1.0]),
            (FootTarget(), FootTarget()),
            (True, True),
        )
        self._template = CdrTemplate(cv.reference_to_ros(example))

    def to_cdr(self, r: LocomotionReferenceRecord) -> bytes:
        """The serialized message of `r`."""
        feet = [
            np.concatenate((f.pose.position, f.pose.quat, f.velocity, f.acceleration))
            for f in r.feet
        ]
        values = np.concatenate(
            (
                r.p_com,
                r.v_com,
                r.a_com,
                r.p_zmp,
                r.quat_base,
                *feet,
                [*r.contact, r.contact_change_in, *r.upcoming_contact],
            )
        )
        return self._template.write(values, seconds_to_nanoseconds(r.t))

    def from_cdr(self, data: bytes) -> LocomotionReferenceRecord:
        """The record of serialized `data` (any frame: others go through `conversions`).

        Its arrays are views of one array of this message's values.
        """
        v = self._template.read(data)
        if v is None:
            return cv.reference_from_ros(_deserialize(data, "walkman_msgs/msg/LocomotionReference"))
        feet = tuple(
            FootTarget(_pose(v[o : o + 7]), v[o + 7 : o + 13], v[o + 13 : o + 19]) for o in (16, 35)
        )
        change = float(v[56])
        return LocomotionReferenceRecord(
            stamp_seconds(data),
            v[0:3],
            v[3:6],
            v[6:9],
            v[9:12],
            v[12:16],
            (feet[0], feet[1]),
            (bool(v[54]), bool(v[55])),
            change,
            (bool(v[57]), bool(v[58])) if math.isfinite(change) else None,
        )


class EstimatedStateWire:
    """EstimatedStateRecord <-> walkman_msgs/EstimatedState CDR."""

    def __init__(self) -> None:
        """Build the template (frame odom, as `conversions.estimated_state_to_ros`)."""
        z3 = np.zeros(3)
        example = EstimatedStateRecord(0.0, Pose(), z3, z3, z3, z3, (Pose(), Pose()), (True, True))
        self._template = CdrTemplate(cv.estimated_state_to_ros(example))

    def to_cdr(self, r: EstimatedStateRecord) -> bytes:
        """The serialized message of `r`."""
        values = np.concatenate(
            (
                r.base.position,
                r.base.quat,
                r.v_base,
                r.omega_base,
                r.p_com,
                r.v_com,
                r.soles[0].position,
                r.soles[0].quat,
                r.soles[1].position,
                r.soles[1].quat,
                r.contact,
            )
        )
        return self._template.write(values, seconds_to_nanoseconds(r.t))

    def from_cdr(self, data: bytes) -> EstimatedStateRecord:
        """The record of serialized `data` (any frame: others go through `conversions`).

        Its arrays are views of one array of this message's values.
        """
        v = self._template.read(data)
        if v is None:
            return cv.estimated_state_from_ros(
                _deserialize(data, "walkman_msgs/msg/EstimatedState")
            )
        return EstimatedStateRecord(
            stamp_seconds(data),
            _pose(v[0:7]),
            v[7:10],
            v[10:13],
            v[13:16],
            v[16:19],
            (_pose(v[19:26]), _pose(v[26:33])),
            (bool(v[33]), bool(v[34])),
        )


class DiagnosticsWriter:
    """WbcDiagnosticsRecord -> walkman_msgs/WbcDiagnostics CDR.

    One template per (status text, task names, number of task errors), at most `max_shapes`; a
    record of a new shape beyond them (a QP failure's text with its figures) is serialized by
    rclpy.
    """

    def __init__(self, max_shapes: int = 4) -> None:
        """No template yet."""
        self._templates: dict[tuple[str, tuple[str, ...], int], CdrTemplate] = {}
        self._max_shapes = max_shapes

    def __call__(self, r: WbcDiagnosticsRecord) -> bytes:
        """The serialized message of `r`."""
        key = (r.message, tuple(r.task_names), len(r.task_errors))
        template = self._templates.get(key)
        if template is None:
            if len(self._templates) >= self._max_shapes:
                from rclpy.serialization import serialize_message

                return serialize_message(cv.diagnostics_to_ros(r))
            template = self._templates[key] = CdrTemplate(cv.diagnostics_to_ros(r))
        values = np.concatenate(
            (
                [r.status, r.dynamics_time, r.assembly_time, r.solve_time, r.qp_iterations],
                r.task_errors,
                r.com_position,
                r.com_desired,
                r.cop_left,
                r.cop_right,
                r.cop_left_desired,
                r.cop_right_desired,
                r.zmp_measured,
                r.zmp_desired,
                r.wrench_left,
                r.wrench_right,
                r.contact,
            )
        )
        return template.write(values, seconds_to_nanoseconds(r.t))


class CommandWriter:
    """JointCommandRecord -> walkman_msgs/JointCommand CDR bytes, for `publisher.publish(bytes)`.

    The message is built by the contract's `joint_command_to_ros` and laid out once per joint
    order and array lengths; later commands only rewrite its stamp and numbers in place.
    """

    def __init__(self) -> None:
        """Nothing serialized yet."""
        self._shape: tuple[tuple[str, ...], tuple[tuple[int, ...], ...]] | None = None
        self._template: CdrTemplate | None = None

    def __call__(self, r: JointCommandRecord) -> bytes:
        """The serialized command."""
        values = (r.q_ref, r.v_ref, r.tau_ref, r.kp, r.kd)
        shape = (tuple(r.names), tuple(np.shape(v) for v in values))
        if self._template is None or shape != self._shape:
            self._template = CdrTemplate(cv.joint_command_to_ros(r))
            self._shape = shape
        return self._template.write(np.concatenate(values), seconds_to_nanoseconds(r.t))


__all__ = ["CommandWriter", "DiagnosticsWriter", "EstimatedStateWire", "ReferenceWire"]
