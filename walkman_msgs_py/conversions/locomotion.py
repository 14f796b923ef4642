"""The controller's messages: locomotion reference, estimated state and WBC diagnostics.

All three are walkman_msgs types in frame odom; vectors are (3,), 6-vectors linear (or force)
first, quaternions xyzw.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from geometry_msgs.msg import Accel, Twist
from geometry_msgs.msg import Pose as PoseMsg

from walkman_msgs_py import frames
from walkman_msgs_py.conversions.common import float_array, float_sequence, walkman_msgs
from walkman_msgs_py.conversions.geometry import (
    accel_from_ros,
    accel_to_ros,
    point_to_ros,
    pose_from_ros,
    pose_to_ros,
    quat_from_ros,
    quat_to_ros,
    twist_from_ros,
    twist_to_ros,
    vector3_to_ros,
    wrench6_from_ros,
    wrench6_to_ros,
    xyz_from_ros,
)
from walkman_msgs_py.records import (
    EstimatedStateRecord,
    FootTarget,
    LocomotionReferenceRecord,
    WbcDiagnosticsRecord,
)
from walkman_msgs_py.time import seconds_to_stamp, stamp_to_seconds


def _foot_target_to_ros(f: FootTarget) -> tuple[PoseMsg, Twist, Accel]:
    return pose_to_ros(f.pose), twist_to_ros(f.velocity), accel_to_ros(f.acceleration)


def reference_to_ros(r: LocomotionReferenceRecord) -> Any:
    """LocomotionReferenceRecord -> walkman_msgs/LocomotionReference (frame odom)."""
    m = walkman_msgs().LocomotionReference()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = frames.ODOM
    m.com_position = point_to_ros(r.p_com)
    m.com_velocity = vector3_to_ros(r.v_com)
    m.com_acceleration = vector3_to_ros(r.a_com)
    m.zmp = point_to_ros(r.p_zmp)
    m.base_orientation = quat_to_ros(r.quat_base)
    m.left_foot_pose, m.left_foot_velocity, m.left_foot_acceleration = _foot_target_to_ros(
        r.feet[0]
    )
    m.right_foot_pose, m.right_foot_velocity, m.right_foot_acceleration = _foot_target_to_ros(
        r.feet[1]
    )
    m.left_contact, m.right_contact = bool(r.contact[0]), bool(r.contact[1])
    m.contact_change_in = float(r.contact_change_in)
    m.next_left_contact, m.next_right_contact = map(bool, r.upcoming_contact)
    return m


def reference_from_ros(m: Any) -> LocomotionReferenceRecord:
    """walkman_msgs/LocomotionReference -> LocomotionReferenceRecord."""
    feet = (
        FootTarget(
            pose_from_ros(m.left_foot_pose),
            twist_from_ros(m.left_foot_velocity),
            accel_from_ros(m.left_foot_acceleration),
        ),
        FootTarget(
            pose_from_ros(m.right_foot_pose),
            twist_from_ros(m.right_foot_velocity),
            accel_from_ros(m.right_foot_acceleration),
        ),
    )
    return LocomotionReferenceRecord(
        stamp_to_seconds(m.header.stamp),
        xyz_from_ros(m.com_position),
        xyz_from_ros(m.com_velocity),
        xyz_from_ros(m.com_acceleration),
        xyz_from_ros(m.zmp),
        quat_from_ros(m.base_orientation),
        feet,
        (bool(m.left_contact), bool(m.right_contact)),
        float(m.contact_change_in),
        (bool(m.next_left_contact), bool(m.next_right_contact))
        if math.isfinite(m.contact_change_in)
        else None,
    )


def estimated_state_to_ros(r: EstimatedStateRecord) -> Any:
    """EstimatedStateRecord -> walkman_msgs/EstimatedState (frame odom)."""
    m = walkman_msgs().EstimatedState()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = frames.ODOM
    m.base_pose = pose_to_ros(r.base)
    m.base_twist = twist_to_ros(np.concatenate([r.v_base, r.omega_base]))
    m.com_position = point_to_ros(r.p_com)
    m.com_velocity = vector3_to_ros(r.v_com)
    m.left_sole_pose, m.right_sole_pose = pose_to_ros(r.soles[0]), pose_to_ros(r.soles[1])
    m.left_contact, m.right_contact = bool(r.contact[0]), bool(r.contact[1])
    return m


def estimated_state_from_ros(m: Any) -> EstimatedStateRecord:
    """walkman_msgs/EstimatedState -> EstimatedStateRecord."""
    tw = twist_from_ros(m.base_twist)
    return EstimatedStateRecord(
        stamp_to_seconds(m.header.stamp),
        pose_from_ros(m.base_pose),
        tw[:3],
        tw[3:],
        xyz_from_ros(m.com_position),
        xyz_from_ros(m.com_velocity),
        (pose_from_ros(m.left_sole_pose), pose_from_ros(m.right_sole_pose)),
        (bool(m.left_contact), bool(m.right_contact)),
    )


def diagnostics_to_ros(r: WbcDiagnosticsRecord) -> Any:
    """WbcDiagnosticsRecord -> walkman_msgs/WbcDiagnostics."""
    m = walkman_msgs().WbcDiagnostics()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = frames.ODOM
    m.status, m.message = int(r.status), r.message
    m.dynamics_time, m.assembly_time, m.solve_time = r.dynamics_time, r.assembly_time, r.solve_time
    m.qp_iterations = int(r.qp_iterations)
    m.task_names, m.task_errors = list(r.task_names), float_sequence(r.task_errors)
    m.com_position, m.com_desired = point_to_ros(r.com_position), point_to_ros(r.com_desired)
    m.cop_left, m.cop_right = point_to_ros(r.cop_left), point_to_ros(r.cop_right)
    m.cop_left_desired = point_to_ros(r.cop_left_desired)
    m.cop_right_desired = point_to_ros(r.cop_right_desired)
    m.zmp_measured, m.zmp_desired = point_to_ros(r.zmp_measured), point_to_ros(r.zmp_desired)
    m.wrench_left, m.wrench_right = wrench6_to_ros(r.wrench_left), wrench6_to_ros(r.wrench_right)
    m.left_contact, m.right_contact = bool(r.contact[0]), bool(r.contact[1])
    return m


def diagnostics_from_ros(m: Any) -> WbcDiagnosticsRecord:
    """walkman_msgs/WbcDiagnostics -> WbcDiagnosticsRecord."""
    return WbcDiagnosticsRecord(
        stamp_to_seconds(m.header.stamp),
        m.status,
        m.message,
        m.dynamics_time,
        m.assembly_time,
        m.solve_time,
        m.qp_iterations,
        tuple(m.task_names),
        float_array(m.task_errors),
        xyz_from_ros(m.com_position),
        xyz_from_ros(m.com_desired),
        xyz_from_ros(m.cop_left),
        xyz_from_ros(m.cop_right),
        xyz_from_ros(m.cop_left_desired),
        xyz_from_ros(m.cop_right_desired),
        xyz_from_ros(m.zmp_measured),
        xyz_from_ros(m.zmp_desired),
        wrench6_from_ros(m.wrench_left),
        wrench6_from_ros(m.wrench_right),
        (bool(m.left_contact), bool(m.right_contact)),
    )
