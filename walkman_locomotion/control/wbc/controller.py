"""The whole-body torque controller of the thesis (§5.3 + App. A): estimator -> QP -> joint command.

One tick, `WholeBodyController.command(readings, reference)` (then `report()`: diagnostics and
estimate, off the command's critical path; `step` does both):

1. `BaseStateEstimator`: floating base from IMU + leg odometry, contacts from F/T (odom)
   (`config.native`: in the compiled kernel, `control/wbc/native/`, as step 2).
2. (`early_touchdown`: a descending swing foot the F/T finds loaded is a contact.)
   `RobotModel.update` at the estimate, then `WbcQP.solve` for [q_ddot, lambda] and tau (5.5-5.19)
   (`config.native`: both in the compiled kernel, `control/wbc/native/`, when it is built).
3. `JointCommandIntegrator`: tau_ref = tau, q_ref / v_ref integrated from q_ddot (App. A).

Without a reference it holds the initial stance: the CoM over the centre of the two soles at its
initial height, the feet where they stood, the pelvis upright with the feet's mean yaw.
Failures never reach the robot as NaN: an `InfeasibleQP` holds the last feed-forward torque around
the measured posture (then damps after `fallback_ticks`), bad input does the same, and both are
reported in the diagnostics.
"""

from __future__ import annotations

import logging
import math
import time
from typing import Any

import numpy as np
import pinocchio as pin

import walkman_description as wd
from walkman_locomotion.control.wbc.actuation_delay import carried_state
from walkman_locomotion.control.wbc.config import WbcConfig
from walkman_locomotion.control.wbc.contact_geometry import cop_world, zmp_of_world_wrenches
from walkman_locomotion.control.wbc.early_touchdown import EarlyTouchdown
from walkman_locomotion.control.wbc.joint_command import JointCommandIntegrator
from walkman_locomotion.control.wbc.native import kernel as native_kernel
from walkman_locomotion.control.wbc.native.estimator import NativeBaseStateEstimator
from walkman_locomotion.control.wbc.native.qp import NativeWbcQP
from walkman_locomotion.control.wbc.qp import WbcQP, WbcSolution
from walkman_locomotion.control.wbc.reference_extrapolation import advanced
from walkman_locomotion.control.wbc.stance import StanceHold
from walkman_locomotion.control.wbc.tasks import WbcTargets, with_joints
from walkman_locomotion.estimation.base_state import BaseState, BaseStateEstimator
from walkman_locomotion.exceptions import InfeasibleQP, WalkmanError
from walkman_locomotion.failure_log import FailureLog
from walkman_locomotion.model.robot_model import RobotModel
from walkman_msgs_py.frames import quat_xyzw_to_matrix
from walkman_msgs_py.records import (
    INPUT_REJECTED,
    NO_REFERENCE,
    OK,
    QP_FAILED,
    EstimatedStateRecord,
    JointCommandRecord,
    LocomotionReferenceRecord,
    Pose,
    SensorReadings,
    WbcDiagnosticsRecord,
)

_log = logging.getLogger(__name__)


def reference_is_finite(reference: LocomotionReferenceRecord) -> bool:
    """True if every number of the reference is finite (one reduction over all of them)."""
    parts = [reference.p_com, reference.v_com, reference.a_com, reference.quat_base]
    for foot in reference.feet:
        parts += [foot.pose.position, foot.pose.quat, foot.velocity, foot.acceleration]
    total = float(np.concatenate(parts).sum())
    return math.isfinite(total) and float(np.dot(reference.quat_base, reference.quat_base)) > 1e-6


class WholeBodyController:
    """Estimator + whole-body QP + App. A joint command, one `step` per control tick.

    Attributes:
        config: the configuration.
        robot: the QP's model (state of the last tick).
        estimator: the base-state estimator.
        qp: the whole-body QP.
        joint: the App. A command integrator.
        stance: what is held without a reference (set at the first tick).
        early_touchdown: swing feet landed before their schedule (`config.early_touchdown`).
        last_solution: the last successful QP solution (None before).
        last_error: the last error caught (InfeasibleQP carries its problem), None before.
    """

    config: WbcConfig
    robot: RobotModel
    estimator: BaseStateEstimator
    qp: WbcQP
    joint: JointCommandIntegrator
    stance: StanceHold | None
    early_touchdown: EarlyTouchdown
    last_solution: WbcSolution | None
    last_error: WalkmanError | None

    def __init__(self, config: WbcConfig, model: pin.Model | None = None) -> None:
        """Build for `config.variant` (model loaded from walkman_description if not given)."""
        foot = (float(config.foot_size[0]), float(config.foot_size[1]))
        model = wd.load_pinocchio(config.variant, foot) if model is None else model
        robot = RobotModel(model)
        rects = (wd.sole_rectangle("left", foot), wd.sole_rectangle("right", foot))
        posture = wd.standing_posture(config.variant)
        self.config, self.robot = config, robot
        library = native_kernel.load() if config.native else None
        self.estimator = (
            BaseStateEstimator(config.estimator, RobotModel(model), config.joint.dt)
            if library is None
            else NativeBaseStateEstimator(
                config.estimator, RobotModel(model), config.joint.dt, library)
        )  # fmt: skip
        self.qp = (
            WbcQP(config.qp, robot, rects) if library is None
            else NativeWbcQP(config.qp, robot, rects, library)
        )  # fmt: skip
        self.joint = JointCommandIntegrator(
            config.joint, robot.joint_names, np.array(model.damping[6:])
        )
        if isinstance(self.qp, NativeWbcQP) and config.joint.reset_gain >= 1.0:
            self.qp.integrate_command(config.joint.dt, self.joint.damping)
        self.stance = None
        self.early_touchdown = EarlyTouchdown()
        self.last_solution = None
        self.last_error = None
        left, right = (np.array([(r[0] + r[1]) / 2, (r[2] + r[3]) / 2, 0.0]) for r in rects)
        self._centers_local = (left, right)
        self._q_posture = with_joints(
            robot.joint_names,
            np.array([posture.get(n, 0.0) for n in robot.joint_names]),
            config.posture_joints,
            config.posture_angles,
            "posture_joints",
        )
        self._failures = 0
        self._last_estimate: EstimatedStateRecord | None = None
        self._last_reference: LocomotionReferenceRecord | None = None
        self._last_targets: WbcTargets | None = None  # of _last_reference
        self._failure_log = FailureLog(_log, "ticks")
        self._pending: tuple[Any, ...] | None = None  # what `report` needs of the last `command`

    # -- targets ----------------------------------------------------------------------------------

    def _targets(
        self, reference: LocomotionReferenceRecord, R_base: np.ndarray | None = None
    ) -> WbcTargets:
        """The QP's targets of `reference` (`R_base`: its pelvis orientation, if known)."""
        return WbcTargets(
            reference.p_com,
            reference.v_com,
            reference.a_com,
            quat_xyzw_to_matrix(reference.quat_base) if R_base is None else R_base,
            reference.feet,
            reference.contact,
            self._q_posture,
            reference.p_zmp,
        )

    def _screened(
        self, reference: LocomotionReferenceRecord | None
    ) -> tuple[LocomotionReferenceRecord | None, bool]:
        """The reference to follow this tick, and whether the one received was rejected.

        A non-finite reference is dropped and the last good one (or the stance, None) is kept;
        the record of the last tick again (planners publish slower) was checked then.
        """
        if reference is not None and reference is self._last_reference:
            return reference, False
        if reference is not None and not reference_is_finite(reference):
            return self._last_reference, True
        self._last_reference, self._last_targets = reference, None
        return reference, False

    def _tick_targets(
        self,
        reference: LocomotionReferenceRecord | None,
        stance: StanceHold,
        contact: tuple[bool, bool],
        t_acts: float,
    ) -> WbcTargets:
        """The QP's targets at t_acts, when the command acts [s].

        The reference's (made once per record), carried to t_acts by `reference_extrapolation`
        (control/wbc/reference_extrapolation.py) and with early touch-downs as contacts; without a
        reference, the stance held.
        """
        if reference is None:
            return stance.at(t_acts)
        if self._last_targets is None:
            self._last_targets = self._targets(reference)
        targets = self._last_targets
        horizon = self.config.reference_extrapolation
        if horizon > 0.0 and reference.t < t_acts:  # carried to when the command acts
            targets = self._targets(advanced(reference, t_acts, horizon), targets.R_base)
        if self.config.early_touchdown:
            targets = self.early_touchdown.apply(targets, contact)
        return targets

    # -- the tick ---------------------------------------------------------------------------------

    def step(
        self, readings: SensorReadings, reference: LocomotionReferenceRecord | None = None
    ) -> tuple[JointCommandRecord, WbcDiagnosticsRecord, EstimatedStateRecord]:
        """One control tick: `command`, then `report`.

        Returns:
            (joint command stamped t, diagnostics, estimated state).
        """
        command = self.command(readings, reference)
        return (command, *self.report())

    def command(
        self, readings: SensorReadings, reference: LocomotionReferenceRecord | None = None
    ) -> JointCommandRecord:
        """The tick's command (state in -> command out); its diagnostics come from `report`.

        Args:
            readings: the robot's sensors at stamp t.
            reference: the planners' latest reference (odom), or None to hold the initial stance.

        Returns:
            The joint command stamped t. Never raises a WalkmanError: failures give a safe
            command (and a diagnostics status).
        """
        t0 = time.perf_counter()
        try:
            state = self.estimator.step(readings)
        except WalkmanError as exc:
            self.last_error = exc.with_traceback(None)  # no frames kept alive: a leak at exit
            return self._fallback(readings, INPUT_REJECTED, f"input rejected: {exc}")
        if self.stance is None:
            c = self.config
            self.stance = StanceHold(
                state.record,
                self._centers_local,
                self._q_posture,
                c.stance_transition,
                c.sway_amplitude,
                c.sway_frequency,
                c.sway_ramp,
            )
        reference, rejected = self._screened(reference)
        delay = self.config.actuation_delay
        t_acts = readings.t + delay  # when this command acts
        q, v = state.q, state.v
        if delay > 0.0 and self.last_solution is not None:  # the state it acts on
            q, v = carried_state(self.robot.model, q, v, self.last_solution.a, delay)
        targets = self._tick_targets(reference, self.stance, state.contact, t_acts)
        self.qp.update_model(q, v)
        t1 = time.perf_counter()
        try:
            sol = self.qp.solve(q, v, targets)
        except InfeasibleQP as exc:
            self.last_error = exc.with_traceback(None)  # no frames kept alive: a leak at exit
            self._failures += 1
            return self._fallback(readings, QP_FAILED, str(exc), state)
        self._failures = 0
        self.last_solution = sol
        cmd = self.joint.command(readings.t, q[7:], v[6:], sol.a[6:], sol.tau, sol.command)
        status, message = (
            (OK, "") if reference is not None else (NO_REFERENCE, "holding the initial stance")
        )
        if rejected:
            status, message = INPUT_REJECTED, "non-finite reference dropped"
        self._pending = (
            readings.t, state, targets, sol, status, message, t1 - t0 + sol.dynamics_time
        )  # fmt: skip
        return cmd

    def report(self) -> tuple[WbcDiagnosticsRecord, EstimatedStateRecord]:
        """Diagnostics and estimated state of the last `command` (kept off its critical path).

        Measured and desired (QP) CoP per sole and ZMP, world axes (contact_geometry).
        """
        pending = self._pending
        if pending is None:
            raise RuntimeError("report() before any command()")
        if isinstance(pending[0], WbcDiagnosticsRecord):  # a fallback tick: made by _fallback
            return pending
        t, state, targets, sol, status, message, dynamics_time = pending
        T_l, T_r = self.qp.soles()  # noqa: N806 - valid until the next command()
        origins = (T_l.translation, T_r.translation)
        w_meas, w_qp = state.wrenches, sol.wrenches
        # world axes, at the sole origins: rows f_meas, m_meas, f_qp, m_qp per foot
        world = (
            np.concatenate((w_meas[0], w_qp[0])).reshape(4, 3).dot(T_l.rotation.T),
            np.concatenate((w_meas[1], w_qp[1])).reshape(4, 3).dot(T_r.rotation.T),
        )
        diag = WbcDiagnosticsRecord(
            t=t,
            status=status,
            message=message,
            dynamics_time=dynamics_time,
            assembly_time=sol.assembly_time,
            solve_time=sol.solve_time,
            qp_iterations=sol.iterations,
            task_names=sol.task_names,
            task_errors=sol.task_errors,
            com_position=state.record.p_com,
            com_desired=targets.p_com,
            cop_left=cop_world(T_l, w_meas[0]),
            cop_right=cop_world(T_r, w_meas[1]),
            cop_left_desired=cop_world(T_l, w_qp[0]),
            cop_right_desired=cop_world(T_r, w_qp[1]),
            zmp_measured=zmp_of_world_wrenches((world[0][:2], world[1][:2]), origins),
            zmp_desired=zmp_of_world_wrenches((world[0][2:], world[1][2:]), origins),
            wrench_left=world[0][2:].ravel(),
            wrench_right=world[1][2:].ravel(),
            contact=state.contact,
        )
        self._last_estimate = state.record
        return diag, state.record

    def _fallback(
        self, readings: SensorReadings, status: int, message: str, state: BaseState | None = None
    ) -> JointCommandRecord:
        """A safe command (never NaN), with diagnostics saying why for `report`.

        The reason is logged at most once a second.
        """
        t = readings.t
        self._failure_log.failed(t, f"wbc: {message}")
        joints: tuple[np.ndarray, np.ndarray] | None = None
        if state is not None:
            joints = (state.q[7:], state.v[6:])
        else:
            try:
                joints = self.estimator.joints(readings)
            except WalkmanError:
                joints = None
        if (
            joints is None
            or not math.isfinite(float(joints[0].sum() + joints[1].sum()))
            or self._failures > self.config.joint.fallback_ticks
        ):
            cmd = self.joint.damp(t)
        else:
            cmd = self.joint.hold(t, joints[0], joints[1])
        estimate = state.record if state is not None else self._last_estimate
        if estimate is None:
            estimate = EstimatedStateRecord(
                t,
                Pose(),
                np.zeros(3),
                np.zeros(3),
                np.zeros(3),
                np.zeros(3),
                (Pose(), Pose()),
                (False, False),
            )
        diag = WbcDiagnosticsRecord(
            t=t,
            status=status,
            message=message[:500],
            contact=estimate.contact,
            com_position=estimate.p_com,
        )
        self._pending = (diag, estimate)
        return cmd


__all__ = ["WholeBodyController", "reference_is_finite"]
