"""A thin Pinocchio wrapper: one state update per tick, then cheap queries.

The robot is a free-flyer model (``pin.JointModelFreeFlyer`` root). Pinocchio conventions hold:
``q = [p_world_base (3), quat_world_base xyzw (4), q_joints (n)]`` and
``v = [v_base (3), omega_base (3), v_joints (n)]`` with the base twist expressed in ``base_link``.

`RobotModel.update` runs ``pin.computeAllTerms`` once (mass matrix, nonlinear effects, joint
Jacobians, CoM, centroidal map and its time variation, drift accelerations for a = 0), after which
frame placements, Jacobians and drift accelerations are pure look-ups.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from walkman_locomotion.exceptions import ConfigError
from walkman_msgs_py import frames

LOCAL = pin.ReferenceFrame.LOCAL
WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class RobotModel:
    """Kinematics and dynamics of a floating-base robot at the last `update` state.

    Attributes:
        model: the Pinocchio model (free-flyer root).
        data: its data, refreshed by `update` / `update_kinematics`.
        nq: configuration size, nv: velocity size, nj: number of actuated joints (nv - 6).
        joint_names: actuated joint names in model order.
        mass: total mass [kg].
        gravity: gravity vector in the world frame [m/s^2], (3,).
        tau_max: joint torque limits [N m], (nj,).
        q_min, q_max: joint position limits [rad], (nj,).
    """

    model: pin.Model
    data: pin.Data
    nq: int
    nv: int
    nj: int
    joint_names: tuple[str, ...]
    mass: float
    gravity: np.ndarray
    tau_max: np.ndarray
    q_min: np.ndarray
    q_max: np.ndarray

    def __init__(self, model: pin.Model) -> None:
        """Wrap a free-flyer Pinocchio model.

        Raises:
            ConfigError: the root joint is not a free flyer or a project frame is missing.
        """
        if model.nq < 7 or model.joints[1].shortname() != "JointModelFreeFlyer":
            raise ConfigError(
                f"expected a free-flyer root joint, got {model.joints[1].shortname()}"
            )
        missing = [f for f in (frames.BASE, *frames.SOLES) if not model.existFrame(f)]
        if missing:
            raise ConfigError(
                f"frames {missing} missing from the model; it has {[f.name for f in model.frames]}"
            )
        data = model.createData()
        names = tuple(model.names[j] for j in range(2, model.njoints))
        self.model, self.data = model, data
        self.nq, self.nv, self.nj = model.nq, model.nv, model.nv - 6
        self.joint_names = names
        self.mass = float(sum(inertia.mass for inertia in model.inertias))
        self.gravity = np.array(model.gravity.linear)
        self.tau_max = np.array(model.effortLimit[6:], dtype=float)
        self.q_min = np.array(model.lowerPositionLimit[7:], dtype=float)
        self.q_max = np.array(model.upperPositionLimit[7:], dtype=float)

    def frame_id(self, name: str) -> int:
        """Index of a frame by name.

        Raises:
            ConfigError: unknown frame (the message lists the available ones).
        """
        if not self.model.existFrame(name):
            raise ConfigError(
                f"frame {name!r} not in the model; available: {[f.name for f in self.model.frames]}"
            )
        return int(self.model.getFrameId(name))

    # -- state updates ----------------------------------------------------------------------------

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Everything the whole-body QP needs at (q, v): M, h, J, CoM, A_G, dA_G, drift, frames.

        Args:
            q: configuration (nq,).
            v: generalized velocity (nv,).
        """
        pin.computeAllTerms(self.model, self.data, q, v)
        pin.updateFramePlacements(self.model, self.data)

    def update_kinematics(self, q: np.ndarray, v: np.ndarray) -> None:
        """Placements and velocities only (what an estimator needs): kinematics + frames."""
        pin.forwardKinematics(self.model, self.data, q, v)
        pin.updateFramePlacements(self.model, self.data)

    # -- queries at the last update ---------------------------------------------------------------

    @property
    def M(self) -> np.ndarray:  # noqa: N802 (thesis symbol)
        """Joint-space inertia matrix (nv, nv) (symmetric, filled by computeAllTerms)."""
        result: np.ndarray = self.data.M
        return result

    @property
    def h(self) -> np.ndarray:
        """Nonlinear effects: Coriolis, centrifugal and gravity terms [N, N m], (nv,)."""
        result: np.ndarray = self.data.nle
        return result

    @property
    def A_G(self) -> np.ndarray:  # noqa: N802
        """Centroidal momentum matrix (6, nv): [P; L] = A_G v at the CoM, world axes (Eq. 5.12)."""
        result: np.ndarray = self.data.Ag
        return result

    def dA_G_v(self, v: np.ndarray) -> np.ndarray:  # noqa: N802
        """Centroidal momentum drift dA_G/dt v (6,) (Eq. 5.13)."""
        result: np.ndarray = self.data.dAg @ v
        return result

    @property
    def p_com(self) -> np.ndarray:
        """CoM position in the world (odom) frame [m], (3,)."""
        result: np.ndarray = self.data.com[0]
        return result

    @property
    def v_com(self) -> np.ndarray:
        """CoM velocity in the world (odom) frame [m/s], (3,)."""
        result: np.ndarray = self.data.vcom[0]
        return result

    @property
    def h_G(self) -> np.ndarray:
        """Centroidal momentum [P (N s); L (N m s)] at the CoM, world axes, (6,)."""
        result: np.ndarray = self.data.hg.vector
        return result

    def placement(self, frame: int) -> pin.SE3:
        """T_world_frame at the last update."""
        return self.data.oMf[frame]

    def jacobian(self, frame: int, reference: pin.ReferenceFrame = LOCAL) -> np.ndarray:
        """Frame Jacobian (6, nv), linear rows first, in `reference` (LOCAL or WORLD_ALIGNED)."""
        result: np.ndarray = pin.getFrameJacobian(self.model, self.data, frame, reference)
        return result

    def velocity(self, frame: int, reference: pin.ReferenceFrame = LOCAL) -> np.ndarray:
        """Frame spatial velocity [v; omega] (6,) in `reference`."""
        result: np.ndarray = pin.getFrameVelocity(self.model, self.data, frame, reference).vector
        return result

    def drift(self, frame: int, reference: pin.ReferenceFrame = LOCAL) -> np.ndarray:
        """Classical acceleration of the frame at zero joint acceleration, i.e. dJ/dt v (6,).

        Valid after `update` (computeAllTerms leaves the a = 0 accelerations in data.a).
        """
        result: np.ndarray = pin.getFrameClassicalAcceleration(
            self.model, self.data, frame, reference
        ).vector
        return result


def configuration(
    p_world_base: np.ndarray, quat_world_base: np.ndarray, q_joints: np.ndarray
) -> np.ndarray:
    """Pinocchio configuration (nq,) from the base pose (quaternion xyzw) and joint positions."""
    return np.concatenate((p_world_base, quat_world_base, q_joints))


def velocity(
    v_world_base: np.ndarray,
    omega_world_base: np.ndarray,
    R_world_base: np.ndarray,  # noqa: N803
    v_joints: np.ndarray,
) -> np.ndarray:
    """Pinocchio velocity (nv,) from the base linear/angular velocity in the world frame."""
    return np.concatenate(
        (R_world_base.T @ v_world_base, R_world_base.T @ omega_world_base, v_joints)
    )


__all__ = ["LOCAL", "WORLD_ALIGNED", "RobotModel", "configuration", "velocity"]
