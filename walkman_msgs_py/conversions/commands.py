"""Commands: joint commands (walkman_msgs/JointCommand) and velocity commands (geometry_msgs/Twist).

The records are not validated here (the receiving node validates: `walkman_msgs_py.validation`).
"""

from __future__ import annotations

from typing import Any

from geometry_msgs.msg import Twist, Vector3

from walkman_msgs_py.conversions.common import float_array, float_sequence, walkman_msgs
from walkman_msgs_py.records import JointCommandRecord, VelocityCommandRecord
from walkman_msgs_py.time import seconds_to_stamp, stamp_to_seconds


def joint_command_to_ros(r: JointCommandRecord) -> Any:
    """JointCommandRecord -> walkman_msgs/JointCommand."""
    m = walkman_msgs().JointCommand()
    m.header.stamp = seconds_to_stamp(r.t)
    m.name = list(r.names)
    m.position, m.velocity, m.effort = (
        float_sequence(r.q_ref),
        float_sequence(r.v_ref),
        float_sequence(r.tau_ref),
    )
    m.kp, m.kd = float_sequence(r.kp), float_sequence(r.kd)
    return m


def joint_command_from_ros(m: Any) -> JointCommandRecord:
    """walkman_msgs/JointCommand -> JointCommandRecord (no validation: see validation.py)."""
    return JointCommandRecord(
        stamp_to_seconds(m.header.stamp),
        tuple(m.name),
        float_array(m.position),
        float_array(m.velocity),
        float_array(m.effort),
        float_array(m.kp),
        float_array(m.kd),
    )


def velocity_command_to_ros(r: VelocityCommandRecord) -> Twist:
    """VelocityCommandRecord -> geometry_msgs/Twist."""
    return Twist(linear=Vector3(x=float(r.vx), y=float(r.vy)), angular=Vector3(z=float(r.wz)))


def velocity_command_from_ros(m: Twist) -> VelocityCommandRecord:
    """geometry_msgs/Twist -> VelocityCommandRecord (other components ignored)."""
    return VelocityCommandRecord(m.linear.x, m.linear.y, m.angular.z)
