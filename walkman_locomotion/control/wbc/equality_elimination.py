"""The WBC QP's equalities (5.7, 5.9) eliminated: X = X_0 + Z z, the QP solved over z alone.

The floating-base rows (5.7) and the no-slip or zero-wrench rows of both feet (5.9) are 18
equalities A X = b on the nv + 12 unknowns. With A^T = Q R (Householder QR, Q = [Q_1 Z]):

    X_0 = Q_1 R_1^-T b          the minimum-norm solution of A X = b
    Z                           an orthonormal basis of A's null space (nv + 12 - 18 columns)
    min_z 1/2 z^T (T Z)^T (T Z) z + eps/2 ||D (X_0 + Z z)||^2 + (T Z)^T (T X_0 - r) . z
    s.t.  l - C X_0 <= C Z z <= u - C X_0

for the stacked weighted task rows T X ~ r (H = T^T T + eps D^2, g = -T^T r). The same
problem as the full one (same solution and inequality multipliers); proxsuite's update and solve
on 12 unknowns and no equalities are cheaper than on 30 and 18 (bench/bench_wbc.py). A keeps
full rank in the walking states, straight legs in double support included; should it lose rank,
`factor` says so and the caller solves the full QP. The C++ twin is in
control/wbc/native/wbc_kernel.cpp (the same steps; it skips the blocks of T and C that are zero by
construction).
"""

from __future__ import annotations

import numpy as np

RANK_TOLERANCE = 1e-9  # |R_ii| below this x max |R_ii|: A is taken as rank-deficient


class EqualityElimination:
    """The null-space form of a QP with m equalities on n unknowns (buffers made once).

    Attributes:
        Z: (n, n - m) orthonormal null-space basis of the last factored A.
        x0: (n,) minimum-norm solution of the last A x = b.
        H, g, C, l, u: the reduced problem of the last `reduce`.
    """

    def __init__(self, n: int, m: int, n_in: int) -> None:
        """Buffers for n unknowns, m equalities and n_in inequality rows."""
        self._n, self._m = n, m
        self.Z = np.zeros((n, n - m))
        self.x0 = np.zeros(n)
        self.H = np.zeros((n - m, n - m))
        self.g = np.zeros(n - m)
        self.C = np.zeros((n_in, n - m))
        self.l = np.zeros(n_in)
        self.u = np.zeros(n_in)
        self._Q1 = np.zeros((n, m))
        self._R1 = np.zeros((m, m))

    def factor(self, A: np.ndarray, b: np.ndarray) -> bool:  # noqa: N803
        """QR of A^T: Z and x0 for A x = b; False (nothing usable) if A is rank-deficient."""
        m = self._m
        Q, R = np.linalg.qr(A.T, mode="complete")  # noqa: N806
        diagonal = np.abs(np.diagonal(R))
        if not diagonal.min() > RANK_TOLERANCE * diagonal.max():  # also catches NaN
            return False
        self._Q1[:], self._R1[:], self.Z[:] = Q[:, :m], R[:m], Q[:, m:]
        np.matmul(self._Q1, np.linalg.solve(self._R1.T, b), out=self.x0)
        return True

    def reduce(
        self,
        T: np.ndarray,  # noqa: N803
        r: np.ndarray,
        reg: np.ndarray,
        C: np.ndarray,  # noqa: N803
        l: np.ndarray,  # noqa: E741
        u: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, None, None, np.ndarray, np.ndarray, np.ndarray]:
        """The reduced (H, g, None, None, C, l, u) of min ||T x - r||^2/2 + x.reg.x/2 s.t. l<=Cx<=u.

        Args:
            T: stacked weighted task rows.
            r: their references.
            reg: (n,) the regularization's diagonal (eps D^2).
            C: inequality rows.
            l: lower bounds (-1e20 stays far beyond any C x0).
            u: upper bounds.
        """
        Z, x0 = self.Z, self.x0  # noqa: N806
        TZ = T @ Z  # noqa: N806
        np.matmul(TZ.T, TZ, out=self.H)
        self.H += Z.T @ (reg[:, None] * Z)
        np.matmul(T @ x0 - r, TZ, out=self.g)
        self.g += (reg * x0) @ Z
        np.matmul(C, Z, out=self.C)
        Cx0 = C @ x0  # noqa: N806
        np.subtract(l, Cx0, out=self.l)
        np.subtract(u, Cx0, out=self.u)
        return self.H, self.g, None, None, self.C, self.l, self.u

    def solution(self, z: np.ndarray) -> np.ndarray:
        """The full solution x = x0 + Z z (a new array) of a reduced one z."""
        result: np.ndarray = self.x0 + self.Z @ z
        return result

    def equality_multipliers(self, residual: np.ndarray) -> np.ndarray:
        """The equalities' multipliers y: A^T y = -residual, residual = H x + g + C^T z.

        The full problem's stationarity (proxsuite's signs), H x + g + A^T y + C^T z = 0, solved
        by R_1 y = -Q_1^T residual.
        """
        return np.linalg.solve(self._R1, -self._Q1.T @ residual)


__all__ = ["RANK_TOLERANCE", "EqualityElimination"]
