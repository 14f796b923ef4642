"""The standing controller's gravity feed-forward, checked against Pinocchio by another route.

The controller (walkman_locomotion/control/standing_controller.py) models double support as two
6-D sole contacts (wrenches in the LOCAL sole frames), takes the minimum-norm wrenches that balance
the floating base, and feeds forward tau = g_j - J_cj^T lambda. Here the same contact model is
checked without its Jacobian algebra: Pinocchio's RNEA at v = a = 0 with the wrenches applied as
external forces must leave nothing on the base and exactly tau on the joints; the wrenches carry
m g, mirror between the feet, and are the minimum-norm ones.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import walkman_description as wd
from walkman_locomotion.control.standing_controller import StandingConfig, StandingController
from walkman_locomotion.nodes.standing_controller_node import build_controller
from walkman_msgs_py.records import ImuRecord, JointStateRecord, SensorReadings, WrenchRecord

GRAVITY = 9.81
SOLES = ("l_sole", "r_sole")


def _readings(
    names: tuple[str, ...], q: np.ndarray, quat_xyzw: np.ndarray | None = None, t: float = 1.234
) -> SensorReadings:
    n = len(names)
    imu = ImuRecord(t) if quat_xyzw is None else ImuRecord(t, quat_world_imu=np.asarray(quat_xyzw))
    return SensorReadings(
        t,
        JointStateRecord(t, tuple(names), np.asarray(q, float), np.zeros(n), np.zeros(n)),
        imu,
        WrenchRecord(t, "l_foot_ft"),
        WrenchRecord(t, "r_foot_ft"),
    )


def _sole_wrenches(model: pin.Model, q: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """The (12,) LOCAL sole wrenches lambda with J_c^T lambda = g - S^T tau (least squares)."""
    data = model.createData()
    g = pin.computeGeneralizedGravity(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    jac = np.vstack(
        [pin.getFrameJacobian(model, data, model.getFrameId(f), pin.LOCAL) for f in SOLES]
    )
    rhs = g - np.r_[np.zeros(6), tau]
    lam, *_ = np.linalg.lstsq(jac.T, rhs, rcond=None)
    assert np.abs(jac.T @ lam - rhs).max() < 1e-8, "g - S^T tau is not a sole-contact wrench"
    return lam


def _rnea_with_sole_wrenches(model: pin.Model, q: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """RNEA(q, 0, 0) with the sole wrenches applied as external forces (joint-local frames)."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for k, name in enumerate(SOLES):
        frame = model.frames[model.getFrameId(name)]
        fext[frame.parentJoint] += frame.placement.act(pin.Force(lam[6 * k : 6 * k + 6]))
    nv = model.nv
    return pin.rnea(model, data, q, np.zeros(nv), np.zeros(nv), fext)


@pytest.fixture(scope="module", params=["lower_body", "full_body"])
def setup(request: pytest.FixtureRequest) -> tuple[StandingController, pin.Model, np.ndarray]:
    variant = request.param
    controller = build_controller(StandingConfig(variant=variant))
    model = wd.load_pinocchio(variant)
    q_stand, _ = wd.standing_configuration(variant)
    return controller, model, q_stand


def test_feed_forward_at_the_standing_posture_balances_gravity_on_both_soles(setup) -> None:
    controller, model, q_stand = setup
    names = controller.names
    assert list(names) == list(model.names[2:])  # model order (universe, root_joint first)
    cmd = controller.step(_readings(names, q_stand[7:]))
    tau = cmd.tau_ref
    assert cmd.t == 1.234 and cmd.names == names
    np.testing.assert_array_equal(cmd.q_ref, q_stand[7:])  # PD to the standing posture
    np.testing.assert_array_equal(cmd.kp, 600.0)
    np.testing.assert_array_equal(cmd.kd, 20.0)
    np.testing.assert_array_equal(cmd.v_ref, 0.0)

    lam = _sole_wrenches(model, q_stand, tau)
    # RNEA with those wrenches as external forces: the base needs nothing, the joints exactly tau
    residual = _rnea_with_sole_wrenches(model, q_stand, lam)
    np.testing.assert_allclose(residual[:6], 0.0, atol=1e-8)
    np.testing.assert_allclose(residual[6:], tau, atol=1e-8)
    # the soles are flat (LOCAL = world-aligned): together they carry the weight, half each
    weight = GRAVITY * sum(inertia.mass for inertia in model.inertias)
    fz = lam[[2, 8]]
    assert fz.sum() == pytest.approx(weight, rel=1e-6)
    np.testing.assert_allclose(fz, weight / 2, rtol=1e-3)
    # minimum norm: no component along the wrenches that cancel on the base (internal squeeze)
    data = model.createData()
    pin.computeJointJacobians(model, data, q_stand)
    pin.updateFramePlacements(model, data)
    jac_base = np.vstack(
        [pin.getFrameJacobian(model, data, model.getFrameId(f), pin.LOCAL)[:, :6] for f in SOLES]
    )
    _, s, vt = np.linalg.svd(jac_base.T)
    null = vt[len(s[s > 1e-9]) :]
    assert null.shape[0] == 6
    np.testing.assert_allclose(null @ lam, 0.0, atol=1e-6)
    knee = [tau[names.index(n)] for n in ("LKneeSag", "RKneeSag")]
    assert min(abs(k) for k in knee) > 10.0  # bent knees under the body carry real torque


def test_a_mirror_symmetric_robot_gets_mirror_symmetric_torques() -> None:
    """WALK-MAN's pelvis CoM is 0.2 mm off the mid plane; centred, left and right torques mirror."""
    model = wd.load_pinocchio()
    pelvis = model.inertias[1]
    inertia = pelvis.inertia.copy()
    inertia[0, 1] = inertia[1, 0] = inertia[1, 2] = inertia[2, 1] = 0.0
    model.inertias[1] = pin.Inertia(pelvis.mass, pelvis.lever * [1.0, 0.0, 1.0], inertia)
    names = wd.joint_names("lower_body")
    q_stand, _ = wd.standing_configuration()
    controller = StandingController(StandingConfig(), model, names, q_stand[7:])
    tau = dict(zip(names, controller.step(_readings(names, q_stand[7:])).tau_ref, strict=True))
    for name in (n for n in names if n.startswith("L")):
        sign = -1.0 if name.endswith(("Lat", "Yaw")) else 1.0  # roll and yaw flip in a mirror
        assert tau[name] == pytest.approx(sign * tau["R" + name[1:]], abs=1e-9), name
    assert abs(tau["LHipLat"]) > 5.0 and abs(tau["LKneeSag"]) > 10.0


def test_feed_forward_follows_the_imu_tilt_and_the_message_order(setup) -> None:
    controller, model, q_stand = setup
    names = controller.names
    tilt = pin.Quaternion(pin.rpy.rpyToMatrix(0.05, -0.08, 0.3))  # yaw must not matter
    quat = np.array([tilt.x, tilt.y, tilt.z, tilt.w])
    tau = controller.step(_readings(names, q_stand[7:], quat)).tau_ref
    q = q_stand.copy()
    q[3:7] = quat
    lam = _sole_wrenches(model, q, tau)
    residual = _rnea_with_sole_wrenches(model, q, lam)
    np.testing.assert_allclose(residual[:6], 0.0, atol=1e-8)
    np.testing.assert_allclose(residual[6:], tau, atol=1e-8)
    upright = controller.step(_readings(names, q_stand[7:])).tau_ref
    assert np.abs(tau - upright).max() > 1.0  # the tilt is used, not ignored
    yawed = pin.Quaternion(pin.rpy.rpyToMatrix(0.05, -0.08, -1.0))
    tau_yawed = controller.step(
        _readings(names, q_stand[7:], [yawed.x, yawed.y, yawed.z, yawed.w])
    ).tau_ref
    np.testing.assert_allclose(tau_yawed, tau, atol=1e-6)  # gravity does not depend on yaw

    # joints in another order on the wire: answered in the controller's (model) order, same law
    perm = np.arange(len(names))[::-1]
    shuffled = controller.step(_readings(tuple(np.array(names)[perm]), q_stand[7:][perm], quat))
    assert shuffled.names == names
    np.testing.assert_allclose(shuffled.tau_ref, tau, atol=1e-12)


def test_without_gravity_compensation_the_feed_forward_is_zero() -> None:
    controller = build_controller(StandingConfig(gravity_compensation=False, kp=300.0, kd=5.0))
    q_stand, _ = wd.standing_configuration()
    cmd = controller.step(_readings(controller.names, q_stand[7:]))
    np.testing.assert_array_equal(cmd.tau_ref, 0.0)
    np.testing.assert_array_equal(cmd.kp, 300.0)
    np.testing.assert_array_equal(cmd.kd, 5.0)


def test_gravity_compensation_is_the_minimum_norm_static_balance() -> None:
    """The 6x6 normal-equation solve gives lstsq's minimum-norm wrenches, and balances g_b."""
    import pinocchio as pin

    import walkman_description as wd
    from walkman_locomotion.control.standing_controller import StandingConfig
    from walkman_locomotion.nodes.standing_controller_node import build_controller

    ctl = build_controller(StandingConfig())
    rng = np.random.default_rng(3)
    posture = wd.standing_posture("lower_body")
    q_j = np.array([posture.get(n, 0.0) for n in ctl.names]) + rng.normal(0, 0.05, len(ctl.names))
    quat = pin.Quaternion(pin.rpy.rpyToMatrix(0.05, -0.03, 0.4)).coeffs()
    tau = ctl.gravity_torque(quat, q_j)
    model, data = ctl.model, ctl.model.createData()
    q = np.concatenate([np.zeros(3), quat, q_j])
    g = pin.computeGeneralizedGravity(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    jac = np.vstack(
        [
            pin.getFrameJacobian(model, data, model.getFrameId(f), pin.LOCAL)
            for f in ("l_sole", "r_sole")
        ]
    )
    lam = np.linalg.lstsq(jac[:, :6].T, g[:6], rcond=None)[0]
    np.testing.assert_allclose(tau, g[6:] - jac[:, 6:].T @ lam, atol=1e-9)
