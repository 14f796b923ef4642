"""`NativeWbcQP`: the whole-body QP (control/wbc/qp.WbcQP) with its tick in the compiled kernel.

The Python `WbcQP` constructor stays the one place that turns the configuration into weights,
gains, constant rows and bounds; this subclass hands those numbers to `wbc_kernel.cpp`, which then
updates Pinocchio, assembles (Eq. 5.5-5.19, the tasks' rows in the same order and units), solves
with proxsuite (over the equalities' null space, as `WbcQP`) and returns [q_ddot, lambda] and tau
in one call. Same results as `WbcQP` to the solver's tolerance
(tests/unit/control/wbc/test_native_wbc.py), in less time (bench/bench_wbc.py).
"""

from __future__ import annotations

import ctypes

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from walkman_locomotion.control.wbc.config import WbcQpConfig
from walkman_locomotion.control.wbc.equality_elimination import RANK_TOLERANCE
from walkman_locomotion.control.wbc.native.kernel import Kernel
from walkman_locomotion.control.wbc.qp import WbcQP, WbcSolution
from walkman_locomotion.control.wbc.tasks import (
    CentroidalMomentumTask,
    FootTask,
    ForceDistributionTask,
    JointTorqueTask,
    OrientationTask,
    PostureTask,
    WbcTargets,
)
from walkman_locomotion.exceptions import InfeasibleQP
from walkman_locomotion.model.robot_model import RobotModel

_HEAD = 7  # status, iterations, primal and dual residual, dynamics, assembly and solve time
_STATUS = (  # proxsuite's QPSolverOutput, in the C++ enum's order, then the kernel's kNotFinite
    "QPSolverOutput.PROXQP_SOLVED", "QPSolverOutput.PROXQP_MAX_ITER_REACHED",
    "QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE",
    "QPSolverOutput.PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE",
    "QPSolverOutput.PROXQP_DUAL_INFEASIBLE", "QPSolverOutput.PROXQP_NOT_RUN",
    "PROXQP_SOLVED to a non-finite solution",
)  # fmt: skip


class NativeWbcQP(WbcQP):
    """`WbcQP` whose model update, assembly and solve run in the compiled kernel.

    `update_model` is a no-op (the kernel updates its own Pinocchio data in `solve`); the sole
    placements of the last solve come from `soles`. After `integrate_command` the kernel also
    integrates App. A's command (`WbcSolution.command`).
    """

    def __init__(
        self,
        config: WbcQpConfig,
        robot: RobotModel,
        sole_rectangles: tuple[
            tuple[float, float, float, float], tuple[float, float, float, float]
        ],
        library: ctypes.CDLL,
    ) -> None:
        """As `WbcQP`, with the loaded kernel library (`kernel.load()`)."""
        super().__init__(config, robot, sole_rectangles)
        self._kernel = kernel = Kernel(library, robot.model, self._n_limits, self.sole_ids)
        nq, nv, n_x, n_eq, n_in, n_in_buffer, n_out = kernel.sizes[:7]
        if (nq, nv, n_x, n_eq, n_in) != (robot.nq, robot.nv, self.n_x, self.n_eq, self.n_in):
            raise RuntimeError(f"native WBC kernel sizes {kernel.sizes[:5]} differ from the QP's")
        kernel.set(self._constants())
        kernel.finish()
        self._in = np.zeros(n_in_buffer)
        self._out = np.zeros(n_out)
        self._in_ptr, self._out_ptr = self._in.ctypes.data, self._out.ctypes.data
        nj = robot.nj
        o = _HEAD + n_x + nj  # out: head, x, tau, task errors, sole poses, App. A command
        self._poses = self._out[o + 7 : o + 31].reshape(2, 12)
        self._integrates = False

    def integrate_command(self, dt: float, damping: np.ndarray) -> None:
        """From now on the kernel integrates App. A's command too (`WbcSolution.command`).

        JointCommandIntegrator's rule at reset_gain 1: period dt [s], viscous damping
        compensation [N m s/rad] (nj,).
        """
        self._kernel.set({"cmd_dt": dt, "cmd_damping": damping})
        self._integrates = True

    def _constants(self) -> dict[str, npt.ArrayLike]:
        """Every number the kernel needs, from the Python tasks and QP (named as the kernel)."""
        c, robot = self.config, self.robot
        com, base, left, right, posture, force, torque = self.tasks
        assert isinstance(com, CentroidalMomentumTask) and isinstance(base, OrientationTask)
        assert isinstance(left, FootTask) and isinstance(right, FootTask)
        assert isinstance(posture, PostureTask) and isinstance(force, ForceDistributionTask)
        assert isinstance(torque, JointTorqueTask)
        weight = robot.mass * -robot.gravity[2]
        return {
            "C": self._C, "base": base.frame, "eps_abs": c.eps_abs, "max_iter": c.max_iterations,
            "eliminate": float(c.eliminate_equalities), "rank_tolerance": RANK_TOLERANCE,
            "max_iter_in": c.max_inner_iterations, "min_normal_force": c.min_normal_force,
            "contact_damping": c.contact_damping, "tau_max": self._tau_max,
            "limit_horizon": c.joint_limit_horizon, "limit_braking": c.joint_limit_braking,
            "q_min": self._q_min, "q_max": self._q_max, "reg": self._reg,
            "mass": robot.mass, "com_sqrt_w": com.sqrt_w, "com_kp": com.kp, "com_kd": com.kd,
            "com_kd_angular": com.kd_angular,
            "base_sqrt_w": base.sqrt_w, "base_kp": base.kp, "base_kd": base.kd,
            "base_on_base": float(base.on_base),
            "foot_sqrt_w": left.sqrt_w, "foot_kp": left.kp, "foot_kd": left.kd,
            "posture_sqrt_w": posture.sqrt_w, "posture_kp": posture.kp,
            "posture_kd": posture.kd,
            "weight": weight, "force_scale": force.sqrt_w / weight,
            "force_split": force.sqrt_w_split / weight,
            "force_centers": np.concatenate(force.centers_local),
            "torque_scale": torque.row_scale, "torque_des": torque.tau_des,
        }  # fmt: skip

    def update_model(self, q: np.ndarray, v: np.ndarray) -> None:
        """Nothing: the kernel updates its model in `solve`."""

    def soles(self) -> tuple[pin.SE3, pin.SE3]:
        """T_world_sole of (l_sole, r_sole) at the last solve."""
        poses = self._poses
        return (
            pin.SE3(poses[0, 3:].reshape(3, 3), poses[0, :3]),
            pin.SE3(poses[1, 3:].reshape(3, 3), poses[1, :3]),
        )

    def solve(self, q: np.ndarray, v: np.ndarray, targets: WbcTargets) -> WbcSolution:
        """As `WbcQP.solve`, in one kernel call (the model update included)."""
        left, right = targets.feet
        np.concatenate(
            (q, v, targets.p_com, targets.v_com, targets.a_com, targets.R_base.ravel(),
             left.pose.position, left.pose.quat, left.velocity, left.acceleration,
             right.pose.position, right.pose.quat, right.velocity, right.acceleration,
             targets.contact, targets.q_posture), out=self._in)  # fmt: skip
        if self._kernel.tick(self._in_ptr, self._out_ptr):
            raise InfeasibleQP(f"native WBC kernel: {self._kernel.error}")
        out = self._out.copy()  # the solution's arrays: views of one copy
        status, iterations, dynamics_time, assembly_time, solve_time = out[[0, 1, 4, 5, 6]].tolist()
        if status != 0:  # the kernel's status covers a non-finite x
            code = int(status)
            name = _STATUS[code] if 0 <= code < len(_STATUS) else code
            raise InfeasibleQP(
                f"proxsuite status {name} after {int(iterations)} iterations "
                f"(primal residual {out[2]:.2e}, dual {out[3]:.2e}), contact {targets.contact}",
                problem={key: value.copy() for key, value in self.problem.items()},
            )
        nv, nj, o = self.robot.nv, self.robot.nj, _HEAD + self.n_x
        wrenches = out[_HEAD + nv : o].reshape(2, 6)
        self._ctx.wrenches = wrenches
        c = o + nj + 31  # the App. A command
        return WbcSolution(
            a=out[_HEAD : _HEAD + nv],
            wrenches=wrenches,
            tau=out[o : o + nj],
            iterations=int(iterations),
            assembly_time=assembly_time,
            solve_time=solve_time,
            task_names=self._task_names,
            task_errors=out[o + nj : o + nj + 7],
            dynamics_time=dynamics_time,
            command=(out[c : c + nj], out[c + nj : c + 2 * nj], out[c + 2 * nj : c + 3 * nj])
            if self._integrates
            else None,
        )

    def _full_objective(self) -> None:
        """The last assembled full problem (H, g, A, b, C, l, u), copied from the kernel."""
        k = self._kernel
        k.lib.wbc_problem(
            k.handle, *(a.ctypes.data for a in (
                self._H, self._g, self._A, self._b, self._C, self._l, self._u))
        )  # fmt: skip

    def multipliers(self) -> tuple[np.ndarray, np.ndarray]:
        """Dual variables y (n_eq,) and z (n_in,) of the last solve (proxsuite's signs)."""
        y, z = np.zeros(self.n_eq), np.zeros(self.n_in)
        self._kernel.lib.wbc_multipliers(self._kernel.handle, y.ctypes.data, z.ctypes.data)
        return y, z


__all__ = ["NativeWbcQP"]
