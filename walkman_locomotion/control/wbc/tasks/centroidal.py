"""Centroidal momentum rate task (thesis Eq. 5.12-5.15).

    A_H = [A_G, 0] / m,   b_H = ([P_dot_ref; L_dot_ref] - dA_G/dt v) / m,
    P_dot_ref = m (C_ddot_des + kp (C_des - C) + kd (C_dot_des - C_dot)),   L_dot_ref = -kd_L L,

i.e. a PD on the CoM with feed-forward acceleration and a damping of the centroidal angular
momentum towards zero. Rows are divided by the mass m so the weights read in m/s^2.
"""

from __future__ import annotations

import math

import numpy as np

from walkman_locomotion.control.wbc.tasks.task import Task, TaskContext, WbcTargets


class CentroidalMomentumTask(Task):
    """Linear momentum (CoM) and angular momentum rate of change (6 rows).

    Attributes:
        kp, kd: CoM PD gains [1/s^2], [1/s].  kd_angular: angular momentum damping [1/s].
        angular_momentum: centroidal angular momentum L [N m s] (3,) at the last fill.
    """

    def __init__(
        self,
        kp: float,
        kd: float,
        kd_angular: float,
        w_xy: float,
        w_z: float,
        w_angular: float,
        w_y: float | None = None,
    ) -> None:
        """Gains [1/s^2], [1/s] and row weights [-].

        The weights are of the horizontal (lateral: `w_y`, default `w_xy`), vertical and angular
        rows.
        """
        self.name, self.dim, self.error = "com", 6, 0.0
        self.kp, self.kd, self.kd_angular = kp, kd, kd_angular
        w_y = w_xy if w_y is None else w_y
        self.sqrt_w = np.sqrt([w_xy, w_y, w_z, w_angular, w_angular, w_angular])
        self._col: np.ndarray | None = None  # sqrt(w) / m, as a column
        self._ref = np.zeros(6)
        self.angular_momentum = np.zeros(3)

    def fill(self, ctx: TaskContext, targets: WbcTargets, A: np.ndarray, b: np.ndarray) -> None:  # noqa: N803
        """Rows [A_G / m, 0] = a_ref - dA_G v / m (see module docstring)."""
        robot, nv = ctx.robot, ctx.robot.nv
        if self._col is None:  # the contact-wrench columns stay zero
            A[:] = 0.0
            self._col = (self.sqrt_w / robot.mass)[:, None]
            self._sw_m = self.sqrt_w / robot.mass
            self._kd_L = -self.kd_angular * self.sqrt_w[3:] / robot.mass  # noqa: N806
            self._w_list = self.sqrt_w[:3].tolist()
        # 3-vectors in plain floats: on them numpy's per-call overhead exceeds the arithmetic
        data, kp, kd = robot.data, self.kp, self.kd
        p_des, v_des, a_des = targets.p_com.tolist(), targets.v_com.tolist(), targets.a_com.tolist()
        p, v = ctx.p_com.tolist(), ctx.v_com.tolist()
        e = [p_des[0] - p[0], p_des[1] - p[1], p_des[2] - p[2]]
        w = self._w_list  # sqrt(w) of the linear rows
        ref = self._ref
        ref[:3] = [
            w[0] * (a_des[0] + kp * e[0] + kd * (v_des[0] - v[0])),
            w[1] * (a_des[1] + kp * e[1] + kd * (v_des[1] - v[1])),
            w[2] * (a_des[2] + kp * e[2] + kd * (v_des[2] - v[2])),
        ]
        h_ang = data.hg.angular
        np.multiply(h_ang, self._kd_L, out=ref[3:])  # sqrt(w) (-kd_L L) / m
        np.multiply(data.dAg.dot(ctx.v), self._sw_m, out=b)
        np.subtract(ref, b, out=b)
        np.multiply(data.Ag, self._col, out=A[:, :nv])
        self.error = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        self.angular_momentum = h_ang.copy()
