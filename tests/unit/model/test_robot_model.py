"""RobotModel: the Pinocchio quantities of the whole-body QP, against finite differences."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import walkman_description as wd
from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.model.robot_model import (
    LOCAL,
    WORLD_ALIGNED,
    RobotModel,
    configuration,
    velocity,
)

EPS = 1e-6


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel(wd.load_pinocchio("lower_body"))


def _state(robot: RobotModel, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q, _ = wd.standing_configuration("lower_body")
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.1, -0.2, 0.3)).coeffs()
    q[7:] += 0.1 * rng.standard_normal(robot.nj)
    v = rng.standard_normal(robot.nv)
    return q, v


def test_basic_attributes(robot: RobotModel) -> None:
    assert robot.nv == robot.nj + 6 == 18
    assert robot.joint_names == wd.joint_names("lower_body")
    assert robot.mass == pytest.approx(85.58, abs=0.05)
    np.testing.assert_allclose(robot.tau_max, wd.joint_limits("lower_body").effort)


def test_missing_frame_is_a_config_error() -> None:
    model = pin.buildSampleModelHumanoid()  # free flyer, no project frames
    with pytest.raises(ConfigError, match="l_sole"):
        RobotModel(model)
    with pytest.raises(ConfigError, match="free-flyer"):
        RobotModel(pin.buildSampleModelManipulator())


def test_unknown_frame_lists_available(robot: RobotModel) -> None:
    with pytest.raises(ConfigError, match="available"):
        robot.frame_id("no_such_frame")


def test_jacobian_matches_finite_differences(robot: RobotModel) -> None:
    q, v = _state(robot)
    frame = robot.frame_id("l_sole")
    robot.update(q, v)
    J = robot.jacobian(frame, WORLD_ALIGNED).copy()  # noqa: N806
    T0 = robot.placement(frame).copy()  # noqa: N806
    robot.update(pin.integrate(robot.model, q, EPS * v), v)
    T1 = robot.placement(frame)  # noqa: N806
    v_fd = np.concatenate(
        [(T1.translation - T0.translation) / EPS, pin.log3(T1.rotation @ T0.rotation.T) / EPS]
    )
    np.testing.assert_allclose(J @ v, v_fd, atol=1e-4)


def test_drift_is_the_time_derivative_of_jacobian_times_velocity(robot: RobotModel) -> None:
    """Classical acceleration at a = 0: d/dt (J(q) v) for v held constant (mink-style check)."""
    q, v = _state(robot, seed=1)
    for reference in (LOCAL, WORLD_ALIGNED):
        for name in ("l_sole", "base_link"):
            frame = robot.frame_id(name)
            robot.update(q, v)
            drift = robot.drift(frame, reference).copy()
            lin0 = robot.velocity(frame, reference)[:3].copy()
            R0 = robot.placement(frame).rotation.copy()  # noqa: N806
            robot.update(pin.integrate(robot.model, q, EPS * v), v)
            lin1 = robot.velocity(frame, reference)[:3]
            if reference == LOCAL:  # classical acceleration in the moving frame's axes
                R1 = robot.placement(frame).rotation  # noqa: N806
                fd = (R0.T @ (R1 @ lin1) - lin0) / EPS
            else:
                fd = (lin1 - lin0) / EPS
            np.testing.assert_allclose(drift[:3], fd, atol=2e-4, err_msg=f"{name} {reference}")


def test_centroidal_map(robot: RobotModel) -> None:
    q, v = _state(robot, seed=2)
    robot.update(q, v)
    A_G = robot.A_G.copy()  # noqa: N806
    # linear part = m J_com, momentum = A_G v, drift = d/dt(A_G) v
    J_com = pin.jacobianCenterOfMass(robot.model, robot.model.createData(), q)  # noqa: N806
    np.testing.assert_allclose(A_G[:3], robot.mass * J_com, atol=1e-9)
    np.testing.assert_allclose(robot.h_G, A_G @ v, atol=1e-9)
    np.testing.assert_allclose(robot.v_com, J_com @ v, atol=1e-9)
    drift = robot.dA_G_v(v).copy()
    robot.update(pin.integrate(robot.model, q, EPS * v), v)
    np.testing.assert_allclose(
        drift, (robot.A_G @ v - A_G @ v) / EPS, atol=2e-3 * max(1.0, np.abs(drift).max())
    )


def test_dynamics_terms(robot: RobotModel) -> None:
    q, v = _state(robot, seed=3)
    robot.update(q, v)
    a = np.random.default_rng(4).standard_normal(robot.nv)
    tau = pin.rnea(robot.model, robot.model.createData(), q, v, a)
    np.testing.assert_allclose(robot.M @ a + robot.h, tau, atol=1e-8)
    np.testing.assert_allclose(robot.M, robot.M.T, atol=1e-12)


def test_state_helpers(robot: RobotModel) -> None:
    R = pin.rpy.rpyToMatrix(0.0, 0.1, 0.5)  # noqa: N806
    quat = pin.Quaternion(R).coeffs()
    q = configuration(np.array([1.0, 2.0, 3.0]), quat, np.zeros(robot.nj))
    v = velocity(np.array([0.1, 0.0, 0.0]), np.array([0.0, 0.0, 0.2]), R, np.zeros(robot.nj))
    robot.update(q, v)
    base = robot.frame_id("base_link")
    np.testing.assert_allclose(robot.placement(base).translation, [1.0, 2.0, 3.0])
    np.testing.assert_allclose(
        robot.velocity(base, WORLD_ALIGNED), [0.1, 0, 0, 0, 0, 0.2], atol=1e-12
    )
