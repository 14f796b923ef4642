"""Plain numpy records every layer shares: what a robot measures and what it is commanded.

This module imports numpy only, so algorithms (no rclpy) and nodes speak the same types.
Conventions (see `frames.py`): SI units, quaternions xyzw, times in float seconds.
Records are frozen; arrays inside are not copied on construction, treat them as read-only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

LEFT = 0
RIGHT = 1
SIDES = (LEFT, RIGHT)
SIDE_NAMES = ("left", "right")


def _zeros(n: int) -> np.ndarray:
    return np.zeros(n)


def _identity_quat() -> np.ndarray:
    return np.array([0.0, 0.0, 0.0, 1.0])


@dataclass(frozen=True)
class JointStateRecord:
    """Joint encoders (sensor_msgs/JointState).

    Attributes:
        t: stamp [s].
        names: joint names, in the order of the arrays.
        q: positions [rad], (n,).
        v: velocities [rad/s], (n,).
        tau: measured joint torques [N m], (n,) (the applied motor torque in simulation).
    """

    t: float
    names: tuple[str, ...]
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray


@dataclass(frozen=True)
class ImuRecord:
    """The pelvis IMU (sensor_msgs/Imu), frame `imu_link`.

    Attributes:
        t: stamp [s].
        quat_world_imu: orientation of imu_link in a gravity-aligned frame, xyzw, (4,).
        omega_imu: angular velocity in imu_link [rad/s], (3,).
        accel_imu: specific force in imu_link [m/s^2], (3,) (+9.81 on z at rest, upright).
    """

    t: float
    quat_world_imu: np.ndarray = field(default_factory=_identity_quat)
    omega_imu: np.ndarray = field(default_factory=lambda: _zeros(3))
    accel_imu: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 9.81]))


@dataclass(frozen=True)
class WrenchRecord:
    """A foot force/torque sensor (geometry_msgs/WrenchStamped).

    Convention: the wrench the ground exerts on the foot, expressed in the sensor frame and taken at
    the sensor origin (`l_foot_ft` / `r_foot_ft`); standing, force z > 0.

    Attributes:
        t: stamp [s].
        frame_id: sensor frame.
        force: [N], (3,).
        torque: [N m], (3,).
    """

    t: float
    frame_id: str
    force: np.ndarray = field(default_factory=lambda: _zeros(3))
    torque: np.ndarray = field(default_factory=lambda: _zeros(3))


@dataclass(frozen=True)
class GroundTruthRecord:
    """Simulator ground truth of the pelvis (nav_msgs/Odometry on /ground_truth/odom, sim only).

    Attributes:
        t: stamp [s].
        p_world_base: position of base_link in `world` [m], (3,).
        quat_world_base: orientation, xyzw, (4,).
        v_base: linear velocity in base_link [m/s], (3,) (ROS Odometry convention: child frame).
        omega_base: angular velocity in base_link [rad/s], (3,).
    """

    t: float
    p_world_base: np.ndarray
    quat_world_base: np.ndarray
    v_base: np.ndarray
    omega_base: np.ndarray


@dataclass(frozen=True)
class SensorReadings:
    """Everything a robot (or the simulator standing in for it) gives a controller at one tick."""

    t: float
    joints: JointStateRecord
    imu: ImuRecord
    ft_left: WrenchRecord
    ft_right: WrenchRecord
    ground_truth: GroundTruthRecord | None = None


@dataclass(frozen=True)
class JointCommandRecord:
    """Joint-level command (walkman_msgs/JointCommand), thesis App. A.

    tau = tau_ref + kp (q_ref - q) + kd (v_ref - v), clipped to the torque limit by the driver.

    Attributes:
        t: stamp of the state this command answers [s].
        names: joint names.
        q_ref: [rad], (n,).  v_ref: [rad/s], (n,).  tau_ref: [N m], (n,).
        kp: [N m/rad], (n,).  kd: [N m s/rad], (n,).
    """

    t: float
    names: tuple[str, ...]
    q_ref: np.ndarray
    v_ref: np.ndarray
    tau_ref: np.ndarray
    kp: np.ndarray
    kd: np.ndarray

    @staticmethod
    def damping(t: float, names: tuple[str, ...], kd: float) -> JointCommandRecord:
        """The safe command: zero torque feed-forward, no stiffness, pure joint damping."""
        n = len(names)
        return JointCommandRecord(
            t, names, _zeros(n), _zeros(n), _zeros(n), _zeros(n), np.full(n, kd)
        )


@dataclass(frozen=True)
class Pose:
    """A rigid pose: position [m] (3,) and orientation xyzw (4,)."""

    position: np.ndarray = field(default_factory=lambda: _zeros(3))
    quat: np.ndarray = field(default_factory=_identity_quat)


@dataclass(frozen=True)
class FootTarget:
    """Desired sole pose, spatial velocity and acceleration in odom.

    Velocity and acceleration (6,): linear (3,) then angular (3,).
    """

    pose: Pose = field(default_factory=Pose)
    velocity: np.ndarray = field(default_factory=lambda: _zeros(6))
    acceleration: np.ndarray = field(default_factory=lambda: _zeros(6))


@dataclass(frozen=True)
class LocomotionReferenceRecord:
    """What the planners ask of the whole-body controller, in odom (LocomotionReference).

    Attributes:
        t: stamp [s].
        p_com, v_com, a_com: CoM position [m], velocity [m/s], acceleration [m/s^2], (3,) each.
        p_zmp: desired ZMP [m], (3,).
        quat_base: desired pelvis orientation, xyzw, (4,).
        feet: (left, right) FootTarget.
        contact: (left, right) contact flags of the schedule.
        contact_change_in: time from t until the flags become `next_contact` [s]; inf: no change
            planned.
        next_contact: (left, right) flags of the next contact phase (None: = `contact`).
    """

    t: float
    p_com: np.ndarray
    v_com: np.ndarray
    a_com: np.ndarray
    p_zmp: np.ndarray
    quat_base: np.ndarray
    feet: tuple[FootTarget, FootTarget]
    contact: tuple[bool, bool]
    contact_change_in: float = math.inf
    next_contact: tuple[bool, bool] | None = None

    @property
    def upcoming_contact(self) -> tuple[bool, bool]:
        """The flags of the next phase (`contact` when none is planned)."""
        return self.contact if self.next_contact is None else self.next_contact


@dataclass(frozen=True)
class EstimatedStateRecord:
    """Floating-base and centroidal estimate in odom, no ground truth (EstimatedState).

    Attributes:
        t: stamp [s].
        base: base_link pose.  v_base: linear velocity in odom (3,).
        omega_base: angular velocity in odom (3,).
        p_com: [m] (3,).  v_com: [m/s] (3,).
        soles: (left, right) sole poses.
        contact: (left, right) contact flags from the F/T sensors.
    """

    t: float
    base: Pose
    v_base: np.ndarray
    omega_base: np.ndarray
    p_com: np.ndarray
    v_com: np.ndarray
    soles: tuple[Pose, Pose]
    contact: tuple[bool, bool]


@dataclass(frozen=True)
class FootstepRecord:
    """One planned step (walkman_msgs/Footstep). Durations of 0 mean "planner default"."""

    side: int
    pose: Pose
    swing_height: float = 0.0  # [m]
    swing_duration: float = 0.0  # [s]
    transfer_duration: float = 0.0  # [s]


@dataclass(frozen=True)
class FootstepPlanRecord:
    """A footstep plan in `frame_id` ('odom', 'l_sole' or 'r_sole'); t = 0 means start now."""

    t: float
    frame_id: str
    steps: tuple[FootstepRecord, ...]


STARTED = 0
COMPLETED = 1
REJECTED = 2
ADJUSTED = 3


@dataclass(frozen=True)
class FootstepStatusRecord:
    """A footstep event (walkman_msgs/FootstepStatus): STARTED, COMPLETED, REJECTED or ADJUSTED.

    ADJUSTED: a correction was merged; `commanded` is the pose adopted, `reason` by how much.
    """

    t: float
    status: int
    step_index: int
    side: int
    commanded: Pose
    measured: Pose = field(default_factory=Pose)
    reason: str = ""


@dataclass(frozen=True)
class FootstepCorrectionRecord:
    """A correction of one step of the active plan (walkman_msgs/FootstepCorrection), odom.

    Attributes:
        t: when it was computed [s].
        plan_t: stamp of the active plan `step_index` counts in (its start time) [s].
        step_index: index of the step in that plan.
        side: LEFT / RIGHT, the foot of that step.
        pose: the corrected touch-down sole pose (odom).
        duration_change: added to the step's swing duration [s] (0: timing kept).
        reason: why (e.g. the replanning event).
    """

    t: float
    plan_t: float
    step_index: int
    side: int
    pose: Pose
    duration_change: float = 0.0  # [s]
    reason: str = ""


@dataclass(frozen=True)
class VelocityCommandRecord:
    """A velocity command (geometry_msgs/Twist on /cmd_vel), base frame.

    vx, vy [m/s], wz [rad/s].
    """

    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0


OK = 0
QP_FAILED = 1
NO_REFERENCE = 2
INPUT_REJECTED = 3


@dataclass(frozen=True)
class WbcDiagnosticsRecord:
    """Whole-body controller diagnostics (walkman_msgs/WbcDiagnostics); points in odom, (3,)."""

    t: float
    status: int = OK
    message: str = ""
    dynamics_time: float = 0.0  # [s]
    assembly_time: float = 0.0  # [s]
    solve_time: float = 0.0  # [s]
    qp_iterations: int = 0
    task_names: tuple[str, ...] = ()
    task_errors: np.ndarray = field(default_factory=lambda: _zeros(0))
    com_position: np.ndarray = field(default_factory=lambda: _zeros(3))
    com_desired: np.ndarray = field(default_factory=lambda: _zeros(3))
    cop_left: np.ndarray = field(default_factory=lambda: _zeros(3))
    cop_right: np.ndarray = field(default_factory=lambda: _zeros(3))
    cop_left_desired: np.ndarray = field(default_factory=lambda: _zeros(3))  # of the QP's wrench
    cop_right_desired: np.ndarray = field(default_factory=lambda: _zeros(3))
    zmp_measured: np.ndarray = field(default_factory=lambda: _zeros(3))
    zmp_desired: np.ndarray = field(default_factory=lambda: _zeros(3))
    wrench_left: np.ndarray = field(default_factory=lambda: _zeros(6))  # force (3) then torque (3)
    wrench_right: np.ndarray = field(default_factory=lambda: _zeros(6))
    contact: tuple[bool, bool] = (False, False)
