"""The stance the whole-body controller holds without a reference, and its optional CoM sway."""

from __future__ import annotations

import numpy as np
import pytest

from walkman_locomotion.control.wbc.stance import StanceHold, smoothstep
from walkman_msgs_py.records import EstimatedStateRecord, Pose

YAW = 0.3


def _estimate() -> EstimatedStateRecord:
    quat = np.array([0.0, 0.0, np.sin(YAW / 2), np.cos(YAW / 2)])
    soles = (Pose(np.array([0.0, 0.2, 0.0]), quat), Pose(np.array([0.1, -0.2, 0.0]), quat))
    return EstimatedStateRecord(
        1.0,
        Pose(),
        np.zeros(3),
        np.zeros(3),
        np.array([0.3, 0.1, 0.9]),
        np.zeros(3),
        soles,
        (True, True),
    )


def test_smoothstep_ends_and_derivatives() -> None:
    assert smoothstep(0.0, 2.0) == (0.0, 0.0, 0.0) and smoothstep(1.0, 2.0) == (1.0, 0.0, 0.0)
    s, ds, _ = smoothstep(0.5, 2.0)
    assert s == pytest.approx(0.5) and ds == pytest.approx(30 * 0.0625 / 2.0)
    h = 1e-6  # ds/dt by finite differences in t = 2 tau
    assert ds == pytest.approx(
        (smoothstep(0.5 + h / 4, 2.0)[0] - smoothstep(0.5 - h / 4, 2.0)[0]) / h, rel=1e-6
    )


def test_transition_to_the_feet_centre_then_hold() -> None:
    centers = (np.array([0.0, 0.01, 0.0]), np.array([0.0, -0.01, 0.0]))
    stance = StanceHold(_estimate(), centers, np.zeros(12), transition=1.0)
    final = stance.targets
    R = np.array([[np.cos(YAW), -np.sin(YAW), 0], [np.sin(YAW), np.cos(YAW), 0], [0, 0, 1]])  # noqa: N806
    mid = 0.5 * (
        np.array([0.0, 0.2, 0.0]) + R @ centers[0] + np.array([0.1, -0.2, 0.0]) + R @ centers[1]
    )
    np.testing.assert_allclose(final.p_com, [mid[0], mid[1], 0.9], atol=1e-12)
    np.testing.assert_allclose(final.R_base, R, atol=1e-12)  # upright, the feet's yaw
    assert final.contact == (True, True)
    np.testing.assert_allclose(
        stance.at(1.0).p_com, [0.3, 0.1, 0.9], atol=1e-12
    )  # starts where the CoM is
    np.testing.assert_allclose(
        stance.at(1.5).p_com, 0.5 * (final.p_com + np.array([0.3, 0.1, 0.9]))
    )
    assert stance.at(2.5) is final


def test_sway_about_the_stance() -> None:
    centers = (np.zeros(3), np.zeros(3))
    stance = StanceHold(
        _estimate(),
        centers,
        np.zeros(12),
        transition=0.5,
        sway_amplitude=(0.0, 0.05, 0.0),
        sway_frequency=0.5,
        sway_ramp=1.0,
    )
    c0 = stance.targets.p_com
    t = 1.0 + 0.5 + 2.5  # start + transition + 1.25 periods (the ramp is over after 1 s)
    target = stance.at(t)
    np.testing.assert_allclose(target.p_com, c0 + [0.0, 0.05, 0.0], atol=1e-12)
    np.testing.assert_allclose(target.v_com, 0.0, atol=1e-12)
    np.testing.assert_allclose(target.a_com, [0.0, -0.05 * np.pi**2, 0.0], atol=1e-12)
