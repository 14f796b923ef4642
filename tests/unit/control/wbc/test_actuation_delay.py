"""The state carried over the actuation delay (control/actuation_delay.py)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import walkman_description as wd
from walkman_locomotion.control.wbc.actuation_delay import carried_state
from walkman_locomotion.control.wbc.config import WbcConfig
from walkman_locomotion.exceptions import ConfigError


@pytest.fixture(scope="module")
def model() -> pin.Model:
    return wd.load_pinocchio("lower_body")


def _state(model: pin.Model, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    return q, rng.normal(0.0, 1.0, model.nv), rng.normal(0.0, 20.0, model.nv)


def test_joints_follow_the_constant_acceleration_closed_form(model: pin.Model) -> None:
    q, v, a = _state(model, 1)
    d = 0.001
    q1, v1 = carried_state(model, q, v, a, d)
    np.testing.assert_allclose(q1[7:], q[7:] + v[6:] * d + 0.5 * a[6:] * d * d, atol=1e-15)
    np.testing.assert_allclose(v1, v + a * d, atol=1e-15)
    assert np.linalg.norm(q1[3:7]) == pytest.approx(1.0, abs=1e-12)  # still a unit quaternion


def test_the_base_matches_a_fine_integration_and_no_delay_changes_nothing(
    model: pin.Model,
) -> None:
    q, v, a = _state(model, 2)
    d, n = 0.002, 2000
    q_fine, v_fine = q.copy(), v.copy()
    for _ in range(n):  # the body-frame acceleration held over d, in small steps
        h = d / n
        q_fine = pin.integrate(model, q_fine, v_fine * h + a * (0.5 * h * h))
        v_fine = v_fine + a * h
    q1, v1 = carried_state(model, q, v, a, d)
    assert np.abs(pin.difference(model, q_fine, q1)).max() < 1e-7  # O(d³) vs a 2 mm motion
    np.testing.assert_allclose(v1, v_fine, atol=1e-9)
    q0, v0 = carried_state(model, q, v, a, 0.0)
    np.testing.assert_array_equal(q0, q)
    np.testing.assert_array_equal(v0, v)


@pytest.mark.parametrize("delay", [-0.001, 0.02])
def test_an_actuation_delay_out_of_range_is_rejected(delay: float) -> None:
    with pytest.raises(ConfigError, match="actuation_delay"):
        WbcConfig(actuation_delay=delay)


@pytest.mark.slow
def test_the_controller_answers_the_state_carried_over_its_delay() -> None:
    """WALK-MAN in MuJoCo with a one-tick actuation delay: the wbc with `actuation_delay` 1 ms
    commands what one without any commands when its estimate is replaced by the carried state
    (same readings, the same reference carried by the same time), and not what it commands on
    the measured state."""
    from dataclasses import replace

    from walkman_locomotion.control.wbc.controller import WholeBodyController
    from walkman_msgs_py.records import LocomotionReferenceRecord
    from walkman_sim_bridge.config import SimConfig
    from walkman_sim_bridge.simulator import MujocoSimulator

    d = 0.001
    sim = MujocoSimulator(SimConfig())
    delayed = WholeBodyController(WbcConfig(actuation_delay=d))
    plain = WholeBodyController(WbcConfig())
    measured = WholeBodyController(WbcConfig())
    model = delayed.robot.model
    estimate = plain.estimator.step

    def carried(readings):  # noqa: ANN001, ANN202 - the delayed controller's view of the state
        state = estimate(readings)
        if delayed.last_solution is not None:
            state.q, state.v = carried_state(model, state.q, state.v, delayed.last_solution.a, d)
        return state

    plain.estimator.step = carried
    readings = sim.reset()
    applied = None
    worst_measured, worst_plain = 0.0, 0.0
    try:
        for k in range(300):
            s = delayed.stance.targets if delayed.stance is not None else None
            reference = (
                None
                if s is None
                else LocomotionReferenceRecord(
                    readings.t,
                    s.p_com,
                    np.zeros(3),
                    np.zeros(3),
                    s.p_zmp,
                    np.array([0.0, 0.0, 0.0, 1.0]),
                    s.feet,
                    (True, True),
                )
            )
            plain_reference = None if reference is None else replace(reference, t=readings.t + d)
            got = delayed.command(readings, reference)
            want = plain.command(readings, plain_reference)
            other = measured.command(readings, plain_reference)
            if k >= 2:
                worst_plain = max(worst_plain, float(np.abs(got.q_ref - want.q_ref).max()))
                worst_measured = max(worst_measured, float(np.abs(got.q_ref - other.q_ref).max()))
            readings = sim.step(applied if applied is not None else got)  # one tick late
            applied = got
    finally:
        sim.close()
    print(f"q_ref differences: {worst_plain:.2e} carried, {worst_measured:.2e} measured [rad]")
    assert worst_plain < 1e-6, worst_plain  # the QP's tolerance (warm starts differ at tick 0)
    assert worst_measured > 3e-5, worst_measured  # ~ v d: the carry is not a no-op
