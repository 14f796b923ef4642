"""LIPM model predictive control with predefined footsteps (eq. 3.4-3.5, 3.9), proxsuite dense QP.

Decision: the CoM jerks of N knots per axis, z = [U_x; U_y] (2N,). Per axis a with knot states
X_k = Phi_k x0 + Psi_k U (model/lipm.py) the cost is (eq. 3.4, with the β term of eq. 3.7)

    α/2 ‖U_a‖² + γ_a/2 Σ_{k=1..N} (P_a,k - P_a,ref,k)² + β/2 Σ_k (Ċ_a,k - Ċ_a,ref)²
        + w_T/2 (ξ_a,N - P_a,ref,N)²,      ξ = C + Ċ/ω  (terminal capture point),

all N knots previewed including the last, and per knot k the ZMP stays in the support polygon
of its contact phase, G_k P_k <= h_k - margin (eq. 3.5 as half-planes, rotated soles, hull in
double support). K of P = C - K C̈ is h/g, or C_z/(C̈_z + g) from a height profile (eq. 3.9).

The QP is built once with fixed dimensions (8 half-planes per knot, unused rows inactive) and each
`step` only updates what changed (g, C, u; H only when K changes) then solves from the configured
initial guess: the previous result (warm start, default) or the unconstrained optimum
("equality_constrained"), which needs fewer iterations here since the previous horizon is one
knot out of phase (bench/bench_mpc.py).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.footsteps.contact_schedule import ContactSchedule
from walkman_locomotion.planning.lipm.model import GRAVITY, Prediction, prediction_matrices
from walkman_locomotion.planning.lipm.qp import (
    INACTIVE,
    INITIAL_GUESSES,
    HeightProfile,
    MpcPlan,
    build_plan,
    knot_gains,
    knot_polygons,
    make_dense_qp,
    solve,
    zmp_constraint_bound,
    zmp_constraint_rows,
)
from walkman_locomotion.planning.support_polygon import MAX_EDGES


@dataclass(frozen=True)
class LipmMpcConfig:
    """LIPM MPC parameters (thesis §3.2: T = 0.1 s knots)."""

    knot_period: float = 0.1  # [s] T
    n_knots: int = 16  # horizon N T = 1.6 s
    com_height: float = 0.92  # [m] lower-body standing CoM above the soles (project figures)
    gravity: float = GRAVITY  # [m/s^2]
    jerk_weight: float = 1e-4  # α [1/(m/s^3)^2]
    zmp_weight_x: float = 1.0  # γ_x [1/m^2]
    zmp_weight_y: float = 1.0  # γ_y [1/m^2] (γ_y >> γ_x for narrow feet, §3.3.2)
    velocity_weight: float = 0.0  # β [1/(m/s)^2] (eq. 3.7)
    terminal_weight: float = 1.0  # w_T [1/m^2] on the terminal capture point
    zmp_margin: float = 0.01  # [m] the ZMP keeps this far inside the soles
    eps_abs: float = 1e-7  # proxsuite absolute tolerance
    max_iter: int = 200
    initial_guess: str = "warm_start"  # "equality_constrained" solves faster (bench/bench_mpc.py)

    def __post_init__(self) -> None:
        """Reject inconsistent values."""
        if not (
            self.knot_period > 0.0
            and self.n_knots >= 2
            and self.com_height > 0.0
            and self.gravity > 0.0
        ):
            raise ConfigError(
                f"knot_period, com_height, gravity > 0 and n_knots >= 2 required, got {self}"
            )
        if self.initial_guess not in INITIAL_GUESSES:
            raise ConfigError(
                f"initial_guess must be one of {sorted(INITIAL_GUESSES)}, "
                f"got {self.initial_guess!r}"
            )
        if not self.jerk_weight > 0.0:
            raise ConfigError(
                f"jerk_weight (α) must be > 0 to regularise the QP, got {self.jerk_weight}"
            )
        for name in (
            "zmp_weight_x",
            "zmp_weight_y",
            "velocity_weight",
            "terminal_weight",
            "zmp_margin",
        ):
            if getattr(self, name) < 0.0:
                raise ConfigError(f"LipmMpcConfig.{name} must be >= 0, got {getattr(self, name)}")

    @property
    def horizon(self) -> float:
        """N T [s]."""
        return self.knot_period * self.n_knots


class LipmMpc:
    """MPC of eq. (3.4)-(3.5) (+ β of eq. 3.7, height change of eq. 3.9); `step` solves one horizon.

    Attributes:
        config: the parameters.
    """

    config: LipmMpcConfig

    def __init__(self, config: LipmMpcConfig) -> None:
        """Build the QP once with its fixed dimensions (2N variables, 8N inequalities)."""
        N = config.n_knots
        K = np.full(N, config.com_height / config.gravity)
        qp = make_dense_qp(
            2 * N, MAX_EDGES * N, config.eps_abs, config.max_iter, config.initial_guess
        )
        self.config = config
        self._qp = qp
        self._initialized = False
        self._lower = np.full(MAX_EDGES * N, -INACTIVE)  # the ZMP rows are one-sided (C z <= u)
        self._K = K
        self._gammas = np.array([config.zmp_weight_x, config.zmp_weight_y])
        self._pred = prediction_matrices(config.knot_period, N, K)
        self._H = self._hessian(self._pred, K)

    def _hessian(self, pred: Prediction, K: np.ndarray) -> np.ndarray:
        cfg = self.config
        N = cfg.n_knots
        Vu = pred.Psi[:, 1, :]
        Xi = pred.Psi[-1, 0, :] + pred.Psi[-1, 1, :] * np.sqrt(K[-1])
        common = (
            cfg.jerk_weight * np.eye(N)
            + cfg.velocity_weight * Vu.T @ Vu
            + cfg.terminal_weight * np.outer(Xi, Xi)
        )
        H = np.zeros((2 * N, 2 * N))
        H[:N, :N] = common + cfg.zmp_weight_x * pred.Zu.T @ pred.Zu
        H[N:, N:] = common + cfg.zmp_weight_y * pred.Zu.T @ pred.Zu
        return H

    def step(
        self,
        state: np.ndarray,
        t: float,
        schedule: ContactSchedule,
        velocity_ref: np.ndarray | None = None,
        height_profile: HeightProfile | None = None,
    ) -> MpcPlan:
        """Solve the horizon starting at t from `state`.

        Args:
            state: CoM [[c_x, c_y], [ċ_x, ċ_y], [c̈_x, c̈_y]] at t, (3, 2), in the schedule's frame.
            t: time of knot 0 [s].
            schedule: contact phases giving ZMP references and polygons.
            velocity_ref: CoM velocity reference [m/s], (2,) or (N, 2) (used when β > 0).
            height_profile: predefined CoM height (eq. 3.9); None for constant com_height.

        Returns:
            The plan.

        Raises:
            InfeasibleQP: the solver did not converge (e.g. a push beyond what the soles allow).
        """
        tic = time.perf_counter()
        cfg = self.config
        N, T = cfg.n_knots, cfg.knot_period
        t_knots = t + T * np.arange(0, N + 1)
        K_all = knot_gains(cfg.com_height, cfg.gravity, t_knots, height_profile)
        K = K_all[1:]
        if not np.array_equal(K, self._K):
            self._K, self._pred = K, prediction_matrices(T, N, K)
            self._H = self._hessian(self._pred, K)
            H_new = self._H
        else:
            H_new = None
        pred = self._pred
        x0 = np.asarray(state, dtype=float)
        zref = schedule.zmp_references(t_knots[1:])
        free_zmp = pred.Zx @ x0  # (N, 2): the ZMP with zero jerk
        # gradient, both axes at once (columns), then stacked [x; y]
        grad = pred.Zu.T @ ((free_zmp - zref) * self._gammas)
        if cfg.velocity_weight > 0.0:
            vref = (
                np.zeros((N, 2)) if velocity_ref is None else np.broadcast_to(velocity_ref, (N, 2))
            )
            grad += cfg.velocity_weight * pred.Psi[:, 1, :].T @ (pred.Phi[:, 1, :] @ x0 - vref)
        if cfg.terminal_weight > 0.0:
            kinv = np.sqrt(K[-1])  # 1/ω at the last knot
            Xu = pred.Psi[-1, 0, :] + pred.Psi[-1, 1, :] * kinv
            free_xi = (pred.Phi[-1, 0, :] + pred.Phi[-1, 1, :] * kinv) @ x0
            grad += cfg.terminal_weight * np.outer(Xu, free_xi - zref[-1])
        g = grad.T.ravel()
        G, h = knot_polygons(schedule, t_knots[1:], T)
        C = zmp_constraint_rows(G, pred.Zu)
        u = zmp_constraint_bound(G, h, free_zmp, cfg.zmp_margin)
        z, status, iterations = self._solve(H_new, g, C, u)
        jerk = z.reshape(2, N).T
        return build_plan(
            t_knots, x0, jerk, K_all, time.perf_counter() - tic, status, iterations, pred
        )

    def _solve(
        self, H: np.ndarray | None, g: np.ndarray, C: np.ndarray, u: np.ndarray
    ) -> tuple[np.ndarray, str, int]:
        qp, lower = self._qp, self._lower
        if not self._initialized:
            qp.init(self._H, g, None, None, C, lower, u)
            self._initialized = True
        else:
            qp.update(H=H, g=g, C=C, u=u)
        return solve(qp, self._H, g, C, lower, u)


__all__ = ["HeightProfile", "LipmMpc", "LipmMpcConfig", "MpcPlan"]
