"""The placement problem of §4.2.1 as a multiple-shooting NLP over the next step, solved by ipopt.

The same root r(θ⁺) = 0 as Algorithm 1 (search.py), with the states at K shooting nodes of step
k+1 as decision variables; an order of magnitude more CPU per query than the secant.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.forward_model.base import PlanarModel, build_interval

if TYPE_CHECKING:  # search.py imports this module
    from walkman_locomotion.planning.forward_model.search import SearchConfig


class MultipleShooting:
    """The placement problem as an NLP over K shooting intervals of step k+1 (ipopt).

        min_{θ⁺, X_1..X_K}  ½ (X_K.θ̇ − θ̇_des)² + ½ ρ (θ⁺ − θ_guess)²
        s.t.  X_0 = f_sw(x_end, θ⁺),  X_{i+1} = Φ_i(X_i)  (i = 0..K−1),  |θ⁺| ≤ θ_max,

    Φ_i being n_steps / K RK4 substeps of the model. Built once; parameters per query.

    Attributes:
        solver: the casadi nlpsol ("ipopt").
        intervals: K.
    """

    solver: ca.Function
    intervals: int
    _nx: int
    _max_angle: float

    def __init__(self, model: PlanarModel, config: SearchConfig) -> None:
        """Build the NLP of `model` once (ConfigError if K does not divide it or no ipopt)."""
        K = config.shooting_intervals
        if model.n_steps % K:
            raise ConfigError(
                f"shooting_intervals {K} must divide the model's {model.n_steps} RK4 steps"
            )
        if "ipopt" not in _nlp_plugins():
            raise ConfigError("this casadi build has no ipopt: use method='secant'")
        nx = model.nx
        interval = build_interval("shooting", model.dynamics, model.n_steps // K)
        # MX graph calling the SX interval Function K times: small to build, derivatives by AD of
        # the interval; quasi-Newton Hessian (one decision variable really matters).
        theta = ca.MX.sym("theta_plus")
        nodes = ca.MX.sym("X", nx, K)
        x_end, p, T, des, guess = (
            ca.MX.sym(n, k)
            for n, k in (("x_end", nx), ("p", 1), ("T", 1), ("des", 1), ("guess", 1))
        )
        x0, p_next = model.touchdown(x_end, theta, p)
        c = model.reference(x0, p_next, T)
        H = T / K
        gaps, previous = [], x0
        for i in range(K):
            gaps.append(interval(previous, c, i * H, H) - nodes[:, i])
            previous = nodes[:, i]
        objective = (
            0.5 * (nodes[nx // 2, K - 1] - des) ** 2
            + 0.5 * config.regularization * (theta - guess) ** 2
        )
        nlp: dict[str, Any] = {
            "x": ca.vertcat(theta, ca.vec(nodes)),
            "f": objective,
            "p": ca.vertcat(x_end, p, T, des, guess),
            "g": ca.vertcat(*gaps),
        }
        options: dict[str, Any] = {
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.tol": 1e-10,
            "ipopt.max_iter": 100,
            "ipopt.hessian_approximation": "limited-memory",
        }
        self.solver = ca.nlpsol("forward_model_shooting", "ipopt", nlp, options)
        self.intervals, self._nx, self._max_angle = K, nx, config.max_angle

    def solve(
        self,
        model: PlanarModel,
        x_end: np.ndarray,
        p: float,
        T: float,
        rate_desired: float,
        guess: float,
    ) -> tuple[float, int, bool]:
        """θ⁺ [rad], ipopt iterations and its success flag; nodes initialised by one rollout."""
        x0, p_next = model.touchdown(x_end, guess, p)
        X = np.array(model.rollout(x0, p_next, T))
        step = model.n_steps // self.intervals
        nodes0 = X[:, step::step][:, : self.intervals]
        w0 = np.concatenate([[guess], nodes0.T.ravel()])
        lbx = np.full(w0.size, -np.inf)
        ubx = np.full(w0.size, np.inf)
        lbx[0], ubx[0] = -self._max_angle, self._max_angle
        x_end = np.asarray(x_end, dtype=float).ravel()
        params = np.concatenate([x_end, [p, T, rate_desired, guess]])
        sol = self.solver(x0=w0, p=params, lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0)
        stats = self.solver.stats()
        iterations, success = int(stats.get("iter_count", 0)), bool(stats.get("success", False))
        return float(sol["x"][0]), iterations, success


def _nlp_plugins() -> tuple[str, ...]:
    return tuple(name for name in ("ipopt",) if ca.has_nlpsol(name))
