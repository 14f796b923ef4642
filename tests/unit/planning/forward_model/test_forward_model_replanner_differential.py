"""The differential correction: p = p_plan + (p_measured - p_nominal), the nominal from the plan."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from walkman_locomotion.planning.forward_model.touchdown_correction import (
    ForwardModelConfig,
    ForwardModelPlanner,
    ForwardModelReplanner,
    LateralModel,
    SagittalModel,
    nominal_estimate,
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
QUAT = np.array([0.0, 0.0, 0.0, 1.0])
V_PLAN = (0.5, 0.0)  # [m/s] the planned CoM velocity at mid-step


def _plan() -> FootstepPlanRecord:
    steps = tuple(
        FootstepRecord(
            side,
            Pose(np.array([x, HALF if side == LEFT else -HALF, 0.0]), QUAT),
            0.05,
            0.6,
            0.4 if i == 0 else 0.2,
        )
        for i, (side, x) in enumerate([(RIGHT, 0.3), (LEFT, 0.6), (RIGHT, 0.9)])
    )
    return FootstepPlanRecord(1.0, "odom", steps)


def _estimate(t: float, v: tuple[float, float]) -> EstimatedStateRecord:
    base, v_odom = np.array([0.02, 0.05, HIP_Z]), np.array([*v, 0.0])
    soles = (Pose(np.array([0.0, HALF, 0.0]), QUAT), Pose(np.array([-0.1, -HALF, 0.04]), QUAT))
    return EstimatedStateRecord(
        t, Pose(base, QUAT), v_odom, np.zeros(3), base.copy(), v_odom, soles, (True, False)
    )


def _reference(v: tuple[float, float] = V_PLAN) -> tuple[np.ndarray, np.ndarray]:
    return np.array([0.02, 0.05, HIP_Z]), np.array([*v, 0.0])


@pytest.fixture(scope="module")
def planners() -> tuple[ForwardModelPlanner, ForwardModelPlanner]:
    return (
        ForwardModelPlanner(CFG.sagittal_search, SagittalModel(CFG.sagittal)),
        ForwardModelPlanner(CFG.lateral_search, LateralModel(CFG.lateral)),
    )


def _replanner(
    planners: tuple[ForwardModelPlanner, ForwardModelPlanner], differential: bool = True
) -> ForwardModelReplanner:
    return ForwardModelReplanner(replace(CFG, differential=differential), *planners)


def test_nominal_estimate_shifts_the_base_by_the_com_error() -> None:
    measured = _estimate(1.6, (0.9, -0.2))
    c_ref, v_ref = np.array([0.1, 0.0, 1.0]), np.array([0.5, 0.1, 0.0])
    nominal = nominal_estimate(measured, (c_ref, v_ref))
    np.testing.assert_allclose(
        nominal.base.position, measured.base.position + c_ref - measured.p_com
    )
    np.testing.assert_allclose(nominal.v_base, v_ref)  # the estimate's v_base = v_com
    np.testing.assert_allclose(nominal.p_com, c_ref)
    assert nominal.soles == measured.soles and nominal.contact == measured.contact


def test_on_the_plan_nothing_is_corrected(
    planners: tuple[ForwardModelPlanner, ForwardModelPlanner],
) -> None:
    plan, estimate = _plan(), _estimate(1.6, V_PLAN)
    absolute = _replanner(planners).step(estimate, plan, 1.0)  # no planned CoM: absolute
    assert absolute is not None and absolute.nominal is None
    assert absolute.correction is not None  # the model alone moves this foothold
    result = _replanner(planners).step(estimate, plan, 1.0, com_reference=_reference())
    assert result is not None and result.nominal is not None
    np.testing.assert_allclose(result.p_odom_next, result.p_odom_nominal, atol=1e-9)
    assert result.correction is None
    # the measured plans are the absolute ones (same state): only the foothold differs
    assert result.sagittal.placement == pytest.approx(absolute.sagittal.placement)


def test_differential_off_keeps_the_absolute_placement(
    planners: tuple[ForwardModelPlanner, ForwardModelPlanner],
) -> None:
    plan, estimate = _plan(), _estimate(1.6, V_PLAN)
    absolute = _replanner(planners).step(estimate, plan, 1.0)
    off = _replanner(planners, differential=False).step(
        estimate, plan, 1.0, com_reference=_reference()
    )
    assert absolute is not None and off is not None and off.nominal is None
    np.testing.assert_allclose(off.p_odom_next, absolute.p_odom_next)


def test_a_push_from_behind_moves_the_foothold_forward(
    planners: tuple[ForwardModelPlanner, ForwardModelPlanner],
) -> None:
    plan = _plan()
    pushed = _estimate(1.6, (V_PLAN[0] + 0.4, 0.0))
    result = _replanner(planners).step(pushed, plan, 1.0, com_reference=_reference())
    assert result is not None and result.correction is not None
    move = result.p_odom_next[:2] - result.p_odom_nominal[:2]
    assert move[0] > CFG.adjust_threshold  # forward, beyond the threshold
    assert abs(move[1]) < 0.5 * move[0]  # mostly sagittal


@pytest.mark.parametrize("vy", [-0.3, 0.3])
def test_a_lateral_push_moves_the_foothold_towards_it(
    planners: tuple[ForwardModelPlanner, ForwardModelPlanner], vy: float
) -> None:
    plan = _plan()
    pushed = _estimate(1.6, (V_PLAN[0], vy))
    result = _replanner(planners).step(pushed, plan, 1.0, com_reference=_reference())
    assert result is not None
    move = result.p_odom_next[:2] - result.p_odom_nominal[:2]
    assert np.sign(move[1]) == np.sign(vy) and abs(move[1]) > 0.01
    assert abs(move[0]) < abs(move[1])  # mostly lateral


def test_the_nominal_state_leaves_the_swing_rate_memory_alone(
    planners: tuple[ForwardModelPlanner, ForwardModelPlanner],
) -> None:
    plan = _plan()
    with_ref, without = _replanner(planners), _replanner(planners)
    for t in (1.6, 1.7):
        with_ref.step(_estimate(t, V_PLAN), plan, 1.0, com_reference=_reference())
        without.step(_estimate(t, V_PLAN), plan, 1.0)
    assert with_ref._swing_memory is not None
    assert with_ref._swing_memory == without._swing_memory
