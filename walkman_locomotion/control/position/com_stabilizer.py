"""CoM stabilizer for position-controlled joints (thesis §5.1, Eq. (5.1)).

The joint servos track the planner's joint positions q_d stiffly, but gravity sag, compliance and
foot tilting leave the centre of mass C off its desired position C_d. The stabilizer revises the
joint command through the CoM Jacobian of the support chain(s) with the stance sole(s) fixed:

    dC* = k (C_d - C) / dT,    q_rev = q_d + dT J_com^+ dC* = q_d + k J_com^+ (C_d - C)   (5.1)

C is measured from the robot's own sensors only: encoders for the joints and the IMU for the
pelvis orientation. C is expressed relative to the stance anchor (the stance sole origin, or the
mean of both in double support) in world-aligned axes, so it needs no global position.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.model.robot_model import WORLD_ALIGNED, RobotModel
from walkman_msgs_py import frames
from walkman_msgs_py.frames import quat_xyzw_to_matrix
from walkman_msgs_py.records import JointCommandRecord, SensorReadings
from walkman_msgs_py.validation import reorder

Stance = tuple[bool, bool]
DOUBLE_SUPPORT: Stance = (True, True)


@dataclass(frozen=True)
class ComStabilizerConfig:
    """Gains of the CoM stabilizer and of the position-controlled joints.

    Attributes:
        k: feedback coefficient k of Eq. (5.1) [-] (fraction of the CoM error corrected).
        damping: damping lambda of the pseudo-inverse J^T (J J^T + lambda^2 I)^-1 [m].
        max_correction: bound on |q_rev - q_d| per joint [rad].
        keep_pelvis_orientation: constrain the correction to pelvis translation (pelvis upright).
        kp: joint position stiffness of the servos [N m/rad].
        kd: joint damping of the servos [N m s/rad].
    """

    k: float = 1.0  # [-]
    damping: float = 1e-3  # [m]
    max_correction: float = 0.2  # [rad]
    keep_pelvis_orientation: bool = True
    kp: float = 3000.0  # [N m/rad]
    kd: float = 200.0  # [N m s/rad]

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field and the expected range)."""
        for name in ("k", "damping", "max_correction", "kp", "kd"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0):
                raise ConfigError(f"{name} = {value}, expected a finite number >= 0")


def _stance_check(stance: Stance) -> None:
    if len(stance) != 2 or not any(stance):
        raise ConfigError(f"stance = {stance}, expected (left, right) with at least one True")


class ComStabilizer:
    """Revises desired joint positions to track a desired CoM, Eq. (5.1).

    With v = [v_base; qdot] the velocity of the floating-base model, the CoM Jacobian "with the
    base fixed at the stance foot" is the CoM Jacobian restricted to the motions that keep the
    stance soles still (J_c v = 0) and, optionally, the pelvis orientation (J_w v = 0). With Z an
    orthonormal basis of that null space over the base and support-leg columns,

        J_com,c = J_com Z,    dq = k [Z J_com,c^+ (C_d - C)]_joints,    q_rev = q_d + dq.

    Attributes:
        config: the gains.
        robot: the model wrapper (its data is overwritten by every call).
        names: joint names in model order (the order of q_d and of the command).
    """

    config: ComStabilizerConfig
    robot: RobotModel
    names: tuple[str, ...]

    def __init__(self, config: ComStabilizerConfig, robot: RobotModel) -> None:
        """Find the soles, the support-leg joints and the IMU offset in the model."""
        model = robot.model
        soles = tuple(robot.frame_id(f) for f in frames.SOLES)
        # Velocity columns of each leg: the joints supporting the sole frame (without the base).
        legs = []
        for sole in soles:
            chain = model.supports[model.frames[sole].parentJoint].tolist()
            legs.append(np.array([model.joints[j].idx_v for j in chain[2:]], dtype=int))
        base = model.frames[robot.frame_id(frames.BASE)]
        imu = model.frames[robot.frame_id(frames.IMU)]
        R_base_imu = (base.placement.inverse() * imu.placement).rotation  # noqa: N806
        self._soles, self._legs, self._R_base_imu = soles, tuple(legs), R_base_imu
        self._index: np.ndarray | None = None
        self._received: tuple[str, ...] = ()
        self.config, self.robot, self.names = config, robot, robot.joint_names

    # -- kinematics -------------------------------------------------------------------------------

    def configuration(
        self,
        q_joints: np.ndarray,
        R_world_base: np.ndarray,  # noqa: N803
    ) -> np.ndarray:
        """Pinocchio configuration (nq,) with the base at the origin and the given orientation."""
        quat = pin.Quaternion(R_world_base)
        quat.normalize()
        return np.concatenate((np.zeros(3), np.array(quat.coeffs()), q_joints))

    def com(self, q: np.ndarray, stance: Stance = DOUBLE_SUPPORT) -> np.ndarray:
        """C: CoM relative to the stance anchor, world-aligned axes [m], (3,).

        Args:
            q: configuration (nq,) (only the base orientation and the joints matter).
            stance: (left, right) soles on the ground; the anchor is their mean position.
        """
        _stance_check(stance)
        model, data = self.robot.model, self.robot.data
        p_com = pin.centerOfMass(model, data, q)  # also runs the forward kinematics
        pin.updateFramePlacements(model, data)
        anchor = np.mean([data.oMf[f].translation for f in self._stance_soles(stance)], axis=0)
        result: np.ndarray = p_com - anchor
        return result

    def _stance_soles(self, stance: Stance) -> list[int]:
        return [f for f, s in zip(self._soles, stance, strict=True) if s]

    def _columns(self, stance: Stance) -> np.ndarray:
        """Velocity indices of the base and the support legs."""
        legs = [leg for leg, s in zip(self._legs, stance, strict=True) if s]
        return np.concatenate([np.arange(6), *legs])

    def displacement(
        self, q: np.ndarray, error: np.ndarray, stance: Stance = DOUBLE_SUPPORT
    ) -> np.ndarray:
        """Generalized displacement dv = k Z (J_com Z)^+ error of Eq. (5.1), damped, (nv,).

        dv moves the CoM by k * error to first order while the stance soles (and, if configured,
        the pelvis orientation) stay still; only the base and support-leg entries are non-zero.

        Args:
            q: configuration (nq,) at which the Jacobians are evaluated.
            error: C_d - C [m], (3,).
            stance: (left, right) soles on the ground.
        """
        _stance_check(stance)
        model, data = self.robot.model, self.robot.data
        J_com = pin.jacobianCenterOfMass(model, data, q)  # noqa: N806 (runs the joint Jacobians)
        pin.updateFramePlacements(model, data)
        cols = self._columns(stance)
        soles = self._stance_soles(stance)
        rows = [pin.getFrameJacobian(model, data, f, WORLD_ALIGNED) for f in soles]
        if self.config.keep_pelvis_orientation:
            rows.append(np.eye(3, model.nv, 3))  # base angular velocity (base_link axes) = 0
        J_c = np.vstack(rows)[:, cols]  # noqa: N806
        _, sv, Vt = np.linalg.svd(J_c)  # noqa: N806
        rank = int(np.sum(sv > 1e-9 * max(sv[0], 1.0)))
        Z = Vt[rank:].T  # noqa: N806 (orthonormal basis of the motions keeping the contacts)
        J = J_com[:, cols] @ Z  # noqa: N806 (3, r): the CoM Jacobian with the stance fixed
        lam2 = self.config.damping**2
        dz = J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(3), self.config.k * np.asarray(error))
        dv = np.zeros(model.nv)
        dv[cols] = Z @ dz
        return dv

    def correction(
        self, q: np.ndarray, error: np.ndarray, stance: Stance = DOUBLE_SUPPORT
    ) -> np.ndarray:
        """Joint revision k J_com^+ (C_d - C) of Eq. (5.1): `displacement` joints, bounded (nj,)."""
        dq = self.displacement(q, error, stance)[6:]
        result: np.ndarray = np.clip(dq, -self.config.max_correction, self.config.max_correction)
        return result

    def solve_posture(
        self,
        q_joints: np.ndarray,
        C_d: np.ndarray,  # noqa: N803
        stance: Stance = DOUBLE_SUPPORT,
        iterations: int = 50,
        tol: float = 1e-18,
    ) -> np.ndarray:
        """Inverse kinematics for q_d: joints putting C at C_d with the stance soles kept in place.

        The planner-side IK that Eq. (5.1) revises: Gauss-Newton on the stacked residuals [sole
        pose errors (log6, LOCAL); pelvis orientation (if kept); C_d - C] over the base and
        support-leg columns, from `q_joints` with the pelvis upright (the kinematic model only).

        Args:
            q_joints: initial joint positions, model order, (nj,) [rad].
            C_d: desired CoM relative to the stance anchor, world-aligned axes [m], (3,).
            stance: (left, right) soles on the ground (kept at their initial placements).
            iterations: maximum Gauss-Newton iterations.
            tol: stop when the squared residual norm falls below this.

        Returns:
            q_d (nj,) [rad]; the non-support joints keep their initial values.
        """
        _stance_check(stance)
        model, data = self.robot.model, self.robot.data
        q = self.configuration(np.asarray(q_joints, dtype=float), np.eye(3))
        pin.framesForwardKinematics(model, data, q)
        soles, cols = self._stance_soles(stance), self._columns(stance)
        targets = [data.oMf[f].copy() for f in soles]
        anchor = np.mean([t.translation for t in targets], axis=0)
        for _ in range(iterations):
            J_com = pin.jacobianCenterOfMass(model, data, q)  # noqa: N806
            pin.updateFramePlacements(model, data)
            pairs = zip(soles, targets, strict=True)
            res = [pin.log6(data.oMf[f].actInv(t)).vector for f, t in pairs]
            jac = [pin.getFrameJacobian(model, data, f, pin.LOCAL) for f in soles]
            if self.config.keep_pelvis_orientation:
                res.append(pin.log3(pin.Quaternion(q[3:7]).toRotationMatrix().T))
                jac.append(np.eye(3, model.nv, 3))
            res.append(np.asarray(C_d, dtype=float) - (data.com[0] - anchor))
            jac.append(J_com)
            r = np.concatenate(res)
            if r @ r < tol:
                break
            dv = np.zeros(model.nv)
            dv[cols] = np.linalg.lstsq(np.vstack(jac)[:, cols], r, rcond=None)[0]
            q = pin.integrate(model, q, dv)
        return q[7:].copy()

    # -- one tick ---------------------------------------------------------------------------------

    def measured_configuration(self, readings: SensorReadings) -> np.ndarray:
        """Configuration (nq,) from encoders + IMU, base at the origin (joints in model order)."""
        joints = readings.joints
        if joints.names != self._received:
            self._index, self._received = reorder(joints.names, self.names), joints.names
        R_world_imu = quat_xyzw_to_matrix(readings.imu.quat_world_imu)  # noqa: N806
        return self.configuration(joints.q[self._index], R_world_imu @ self._R_base_imu.T)

    def step(
        self,
        readings: SensorReadings,
        q_d: np.ndarray,
        C_d: np.ndarray,  # noqa: N803 (thesis symbol)
        stance: Stance = DOUBLE_SUPPORT,
    ) -> JointCommandRecord:
        """Position command q_rev of Eq. (5.1) answering the readings' stamp.

        Args:
            readings: encoders and IMU of this tick.
            q_d: desired joint positions from the planner's inverse kinematics, model order, (nj,).
            C_d: desired CoM relative to the stance anchor, world-aligned axes [m], (3,).
            stance: (left, right) soles on the ground.

        Returns:
            The command in model order: q_ref = q_rev, v_ref = 0, tau_ref = 0, high kp and kd.
        """
        q = self.measured_configuration(readings)
        error = np.asarray(C_d, dtype=float) - self.com(q, stance)
        q_rev = np.asarray(q_d, dtype=float) + self.correction(q, error, stance)
        n, cfg = self.robot.nj, self.config
        zeros = np.zeros(n)
        return JointCommandRecord(
            readings.t,
            self.names,
            q_rev,
            zeros,
            zeros.copy(),
            np.full(n, cfg.kp),
            np.full(n, cfg.kd),
        )


__all__ = ["DOUBLE_SUPPORT", "ComStabilizer", "ComStabilizerConfig", "Stance"]
