"""The compiled planning query (`codegen.py`, `query.c`) behind a small class, and its answer.

`load_query(model)` builds (or finds) the model's library and wraps it; `NativeQuery.solve` runs
one query of Algorithm 1 from the measured state in one ctypes call into preallocated buffers.
"""

from __future__ import annotations

import ctypes
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from walkman_locomotion.exceptions import WalkmanError
from walkman_locomotion.planning.forward_model.base import PlanarModel
from walkman_locomotion.planning.forward_model.codegen import NativeBuildError, build

_log = logging.getLogger(__name__)

_N_IN = 8  # query.c: inputs after the state (p, T_rem, T_next, θ̇_des, N, ε, α, θ_max)
_N_OUT = 5  # query.c: outputs before the state after the switch


@dataclass(frozen=True)
class QuerySolution:
    """Algorithm 1's answer from the measured state, before it becomes a `PlanarPlan`.

    Attributes:
        X: predicted current step, states at t = 0, T/N, ..., T (nx, N+1).
        theta_plus: θ⁺ [rad].
        residual: r(θ⁺) [rad/s].
        iterations: secant iterations (or ipopt iterations).
        evaluations: forward simulations of the next step.
        placement: next foot relative to the current stance foot along u [m].
        x_plus: state after the switch (4.7) (nx,).
    """

    X: np.ndarray
    theta_plus: float
    residual: float
    iterations: int
    evaluations: int
    placement: float
    x_plus: np.ndarray


class NativeQuery:
    """One model's compiled query (its library loaded; buffers allocated once).

    Attributes:
        path: the library.
        nx: state size.
        n_steps: RK4 substeps per step.
    """

    path: Path
    nx: int
    n_steps: int

    def __init__(self, path: Path) -> None:
        """Load the library at `path` (OSError if it cannot be loaded)."""
        lib = ctypes.CDLL(str(path))
        lib.fm_query.argtypes = [ctypes.c_void_p] * 3
        lib.fm_query.restype = ctypes.c_int
        sizes = np.zeros(4, dtype=np.int64)
        lib.fm_sizes.argtypes, lib.fm_sizes.restype = [ctypes.c_void_p], None
        lib.fm_sizes(sizes.ctypes.data)
        nx, n_steps, n_in, n_out = (int(n) for n in sizes)
        if (n_in, n_out) != (nx + _N_IN, _N_OUT + nx):
            raise OSError(f"{path}: layout {n_in} in / {n_out} out, expected nx {nx} + {_N_IN}")
        self._in, self._out = np.zeros(n_in), np.zeros(n_out)
        self._states = np.zeros((n_steps + 1, nx))
        self._pointers = (self._in.ctypes.data, self._states.ctypes.data, self._out.ctypes.data)
        self._query = lib.fm_query
        self._lib = lib  # keeps the library loaded
        self.path, self.nx, self.n_steps = path, nx, n_steps

    def solve(
        self,
        x: np.ndarray,
        p: float,
        t_remaining: float,
        t_next: float,
        rate_desired: float,
        search: tuple[int, float, float, float],
    ) -> QuerySolution:
        """Algorithm 1 from the (checked) state, as `ForwardModelPlanner.plan` with method secant.

        Args:
            x: model state (nx,), finite.
            p: the model parameter of the current step.
            t_remaining: time to the end of the current step [s], > 0.
            t_next: duration of the next step [s], > 0.
            rate_desired: θ̇_des [rad/s].
            search: (N, ε [rad/s], α [rad], θ_max [rad]) of `SearchConfig`.

        Returns:
            The solution (its arrays are copies).

        Raises:
            WalkmanError: the forward simulation of the current step diverged.
        """
        nx, buffer = self.nx, self._in
        buffer[:nx] = x
        buffer[nx:] = (p, t_remaining, t_next, rate_desired, *search)
        if self._query(*self._pointers) != 0:
            raise WalkmanError(f"forward simulation of the current step diverged from {x}")
        out = self._out
        return QuerySolution(
            X=self._states.T.copy(),
            theta_plus=float(out[0]),
            residual=float(out[1]),
            iterations=int(out[2]),
            evaluations=int(out[3]),
            placement=float(out[4]),
            x_plus=out[_N_OUT:].copy(),
        )


def load_query(model: PlanarModel) -> NativeQuery | None:
    """The compiled query of `model` (built if needed), or None where it cannot be (warned)."""
    try:
        query = NativeQuery(build(model))
    except (NativeBuildError, OSError) as exc:
        _log.warning("compiled forward-model query unavailable, using casadi's path: %s", exc)
        return None
    if (query.nx, query.n_steps) != (model.nx, model.n_steps):
        _log.warning("compiled forward-model query %s does not fit the model", query.path)
        return None
    return query
