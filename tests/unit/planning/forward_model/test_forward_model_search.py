"""Algorithm 1 (secant search), the multiple-shooting NLP and the event trigger (§4.2.1, §4.3)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from walkman_locomotion.exceptions import ConfigError, ContractError
from walkman_locomotion.planning.forward_model.touchdown_correction import (
    LATERAL_SEARCH,
    MULTIPLE_SHOOTING,
    ForwardModelPlanner,
    LateralModel,
    LateralModelConfig,
    ReplanTrigger,
    SagittalModel,
    SagittalModelConfig,
    SearchConfig,
    lipm_lateral_rate,
    lipm_sagittal_rate,
    secant_search,
)

WALKMAN_NOMINAL = np.array([-0.17, 0.866, 0.0, 0.17, 0.95, 0.0, 0.0, -0.5])  # start of a 0.3 m step
BIPED_NOMINAL = np.array([-0.2, 0.48, 0.0, 0.2, 1.5, 0.0, 0.0, -1.0])


@pytest.fixture(scope="module")
def sagittal_model() -> SagittalModel:
    return SagittalModel()


@pytest.fixture(scope="module")
def lateral_model() -> LateralModel:
    return LateralModel()


@pytest.fixture(scope="module")
def sagittal(sagittal_model: SagittalModel) -> ForwardModelPlanner:
    return ForwardModelPlanner(SearchConfig(), sagittal_model)


@pytest.fixture(scope="module")
def lateral(lateral_model: LateralModel) -> ForwardModelPlanner:
    return ForwardModelPlanner(LATERAL_SEARCH, lateral_model)


# --- secant iterations --------------------------------------------------------------------------


def test_secant_solves_a_linear_residual_in_one_update() -> None:
    result = secant_search(lambda th: 2.0 * th - 0.3, 0.0, 0.2, 10, 1e-9, 0.6)
    assert result.converged and result.theta == pytest.approx(0.15) and result.iterations == 2


def test_secant_stops_at_n_and_returns_the_last_iterate() -> None:
    calls = []

    def residual(th: float) -> float:
        calls.append(th)
        return float(np.tanh(th - 0.5) + 0.2 * th)

    result = secant_search(residual, 0.0, 0.1, 2, 1e-12, 0.6)
    assert not result.converged and result.iterations == 2 and result.evaluations == 3 == len(calls)


def test_secant_clips_to_the_reach() -> None:
    result = secant_search(lambda th: th - 5.0, 0.0, 0.2, 10, 1e-6, 0.6)
    assert not result.converged and abs(result.theta) <= 0.6


def test_thesis_parameters() -> None:
    sag, lat = SearchConfig(), LATERAL_SEARCH
    assert (sag.max_iterations, sag.tolerance) == (10, 0.05)
    lateral = (lat.max_iterations, lat.tolerance, lat.replan_angle, lat.replan_rate)
    assert lateral == (5, 0.02, 0.1, 1.0)
    assert SagittalModelConfig().dt == 0.01 and LateralModelConfig().dt == 0.002
    with pytest.raises(ConfigError, match="method"):
        SearchConfig(method="newton")


# --- Algorithm 1 on the models ------------------------------------------------------------------


@pytest.mark.parametrize("t_remaining", [0.4, 0.25, 0.1])
def test_sagittal_search_converges_for_nominal_states(
    sagittal: ForwardModelPlanner, t_remaining: float
) -> None:
    des = lipm_sagittal_rate(0.3, 0.4, 0.866)
    x = WALKMAN_NOMINAL.copy()
    plan = sagittal.plan(x, -0.17, 0.0, t_remaining, 0.4, des)
    assert plan.converged and plan.iterations <= 10
    assert abs(plan.rate_next_end - des) < 0.05
    assert plan.times[-1] == pytest.approx(t_remaining) and plan.theta.shape == (41,)


def test_table_4_1_biped_search_converges() -> None:
    planner = ForwardModelPlanner(SearchConfig(), SagittalModel(SagittalModelConfig.planar_biped()))
    des = lipm_sagittal_rate(0.25, 0.4, 0.5)
    plan = planner.plan(BIPED_NOMINAL, -0.2, 0.0, 0.4, 0.4, des)
    assert plan.converged and abs(plan.rate_next_end - des) < 0.05
    assert 0.0 < plan.placement < 0.5


@pytest.mark.parametrize("rate", [0.1, 0.3, 0.5])
def test_lateral_search_converges_within_5_iterations(
    lateral: ForwardModelPlanner, rate: float
) -> None:
    des = lipm_lateral_rate(0.36, 0.4, 0.9)
    plan = lateral.plan(np.array([0.0, rate]), -1.0, 0.0, 0.4, 0.4, des)  # left stance
    assert plan.converged and plan.iterations <= 5 and abs(plan.rate_next_end - des) < 0.02
    assert plan.placement < 0.0  # the right foot goes to the right of the left one


def test_a_pushed_state_steps_further(sagittal: ForwardModelPlanner) -> None:
    des = lipm_sagittal_rate(0.3, 0.4, 0.866)
    placements = []
    for push in (0.0, 0.1, 0.2, 0.4, 0.6):
        x = WALKMAN_NOMINAL.copy()
        x[4] += push  # extra forward velocity
        plan = sagittal.plan(x, -0.17, 0.0, 0.4, 0.4, des)
        assert plan.converged
        placements.append(plan.placement)
    assert np.all(np.diff(placements) > 0.02)


def test_a_lateral_push_steps_wider(lateral: ForwardModelPlanner) -> None:
    des = lipm_lateral_rate(0.36, 0.4, 0.9)
    # left stance; pushed towards the right (-y) = towards the swing side
    placements = [
        lateral.plan(np.array([0.0, 0.3 - push]), -1.0, 0.0, 0.4, 0.4, des).placement
        for push in (0.0, 0.2, 0.4, 0.8)
    ]
    assert np.all(np.diff(placements) < -0.02)


def test_planner_rejects_bad_queries(sagittal: ForwardModelPlanner) -> None:
    with pytest.raises(ContractError, match="finite"):
        sagittal.plan(np.full(8, np.nan), 0.0, 0.0, 0.4, 0.4, 1.0)
    with pytest.raises(ContractError, match="t_remaining"):
        sagittal.plan(WALKMAN_NOMINAL, 0.0, 0.0, 0.0, 0.4, 1.0)


# --- multiple shooting --------------------------------------------------------------------------


def test_multiple_shooting_finds_the_secant_solution(
    sagittal_model: SagittalModel,
    lateral_model: LateralModel,
    sagittal: ForwardModelPlanner,
    lateral: ForwardModelPlanner,
) -> None:
    des_s, des_l = lipm_sagittal_rate(0.3, 0.4, 0.866), lipm_lateral_rate(0.36, 0.4, 0.9)
    for model, secant, x, p, des in [
        (sagittal_model, sagittal, WALKMAN_NOMINAL, -0.17, des_s),
        (lateral_model, lateral, np.array([0.0, 0.3]), -1.0, des_l),
    ]:
        config = dataclasses.replace(secant.config, method=MULTIPLE_SHOOTING)
        shooting = ForwardModelPlanner(config, model)
        a, b = secant.plan(x, p, 0.0, 0.4, 0.4, des), shooting.plan(x, p, 0.0, 0.4, 0.4, des)
        assert b.method == MULTIPLE_SHOOTING and b.converged
        assert abs(b.rate_next_end - des) < 1e-4  # solved to the NLP tolerance, not ε
        assert b.touchdown_angle == pytest.approx(a.touchdown_angle, abs=0.01)


def test_shooting_intervals_must_divide_the_rk4_steps(sagittal_model: SagittalModel) -> None:
    with pytest.raises(ConfigError, match="divide"):
        config = SearchConfig(method=MULTIPLE_SHOOTING, shooting_intervals=7)
        ForwardModelPlanner(config, sagittal_model)


# --- re-planning trigger ------------------------------------------------------------------------


def test_replan_trigger_thresholds(lateral: ForwardModelPlanner) -> None:
    plan = lateral.plan(np.array([0.0, 0.3]), -1.0, 10.0, 0.4, 0.4, 0.4)
    trigger = ReplanTrigger(LATERAL_SEARCH)
    theta, rate = plan.predicted(10.2)
    assert trigger.reason(None, 10.2, theta, rate) == "none"
    assert trigger.reason(plan, 10.2, theta, rate) == ""
    assert trigger.reason(plan, 10.2, theta + 0.09, rate + 0.9) == ""
    assert trigger.reason(plan, 10.2, theta + 0.11, rate) == "angle"
    assert trigger.reason(plan, 10.2, theta, rate - 1.1) == "rate"
    assert trigger.reason(plan, 10.4, *plan.predicted(10.4)) == "expired"
