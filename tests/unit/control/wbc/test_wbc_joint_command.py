"""App. A joint command: tau_ref dominant, q_ref / v_ref integrated from the QP's accelerations."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import walkman_description as wd
from walkman_locomotion.control.wbc.config import JointCommandConfig
from walkman_locomotion.control.wbc.joint_command import JointCommandIntegrator
from walkman_locomotion.exceptions import ConfigError

NAMES = ("a", "b", "c")


def test_integrates_from_the_measured_state_by_default() -> None:
    config = JointCommandConfig(dt=0.001)
    joint = JointCommandIntegrator(config, NAMES, damping=np.array([3.0, 3.0, 0.0]))
    q, v, a, tau = (
        np.array([0.1, -0.2, 0.3]),
        np.array([1.0, 0.0, -1.0]),
        np.array([10.0, -5.0, 0.0]),
        np.ones(3),
    )
    for _ in range(3):  # no memory with reset_gain = 1
        cmd = joint.command(0.5, q, v, a, tau)
    np.testing.assert_allclose(cmd.v_ref, v + 0.001 * a)
    np.testing.assert_allclose(cmd.q_ref, q + 0.001 * v + 0.5e-6 * a)
    # + compensation of the viscous joint damping
    np.testing.assert_allclose(cmd.tau_ref, tau + np.array([3.0, 0.0, 0.0]))
    np.testing.assert_allclose(cmd.kp, config.kp)
    np.testing.assert_allclose(cmd.kd, config.kd)
    assert cmd.t == 0.5 and cmd.names == NAMES


def test_a_command_integrated_by_the_caller_is_taken_only_at_reset_gain_one() -> None:
    """The compiled kernel integrates App. A itself (reset_gain 1); with memory the rule's own."""
    q, v, a, tau = np.zeros(3), np.ones(3), np.full(3, 2.0), np.zeros(3)
    given = (np.full(3, 7.0), np.full(3, 8.0), np.full(3, 9.0))
    joint = JointCommandIntegrator(JointCommandConfig(dt=0.001), NAMES)
    cmd = joint.command(0.0, q, v, a, tau, given)
    assert cmd.q_ref is given[0] and cmd.v_ref is given[1] and cmd.tau_ref is given[2]
    memory = JointCommandIntegrator(JointCommandConfig(dt=0.001, reset_gain=0.5), NAMES)
    cmd = memory.command(0.0, q, v, a, tau, given)
    np.testing.assert_allclose(cmd.v_ref, v + 0.001 * a)


def test_reference_with_memory_tracks_the_integrated_motion_and_is_clipped() -> None:
    config = JointCommandConfig(dt=0.001, reset_gain=0.1, max_position_error=0.01)
    joint = JointCommandIntegrator(config, NAMES)
    q, v = np.zeros(3), np.zeros(3)
    a = np.array([100.0, 0.0, -100.0])
    for _ in range(200):  # the robot does not move; the reference integrates away, then is clipped
        cmd = joint.command(0.0, q, v, a, np.zeros(3))
    assert np.all(np.abs(cmd.q_ref - q) <= 0.01 + 1e-12)
    assert cmd.q_ref[0] > 0.0 > cmd.q_ref[2] and cmd.q_ref[1] == 0.0


def test_gains_are_too_low_to_stand_without_the_feed_forward() -> None:
    """App. A: 'feedback gains are so small that the robot can not even stand without tau_ref'."""
    model = wd.load_pinocchio("lower_body")
    data = model.createData()
    q, _ = wd.standing_configuration("lower_body")
    g = pin.computeGeneralizedGravity(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    J = np.vstack(
        [
            pin.getFrameJacobian(model, data, model.getFrameId(f), pin.LOCAL)  # noqa: N806
            for f in ("l_sole", "r_sole")
        ]
    )
    lam = np.linalg.lstsq(J[:, :6].T, g[:6], rcond=None)[0]
    tau_static = g[6:] - J[:, 6:].T @ lam  # what the feed-forward must supply standing still
    knee = wd.joint_names("lower_body").index("LKneeSag")
    # held by PD alone, the knee would sag by more than 0.5 rad
    assert abs(tau_static[knee]) / JointCommandConfig().kp > 0.5


def test_safe_commands_are_finite() -> None:
    joint = JointCommandIntegrator(JointCommandConfig(), NAMES)
    cmd = joint.hold(0.0, np.zeros(3), np.zeros(3))  # nothing commanded yet: pure damping
    assert np.all(cmd.kp == 0.0) and np.all(cmd.tau_ref == 0.0) and np.all(cmd.kd > 0.0)
    joint.command(0.0, np.zeros(3), np.zeros(3), np.ones(3), np.array([5.0, 6.0, 7.0]))
    cmd = joint.hold(0.001, np.ones(3), np.ones(3))
    np.testing.assert_allclose(cmd.tau_ref, [5.0, 6.0, 7.0])  # last feed-forward held
    np.testing.assert_allclose(cmd.q_ref, 1.0)
    np.testing.assert_allclose(cmd.v_ref, 0.0)
    cmd = joint.damp(0.002)
    assert np.all(cmd.kp == 0.0) and np.all(cmd.tau_ref == 0.0)


@pytest.mark.parametrize(
    "bad",
    [{"kp": -1.0}, {"dt": 0.0}, {"reset_gain": 0.0}, {"reset_gain": 1.5}, {"kd": float("nan")}],
)
def test_config_is_validated(bad: dict) -> None:
    with pytest.raises(ConfigError):
        JointCommandConfig(**bad)
