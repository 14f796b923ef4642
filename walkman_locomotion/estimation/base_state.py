"""Floating-base state from the robot's own sensors: IMU, encoders, foot F/T (no ground truth).

- Orientation and angular velocity of `base_link` from the IMU, through the fixed imu_link ->
  base_link offset of the model.
- Position and linear velocity from leg odometry: a foot in contact is anchored in `odom` where it
  touched down; the base follows from the kinematics of the legs in contact,

      p_base = p_anchor,i - R_odom_base p^base_sole,i(q),
      v_base = -(omega x R p^base_sole,i + R d/dt p^base_sole,i)   (the sole does not move),

  averaged over the feet in contact. Whenever the contact set changes, every foot in contact is
  re-anchored at its current estimate, so the position is continuous at contact switches.
- Contacts from the F/T normal force with hysteresis (`contact_state.ContactDetector`).
- odom starts with the soles' mean position at the origin (x, y, z) and the IMU's yaw.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from walkman_locomotion.estimation.config import EstimatorConfig
from walkman_locomotion.estimation.contact_state import ContactDetector
from walkman_locomotion.exceptions import EstimationError
from walkman_locomotion.model.robot_model import WORLD_ALIGNED, RobotModel
from walkman_msgs_py import frames
from walkman_msgs_py.frames import matrix_to_quat_xyzw, quat_xyzw_to_matrix
from walkman_msgs_py.records import EstimatedStateRecord, Pose, SensorReadings, WrenchRecord
from walkman_msgs_py.validation import reorder

_ZERO3 = np.zeros(3)


class BaseState:
    """The estimator's output at one tick (read-only by convention, as a frozen record).

    Attributes:
        q: Pinocchio configuration in odom (nq,).
        v: Pinocchio velocity (nv,) (base twist in base_link).
        contact: (left, right) contact from the F/T sensors.
        wrenches: measured ground wrenches on the soles (2, 6) [N; N m], sole frames, at the origin.
        record: the same as an EstimatedStateRecord (odom); made when first read if the
            estimator gave a `make_record` (it is not on the command's critical path).
    """

    __slots__ = ("q", "v", "contact", "wrenches", "_record", "_make_record")

    def __init__(
        self,
        q: np.ndarray,
        v: np.ndarray,
        contact: tuple[bool, bool],
        wrenches: np.ndarray,
        record: EstimatedStateRecord | None = None,
        make_record: Callable[[], EstimatedStateRecord] | None = None,
    ) -> None:
        """The state, and its record or how to make it (exactly one of the two)."""
        if (record is None) == (make_record is None):
            raise ValueError("BaseState takes a record or a make_record, not both or neither")
        self.q, self.v, self.contact, self.wrenches = q, v, contact, wrenches
        self._record, self._make_record = record, make_record

    @property
    def record(self) -> EstimatedStateRecord:
        """The state as an EstimatedStateRecord (odom)."""
        if self._record is None:
            # __init__ took a make_record whenever it took no record
            self._record = self._make_record()  # type: ignore[misc]
        return self._record


class BaseStateEstimator:
    """IMU + leg-odometry base estimator (see module docstring).

    Attributes:
        config: thresholds and filter.
        robot: a model instance owned by the estimator (its data is overwritten every tick).
        dt: control period [s].
        contacts: the F/T contact detector.
    """

    config: EstimatorConfig
    robot: RobotModel
    dt: float
    contacts: ContactDetector

    def __init__(self, config: EstimatorConfig, robot: RobotModel, dt: float) -> None:
        """Read the fixed sensor offsets from the model.

        Args:
            config: estimator configuration.
            robot: a RobotModel for the estimator's exclusive use.
            dt: control period [s] (for the low-pass filter and dead reckoning without contact).
        """
        model = robot.model
        sole_ids = (robot.frame_id(frames.LEFT_SOLE), robot.frame_id(frames.RIGHT_SOLE))
        ft_ids = (robot.frame_id(frames.LEFT_FT), robot.frame_id(frames.RIGHT_FT))
        base, imu = (
            model.frames[robot.frame_id(frames.BASE)],
            model.frames[robot.frame_id(frames.IMU)],
        )
        if base.parentJoint != imu.parentJoint:
            raise EstimationError("imu_link must be rigidly attached to base_link's joint")
        R_base_imu = (base.placement.inverse() * imu.placement).rotation  # noqa: N806
        sole_ft = []
        for s, f in zip(sole_ids, ft_ids, strict=False):
            if model.frames[s].parentJoint != model.frames[f].parentJoint:
                raise EstimationError(
                    f"{model.frames[f].name} and {model.frames[s].name} are not on one link"
                )
            T = model.frames[s].placement.inverse() * model.frames[f].placement  # noqa: N806
            sole_ft.append((T.rotation.copy(), T.translation.copy()))
        X_sole_ft = []  # noqa: N806  wrench transforms [f; m]_sole = X [f; m]_ft
        for R, p in sole_ft:  # noqa: N806
            X = np.zeros((6, 6))  # noqa: N806
            X[:3, :3] = R
            X[3:, 3:] = R
            X[3:, :3] = pin.skew(p) @ R
            X_sole_ft.append(X)
        X_feet = np.zeros((12, 12))  # noqa: N806  both feet at once: [w_l; w_r] = X [ft_l; ft_r]
        X_feet[:6, :6], X_feet[6:, 6:] = X_sole_ft
        quat_imu_base = pin.Quaternion(R_base_imu.T)
        cutoff = config.velocity_cutoff
        alpha = 1.0 if cutoff <= 0 else 1.0 - np.exp(-2 * np.pi * cutoff * dt)

        self.config, self.robot, self.dt = config, robot, dt
        self.contacts = ContactDetector(config.contact_on_force, config.contact_off_force)
        self._sole_ids, self._base_id = sole_ids, robot.frame_id(frames.BASE)
        self._R_base_imu = R_base_imu
        self._X_sole_ft = tuple(X_sole_ft)
        self._X_feet = X_feet
        self._quat_imu_base = quat_imu_base
        self._alpha = alpha
        self._index: np.ndarray | None = None
        self._names: tuple[str, ...] = ()
        self._anchors: list[np.ndarray | None] = [None, None]
        self._p_base = np.zeros(3)
        self._v_base = np.zeros(3)
        self._initialised = False

    def reset(self) -> None:
        """Forget odom: the next step re-initialises it from the soles."""
        self._initialised = False
        self._anchors = [None, None]
        self.contacts.reset()

    def sole_wrench(self, side: int, ft: WrenchRecord) -> np.ndarray:
        """The F/T wrench moved to the sole frame and origin, (6,) [f; m]."""
        wrench: np.ndarray = self._X_sole_ft[side] @ np.concatenate((ft.force, ft.torque))
        return wrench

    def joints(self, readings: SensorReadings) -> tuple[np.ndarray, np.ndarray]:
        """Joint positions and velocities in model order."""
        joints = readings.joints
        names = joints.names
        if names is not self._names and names != self._names:
            index = reorder(names, self.robot.joint_names)
            identity = len(index) == len(names) and bool(np.all(index == np.arange(len(names))))
            self._index, self._names = (None if identity else index), names
        if self._index is None:  # already in model order (the bridge's)
            return joints.q, joints.v
        return joints.q[self._index], joints.v[self._index]

    def step(self, readings: SensorReadings) -> BaseState:
        """Estimate the floating base at the readings' stamp.

        Raises:
            EstimationError: non-finite sensor data, or ground truth asked for but absent.
            ContractError: joints missing from the readings.
        """
        q_j, v_j = self.joints(readings)
        raw = self._sensor_vector(readings, q_j, v_j)
        n = len(q_j)
        wrenches = self._X_feet.dot(raw[2 * n + 7 :]).reshape(2, 6)
        contact = self.contacts.update((float(wrenches[0, 2]), float(wrenches[1, 2])))
        if self.config.use_ground_truth:
            return self._from_ground_truth(readings, q_j, v_j, contact, wrenches)
        # base orientation: q_world_base = q_world_imu q_imu_base (one quaternion product)
        quat_base = pin.Quaternion(raw[2 * n : 2 * n + 4]).normalized() * self._quat_imu_base
        R = quat_base.toRotationMatrix()  # noqa: N806
        robot, sole_ids = self.robot, self._sole_ids
        # the configuration with the base at the odom origin first (its position is estimated below)
        q0 = np.concatenate((_ZERO3, quat_base.coeffs(), q_j))
        omega = self._R_base_imu.dot(raw[2 * n + 4 : 2 * n + 7])  # in base_link
        v0 = np.concatenate((_ZERO3, omega, v_j))
        model, data = robot.model, robot.data
        pin.centerOfMass(model, data, q0, v0)  # forward kinematics (placements, velocities) + CoM
        T_l = pin.updateFramePlacement(model, data, sole_ids[0])  # noqa: N806
        T_r = pin.updateFramePlacement(model, data, sole_ids[1])  # noqa: N806
        p, v_raw = self._leg_odometry(contact, T_l.translation, T_r.translation)
        v_base = (
            v_raw if self._alpha >= 1.0 else self._v_base + self._alpha * (v_raw - self._v_base)
        )
        self._p_base, self._v_base = p, v_base
        q0[:3] = p
        v0[:3] = R.T.dot(v_base)
        record = self._odom_record(readings.t, q0, v_base, R.dot(omega), T_l, T_r, contact)
        return BaseState(q0, v0, contact, wrenches, record)

    def _sensor_vector(
        self, readings: SensorReadings, q_j: np.ndarray, v_j: np.ndarray
    ) -> np.ndarray:
        """[q_j; v_j; quat_world_imu (xyzw); omega_imu; f_l; m_l; f_r; m_r], checked finite.

        Raises:
            EstimationError: a non-finite value, naming the sensors that carry one.
        """
        imu = readings.imu
        lf, rf = readings.ft_left, readings.ft_right
        raw = np.concatenate(
            (q_j, v_j, imu.quat_world_imu, imu.omega_imu, lf.force, lf.torque, rf.force, rf.torque)
        )
        if not math.isfinite(raw.sum()):  # one reduction: NaN or inf anywhere propagates
            parts = {
                "joint positions": q_j,
                "joint velocities": v_j,
                "IMU orientation": imu.quat_world_imu,
                "IMU angular velocity": imu.omega_imu,
                "left F/T": np.concatenate((lf.force, lf.torque)),
                "right F/T": np.concatenate((rf.force, rf.torque)),
            }
            bad = [name for name, x in parts.items() if not np.all(np.isfinite(x))]
            raise EstimationError(
                f"non-finite sensor data at t={readings.t} in {bad}; expected finite numbers"
            )
        return raw

    def _leg_odometry(
        self, contact: tuple[bool, bool], rel_l: np.ndarray, rel_r: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Base position in odom and its unfiltered velocity from the legs in contact.

        p_base = p_anchor,i - R p^base_sole,i, v_base = -v_sole,i (the base-relative sole
        velocity, world axes, with the base at rest), averaged over the soles in contact; a
        change of contact set first re-anchors every sole in contact at its predicted
        position; in flight, ballistic dead reckoning. The first call places odom's origin at
        the soles' mean. Reads the forward kinematics of the current tick from the model data.

        Args:
            contact: (left, right) contact flags.
            rel_l: R p^base_l_sole [m], (3,).
            rel_r: R p^base_r_sole [m], (3,).

        Returns:
            p_base [m] (3,) and the raw v_base [m/s] (3,), both in odom.
        """
        model, data, sole_ids, dt = self.robot.model, self.robot.data, self._sole_ids, self.dt
        if not self._initialised:
            self._p_base = -0.5 * (rel_l + rel_r)
            self._v_base = np.zeros(3)
            self._anchors = [
                self._p_base + rel_l if contact[0] else None,
                self._p_base + rel_r if contact[1] else None,
            ]
            self._initialised = True
        anchors = self._anchors
        if contact[0] or contact[1]:
            if (anchors[0] is None) == contact[0] or (anchors[1] is None) == contact[1]:
                predicted = self._p_base + dt * self._v_base  # contact set changed: re-anchor
                anchors = self._anchors = [
                    predicted + rel_l if contact[0] else None,
                    predicted + rel_r if contact[1] else None,
                ]
            if contact[0] and contact[1]:
                # both anchors are set: every sole in contact was anchored above
                p = 0.5 * (anchors[0] + anchors[1] - rel_l - rel_r)  # type: ignore[operator]
                v_raw = pin.getFrameVelocity(model, data, sole_ids[0], WORLD_ALIGNED).linear
                v_raw += pin.getFrameVelocity(model, data, sole_ids[1], WORLD_ALIGNED).linear
                v_raw *= -0.5
            else:
                i = 0 if contact[0] else 1
                p = anchors[i] - (rel_l if i == 0 else rel_r)
                v_raw = -pin.getFrameVelocity(model, data, sole_ids[i], WORLD_ALIGNED).linear
        else:  # flight: ballistic dead reckoning
            self._anchors = [None, None]
            v_raw = self._v_base + dt * self.robot.gravity
            p = self._p_base + dt * v_raw
        return p, v_raw

    def _odom_record(
        self,
        t: float,
        q: np.ndarray,
        v_base: np.ndarray,
        omega_world: np.ndarray,
        T_l: pin.SE3,  # noqa: N803
        T_r: pin.SE3,  # noqa: N803
        contact: tuple[bool, bool],
    ) -> EstimatedStateRecord:
        """The estimate as a record in odom: base pose and twist, CoM, sole poses, contacts.

        Args:
            t: stamp [s].
            q: the estimated configuration (nq,), base position in odom.
            v_base: base linear velocity in odom [m/s], (3,).
            omega_world: base angular velocity in odom axes [rad/s], (3,).
            T_l: left sole placement relative to the base position, world axes.
            T_r: the same for the right sole.
            contact: (left, right) contact flags.
        """
        p = q[:3]
        data = self.robot.data
        sole_l = pin.SE3ToXYZQUAT(T_l)  # [p^base_sole (world axes); quat xyzw]
        sole_r = pin.SE3ToXYZQUAT(T_r)
        sole_l[:3] += p
        sole_r[:3] += p
        return EstimatedStateRecord(
            t,
            Pose(p.copy(), q[3:7].copy()),
            v_base.copy(),
            omega_world,
            p + data.com[0],
            v_base + data.vcom[0],
            (Pose(sole_l[:3], sole_l[3:]), Pose(sole_r[:3], sole_r[3:])),
            contact,
        )

    def _from_ground_truth(
        self,
        readings: SensorReadings,
        q_j: np.ndarray,
        v_j: np.ndarray,
        contact: tuple[bool, bool],
        wrenches: np.ndarray,
    ) -> BaseState:
        gt = readings.ground_truth
        if gt is None:
            raise EstimationError("use_ground_truth is set but the readings carry no ground truth")
        R = quat_xyzw_to_matrix(gt.quat_world_base)  # noqa: N806
        q = np.concatenate(
            (gt.p_world_base, gt.quat_world_base / np.linalg.norm(gt.quat_world_base), q_j)
        )
        v = np.concatenate((gt.v_base, gt.omega_base, v_j))
        robot = self.robot
        pin.centerOfMass(robot.model, robot.data, q, v)
        pin.updateFramePlacements(robot.model, robot.data)
        left, right = (
            Pose(
                robot.placement(f).translation.copy(),
                matrix_to_quat_xyzw(robot.placement(f).rotation),
            )
            for f in self._sole_ids
        )
        record = EstimatedStateRecord(
            readings.t,
            Pose(gt.p_world_base.copy(), q[3:7].copy()),
            R @ gt.v_base,
            R @ gt.omega_base,
            robot.data.com[0].copy(),
            robot.data.vcom[0].copy(),
            (left, right),
            contact,
        )
        return BaseState(q, v, contact, wrenches, record)


__all__ = ["BaseState", "BaseStateEstimator"]
