"""Chapter 2: Raibert's law vs online regression on a LIP stepping hopper with a hidden CoM offset.

The test robot: a linear inverted pendulum (leg 0.3 m, the hopper of Table 2.1) with instantaneous
steps of stance time T_s = 0.184 s (2.5's neutral-point coefficient 0.092 = T_s/2). The foot lands
x_f ahead of the hip; the CoM sits `offset` ahead of the hip, unknown to the controllers. One step
maps the touch-down velocity v to v⁺ = (offset − x_f) ω sinh(ωT_s) + v cosh(ωT_s).
"""

from __future__ import annotations

import numpy as np
import pytest

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.regression.foot_placement import (
    ALL,
    BIPED_INITIAL_DATA,
    FootPlacementRegression,
    RegressionConfig,
    raibert_placement,
    tuned_hopper_placement,
)

G, LEG, T_S = 9.81, 0.3, 0.184
OMEGA = np.sqrt(G / LEG)
RAMP = 27  # steps: ~5 s of transition (Fig. 2-8)


def lip_step(v: float, x_f: float, offset: float) -> float:
    return (offset - x_f) * OMEGA * np.sinh(OMEGA * T_S) + v * np.cosh(OMEGA * T_S)


def hop(
    controller,
    v_desired: float,
    offset: float = 0.0,
    steps: int = 150,
    noise: float = 0.0,
    seed: int = 0,
) -> np.ndarray:
    """Velocities after each step; the desired speed ramps up over RAMP steps."""
    rng = np.random.default_rng(seed)
    v, out = 0.0, []
    for k in range(steps):
        vd = v_desired * min(1.0, k / RAMP)
        if isinstance(controller, FootPlacementRegression):
            x_f = controller.placement(v, vd)
        else:
            x_f = controller(v, vd)
        v_next = lip_step(v, x_f, offset) + noise * rng.standard_normal()
        if isinstance(controller, FootPlacementRegression):
            controller.record(v, v_next, x_f)
        v = v_next
        out.append(v)
    return np.array(out)


def test_table_2_2_initial_data_reproduce_eq_2_5() -> None:
    regression = FootPlacementRegression()
    np.testing.assert_allclose(regression.coefficients, [0.0, 0.092, 0.03], atol=1e-12)
    for v, vd in [(0.0, 0.5), (0.3, 0.1), (-0.2, 0.4)]:
        assert regression.placement(v, vd) == pytest.approx(tuned_hopper_placement(v, vd))
        assert tuned_hopper_placement(v, vd) == pytest.approx(raibert_placement(v, vd, 0.184, 0.03))


def test_table_2_4_initial_data() -> None:
    cfg = RegressionConfig.biped()
    assert cfg.initial_data == BIPED_INITIAL_DATA and cfg.placement_threshold == 0.02
    coefficients = FootPlacementRegression(cfg).coefficients
    np.testing.assert_allclose(coefficients, [0.0, 0.4, 0.1], atol=1e-12)


def test_queue_filter_eq_2_4() -> None:
    regression = FootPlacementRegression()
    assert not regression.record(0.02, 0.0, 0.01)  # inside the box of the (0, 0, 0) sample
    assert regression.record(0.3, 0.2, 0.05)
    assert len(regression.samples) == 6  # FIFO: the oldest left
    np.testing.assert_allclose(regression.samples[-1], [0.3, 0.1, 0.05])
    assert not regression.record(0.31, 0.21, 0.06)  # within all three thresholds of the new one
    literal = FootPlacementRegression(RegressionConfig(filter_mode=ALL))
    assert not literal.accepts(0.3, 0.1, 0.05)  # ẋ 0.3 is far, but x_f 0.05 is near 0.03
    with pytest.raises(ConfigError, match="initial_data"):
        RegressionConfig(queue_size=4)


@pytest.mark.parametrize("v_desired", [0.1, 0.3, 0.5])
def test_regression_tracks_the_speed_and_beats_raibert_above_0_1(v_desired: float) -> None:
    v_reg = hop(FootPlacementRegression(), v_desired)
    v_raibert = hop(tuned_hopper_placement, v_desired)
    err_reg, err_raibert = abs(v_reg[-1] - v_desired), abs(v_raibert[-1] - v_desired)
    assert err_reg < 0.02
    if v_desired > 0.1:
        assert err_raibert > 0.05 and err_reg < 0.2 * err_raibert
    assert np.ptp(v_raibert[-20:]) < 1e-6  # Raibert settles, off the target


def test_with_a_com_offset_raibert_reverses_and_the_regression_recovers() -> None:
    offset = -0.02  # [m] CoM behind the hip, unknown
    v_raibert = hop(tuned_hopper_placement, 0.5, offset)
    regression = FootPlacementRegression()
    v_reg = hop(regression, 0.5, offset)
    assert v_raibert[-1] < 0.0  # travels backwards at steady state
    assert v_reg[:10].min() < -0.1  # hops backwards first ...
    assert abs(v_reg[-1] - 0.5) < 0.01  # ... then converges to 0.5 m/s
    assert regression.coefficients[0] == pytest.approx(offset, abs=2e-3)  # k0 found the offset


def test_queue_of_12_fluctuates_less_than_6() -> None:
    # with step-to-step velocity noise (ground, impacts), 20 seeds, the mass offset robot
    def steady_std(n: int) -> float:
        stds = []
        for seed in range(20):
            regression = FootPlacementRegression(RegressionConfig(queue_size=n))
            v = hop(regression, 0.5, -0.02, steps=200, noise=0.02, seed=seed)
            stds.append(np.std(v[60:] - 0.5))
        return float(np.mean(stds))

    assert steady_std(12) < 0.9 * steady_std(6)


def test_queue_of_12_converges_slower() -> None:
    # reported, Fig. 2-10: the steps until it first hops forward again
    first_forward = {}
    for n in (6, 12):
        v = hop(FootPlacementRegression(RegressionConfig(queue_size=n)), 0.5, -0.02)
        first_forward[n] = int(np.argmax((v > 0.0) & (np.arange(v.size) > 3)))
    print(
        f"first forward hop: queue 6 -> step {first_forward[6]}, "
        f"queue 12 -> step {first_forward[12]}"
    )
    assert first_forward[12] >= first_forward[6]
