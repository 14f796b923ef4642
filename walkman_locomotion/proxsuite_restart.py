"""The restart both proxsuite users (the WBC QP, the LIPM MPCs) take after a failed warm solve.

A warm-started proxsuite solve that fails (a false PRIMAL_INFEASIBLE after a violent state
change, e.g. a push or walking on straight legs) leaves its result as the starting point of the
next one, which then fails too. `init` in warm mode keeps that result: the restart switches to the
equality-constrained initial guess first. The C++ twin is `Kernel::solve_cold` in
control/wbc/native/wbc_kernel.cpp.
"""

from __future__ import annotations

import numpy as np
import proxsuite

EQUALITY_CONSTRAINED = proxsuite.proxqp.InitialGuess.EQUALITY_CONSTRAINED_INITIAL_GUESS


def solve_from_scratch(
    qp: proxsuite.proxqp.dense.QP,
    problem: tuple[np.ndarray | None, ...],
    then: proxsuite.proxqp.InitialGuess,
) -> None:
    """Init and solve `qp` from the equality-constrained guess, then set the initial guess `then`.

    Args:
        qp: a proxsuite dense QP.
        problem: (H, g, A, b, C, l, u) as `QP.init` takes them (None for absent parts).
        then: the initial guess of the solves after this one (set after the solve: proxsuite
            crashes when it is switched before any result exists).
    """
    qp.settings.initial_guess = EQUALITY_CONSTRAINED
    qp.init(*problem)
    qp.solve()
    qp.settings.initial_guess = then


__all__ = ["EQUALITY_CONSTRAINED", "solve_from_scratch"]
