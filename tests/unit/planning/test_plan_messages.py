"""Planner records <-> walkman_msgs_py records: yaw, defaults, sole-relative frames, round trips."""

from __future__ import annotations

import math

import numpy as np
import pytest

from walkman_locomotion.planning.footsteps.contact_schedule import FootPose
from walkman_locomotion.planning.footsteps.velocity import Footstep, FootstepConfig
from walkman_locomotion.planning.plan_messages import (
    foot_pose_from_pose,
    footstep_from_record,
    footstep_to_record,
    plan_record,
    plan_to_odom,
    pose_from_foot_pose,
    quat_from_yaw,
    soles_from_estimate,
    status_record,
    steps_from_plan,
    yaw_from_quat,
)
from walkman_msgs_py import conversions as cv
from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.records import (
    COMPLETED,
    LEFT,
    RIGHT,
    EstimatedStateRecord,
    FootstepPlanRecord,
    FootstepRecord,
    Pose,
)

CONFIG = FootstepConfig()


def _rot(axis: str, angle: float) -> np.ndarray:
    """Quaternion xyzw of a rotation about x, y or z."""
    q = np.zeros(4)
    q["xyz".index(axis)] = math.sin(angle / 2)
    q[3] = math.cos(angle / 2)
    return q


def _mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of xyzw quaternions."""
    (ax, ay, az, aw), (bx, by, bz, bw) = a, b
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


@pytest.mark.parametrize("yaw", [0.0, 0.3, -1.2, math.pi / 2, 3.0, -3.1])
def test_yaw_and_quaternion_round_trip(yaw: float) -> None:
    q = quat_from_yaw(yaw)
    assert np.linalg.norm(q) == pytest.approx(1.0)
    assert yaw_from_quat(q) == pytest.approx(yaw, abs=1e-12)
    assert yaw_from_quat(-q) == pytest.approx(yaw, abs=1e-12)  # q and -q are one rotation
    assert yaw_from_quat(2.5 * q) == pytest.approx(yaw, abs=1e-12)  # any norm


def test_yaw_is_the_heading_of_the_x_axis_of_a_tilted_sole() -> None:
    yaw, roll, pitch = 0.7, 0.05, -0.08
    q = _mul(_rot("z", yaw), _mul(_rot("y", pitch), _rot("x", roll)))  # R = Rz Ry Rx
    x_axis = np.array([math.cos(yaw) * math.cos(pitch), math.sin(yaw) * math.cos(pitch)])
    assert yaw_from_quat(q) == pytest.approx(math.atan2(x_axis[1], x_axis[0]), abs=1e-12)


def test_pose_and_foot_pose_round_trip() -> None:
    foot = FootPose(np.array([0.4, -0.2, 0.05]), -0.4)
    back = foot_pose_from_pose(pose_from_foot_pose(foot))
    np.testing.assert_allclose(back.position, foot.position)
    assert back.yaw == pytest.approx(foot.yaw)


def test_zero_durations_and_height_take_the_planner_defaults() -> None:
    rec = FootstepRecord(RIGHT, Pose(np.array([0.3, -0.18, 0.0]), quat_from_yaw(0.1)))
    step = footstep_from_record(rec, CONFIG)
    assert (step.side, step.yaw) == (RIGHT, pytest.approx(0.1))
    assert step.swing_height == CONFIG.swing_height
    assert step.swing_duration == CONFIG.swing_duration
    assert step.transfer_duration == CONFIG.transfer_duration
    first = footstep_from_record(rec, CONFIG, first_transfer=True)
    assert first.transfer_duration == CONFIG.first_transfer_duration
    given = footstep_from_record(FootstepRecord(LEFT, Pose(), 0.1, 0.7, 0.3), CONFIG, True)
    assert (given.swing_height, given.swing_duration, given.transfer_duration) == (0.1, 0.7, 0.3)


def test_bad_values_pass_through_for_the_validator() -> None:
    """Conversion does not judge: NaN and negative values reach validate_footsteps unchanged."""
    step = footstep_from_record(
        FootstepRecord(LEFT, Pose(np.array([np.nan, 0.0, 0.0])), 0.0, -0.5, 0.0), CONFIG
    )
    assert math.isnan(step.position[0]) and step.swing_duration == -0.5


def test_footstep_record_round_trip() -> None:
    step = Footstep(LEFT, np.array([0.5, 0.2, 0.01]), 0.25, 0.07, 0.65, 0.25)
    back = footstep_from_record(footstep_to_record(step), CONFIG)
    assert (back.side, back.swing_height, back.swing_duration, back.transfer_duration) == (
        LEFT,
        0.07,
        0.65,
        0.25,
    )
    np.testing.assert_allclose(back.position, step.position)
    assert back.yaw == pytest.approx(step.yaw)


def test_an_odom_plan_is_unchanged() -> None:
    plan = FootstepPlanRecord(
        1.5, "odom", (FootstepRecord(RIGHT, Pose(np.array([1.0, 2.0, 0.0]))),)
    )
    assert plan_to_odom(plan, (FootPose(np.zeros(3)), FootPose(np.zeros(3)))) is plan


@pytest.mark.parametrize("frame, side", [("l_sole", LEFT), ("r_sole", RIGHT)])
def test_a_sole_relative_plan_moves_with_that_sole(frame: str, side: int) -> None:
    sole = FootPose(np.array([1.0, 2.0, 0.1]), math.pi / 2)
    other = FootPose(np.array([9.0, 9.0, 9.0]), 0.0)  # must not be used
    soles = (sole, other) if side == LEFT else (other, sole)
    rel = FootstepPlanRecord(
        0.0,
        frame,
        (
            FootstepRecord(
                RIGHT, Pose(np.array([0.3, -0.36, 0.02]), quat_from_yaw(0.2)), 0.05, 0.6, 0.2
            ),
        ),
    )
    out = plan_to_odom(rel, soles)
    assert out.frame_id == "odom" and out.t == 0.0
    np.testing.assert_allclose(out.steps[0].pose.position, [1.36, 2.3, 0.12], atol=1e-12)
    assert yaw_from_quat(out.steps[0].pose.quat) == pytest.approx(math.pi / 2 + 0.2)
    assert (out.steps[0].swing_height, out.steps[0].swing_duration) == (0.05, 0.6)


def test_relative_then_odom_reproduces_the_absolute_plan() -> None:
    rng = np.random.default_rng(1)
    sole = FootPose(np.r_[rng.normal(size=2), 0.03], 2.5)
    steps = [
        Footstep(i % 2, np.r_[rng.normal(size=2), 0.0], float(rng.normal()), 0.05, 0.6, 0.2)
        for i in range(4)
    ]
    R = np.array(
        [[math.cos(sole.yaw), math.sin(sole.yaw)], [-math.sin(sole.yaw), math.cos(sole.yaw)]]
    )
    relative = FootstepPlanRecord(
        0.0,
        "l_sole",
        tuple(
            FootstepRecord(
                s.side,
                Pose(
                    np.r_[R @ (s.position[:2] - sole.xy), -sole.position[2]],
                    quat_from_yaw(s.yaw - sole.yaw),
                ),
                0.05,
                0.6,
                0.2,
            )
            for s in steps
        ),
    )
    back = steps_from_plan(relative, (sole, FootPose(np.zeros(3))), CONFIG)
    for a, b in zip(back, steps, strict=True):
        np.testing.assert_allclose(a.position, b.position, atol=1e-12)
        assert math.remainder(a.yaw - b.yaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)


def test_unknown_frame_is_a_contract_error() -> None:
    plan = FootstepPlanRecord(0.0, "base_link", (FootstepRecord(LEFT, Pose()),))
    with pytest.raises(ContractError, match="base_link"):
        plan_to_odom(plan, (FootPose(np.zeros(3)), FootPose(np.zeros(3))))


def test_active_plan_survives_the_ros_message_round_trip() -> None:
    steps = [
        Footstep(RIGHT, np.array([0.24, -0.18, 0.0]), 0.0, 0.06, 0.6, 0.4),
        Footstep(LEFT, np.array([0.48, 0.18, 0.0]), 0.1, 0.06, 0.6, 0.2),
    ]
    rec = plan_record(2.001, steps)
    back = cv.footstep_plan_from_ros(cv.footstep_plan_to_ros(rec))
    assert back.frame_id == "odom" and back.t == pytest.approx(2.001, abs=1e-9)
    for a, b in zip(
        steps_from_plan(back, (FootPose(np.zeros(3)),) * 2, CONFIG), steps, strict=True
    ):
        np.testing.assert_allclose(a.position, b.position)
        assert (a.yaw, a.transfer_duration) == (pytest.approx(b.yaw), b.transfer_duration)


def test_soles_from_estimate_and_status_record() -> None:
    left, right = (
        Pose(np.array([0.0, 0.18, 0.0]), quat_from_yaw(0.1)),
        Pose(np.array([0.1, -0.18, 0.0])),
    )
    est = EstimatedStateRecord(
        1.0, Pose(), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), (left, right), (True, True)
    )
    l_sole, r_sole = soles_from_estimate(est)
    assert l_sole.yaw == pytest.approx(0.1) and r_sole.position[0] == 0.1
    step = Footstep(RIGHT, np.array([0.1, -0.18, 0.0]), 0.0, 0.06, 0.6, 0.2)
    status = status_record(3.0, COMPLETED, 4, step, r_sole)
    assert (status.t, status.status, status.step_index, status.side) == (3.0, COMPLETED, 4, RIGHT)
    np.testing.assert_allclose(status.measured.position, r_sole.position)
    back = cv.footstep_status_from_ros(cv.footstep_status_to_ros(status))
    np.testing.assert_allclose(back.commanded.position, step.position)
