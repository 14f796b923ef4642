"""`NativeBaseStateEstimator`: the base-state estimator (estimation/base_state.py) in the kernel.

`BaseStateEstimator.__init__` stays the one place that reads the sensor offsets from the model;
this subclass hands them to `wbc_kernel.cpp`, whose `wbc_estimate` does what
`BaseStateEstimator.step` does (IMU orientation, leg odometry with re-anchoring at contact changes,
F/T contacts with hysteresis) in one call. Ground truth (`use_ground_truth`) and the error report
of non-finite input stay in Python.
"""

from __future__ import annotations

import ctypes

import numpy as np

from walkman_locomotion.control.wbc.native.kernel import Kernel
from walkman_locomotion.estimation.base_state import BaseState, BaseStateEstimator
from walkman_locomotion.estimation.config import EstimatorConfig
from walkman_locomotion.exceptions import EstimationError
from walkman_locomotion.model.robot_model import RobotModel
from walkman_msgs_py.records import EstimatedStateRecord, Pose, SensorReadings


class NativeBaseStateEstimator(BaseStateEstimator):
    """`BaseStateEstimator` whose tick runs in the compiled kernel (same results)."""

    def __init__(
        self, config: EstimatorConfig, robot: RobotModel, dt: float, library: ctypes.CDLL
    ) -> None:
        """As `BaseStateEstimator`, with the loaded kernel library (`kernel.load()`)."""
        super().__init__(config, robot, dt)
        self._kernel = kernel = Kernel(library, robot.model, 0, self._sole_ids)
        kernel.set({
            "est_X_feet": self._X_feet, "est_on_force": config.contact_on_force,
            "est_off_force": config.contact_off_force, "est_dt": dt, "est_alpha": self._alpha,
            "est_quat_imu_base": self._quat_imu_base.coeffs(),
            "est_R_base_imu": self._R_base_imu,
        })  # fmt: skip
        n_in, n_out = kernel.sizes[7:9]
        self._in, self._out = np.zeros(n_in), np.zeros(n_out)
        self._in_ptr, self._out_ptr = self._in.ctypes.data, self._out.ctypes.data

    def reset(self) -> None:
        """Forget odom: the next step re-initialises it from the soles."""
        super().reset()
        self._kernel.lib.wbc_estimator_reset(self._kernel.handle)

    def step(self, readings: SensorReadings) -> BaseState:
        """As `BaseStateEstimator.step` (same errors)."""
        if self.config.use_ground_truth:
            return super().step(readings)
        q_j, v_j = self.joints(readings)
        imu, lf, rf = readings.imu, readings.ft_left, readings.ft_right
        np.concatenate(
            (q_j, v_j, imu.quat_world_imu, imu.omega_imu, lf.force, lf.torque, rf.force,
             rf.torque), out=self._in)  # fmt: skip
        status = self._kernel.estimate(self._in_ptr, self._out_ptr)
        if status == 1:  # not finite: the Python estimator names the sensors (and raises)
            return super().step(readings)
        if status != 0:
            raise EstimationError(f"native estimator: {self._kernel.error}")
        robot = self.robot
        nq, nv = robot.nq, robot.nv
        out = self._out.copy()  # the state's (and its record's) arrays: views of one copy
        contact = (bool(out[nq + nv]), bool(out[nq + nv + 1]))
        self.contacts.contact = contact
        wrenches = out[nq + nv + 2 : nq + nv + 14].reshape(2, 6)
        t = readings.t
        return BaseState(
            out[:nq], out[nq : nq + nv], contact, wrenches,
            make_record=lambda: self._record(t, out[nq + nv + 14 :], contact),
        )  # fmt: skip

    @staticmethod
    def _record(t: float, o: np.ndarray, contact: tuple[bool, bool]) -> EstimatedStateRecord:
        """The record from the kernel's output after the wrenches (layout: wbc_kernel.cpp)."""
        return EstimatedStateRecord(
            t,
            Pose(o[:3], o[3:7]),
            o[7:10],
            o[10:13],
            o[13:16],
            o[16:19],
            (Pose(o[19:22], o[22:26]), Pose(o[26:29], o[29:33])),
            contact,
        )


__all__ = ["NativeBaseStateEstimator"]
