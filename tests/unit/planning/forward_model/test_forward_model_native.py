"""The compiled planning query (codegen.py, query.c) against casadi's path, its reference."""

from __future__ import annotations

import dataclasses
import logging
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from walkman_locomotion.exceptions import WalkmanError
from walkman_locomotion.planning.forward_model import codegen
from walkman_locomotion.planning.forward_model.base import PlanarModel, build_step
from walkman_locomotion.planning.forward_model.lateral import LateralModel, LateralModelConfig
from walkman_locomotion.planning.forward_model.native_query import load_query
from walkman_locomotion.planning.forward_model.sagittal import SagittalModel, SagittalModelConfig
from walkman_locomotion.planning.forward_model.search import (
    LATERAL_SEARCH,
    ForwardModelPlanner,
    PlanarPlan,
    SearchConfig,
)

pytestmark = pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler on this machine")

WALKMAN_NOMINAL = np.array([-0.17, 0.866, 0.0, 0.17, 0.95, 0.0, 0.0, -0.5])
SAGITTAL_SPREAD = np.array([0.03, 0.005, 0.02, 0.03, 0.2, 0.02, 0.1, 0.3])
BIPED_NOMINAL = np.array([-0.2, 0.48, 0.0, 0.2, 1.5, 0.0, 0.0, -1.0])


@pytest.fixture(scope="module")
def sagittal_model() -> SagittalModel:
    return SagittalModel()


@pytest.fixture(scope="module")
def lateral_model() -> LateralModel:
    return LateralModel()


def _pair(
    config: SearchConfig, model: PlanarModel
) -> tuple[ForwardModelPlanner, ForwardModelPlanner]:
    """(compiled, casadi) planners of one model."""
    native = ForwardModelPlanner(config, model)
    reference = ForwardModelPlanner(dataclasses.replace(config, native=False), model)
    assert native.native is not None and reference.native is None
    return native, reference


def _assert_same_plan(a: PlanarPlan, b: PlanarPlan) -> None:
    """Every number of the two plans equal to the bit (only the solve time differs)."""
    for name in (
        "t_touchdown",
        "touchdown_angle",
        "placement",
        "theta_end",
        "rate_end",
        "rate_plus",
        "rate_next_end",
        "iterations",
        "simulations",
        "converged",
        "method",
    ):
        assert getattr(a, name) == getattr(b, name), name
    for name in ("times", "theta", "rate"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_sagittal_query_equals_casadi_on_random_states(sagittal_model: SagittalModel) -> None:
    native, reference = _pair(SearchConfig(), sagittal_model)
    rng = np.random.default_rng(3)
    for _ in range(40):
        x = WALKMAN_NOMINAL + rng.normal(0.0, SAGITTAL_SPREAD)
        t_remaining, t_next = rng.uniform(0.05, 0.45), rng.uniform(0.3, 0.5)
        des, p = rng.uniform(-0.2, 1.5), rng.uniform(-0.3, 0.3)
        query = (x, p, 1.0, t_remaining, t_next, des)
        _assert_same_plan(native.plan(*query), reference.plan(*query))


def test_lateral_query_equals_casadi_on_random_states(lateral_model: LateralModel) -> None:
    native, reference = _pair(LATERAL_SEARCH, lateral_model)
    rng = np.random.default_rng(4)
    for _ in range(40):
        x = np.array([0.0, 0.3]) + rng.normal(0.0, [0.05, 0.4])
        t_remaining, t_next = rng.uniform(0.05, 0.45), rng.uniform(0.3, 0.5)
        des, side = rng.uniform(-0.5, 0.5), float(rng.choice([-1.0, 1.0]))
        query = (x, side, 2.0, t_remaining, t_next, des)
        _assert_same_plan(native.plan(*query), reference.plan(*query))


@pytest.mark.parametrize("push", [0.0, 1.0, 2.5, 6.0])
def test_pushes_beyond_the_reach_and_unconverged_searches_agree(
    sagittal_model: SagittalModel, lateral_model: LateralModel, push: float
) -> None:
    """Clipped at θ_max, out of iterations (N = 1, 2) or a flat residual: the same answer."""
    for config in (SearchConfig(), SearchConfig(max_iterations=1), SearchConfig(tolerance=1e-9)):
        native, reference = _pair(config, sagittal_model)
        x = WALKMAN_NOMINAL + push * np.eye(8)[4]
        a, b = (
            native.plan(x, -0.17, 0.0, 0.4, 0.4, 0.9),
            reference.plan(x, -0.17, 0.0, 0.4, 0.4, 0.9),
        )
        _assert_same_plan(a, b)
        lateral = dataclasses.replace(LATERAL_SEARCH, max_iterations=config.max_iterations)
        native, reference = _pair(lateral, lateral_model)
        x = np.array([0.0, 0.3 - push])
        _assert_same_plan(
            native.plan(x, -1.0, 0.0, 0.4, 0.4, 0.3), reference.plan(x, -1.0, 0.0, 0.4, 0.4, 0.3)
        )
    assert abs(b.touchdown_angle) <= SearchConfig().max_angle


def test_thesis_presets_agree() -> None:
    """Table 4.1's planar biped and Fig. 4-2's two-link model: libraries of their own."""
    biped = SagittalModel(SagittalModelConfig.planar_biped())
    native, reference = _pair(SearchConfig(), biped)
    _assert_same_plan(
        native.plan(BIPED_NOMINAL, -0.2, 0.0, 0.3, 0.4, 1.2),
        reference.plan(BIPED_NOMINAL, -0.2, 0.0, 0.3, 0.4, 1.2),
    )
    two_link = LateralModel(LateralModelConfig.two_link())
    native, reference = _pair(LATERAL_SEARCH, two_link)
    x = np.array([0.05, -0.2])
    _assert_same_plan(
        native.plan(x, 1.0, 0.0, 0.5, 0.5, 0.1), reference.plan(x, 1.0, 0.0, 0.5, 0.5, 0.1)
    )


def test_a_diverging_current_step_raises_on_both_paths(sagittal_model: SagittalModel) -> None:
    native, reference = _pair(SearchConfig(), sagittal_model)
    x = WALKMAN_NOMINAL.copy()
    x[4] = 1e3  # [rad/s]: RK4 at 10 ms overflows
    for planner in (native, reference):
        with pytest.raises(WalkmanError, match="diverged"):
            planner.plan(x, -0.17, 0.0, 0.4, 0.4, 0.9)


def test_the_compiled_step_loop_is_the_rollout(sagittal_model: SagittalModel) -> None:
    """`build_step` over k = 0..N-1 gives `build_rollouts`' states bit for bit."""
    model = sagittal_model
    step = build_step("step", model.dynamics, model.n_steps)
    x, p, T = WALKMAN_NOMINAL + 0.01, -0.17, 0.33
    c = model.reference(x, p, T)
    states = [ca.DM(x)]
    for k in range(model.n_steps):
        states.append(step(states[-1], float(k), c, T))
    np.testing.assert_array_equal(np.hstack([np.array(s) for s in states]), model.rollout(x, p, T))


def test_the_library_is_cached_by_the_model(
    sagittal_model: SagittalModel, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv("WALKMAN_NATIVE_DIR", str(tmp_path))
    path = codegen.build(sagittal_model)
    built = path.stat().st_mtime_ns
    assert codegen.build(SagittalModel()) == path and path.stat().st_mtime_ns == built
    stiffer = SagittalModel(dataclasses.replace(SagittalModelConfig(), swing_kp=1400.0))
    assert codegen.build(stiffer) != path
    assert sorted(p.name for p in tmp_path.glob("*.so")) == sorted(
        [path.name, codegen.build(stiffer).name]
    )


def test_without_a_compiler_the_planner_warns_and_runs_casadi(
    sagittal_model: SagittalModel, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    monkeypatch.setattr(codegen, "compiler", lambda: None)
    with caplog.at_level(logging.WARNING):
        assert load_query(sagittal_model) is None
        planner = ForwardModelPlanner(SearchConfig(), sagittal_model)
    assert planner.native is None and "no C compiler" in caplog.text
    assert planner.plan(WALKMAN_NOMINAL, -0.17, 0.0, 0.4, 0.4, 0.9).converged
