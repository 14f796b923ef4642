"""The simulated WALK-MAN: a pure MuJoCo wrapper, `reset` / `step(cmd)` -> SensorReadings (P11).

No rclpy: the bridge node (`node.py`) adapts this class to topics, tests drive it directly.
"""

from __future__ import annotations

import mujoco
import numpy as np

import walkman_description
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
from walkman_sim_bridge.balls import BallLauncher, add_balls, is_ball
from walkman_sim_bridge.config import SimConfig
from walkman_sim_bridge.perturbations import DisturbanceSchedule
from walkman_sim_bridge.sensors import SensorModel, ensure_imu_sensors
from walkman_sim_bridge.terrain import add_terrain


def build_world(config: SimConfig) -> mujoco.MjModel:
    """Compile robot + floor + terrain (+ thrown balls) with the joint law of App. A as actuators.

    Each joint's motor becomes an affine actuator, force = ctrl - kp q - kd qdot, clamped to
    the joint's effort limit; with ctrl = tau_ref + kp q_ref + kd v_ref this is exactly
    tau = tau_ref + kp (q_ref - q) + kd (v_ref - qdot), evaluated by MuJoCo at every physics
    step. kp and kd are written into ``actuator_biasprm`` per command; with the implicitfast
    integrator the kd term is integrated implicitly (stable at high damping).
    """
    spec = mujoco.MjSpec.from_string(
        walkman_description.mjcf_string(config.variant, config.foot_size)
    )
    spec.option.timestep = 1.0 / config.physics_rate
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    limits = walkman_description.joint_limits(config.variant)
    effort = dict(zip(limits.names, limits.effort, strict=True))
    for actuator in spec.actuators:
        if actuator.target not in effort:
            raise ContractError(
                f"actuator {actuator.name!r} drives {actuator.target!r}, not a model joint"
            )
        if actuator.gear[0] != 1.0:
            raise ContractError(
                f"actuator {actuator.name!r} has gear {actuator.gear[0]}, expected 1"
            )
        lim = float(effort[actuator.target])
        actuator.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        actuator.gainprm[:3] = [1.0, 0.0, 0.0]
        actuator.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        actuator.biasprm[:3] = [0.0, 0.0, 0.0]
        actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.forcerange = [-lim, lim]
    ensure_imu_sensors(spec)
    add_balls(spec, config.balls, config.friction)
    add_terrain(spec, config.terrain, config.friction)
    return spec.compile()


class MujocoSimulator:
    """WALK-MAN in MuJoCo, advanced one control period per `step`.

    Joint law (thesis App. A, Eq. (A.1) with K_i = 0), applied at the physics rate:

        tau = clip(tau_ref + K_p (q_ref - q) + K_d (qdot_ref - qdot), -tau_max, tau_max)

    One `step` = ``physics_rate / control_rate`` physics steps under the same command. Readings
    (see `sensors.py` for timing and the F/T convention): encoders (q, v, applied torque), IMU on
    `imu_link` (orientation w.r.t. world, xyzw; gyro; accelerometer = specific force), the two
    foot F/T wrenches, and the pelvis ground truth only if ``config.publish_ground_truth``.
    Deterministic: equal configs and command sequences give bit-identical readings.

    Attributes:
        config: the configuration.
        model: the compiled MuJoCo model (robot, floor, terrain).
        data: the MuJoCo state.
        joint_names: joint order of every array (= walkman_description.joint_names).
        effort_limit: (n,) torque limits [N m].
        hold_command: the stiff standing PD used to settle at reset (t = 0).
    """

    config: SimConfig
    model: mujoco.MjModel
    data: mujoco.MjData
    joint_names: tuple[str, ...]
    effort_limit: np.ndarray
    hold_command: JointCommandRecord

    def __init__(self, config: SimConfig) -> None:
        """Compile the world of `config` (call `reset` before stepping)."""
        model = build_world(config)
        data = mujoco.MjData(model)
        names = tuple(walkman_description.joint_names(config.variant))
        jid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names]
        aid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names]
        if min(jid) < 0 or min(aid) < 0:
            raise ContractError(f"joints/actuators {names} not all in the MJCF")
        free = [
            j
            for j in range(model.njnt)
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE and not is_ball(model.joint(j).name)
        ]
        if len(free) != 1:
            raise ContractError(f"expected one free joint (the floating base), found {len(free)}")
        self._qadr = _index(model.jnt_qposadr[jid])
        self._vadr = _index(model.jnt_dofadr[jid])
        self._aid = _index(np.asarray(aid))
        self._base_qadr = int(model.jnt_qposadr[free[0]])
        self._base_vadr = int(model.jnt_dofadr[free[0]])
        self._sensors = SensorModel(model)
        self._schedule = DisturbanceSchedule(model, config.disturbances, 1.0 / config.physics_rate)
        self._balls = BallLauncher(model, config.balls, 1.0 / config.physics_rate)
        self._kp_view = model.actuator_biasprm[:, 1]
        self._kd_view = model.actuator_biasprm[:, 2]
        self._n = len(names)
        self._substeps = config.substeps
        self._ft = np.zeros((2, 6))
        self._accel = np.zeros(3)
        self._tau = np.zeros(self._n)
        self._reorder_cache: dict[tuple[str, ...], np.ndarray] = {}
        self._rng = np.random.default_rng(config.seed)
        self._tick = 0
        self._physics_step = 0
        self._xfrc_on = False
        self.config = config
        self.model = model
        self.data = data
        self.joint_names = names
        self.effort_limit = np.array([model.actuator_forcerange[a, 1] for a in aid])
        self.hold_command = JointCommandRecord.damping(0.0, names, 0.0)

    # --- public API ----------------------------------------------------------------------------

    @property
    def time(self) -> float:
        """Simulation time since reset [s] (control ticks x control period)."""
        return self._tick / self.config.control_rate

    @property
    def tick(self) -> int:
        """Control ticks since reset."""
        return self._tick

    def reset(self, q_joints: np.ndarray | None = None) -> SensorReadings:
        """Stand the robot on the floor at t = 0 and return the first readings.

        The base is placed upright above the origin with the lower sole on z = 0, then the
        robot settles for ``config.settle_time`` under `hold_command` (stiff PD to the initial
        joint angles, no feed-forward). Time, disturbances and the noise generator restart.

        Args:
            q_joints: (n,) initial joint angles [rad]; default: the description's standing posture.

        Returns:
            The readings at t = 0; the held command is `hold_command`.
        """
        m, d, cfg = self.model, self.data, self.config
        q_pin, _ = walkman_description.standing_configuration(cfg.variant, cfg.foot_size)
        mujoco.mj_resetData(m, d)
        b = self._base_qadr
        d.qpos[b : b + 3] = q_pin[:3]
        d.qpos[b + 3 : b + 7] = frames.quat_xyzw_to_wxyz(q_pin[3:7])
        q0 = q_pin[7:] if q_joints is None else np.asarray(q_joints, dtype=float)
        if q0.shape != (self._n,) or not np.all(np.isfinite(q0)):
            raise ContractError(
                f"q_joints has shape {q0.shape} or non-finite values, expected ({self._n},)"
            )
        d.qpos[self._qadr] = q0
        mujoco.mj_kinematics(m, d)
        sole_z = min(d.site(name).xpos[2] for name in frames.SOLES)
        d.qpos[b + 2] -= sole_z
        mujoco.mj_forward(m, d)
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
        self._xfrc_on = False
        d.xfrc_applied[:] = 0.0
        for _ in range(int(round(cfg.settle_time * cfg.physics_rate))):
            self._physics(measure=False)
        self._physics(measure=True)  # one more so readings are of a step, then restart the clock
        d.time = 0.0
        self._tick = 0
        self._physics_step = 0
        self._balls.release(m, d, 0)
        self._rng = np.random.default_rng(cfg.seed)
        self.hold_command = hold
        return self._readings()

    def step(self, cmd: JointCommandRecord | None) -> SensorReadings:
        """Advance one control period under `cmd` (None: keep the last command).

        Args:
            cmd: joint command, names any permutation of `joint_names` (validated upstream).

        Returns:
            The readings at the new time.

        Raises:
            ContractError: the command misses joints or has mis-sized arrays.
        """
        if cmd is not None:
            self._set_command(cmd)
        windows = self._schedule.windows
        balls = self._balls.last_step > self._physics_step
        for k in range(self._substeps):
            if windows:
                on = self._schedule.active(self._physics_step)
                if on or self._xfrc_on:
                    self._schedule.apply(self.data.xfrc_applied, self._physics_step)
                self._xfrc_on = on
            self._physics(measure=k == self._substeps - 1)
            self._physics_step += 1
            if balls:  # the state at this step's time has the ball at its release
                self._balls.release(self.model, self.data, self._physics_step)
        self._tick += 1
        return self._readings()

    def close(self) -> None:
        """Release the model and data (the object is unusable afterwards)."""
        self.__dict__.pop("data", None)
        self.__dict__.pop("model", None)

    # --- internals -----------------------------------------------------------------------------

    def _set_command(self, cmd: JointCommandRecord) -> None:
        if cmd.names == self.joint_names:
            q_ref, v_ref, tau_ref, kp, kd = cmd.q_ref, cmd.v_ref, cmd.tau_ref, cmd.kp, cmd.kd
        else:
            idx = self._reorder_cache.get(cmd.names)
            if idx is None:
                idx = reorder(cmd.names, self.joint_names)
                self._reorder_cache[cmd.names] = idx
            q_ref, v_ref, tau_ref, kp, kd = (
                a[idx] for a in (cmd.q_ref, cmd.v_ref, cmd.tau_ref, cmd.kp, cmd.kd)
            )
        if not all(np.shape(a) == (self._n,) for a in (q_ref, v_ref, tau_ref, kp, kd)):
            raise ContractError(f"joint command arrays must have shape ({self._n},)")
        self.data.ctrl[self._aid] = tau_ref + kp * q_ref + kd * v_ref
        self._kp_view[self._aid] = -kp
        self._kd_view[self._aid] = -kd

    def _physics(self, measure: bool) -> None:
        """One physics step as step2 (forces, integration) then step1 (next state's kinematics).

        Between the two, the constraint forces of the step are valid: measure forces there.
        """
        m, d = self.model, self.data
        mujoco.mj_step2(m, d)
        if measure:
            self._sensors.foot_wrenches(m, d, self._ft)
            a = self._sensors.imu_adr[2]
            self._accel[:] = d.sensordata[a : a + 3]
            self._tau[:] = d.actuator_force[self._aid]
        mujoco.mj_step1(m, d)

    def _readings(self) -> SensorReadings:
        d, t, noise = self.data, self.time, self.config.noise
        q = d.qpos[self._qadr].copy()
        v = d.qvel[self._vadr].copy()
        tau = self._tau.copy()
        qa, ga, _ = self._sensors.imu_adr
        quat = frames.quat_wxyz_to_xyzw(d.sensordata[qa : qa + 4])
        gyro = d.sensordata[ga : ga + 3].copy()
        accel = self._accel.copy()
        ft = self._ft.copy()
        if noise.any:
            rng = self._rng
            q += rng.normal(0.0, noise.q, self._n) if noise.q else 0.0
            v += rng.normal(0.0, noise.v, self._n) if noise.v else 0.0
            tau += rng.normal(0.0, noise.tau, self._n) if noise.tau else 0.0
            gyro += rng.normal(0.0, noise.gyro, 3) if noise.gyro else 0.0
            accel += rng.normal(0.0, noise.accel, 3) if noise.accel else 0.0
            ft[:, :3] += rng.normal(0.0, noise.force, (2, 3)) if noise.force else 0.0
            ft[:, 3:] += rng.normal(0.0, noise.torque, (2, 3)) if noise.torque else 0.0
        ground_truth = self._ground_truth(t) if self.config.publish_ground_truth else None
        return SensorReadings(
            t=t,
            joints=JointStateRecord(t, self.joint_names, q, v, tau),
            imu=ImuRecord(t, quat, gyro, accel),
            ft_left=WrenchRecord(t, frames.LEFT_FT, ft[LEFT, :3], ft[LEFT, 3:]),
            ft_right=WrenchRecord(t, frames.RIGHT_FT, ft[RIGHT, :3], ft[RIGHT, 3:]),
            ground_truth=ground_truth,
        )

    def _ground_truth(self, t: float) -> GroundTruthRecord:
        d, b, bv = self.data, self._base_qadr, self._base_vadr
        quat_wxyz = d.qpos[b + 3 : b + 7]
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, quat_wxyz)
        v_world = d.qvel[bv : bv + 3]
        # MuJoCo's free joint: linear velocity in world, angular velocity in the body frame.
        return GroundTruthRecord(
            t,
            d.qpos[b : b + 3].copy(),
            frames.quat_wxyz_to_xyzw(quat_wxyz),
            R.reshape(3, 3).T @ v_world,
            d.qvel[bv + 3 : bv + 6].copy(),
        )


def _index(idx: np.ndarray) -> slice | np.ndarray:
    """A slice if `idx` is a contiguous increasing range (views, no copies), else the indices."""
    idx = np.asarray(idx, dtype=int)
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return idx


__all__ = ["MujocoSimulator", "build_world"]
