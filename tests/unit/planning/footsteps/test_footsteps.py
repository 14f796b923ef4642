"""Footstep generation (eq. 3.6), reach clamping, stopping, plan validation, contact schedule."""

from dataclasses import replace

import numpy as np
import pytest

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.footsteps.contact_schedule import (
    ContactSchedule,
    FootPose,
    Support,
)
from walkman_locomotion.planning.footsteps.velocity import (
    Footstep,
    FootstepConfig,
    FootstepGenerator,
    validate_footsteps,
)
from walkman_locomotion.planning.support_polygon import rotation_2d
from walkman_msgs_py.records import LEFT, RIGHT

CFG = FootstepConfig()
L = CFG.half_foot_distance
LEFT0 = FootPose(np.array([0.0, L, 0.0]), 0.0)
RIGHT0 = FootPose(np.array([0.0, -L, 0.0]), 0.0)


def relative(support: FootPose, step: Footstep) -> np.ndarray:
    return rotation_2d(support.yaw).T @ (step.position[:2] - support.xy)


def test_straight_walk_alternates_on_lines_2l_apart():
    steps = FootstepGenerator(CFG).generate((0.3, 0.0, 0.0), RIGHT, LEFT0, RIGHT0)
    M = 0.3 * CFG.step_duration
    assert [s.side for s in steps] == [RIGHT, LEFT, RIGHT, LEFT]
    for i, s in enumerate(steps):
        assert s.position[0] == pytest.approx((i + 1) * M)
        assert s.position[1] == pytest.approx(-L if s.side == RIGHT else L)
        assert s.yaw == 0.0
        assert (
            s.swing_duration == CFG.swing_duration and s.transfer_duration == CFG.transfer_duration
        )


def test_eq_3_6_turning_in_place_keeps_the_feet_on_a_circle_about_the_centre():
    """M = 0: the turning centre P_l + R(θ^k)[0, -L] stays put, each sole lands at distance L from
    it at its new yaw, the feet end 2L apart and the total yaw is n ω T_step."""
    cfg = replace(CFG, n_steps=6)
    wz = 0.25
    steps = FootstepGenerator(cfg).generate((0.0, 0.0, wz), LEFT, LEFT0, RIGHT0)
    dtheta = wz * cfg.step_duration
    centre = np.zeros(2)
    for i, s in enumerate(steps):
        assert s.yaw == pytest.approx((i + 1) * dtheta)
        outward = rotation_2d(s.yaw) @ np.array([0.0, L if s.side == LEFT else -L])
        np.testing.assert_allclose(s.position[:2], centre + outward, atol=1e-12)
    last, before = steps[-1], steps[-2]
    assert np.linalg.norm(last.position[:2] - before.position[:2]) == pytest.approx(
        2 * L * np.cos(dtheta / 2)
    )  # the last sole is one step of yaw ahead of the other
    assert steps[-1].yaw == pytest.approx(6 * dtheta)


def test_turning_while_walking_follows_eq_3_6():
    M, dtheta = np.array([0.1, 0.0]), 0.2
    steps = FootstepGenerator(CFG).generate(
        (M[0] / CFG.step_duration, 0.0, dtheta / CFG.step_duration), RIGHT, LEFT0, RIGHT0
    )
    left = LEFT0
    s = steps[0]  # right step from the left support, eq. 3.6 literally
    expected = left.xy + rotation_2d(0.0) @ [0, -L] + rotation_2d(dtheta) @ (M + [0, -L])
    np.testing.assert_allclose(s.position[:2], expected, atol=1e-12)
    assert s.yaw == pytest.approx(dtheta)


def test_reach_is_clamped_in_the_support_frame():
    gen = FootstepGenerator(CFG)
    fast = gen.generate((2.0, 0.0, 0.0), RIGHT, LEFT0, RIGHT0)
    assert relative(LEFT0, fast[0])[0] == pytest.approx(CFG.max_step_forward)
    back = gen.generate((-2.0, 0.0, 0.0), RIGHT, LEFT0, RIGHT0)
    assert relative(LEFT0, back[0])[0] == pytest.approx(-CFG.max_step_backward)
    side = gen.generate((0.0, 2.0, 0.0), LEFT, LEFT0, RIGHT0)
    assert relative(RIGHT0, side[0])[1] == pytest.approx(2 * L + CFG.max_step_lateral)
    assert relative(side[0].pose, side[1])[1] == pytest.approx(
        -CFG.min_feet_distance
    )  # no crossing
    spin = gen.generate((0.0, 0.0, 5.0), LEFT, LEFT0, RIGHT0)
    assert spin[0].yaw == pytest.approx(CFG.max_yaw_step)
    for steps in (fast, back, side, spin):
        assert validate_footsteps(steps, (LEFT0, RIGHT0), CFG) == []


def test_zero_command_stops_side_by_side():
    gen = FootstepGenerator(CFG)
    walking = gen.generate((0.3, 0.0, 0.1), RIGHT, LEFT0, RIGHT0)
    feet = [LEFT0, RIGHT0]
    for s in walking:
        feet[s.side] = s.pose
    stop = gen.generate((0.0, 0.0, 0.0), 1 - walking[-1].side, feet[LEFT], feet[RIGHT])
    assert len(stop) == 1
    support = feet[walking[-1].side]
    assert stop[0].yaw == pytest.approx(support.yaw)
    sign = 1.0 if stop[0].side == LEFT else -1.0
    np.testing.assert_allclose(relative(support, stop[0]), [0.0, sign * 2 * L], atol=1e-12)
    assert gen.generate((0.0, 0.0, 0.0), LEFT, LEFT0, RIGHT0) == []


def test_validator_accepts_a_generated_plan_and_names_each_bad_step():
    good = FootstepGenerator(CFG).generate((0.2, 0.0, 0.0), RIGHT, LEFT0, RIGHT0)
    assert validate_footsteps(good, (LEFT0, RIGHT0), CFG) == []
    base = good[0]  # a right step from the left support at (0, L)
    cases = {
        "out of reach": replace(base, position=np.array([0.5, -L, 0.0])),
        "forward": replace(base, position=np.array([-0.4, -L, 0.0])),
        "lateral": replace(base, position=np.array([0.1, -0.6, 0.0])),
        "feet cross": replace(base, position=np.array([0.1, 0.1, 0.0])),
        "yaw change": replace(base, yaw=0.8),
        "non-positive duration": replace(base, swing_duration=0.0),
        "too short": replace(base, transfer_duration=0.01),
        "non-finite": replace(base, position=np.array([np.nan, -L, 0.0])),
        "non-finite ": replace(base, yaw=np.inf),
        "swing height": replace(base, swing_height=-0.1),
        "step height": replace(base, position=np.array([0.1, -L, 0.4])),
    }
    for words, step in cases.items():
        problems = validate_footsteps([step], (LEFT0, RIGHT0), CFG)
        assert problems, words
        assert all(i == 0 for i, _ in problems)
        assert any(words.strip() in reason for _, reason in problems), (words, problems)
    # a bad step later in the plan is reported with its index, relative to the moved stance
    problems = validate_footsteps(
        [good[0], good[1], replace(good[2], position=good[1].position)], (LEFT0, RIGHT0), CFG
    )
    assert [i for i, _ in problems] == [2]


def test_config_is_validated():
    with pytest.raises(ConfigError):
        FootstepConfig(transfer_duration=0.0)
    with pytest.raises(ConfigError):
        FootstepConfig(min_feet_distance=1.0)
    with pytest.raises(ConfigError):
        FootstepConfig(foot_rectangle=(0.1, 0.2, -0.1, 0.1))
    with pytest.raises(ConfigError):
        FootstepConfig(foot_rectangle=(-0.16, 0.16, 0.0, 0.0))  # empty
    # the narrow feet's soles (0.32 x 0.02 m) start at the ankle: the origin on an edge is fine
    FootstepConfig(foot_rectangle=(-0.16, 0.16, 0.0, 0.02))


def test_schedule_phases_polygons_and_zmp_reference():
    steps = FootstepGenerator(CFG).generate((0.3, 0.0, 0.0), RIGHT, LEFT0, RIGHT0, first_step=True)
    schedule = ContactSchedule.from_footsteps(1.0, LEFT0, RIGHT0, steps, CFG.foot_rectangle)
    kinds = [p.support for p in schedule.phases]
    assert kinds[:4] == [Support.DOUBLE, Support.LEFT, Support.DOUBLE, Support.RIGHT]
    assert kinds[-2:] == [Support.DOUBLE, Support.DOUBLE] and schedule.phases[-1].t_end == np.inf
    for a, b in zip(schedule.phases[:-1], schedule.phases[1:], strict=True):
        assert a.t_end == pytest.approx(b.t_start)
    lift_off, touch_down = schedule.step_times(0)
    assert lift_off == pytest.approx(1.0 + CFG.first_transfer_duration)
    assert touch_down - lift_off == pytest.approx(CFG.swing_duration)
    single = schedule.support_polygon(lift_off + 0.1)
    assert _area(single) == pytest.approx(0.32 * 0.16)
    assert schedule.phase_at(lift_off + 0.1).contact == (True, False)
    double = schedule.support_polygon(1.1)
    assert _area(double) > 2 * 0.32 * 0.16  # the hull of both soles
    np.testing.assert_allclose(schedule.zmp_reference(1.0), [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(schedule.zmp_reference(lift_off + 0.3), [0.0, L], atol=1e-12)
    ts = np.linspace(1.0, schedule.end_time() + 1.0, 400)
    zmp = schedule.zmp_references(ts)
    assert np.max(np.linalg.norm(np.diff(zmp, axis=0), axis=1)) < 0.05  # continuous
    np.testing.assert_allclose(zmp[120], schedule.zmp_reference(ts[120]))


def _area(vertices: np.ndarray) -> float:
    x, y = vertices.T
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def test_a_walk_from_a_wider_stance_follows_the_stance_centre_line() -> None:
    """Standing 0.362 m apart, walking at 2L = 0.28 m: the soles land at ±L about y = 0.05."""
    cfg = replace(CFG, half_foot_distance=0.14)
    left, right = FootPose(np.array([0.0, 0.231, 0.0])), FootPose(np.array([0.0, -0.131, 0.0]))
    steps = FootstepGenerator(cfg).generate((0.3, 0.0, 0.0), RIGHT, left, right, first_step=True)
    ys = [s.position[1] for s in steps]
    np.testing.assert_allclose(ys, [0.05 - 0.14, 0.05 + 0.14, 0.05 - 0.14, 0.05 + 0.14], atol=1e-12)
    stride = 0.3 * cfg.step_duration
    np.testing.assert_allclose([s.position[0] for s in steps], stride * np.arange(1, 5), atol=1e-12)
