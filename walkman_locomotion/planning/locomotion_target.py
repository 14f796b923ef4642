"""What the walking pattern generator hands the whole-body controller each tick; footstep events."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from walkman_locomotion.planning.footsteps.contact_schedule import FootPose, Support
from walkman_locomotion.planning.footsteps.swing import FootTrajectoryPoint
from walkman_locomotion.planning.lipm.replanning import CoMReference
from walkman_msgs_py.records import FootTarget, LocomotionReferenceRecord, Pose


@dataclass(frozen=True)
class FootstepEvent:
    """A footstep STARTED (lift-off) or COMPLETED (touch-down), walkman_msgs_py.records codes.

    Attributes:
        t: event time [s].
        status: STARTED or COMPLETED.
        step_id: running id of the step.
        plan_index: index in the explicit footstep plan, -1 for steps generated from /cmd_vel.
        side: LEFT or RIGHT.
        commanded: the planned touch-down pose.
    """

    t: float
    status: int
    step_id: int
    plan_index: int
    side: int
    commanded: FootPose


@dataclass(frozen=True)
class LocomotionTarget:
    """Everything the whole-body controller tracks at t, in the plan's frame (odom).

    Attributes:
        t: [s].
        com_position, com_velocity, com_acceleration: (3,) [m], [m/s], [m/s^2].
        zmp: (3,) [m] (z: the ground height).
        feet: (left, right) sole trajectory points.
        contact: (left, right) scheduled contact flags.
        phase_end: when the current contact phase ends [s] (inf: the final stance).
        next_contact: (left, right) flags of the phase after it.
        base_yaw: desired pelvis yaw [rad] (the mean sole yaw).
        support: the current Support phase.
        events: footstep events since the previous call.
        com: the horizontal reference with its MPC plan and status.
    """

    t: float
    com_position: np.ndarray
    com_velocity: np.ndarray
    com_acceleration: np.ndarray
    zmp: np.ndarray
    feet: tuple[FootTrajectoryPoint, FootTrajectoryPoint]
    contact: tuple[bool, bool]
    base_yaw: float
    support: Support
    events: tuple[FootstepEvent, ...]
    com: CoMReference
    phase_end: float = np.inf
    next_contact: tuple[bool, bool] = (True, True)

    def to_record(self) -> LocomotionReferenceRecord:
        """The shared walkman_msgs_py record (quaternions xyzw from the yaws)."""

        def quat(yaw: float) -> np.ndarray:
            return np.array([0.0, 0.0, np.sin(yaw / 2.0), np.cos(yaw / 2.0)])

        feet = tuple(
            FootTarget(
                Pose(f.position, quat(f.yaw)),
                np.array([*f.velocity, 0.0, 0.0, f.yaw_rate]),
                np.array([*f.acceleration, 0.0, 0.0, f.yaw_acceleration]),
            )
            for f in self.feet
        )
        return LocomotionReferenceRecord(
            self.t,
            self.com_position,
            self.com_velocity,
            self.com_acceleration,
            self.zmp,
            quat(self.base_yaw),
            (feet[0], feet[1]),
            self.contact,
            self.phase_end - self.t,
            self.next_contact if np.isfinite(self.phase_end) else None,
        )


__all__ = ["FootstepEvent", "LocomotionTarget"]
