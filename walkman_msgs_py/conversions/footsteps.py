"""Footstep plans, status and corrections (walkman_msgs/FootstepPlan, -Status, -Correction)."""

from __future__ import annotations

from typing import Any

from walkman_msgs_py import frames
from walkman_msgs_py.conversions.common import walkman_msgs
from walkman_msgs_py.conversions.geometry import pose_from_ros, pose_to_ros
from walkman_msgs_py.records import (
    FootstepCorrectionRecord,
    FootstepPlanRecord,
    FootstepRecord,
    FootstepStatusRecord,
)
from walkman_msgs_py.time import seconds_to_stamp, stamp_to_seconds


def footstep_plan_to_ros(r: FootstepPlanRecord) -> Any:
    """FootstepPlanRecord -> walkman_msgs/FootstepPlan."""
    wm = walkman_msgs()
    m = wm.FootstepPlan()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = r.frame_id
    m.steps = [
        wm.Footstep(
            side=int(s.side),
            pose=pose_to_ros(s.pose),
            swing_height=float(s.swing_height),
            swing_duration=float(s.swing_duration),
            transfer_duration=float(s.transfer_duration),
        )
        for s in r.steps
    ]
    return m


def footstep_plan_from_ros(m: Any) -> FootstepPlanRecord:
    """walkman_msgs/FootstepPlan -> FootstepPlanRecord (no validation: the planner validates)."""
    steps = tuple(
        FootstepRecord(
            int(s.side),
            pose_from_ros(s.pose),
            s.swing_height,
            s.swing_duration,
            s.transfer_duration,
        )
        for s in m.steps
    )
    return FootstepPlanRecord(stamp_to_seconds(m.header.stamp), m.header.frame_id, steps)


def footstep_status_to_ros(r: FootstepStatusRecord) -> Any:
    """FootstepStatusRecord -> walkman_msgs/FootstepStatus."""
    m = walkman_msgs().FootstepStatus()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = frames.ODOM
    m.status, m.step_index, m.side = int(r.status), int(r.step_index), int(r.side)
    m.commanded_pose, m.measured_pose = pose_to_ros(r.commanded), pose_to_ros(r.measured)
    m.reason = r.reason
    return m


def footstep_status_from_ros(m: Any) -> FootstepStatusRecord:
    """walkman_msgs/FootstepStatus -> FootstepStatusRecord."""
    return FootstepStatusRecord(
        stamp_to_seconds(m.header.stamp),
        m.status,
        m.step_index,
        m.side,
        pose_from_ros(m.commanded_pose),
        pose_from_ros(m.measured_pose),
        m.reason,
    )


def footstep_correction_to_ros(r: FootstepCorrectionRecord) -> Any:
    """FootstepCorrectionRecord -> walkman_msgs/FootstepCorrection (frame odom)."""
    m = walkman_msgs().FootstepCorrection()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = frames.ODOM
    m.plan_stamp = seconds_to_stamp(r.plan_t)
    m.step_index, m.side = int(r.step_index), int(r.side)
    m.pose = pose_to_ros(r.pose)
    m.duration_change = float(r.duration_change)
    m.reason = r.reason
    return m


def footstep_correction_from_ros(m: Any) -> FootstepCorrectionRecord:
    """walkman_msgs/FootstepCorrection -> FootstepCorrectionRecord (the planner validates it)."""
    return FootstepCorrectionRecord(
        stamp_to_seconds(m.header.stamp),
        stamp_to_seconds(m.plan_stamp),
        m.step_index,
        m.side,
        pose_from_ros(m.pose),
        m.duration_change,
        m.reason,
    )
