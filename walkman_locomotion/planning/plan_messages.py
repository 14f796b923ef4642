"""Planner records <-> the shared walkman_msgs_py records: footsteps, plans, sole poses, statuses.

The planners speak `Footstep` (position, yaw, durations) and `FootPose` (position, yaw); the wire
speaks `FootstepRecord` / `FootstepPlanRecord` (pose with an xyzw quaternion, durations where 0
means "planner default") and `EstimatedStateRecord` sole poses. Frames (walkman_msgs/FootstepPlan):

- `odom`: absolute, the estimator's frame where the planners work;
- `l_sole` / `r_sole`: relative to that sole where the plan is received, in its ground-projected
  frame: p_odom = p_sole + Rz(ψ_sole) p_rel, ψ_odom = ψ_sole + ψ_rel (a sole tilted by a degree
  does not lift a step 1 m ahead by 1.7 cm; footholds are planar poses, §3.2.1).

Yaw of a quaternion is the heading of its x axis, ψ = atan2(2(wz + xy), w² + x² - y² - z²),
which needs no normalisation. No rclpy here: the nodes convert records to messages with
`walkman_msgs_py.conversions`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from walkman_locomotion.planning.footsteps.contact_schedule import FootPose
from walkman_locomotion.planning.footsteps.velocity import Footstep, FootstepConfig
from walkman_locomotion.planning.support_polygon import rotation_2d
from walkman_msgs_py import frames
from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.records import (
    LEFT,
    RIGHT,
    EstimatedStateRecord,
    FootstepPlanRecord,
    FootstepRecord,
    FootstepStatusRecord,
    Pose,
)

PLAN_FRAMES = (frames.ODOM, frames.LEFT_SOLE, frames.RIGHT_SOLE)


def yaw_from_quat(quat_xyzw: np.ndarray) -> float:
    """Heading ψ [rad] of the x axis of a quaternion xyzw (4,), any norm > 0."""
    x, y, z, w = (float(v) for v in quat_xyzw)
    return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)


def quat_from_yaw(yaw: float) -> np.ndarray:
    """Quaternion xyzw (4,) of a rotation by `yaw` [rad] about z."""
    return np.array([0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)])


def foot_pose_from_pose(pose: Pose) -> FootPose:
    """Planar sole pose (position (3,), yaw) of a Pose record."""
    return FootPose(np.asarray(pose.position, dtype=float).copy(), yaw_from_quat(pose.quat))


def pose_from_foot_pose(foot: FootPose) -> Pose:
    """Pose record (position, xyzw about z) of a planar sole pose."""
    return Pose(np.asarray(foot.position, dtype=float).copy(), quat_from_yaw(foot.yaw))


def soles_from_estimate(estimate: EstimatedStateRecord) -> tuple[FootPose, FootPose]:
    """(left, right) planar sole poses in odom of an estimated state."""
    return foot_pose_from_pose(estimate.soles[LEFT]), foot_pose_from_pose(estimate.soles[RIGHT])


def footstep_from_record(
    step: FootstepRecord, config: FootstepConfig, first_transfer: bool = False
) -> Footstep:
    """A planner Footstep from a wire step, defaults filled in where the wire says 0.

    Args:
        step: the received step (pose in the frame it came in).
        config: defaults for swing_height, swing_duration and transfer_duration.
        first_transfer: the step starts from standing: a 0 transfer becomes
            `config.first_transfer_duration` instead of `config.transfer_duration`.

    Returns:
        The Footstep; its values are not checked here (`validate_footsteps` does that).
    """
    transfer = config.first_transfer_duration if first_transfer else config.transfer_duration
    return Footstep(
        side=int(step.side),
        position=np.asarray(step.pose.position, dtype=float).copy(),
        yaw=yaw_from_quat(step.pose.quat),
        swing_height=float(step.swing_height) or config.swing_height,
        swing_duration=float(step.swing_duration) or config.swing_duration,
        transfer_duration=float(step.transfer_duration) or transfer,
    )


def footstep_to_record(step: Footstep) -> FootstepRecord:
    """The wire step of a planner Footstep (explicit durations, never 0)."""
    return FootstepRecord(
        side=int(step.side),
        pose=Pose(np.asarray(step.position, dtype=float).copy(), quat_from_yaw(step.yaw)),
        swing_height=float(step.swing_height),
        swing_duration=float(step.swing_duration),
        transfer_duration=float(step.transfer_duration),
    )


def plan_to_odom(plan: FootstepPlanRecord, soles: tuple[FootPose, FootPose]) -> FootstepPlanRecord:
    """Express a plan in odom; a sole-relative plan uses `soles` (odom) as they are now.

    Args:
        plan: the received plan, frame 'odom', 'l_sole' or 'r_sole'.
        soles: (left, right) current sole poses in odom.

    Returns:
        The same plan (stamp, steps, durations) with frame_id 'odom'.

    Raises:
        ContractError: an unknown frame_id.
    """
    if plan.frame_id == frames.ODOM:
        return plan
    if plan.frame_id not in PLAN_FRAMES:
        raise ContractError(
            f"footstep plan frame_id {plan.frame_id!r}, expected one of {PLAN_FRAMES}"
        )
    sole = soles[LEFT if plan.frame_id == frames.LEFT_SOLE else RIGHT]
    R = rotation_2d(sole.yaw)
    steps = []
    for s in plan.steps:
        p = np.asarray(s.pose.position, dtype=float)
        xy = sole.xy + R @ p[:2]
        yaw = sole.yaw + yaw_from_quat(s.pose.quat)
        position = np.array([xy[0], xy[1], sole.position[2] + p[2]])
        steps.append(
            FootstepRecord(
                s.side,
                Pose(position, quat_from_yaw(yaw)),
                s.swing_height,
                s.swing_duration,
                s.transfer_duration,
            )
        )
    return FootstepPlanRecord(plan.t, frames.ODOM, tuple(steps))


def steps_from_plan(
    plan: FootstepPlanRecord,
    soles: tuple[FootPose, FootPose],
    config: FootstepConfig,
    first_transfer: bool = False,
) -> list[Footstep]:
    """The planner Footsteps (odom, defaults filled) of a received plan.

    Args:
        plan: the received plan.
        soles: (left, right) current sole poses in odom, for sole-relative plans.
        config: duration and height defaults.
        first_transfer: the plan starts from standing (see `footstep_from_record`).

    Raises:
        ContractError: an unknown frame_id.
    """
    odom = plan_to_odom(plan, soles)
    return [
        footstep_from_record(s, config, first_transfer and i == 0) for i, s in enumerate(odom.steps)
    ]


def plan_record(t: float, steps: Sequence[Footstep]) -> FootstepPlanRecord:
    """The active plan on the wire: frame odom, stamp = plan start time t [s]."""
    return FootstepPlanRecord(float(t), frames.ODOM, tuple(footstep_to_record(s) for s in steps))


def status_record(
    t: float,
    status: int,
    index: int,
    step: Footstep,
    measured: FootPose | None = None,
    reason: str = "",
) -> FootstepStatusRecord:
    """A footstep event: STARTED / COMPLETED (with the measured touch-down) / REJECTED (reason)."""
    return FootstepStatusRecord(
        float(t),
        int(status),
        int(index),
        int(step.side),
        pose_from_foot_pose(step.pose),
        Pose() if measured is None else pose_from_foot_pose(measured),
        reason,
    )


__all__ = [
    "PLAN_FRAMES",
    "foot_pose_from_pose",
    "footstep_from_record",
    "footstep_to_record",
    "plan_record",
    "plan_to_odom",
    "pose_from_foot_pose",
    "quat_from_yaw",
    "soles_from_estimate",
    "status_record",
    "steps_from_plan",
    "yaw_from_quat",
]
