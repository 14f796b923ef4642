"""Contact force distribution task (thesis Eq. 5.18), rows divided by m g.

`distribute_by_distance` gives the thesis' §5.3.2 distribution: each contact foot carries a share of
the weight inversely proportional to the horizontal distance between the CoM and its sole centre,
with the CoP at the sole centre. Those are the rows of f_z and of the moments, A = [0, I],
b = lambda_des.

The tangential rows do not pull each foot's f_x, f_y to zero (that splits the horizontal force the
CoM task asks for equally between the feet, whatever their load: under a side push the unloading
foot then reaches its friction limit while the loaded one uses a tenth of its own). They split the
total tangential force in proportion to the feet's normal forces instead,

    f_t,i - s_i (f_t,l + f_t,r) = 0,   s_i = f_z,i / (f_z,l + f_z,r)   (last tick's solution),

so both feet use the same fraction of their friction cone, the one of the whole robot. The shares
are lagged by one control period (the rows stay linear in X); without a previous solution they are
the distance shares.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from walkman_locomotion.control.wbc.tasks.task import Task, TaskContext, WbcTargets


def distribute_by_distance(
    p_com: np.ndarray,
    centers_world: tuple[np.ndarray, np.ndarray],
    contact: tuple[bool, bool],
    weight: float,
) -> tuple[float, float]:
    """Vertical force [N] per foot: share_i = d_other / (d_left + d_right), all on one contact foot.

    Args:
        p_com: CoM [m], (3,).
        centers_world: sole rectangle centres in the world [m], (3,) each.
        contact: which feet are in contact.
        weight: total vertical force to distribute [N].
    """
    if contact[0] and contact[1]:
        d_l = math.hypot(p_com[0] - centers_world[0][0], p_com[1] - centers_world[0][1])
        d_r = math.hypot(p_com[0] - centers_world[1][0], p_com[1] - centers_world[1][1])
        share_l = 0.5 if d_l + d_r < 1e-9 else d_r / (d_l + d_r)
        return weight * share_l, weight * (1.0 - share_l)
    return (weight if contact[0] else 0.0), (weight if contact[1] else 0.0)


class ForceDistributionTask(Task):
    """Both feet's wrenches (12 rows, [f; m] left then right, sole frames) towards the distribution.

    Attributes:
        centers_local: sole rectangle centres in the sole frames [m].
        wrench_des: the desired wrenches (12,) [N, N m] (tangential entries 0: split rows).
        shares: (left, right) tangential shares s_i of the last fill.
        sqrt_w_split: sqrt of the tangential split rows' weight.
    """

    def __init__(
        self,
        centers_local: tuple[np.ndarray, np.ndarray],
        weight: float,
        weight_tangential: float | None = None,
    ) -> None:
        """centers_local: sole rectangle centres in the sole frames [m]; weights [-].

        weight_tangential: of the tangential split rows (default: `weight`).
        """
        self.name, self.dim, self.error = "force", 12, 0.0
        self.centers_local = centers_local
        self.wrench_des = np.zeros(12)
        self.shares = (0.5, 0.5)
        self.sqrt_w = float(np.sqrt(weight))
        w_t = weight if weight_tangential is None else weight_tangential
        self.sqrt_w_split = float(np.sqrt(w_t))
        # rows f_z, m of a foot from its sole's world z axis (R^T e_z = R[2]) and desired f_z:
        # [f_z; m] = f_z [R[2]_z; c x R[2]] = f_z X_c R[2]
        self._X_c = tuple(np.vstack((np.eye(3)[2:], pin.skew(c))) for c in centers_local)
        self._scale = 0.0  # sqrt(w) / (m g), sqrt(w_t) / (m g) and m g, set at the first fill
        self._split = 0.0
        self._weight = 0.0

    def fill(self, ctx: TaskContext, targets: WbcTargets, A: np.ndarray, b: np.ndarray) -> None:  # noqa: N803
        """b: the desired f_z and moments of each foot (sole frames, origin); tangential rows split.

        The f_z and moment rows are constant ([0, I] / m g); the tangential rows f_t,i - s_i
        (f_t,l + f_t,r) change with the shares (8 entries), their b is 0 (module docstring).
        """
        robot, nv = ctx.robot, ctx.robot.nv
        if not self._weight:
            self._weight = weight = robot.mass * -robot.gravity[2]
            self._scale, self._split = self.sqrt_w / weight, self.sqrt_w_split / weight
            A[:] = 0.0
            A[:, nv : nv + 12] = self._scale * np.eye(12)
            b[:] = 0.0
        weight = self._weight
        T_l, T_r = ctx.soles  # noqa: N806
        R_l, R_r = T_l.rotation, T_r.rotation  # noqa: N806
        contact = targets.contact
        centers = (T_l.act(self.centers_local[0]), T_r.act(self.centers_local[1]))
        fz = distribute_by_distance(ctx.p_com, centers, contact, weight)
        w = self.wrench_des
        np.multiply(self._X_c[0].dot(R_l[2]), fz[0], out=w[2:6])
        np.multiply(self._X_c[1].dot(R_r[2]), fz[1], out=w[8:12])
        np.multiply(w, self._scale, out=b)
        # shares from the last solution's normal forces (ctx.wrenches), else from the distance
        if contact[0] and contact[1]:
            prev = ctx.wrenches
            load_l, load_r = max(float(prev[0, 2]), 0.0), max(float(prev[1, 2]), 0.0)
            if load_l + load_r <= 0.0:
                load_l, load_r = fz
            s_l = load_l / (load_l + load_r) if load_l + load_r > 0.0 else 0.5
        else:
            s_l = 1.0 if contact[0] else 0.0
        s_r = 1.0 - s_l
        a, c = self._split * s_r, self._split * s_l
        j = nv + 6  # rows f_t,l: s_r f_t,l - s_l f_t,r;  f_t,r: s_l f_t,r - s_r f_t,l
        A[0, nv] = A[1, nv + 1] = a
        A[0, j] = A[1, j + 1] = -c
        A[6, j] = A[7, j + 1] = c
        A[6, nv] = A[7, nv + 1] = -a
        self.shares = (s_l, s_r)
