"""What every weighted QP task shares (Eq. 5.6): rows A_i X - b_i, already scaled by sqrt(w_i)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from walkman_locomotion.model.robot_model import RobotModel
from walkman_msgs_py.records import FootTarget


@dataclass(frozen=True)
class WbcTargets:
    """What the tasks track at one tick, in the estimator's frame (odom).

    Attributes:
        p_com, v_com, a_com: desired CoM position [m], velocity [m/s], acceleration [m/s^2], (3,).
        R_base: desired pelvis orientation (3, 3).
        feet: (left, right) desired sole poses, twists and accelerations (used when swinging).
        contact: (left, right) feet the QP treats as contacts (no slip, wrench allowed).
        q_posture: joint posture reference [rad], (nj,).
    """

    p_com: np.ndarray
    v_com: np.ndarray
    a_com: np.ndarray
    R_base: np.ndarray
    feet: tuple[FootTarget, FootTarget]
    contact: tuple[bool, bool]
    q_posture: np.ndarray
    p_zmp: np.ndarray = field(default_factory=lambda: np.zeros(3))


class TaskContext:
    """Quantities shared by the tasks at one tick, filled by the QP before the tasks run.

    Each is read from Pinocchio once per tick here rather than by every task that needs it (a
    Pinocchio attribute access costs about as much as a small numpy operation).

    Attributes:
        robot: the model, updated at (q, v).
        q: configuration (nq,).  v: velocity (nv,).
        sole_ids: frame ids of (l_sole, r_sole).
        J_feet: sole Jacobians, LOCAL, stacked left then right (12, nv).
        tau_map, tau_bias: joint torques as an affine map of X, tau = tau_map X + tau_bias (5.8).
        wrenches: the previous tick's solution wrenches (2, 6) (sole frames; zero before any).
        p_com, v_com: CoM position [m] and velocity [m/s] (3,), world (odom).
        soles: T_world_sole of (l_sole, r_sole).
    """

    robot: RobotModel
    q: np.ndarray
    v: np.ndarray
    sole_ids: tuple[int, int]
    J_feet: np.ndarray
    tau_map: np.ndarray
    tau_bias: np.ndarray
    wrenches: np.ndarray
    p_com: np.ndarray
    v_com: np.ndarray
    soles: tuple[pin.SE3, pin.SE3]

    def __init__(
        self,
        robot: RobotModel,
        sole_ids: tuple[int, int],
        n_x: int,
        tau_map: np.ndarray | None = None,
    ) -> None:
        """Preallocate for a robot and the decision vector size n_x.

        tau_map: (nj, n_x) storage to use for the torque map (e.g. the QP's torque-limit rows).
        """
        self.robot, self.sole_ids = robot, sole_ids
        self.q = np.zeros(robot.nq)
        self.v = np.zeros(robot.nv)
        self.J_feet = np.zeros((12, robot.nv))
        self.tau_map = np.zeros((robot.nj, n_x)) if tau_map is None else tau_map
        self.tau_bias = np.zeros(robot.nj)
        self.wrenches = np.zeros((2, 6))
        self.p_com = np.zeros(3)
        self.v_com = np.zeros(3)
        self.soles = (pin.SE3.Identity(), pin.SE3.Identity())


class Task:
    """A weighted least-squares task: `fill` writes sqrt(w) (A_i, b_i) into preallocated rows.

    Attributes:
        name: label for diagnostics.
        dim: number of rows.
        error: norm of the task's tracking error at the last `fill` (units of the task).
        sqrt_w: the square root of the task's weight (one, or one per row): its rows' scale
            (read by the compiled kernel, control/wbc/native/, along with the gains).
    """

    name: str
    dim: int
    error: float

    def fill(self, ctx: TaskContext, targets: WbcTargets, A: np.ndarray, b: np.ndarray) -> None:  # noqa: N803
        """Write the weighted rows into the views A (dim, n_x) and b (dim,)."""
        raise NotImplementedError
