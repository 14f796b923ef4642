"""Linear inverted pendulum with piecewise-constant CoM jerk (thesis §3.1-3.2, eq. 3.3, 3.9, 5.21).

Per horizontal axis the knot state is x = [c, ċ, c̈] and the input the CoM jerk u, constant between
knots T apart (§3.2: "the time period between two adjacent knots is T during which CoM jerk is
constant"). The ZMP is the output p = c - K c̈ with K = h/g (eq. 3.2-3.3) or K = C_z/(C̈_z + g)
when a height profile is given (eq. 3.9).

Array convention: a state of several axes is (3, n_axes): rows position, velocity, acceleration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

GRAVITY = 9.81  # [m/s^2]


def jerk_transition(T: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discrete transition of the triple integrator under constant jerk.

    x_{k+1} = A x_k + B u_k, with x = [c, ċ, c̈] and u the jerk on [t_k, t_k + T).

    Args:
        T: knot period [s].

    Returns:
        A (3, 3) and B (3,).
    """
    A = np.array([[1.0, T, T**2 / 2.0], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
    B = np.array([T**3 / 6.0, T**2 / 2.0, T])
    return A, B


def zmp_gain(
    com_height: float | np.ndarray, com_z_acc: float | np.ndarray = 0.0, gravity: float = GRAVITY
) -> np.ndarray:
    """K of the ZMP output p = c - K c̈: h/g (eq. 3.2) or C_z/(C̈_z + g) (eq. 3.9).

    Args:
        com_height: CoM height above the ZMP plane [m], scalar or (n,).
        com_z_acc: vertical CoM acceleration [m/s^2], scalar or (n,).
        gravity: [m/s^2].

    Returns:
        K [s^2], same shape as the broadcast inputs.
    """
    result: np.ndarray = np.asarray(com_height, dtype=float) / (
        np.asarray(com_z_acc, dtype=float) + gravity
    )
    return result


def integrate_jerk(
    state: np.ndarray, jerk: np.ndarray | float, tau: np.ndarray | float
) -> np.ndarray:
    """Closed form between knots: the cubic c(τ) = c0 + ċ0 τ + c̈0 τ²/2 + u τ³/6.

    Args:
        state: (3,) or (3, n_axes) state at the knot.
        jerk: scalar or (n_axes,) jerk [m/s^3].
        tau: time since the knot [s], scalar or (m,) (then the result gains a leading axis).

    Returns:
        State at τ, (3, ...) or (m, 3, ...).
    """
    tau = np.asarray(tau, dtype=float)
    s = np.asarray(state, dtype=float)
    t = tau.reshape(tau.shape + (1,) * (s.ndim - 1))
    c = s[0] + t * (s[1] + t * (s[2] / 2.0 + t * jerk / 6.0))
    v = s[1] + t * (s[2] + t * jerk / 2.0)
    a = s[2] + t * jerk
    return np.stack(np.broadcast_arrays(c, v, a), axis=tau.ndim)


def integrate_lipm(
    position: np.ndarray, velocity: np.ndarray, zmp: np.ndarray, omega: float, tau: float
) -> tuple[np.ndarray, np.ndarray]:
    """Exact LIPM flow with a constant ZMP (eq. 3.3; eq. 5.21 shifted to the ZMP).

    c(τ) = p + (c0 - p) cosh(ωτ) + (ċ0/ω) sinh(ωτ), ω = sqrt(g/h).

    Args:
        position: CoM c0 [m], (n_axes,).
        velocity: ċ0 [m/s], (n_axes,).
        zmp: constant ZMP p [m], (n_axes,).
        omega: ω [1/s].
        tau: duration [s].

    Returns:
        (position, velocity) after τ.
    """
    ch, sh = np.cosh(omega * tau), np.sinh(omega * tau)
    offset = np.asarray(position, dtype=float) - zmp
    return zmp + offset * ch + velocity * sh / omega, offset * omega * sh + velocity * ch


@dataclass(frozen=True)
class Prediction:
    """Batch prediction over N knots: X_k = Phi_k x0 + Psi_k U, k = 1..N (all N, last included).

    Attributes:
        Phi: (N, 3, 3) free response.
        Psi: (N, 3, N) forced response (lower block-triangular in the knot index).
        Zx: (N, 3) ZMP rows p_k = Zx_k x0 + Zu_k U, with the per-knot K.
        Zu: (N, N).
    """

    Phi: np.ndarray
    Psi: np.ndarray
    Zx: np.ndarray
    Zu: np.ndarray


def prediction_matrices(T: float, N: int, K: np.ndarray) -> Prediction:
    """Stack the exact transition over N knots, with ZMP gains K (N,) (eq. 3.4, 3.9).

    Args:
        T: knot period [s].
        N: number of knots.
        K: (N,) ZMP gain at knots 1..N [s^2].

    Returns:
        The Prediction matrices.
    """
    A, B = jerk_transition(T)
    Phi = np.empty((N, 3, 3))
    Psi = np.zeros((N, 3, N))
    phi, psi = np.eye(3), np.zeros((3, N))
    for k in range(N):
        psi = A @ psi
        psi[:, k] = B
        phi = A @ phi
        Phi[k], Psi[k] = phi, psi
    K = np.asarray(K, dtype=float)
    return Prediction(
        Phi, Psi, Phi[:, 0, :] - K[:, None] * Phi[:, 2, :], Psi[:, 0, :] - K[:, None] * Psi[:, 2, :]
    )


def knot_states(state: np.ndarray, jerks: np.ndarray, T: float) -> np.ndarray:
    """States at knots 0..N from a knot-0 state and N jerks, by the exact recursion.

    Args:
        state: (3, n_axes) state at knot 0.
        jerks: (N, n_axes) jerks.
        T: knot period [s].

    Returns:
        (N + 1, 3, n_axes).
    """
    A, B = jerk_transition(T)
    out = np.empty((len(jerks) + 1,) + state.shape)
    out[0] = state
    for k, u in enumerate(jerks):
        out[k + 1] = A @ out[k] + np.outer(B, u)
    return out


def sample_jerk_trajectory(
    t0: float, T: float, knots: np.ndarray, jerks: np.ndarray, t: float
) -> np.ndarray:
    """Sample the piecewise-cubic trajectory at any t (extrapolating the last segment past t_N).

    Args:
        t0: time of knot 0 [s].
        T: knot period [s].
        knots: (N + 1, 3, n_axes) knot states.
        jerks: (N, n_axes).
        t: query time [s].

    Returns:
        (3, n_axes) state at t.
    """
    k = knot_index(t0, T, len(jerks), t)
    return integrate_jerk(knots[k], jerks[k], t - (t0 + k * T))


def knot_index(t0: float, T: float, n_segments: int, t: float) -> int:
    """The jerk segment that holds t: knot k with t0 + k T <= t, clamped to [0, n_segments - 1]."""
    return min(max(math.floor((t - t0) / T + 1e-9), 0), n_segments - 1)


__all__ = [
    "GRAVITY",
    "Prediction",
    "integrate_jerk",
    "integrate_lipm",
    "jerk_transition",
    "knot_index",
    "knot_states",
    "prediction_matrices",
    "sample_jerk_trajectory",
    "zmp_gain",
]
