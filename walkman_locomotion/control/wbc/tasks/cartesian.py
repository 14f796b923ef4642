"""Cartesian motion tasks (thesis Eq. 5.16-5.17): swing-foot pose and pelvis orientation.

    A = [J, 0],  b = x_ddot_ref - J_dot v,
    x_ddot_ref = x_ddot_des + kp (x_des (-) x) + kd (x_dot_des - x_dot),

with J the frame Jacobian in LOCAL_WORLD_ALIGNED axes (world-aligned axes at the frame origin),
J_dot v the frame's classical acceleration at zero joint acceleration, and the orientation error
log3(R_des R^T) expressed in the world axes.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from walkman_locomotion.control.wbc.tasks.task import Task, TaskContext, WbcTargets
from walkman_locomotion.model.robot_model import WORLD_ALIGNED
from walkman_msgs_py.frames import quat_xyzw_to_matrix


class FootTask(Task):
    """6-D pose of a sole (6 rows), active only while the foot is not a contact of the targets."""

    def __init__(self, side: int, frame: int, kp: float, kd: float, weight: float) -> None:
        """side: records.LEFT/RIGHT; frame: sole frame id; gains [1/s^2], [1/s]; weight [-]."""
        self.name, self.dim, self.error = ("l_foot", "r_foot")[side], 6, 0.0
        self.side, self.frame, self.kp, self.kd = side, frame, kp, kd
        self.sqrt_w = float(np.sqrt(weight))
        self._zero = False

    def fill(self, ctx: TaskContext, targets: WbcTargets, A: np.ndarray, b: np.ndarray) -> None:  # noqa: N803
        """Rows of a swinging foot, zero rows for a contact foot."""
        if targets.contact[self.side]:
            if not self._zero:
                A[:] = 0.0
                b[:] = 0.0
                self._zero = True
            self.error = 0.0
            return
        self._zero = False
        robot, nv, sw = ctx.robot, ctx.robot.nv, self.sqrt_w
        target = targets.feet[self.side]
        T = robot.placement(self.frame)  # noqa: N806
        e = np.empty(6)
        e[:3] = target.pose.position - T.translation
        e[3:] = pin.log3(quat_xyzw_to_matrix(target.pose.quat) @ T.rotation.T)
        twist = robot.velocity(self.frame, WORLD_ALIGNED)
        a_ref = target.acceleration + self.kp * e + self.kd * (target.velocity - twist)
        A[:, :nv] = sw * robot.jacobian(self.frame, WORLD_ALIGNED)
        A[:, nv:] = 0.0
        b[:] = sw * (a_ref - robot.drift(self.frame, WORLD_ALIGNED))
        self.error = math.sqrt(e[:3].dot(e[:3]))


class OrientationTask(Task):
    """Orientation of a frame (3 rows), e.g. the pelvis kept upright (§5.3.2), world axes.

    For a frame on the floating base itself (the pelvis) the rows are exact and cheap:
    J_ang = [0, R, 0] and J_dot_ang v = 0 (d/dt (R omega) = R omega_dot since omega x omega = 0).
    """

    def __init__(
        self,
        frame: int,
        kp: float,
        kd: float,
        weight: float,
        name: str = "base",
        on_base: bool = False,
    ) -> None:
        """Frame id, gains [1/s^2], [1/s], weight [-].

        on_base: the frame is the floating base's own frame (axes of the free-flyer joint).
        """
        self.name, self.dim, self.error = name, 3, 0.0
        self.frame, self.kp, self.kd, self.on_base = frame, kp, kd, on_base
        self.sqrt_w = float(np.sqrt(weight))
        self._zeroed = False

    def fill(self, ctx: TaskContext, targets: WbcTargets, A: np.ndarray, b: np.ndarray) -> None:  # noqa: N803
        """Rows J_ang q_ddot = kp log3(R_des R^T) - kd omega - J_dot_ang v (omega_des = 0)."""
        robot, nv, sw = ctx.robot, ctx.robot.nv, self.sqrt_w
        R = robot.data.oMf[self.frame].rotation  # noqa: N806
        e = pin.log3(targets.R_base.dot(R.T))
        if self.on_base:
            if not self._zeroed:
                A[:] = 0.0
                self._zeroed = True
                self._kp, self._kd = sw * self.kp, -sw * self.kd
            np.multiply(R, sw, out=A[:, 3:6])
            np.multiply(R.dot(ctx.v[3:6]), self._kd, out=b)  # -kd omega, omega = R omega_local
            b += self._kp * e
        else:
            omega = robot.velocity(self.frame, WORLD_ALIGNED)[3:]
            A[:, :nv] = sw * robot.jacobian(self.frame, WORLD_ALIGNED)[3:]
            A[:, nv:] = 0.0
            b[:] = sw * (self.kp * e - self.kd * omega - robot.drift(self.frame, WORLD_ALIGNED)[3:])
        self.error = math.sqrt(e.dot(e))
