"""Quasi-static Cartesian impedance in the pelvis frame and IPM walking (thesis §5.2, (5.2)-(5.3)).

Each leg is a 6-DoF chain from the pelvis to its sole. Its task X is the sole pose in the pelvis
frame ("local" tracking: the pelvis moves when a stance foot is pushed down). Per leg,

    F_d   = K_cp (X_d - X) - K_cd Xdot,      tau_d = J^T F_d                          (5.2)
    tau   = tau_d + tau_g + K_jp (q_d - q) - K_jd qdot                               (5.3)

with J the sole Jacobian w.r.t. the pelvis, q_d the numerical IK of X_d, and tau_g the static
gravity compensation of the floating base on the soles in contact (minimum-norm contact wrenches).
The joint PD of (5.3) is the simulator's / driver's joint law, so the command carries
q_ref = q_d, v_ref = 0, tau_ref = tau_d + tau_g, kp = K_jp, kd = K_jd.

`IpmGait` is the walking state machine of §5.2.2 (Fig. 5-5) that drives these targets: landing,
stretching, retracting, holding.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum

import numpy as np
import pinocchio as pin

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.model.robot_model import WORLD_ALIGNED, RobotModel
from walkman_msgs_py import frames
from walkman_msgs_py.frames import quat_xyzw_to_matrix
from walkman_msgs_py.records import LEFT, RIGHT, JointCommandRecord, SensorReadings
from walkman_msgs_py.validation import reorder

Vector6 = tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class ImpedanceConfig:
    """Gains of the Cartesian impedance (5.2) and of the joint PD (5.3).

    Attributes:
        k_cp: Cartesian stiffness, (x, y, z [N/m], roll, pitch, yaw [N m/rad]), pelvis axes.
        k_cd: Cartesian damping, (x, y, z [N s/m], roll, pitch, yaw [N m s/rad]).
        k_jp: joint stiffness K_jp [N m/rad].
        k_jd: joint damping K_jd [N m s/rad].
        gravity_compensation: add tau_g (static balance on the soles in contact).
        ik_iterations: Newton iterations of the leg IK for q_d per tick (warm-started).
    """

    k_cp: Vector6 = (3000.0, 3000.0, 3000.0, 300.0, 300.0, 300.0)
    k_cd: Vector6 = (300.0, 300.0, 300.0, 30.0, 30.0, 30.0)
    k_jp: float = 200.0  # [N m/rad]
    k_jd: float = 10.0  # [N m s/rad]
    gravity_compensation: bool = True
    ik_iterations: int = 5

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field and what is expected)."""
        for name in ("k_cp", "k_cd"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != (6,) or not np.all(np.isfinite(v)) or np.any(v < 0):
                raise ConfigError(f"{name} = {getattr(self, name)!r}, expected 6 numbers >= 0")
        for name in ("k_jp", "k_jd"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) >= 0):
                raise ConfigError(f"{name} = {getattr(self, name)}, expected >= 0")
        if self.ik_iterations < 1:
            raise ConfigError(f"ik_iterations = {self.ik_iterations}, expected >= 1")


def pelvis_shifted_targets(
    T_base_soles: Sequence[pin.SE3],
    T_base_newbase: pin.SE3,  # noqa: N803
) -> tuple[pin.SE3, ...]:
    """Sole targets that move the pelvis by `T_base_newbase` while the feet stay where they are.

    Args:
        T_base_soles: current sole poses in the pelvis frame.
        T_base_newbase: desired pelvis pose in the current pelvis frame (e.g. 3 cm up in z).

    Returns:
        T_newbase_sole for each sole: the X_d of Eq. (5.2).
    """
    inv = T_base_newbase.inverse()
    return tuple(inv * T for T in T_base_soles)


class CartesianImpedance:
    """Quasi-static Cartesian impedance of both feet + joint PD, Eqs. (5.2)-(5.3).

    Attributes:
        config: the gains.
        robot: the model (its data is overwritten by every call).
        names: joint names in model order (the command's order).
        legs: (left, right) joint velocity indices (nv) of each leg chain.
    """

    config: ImpedanceConfig
    robot: RobotModel
    names: tuple[str, ...]
    legs: tuple[np.ndarray, np.ndarray]

    def __init__(self, config: ImpedanceConfig, robot: RobotModel) -> None:
        """Find the soles, the leg chains and the IMU offset in the model."""
        model = robot.model
        soles = tuple(robot.frame_id(f) for f in frames.SOLES)
        chains = [model.supports[model.frames[f].parentJoint][2:] for f in soles]  # minus base
        left, right = (np.array([model.joints[j].idx_v for j in c]) for c in chains)
        base = model.frames[robot.frame_id(frames.BASE)]
        imu = model.frames[robot.frame_id(frames.IMU)]
        self._soles, self._R_base_imu = soles, (base.placement.inverse() * imu.placement).rotation
        self._q_d: np.ndarray | None = None
        self._index: np.ndarray | None = None
        self._received: tuple[str, ...] = ()
        self.config, self.robot, self.names = config, robot, robot.joint_names
        self.legs = (left, right)

    def sole_poses(self, q_joints: np.ndarray) -> tuple[pin.SE3, pin.SE3]:
        """X: T_base_sole of both soles for joint positions (nj,) [rad] (model order)."""
        model, data = self.robot.model, self.robot.data
        pin.framesForwardKinematics(model, data, self._local(q_joints))
        return data.oMf[self._soles[0]].copy(), data.oMf[self._soles[1]].copy()

    def _local(self, q_joints: np.ndarray) -> np.ndarray:
        """Configuration with the pelvis at the identity: world quantities = pelvis quantities."""
        return np.concatenate((np.zeros(6), [1.0], q_joints))

    def inverse_kinematics(
        self, targets: Sequence[pin.SE3 | None], q_joints: np.ndarray, iterations: int
    ) -> np.ndarray:
        """q_d: Newton steps on each leg towards its T_base_sole target (None: leg unchanged)."""
        model, data = self.robot.model, self.robot.data
        q = np.array(q_joints, dtype=float)
        for _ in range(iterations):
            pin.computeJointJacobians(model, data, self._local(q))
            pin.updateFramePlacements(model, data)
            for sole, leg, target in zip(self._soles, self.legs, targets, strict=True):
                if target is not None:
                    err = pin.log6(data.oMf[sole].actInv(target)).vector
                    J = pin.getFrameJacobian(model, data, sole, pin.LOCAL)[:, leg]  # noqa: N806
                    # Damped least squares: Newton away from singularities, bounded near them.
                    q[leg - 6] += J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(6), err)
        return q

    def gravity_torque(
        self,
        R_world_base: np.ndarray,
        q_joints: np.ndarray,
        contact: tuple[bool, bool],  # noqa: N803
    ) -> np.ndarray:
        """tau_g (nj,) [N m]: S^T tau + J_c^T lambda = g(q), min-norm lambda on the contacts."""
        model, data = self.robot.model, self.robot.data
        quat = pin.Quaternion(R_world_base)
        quat.normalize()
        q = np.concatenate((np.zeros(3), np.array(quat.coeffs()), q_joints))
        g = pin.computeGeneralizedGravity(model, data, q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        soles = [f for f, c in zip(self._soles, contact, strict=True) if c]
        if not soles:
            result: np.ndarray = g[6:].copy()
            return result
        J_c = np.vstack([pin.getFrameJacobian(model, data, f, pin.LOCAL) for f in soles])  # noqa
        lam = np.linalg.lstsq(J_c[:, :6].T, g[:6], rcond=None)[0]
        result = g[6:] - J_c[:, 6:].T @ lam
        return result

    def step(
        self,
        readings: SensorReadings,
        targets: Sequence[pin.SE3 | None],
        contact: tuple[bool, bool] = (True, True),
    ) -> JointCommandRecord:
        """Command of Eqs. (5.2)-(5.3) answering the readings' stamp.

        Args:
            readings: encoders and IMU of this tick.
            targets: (left, right) desired T_base_sole (X_d); None leaves that leg to the joint PD
                at its last q_d with gravity compensation only.
            contact: (left, right) soles on the ground, for the gravity compensation.

        Returns:
            q_ref = q_d (IK of X_d), v_ref = 0, tau_ref = tau_d + tau_g, kp = K_jp, kd = K_jd.
        """
        cfg, model, data = self.config, self.robot.model, self.robot.data
        joints = readings.joints
        if joints.names != self._received:
            self._index, self._received = reorder(joints.names, self.names), joints.names
        q, v = joints.q[self._index], joints.v[self._index]
        q_d = self.inverse_kinematics(
            targets, q if self._q_d is None else self._q_d, cfg.ik_iterations
        )
        pin.computeJointJacobians(model, data, self._local(q))
        pin.updateFramePlacements(model, data)
        tau = np.zeros(self.robot.nj)
        K_p, K_d = np.asarray(cfg.k_cp), np.asarray(cfg.k_cd)  # noqa: N806
        for sole, leg, target in zip(self._soles, self.legs, targets, strict=True):
            if target is None:
                continue
            X = data.oMf[sole]  # noqa: N806
            J = pin.getFrameJacobian(model, data, sole, WORLD_ALIGNED)[:, leg]  # noqa: N806
            error = np.concatenate(
                (target.translation - X.translation, pin.log3(target.rotation @ X.rotation.T))
            )
            F_d = K_p * error - K_d * (J @ v[leg - 6])  # noqa: N806 (5.2), pelvis axes
            tau[leg - 6] = J.T @ F_d
        if cfg.gravity_compensation:
            R_world_imu = quat_xyzw_to_matrix(readings.imu.quat_world_imu)  # noqa: N806
            tau += self.gravity_torque(R_world_imu @ self._R_base_imu.T, q, contact)
        n, self._q_d = self.robot.nj, q_d
        kp, kd = np.full(n, cfg.k_jp), np.full(n, cfg.k_jd)
        return JointCommandRecord(readings.t, self.names, q_d, np.zeros(n), tau, kp, kd)


class IpmPhase(IntEnum):
    """Phases of the IPM walking cycle (Fig. 5-5)."""

    LANDING = 0  # both feet down: keep the configuration, absorb the impact oscillation
    STRETCHING = 1  # the stretch leg extends and rotates the robot over the other foot
    RETRACTING = 2  # the stretch leg (now swinging) shortens; both feet move forward
    HOLDING = 3  # wait for the swing foot to land


@dataclass(frozen=True)
class IpmGaitConfig:
    """Timing and leg motion of the IPM walk.

    Attributes:
        landing_duration: time kept in LANDING after touch-down [s].
        stretch_duration: longest STRETCHING (it ends earlier at lift-off) [s].
        retract_duration: RETRACTING time [s].
        stretch_length: leg extension reached at the end of stretching [m].
        retract_length: leg shortening reached at the end of retracting [m].
        step_length: forward travel of the swing foot relative to the stance foot per step [m].
        first_side: leg that stretches first (records.LEFT or records.RIGHT).
    """

    landing_duration: float = 0.05  # [s]
    stretch_duration: float = 0.4  # [s]
    retract_duration: float = 0.25  # [s]
    stretch_length: float = 0.03  # [m]
    retract_length: float = 0.04  # [m]
    step_length: float = 0.05  # [m]
    first_side: int = LEFT

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field and what is expected)."""
        for name in ("landing_duration", "stretch_duration", "retract_duration"):
            if not getattr(self, name) > 0.0:
                raise ConfigError(f"{name} = {getattr(self, name)}, expected > 0 s")
        for name in ("stretch_length", "retract_length"):
            if not getattr(self, name) >= 0.0:
                raise ConfigError(f"{name} = {getattr(self, name)}, expected >= 0 m")
        if self.first_side not in (LEFT, RIGHT):
            raise ConfigError(f"first_side = {self.first_side}, expected {LEFT} or {RIGHT}")


@dataclass(frozen=True)
class IpmGaitState:
    """Output of one `IpmGait.step`.

    Attributes:
        t: time [s].
        phase: current phase.
        side: the stretch / swing leg of this cycle.
        phase_time: time since the phase started [s].
        extension: (2,) leg length offsets along the pelvis -z axis [m] (> 0: longer).
        forward: (2,) sole x offsets in the pelvis frame [m].
    """

    t: float
    phase: IpmPhase
    side: int
    phase_time: float
    extension: np.ndarray
    forward: np.ndarray


def _ramp(s: float) -> float:
    """Smooth 0 -> 1 for s in [0, 1] (cubic, zero end velocities)."""
    s = min(max(s, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


class IpmGait:
    """Landing -> stretching -> retracting -> holding -> landing (other leg), §5.2.2, Fig. 5-5.

    Transitions: LANDING lasts `landing_duration`; STRETCHING ends when the stretch foot loses
    contact or after `stretch_duration`; RETRACTING lasts `retract_duration`; HOLDING ends when
    both feet are in contact again, and the other leg becomes the stretch leg. The leg offsets
    are continuous: they ramp from their values at the phase start.

    Attributes:
        config: timing and lengths.
        state: the last output.
    """

    config: IpmGaitConfig
    state: IpmGaitState

    def __init__(self, config: IpmGaitConfig, t0: float = 0.0) -> None:
        """Start in LANDING (assumes both feet on the ground at t0 [s])."""
        self.config = config
        zero = np.zeros(2)
        self.state = IpmGaitState(t0, IpmPhase.LANDING, config.first_side, 0.0, zero, zero)
        self._t_phase, self._from = t0, (np.zeros(2), np.zeros(2))

    def _profile(self, phase: IpmPhase, side: int, elapsed: float) -> tuple[np.ndarray, np.ndarray]:
        """Leg offsets (extension, forward) `elapsed` [s] into `phase`, from the phase's start."""
        cfg, (ext0, fwd0) = self.config, self._from
        ext, fwd = ext0.copy(), fwd0.copy()
        if phase == IpmPhase.STRETCHING:
            a = _ramp(elapsed / cfg.stretch_duration)
            ext[side] += a * (cfg.stretch_length - ext0[side])
        elif phase == IpmPhase.RETRACTING:
            a = _ramp(elapsed / cfg.retract_duration)
            ext[side] += a * (-cfg.retract_length - ext0[side])
            target = np.full(2, -0.25 * cfg.step_length)  # the stance foot goes back...
            target[side] = 0.25 * cfg.step_length  # ...the swing foot forward, half a step each
            fwd += a * (target - fwd0)
        elif phase == IpmPhase.HOLDING:  # lower the swing foot back to length 0
            ext[side] *= 1.0 - _ramp(elapsed / cfg.retract_duration)
        return ext, fwd

    def step(self, t: float, contact: tuple[bool, bool]) -> IpmGaitState:
        """Advance to time t [s] with the measured (left, right) contacts; returns the new state."""
        cfg, phase, side = self.config, self.state.phase, self.state.side
        elapsed = t - self._t_phase + 1e-9  # [s] so that sampled durations end on their tick
        ext, fwd = self._profile(phase, side, elapsed)  # the current phase, up to t
        if phase == IpmPhase.LANDING and elapsed >= cfg.landing_duration:
            phase = IpmPhase.STRETCHING
        elif phase == IpmPhase.STRETCHING and (
            not contact[side] or elapsed >= cfg.stretch_duration
        ):
            phase = IpmPhase.RETRACTING
        elif phase == IpmPhase.RETRACTING and elapsed >= cfg.retract_duration:
            phase = IpmPhase.HOLDING
        elif phase == IpmPhase.HOLDING and all(contact):
            phase, side = IpmPhase.LANDING, 1 - side
        if phase != self.state.phase:  # the new phase starts from where the old one got to
            self._t_phase, self._from = t, (ext, fwd)
            ext, fwd = ext.copy(), fwd.copy()
        self.state = IpmGaitState(t, phase, side, t - self._t_phase, ext, fwd)
        return self.state

    def targets(self, nominal: Sequence[pin.SE3]) -> tuple[pin.SE3, ...]:
        """X_d of Eq. (5.2): the nominal T_base_sole shifted by the current leg offsets."""
        st = self.state
        return tuple(
            pin.SE3(T.rotation, T.translation + np.array([st.forward[i], 0.0, -st.extension[i]]))
            for i, T in enumerate(nominal)
        )


__all__ = [
    "CartesianImpedance",
    "ImpedanceConfig",
    "IpmGait",
    "IpmGaitConfig",
    "IpmGaitState",
    "IpmPhase",
    "pelvis_shifted_targets",
]
