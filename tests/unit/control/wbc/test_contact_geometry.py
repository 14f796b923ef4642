"""Sole wrench geometry (control/contact_geometry.py): CoP per sole and the ZMP of both feet."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from walkman_locomotion.control.wbc.contact_geometry import (
    cop_world,
    zmp_of_world_wrenches,
    zmp_world,
)


def _wrench_at_cop(cop_local: np.ndarray, f: np.ndarray) -> np.ndarray:
    """A sole wrench [f; m] at the sole origin of force f applied at a point of the sole."""
    return np.concatenate((f, np.cross(cop_local, f)))


def test_flat_double_support_zmp_is_the_force_weighted_mean_of_the_cops() -> None:
    T_l = pin.SE3(np.eye(3), np.array([0.0, 0.1, 0.0]))  # noqa: N806
    T_r = pin.SE3(np.eye(3), np.array([0.05, -0.1, 0.0]))  # noqa: N806
    w_l = _wrench_at_cop(np.array([0.02, -0.01, 0.0]), np.array([0.0, 0.0, 300.0]))
    w_r = _wrench_at_cop(np.array([-0.03, 0.02, 0.0]), np.array([0.0, 0.0, 100.0]))
    zmp = zmp_world((T_l, T_r), np.vstack((w_l, w_r)))
    expected = (300.0 * cop_world(T_l, w_l) + 100.0 * cop_world(T_r, w_r)) / 400.0
    np.testing.assert_allclose(zmp, expected, atol=1e-12)


def test_single_support_zmp_is_the_stance_cop_wherever_the_swing_foot_is() -> None:
    """With a horizontal force on the stance foot, the ZMP stays its CoP: the plane is the loaded
    sole's (at the two soles' mean height it moved by 5 cm x f_x / f_z = 3 mm here)."""
    stance = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, 0.3), np.array([0.3, -0.1, 0.05]))
    swing = pin.SE3(np.eye(3), np.array([0.6, 0.1, 0.15]))  # 10 cm above the stance sole
    w = _wrench_at_cop(np.array([0.04, 0.01, 0.0]), np.array([40.0, -25.0, 650.0]))
    for soles, wrenches in (
        ((stance, swing), (w, np.zeros(6))),
        ((swing, stance), (np.zeros(6), w)),
    ):
        world = tuple(
            np.vstack((wr[:3], wr[3:])) @ T.rotation.T
            for T, wr in zip(soles, wrenches, strict=True)
        )
        zmp = zmp_of_world_wrenches(world, (soles[0].translation, soles[1].translation))
        np.testing.assert_allclose(zmp, cop_world(stance, w), atol=1e-12)
