"""Boundary-value polynomials (the quintic joins of §3.2.4, swing-foot profiles), derivatives."""

from __future__ import annotations

import numpy as np


def quintic(start: np.ndarray, end: np.ndarray, duration: float) -> np.ndarray:
    """Quintic matching position, velocity and acceleration at both ends.

    Args:
        start: (3,) or (3, n): value, first and second derivative at τ = 0.
        end: same at τ = duration.
        duration: [s], > 0.

    Returns:
        Coefficients c_0..c_5 of Σ c_i τ^i, (6,) or (6, n).
    """
    D = duration
    x0, v0, a0 = np.asarray(start, dtype=float)
    x1, v1, a1 = np.asarray(end, dtype=float)
    c3 = (20.0 * (x1 - x0) - (8.0 * v1 + 12.0 * v0) * D - (3.0 * a0 - a1) * D**2) / (2.0 * D**3)
    c4 = (30.0 * (x0 - x1) + (14.0 * v1 + 16.0 * v0) * D + (3.0 * a0 - 2.0 * a1) * D**2) / (
        2.0 * D**4
    )
    c5 = (12.0 * (x1 - x0) - 6.0 * (v1 + v0) * D - (a0 - a1) * D**2) / (2.0 * D**5)
    return np.stack([x0, v0, a0 / 2.0, c3, c4, c5])


def apex_sextic(z0: float, z1: float, apex: float, duration: float) -> np.ndarray:
    """Degree-6 profile z0 -> z1, at rest (zero velocity and acceleration) at both ends.

    Args:
        z0: value at 0 [m].
        z1: value at `duration` [m].
        apex: value at duration / 2 [m].
        duration: [s], > 0.

    Returns:
        Coefficients c_0..c_6 in τ (seconds), (7,).
    """
    # In s = τ / D: c0 = z0, c1 = c2 = 0; the remaining four from z(1), z'(1), z''(1), z(1/2).
    M = np.array([[1, 1, 1, 1], [3, 4, 5, 6], [6, 12, 20, 30], [1 / 8, 1 / 16, 1 / 32, 1 / 64]])
    rhs = np.array([z1 - z0, 0.0, 0.0, apex - z0])
    c = np.r_[z0, 0.0, 0.0, np.linalg.solve(M, rhs)]
    result: np.ndarray = c / duration ** np.arange(7)
    return result


def evaluate(coefficients: np.ndarray, tau: float) -> np.ndarray:
    """Value, first and second derivative of Σ c_i τ^i at τ.

    Args:
        coefficients: (m,) or (m, n).
        tau: [s].

    Returns:
        (3,) or (3, n).
    """
    c = np.asarray(coefficients, dtype=float)
    n = len(c)
    # rows τ^i, i τ^(i-1), i (i-1) τ^(i-2) in plain floats, then one product (called every tick:
    # on a handful of numbers numpy's per-call overhead exceeds the arithmetic)
    p = [1.0] * n
    tau = float(tau)
    for k in range(1, n):
        p[k] = p[k - 1] * tau
    d1 = [0.0] + [k * p[k - 1] for k in range(1, n)]
    d2 = [0.0, 0.0][:n] + [k * (k - 1) * p[k - 2] for k in range(2, n)]
    result: np.ndarray = np.array([p, d1, d2]).dot(c)
    return result


__all__ = ["apex_sextic", "evaluate", "quintic"]
