"""Swing-foot trajectories: boundary conditions, apex, yaw, derivatives, in-flight retargeting."""

import numpy as np
import pytest

from walkman_locomotion.planning.footsteps.contact_schedule import FootPose
from walkman_locomotion.planning.footsteps.swing import SwingTrajectory

START = FootPose(np.array([0.0, -0.175, 0.0]), 0.1)
END = FootPose(np.array([0.24, -0.2, 0.05]), 0.4)


def test_boundary_conditions_at_lift_off_and_touch_down():
    swing = SwingTrajectory.plan(START, END, 1.0, 1.6, 0.06)
    for t, pose in ((1.0, START), (1.6, END)):
        p = swing.sample(t)
        np.testing.assert_allclose(p.position, pose.position, atol=1e-12)
        assert p.yaw == pytest.approx(pose.yaw)
        np.testing.assert_allclose(p.velocity, 0.0, atol=1e-10)
        np.testing.assert_allclose(p.acceleration, 0.0, atol=1e-9)
        assert p.yaw_rate == pytest.approx(0.0, abs=1e-10)
        assert p.yaw_acceleration == pytest.approx(0.0, abs=1e-9)


def test_apex_height_at_mid_swing_and_clamping_outside():
    swing = SwingTrajectory.plan(START, END, 1.0, 1.6, 0.06)
    assert swing.sample(1.3).position[2] == pytest.approx(0.05 + 0.06)
    z = [swing.sample(t).position[2] for t in np.linspace(1.0, 1.6, 61)]
    assert min(z) >= -1e-12 and max(z) < 0.05 + 0.06 + 0.01
    np.testing.assert_allclose(swing.sample(0.5).position, START.position)
    np.testing.assert_allclose(swing.sample(2.0).position, END.position)


def test_yaw_takes_the_short_way_round():
    a, b = FootPose(np.zeros(3), 3.0), FootPose(np.array([0.1, 0.0, 0.0]), -3.0)
    swing = SwingTrajectory.plan(a, b, 0.0, 0.5, 0.05)
    yaws = np.array([swing.sample(t).yaw for t in np.linspace(0.0, 0.5, 21)])
    assert np.all(np.diff(yaws) >= -1e-12)  # increasing through pi, not decreasing through 0
    assert yaws[-1] == pytest.approx(2 * np.pi - 3.0)


def test_velocity_and_acceleration_are_derivatives_of_the_pose():
    swing = SwingTrajectory.plan(START, END, 1.0, 1.6, 0.06)
    h = 1e-6
    for t in (1.1, 1.3, 1.45):
        lo, mid, hi = swing.sample(t - h), swing.sample(t), swing.sample(t + h)
        np.testing.assert_allclose((hi.position - lo.position) / (2 * h), mid.velocity, atol=1e-6)
        np.testing.assert_allclose(
            (hi.velocity - lo.velocity) / (2 * h), mid.acceleration, atol=1e-4
        )
        assert (hi.yaw - lo.yaw) / (2 * h) == pytest.approx(mid.yaw_rate, abs=1e-6)


def test_retarget_is_continuous_and_lands_at_rest_on_the_new_foothold():
    swing = SwingTrajectory.plan(START, END, 1.0, 1.6, 0.06)
    target = FootPose(np.array([0.2, -0.3, 0.0]), 0.2)
    moved = swing.retarget(target, 1.35)
    before, after = swing.sample(1.35), moved.sample(1.35)
    np.testing.assert_allclose(after.position, before.position, atol=1e-12)
    np.testing.assert_allclose(after.velocity, before.velocity, atol=1e-10)
    np.testing.assert_allclose(after.acceleration, before.acceleration, atol=1e-8)
    land = moved.sample(1.6)
    np.testing.assert_allclose(land.position, [0.2, -0.3, 0.05], atol=1e-12)  # height kept
    assert land.yaw == pytest.approx(0.2)
    np.testing.assert_allclose(land.velocity, 0.0, atol=1e-9)
    np.testing.assert_allclose(land.acceleration, 0.0, atol=1e-7)
    assert moved.end.position[2] == pytest.approx(0.05)


def test_xy_fraction_gets_over_the_foothold_first_then_comes_down_vertically():
    """An early touch-down on a step the planner did not know lands where planned (§3.3.1)."""
    swing = SwingTrajectory.plan(START, END, 1.0, 1.6, 0.06, xy_fraction=0.75)
    over = swing.sample(1.45)  # 75 % of the swing: over the foothold, at rest horizontally
    np.testing.assert_allclose(over.position[:2], END.position[:2], atol=1e-12)
    assert over.yaw == pytest.approx(END.yaw)
    np.testing.assert_allclose(over.velocity[:2], 0.0, atol=1e-10)
    assert over.position[2] > END.position[2] + 0.02  # still above it
    for t in (1.5, 1.55):  # then straight down
        p = swing.sample(t)
        np.testing.assert_allclose(p.position[:2], END.position[:2], atol=1e-12)
        assert p.velocity[2] < 0.0
    full = SwingTrajectory.plan(START, END, 1.0, 1.6, 0.06)
    assert swing.sample(1.3).position[2] == pytest.approx(full.sample(1.3).position[2])  # same z
    moved = swing.retarget(FootPose(np.array([0.2, -0.3, 0.0]), 0.2), 1.2)  # before 75 %: kept
    np.testing.assert_allclose(moved.sample(1.45).position[:2], [0.2, -0.3], atol=1e-12)


def test_retarget_after_the_swing_time_keeps_the_swing() -> None:
    """No time left to move (a late touch-down waiting for its contact): nothing to retarget."""
    swing = SwingTrajectory.plan(START, END, 1.0, 1.6, 0.06)
    assert swing.retarget(FootPose(np.array([0.3, -0.2, 0.0]), 0.0), 1.7) is swing
