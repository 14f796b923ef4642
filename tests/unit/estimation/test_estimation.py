"""Base-state estimation without ground truth: IMU + leg odometry, F/T contacts (estimation/)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import walkman_description as wd
from walkman_locomotion.control.wbc.config import WbcConfig
from walkman_locomotion.control.wbc.controller import WholeBodyController
from walkman_locomotion.estimation.base_state import BaseStateEstimator
from walkman_locomotion.estimation.config import EstimatorConfig
from walkman_locomotion.estimation.contact_state import ContactDetector
from walkman_locomotion.exceptions import ConfigError, EstimationError
from walkman_locomotion.model.robot_model import LOCAL, RobotModel
from walkman_msgs_py.records import (
    GroundTruthRecord,
    ImuRecord,
    JointStateRecord,
    SensorReadings,
    WrenchRecord,
)

VARIANT = "lower_body"


# -- contact detection --------------------------------------------------------------------------


def test_contact_hysteresis() -> None:
    detector = ContactDetector(on_force=80.0, off_force=30.0)
    assert detector.update((50.0, 100.0)) == (False, True)  # first call: on threshold only
    assert detector.update((79.0, 50.0)) == (False, True)  # between thresholds: unchanged
    assert detector.update((81.0, 29.0)) == (True, False)
    assert detector.update((31.0, 79.0)) == (True, False)
    with pytest.raises(ConfigError):
        ContactDetector(on_force=30.0, off_force=30.0)
    with pytest.raises(ConfigError):
        EstimatorConfig(contact_on_force=10.0, contact_off_force=20.0)


# -- synthetic readings from a known Pinocchio state --------------------------------------------


@pytest.fixture(scope="module")
def model() -> pin.Model:
    return wd.load_pinocchio(VARIANT)


def _readings(
    model: pin.Model, q: np.ndarray, v: np.ndarray, fz: tuple[float, float], t: float = 0.0
) -> SensorReadings:
    """What a robot in state (q, v) reads: encoders, IMU on imu_link, vertical F/T forces."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    imu = model.frames[model.getFrameId("imu_link")]
    R_world_imu = data.oMf[model.getFrameId("imu_link")].rotation  # noqa: N806
    omega_imu = imu.placement.rotation.T @ v[3:6]  # same rigid body as the base
    names = wd.joint_names(VARIANT)
    joints = JointStateRecord(t, names, q[7:].copy(), v[6:].copy(), np.zeros(len(names)))
    quat = pin.Quaternion(R_world_imu).coeffs().copy()
    walls = tuple(
        WrenchRecord(t, f"{s}_foot_ft", np.array([0.0, 0.0, f]), np.zeros(3))
        for s, f in zip("lr", fz, strict=False)
    )
    return SensorReadings(t, joints, ImuRecord(t, quat, omega_imu), walls[0], walls[1])


def _still_feet_state(model: pin.Model, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A tilted standing configuration and a velocity that keeps both soles still."""
    rng = np.random.default_rng(seed)
    robot = RobotModel(model)
    q, _ = wd.standing_configuration(VARIANT)
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.05, -0.04, 0.3)).coeffs()
    v = rng.standard_normal(model.nv)
    robot.update(q, v)
    J = np.vstack([robot.jacobian(robot.frame_id(f), LOCAL) for f in ("l_sole", "r_sole")])  # noqa: N806
    v -= np.linalg.pinv(J) @ (J @ v)
    return q, v


def test_estimator_recovers_base_velocity_and_orientation(model: pin.Model) -> None:
    q, v = _still_feet_state(model, seed=0)
    estimator = BaseStateEstimator(EstimatorConfig(), RobotModel(model), 0.001)
    state = estimator.step(_readings(model, q, v, (400.0, 400.0)))
    assert state.contact == (True, True)
    R = pin.Quaternion(q[3:7]).toRotationMatrix()  # noqa: N806
    np.testing.assert_allclose(
        state.q[3:7] * np.sign(state.q[6]), q[3:7] * np.sign(q[6]), atol=1e-9
    )
    np.testing.assert_allclose(state.q[7:], q[7:])
    np.testing.assert_allclose(state.v, v, atol=1e-9)  # base twist (base frame) and joints
    np.testing.assert_allclose(state.record.v_base, R @ v[:3], atol=1e-9)
    np.testing.assert_allclose(state.record.omega_base, R @ v[3:6], atol=1e-9)
    # odom: the soles' mean at the origin
    mid = 0.5 * (state.record.soles[0].position + state.record.soles[1].position)
    np.testing.assert_allclose(mid, 0.0, atol=1e-9)


def test_position_is_continuous_across_contact_switches(model: pin.Model) -> None:
    q, _ = wd.standing_configuration(VARIANT)
    v = np.zeros(model.nv)
    estimator = BaseStateEstimator(EstimatorConfig(), RobotModel(model), 0.001)
    positions, contacts = [], []
    for k, fz in enumerate([(400, 400)] * 3 + [(800, 0)] * 3 + [(400, 400)] * 3 + [(0, 800)] * 3):
        q_k = q.copy()
        q_k[7:] += 1e-4 * k  # the legs move a little: the anchors must absorb it without jumps
        state = estimator.step(_readings(model, q_k, v, fz, t=0.001 * k))  # type: ignore[arg-type]
        positions.append(state.record.base.position)
        contacts.append(state.contact)
    assert (
        contacts[3] == (True, False)
        and contacts[6] == (True, True)
        and contacts[9] == (False, True)
    )
    steps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    assert steps.max() < 1e-3  # only the tiny leg motion, no jump at the switches


def test_non_finite_input_and_missing_ground_truth_raise(model: pin.Model) -> None:
    q, _ = wd.standing_configuration(VARIANT)
    v = np.zeros(model.nv)
    estimator = BaseStateEstimator(EstimatorConfig(), RobotModel(model), 0.001)
    bad = _readings(model, q, v, (400.0, 400.0))
    bad.joints.v[2] = np.nan
    with pytest.raises(EstimationError, match="non-finite"):
        estimator.step(bad)
    truth_estimator = BaseStateEstimator(
        EstimatorConfig(use_ground_truth=True), RobotModel(model), 0.001
    )
    with pytest.raises(EstimationError, match="ground truth"):
        truth_estimator.step(_readings(model, q, v, (400.0, 400.0)))


def test_ground_truth_mode_passes_the_truth_through(model: pin.Model) -> None:
    q, v = _still_feet_state(model, seed=1)
    r = _readings(model, q, v, (400.0, 400.0))
    truth = GroundTruthRecord(0.0, q[:3] + 1.0, q[3:7].copy(), v[:3].copy(), v[3:6].copy())
    r = SensorReadings(r.t, r.joints, r.imu, r.ft_left, r.ft_right, truth)
    state = BaseStateEstimator(
        EstimatorConfig(use_ground_truth=True), RobotModel(model), 0.001
    ).step(r)
    np.testing.assert_allclose(state.q[:3], q[:3] + 1.0)
    np.testing.assert_allclose(state.v, v)


# -- against MuJoCo's ground truth, in closed loop -------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("sway", [(0.0, 0.0, 0.0), (0.0, 0.05, 0.0), (0.04, 0.0, 0.0)])
def test_estimate_matches_mujoco_ground_truth(sway: tuple[float, float, float]) -> None:
    """5 s standing or swaying under the WBC (sensors only): position error < 1 cm, etc."""
    from walkman_sim_bridge.config import SimConfig
    from walkman_sim_bridge.simulator import MujocoSimulator

    sim = MujocoSimulator(SimConfig(variant=VARIANT, publish_ground_truth=True))
    wbc = WholeBodyController(
        WbcConfig(variant=VARIANT, stance_transition=0.5, sway_amplitude=sway)
    )
    readings = sim.reset()
    offset = None
    err_p, err_v, err_rot, err_com = [], [], [], []
    for _ in range(5000):
        command, _, estimate = wbc.step(readings, None)
        truth = readings.ground_truth
        assert truth is not None
        if offset is None:  # odom vs world: a constant translation fixed at start
            offset = estimate.base.position - truth.p_world_base
        R = pin.Quaternion(truth.quat_world_base).toRotationMatrix()  # noqa: N806
        R_est = pin.Quaternion(estimate.base.quat).toRotationMatrix()  # noqa: N806
        err_p.append(np.linalg.norm(estimate.base.position - offset - truth.p_world_base))
        err_v.append(np.linalg.norm(estimate.v_base - R @ truth.v_base))
        err_rot.append(np.linalg.norm(pin.log3(R_est @ R.T)))
        err_com.append(np.linalg.norm(estimate.p_com - offset - sim.data.subtree_com[0]))
        readings = sim.step(command)
    print(
        f"sway {sway}: max position error {max(err_p) * 1e3:.2f} mm, "
        f"CoM {max(err_com) * 1e3:.2f} mm, "
        f"velocity RMS {np.sqrt(np.mean(np.square(err_v))) * 1e3:.2f} mm/s, "
        f"orientation {max(err_rot):.1e} rad"
    )
    assert max(err_p) < 0.01  # [m]
    assert max(err_com) < 0.01  # [m]
    assert max(err_rot) < 1e-6  # [rad]: the IMU is exact in simulation
    assert np.sqrt(np.mean(np.square(err_v))) < 0.01  # [m/s]


def _quintic(s: float) -> tuple[float, float, float]:
    """0 -> 1 on [0, 1], zero velocity and acceleration at both ends: value, d/ds, d²/ds²."""
    s = min(max(s, 0.0), 1.0)
    value = 10 * s**3 - 15 * s**4 + 6 * s**5
    return value, 30 * s**2 - 60 * s**3 + 30 * s**4, 60 * s - 180 * s**2 + 120 * s**3


@pytest.mark.slow
def test_estimate_matches_ground_truth_through_single_support() -> None:
    """Beyond double support: under the WBC the CoM moves over the left sole (1 s), the right foot
    lifts 3 cm and comes back (1.2 s, contact flags off), then both stand (0.5 s). Leg odometry
    then hangs on one foot and switches contacts twice; its pelvis and CoM stay within 3 mm of the
    truth (the stand scenarios' foot-slip allowance: odometry cannot beat the anchored sole's slip;
    measured 0.9 mm) and the orientation exact (noise-free IMU)."""
    import mujoco

    from walkman_msgs_py.records import FootTarget, LocomotionReferenceRecord, Pose
    from walkman_sim_bridge.config import SimConfig
    from walkman_sim_bridge.simulator import MujocoSimulator

    settle, shift, lift, hold, height = 1.0, 1.0, 1.2, 0.5, 0.03  # [s] x 4, [m]
    sim = MujocoSimulator(SimConfig(variant=VARIANT, publish_ground_truth=True))
    wbc = WholeBodyController(WbcConfig(variant=VARIANT, stance_transition=0.5))
    r_sole = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_SITE, "r_sole")
    readings = sim.reset()
    offset, stance, err_p, err_com, err_rot = None, None, [], [], []
    swing_height, swing_force = 0.0, 0.0
    for _ in range(int(round((settle + shift + lift + hold) * 1000))):
        t = readings.t - settle
        ref = None
        if t >= 0.0:
            if stance is None:
                stance = wbc.stance.targets
                c0, left = stance.p_com.copy(), stance.feet[0].pose.position
                shift_by = np.array([left[0] - c0[0], left[1] - c0[1], 0.0])
            s, ds, dds = _quintic(t / shift)
            p, v, a = c0 + s * shift_by, ds / shift * shift_by, dds / shift**2 * shift_by
            zmp = p - (c0[2] - left[2]) / 9.81 * a
            zmp[2] = left[2]
            feet, contact, tl = list(stance.feet), (True, True), t - shift
            if 0.0 <= tl < lift:
                contact, w = (True, False), 2.0 * np.pi / lift
                c, sn = np.cos(w * tl), np.sin(w * tl)
                z = height / 2 * np.array([1 - c, w * sn, w * w * c])
                right = stance.feet[1].pose
                feet[1] = FootTarget(
                    Pose(right.position + [0.0, 0.0, z[0]], right.quat),
                    np.array([0.0, 0.0, z[1], 0.0, 0.0, 0.0]),
                    np.array([0.0, 0.0, z[2], 0.0, 0.0, 0.0]),
                )
            quat = np.array([0.0, 0.0, 0.0, 1.0])
            ref = LocomotionReferenceRecord(readings.t, p, v, a, zmp, quat, tuple(feet), contact)
        command, _, estimate = wbc.step(readings, ref)
        truth = readings.ground_truth
        assert truth is not None
        if offset is None:
            offset = estimate.base.position - truth.p_world_base
        R = pin.Quaternion(truth.quat_world_base).toRotationMatrix()  # noqa: N806
        R_est = pin.Quaternion(estimate.base.quat).toRotationMatrix()  # noqa: N806
        err_p.append(np.linalg.norm(estimate.base.position - offset - truth.p_world_base))
        err_com.append(np.linalg.norm(estimate.p_com - offset - sim.data.subtree_com[0]))
        err_rot.append(np.linalg.norm(pin.log3(R_est @ R.T)))
        if shift + 0.2 < t < shift + lift - 0.2:  # mid swing
            swing_height = max(swing_height, float(sim.data.site_xpos[r_sole][2]))
            swing_force = max(swing_force, float(np.linalg.norm(readings.ft_right.force)))
        readings = sim.step(command)
    print(
        f"single support: swing sole {swing_height * 100:.1f} cm up, |f| {swing_force:.1f} N; "
        f"max position error {max(err_p) * 1e3:.2f} mm, CoM {max(err_com) * 1e3:.2f} mm"
    )
    assert swing_height > 0.025 and swing_force < 1.0  # it did stand on one foot
    assert readings.ground_truth.p_world_base[2] > 0.9  # and did not fall
    assert max(err_p) < 0.003  # [m]
    assert max(err_com) < 0.003  # [m]
    assert max(err_rot) < 1e-6  # [rad]
