"""Foot placement by forward simulation (thesis §4.2.1): Algorithm 1 and its multiple-shooting NLP.

For the current step k, from the measured state, forward-simulate to the end of the step; then look
for the next support-leg angle at touch-down θ⁺ = ^{k+1}θ_sp^{ini} (the foot placement) such that,
after the switch (4.7), the next step ends at the desired rate:

    r(θ⁺) = ForwardSim(f_sw(^kθ^{end}, θ⁺, ^kθ̇^{end}), T_{k+1}).θ̇ − ^{k+1}θ̇^{des} = 0.

Algorithm 1 solves r = 0 by secant iterations from θ⁺(0) = 0, θ⁺(1) = α (the thesis' "gradient
descent", Fig. 4-2: r is almost linear in θ⁺), stopping at |r| < ε or after N iterations. The same
problem as an NLP over shooting nodes X_0..X_K of step k+1 (decision variables θ⁺, X_1..X_K;
X_0 = f_sw(θ⁺); continuity X_{i+1} = Φ(X_i)) is `MultipleShooting` (shooting.py), solved by ipopt.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from walkman_locomotion.exceptions import ConfigError, ContractError, WalkmanError
from walkman_locomotion.planning.forward_model.base import PlanarModel
from walkman_locomotion.planning.forward_model.native_query import (
    NativeQuery,
    QuerySolution,
    load_query,
)
from walkman_locomotion.planning.forward_model.shooting import (
    MultipleShooting as MultipleShooting,  # re-exported: touchdown_correction imports it from here
)

LOGGER = logging.getLogger(__name__)

SECANT = "secant"
MULTIPLE_SHOOTING = "multiple_shooting"


@dataclass(frozen=True)
class SearchConfig:
    """Algorithm 1 and re-planning parameters of one plane; defaults: sagittal (thesis §4.3.1)."""

    max_iterations: int = 10  # N of Algorithm 1
    tolerance: float = 0.05  # [rad/s] ε on the end-of-next-step rate
    secant_step: float = 0.2  # [rad] α: second guess, towards the motion
    max_angle: float = 0.6  # [rad] |θ⁺| bound (reach)
    method: str = SECANT  # "secant" (Algorithm 1) or "multiple_shooting" (ipopt NLP)
    shooting_intervals: int = 8  # K shooting intervals over the next step (must divide n_steps)
    regularization: float = 1e-4  # [(rad/s)^2 / rad^2] weight on θ⁺ - guess in the NLP
    replan_angle: float = 0.1  # [rad] re-plan when |θ_sp - predicted| exceeds it (§4.3.3)
    replan_rate: float = 1.0  # [rad/s] re-plan when |θ̇_sp - predicted| exceeds it (§4.3.3)
    native: bool = True  # secant queries in compiled C (codegen.py), the same numbers; else casadi

    def __post_init__(self) -> None:
        """Reject inconsistent values."""
        if self.max_iterations < 1 or self.shooting_intervals < 1:
            raise ConfigError(f"max_iterations and shooting_intervals must be >= 1, got {self}")
        for name in ("tolerance", "secant_step", "max_angle", "replan_angle", "replan_rate"):
            if not getattr(self, name) > 0.0:
                raise ConfigError(f"SearchConfig.{name} must be > 0, got {getattr(self, name)}")
        if self.max_angle >= 0.5 * np.pi:
            raise ConfigError(f"max_angle must be < pi/2 rad, got {self.max_angle}")
        if self.method not in (SECANT, MULTIPLE_SHOOTING):
            raise ConfigError(
                f"method must be {SECANT!r} or {MULTIPLE_SHOOTING!r}, got {self.method!r}"
            )
        if self.regularization < 0.0:
            raise ConfigError(f"regularization must be >= 0, got {self.regularization}")


@dataclass(frozen=True)
class LateralSearchConfig(SearchConfig):
    """The lateral plane's search (thesis §4.3.3): N = 5, ε = 0.02 rad/s.

    A class of its own (not an instance) so that ROS parameters declared from it get these defaults.
    """

    max_iterations: int = 5  # N
    tolerance: float = 0.02  # [rad/s] ε


LATERAL_SEARCH = LateralSearchConfig()


@dataclass(frozen=True)
class SecantResult:
    """Outcome of Algorithm 1's iterations.

    Attributes:
        theta: returned θ⁺ [rad].
        residual: r(θ⁺) [rad/s].
        iterations: n at return (1..N).
        evaluations: forward simulations of the next step.
        converged: |r| < ε.
    """

    theta: float
    residual: float
    iterations: int
    evaluations: int
    converged: bool


def secant_search(
    residual: Callable[[float], float],
    theta0: float,
    theta1: float,
    max_iterations: int,
    tolerance: float,
    max_angle: float,
) -> SecantResult:
    """Algorithm 1, lines 2-15: secant iterations on r(θ⁺) from θ⁺(0), θ⁺(1).

    r(n-1) is kept from the previous iteration (the pseudo code recomputes it); an update is clipped
    to [-max_angle, max_angle]. A flat or non-finite residual stops the search (not converged).

    Args:
        residual: θ⁺ [rad] -> r [rad/s] (one forward simulation).
        theta0: first guess θ⁺(0) [rad].
        theta1: second guess θ⁺(1) [rad].
        max_iterations: N.
        tolerance: ε [rad/s].
        max_angle: bound on |θ⁺| [rad].

    Returns:
        The last iterate and its residual.
    """
    r0 = residual(theta0)
    evaluations = 1
    best = (abs(r0), theta0, r0) if np.isfinite(r0) else (np.inf, theta0, r0)
    for n in range(1, max_iterations + 1):
        r1 = residual(theta1)
        evaluations += 1
        if np.isfinite(r1) and abs(r1) < best[0]:
            best = (abs(r1), theta1, r1)
        if not np.isfinite(r1):
            break
        if abs(r1) < tolerance or n == max_iterations:
            return SecantResult(theta1, r1, n, evaluations, abs(r1) < tolerance)
        if r1 == r0 or not np.isfinite(r0):
            break
        theta2 = theta1 - r1 * (theta1 - theta0) / (r1 - r0)  # lines 12-13
        theta0, r0, theta1 = theta1, r1, float(np.clip(theta2, -max_angle, max_angle))
    _, theta, r = best
    return SecantResult(theta, r, n, evaluations, bool(abs(r) < tolerance))


@dataclass(frozen=True)
class PlanarPlan:
    """One plane's answer to a planning query.

    Attributes:
        t: query time [s].
        t_touchdown: end of the current step [s].
        touchdown_angle: θ⁺, the next support leg's angle at touch-down [rad].
        placement: next foot relative to the current stance foot along u [m].
        theta_end, rate_end: predicted end of the current step [rad], [rad/s].
        rate_plus: θ̇⁺ after the switch (4.7) [rad/s].
        rate_next_end: predicted rate at the end of the next step [rad/s].
        rate_desired: θ̇_des it aimed at [rad/s].
        iterations: secant iterations, or ipopt iterations.
        simulations: forward simulations of a step.
        converged: |rate_next_end − rate_desired| < ε.
        solve_time: wall time of the query [s].
        method: "secant" or "multiple_shooting".
        times: (N+1,) [s], theta (N+1,) [rad], rate (N+1,) [rad/s]: the predicted current step.
    """

    t: float
    t_touchdown: float
    touchdown_angle: float
    placement: float
    theta_end: float
    rate_end: float
    rate_plus: float
    rate_next_end: float
    rate_desired: float
    iterations: int
    simulations: int
    converged: bool
    solve_time: float
    method: str
    times: np.ndarray = field(repr=False)
    theta: np.ndarray = field(repr=False)
    rate: np.ndarray = field(repr=False)

    def predicted(self, t: float) -> tuple[float, float]:
        """Predicted (θ [rad], θ̇ [rad/s]) of the current step at time t (clamped to the step)."""
        theta = float(np.interp(t, self.times, self.theta))
        return theta, float(np.interp(t, self.times, self.rate))


class ForwardModelPlanner:
    """Foot placement of one plane by forward simulation (Algorithm 1 or multiple shooting).

    Attributes:
        config: search parameters.
        model: the plane's forward model (`PlanarModel`).
        shooting: the NLP when `config.method == "multiple_shooting"`, else None.
        native: the compiled query (`codegen.py`) when `config.native` and the method is the
            secant and it could be built, else None (casadi's virtual machine: the reference).
    """

    config: SearchConfig
    model: PlanarModel
    shooting: MultipleShooting | None
    native: NativeQuery | None

    def __init__(self, config: SearchConfig, model: PlanarModel) -> None:
        """Take the model; build the shooting NLP or the compiled query as the config asks."""
        shooting = MultipleShooting(model, config) if config.method == MULTIPLE_SHOOTING else None
        native = load_query(model) if config.native and config.method == SECANT else None
        self.config, self.model, self.shooting, self.native = config, model, shooting, native

    def plan(
        self,
        x: np.ndarray,
        p: float,
        t: float,
        t_remaining: float,
        t_next: float,
        rate_desired: float,
    ) -> PlanarPlan:
        """Where to put the next foot so that the next step ends at `rate_desired`.

        Args:
            x: measured model state (nx,) (angle first, its rate at nx/2).
            p: the model parameter of the current step (see the model).
            t: now [s].
            t_remaining: time to the end of the current step [s], > 0.
            t_next: duration of the next step [s], > 0.
            rate_desired: ^{k+1}θ̇_sp^{des} [rad/s].

        Returns:
            The plan; `converged` False when N iterations did not reach ε.

        Raises:
            ContractError: non-finite state or non-positive durations.
            WalkmanError: the forward simulation of the current step diverged.
        """
        start = time.perf_counter()
        x = self._checked_state(x, t_remaining, t_next, rate_desired)
        cfg = self.config
        if self.native is not None:
            search = (cfg.max_iterations, cfg.tolerance, cfg.secant_step, cfg.max_angle)
            sol = self.native.solve(x, p, t_remaining, t_next, rate_desired, search)
        else:
            sol = self._solve(x, p, t_remaining, t_next, rate_desired)
        nq, X = self.model.nx // 2, sol.X
        return PlanarPlan(
            t=t,
            t_touchdown=t + t_remaining,
            touchdown_angle=sol.theta_plus,
            placement=sol.placement,
            theta_end=float(X[0, -1]),
            rate_end=float(X[nq, -1]),
            rate_plus=float(sol.x_plus[nq]),
            rate_next_end=sol.residual + rate_desired,
            rate_desired=rate_desired,
            iterations=sol.iterations,
            simulations=sol.evaluations + 1,
            converged=bool(abs(sol.residual) < cfg.tolerance),
            solve_time=time.perf_counter() - start,
            method=cfg.method,
            times=t + np.linspace(0.0, t_remaining, X.shape[1]),
            theta=X[0].copy(),
            rate=X[nq].copy(),
        )

    def _solve(
        self, x: np.ndarray, p: float, t_remaining: float, t_next: float, rate_desired: float
    ) -> QuerySolution:
        """Algorithm 1 (or the NLP) in casadi's virtual machine: the reference of `NativeQuery`.

        Raises:
            WalkmanError: the forward simulation of the current step diverged.
        """
        model = self.model
        X = np.array(model.rollout(x, p, t_remaining))  # Algorithm 1, line 1
        x_end = X[:, -1]
        if not np.all(np.isfinite(x_end)):
            raise WalkmanError(f"forward simulation of the current step diverged from {x}")
        theta_plus, r, iterations, evaluations = self._touchdown_angle(
            x_end, p, t_next, rate_desired
        )
        x_plus, _ = model.touchdown(x_end, theta_plus, p)
        return QuerySolution(
            X=X,
            theta_plus=theta_plus,
            residual=r,
            iterations=iterations,
            evaluations=evaluations,
            placement=float(model.placement(x_end, theta_plus, p)),
            x_plus=np.array(x_plus).ravel(),
        )

    def _checked_state(
        self, x: np.ndarray, t_remaining: float, t_next: float, rate_desired: float
    ) -> np.ndarray:
        """The state as a flat float array (nx,), after checking the query.

        Raises:
            ContractError: non-finite state or rate, or non-positive durations.
        """
        x = np.asarray(x, dtype=float).ravel()
        nx = self.model.nx
        if x.shape != (nx,) or not np.all(np.isfinite(x)):
            raise ContractError(f"model state must be finite ({nx},), got {x}")
        if not (t_remaining > 0.0 and t_next > 0.0 and np.isfinite(rate_desired)):
            raise ContractError(
                f"need t_remaining > 0, t_next > 0, finite rate, got "
                f"{t_remaining}, {t_next}, {rate_desired}"
            )
        return x

    def _touchdown_angle(
        self, x_end: np.ndarray, p: float, t_next: float, rate_desired: float
    ) -> tuple[float, float, int, int]:
        """θ⁺ solving r(θ⁺) = 0: Algorithm 1 (secant) or the multiple-shooting NLP.

        Both start from θ⁺ = -α sign(θ̇^{end}): the foot lands towards the motion (θ⁺ < 0 moving
        to +u).

        Args:
            x_end: predicted state at the end of the current step (nx,).
            p: the model parameter of the current step.
            t_next: duration of the next step [s].
            rate_desired: ^{k+1}θ̇_sp^{des} [rad/s].

        Returns:
            θ⁺ [rad], the residual r(θ⁺) [rad/s], iterations, forward simulations of a step.
        """
        model, cfg = self.model, self.config
        nq = model.nx // 2

        def residual(theta_plus: float) -> float:
            x0, p_next = model.touchdown(x_end, theta_plus, p)
            return float(model.rollout_end(x0, p_next, t_next)[nq]) - rate_desired

        direction = 1.0 if x_end[nq] >= 0.0 else -1.0
        guess = -direction * cfg.secant_step
        if self.shooting is None:
            result = secant_search(
                residual, 0.0, guess, cfg.max_iterations, cfg.tolerance, cfg.max_angle
            )
            return result.theta, result.residual, result.iterations, result.evaluations
        theta_plus, iterations, ok = self.shooting.solve(
            model, x_end, p, t_next, rate_desired, guess
        )
        r = residual(theta_plus)
        if not ok:
            LOGGER.debug("ipopt did not report success (theta+ %.4f, residual %.4f)", theta_plus, r)
        return theta_plus, r, iterations, 2


class ReplanTrigger:
    """Event-triggered re-planning (§4.3.3): tracking error beyond a threshold, or the plan expired.

    Attributes:
        config: thresholds `replan_angle` [rad] and `replan_rate` [rad/s].
    """

    config: SearchConfig

    def __init__(self, config: SearchConfig) -> None:
        """Use the thresholds of `config`."""
        self.config = config

    def reason(self, plan: PlanarPlan | None, t: float, theta: float, rate: float) -> str:
        """Why to re-plan now ('' = keep the plan): 'none', 'expired', 'angle' or 'rate'."""
        if plan is None:
            return "none"
        if t >= plan.t_touchdown:
            return "expired"
        theta_pred, rate_pred = plan.predicted(t)
        if abs(theta - theta_pred) > self.config.replan_angle:
            return "angle"
        if abs(rate - rate_pred) > self.config.replan_rate:
            return "rate"
        return ""
