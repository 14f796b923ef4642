"""The null-space form of a QP (control/equality_elimination.py) on random problems."""

from __future__ import annotations

import numpy as np

from walkman_locomotion.control.wbc.equality_elimination import EqualityElimination

N, M, N_IN = 30, 18, 20  # the lower-body WBC's unknowns and equalities


def _problem(seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((M, N))  # noqa: N806
    b = rng.standard_normal(M)
    T = rng.standard_normal((40, N))  # noqa: N806
    r = rng.standard_normal(40)
    reg = rng.uniform(1e-6, 1e-3, N)
    C = rng.standard_normal((N_IN, N))  # noqa: N806
    l, u = -rng.uniform(0.1, 1.0, N_IN), rng.uniform(0.1, 1.0, N_IN)  # noqa: E741
    return A, b, T, r, reg, C, l, u


def test_x0_solves_the_equalities_and_z_spans_their_null_space() -> None:
    A, b, *_ = _problem(0)  # noqa: N806
    elimination = EqualityElimination(N, M, N_IN)
    assert elimination.factor(A, b)
    Z = elimination.Z  # noqa: N806
    np.testing.assert_allclose(A @ elimination.x0, b, atol=1e-12)
    np.testing.assert_allclose(A @ Z, 0.0, atol=1e-12)
    np.testing.assert_allclose(Z.T @ Z, np.eye(N - M), atol=1e-12)
    np.testing.assert_allclose(elimination.x0, np.linalg.pinv(A) @ b, atol=1e-12)  # min norm


def test_the_reduced_problem_is_the_full_one_over_the_null_space() -> None:
    """Same cost up to a constant, same inequality rows, at every x = x0 + Z z."""
    A, b, T, r, reg, C, l, u = _problem(1)  # noqa: N806, E741
    elimination = EqualityElimination(N, M, N_IN)
    assert elimination.factor(A, b)
    H_z, g_z, A_z, b_z, C_z, l_z, u_z = elimination.reduce(T, r, reg, C, l, u)  # noqa: N806
    assert A_z is None and b_z is None
    H, g = T.T @ T + np.diag(reg), -T.T @ r  # noqa: N806
    rng = np.random.default_rng(2)
    costs = []
    for _ in range(4):
        z = rng.standard_normal(N - M)
        x = elimination.solution(z)
        np.testing.assert_allclose(A @ x, b, atol=1e-12)
        full = 0.5 * x @ H @ x + g @ x
        costs.append(full - (0.5 * z @ H_z @ z + g_z @ z))
        np.testing.assert_allclose(C @ x - l, C_z @ z - l_z, atol=1e-12)
        np.testing.assert_allclose(u - C @ x, u_z - C_z @ z, atol=1e-12)
    np.testing.assert_allclose(costs, costs[0], atol=1e-9)  # the constant of x0


def test_equality_multipliers_restore_the_full_stationarity() -> None:
    A, b, T, r, reg, C, *_ = _problem(3)  # noqa: N806
    elimination = EqualityElimination(N, M, N_IN)
    assert elimination.factor(A, b)
    y_true = np.random.default_rng(4).standard_normal(M)
    y = elimination.equality_multipliers(-A.T @ y_true)
    np.testing.assert_allclose(y, y_true, atol=1e-10)


def test_rank_deficient_or_non_finite_equalities_are_refused() -> None:
    A, b, *_ = _problem(5)  # noqa: N806
    elimination = EqualityElimination(N, M, N_IN)
    deficient = A.copy()
    deficient[-1] = deficient[0] + deficient[1]  # row 17 repeats rows 0 + 1
    assert not elimination.factor(deficient, b)
    broken = A.copy()
    broken[3, 4] = np.nan
    assert not elimination.factor(broken, b)
    assert elimination.factor(A, b)
