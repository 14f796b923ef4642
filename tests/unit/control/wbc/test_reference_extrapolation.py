"""The wbc's reference carried to the tick's time (control/reference_extrapolation.py) and the
planner's one-estimate-per-period rule (walkman_msgs_py.time.opens_period)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from walkman_locomotion.control.wbc.reference_extrapolation import advanced
from walkman_msgs_py.records import FootTarget, LocomotionReferenceRecord, Pose
from walkman_msgs_py.time import opens_period

YAW_RATE = 0.8  # [rad/s]


def reference(
    t: float = 1.0, change_in: float = math.inf, upcoming: tuple[bool, bool] | None = None
) -> LocomotionReferenceRecord:
    """CoM with constant acceleration; the left foot swinging (constant acceleration, turning),
    the right one in contact."""
    swing = FootTarget(
        Pose(np.array([0.1, 0.2, 0.05]), np.array([0.0, 0.0, 0.0, 1.0])),
        np.array([0.5, 0.0, 0.1, 0.0, 0.0, YAW_RATE]),
        np.array([-2.0, 0.0, -1.0, 0.0, 0.0, 0.0]),
    )
    stance = FootTarget(Pose(np.array([0.0, -0.2, 0.0])))
    return LocomotionReferenceRecord(
        t,
        np.array([0.05, 0.0, 1.0]),
        np.array([0.3, -0.1, 0.0]),
        np.array([0.5, 1.0, 0.0]),
        np.zeros(3),
        np.array([0.0, 0.0, 0.0, 1.0]),
        (swing, stance),
        (False, True),
        change_in,
        upcoming,
    )


def test_com_and_swing_foot_follow_their_closed_form() -> None:
    ref, dt = reference(), 0.004
    out = advanced(ref, ref.t + dt, horizon=0.01)
    assert out.t == pytest.approx(ref.t + dt)
    np.testing.assert_allclose(out.p_com, ref.p_com + ref.v_com * dt + ref.a_com * dt**2 / 2)
    np.testing.assert_allclose(out.v_com, ref.v_com + ref.a_com * dt)
    np.testing.assert_array_equal(out.a_com, ref.a_com)
    swing, before = out.feet[0], ref.feet[0]
    np.testing.assert_allclose(
        swing.pose.position,
        before.pose.position + before.velocity[:3] * dt + before.acceleration[:3] * dt**2 / 2,
    )
    np.testing.assert_allclose(swing.velocity, before.velocity + before.acceleration * dt)
    yaw = YAW_RATE * dt  # about the world z axis, from identity
    np.testing.assert_allclose(swing.pose.quat, [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])
    assert out.feet[1] is ref.feet[1]  # the stance foot does not move
    assert out.contact == ref.contact and out.contact_change_in == math.inf


def test_contact_flags_switch_when_the_schedule_changes_in_between() -> None:
    ref = reference(change_in=0.002, upcoming=(True, True))
    before = advanced(ref, ref.t + 0.001, horizon=0.01)
    assert before.contact == (False, True) and before.next_contact == (True, True)
    assert before.contact_change_in == pytest.approx(0.001)
    after = advanced(ref, ref.t + 0.003, horizon=0.01)
    assert after.contact == (True, True) and after.contact_change_in == math.inf


def test_at_most_the_horizon_and_never_backwards() -> None:
    ref = reference()
    assert advanced(ref, ref.t + 1.0, horizon=0.01).t == pytest.approx(ref.t + 0.01)
    assert advanced(ref, ref.t, horizon=0.01) is ref
    assert advanced(ref, ref.t - 0.002, horizon=0.01) is ref


def test_a_quintic_swing_is_tracked_within_a_micrometre_over_5_ms() -> None:
    """Second order on a smooth trajectory: the error is the jerk term, j dt^3 / 6."""
    coefficients = np.array([0.0, 0.0, 0.0, 10.0, -15.0, 6.0]) * 0.1  # 0.1 m apex-free rise, 1 s
    position = np.polynomial.Polynomial(coefficients)
    velocity, acceleration = position.deriv(), position.deriv(2)
    for t0 in np.linspace(0.0, 0.995, 12):
        foot = FootTarget(
            Pose(np.array([0.0, 0.0, position(t0)])),
            np.array([0.0, 0.0, velocity(t0), 0.0, 0.0, 0.0]),
            np.array([0.0, 0.0, acceleration(t0), 0.0, 0.0, 0.0]),
        )
        ref = LocomotionReferenceRecord(
            t0,
            np.zeros(3),
            np.zeros(3),
            np.zeros(3),
            np.zeros(3),
            np.array([0.0, 0.0, 0.0, 1.0]),
            (foot, FootTarget()),
            (False, True),
        )
        z = advanced(ref, t0 + 0.005, horizon=0.01).feet[0].pose.position[2]
        assert abs(z - position(t0 + 0.005)) < 1e-6, t0


def test_the_first_estimate_of_each_period_opens_it() -> None:
    ms = 1_000_000
    stamps = [0, 1, 2, 3, 4, 5, 6, 9, 10]
    opened = [
        s
        for s, prev in zip(stamps, [None, *stamps[:-1]], strict=True)
        if opens_period(s * ms, None if prev is None else prev * ms, 3 * ms)
    ]
    assert opened == [0, 3, 6, 9]
    assert all(opens_period(s * ms, (s - 1) * ms, 0) for s in stamps[1:])  # period 0: every one
