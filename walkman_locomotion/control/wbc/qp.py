"""The whole-body torque-control QP of the thesis (§5.3.1, Eq. 5.5-5.19), on proxsuite dense.

Decision vector X = [q_ddot (nv), lambda_l (6), lambda_r (6)], one wrench [f; m] per sole, in the
sole frame at its origin (ground on foot). The problem is built once with fixed dimensions:

    min_X  sum_i w_i/2 ||A_i X - b_i||^2 + eps/2 ||D X||^2                                (5.6)
    s.t.   M_f q_ddot + h_f = J_cf^T lambda                   floating-base rows          (5.7)
           J_c,i q_ddot + J_dot_c,i v = -k_c J_c,i v          sole i in contact           (5.9)
           lambda_i = 0                                       sole i swinging
           tau_min <= S (M q_ddot + h - J_c^T lambda) <= tau_max                          (5.8)
           |f_x|, |f_y| <= mu_p f_z,  |m_z| <= mu_p r f_z                                 (5.10)
           x_min <= -m_y / f_z <= x_max,  y_min <= m_x / f_z <= y_max   (CoP in the sole) (5.11)
           f_z >= f_min                                       sole i in contact
           (-sqrt(2 B (q - q_min)) - v) / D <= q_ddot_j <= (sqrt(2 B (q_max - q)) - v) / D
                    (joint limits, with `joint_limit_horizon` D > 0: stoppable at braking B)

The friction pyramid (5.10) is inscribed in the cone |f_t| <= mu_qp f_z (mu_p = mu_qp / sqrt 2: the
thesis' pyramid of half-width mu is circumscribed and lets |f_t| reach sqrt(2) mu f_z along its
edges), and mu_qp = `friction_margin` x mu keeps a margin to the contact's mu for what the realised
wrench does differently from lambda (model error, estimation lag); see `WbcQpConfig`.
(The thesis writes the CoP bound as d_x <= m_y / f_z, d_y <= -m_x / f_z, the convention of the
wrench the foot applies; here lambda is the ground's wrench on the foot, hence the signs.)
The contact-wrench rows (friction, CoP, unilaterality) are constant matrices in the sole frames;
a swinging foot only gets its bounds opened. The weighted tasks (`control/wbc/tasks/`, stacked rows
scaled by sqrt(w_i), H = sum w_i A_i^T A_i + eps D^2, D = diag(1, ..., 1, 1 / (m g), ...)
normalising lambda as the tasks do) are: centroidal momentum rate with a CoM PD (5.12-5.15),
pelvis orientation and swing-foot poses (5.16-5.17), joint posture, contact force distribution by
foot-CoM distance (5.18) and joint torque (5.19). proxsuite: initial-guess mode set before `init`
(0.8.0 segfaulted otherwise), `update` + warm-started `solve` each tick, one cold retry on failure
(a cold solve starts from the equality-constrained guess, not from the failed result)
(while failing, one cold solve a tick; iterations capped: a failing tick stays short).
By default proxsuite solves the problem over the equalities' null space, X = X_0 + Z z
(`equality_elimination`), and the full problem only where the equalities lose rank.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import proxsuite

from walkman_locomotion.control.wbc.config import WbcQpConfig
from walkman_locomotion.control.wbc.contact_geometry import WRENCH_ROWS, contact_wrench_rows
from walkman_locomotion.control.wbc.equality_elimination import EqualityElimination
from walkman_locomotion.control.wbc.tasks import (
    CentroidalMomentumTask,
    FootTask,
    ForceDistributionTask,
    JointTorqueTask,
    OrientationTask,
    PostureTask,
    Task,
    TaskContext,
    WbcTargets,
    per_joint,
    with_joints,
)
from walkman_locomotion.exceptions import InfeasibleQP
from walkman_locomotion.model.robot_model import LOCAL, RobotModel
from walkman_locomotion.proxsuite_restart import EQUALITY_CONSTRAINED, solve_from_scratch
from walkman_msgs_py import frames

_INF = 1e20  # proxsuite's "no bound"
_SOLVED = proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
_WARM = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
_WRENCH_ROWS = WRENCH_ROWS  # per foot: 4 friction, 4 CoP, 2 yaw, 1 normal force


@dataclass(frozen=True)
class WbcSolution:
    """One solved tick.

    Attributes:
        a: generalized acceleration q_ddot (nv,).
        wrenches: (2, 6) ground wrench on each sole [f (N); m (N m)], sole frame, at its origin.
        tau: joint torques [N m] (nj,) (Eq. 5.8).
        iterations: solver iterations.
        assembly_time, solve_time: [s].
        task_names, task_errors: per task, the norm of its tracking error.
        dynamics_time: [s] of the model update inside `solve` (native kernel; 0: done before).
        command: (q_ref, v_ref, tau_ref) of App. A, when the solver integrated them (the native
            kernel, `NativeWbcQP.integrate_command`), else None.
    """

    a: np.ndarray
    wrenches: np.ndarray
    tau: np.ndarray
    iterations: int
    assembly_time: float
    solve_time: float
    task_names: tuple[str, ...]
    task_errors: np.ndarray
    dynamics_time: float = 0.0
    command: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None


class WbcQP:
    """Weighted whole-body QP, built once for a robot, updated and warm-started every tick.

    Attributes:
        config: weights, gains and contact model.
        robot: the model (its state is set by the caller with `RobotModel.update`).
        tasks: the weighted tasks, in stacking order.
        n_x, n_eq, n_in: decision, equality and inequality sizes.
        rectangles: CoP bounds (x_min, x_max, y_min, y_max) of each sole, margin applied [m].
        sole_ids: frame ids of (l_sole, r_sole).
    """

    config: WbcQpConfig
    robot: RobotModel
    tasks: tuple[Task, ...]
    n_x: int
    n_eq: int
    n_in: int
    rectangles: tuple[tuple[float, float, float, float], tuple[float, float, float, float]]
    sole_ids: tuple[int, int]

    def __init__(
        self,
        config: WbcQpConfig,
        robot: RobotModel,
        sole_rectangles: tuple[
            tuple[float, float, float, float], tuple[float, float, float, float]
        ],
    ) -> None:
        """Build the tasks and the proxsuite problem.

        Args:
            config: QP configuration.
            robot: the robot model.
            sole_rectangles: support rectangle of the left and right sole in its frame [m]
                (walkman_description.sole_rectangle).
        """
        nv, nj = robot.nv, robot.nj
        n_limits = nj if config.joint_limit_horizon > 0.0 else 0
        n_x, n_eq, n_in = nv + 12, 18, nj + 2 * _WRENCH_ROWS + n_limits
        sole_ids = (robot.frame_id(frames.LEFT_SOLE), robot.frame_id(frames.RIGHT_SOLE))
        m = config.cop_margin
        rects = tuple((r[0] + m, r[1] - m, r[2] + m, r[3] - m) for r in sole_rectangles)
        tasks = _build_tasks(config, robot, sole_ids, sole_rectangles)
        rows = np.cumsum([0] + [t.dim for t in tasks])
        C = _inequality_matrix(config, nv, nj, n_x, n_in, rects, n_limits)  # noqa: N806
        self.config, self.robot, self.tasks = config, robot, tasks
        self.n_x, self.n_eq, self.n_in = n_x, n_eq, n_in
        self.rectangles = (rects[0], rects[1])
        self.sole_ids = sole_ids
        # the torque map tau = tau_map X + tau_bias is the torque-limit rows of C itself (5.8)
        self._ctx = TaskContext(robot, sole_ids, n_x, tau_map=C[:nj])
        self._T = np.zeros((rows[-1], n_x))  # stacked weighted task rows
        self._r = np.zeros(rows[-1])
        self._H = np.zeros((n_x, n_x))
        self._g = np.zeros(n_x)
        self._A = np.zeros((n_eq, n_x))
        self._b = np.zeros(n_eq)
        self._C = C
        self._l = np.full(n_in, -_INF)
        self._u = np.full(n_in, _INF)
        self._reg = _regularization(config, robot, n_x)  # the diagonal of eps D^2
        self._tau_max = robot.tau_max * config.torque_limit_scale
        self._neg_tau_max = -self._tau_max
        margin = config.joint_limit_margin
        self._q_min = robot.q_min + margin
        self._q_max = robot.q_max - margin
        self._n_limits = n_limits
        self._qp = _proxsuite_qp(n_x, n_eq, n_in, config)  # the full problem
        self._elimination = EqualityElimination(n_x, n_eq, n_in)
        self._qp_reduced = _proxsuite_qp(n_x - n_eq, 0, n_in, config)  # over the null space
        self._eliminated = False  # the last solve was over the null space
        self._warm: proxsuite.proxqp.dense.QP | None = None  # the solver of the last success
        self._x = np.zeros(n_x)  # the last solution
        self._contact: tuple[bool, bool] | None = None
        self._task_names = tuple(t.name for t in tasks)
        self._task_rows = [  # each task's views into the stacked rows, made once
            (task, self._T[rows[k] : rows[k + 1]], self._r[rows[k] : rows[k + 1]])
            for k, task in enumerate(tasks)
        ]

    # -- model ------------------------------------------------------------------------------------

    def update_model(self, q: np.ndarray, v: np.ndarray) -> None:
        """`RobotModel.update` at the tick's state, before `solve`."""
        self.robot.update(q, v)

    def soles(self) -> tuple[pin.SE3, pin.SE3]:
        """T_world_sole of (l_sole, r_sole) at the last solve (valid until the next update)."""
        oMf = self.robot.data.oMf  # noqa: N806
        return oMf[self.sole_ids[0]], oMf[self.sole_ids[1]]

    # -- assembly ---------------------------------------------------------------------------------

    def _assemble(self, q: np.ndarray, v: np.ndarray, targets: WbcTargets) -> None:
        """Fill H, g, A, b, C, l, u from the robot state (already `update`d) and the targets.

        Every matrix is written in place into the buffers proxsuite is updated from; what does not
        change between ticks (contact-wrench rows, constant task rows) is written once.
        """
        robot, ctx, nv, nj = self.robot, self._ctx, self.robot.nv, self.robot.nj
        model, data = robot.model, robot.data
        l_id, r_id = self.sole_ids
        ctx.q, ctx.v = q, v
        ctx.p_com, ctx.v_com = data.com[0], data.vcom[0]
        ctx.soles = (data.oMf[l_id], data.oMf[r_id])
        J = ctx.J_feet  # noqa: N806
        J[:6] = pin.getFrameJacobian(model, data, l_id, LOCAL)
        J[6:] = pin.getFrameJacobian(model, data, r_id, LOCAL)
        M, h = data.M, data.nle  # noqa: N806
        # tau = S (M a + h - J_c^T lambda)   (5.8): the torque rows of C are ctx.tau_map
        tau_map, tau_bias = ctx.tau_map, ctx.tau_bias
        tau_map[:, :nv] = M[6:]
        np.negative(J[:, 6:].T, out=tau_map[:, nv:])
        tau_bias[:] = h[6:]
        # floating-base dynamics (5.7)
        A, b = self._A, self._b  # noqa: N806
        A[:6, :nv] = M[:6]
        np.negative(J[:, :6].T, out=A[:6, nv:])
        np.negative(h[:6], out=b[:6])
        contact = targets.contact
        if contact != self._contact:  # contact-set dependent rows and bounds
            self._set_contact(contact)
        if contact[0] and contact[1]:  # no slip (5.9)
            A[6:, :nv] = J
            drift = pin.getFrameClassicalAcceleration  # J_dot v at a = 0 (computeAllTerms' data.a)
            np.negative(drift(model, data, l_id, LOCAL).vector, out=b[6:12])
            np.negative(drift(model, data, r_id, LOCAL).vector, out=b[12:])
        else:
            for i, f in enumerate(self.sole_ids):
                if contact[i]:
                    A[6 + 6 * i : 12 + 6 * i, :nv] = J[6 * i : 6 * i + 6]
                    np.negative(robot.drift(f, LOCAL), out=b[6 + 6 * i : 12 + 6 * i])
        if self.config.contact_damping > 0.0:
            b[6:] -= self.config.contact_damping * A[6:, :nv].dot(v)
        np.subtract(self._neg_tau_max, tau_bias, out=self._l[:nj])
        np.subtract(self._tau_max, tau_bias, out=self._u[:nj])
        if self._n_limits:
            self._joint_limit_bounds(q[7:], v[6:])
        for task, A_k, b_k in self._task_rows:  # noqa: N806
            task.fill(ctx, targets, A_k, b_k)

    def _full_objective(self) -> None:
        """H = T^T T + eps D^2 and g = -T^T r from the stacked task rows (5.6)."""
        T, r = self._T, self._r  # noqa: N806
        np.matmul(T.T, T, out=self._H)
        self._H.flat[:: self.n_x + 1] += self._reg
        np.matmul(r, T, out=self._g)
        np.negative(self._g, out=self._g)

    def _joint_limit_bounds(self, q: np.ndarray, v: np.ndarray) -> None:
        """Joint accelerations that keep each joint able to stop before its limit (margin applied).

        A joint at distance d from a limit can stop at braking B if |v| <= sqrt(2 B d) towards
        it; the bound brings v back to that viable velocity within D:
        q_ddot >= (-sqrt(2 B d) - v) / D at the lower limit (mirrored at the upper one), and
        never demands more than B (a bound beyond what stops in time is not yanked to).
        """
        c = self.config
        D, brake = c.joint_limit_horizon, c.joint_limit_braking  # noqa: N806
        lower, upper = self._l[-self.robot.nj :], self._u[-self.robot.nj :]
        reach = 2.0 * brake
        np.subtract(q, self._q_min, out=lower)
        np.maximum(lower, 0.0, out=lower)
        np.sqrt(lower * reach, out=lower)  # viable speed towards q_min
        np.add(lower, v, out=lower)
        np.multiply(lower, -1.0 / D, out=lower)
        np.minimum(lower, brake, out=lower)
        np.subtract(self._q_max, q, out=upper)
        np.maximum(upper, 0.0, out=upper)
        np.sqrt(upper * reach, out=upper)  # viable speed towards q_max
        np.subtract(upper, v, out=upper)
        np.multiply(upper, 1.0 / D, out=upper)
        np.maximum(upper, -brake, out=upper)

    def _set_contact(self, contact: tuple[bool, bool]) -> None:
        """Rows and bounds that depend on the contact set: no-slip or zero wrench, wrench cones."""
        nv, nj, A, b = self.robot.nv, self.robot.nj, self._A, self._b  # noqa: N806
        for i in range(2):
            rows, r0 = slice(6 + 6 * i, 12 + 6 * i), nj + i * _WRENCH_ROWS
            A[rows] = 0.0
            b[rows] = 0.0
            if contact[i]:
                self._l[r0 : r0 + 10] = -_INF
                self._u[r0 : r0 + 10] = 0.0
                self._l[r0 + 10] = self.config.min_normal_force
                self._u[r0 + 10] = _INF
            else:  # swinging: no wrench
                A[rows, nv + 6 * i : nv + 6 * i + 6] = np.eye(6)
                self._l[r0 : r0 + _WRENCH_ROWS] = -_INF
                self._u[r0 : r0 + _WRENCH_ROWS] = _INF
        self._contact = contact

    # -- solve ------------------------------------------------------------------------------------

    def solve(self, q: np.ndarray, v: np.ndarray, targets: WbcTargets) -> WbcSolution:
        """Solve one tick at the state the robot model was last updated with (`update_model`).

        Args:
            q: configuration (nq,) (the one passed to `update_model`).
            v: velocity (nv,).
            targets: task references and the contact set.

        Returns:
            The solution.

        Raises:
            InfeasibleQP: the solver did not converge or returned non-finite values (the problem
                matrices are attached for post-mortem).
        """
        t0 = time.perf_counter()
        self._assemble(q, v, targets)
        elimination = self._elimination
        eliminated = self.config.eliminate_equalities and elimination.factor(self._A, self._b)
        problem: tuple[np.ndarray | None, ...]
        if eliminated:
            qp = self._qp_reduced
            problem = elimination.reduce(self._T, self._r, self._reg, self._C, self._l, self._u)
        else:
            qp = self._qp
            self._full_objective()
            problem = (self._H, self._g, self._A, self._b, self._C, self._l, self._u)
        t1 = time.perf_counter()
        warm = self._warm is qp  # after a failure, or a change of form: from scratch
        if warm:
            qp.update(*problem)
            qp.solve()
        else:
            solve_from_scratch(qp, problem, _WARM)

        def outcome() -> tuple[np.ndarray, bool]:  # X (a new array) and whether the solve failed
            x = elimination.solution(qp.results.x) if eliminated else np.array(qp.results.x)
            return x, qp.results.info.status != _SOLVED or not math.isfinite(x.sum())

        x, failed = outcome()
        if failed and warm:
            # The warm-started ALM sometimes reports infeasibility on a feasible problem after a
            # violent state change: retry once from scratch before giving up (one solve a tick
            # while failing: the next tick starts from scratch).
            solve_from_scratch(qp, problem, _WARM)
            x, failed = outcome()
        t2 = time.perf_counter()
        info = qp.results.info
        self._warm = None if failed else qp
        self._eliminated, self._x = eliminated, x
        if failed:
            raise InfeasibleQP(
                f"proxsuite status {info.status} after {info.iter} iterations "
                f"(primal residual {info.pri_res:.2e}, dual {info.dua_res:.2e}), "
                f"contact {targets.contact}",
                problem={key: value.copy() for key, value in self.problem.items()},
            )
        nv, ctx = self.robot.nv, self._ctx
        wrenches = x[nv:].reshape(2, 6)
        ctx.wrenches = wrenches  # the force task's shares of the next tick (x is never written)
        tau = ctx.tau_map.dot(x)
        tau += ctx.tau_bias
        return WbcSolution(
            a=x[:nv],
            wrenches=wrenches,
            tau=tau,
            iterations=int(info.iter),
            assembly_time=t1 - t0,
            solve_time=t2 - t1,
            task_names=self._task_names,
            task_errors=np.array([t.error for t in self.tasks]),
        )

    def multipliers(self) -> tuple[np.ndarray, np.ndarray]:
        """Dual variables of the last solve: y (n_eq,) and z (n_in,) of the full problem.

        proxsuite's signs: z > 0 at an active upper bound, z < 0 at an active lower one. Over
        the null space, y is recovered from the full problem's stationarity.
        """
        if not self._eliminated:
            results = self._qp.results
            return np.array(results.y), np.array(results.z)
        z = np.array(self._qp_reduced.results.z)
        self._full_objective()
        residual = self._H @ self._x + self._g + self._C.T @ z
        return self._elimination.equality_multipliers(residual), z

    @property
    def problem(self) -> dict[str, np.ndarray]:
        """The last assembled full problem (H, g, A, b, C, l, u), for tests and other solvers."""
        self._full_objective()
        return {
            "H": self._H,
            "g": self._g,
            "A": self._A,
            "b": self._b,
            "C": self._C,
            "l": self._l,
            "u": self._u,
        }


def _build_tasks(
    c: WbcQpConfig,
    robot: RobotModel,
    sole_ids: tuple[int, int],
    sole_rectangles: tuple[tuple[float, float, float, float], tuple[float, float, float, float]],
) -> tuple[Task, ...]:
    """The weighted tasks of Eq. (5.6), in stacking order.

    Centroidal momentum with a CoM PD (5.12-5.15), pelvis orientation and sole poses
    (5.16-5.17), joint posture, contact force distribution (5.18) and joint torque (5.19).

    Args:
        c: QP configuration (weights and gains).
        robot: the robot model.
        sole_ids: frame ids of (l_sole, r_sole).
        sole_rectangles: support rectangle of each sole in its frame [m]; the force
            distribution measures foot-CoM distances from their centres.

    Returns:
        The tasks.
    """
    base_id = robot.frame_id(frames.BASE)
    base_frame = robot.model.frames[base_id]
    on_base = base_frame.parentJoint == 1 and np.allclose(base_frame.placement.rotation, np.eye(3))
    centers = (_rectangle_centre(sole_rectangles[0]), _rectangle_centre(sole_rectangles[1]))
    groups = (c.upper_body_prefixes, c.shoulder_prefixes)
    names = robot.joint_names
    weights = per_joint(names, c.w_posture, c.w_upper_body, c.w_shoulders, *groups)
    kp = per_joint(names, c.posture_kp, c.upper_body_kp, c.posture_kp, *groups)
    kd = per_joint(names, c.posture_kd, c.upper_body_kd, c.posture_kd, *groups)
    w_torque = with_joints(
        names,
        np.full(len(names), c.w_torque),
        c.torque_weight_joints,
        c.torque_weights,
        "torque_weight_joints",
    )
    return (
        CentroidalMomentumTask(
            c.com_kp,
            c.com_kd,
            c.angular_momentum_kd,
            c.w_com,
            c.w_com_z,
            c.w_angular_momentum,
            c.w_com if c.w_com_y < 0.0 else c.w_com_y,
        ),
        OrientationTask(base_id, c.base_kp, c.base_kd, c.w_base, on_base=on_base),
        FootTask(0, sole_ids[0], c.foot_kp, c.foot_kd, c.w_foot),
        FootTask(1, sole_ids[1], c.foot_kp, c.foot_kd, c.w_foot),
        PostureTask(weights, kp, kd),
        ForceDistributionTask(centers, c.w_force, c.w_force_tangential),
        JointTorqueTask(robot.tau_max * c.torque_limit_scale, w_torque),
    )


def _rectangle_centre(r: tuple[float, float, float, float]) -> np.ndarray:
    """Centre (x, y, 0) of a sole rectangle (x_min, x_max, y_min, y_max) in its frame [m], (3,)."""
    return np.array([(r[0] + r[1]) / 2, (r[2] + r[3]) / 2, 0.0])


def _inequality_matrix(
    c: WbcQpConfig,
    nv: int,
    nj: int,
    n_x: int,
    n_in: int,
    rects: tuple[tuple[float, float, float, float], ...],
    n_limits: int,
) -> np.ndarray:
    """C of the inequalities: torque rows (5.8, filled per tick), wrench rows (5.10-5.11), limits.

    Rows: nj torque limits (their q_ddot and lambda columns are the torque map, written by
    `_assemble`), then per sole the constant contact-wrench rows in its frame, then (with
    `joint_limit_horizon` > 0) the identity on the joint accelerations.

    Args:
        c: QP configuration (friction pyramid).
        nv: velocity dimension.
        nj: actuated joints.
        n_x: decision size nv + 12.
        n_in: inequality rows.
        rects: CoP bounds of each sole, margin applied [m].
        n_limits: joint-limit rows (nj or 0).

    Returns:
        C (n_in, n_x).
    """
    C = np.zeros((n_in, n_x))  # noqa: N806
    for i, rect in enumerate(rects):
        r0 = nj + i * _WRENCH_ROWS
        C[r0 : r0 + _WRENCH_ROWS, nv + 6 * i : nv + 6 * i + 6] = contact_wrench_rows(
            rect, c.friction_pyramid
        )
    if n_limits:  # q_ddot of the joints, bounded per tick (`_joint_limit_bounds`)
        C[n_in - nj :, 6:nv] = np.eye(nj)
    return C


def _regularization(c: WbcQpConfig, robot: RobotModel, n_x: int) -> np.ndarray:
    """The diagonal of eps D^2 (5.6), (n_x,).

    eps/2 ||X||^2 in the tasks' units: q_ddot [m/s^2, rad/s^2], lambda / (m g) (wbc_config);
    eps/2 ||lambda||^2 in newtons would pull the contact forces towards equal shares.
    """
    reg = np.full(n_x, c.w_regularization)
    reg[robot.nv :] /= (robot.mass * -robot.gravity[2]) ** 2
    return reg


def _proxsuite_qp(n: int, n_eq: int, n_in: int, config: WbcQpConfig) -> proxsuite.proxqp.dense.QP:
    """A proxsuite dense QP with the configured tolerance and iteration caps.

    proxsuite 0.8.0 segfaulted when the warm start was switched on between init and the first
    solve: the mode is chosen before init, and switched to warm after a solve (`proxsuite_restart`).
    """
    qp = proxsuite.proxqp.dense.QP(n, n_eq, n_in)
    qp.settings.initial_guess = EQUALITY_CONSTRAINED
    qp.settings.eps_abs = config.eps_abs
    qp.settings.eps_rel = 0.0
    qp.settings.max_iter = config.max_iterations
    qp.settings.max_iter_in = config.max_inner_iterations
    qp.settings.verbose = False
    return qp


__all__ = ["WbcQP", "WbcSolution", "WbcTargets", "contact_wrench_rows"]
