"""QP pieces shared by the LIPM MPCs (eq. 3.4-3.5, 3.7-3.9): plan record, knot data, proxsuite.

Both MPCs stack per knot k = 1..N (all N, the last included) the ZMP P_k = Zx_k x0 + Zu_k U and
bound it by 8 half-planes G_k P_k <= h_k; unused rows are inactive (G = 0, h = INACTIVE).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import proxsuite

from walkman_locomotion.exceptions import InfeasibleQP
from walkman_locomotion.planning.footsteps.contact_schedule import ContactSchedule, Support
from walkman_locomotion.planning.lipm.model import Prediction, zmp_gain
from walkman_locomotion.planning.support_polygon import MAX_EDGES
from walkman_locomotion.proxsuite_restart import solve_from_scratch

DOUBLE = int(Support.DOUBLE)
INACTIVE = 1e3  # [m] bound of padding rows, far beyond any ZMP but modest for proxsuite

HeightProfile = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
"""t (n,) [s] -> (CoM height above the ZMP plane (n,) [m], vertical CoM acceleration (n,))."""


@dataclass(frozen=True)
class MpcPlan:
    """An MPC solution: knots 0..N (knot 0 is the initial state), in the frame of the inputs.

    Attributes:
        t: knot times [s], (N + 1,).
        com_position, com_velocity, com_acceleration: [m], [m/s], [m/s^2], (N + 1, 2).
        zmp: [m], (N + 1, 2).
        jerk: [m/s^3], (N, 2), constant on [t_k, t_k+1).
        zmp_gain: K per knot [s^2], (N + 1,).
        solve_time: assembly + solve wall time [s].
        status: "solved" or the solver's status name.
        iterations: solver iterations.
        footsteps: optimised footstep positions [m], (n_free, 2) (eq. 3.7 only, else (0, 2)).
        footstep_indices: schedule step indices of `footsteps`, (n_free,).
    """

    t: np.ndarray
    com_position: np.ndarray
    com_velocity: np.ndarray
    com_acceleration: np.ndarray
    zmp: np.ndarray
    jerk: np.ndarray
    zmp_gain: np.ndarray
    solve_time: float
    status: str
    iterations: int
    footsteps: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    footstep_indices: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    def knot_state(self, k: int) -> np.ndarray:
        """State at knot k, (3, 2)."""
        return np.stack([self.com_position[k], self.com_velocity[k], self.com_acceleration[k]])

    @property
    def period(self) -> float:
        """Knot period T [s]."""
        return float(self.t[1] - self.t[0])


def knot_gains(
    com_height: float, gravity: float, t_knots: np.ndarray, height_profile: HeightProfile | None
) -> np.ndarray:
    """K at the given times: h/g (eq. 3.2), or C_z/(C̈_z + g) from the height profile (eq. 3.9)."""
    if height_profile is None:
        return np.full(len(t_knots), com_height / gravity)
    height, z_acc = height_profile(t_knots)
    return zmp_gain(height, z_acc, gravity)


def knot_phase_indices(schedule: ContactSchedule, t_knots: np.ndarray, T: float) -> np.ndarray:
    """Index of the phase whose support polygon constrains each knot, (N,).

    The ZMP between knots k and k+1 is the chord of the knot ZMPs plus a small cubic term, so a
    knot takes the single-support sole if a single support overlaps (t_k - T, t_k + T): then the
    chords next to it stay in every polygon they cross (the sole lies in the neighbouring
    double-support hulls). When both soles' single supports overlap (double support shorter than
    2 T off the knot grid) the knot keeps its own phase.
    """
    n = len(t_knots)
    both = np.asarray(
        schedule.phase_index(np.concatenate([t_knots, t_knots - T + 1e-9, t_knots + T - 1e-9]))
    )
    idx, lo, hi = both[:n].copy(), both[n : 2 * n], both[2 * n :]
    supports = schedule.support_list
    for k in np.flatnonzero(lo != hi).tolist():
        singles = [j for j in range(lo[k], hi[k] + 1) if supports[j] != DOUBLE]
        if singles and all(supports[j] == supports[singles[0]] for j in singles):
            idx[k] = singles[0]
    return idx


def knot_polygons(
    schedule: ContactSchedule, t_knots: np.ndarray, T: float
) -> tuple[np.ndarray, np.ndarray]:
    """Support polygon per knot (see knot_phase_indices), (N, 8, 2) and (N, 8)."""
    idx = knot_phase_indices(schedule, t_knots, T)
    return schedule.G[idx], schedule.h[idx]


def zmp_constraint_rows(G: np.ndarray, Zu: np.ndarray) -> np.ndarray:
    """C rows of G_k P_k over z = [U_x; U_y]: (8N, 2N)."""
    N = Zu.shape[0]
    result: np.ndarray = (G[:, :, :, None] * Zu[:, None, None, :]).reshape(N * MAX_EDGES, 2 * N)
    return result


def zmp_constraint_bound(
    G: np.ndarray, h: np.ndarray, free_zmp: np.ndarray, margin: float
) -> np.ndarray:
    """Upper bound h_k - margin - G_k P_k(U = 0), inactive rows at INACTIVE, (8N,)."""
    u = h - margin - np.einsum("kij,kj->ki", G, free_zmp)
    result: np.ndarray = np.minimum(u, INACTIVE).ravel()
    return result


INITIAL_GUESSES = {
    "warm_start": proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT,
    "equality_constrained": proxsuite.proxqp.InitialGuess.EQUALITY_CONSTRAINED_INITIAL_GUESS,
    "cold": proxsuite.proxqp.InitialGuess.NO_INITIAL_GUESS,
}


def make_dense_qp(
    n: int, n_in: int, eps_abs: float, max_iter: int, initial_guess: str = "warm_start"
) -> proxsuite.proxqp.dense.QP:
    """A proxsuite dense QP, its initial guess set before init (proxsuite crashes otherwise).

    The primal-dual LDLT backend: proxsuite's automatic choice for more inequalities than
    variables (primal LDLT) is slower on these problems (bench/bench_mpc.py).

    Args:
        n: variables.
        n_in: inequalities.
        eps_abs: absolute tolerance.
        max_iter: iteration limit.
        initial_guess: a key of INITIAL_GUESSES.
    """
    dense = proxsuite.proxqp.dense
    qp = dense.QP(n, 0, n_in, False, dense.HessianType.Dense, dense.DenseBackend.PrimalDualLDLT)
    qp.settings.initial_guess = INITIAL_GUESSES[initial_guess]
    qp.settings.eps_abs = eps_abs
    qp.settings.eps_rel = 0.0
    qp.settings.max_iter = max_iter
    qp.settings.verbose = False
    return qp


def solve(
    qp: proxsuite.proxqp.dense.QP,
    H: np.ndarray,
    g: np.ndarray,
    C: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
) -> tuple[np.ndarray, str, int]:
    """Solve an initialised / updated QP; on failure re-init and solve once from scratch.

    A warm start from a failed solve's result fails again: after one false PRIMAL_INFEASIBLE,
    every later warm solve of a feasible problem would fail too, until the kept plan ran out.
    The retry starts from the unconstrained optimum.

    Returns:
        As `check_result`.

    Raises:
        InfeasibleQP: the retry failed too.
    """
    qp.solve()
    if qp.results.info.status != proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED:
        solve_from_scratch(qp, (H, g, None, None, C, lower, upper), qp.settings.initial_guess)
    return check_result(qp, dict(H=H, g=g, C=C, l=lower, u=upper))


def check_result(
    qp: proxsuite.proxqp.dense.QP, problem: dict[str, np.ndarray]
) -> tuple[np.ndarray, str, int]:
    """Solution, status and iterations of a solved proxsuite QP.

    Raises:
        InfeasibleQP: the status is not PROXQP_SOLVED; carries the problem and the status.
    """
    info = qp.results.info
    if info.status != proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED:
        problem["status"] = info.status
        raise InfeasibleQP(
            f"LIPM MPC QP not solved: {info.status.name} after {info.iter} iterations "
            f"(primal residual {info.pri_res:.2e})",
            problem,
        )
    return qp.results.x.copy(), "solved", int(info.iter)


def build_plan(
    t_knots: np.ndarray,
    x0: np.ndarray,
    jerk: np.ndarray,
    K: np.ndarray,
    solve_time: float,
    status: str,
    iterations: int,
    pred: Prediction,
    **extra: np.ndarray,
) -> MpcPlan:
    """Knot states X_k = Phi_k x0 + Psi_k U (the exact recursion, model/lipm.py) as an MpcPlan."""
    X = np.empty((len(t_knots), 3, 2))
    X[0] = x0
    X[1:] = pred.Phi @ x0 + pred.Psi @ jerk
    zmp = X[:, 0, :] - K[:, None] * X[:, 2, :]
    return MpcPlan(
        t_knots,
        X[:, 0, :],
        X[:, 1, :],
        X[:, 2, :],
        zmp,
        jerk,
        K,
        solve_time,
        status,
        iterations,
        **extra,
    )


__all__ = [
    "DOUBLE",
    "INACTIVE",
    "HeightProfile",
    "MpcPlan",
    "build_plan",
    "check_result",
    "knot_gains",
    "knot_phase_indices",
    "knot_polygons",
    "INITIAL_GUESSES",
    "make_dense_qp",
    "solve",
    "zmp_constraint_bound",
    "zmp_constraint_rows",
]
