"""MujocoSimulator alone (no ROS): standing, sensors, pushes, terrain, determinism, limits."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

import walkman_description as wd
from walkman_locomotion.exceptions import ConfigError
from walkman_msgs_py.records import JointCommandRecord, SensorReadings
from walkman_sim_bridge.config import SensorNoise, SimConfig
from walkman_sim_bridge.simulator import MujocoSimulator

G = 9.81  # [m/s^2]


@pytest.fixture(scope="module")
def sim() -> MujocoSimulator:
    return MujocoSimulator(SimConfig(publish_ground_truth=True))


def _quat_xyzw_to_matrix(q: np.ndarray) -> np.ndarray:
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.array([q[3], q[0], q[1], q[2]]))
    return R.reshape(3, 3)


def _pd(
    sim: MujocoSimulator,
    q: np.ndarray,
    kp: float,
    kd: float,
    tau: np.ndarray | None = None,
    t: float = 0.0,
) -> JointCommandRecord:
    n = len(sim.joint_names)
    return JointCommandRecord(
        t,
        sim.joint_names,
        np.asarray(q, float),
        np.zeros(n),
        np.zeros(n) if tau is None else tau,
        np.full(n, kp),
        np.full(n, kd),
    )


def _total_mass(sim: MujocoSimulator) -> float:
    return float(np.sum(sim.model.body_mass))


def _cop_in_sole(
    sim: MujocoSimulator, side: int, force: np.ndarray, torque: np.ndarray
) -> np.ndarray:
    """CoP (x, y) in the sole frame from a wrench at the F/T site, in the site frame."""
    d = sim.data
    ft, sole = d.site(("l_foot_ft", "r_foot_ft")[side]), d.site(("l_sole", "r_sole")[side])
    R_ft, R_sole = ft.xmat.reshape(3, 3), sole.xmat.reshape(3, 3)
    f_w, t_w = R_ft @ force, R_ft @ torque
    t_sole = R_sole.T @ (t_w + np.cross(ft.xpos - sole.xpos, f_w))
    f_sole = R_sole.T @ f_w
    return np.array([-t_sole[1] / f_sole[2], t_sole[0] / f_sole[2]])


@pytest.mark.parametrize("foot_size", [wd.DEFAULT_FOOT_SIZE, wd.NARROW_FOOT_SIZE])
@pytest.mark.parametrize("variant", wd.VARIANTS)
def test_reset_stands_on_both_soles_and_ft_carries_the_weight(
    variant: str, foot_size: tuple
) -> None:
    sim = MujocoSimulator(SimConfig(variant=variant, foot_size=foot_size))
    r = sim.reset()
    assert r.t == 0.0 and sim.time == 0.0
    weight = _total_mass(sim) * G
    fz = r.ft_left.force[2] + r.ft_right.force[2]
    assert fz == pytest.approx(weight, rel=0.02)
    assert r.ft_left.force[2] > 0.3 * weight and r.ft_right.force[2] > 0.3 * weight  # both feet
    for side, wrench in enumerate((r.ft_left, r.ft_right)):
        assert wrench.frame_id == ("l_foot_ft", "r_foot_ft")[side]
        x, y = _cop_in_sole(sim, side, wrench.force, wrench.torque)
        x0, x1, y0, y1 = wd.sole_rectangle(("left", "right")[side], sim.config.foot_size)
        assert x0 < x < x1 and y0 < y < y1, (
            f"CoP {(x, y)} outside the {side} sole {(x0, x1, y0, y1)}"
        )
    assert abs(r.ft_left.force[0] + r.ft_right.force[0]) < 0.01 * weight  # at rest: no net push
    assert abs(r.ft_left.force[1] + r.ft_right.force[1]) < 0.01 * weight
    for name in ("l_sole", "r_sole"):
        assert abs(sim.data.site(name).xpos[2]) < 2e-3  # on the floor (soft contact: < 2 mm)
    assert np.max(np.abs(r.joints.v)) < 0.02  # settled


def test_imu_reads_specific_force_upright_at_rest(sim: MujocoSimulator) -> None:
    r = sim.reset()
    R_world_imu = _quat_xyzw_to_matrix(r.imu.quat_world_imu)
    assert np.allclose(
        R_world_imu, sim.data.site("imu_link").xmat.reshape(3, 3), atol=1e-12
    )  # xyzw order
    assert np.linalg.norm(r.imu.accel_imu) == pytest.approx(G, rel=0.01)
    assert np.allclose(R_world_imu @ r.imu.accel_imu, [0.0, 0.0, G], atol=0.1)
    assert r.imu.accel_imu[2] == pytest.approx(G, rel=0.01)
    assert np.max(np.abs(r.imu.omega_imu)) < 0.02
    assert R_world_imu[2, 2] > 0.999  # upright


def test_ground_truth_only_when_asked_and_consistent(sim: MujocoSimulator) -> None:
    r = sim.reset()
    gt = r.ground_truth
    assert gt is not None
    # imu_link is welded to base_link without rotation.
    assert np.allclose(gt.quat_world_base, r.imu.quat_world_imu, atol=1e-12)
    assert np.allclose(gt.p_world_base, sim.data.body("base_link").xpos)
    plain = MujocoSimulator(SimConfig())
    assert plain.reset().ground_truth is None


def test_stands_two_seconds_with_stiff_pd_and_feed_forward(sim: MujocoSimulator) -> None:
    r = sim.reset()
    q0, tau_ff = (
        wd.standing_configuration(sim.config.variant, sim.config.foot_size)[0][7:],
        r.joints.tau,
    )
    z0 = r.ground_truth.p_world_base[2]
    for _ in range(2000):
        r = sim.step(_pd(sim, q0, kp=1000.0, kd=50.0, tau=tau_ff, t=r.t))
    gt = r.ground_truth
    assert abs(gt.p_world_base[2] - z0) < 0.02
    assert _quat_xyzw_to_matrix(gt.quat_world_base)[2, 2] > np.cos(
        0.05
    )  # within 0.05 rad of upright
    assert r.ft_left.force[2] + r.ft_right.force[2] == pytest.approx(_total_mass(sim) * G, rel=0.02)
    assert np.max(np.abs(r.joints.q - q0)) < 0.05


def test_joint_law_is_applied_with_the_previous_state() -> None:
    sim = MujocoSimulator(SimConfig())
    r = sim.reset()
    n = len(sim.joint_names)
    rng = np.random.default_rng(1)
    cmd = JointCommandRecord(
        0.0,
        sim.joint_names,
        r.joints.q + rng.normal(0, 0.01, n),
        rng.normal(0, 0.1, n),
        rng.normal(0, 5.0, n),
        rng.uniform(100, 500, n),
        rng.uniform(1, 20, n),
    )
    r0 = sim.step(cmd)
    r1 = sim.step(None)  # None holds the last command
    law = cmd.tau_ref + cmd.kp * (cmd.q_ref - r0.joints.q) + cmd.kd * (cmd.v_ref - r0.joints.v)
    assert np.allclose(r1.joints.tau, law, atol=1e-9)


def test_command_names_in_any_order_are_reordered() -> None:
    sim = MujocoSimulator(SimConfig())
    r = sim.reset()
    cmd = _pd(sim, r.joints.q, 300.0, 10.0, tau=np.arange(12.0))
    perm = np.random.default_rng(0).permutation(12)
    shuffled = JointCommandRecord(
        0.0,
        tuple(np.array(cmd.names)[perm]),
        cmd.q_ref[perm],
        cmd.v_ref[perm],
        cmd.tau_ref[perm],
        cmd.kp[perm],
        cmd.kd[perm],
    )
    sim.reset()
    a = sim.step(cmd)
    sim.reset()
    b = sim.step(shuffled)
    assert np.array_equal(a.joints.tau, b.joints.tau)


def test_torque_is_clipped_to_the_joint_limits() -> None:
    sim = MujocoSimulator(SimConfig())
    r = sim.reset()
    limit = wd.joint_limits(sim.config.variant).effort
    assert np.array_equal(sim.effort_limit, limit)
    n = len(sim.joint_names)
    sign = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    cmd = JointCommandRecord(
        0.0, sim.joint_names, r.joints.q, np.zeros(n), sign * 1e4, np.zeros(n), np.zeros(n)
    )
    r = sim.step(cmd)
    r = sim.step(None)
    assert np.array_equal(r.joints.tau, sign * limit)
    far = _pd(sim, r.joints.q + sign * 2.0, kp=1e4, kd=0.0)  # the PD term saturates too
    sim.reset()
    sim.step(far)
    assert np.array_equal(sim.step(None).joints.tau, sign * limit)


def test_push_changes_momentum_by_the_impulse_in_the_air() -> None:
    force, duration = (
        np.array([200.0, -100.0, 0.0]),
        0.1,
    )  # thesis ch. 3: 200 N x 0.1 s on the waist
    config = SimConfig(
        publish_ground_truth=True,
        disturbances=[{"t": 0.05, "duration": duration, "body": "Waist", "force": force}],
    )
    sim = MujocoSimulator(config)
    r = sim.reset()
    m, d = sim.model, sim.data
    m.opt.gravity[:] = 0.0
    d.qpos[2] += 1.0  # lift it clear of the floor
    d.qvel[:] = 0.0
    mujoco.mj_forward(m, d)
    hold = _pd(sim, r.joints.q, kp=3000.0, kd=100.0)
    mass = _total_mass(sim)

    def momentum() -> np.ndarray:
        mujoco.mj_subtreeVel(m, d)
        return mass * d.subtree_linvel[1].copy()

    sim.step(hold)
    p0 = momentum()
    for _ in range(299):
        r = sim.step(None)
    assert d.ncon == 0
    assert np.allclose(momentum() - p0, force * duration, atol=0.01)  # [N s] of 22 N s
    gt = r.ground_truth
    v_world = _quat_xyzw_to_matrix(gt.quat_world_base) @ gt.v_base
    assert np.allclose(v_world[:2], (force * duration / mass)[:2], rtol=0.2, atol=0.02)


@pytest.mark.parametrize("push_foot", [False, True])
def test_fast_foot_wrenches_equal_the_contact_by_contact_reference(push_foot: bool) -> None:
    pushes = (
        [
            {
                "t": 0.0,
                "duration": 1.0,
                "body": "l_sole",
                "force": (30.0, 10.0, -50.0),
                "torque": (1.0, 2.0, 3.0),
            }
        ]
        if push_foot
        else []
    )
    sim = MujocoSimulator(SimConfig(disturbances=pushes))
    r = sim.reset()
    m, d = sim.model, sim.data
    fast, slow = np.zeros((2, 6)), np.zeros((2, 6))
    cmd = _pd(sim, r.joints.q + 0.05 * np.sin(np.arange(12)), 800.0, 20.0)
    for k in range(50):
        sim.step(cmd)
        mujoco.mj_step2(m, d)  # a state between step2 and step1, where forces are valid
        sim._sensors.foot_wrenches(m, d, fast)
        sim._sensors.contact_wrenches(m, d, slow)
        mujoco.mj_step1(m, d)
        assert np.allclose(fast, slow, rtol=1e-9, atol=1e-8), (k, fast, slow)
    assert d.ncon > 0 and np.any(slow[:, 2] > 100.0)


def _box(sim: MujocoSimulator, x: float, y: float) -> float:
    """Height of the terrain under (x, y): a ray cast from z = 3 m down."""
    geom = np.zeros(1, dtype=np.int32)
    dist = mujoco.mj_ray(
        sim.model,
        sim.data,
        np.array([x, y, 3.0]),
        np.array([0.0, 0.0, -1.0]),
        None,
        1,
        sim.model.body("base_link").id,
        geom,
    )
    return 3.0 - dist


def test_terrain_appears_where_asked() -> None:
    angle = 0.15  # [rad] thesis ch. 2 slope
    terrain = [
        {"type": "flat"},
        {"type": "step", "size": [0.4, 1.0, 0.05], "position": [1.0, 0.0]},  # on the floor
        {"type": "box", "size": [1.0, 0.2, 0.1], "position": [2.5, 0.0, 0.05], "yaw": np.pi / 2},
        {"type": "slope", "angle": angle, "start": [4.0, 0.0], "length": 2.0, "width": 1.0},
    ]
    sim = MujocoSimulator(SimConfig(terrain=terrain))
    sim.reset()
    assert _box(sim, 1.0, 0.3) == pytest.approx(0.05, abs=1e-9)
    assert _box(sim, 1.3, 0.0) == pytest.approx(0.0, abs=1e-9)  # beyond the step: floor
    assert _box(sim, 2.5, 0.45) == pytest.approx(0.1, abs=1e-9)  # the yawed box extends along y
    assert _box(sim, 2.7, 0.0) == pytest.approx(0.0, abs=1e-9)
    for run in (0.2, 1.0, 1.9):
        assert _box(sim, 4.0 + run, 0.3) == pytest.approx(run * np.tan(angle), abs=1e-9)
    assert _box(sim, 3.9, 0.0) == pytest.approx(0.0, abs=1e-9)


def test_friction_is_the_configured_one() -> None:
    sim = MujocoSimulator(
        SimConfig(friction=0.4, terrain=[{"type": "box", "size": [1, 1, 0.1], "position": [3, 0]}])
    )
    sim.reset()
    assert sim.data.ncon > 0
    assert np.all(sim.data.contact.friction[:, 0] == 0.4)  # the priority-1 floor's, not the max


def _readings_arrays(r: SensorReadings) -> list[np.ndarray]:
    out = [
        np.array([r.t]),
        r.joints.q,
        r.joints.v,
        r.joints.tau,
        r.imu.quat_world_imu,
        r.imu.omega_imu,
        r.imu.accel_imu,
        r.ft_left.force,
        r.ft_left.torque,
        r.ft_right.force,
        r.ft_right.torque,
    ]
    if r.ground_truth is not None:
        gt = r.ground_truth
        out += [gt.p_world_base, gt.quat_world_base, gt.v_base, gt.omega_base]
    return out


def test_two_runs_are_bit_identical() -> None:
    config = SimConfig(
        publish_ground_truth=True,
        seed=7,
        noise=SensorNoise(q=1e-4, gyro=1e-3, force=1.0),
        disturbances=[
            {"t": 0.02, "duration": 0.03, "body": "base_link", "force": (50.0, 20.0, 0.0)}
        ],
        terrain=[{"type": "box", "size": [0.4, 1.0, 0.05], "position": [1.0, 0.0]}],
    )
    runs = []
    for _ in range(2):
        sim = MujocoSimulator(config)
        r = sim.reset()
        log = [_readings_arrays(r)]
        for k in range(100):
            cmd = (
                _pd(sim, r.joints.q + 0.01 * np.sin(0.1 * k), 500.0, 20.0, t=r.t) if k % 3 else None
            )
            r = sim.step(cmd)
            log.append(_readings_arrays(r))
        runs.append(log)
    for a, b in zip(*runs, strict=True):
        for x, y in zip(a, b, strict=True):
            assert np.array_equal(x, y)
    clean = MujocoSimulator(dataclasses.replace(config, noise=SensorNoise()))
    assert not np.array_equal(clean.reset().joints.q, runs[0][0][1])  # the noise is there


def test_physics_substeps_advance_one_control_period() -> None:
    sim = MujocoSimulator(SimConfig(physics_rate=2000.0, control_rate=500.0))
    assert sim.config.substeps == 4 and sim.model.opt.timestep == pytest.approx(5e-4)
    sim.reset()
    for _ in range(10):
        r = sim.step(None)
    assert r.t == pytest.approx(0.02) and sim.data.time == pytest.approx(0.02)


def test_reset_accepts_initial_joint_angles() -> None:
    sim = MujocoSimulator(SimConfig())
    q = np.array(list(wd.standing_posture("lower_body").values()))
    q[[2, 8]], q[[3, 9]], q[[4, 10]] = -0.2, 0.4, -0.2  # straighter knees
    r = sim.reset(q)
    assert np.allclose(r.joints.q, q, atol=0.02)
    assert r.ft_left.force[2] + r.ft_right.force[2] == pytest.approx(_total_mass(sim) * G, rel=0.02)
    with pytest.raises(Exception, match="shape"):
        sim.reset(q[:3])


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"physics_rate": 1000.0, "control_rate": 300.0}, "multiple"),
        ({"variant": "half_body"}, "variant"),
        ({"foot_size": (0.3,)}, "foot_size"),
        ({"friction": -1.0}, "friction"),
        ({"terrain": [{"type": "stairs"}]}, "type"),
        ({"terrain": [{"type": "box", "size": [1, 1], "position": [0, 0, 0]}]}, "size"),
        (
            {
                "terrain": [
                    {"type": "slope", "angle": 2.0, "start": [0, 0], "length": 1, "width": 1}
                ]
            },
            "angle",
        ),
        ({"disturbances": [{"t": 0.0, "duration": -1.0, "force": (1, 0, 0)}]}, "duration"),
        ({"disturbances": [{"t": 0.0, "duration": 1.0, "force": (1, 0)}]}, "force"),
        ({"noise": {"q": -1.0}}, "noise"),
        ({"noise": {"imu": 1.0}}, "noise keys"),
    ],
)
def test_config_is_validated(kwargs: dict, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        SimConfig(**kwargs)


def test_unknown_disturbance_body_lists_the_bodies() -> None:
    with pytest.raises(ConfigError, match="LFoot"):
        MujocoSimulator(
            SimConfig(disturbances=[{"t": 0, "duration": 1, "body": "nose", "force": (1, 0, 0)}])
        )
