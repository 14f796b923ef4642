"""Joint torque task (thesis Eq. 5.19), rows divided by the torque limits.

    A_tau = S [M, -J_c^T] / tau_max,   b_tau = (tau_des - S h) / tau_max

(the thesis prints +J_c^T; with the EoM (5.5) tau = S (M q_ddot + h - J_c^T lambda), hence the
minus sign). With tau_des = 0 it minimises the joint torques, a regularisation of the solution.
"""

from __future__ import annotations

import numpy as np

from walkman_locomotion.control.wbc.tasks.task import Task, TaskContext, WbcTargets


class JointTorqueTask(Task):
    """One row per actuated joint; the affine torque map comes from the QP (TaskContext).

    Attributes:
        row_scale: sqrt(w) / tau_max per row (nj,).  tau_des: the desired torques [N m] (nj,).
    """

    def __init__(self, tau_max: np.ndarray, weight: float | np.ndarray) -> None:
        """tau_max: (nj,) [N m]; weight [-], one or per joint (nj,)."""
        self.name, self.dim, self.error = "torque", len(tau_max), 0.0
        self.row_scale = np.sqrt(weight) / np.maximum(np.asarray(tau_max, dtype=float), 1e-6)
        self._col = self.row_scale[:, None]
        self.tau_des = np.zeros(len(tau_max))

    def fill(self, ctx: TaskContext, targets: WbcTargets, A: np.ndarray, b: np.ndarray) -> None:  # noqa: N803
        """Rows scale (tau_map X) = scale (tau_des - tau_bias)."""
        s = self.row_scale
        np.multiply(ctx.tau_map, self._col, out=A)
        np.subtract(self.tau_des, ctx.tau_bias, out=b)
        b *= s
