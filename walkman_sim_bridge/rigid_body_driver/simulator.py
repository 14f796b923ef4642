"""`RigidBodySimulator`: WALK-MAN as a Pinocchio rigid-body system on penalty contacts.

The same `reset` / `step(cmd) -> SensorReadings` / `close` interface as
`walkman_sim_bridge.simulator.MujocoSimulator`, the same `SimConfig`, the same readings (encoders,
IMU, foot F/T, optional ground truth).

Model. Floating-base dynamics from Pinocchio (``computeAllTerms``: M(q), h(q, v), Jacobians),

    M(q) v̇ = S^T τ(q, v) − h(q, v) + Σ_c J_c(q)^T f_c(q, v) + J_d^T w_d,

with the joint law of App. A, τ = clip(τ_ref + K_p (q_ref − q) + K_d (q̇_ref − q̇), ±τ_max), the
description's viscous joint damping and a penalty spring at each joint limit. The contact forces
f_c are those of `contact.py`: sole corners, knees and pelvis against the ground of `ground.py`
(normal spring-damper, tangential spring-damper clamped to the Coulomb cone).

Integration: linearly implicit Euler at ``physics_rate`` (MuJoCo's ``implicitfast`` idea). The
stiff, light parts (a 600 N m/rad, 20 N m s/rad PD on a foot of 0.02 kg m², 2·10⁵ N/m contact
springs) make explicit Euler diverge at 1 kHz, so the velocity update solves

    (M + Δt D + Δt² K) Δv = Δt (F(q, v) − Δt K v),   v⁺ = v + Δv,   q⁺ = q ⊕ Δt v⁺,

where F is the right-hand side above and D = −∂F/∂v, K = −∂F/∂q collect the joint gains, joint
damping and the contact springs (K, D ≥ 0: the matrix is SPD). The measured joint torques and
foot wrenches are the effective ones of that update (explicit value + its linear correction).

Readings follow `sensors.py`'s conventions: F/T = wrench of the ground on the foot at the sensor
origin, in the sensor frame; IMU = orientation of `imu_link` in world (xyzw), angular velocity and
specific force in `imu_link`. Not supported: slopes (ConfigError), box side walls (boxes are
height steps), self-collision. Disturbances act at the CoM of the named body's Pinocchio joint.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import walkman_description
import walkman_description.params
from walkman_locomotion.exceptions import ConfigError
from walkman_msgs_py import frames
from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.records import (
    LEFT,
    RIGHT,
    GroundTruthRecord,
    ImuRecord,
    JointCommandRecord,
    JointStateRecord,
    SensorReadings,
    WrenchRecord,
)
from walkman_msgs_py.validation import reorder
from walkman_sim_bridge.config import SimConfig
from walkman_sim_bridge.rigid_body_driver.contact import (
    ContactConfig,
    PenaltyContacts,
    contact_points,
    foot_wrenches,
)
from walkman_sim_bridge.rigid_body_driver.ground import ground_boxes
from walkman_sim_bridge.rigid_body_driver.pushes import add_push_forces, push_window

GRAVITY = np.array([0.0, 0.0, -9.81])  # [m/s^2], world


class RigidBodySimulator:
    """WALK-MAN as a Pinocchio rigid-body system on penalty contacts (see the module docstring).

    Attributes:
        config: the simulation configuration (the MuJoCo simulator's `SimConfig`).
        contact: contact parameters.
        model: the Pinocchio free-flyer model.
        joint_names: joint order of every array (= walkman_description.joint_names).
        effort_limit: (n,) torque limits [N m].
        hold_command: the stiff standing PD used to settle at reset.
        q, v: Pinocchio configuration (nq,) and velocity (nv,) (base twist in base_link).
    """

    config: SimConfig
    contact: ContactConfig
    model: pin.Model
    joint_names: tuple[str, ...]
    effort_limit: np.ndarray
    hold_command: JointCommandRecord
    q: np.ndarray
    v: np.ndarray

    def __init__(self, config: SimConfig, contact: ContactConfig | None = None) -> None:
        """Build the model of `config.variant` (call `reset` before `step`).

        Raises:
            ConfigError: `config.balls` is not empty (thrown balls need MuJoCo's contacts).
        """
        if config.balls:
            raise ConfigError(
                f"the rigid-body driver has no thrown balls ({len(config.balls)} given): "
                "use the MuJoCo bridge"
            )
        model = walkman_description.load_pinocchio(config.variant, config.foot_size)
        names = tuple(walkman_description.joint_names(config.variant))
        if tuple(model.names[2:]) != names:
            raise ContractError(
                f"Pinocchio joint order {tuple(model.names[2:])} != description {names}"
            )
        limits = walkman_description.joint_limits(config.variant)
        model.armature[6:] = walkman_description.ARMATURE  # as in the MJCF
        frame = {
            name: model.getFrameId(name) for name in (*frames.SOLES, *frames.FT_FRAMES, frames.IMU)
        }
        points = contact_points(model, frame, config.foot_size)
        n = len(names)
        self._data = model.createData()
        self._kin = model.createData()
        self._n, self._nv = n, model.nv
        self._dt = 1.0 / config.physics_rate
        self._substeps = config.substeps
        self._frame = frame
        self._contacts = PenaltyContacts(points, ground_boxes(config.terrain))
        self._lower, self._upper = np.array(limits.lower), np.array(limits.upper)
        self._joint_damping = np.array(limits.damping)
        self._joint_diag = np.arange(6, model.nv)
        self._windows = [push_window(model, d, self._dt) for d in config.disturbances]
        self._cmd = np.zeros((5, n))  # q_ref, v_ref, tau_ref, kp, kd (driver order)
        self._reorder_cache: dict[tuple[str, ...], np.ndarray] = {}
        self._tau, self._ft, self._a = np.zeros(n), np.zeros((2, 6)), np.zeros(model.nv)
        self._rng = np.random.default_rng(config.seed)
        self._tick = 0
        self._physics_step = 0
        self.config = config
        self.contact = contact or ContactConfig()
        self.model = model
        self.joint_names = names
        self.effort_limit = np.array(limits.effort, dtype=float)
        self.hold_command = JointCommandRecord.damping(0.0, names, 0.0)
        self.q = pin.neutral(model)
        self.v = np.zeros(model.nv)

    # --- public API ----------------------------------------------------------------------------

    @property
    def time(self) -> float:
        """Simulation time since reset [s]."""
        return self._tick / self.config.control_rate

    @property
    def tick(self) -> int:
        """Control ticks since reset."""
        return self._tick

    def reset(self, q_joints: np.ndarray | None = None) -> SensorReadings:
        """Stand on the ground, settle under `hold_command`, restart the clock at t = 0.

        The lowest sole corner is put on the highest ground under the soles, the contact springs
        preloaded with the weight.

        Args:
            q_joints: (n,) initial joint angles [rad]; default: the standing posture.
        """
        cfg = self.config
        q, _ = walkman_description.standing_configuration(cfg.variant, cfg.foot_size)
        q0 = q[7:].copy() if q_joints is None else np.asarray(q_joints, dtype=float)
        if q0.shape != (self._n,) or not np.all(np.isfinite(q0)):
            raise ContractError(
                f"q_joints has shape {q0.shape} or non-finite values, expected ({self._n},)"
            )
        q[7:] = q0
        pin.framesForwardKinematics(self.model, self._data, q)
        corners = np.vstack(
            [
                s.offsets @ self._data.oMf[s.frame].rotation.T + self._data.oMf[s.frame].translation
                for s in self._contacts.points[:2]
            ]
        )
        clearance = float(np.min(corners[:, 2] - self._contacts.ground_height(corners).max()))
        weight = -GRAVITY[2] * sum(inertia.mass for inertia in self.model.inertias)
        q[2] -= clearance + weight / (8.0 * self.contact.stiffness)  # static spring deflection
        self.q, self.v = q, np.zeros(self._nv)
        self._contacts.anchor[:] = np.nan
        hold = JointCommandRecord(
            0.0,
            self.joint_names,
            q0.copy(),
            np.zeros(self._n),
            np.zeros(self._n),
            np.full(self._n, cfg.settle_kp),
            np.full(self._n, cfg.settle_kd),
        )
        self._set_command(hold)
        self._physics_step = (
            -int(round(cfg.settle_time * cfg.physics_rate)) - 1
        )  # no pushes while settling
        for _ in range(-self._physics_step):
            self._physics()
            self._physics_step += 1
        self._tick = 0
        self._physics_step = 0
        self._rng = np.random.default_rng(cfg.seed)
        self.hold_command = hold
        return self._readings()

    def step(self, cmd: JointCommandRecord | None) -> SensorReadings:
        """Advance one control period under `cmd` (None: keep the last command).

        Raises:
            ContractError: the command misses joints or has mis-sized arrays.
        """
        if cmd is not None:
            self._set_command(cmd)
        for _ in range(self._substeps):
            self._physics()
            self._physics_step += 1
        self._tick += 1
        return self._readings()

    def close(self) -> None:
        """Release the model data (the object is unusable afterwards)."""
        self.__dict__.pop("_data", None)
        self.__dict__.pop("_kin", None)

    # --- internals -----------------------------------------------------------------------------

    def _set_command(self, cmd: JointCommandRecord) -> None:
        arrays = (cmd.q_ref, cmd.v_ref, cmd.tau_ref, cmd.kp, cmd.kd)
        if cmd.names != self.joint_names:
            idx = self._reorder_cache.get(cmd.names)
            if idx is None:
                idx = reorder(cmd.names, self.joint_names)
                self._reorder_cache[cmd.names] = idx
            arrays = tuple(np.asarray(a)[idx] for a in arrays)
        if not all(np.shape(a) == (self._n,) for a in arrays):
            raise ContractError(f"joint command arrays must have shape ({self._n},)")
        self._cmd[:] = np.vstack(arrays)

    def _physics(self) -> None:
        """One linearly implicit Euler step (see the module docstring)."""
        model, data, cc, dt = self.model, self._data, self.contact, self._dt
        q, v = self.q, self.v
        pin.computeAllTerms(model, data, q, v)
        pin.updateFramePlacements(model, data)
        # F: forces at (q, v); A = M + dt D + dt^2 K; Kv = K v (K, D: -dF/dq, -dF/dv)
        F = -data.nle
        A = data.M.copy()  # computeAllTerms fills both triangles
        Kv = np.zeros(self._nv)
        # joint law (App. A), viscous joint damping, joint-limit springs
        qj, vj = q[7:], v[6:]
        q_ref, v_ref, tau_ref, kp, kd = self._cmd
        tau = tau_ref + kp * (q_ref - qj) + kd * (v_ref - vj)
        free = np.abs(tau) < self.effort_limit  # a saturated joint has a constant torque
        tau = np.clip(tau, -self.effort_limit, self.effort_limit)
        k_j = np.where(free, kp, 0.0)
        d_j = np.where(free, kd, 0.0) + self._joint_damping
        over = np.maximum(qj - self._upper, 0.0) - np.maximum(self._lower - qj, 0.0)
        tau_total = tau - self._joint_damping * vj
        if over.any():
            at_limit = over != 0.0
            tau_total += -cc.limit_stiffness * over - np.where(at_limit, cc.limit_damping * vj, 0.0)
            k_j = k_j + np.where(at_limit, cc.limit_stiffness, 0.0)
            d_j = d_j + np.where(at_limit, cc.limit_damping, 0.0)
        F[6:] += tau_total
        diag = self._joint_diag
        A[diag, diag] += dt * d_j + dt * dt * k_j
        Kv[6:] += k_j * vj
        # penalty contacts: sole corners (sets 0, 1 = left, right), knees, pelvis
        contacts = self._contacts.forces(cc, self.config.friction, model, data, v)
        if contacts is not None:
            _, J, f, k_c, d_c, p, vel = contacts
            Jr = J.reshape(-1, self._nv)  # (3k, nv)
            F += f.ravel() @ Jr
            A += Jr.T @ ((dt * d_c + dt * dt * k_c).reshape(-1, 1) * Jr)
            Kv += (k_c * vel).ravel() @ Jr
        # pushes, at the CoM of the body's joint
        add_push_forces(F, self._windows, self._physics_step, model, data)
        dv = np.linalg.solve(A, dt * F - dt * dt * Kv)
        v_new = v + dv
        # effective joint torques and contact wrenches of the update (explicit + linear correction)
        self._tau = tau - np.where(free, kp * dt * v_new[6:] + kd * dv[6:], 0.0)
        self._ft[:] = 0.0
        if contacts is not None:  # Jr: the (3k, nv) view of J from above
            origins = [data.oMf[self._frame[name]] for name in frames.FT_FRAMES]
            foot_wrenches(contacts, Jr, v_new, dv, dt, origins, self._ft)
        self.q = pin.integrate(model, q, v_new * dt)
        self.v = v_new
        self._a = dv / dt

    def _readings(self) -> SensorReadings:
        model, kin, t, noise = self.model, self._kin, self.time, self.config.noise
        pin.forwardKinematics(model, kin, self.q, self.v, self._a)
        pin.updateFramePlacements(model, kin)
        imu = self._frame[frames.IMU]
        R = kin.oMf[imu].rotation
        quat = pin.Quaternion(R).coeffs().copy()  # xyzw
        gyro = pin.getFrameVelocity(model, kin, imu, pin.LOCAL).angular.copy()
        accel = pin.getFrameClassicalAcceleration(model, kin, imu, pin.LOCAL).linear - R.T @ GRAVITY
        q, v, tau, ft = self.q[7:].copy(), self.v[6:].copy(), self._tau.copy(), self._ft.copy()
        if noise.any:
            rng = self._rng
            q += rng.normal(0.0, noise.q, self._n) if noise.q else 0.0
            v += rng.normal(0.0, noise.v, self._n) if noise.v else 0.0
            tau += rng.normal(0.0, noise.tau, self._n) if noise.tau else 0.0
            gyro += rng.normal(0.0, noise.gyro, 3) if noise.gyro else 0.0
            accel += rng.normal(0.0, noise.accel, 3) if noise.accel else 0.0
            ft[:, :3] += rng.normal(0.0, noise.force, (2, 3)) if noise.force else 0.0
            ft[:, 3:] += rng.normal(0.0, noise.torque, (2, 3)) if noise.torque else 0.0
        truth = None
        if self.config.publish_ground_truth:
            # Pinocchio's free-flyer velocity is already in base_link (the Odometry convention).
            truth = GroundTruthRecord(
                t, self.q[:3].copy(), self.q[3:7].copy(), self.v[:3].copy(), self.v[3:6].copy()
            )
        return SensorReadings(
            t=t,
            joints=JointStateRecord(t, self.joint_names, q, v, tau),
            imu=ImuRecord(t, quat, gyro, accel),
            ft_left=WrenchRecord(t, frames.LEFT_FT, ft[LEFT, :3], ft[LEFT, 3:]),
            ft_right=WrenchRecord(t, frames.RIGHT_FT, ft[RIGHT, :3], ft[RIGHT, 3:]),
            ground_truth=truth,
        )


__all__ = ["ContactConfig", "RigidBodySimulator"]
