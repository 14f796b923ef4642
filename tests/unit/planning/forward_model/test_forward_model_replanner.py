"""The two-plane replanner: estimate -> models (4.6), plan timing, events, the moved touchdown."""

from __future__ import annotations

import numpy as np
import pytest

from walkman_locomotion.planning.footsteps.velocity import FootstepConfig
from walkman_locomotion.planning.forward_model.touchdown_correction import (
    ForwardModelConfig,
    ForwardModelPlanner,
    ForwardModelReplanner,
    LateralModel,
    SagittalModel,
    step_windows,
    upcoming_step,
)
from walkman_msgs_py.records import (
    LEFT,
    RIGHT,
    EstimatedStateRecord,
    FootstepPlanRecord,
    FootstepRecord,
    Pose,
)

CFG = ForwardModelConfig()
HALF = CFG.hip_half_width
HIP_Z = CFG.hip_drop + CFG.sagittal.support_length


def _quat_z(yaw: float) -> np.ndarray:
    return np.array([0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)])


def _plan(t0: float = 1.0, yaw: float = 0.0) -> FootstepPlanRecord:
    R = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    steps = []
    for i, (side, x) in enumerate([(RIGHT, 0.3), (LEFT, 0.6), (RIGHT, 0.9)]):
        y = HALF if side == LEFT else -HALF
        xy = R @ np.array([x, y])
        steps.append(
            FootstepRecord(
                side, Pose(np.array([*xy, 0.0]), _quat_z(yaw)), 0.05, 0.6, 0.4 if i == 0 else 0.2
            )
        )
    return FootstepPlanRecord(t0, "odom", tuple(steps))


def _estimate(
    t: float,
    v: tuple[float, float],
    contact: tuple[bool, bool] = (True, False),
    yaw: float = 0.0,
    base_xy: tuple[float, float] = (0.02, 0.05),
) -> EstimatedStateRecord:
    R = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1.0]])
    base = R @ np.array([*base_xy, HIP_Z])
    v_odom = R @ np.array([*v, 0.0])
    soles = (
        Pose(R @ np.array([0.0, HALF, 0.0]), _quat_z(yaw)),
        Pose(R @ np.array([-0.1, -HALF, 0.04]), _quat_z(yaw)),
    )
    return EstimatedStateRecord(
        t, Pose(base, _quat_z(yaw)), v_odom, np.zeros(3), base, v_odom, soles, contact
    )


@pytest.fixture(scope="module")
def planners() -> tuple[ForwardModelPlanner, ForwardModelPlanner]:
    return (
        ForwardModelPlanner(CFG.sagittal_search, SagittalModel(CFG.sagittal)),
        ForwardModelPlanner(CFG.lateral_search, LateralModel(CFG.lateral)),
    )


@pytest.fixture()
def replanner(planners: tuple[ForwardModelPlanner, ForwardModelPlanner]) -> ForwardModelReplanner:
    return ForwardModelReplanner(CFG, *planners)


def test_step_windows_use_the_plan_durations_and_defaults() -> None:
    plan = _plan(2.0)
    windows = step_windows(plan, 2.0, FootstepConfig())
    assert windows[0] == pytest.approx((2.0, 2.4, 3.0))
    assert windows[1] == pytest.approx((3.0, 3.2, 3.8))
    bare = tuple(FootstepRecord(s.side, s.pose) for s in plan.steps)
    zero = FootstepPlanRecord(0.0, "odom", bare)
    defaults = FootstepConfig()
    w = step_windows(zero, 5.0, defaults)
    assert w[0][1] - w[0][0] == pytest.approx(defaults.first_transfer_duration)
    assert w[1][1] - w[1][0] == pytest.approx(defaults.transfer_duration)


def test_upcoming_step_follows_timing_and_side() -> None:
    plan, defaults = _plan(1.0), FootstepConfig()
    step = upcoming_step(plan, 1.0, 1.6, RIGHT, defaults)
    assert step is not None and step.index == 0 and step.t_touchdown == pytest.approx(2.0)
    assert step.next_duration == pytest.approx(0.8)
    assert upcoming_step(plan, 1.0, 2.5, LEFT, defaults).index == 1
    assert upcoming_step(plan, 1.0, 4.0, RIGHT, defaults) is None


def test_upcoming_step_is_only_the_step_that_ends_the_current_stance() -> None:
    plan, defaults = _plan(1.0), FootstepConfig()
    # the plan starts with the right foot: the left one is not the next to land
    assert upcoming_step(plan, 1.0, 1.6, LEFT, defaults) is None
    # step 0 (right) should have landed at 2.0 s but the contact still says left stance: the next
    # step of the right foot (index 2) lands about the next left foothold, not about this one
    assert upcoming_step(plan, 1.0, 2.05, RIGHT, defaults) is None


def test_no_plan_about_the_wrong_stance_foot(replanner: ForwardModelReplanner) -> None:
    # contact lags the planned touch-down of step 0: nothing to plan (was: step 2, 1.5 s ahead)
    assert replanner.step(_estimate(2.05, (0.5, 0.0)), _plan(1.0), 1.0) is None


def test_no_replanning_in_double_support_or_near_touchdown(
    replanner: ForwardModelReplanner,
) -> None:
    plan = _plan(1.0)
    assert replanner.step(_estimate(1.6, (0.5, 0.0), (True, True)), plan, 1.0) is None
    assert replanner.step(_estimate(1.98, (0.5, 0.0)), plan, 1.0) is None  # 20 ms to touchdown


def test_first_query_plans_both_planes(replanner: ForwardModelReplanner) -> None:
    result = replanner.step(_estimate(1.6, (0.5, 0.0)), _plan(1.0), 1.0)
    assert result is not None and result.reason == "step" and result.step_index == 0
    assert result.sagittal.converged and result.lateral.converged
    assert result.stance_side == LEFT
    assert result.p_stance_next[0] > 0.0 and result.p_stance_next[1] < 0.0  # ahead, to the right
    assert result.sagittal.t_touchdown == pytest.approx(2.0)
    np.testing.assert_allclose(result.p_odom_nominal, [0.3, -HALF, 0.0])
    # the CoM (~ the pelvis, 5 cm left of the midline) is well inside the stance foot at mid-step:
    # the model sees it falling to the right and widens the step beyond the threshold
    fix = result.correction
    assert fix is not None and fix.step_index == 0 and fix.side == RIGHT
    assert fix.plan_t == pytest.approx(1.0) and fix.t == pytest.approx(1.6)  # the plan's stamp
    np.testing.assert_allclose(fix.pose.position[:2], result.p_odom_next[:2])
    assert fix.pose.position[2] == 0.0 and fix.duration_change == 0.0  # z kept, no timing
    np.testing.assert_allclose(fix.pose.quat, _plan(1.0).steps[0].pose.quat)  # yaw kept
    assert fix.reason == "forward_model: step"


def test_events_trigger_replanning_and_a_push_moves_the_touchdown(
    replanner: ForwardModelReplanner,
) -> None:
    plan = _plan(1.0)
    first = replanner.step(_estimate(1.6, (0.5, 0.0)), plan, 1.0)
    assert first is not None
    assert replanner.step(_estimate(1.61, (0.5, 0.0)), plan, 1.0) is None  # close to the prediction
    pushed = replanner.step(_estimate(1.62, (0.5 + 1.2, 0.0)), plan, 1.0)  # Δθ̇ > 1 rad/s
    assert pushed is not None and pushed.reason == "rate"
    assert pushed.p_stance_next[0] > first.p_stance_next[0] + 0.1  # a longer step
    assert pushed.correction is not None and pushed.correction.reason == "forward_model: rate"
    assert np.linalg.norm(pushed.p_odom_next[:2] - first.p_odom_nominal[:2]) > CFG.adjust_threshold


def test_lateral_push_moves_the_foot_outwards(replanner: ForwardModelReplanner) -> None:
    plan = _plan(1.0)
    calm = ForwardModelReplanner(CFG, replanner.sagittal, replanner.lateral).step(
        _estimate(1.6, (0.5, 0.0)), plan, 1.0
    )
    pushed = replanner.step(_estimate(1.6, (0.5, -0.9)), plan, 1.0)  # towards the swing side
    assert calm is not None and pushed is not None
    assert pushed.p_stance_next[1] < calm.p_stance_next[1] - 0.05


def test_results_are_invariant_to_the_heading(
    planners: tuple[ForwardModelPlanner, ForwardModelPlanner],
) -> None:
    yaw = 0.7
    a = ForwardModelReplanner(CFG, *planners).step(_estimate(1.6, (0.6, 0.1)), _plan(1.0), 1.0)
    b = ForwardModelReplanner(CFG, *planners).step(
        _estimate(1.6, (0.6, 0.1), yaw=yaw), _plan(1.0, yaw), 1.0
    )
    assert a is not None and b is not None
    np.testing.assert_allclose(a.p_stance_next, b.p_stance_next, atol=1e-6)
    R = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    np.testing.assert_allclose(b.p_odom_next[:2], R @ a.p_odom_next[:2], atol=1e-6)
