"""Sole wrench geometry: the QP's contact-wrench rows (Eq. 5.10-5.11), CoP and ZMP (diagnostics).

A sole wrench [f; m] is the ground's wrench on the foot in the sole frame at its origin; its CoP in
the sole is (-m_y / f_z, m_x / f_z, 0). The ZMP of both feet is taken on the horizontal plane at the
loaded soles' height (their origins' heights weighted by their normal forces: the stance sole's in
single support, the common one on flat ground): with the total force f and moment tau about the
world origin, the point p on that plane where the horizontal moment vanishes, tau_h(p) = 0. (At
the soles' plain mean height a swinging foot 10 cm up moved the single-support ZMP off the stance
foot's CoP by 5 cm x f_x / f_z.)
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

MIN_FZ = 1.0  # [N] below this a CoP is undefined (reported at the sole origin / feet midpoint)
WRENCH_ROWS = 11  # rows of contact_wrench_rows


def contact_wrench_rows(rectangle: tuple[float, float, float, float], mu: float) -> np.ndarray:
    """Constant rows G (11, 6) on a sole wrench [f; m]: G[:10] lambda <= 0 and G[10] lambda = f_z.

    Args:
        rectangle: (x_min, x_max, y_min, y_max) CoP bounds in the sole frame [m].
        mu: friction coefficient [-].
    """
    x0, x1, y0, y1 = rectangle
    r_yaw = min(x1 - x0, y1 - y0) / 2.0
    return np.array(
        [
            [1.0, 0.0, -mu, 0.0, 0.0, 0.0],  # f_x <= mu f_z
            [-1.0, 0.0, -mu, 0.0, 0.0, 0.0],
            [0.0, 1.0, -mu, 0.0, 0.0, 0.0],
            [0.0, -1.0, -mu, 0.0, 0.0, 0.0],
            [0.0, 0.0, -x1, 0.0, -1.0, 0.0],  # CoP x = -m_y / f_z <= x_max
            [0.0, 0.0, x0, 0.0, 1.0, 0.0],  # CoP x >= x_min
            [0.0, 0.0, -y1, 1.0, 0.0, 0.0],  # CoP y = m_x / f_z <= y_max
            [0.0, 0.0, y0, -1.0, 0.0, 0.0],  # CoP y >= y_min
            [0.0, 0.0, -mu * r_yaw, 0.0, 0.0, 1.0],  # |m_z| <= mu r f_z
            [0.0, 0.0, -mu * r_yaw, 0.0, 0.0, -1.0],
            [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],  # f_z (bounded below by f_min)
        ]
    )


def cop_world(T: pin.SE3, wrench: np.ndarray) -> np.ndarray:  # noqa: N803
    """CoP [m] (3,) in the world of a sole wrench [f; m] (sole frame, at its origin).

    An unloaded foot (f_z < MIN_FZ) reports its sole origin.
    """
    fz = wrench[2]
    if fz < MIN_FZ:
        result: np.ndarray = T.translation.copy()
        return result
    result = T.act(np.array([-wrench[4] / fz, wrench[3] / fz, 0.0]))
    return result


def zmp_world(placements: tuple[pin.SE3, pin.SE3], wrenches: np.ndarray) -> np.ndarray:
    """ZMP [m] (3,) of both soles' wrenches (2, 6) on the horizontal plane of the loaded soles."""
    R_l, R_r = placements[0].rotation, placements[1].rotation  # noqa: N806
    world = (wrenches[0].reshape(2, 3).dot(R_l.T), wrenches[1].reshape(2, 3).dot(R_r.T))
    return zmp_of_world_wrenches(world, (placements[0].translation, placements[1].translation))


def zmp_of_world_wrenches(
    world: tuple[np.ndarray, np.ndarray], p: tuple[np.ndarray, np.ndarray]
) -> np.ndarray:
    """ZMP [m] (3,) of two wrenches as (2, 3) rows [f; m], world axes, at the sole origins p."""
    # a dozen products: plain floats (numpy's per-call overhead would exceed the arithmetic)
    (f_l, m_l), (f_r, m_r) = world[0].tolist(), world[1].tolist()
    pl, pr = p[0].tolist(), p[1].tolist()
    fz = f_l[2] + f_r[2]
    if fz < MIN_FZ:
        return np.array([0.5 * (pl[0] + pr[0]), 0.5 * (pl[1] + pr[1]), 0.5 * (pl[2] + pr[2])])
    load_l, load_r = max(f_l[2], 0.0), max(f_r[2], 0.0)  # the plane of the loaded soles
    z0 = (load_l * pl[2] + load_r * pr[2]) / (load_l + load_r)
    # moment about the world origin: m + p x f
    tau_x = m_l[0] + m_r[0] + pl[1] * f_l[2] - pl[2] * f_l[1] + pr[1] * f_r[2] - pr[2] * f_r[1]
    tau_y = m_l[1] + m_r[1] + pl[2] * f_l[0] - pl[0] * f_l[2] + pr[2] * f_r[0] - pr[0] * f_r[2]
    x = (z0 * (f_l[0] + f_r[0]) - tau_y) / fz
    return np.array([x, (tau_x + z0 * (f_l[1] + f_r[1])) / fz, z0])


__all__ = [
    "MIN_FZ",
    "WRENCH_ROWS",
    "contact_wrench_rows",
    "cop_world",
    "zmp_of_world_wrenches",
    "zmp_world",
]
