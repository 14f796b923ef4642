"""The URDF (read by Pinocchio) and the MJCF (read by MuJoCo) describe the same robot.

Conventions compared here: Pinocchio q = [p, quat xyzw, joints] and v = [v_base, w_base, qd] with
both base velocities in the base frame; MuJoCo qpos = [p, quat wxyz, joints] and
qvel = [v_world, w_base, qd]. So qvel = T v with T = blockdiag(R_world_base, I), and the mass
matrices satisfy M_pin = T^T M_mj T (same kinetic energy), gravity torques g_pin = T^T g_mj.
"""

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import walkman_description as wd

FRAMES = ("l_sole", "r_sole", "l_foot_ft", "r_foot_ft", "imu_link")
# Sums of the original's link masses [kg], to check that lumping loses nothing.
PELVIS = [11.046081, 0.01, 0.01]  # Waist, imu_link, imu_link2
LEG = [3.7958197, 3.2402068, 5.0950736, 5.6495309, 3.2844159, 3.4263811]  # HipMot .. Foot
LOAD = [5.5278386, 20.0]  # PelvisWeightBench, ExtraWeight
TRUNK = [1.44965471, 5.28825567, 26.0, 4.7, 10.0]  # DWL, DWS, DWYTorso, protections, backpack
HEAD = [0.35, 0.623, 1.41984, 0.057654, 1e-05]  # NeckYaw, NeckPitch, head, hokuyo, head imu
ARM = [1.81745527, 5.0048646, 3.20289133, 0.86765385, 2.2127686, 1.2838072, 0.42801447, 1.2]
EXPECTED_MASS = {
    "lower_body": sum(PELVIS + 2 * LEG + LOAD),
    "full_body": sum(PELVIS + 2 * LEG + TRUNK + HEAD + 2 * ARM),
}


def to_qpos(q: np.ndarray) -> np.ndarray:
    """Pinocchio configuration -> MuJoCo qpos (quaternion xyzw -> wxyz)."""
    qpos = q.copy()
    qpos[3:7] = [q[6], q[3], q[4], q[5]]
    return qpos


def random_configuration(model: pin.Model, rng: np.random.Generator) -> np.ndarray:
    """Random base pose and joint angles within the joint limits."""
    quat = rng.normal(size=4)
    joints = rng.uniform(model.lowerPositionLimit[7:], model.upperPositionLimit[7:])
    return np.concatenate([rng.uniform(-1.0, 1.0, 3), quat / np.linalg.norm(quat), joints])


@pytest.fixture(scope="module", params=wd.VARIANTS)
def models(request: pytest.FixtureRequest) -> tuple[str, pin.Model, mujoco.MjModel]:
    return request.param, wd.load_pinocchio(request.param), wd.load_mujoco(request.param)


def mujoco_state(model: mujoco.MjModel, q: np.ndarray) -> mujoco.MjData:
    data = mujoco.MjData(model)
    data.qpos[:] = to_qpos(q)
    mujoco.mj_forward(model, data)
    return data


def test_joint_order_is_one_and_the_same(models: tuple[str, pin.Model, mujoco.MjModel]) -> None:
    variant, pmodel, mmodel = models
    names = wd.joint_names(variant)
    assert len(names) == {"lower_body": 12, "full_body": 31}[variant]
    assert tuple(pmodel.names[2:]) == names
    assert (
        pmodel.names[1] == wd.ROOT_JOINT and pmodel.joints[1].shortname() == "JointModelFreeFlyer"
    )
    assert tuple(mmodel.joint(i).name for i in range(mmodel.njnt)) == (wd.ROOT_JOINT, *names)
    assert tuple(mmodel.actuator(i).name for i in range(mmodel.nu)) == names
    assert (pmodel.nq, pmodel.nv) == (mmodel.nq, mmodel.nv) == (7 + len(names), 6 + len(names))


def test_body_names_are_link_names(models: tuple[str, pin.Model, mujoco.MjModel]) -> None:
    _, pmodel, mmodel = models
    links = {f.name for f in pmodel.frames if f.type == pin.FrameType.BODY} - set(FRAMES)
    bodies = {mmodel.body(i).name for i in range(1, mmodel.nbody)}
    assert bodies == links
    assert mmodel.body(1).name == wd.BASE_LINK
    assert {mmodel.site(i).name for i in range(mmodel.nsite)} == set(FRAMES)
    for frame in FRAMES:
        assert pmodel.existFrame(frame)


@pytest.mark.parametrize("variant", wd.VARIANTS)
def test_total_mass_matches_the_figures(variant: str) -> None:
    pmodel, mmodel = wd.load_pinocchio(variant), wd.load_mujoco(variant)
    assert pin.computeTotalMass(pmodel) == pytest.approx(EXPECTED_MASS[variant], abs=1e-9)
    assert mujoco.mj_getTotalmass(mmodel) == pytest.approx(EXPECTED_MASS[variant], abs=1e-9)


def test_kinematics_and_mass_matrix_agree(models: tuple[str, pin.Model, mujoco.MjModel]) -> None:
    _, pmodel, mmodel = models
    pdata = pmodel.createData()
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = random_configuration(pmodel, rng)
        mdata = mujoco_state(mmodel, q)
        pin.framesForwardKinematics(pmodel, pdata, q)
        for frame in FRAMES:
            oMf = pdata.oMf[pmodel.getFrameId(frame)]
            np.testing.assert_allclose(mdata.site(frame).xpos, oMf.translation, atol=1e-12)
            np.testing.assert_allclose(
                mdata.site(frame).xmat.reshape(3, 3), oMf.rotation, atol=1e-12
            )
        for i in range(1, mmodel.nbody):
            oMb = pdata.oMf[pmodel.getFrameId(mmodel.body(i).name, pin.FrameType.BODY)]
            np.testing.assert_allclose(mdata.xpos[i], oMb.translation, atol=1e-12)
        np.testing.assert_allclose(
            mdata.subtree_com[1], pin.centerOfMass(pmodel, pdata, q), atol=1e-12
        )

        T = np.eye(pmodel.nv)
        T[:3, :3] = pdata.oMi[1].rotation  # qvel_mj = T v_pin
        M_mj = np.zeros((mmodel.nv, mmodel.nv))
        mujoco.mj_fullM(mmodel, mdata, M_mj)  # MuJoCo 4 signature
        M_pin = np.triu(pin.crba(pmodel, pdata, q))
        M_pin = M_pin + np.triu(M_pin, 1).T
        M_mj_in_pin = T.T @ M_mj @ T
        scale = np.abs(M_pin).max()
        assert np.abs(M_pin[6:, 6:] - M_mj[6:, 6:]).max() / scale < 1e-6  # joint block: no T
        assert np.abs(M_pin - M_mj_in_pin).max() / scale < 1e-6
        # Gravity torques (v = 0): g_pin = T^T g_mj.
        g_pin = pin.computeGeneralizedGravity(pmodel, pdata, q)
        np.testing.assert_allclose(g_pin, T.T @ mdata.qfrc_bias, atol=1e-8 * np.abs(g_pin).max())


def test_limits_damping_actuators_agree(models: tuple[str, pin.Model, mujoco.MjModel]) -> None:
    variant, pmodel, mmodel = models
    limits = wd.joint_limits(variant)
    assert limits.names == wd.joint_names(variant)
    np.testing.assert_array_equal(pmodel.lowerPositionLimit[7:], limits.lower)
    np.testing.assert_array_equal(pmodel.upperPositionLimit[7:], limits.upper)
    np.testing.assert_array_equal(pmodel.velocityLimit[6:], limits.velocity)
    np.testing.assert_array_equal(pmodel.effortLimit[6:], limits.effort)
    np.testing.assert_array_equal(pmodel.damping[6:], limits.damping)
    np.testing.assert_array_equal(
        mmodel.jnt_range[1:], np.column_stack([limits.lower, limits.upper])
    )
    assert mmodel.jnt_limited[1:].all()
    np.testing.assert_array_equal(mmodel.dof_damping[6:], limits.damping)
    np.testing.assert_array_equal(
        mmodel.actuator_ctrlrange, np.column_stack([-limits.effort, limits.effort])
    )
    assert mmodel.actuator_ctrllimited.all()
    np.testing.assert_array_equal(mmodel.actuator_gear[:, 0], 1.0)
    np.testing.assert_array_equal(mmodel.actuator_trnid[:, 0], np.arange(1, mmodel.njnt))
    assert not np.any(mmodel.dof_armature) and not np.any(pmodel.armature)
    assert limits.damping.min() > 0.0 and not limits.lower.flags.writeable
    assert set(limits.effort[:12]) == {120.0, 220.0}


def test_simulation_options() -> None:
    model = wd.load_mujoco()
    assert model.opt.timestep == 0.001
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    np.testing.assert_array_equal(model.opt.gravity, [0.0, 0.0, -9.81])
    planes = [i for i in range(model.ngeom) if model.geom_type[i] == mujoco.mjtGeom.mjGEOM_PLANE]
    assert not planes  # no ground in the description
    floor_model = wd.load_mujoco(floor=True)
    assert floor_model.geom(wd.FLOOR).type == mujoco.mjtGeom.mjGEOM_PLANE
    sensors = {model.sensor(i).name: model.sensor(i).type for i in range(model.nsensor)}
    assert sensors[wd.IMU_SENSORS["framequat"]] == mujoco.mjtSensor.mjSENS_FRAMEQUAT
    assert sensors[wd.IMU_SENSORS["gyro"]] == mujoco.mjtSensor.mjSENS_GYRO
    assert sensors[wd.IMU_SENSORS["accelerometer"]] == mujoco.mjtSensor.mjSENS_ACCELEROMETER
    for site in wd.FT_SITES:
        assert sensors[f"{site}_force"] == mujoco.mjtSensor.mjSENS_FORCE
        assert sensors[f"{site}_torque"] == mujoco.mjtSensor.mjSENS_TORQUE


@pytest.mark.parametrize("variant", wd.VARIANTS)
def test_standing_configuration(variant: str) -> None:
    q, height = wd.standing_configuration(variant)
    pmodel = wd.load_pinocchio(variant)
    pdata = pmodel.createData()
    com = pin.centerOfMass(pmodel, pdata, q)
    pin.framesForwardKinematics(pmodel, pdata, q)
    for sole in ("l_sole", "r_sole"):
        oMs = pdata.oMf[pmodel.getFrameId(sole)]
        assert oMs.translation[2] == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(oMs.rotation, np.eye(3), atol=1e-12)  # flat
    assert q[2] == height
    limits = wd.joint_limits(variant)
    assert np.all(limits.lower <= q[7:]) and np.all(q[7:] <= limits.upper)
    assert list(wd.standing_posture(variant)) == list(wd.joint_names(variant))
    if variant == "lower_body":
        # Measured with the original URDF in this posture: pelvis 1.084 m, CoM 0.924 m above the
        # soles. 5 mm covers their 1 mm rounding and our 0.1 mm foot-box / lumping differences.
        assert height == pytest.approx(1.084, abs=0.005)
        assert com[2] == pytest.approx(0.924, abs=0.005)
    else:
        # The thesis: full WALK-MAN standing-straight CoM height about 1.15 m.
        q_straight = pin.neutral(pmodel)
        q_straight[2] = wd.straight_leg_height(variant)
        assert pin.centerOfMass(pmodel, pdata, q_straight)[2] == pytest.approx(1.15, abs=0.01)


def test_unknown_arguments_raise() -> None:
    with pytest.raises(wd.DescriptionError, match="lower_body"):
        wd.urdf_string("upper_body")
    with pytest.raises(wd.DescriptionError):
        wd.mjcf_string("lower_body", foot_size=(0.32, -0.1))
    with pytest.raises(wd.DescriptionError):
        wd.sole_rectangle("l_sole")
    assert issubclass(wd.DescriptionError, ValueError)


def test_urdf_is_well_formed() -> None:
    robot = ET.fromstring(wd.urdf_string("full_body"))
    revolute = [j.get("name") for j in robot.iter("joint") if j.get("type") == "revolute"]
    assert tuple(revolute) == wd.joint_names("full_body")  # file order = model order
    assert robot.find("link").get("name") == wd.BASE_LINK
