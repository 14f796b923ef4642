"""The measured state carried over the actuation delay, so the QP answers the state it acts on.

A command computed from the state of t acts from t + d (d: a robot's bus and driver; in lockstep
the bridge's `command_delay` ticks). Over d the robot follows the command already sent, whose
accelerations are the last QP solution's q̈, so the QP gets

    v(t + d) = v + q̈ d,    q(t + d) = q ⊕ (v d + q̈ d²/2)

(⊕: Pinocchio's integration on the free flyer's SE(3) and the joints): exact for the joints and
to O(d³) for the free flyer if q̈ is held over d. It is for d up to one control period (the
command acting over it is the last one sent); a longer delay holds the last q̈ over all of it.
Measured in scenario runs with the bridge's `command_delay` 1 (`nodes.sim_bridge`): blind_step's
worst CoP outside its sole 1.30 mm uncompensated at 1 tick, 1.03 mm compensated (0.80 without
a delay); walk_push's 0.35 -> 0.28 mm, but its stance feet spin more (8.4 -> 12.9 mrad).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def carried_state(
    model: pin.Model, q: np.ndarray, v: np.ndarray, a: np.ndarray, delay: float
) -> tuple[np.ndarray, np.ndarray]:
    """(q, v) of the configuration q (nq,), velocity v (nv,) after `delay` [s] at acceleration a."""
    return pin.integrate(model, q, v * delay + a * (0.5 * delay * delay)), v + a * delay


__all__ = ["carried_state"]
