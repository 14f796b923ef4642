"""The simplest controller that closes the loop: joint PD about a posture, gravity compensation.

It uses only encoders and the IMU.

The feed-forward solves the static balance of the floating base in double support,

    S^T tau + J_c^T lambda = g(q),        (floating-base rows: J_cb^T lambda = g_b)

for the minimum-norm contact wrenches lambda of both soles, then tau = g_j - J_cj^T lambda.
Base orientation comes from the IMU (gravity does not depend on the base position).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from walkman_locomotion.exceptions import ConfigError
from walkman_msgs_py.records import JointCommandRecord, SensorReadings
from walkman_msgs_py.validation import reorder


@dataclass(frozen=True)
class StandingConfig:
    """Gains of the standing controller."""

    kp: float = 600.0  # [N m/rad]
    kd: float = 20.0  # [N m s/rad]
    gravity_compensation: bool = True
    variant: str = "lower_body"
    foot_size: tuple[float, ...] = (0.32, 0.16)  # [m] length, width

    def __post_init__(self) -> None:
        """Reject negative gains."""
        if self.kp < 0 or self.kd < 0:
            raise ConfigError(f"kp={self.kp}, kd={self.kd}: gains must be >= 0")
        if len(self.foot_size) != 2 or min(self.foot_size) <= 0:
            raise ConfigError(f"foot_size={self.foot_size}: expected two positive lengths [m]")


class StandingController:
    """Joint PD to a fixed posture + double-support gravity compensation."""

    config: StandingConfig
    model: pin.Model
    names: tuple[str, ...]

    def __init__(
        self,
        config: StandingConfig,
        model: pin.Model,
        names: tuple[str, ...],
        q_posture: np.ndarray,
        imu_to_base: pin.SE3 | None = None,
    ) -> None:
        """Build from a free-flyer model, its joint names (model order), the posture (n,) [rad]."""
        data = model.createData()
        sole_ids = tuple(model.getFrameId(f) for f in ("l_sole", "r_sole"))
        rot_imu_base = np.eye(3) if imu_to_base is None else imu_to_base.rotation
        self.config, self.model, self.names = config, model, names
        self._data, self._soles, self._rot_imu_base = data, sole_ids, rot_imu_base
        self._q_posture = np.asarray(q_posture, dtype=float).copy()
        self._index: np.ndarray | None = None
        self._received: tuple[str, ...] = ()

    def gravity_torque(self, quat_world_base: np.ndarray, q_joints: np.ndarray) -> np.ndarray:
        """Joint torques [N m] (n,) that hold the robot statically on both soles."""
        q = np.concatenate([np.zeros(3), quat_world_base, q_joints])
        g = pin.computeGeneralizedGravity(self.model, self._data, q)
        pin.computeJointJacobians(self.model, self._data, q)
        pin.updateFramePlacements(self.model, self._data)
        jac = np.vstack(
            [pin.getFrameJacobian(self.model, self._data, f, pin.LOCAL) for f in self._soles]
        )
        A = jac[:, :6].T  # noqa: N806 - (6, 12), full row rank with both soles
        try:  # minimum norm: lambda = A^T (A A^T)^-1 g_b, a 6x6 solve (cheaper than lstsq's SVD)
            lam = A.T @ np.linalg.solve(A @ A.T, g[:6])
        except np.linalg.LinAlgError:
            lam = np.linalg.lstsq(A, g[:6], rcond=None)[0]
        result: np.ndarray = g[6:] - jac[:, 6:].T @ lam
        return result

    def step(self, readings: SensorReadings) -> JointCommandRecord:
        """Command for one tick, answering the readings' stamp, joints in the message's order."""
        joints = readings.joints
        if joints.names != self._received:
            self._index, self._received = reorder(joints.names, self.names), joints.names
        q = joints.q[self._index]
        tau = np.zeros(len(self.names))
        if self.config.gravity_compensation:
            rot_world_imu = pin.Quaternion(
                *readings.imu.quat_world_imu[[3, 0, 1, 2]]
            ).toRotationMatrix()
            quat_base = pin.Quaternion(rot_world_imu @ self._rot_imu_base)
            quat_base.normalize()
            tau = self.gravity_torque(quat_base.coeffs(), q)
        n = len(self.names)
        return JointCommandRecord(
            readings.t,
            self.names,
            self._q_posture.copy(),
            np.zeros(n),
            tau,
            np.full(n, self.config.kp),
            np.full(n, self.config.kd),
        )
