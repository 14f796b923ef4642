"""Ground-truth CoM and sole positions: the true pelvis pose plus the encoders, through Pinocchio.

Only for the report: the simulator publishes the pelvis pose (`/ground_truth/odom`) but not the
CoM or the feet, so they are recomputed here, in `world`, from the recorded joint angles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from walkman_locomotion.tools.report.series import Series


@dataclass(frozen=True)
class WorldKinematics:
    """True CoM and sole positions in `world` [m].

    Attributes:
        t: stamps [s], (N,).
        p_com: (N, 3).  p_left: (N, 3) l_sole.  p_right: (N, 3) r_sole.
    """

    t: np.ndarray
    p_com: np.ndarray
    p_left: np.ndarray
    p_right: np.ndarray


def match_stamps(t_a: np.ndarray, t_b: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs (i, j) with |t_a[i] - t_b[j]| <= tol, j nearest to i (both arrays sorted)."""
    if len(t_a) == 0 or len(t_b) == 0:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    j = (
        np.clip(np.searchsorted(t_b, t_a), 1, len(t_b) - 1)
        if len(t_b) > 1
        else np.zeros(len(t_a), int)
    )
    if len(t_b) > 1:
        left_closer = np.abs(t_a - t_b[j - 1]) <= np.abs(t_a - t_b[j])
        j = np.where(left_closer, j - 1, j)
    ok = np.abs(t_a - t_b[j]) <= tol
    return np.flatnonzero(ok), j[ok]


def world_kinematics(
    model: pin.Model, ground_truth: Series, joints: Series, tol: float = 5e-3
) -> WorldKinematics:
    """CoM and soles at the ground-truth samples that have joint states within `tol` [s].

    Args:
        model: free-flyer Pinocchio model with frames 'l_sole', 'r_sole'.
        ground_truth: /ground_truth/odom series (p_base, q_base xyzw).
        joints: /joint_states series (q, names).
        tol: stamp matching tolerance [s].
    """
    names = tuple(model.names[j] for j in range(2, model.njoints))
    column = {n: i for i, n in enumerate(joints.names)}
    order = np.array([column[n] for n in names], dtype=int)
    i_gt, i_js = match_stamps(ground_truth.t, joints.t, tol)
    data = model.createData()
    soles = (model.getFrameId("l_sole"), model.getFrameId("r_sole"))
    out = np.zeros((3, len(i_gt), 3))
    q = pin.neutral(model)
    for k, (a, b) in enumerate(zip(i_gt, i_js, strict=True)):
        q[:3] = ground_truth["p_base"][a]
        quat = ground_truth["q_base"][a]
        q[3:7] = quat / np.linalg.norm(quat)
        q[7:] = joints["q"][b][order]
        out[0, k] = pin.centerOfMass(model, data, q)
        pin.updateFramePlacements(model, data)  # centerOfMass ran the forward kinematics
        out[1, k] = data.oMf[soles[0]].translation
        out[2, k] = data.oMf[soles[1]].translation
    return WorldKinematics(ground_truth.t[i_gt], out[0], out[1], out[2])
