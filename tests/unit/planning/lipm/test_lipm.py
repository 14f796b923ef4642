"""LIPM with piecewise-constant jerk (model/lipm.py): exact transition, closed forms, sampling."""

import numpy as np
import pytest

from walkman_locomotion.planning.lipm.model import (
    GRAVITY,
    integrate_jerk,
    integrate_lipm,
    jerk_transition,
    knot_states,
    prediction_matrices,
    sample_jerk_trajectory,
    zmp_gain,
)

T = 0.1


def test_transition_is_the_cubic_at_one_period():
    rng = np.random.default_rng(0)
    A, B = jerk_transition(T)
    for _ in range(5):
        x, u = rng.normal(size=3), rng.normal()
        np.testing.assert_allclose(A @ x + B * u, integrate_jerk(x, u, T), atol=1e-14)


def test_cubic_derivatives_are_consistent():
    """Velocity and acceleration of the closed form are the time derivatives of its position."""
    x, u, h = np.array([0.1, -0.4, 2.0]), 7.0, 1e-6
    for tau in (0.0, 0.03, 0.1):
        lo, mid, hi = (
            integrate_jerk(x, u, tau - h),
            integrate_jerk(x, u, tau),
            integrate_jerk(x, u, tau + h),
        )
        assert (hi[0] - lo[0]) / (2 * h) == pytest.approx(mid[1], abs=1e-7)
        assert (hi[1] - lo[1]) / (2 * h) == pytest.approx(mid[2], abs=1e-7)


def test_prediction_matrices_match_the_recursion():
    rng = np.random.default_rng(1)
    N = 16
    x0, U = rng.normal(size=(3, 2)), rng.normal(size=(N, 2))
    K = np.full(N, 0.92 / GRAVITY)
    pred = prediction_matrices(T, N, K)
    X = knot_states(x0, U, T)
    for k in range(N):
        np.testing.assert_allclose(pred.Phi[k] @ x0 + pred.Psi[k] @ U, X[k + 1], atol=1e-12)
        zmp = X[k + 1, 0] - K[k] * X[k + 1, 2]
        np.testing.assert_allclose(pred.Zx[k] @ x0 + pred.Zu[k] @ U, zmp, atol=1e-12)


def test_sampling_is_continuous_and_hits_the_knots():
    rng = np.random.default_rng(2)
    x0, U = rng.normal(size=(3, 2)), rng.normal(size=(8, 2))
    X = knot_states(x0, U, T)
    for k in range(1, 8):
        t_k = 1.0 + k * T
        np.testing.assert_allclose(sample_jerk_trajectory(1.0, T, X, U, t_k), X[k], atol=1e-12)
        before = sample_jerk_trajectory(1.0, T, X, U, t_k - 1e-9)
        np.testing.assert_allclose(before, X[k], atol=1e-7)
    mid = sample_jerk_trajectory(1.0, T, X, U, 1.0 + 2.5 * T)
    np.testing.assert_allclose(mid, integrate_jerk(X[2], U[2], 0.5 * T), atol=1e-12)


def test_lipm_flow_solves_the_ode_and_is_eq_5_21_at_zero_zmp():
    h, p = 0.92, np.array([0.05, -0.1])
    omega = np.sqrt(GRAVITY / h)
    c0, v0 = np.array([0.0, 0.02]), np.array([0.3, -0.1])
    eps = 1e-4
    for tau in (0.1, 0.5):
        c_lo, _ = integrate_lipm(c0, v0, p, omega, tau - eps)
        c, v = integrate_lipm(c0, v0, p, omega, tau)
        c_hi, _ = integrate_lipm(c0, v0, p, omega, tau + eps)
        np.testing.assert_allclose((c_hi - 2 * c + c_lo) / eps**2, omega**2 * (c - p), rtol=1e-5)
        np.testing.assert_allclose((c_hi - c_lo) / (2 * eps), v, rtol=1e-6)
    c, _ = integrate_lipm(c0, v0, np.zeros(2), omega, 0.4)
    Tc = 1.0 / omega
    np.testing.assert_allclose(c, c0 * np.cosh(0.4 / Tc) + Tc * v0 * np.sinh(0.4 / Tc))


def test_zmp_gain_constant_height_and_height_change():
    assert zmp_gain(0.92) == pytest.approx(0.92 / GRAVITY)
    assert zmp_gain(0.92, 1.0) == pytest.approx(0.92 / (GRAVITY + 1.0))  # eq. 3.9


def test_jerk_plan_is_a_lipm_trajectory_between_knots():
    """The CoM of a jerk plan is reproduced by the LIPM (3.3) fed the plan's own ZMP p = c - K c̈."""
    rng = np.random.default_rng(3)
    h = 0.92
    K, omega = h / GRAVITY, np.sqrt(GRAVITY / h)
    x0, U = np.array([[0.0], [0.2], [0.1]]), rng.normal(scale=2.0, size=(5, 1))
    X = knot_states(x0, U, T)
    c, v, dt = x0[0].copy(), x0[1].copy(), 1e-4
    for i in range(int(round(5 * T / dt))):
        s = sample_jerk_trajectory(0.0, T, X, U, (i + 0.5) * dt)  # midpoint ZMP, O(dt^2)
        c, v = integrate_lipm(c, v, s[0] - K * s[2], omega, dt)
    np.testing.assert_allclose(c, X[-1, 0], atol=1e-6)
    np.testing.assert_allclose(v, X[-1, 1], atol=1e-5)
