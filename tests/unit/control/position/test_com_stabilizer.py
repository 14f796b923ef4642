"""CoM stabilizer for position-controlled joints (thesis §5.1, Eq. (5.1)).

Mathematics first (the constrained CoM Jacobian by finite differences, the IK, the command record),
then closed loop with MujocoSimulator in-process: the stabilizer against the open-loop q_d on a
3 cm forward CoM target, and pushes on the pelvis. "True" CoM = MuJoCo's, relative to the mean of
the two sole sites, world axes (the frame of C_d in double support).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import walkman_description as wd
from walkman_locomotion.control.position.com_stabilizer import ComStabilizer, ComStabilizerConfig
from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.model.robot_model import RobotModel
from walkman_msgs_py.records import (
    ImuRecord,
    JointCommandRecord,
    JointStateRecord,
    SensorReadings,
    WrenchRecord,
)
from walkman_sim_bridge.config import SimConfig
from walkman_sim_bridge.perturbations import Disturbance
from walkman_sim_bridge.simulator import MujocoSimulator

VARIANT = "lower_body"
STANCES = [(True, True), (True, False), (False, True)]


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel(wd.load_pinocchio(VARIANT, wd.DEFAULT_FOOT_SIZE))


@pytest.fixture(scope="module")
def q0() -> np.ndarray:
    return np.array(list(wd.standing_posture(VARIANT).values()))


def _readings(names, q, quat=(0.0, 0.0, 0.0, 1.0), t=0.0) -> SensorReadings:
    n = len(names)
    return SensorReadings(
        t,
        JointStateRecord(t, tuple(names), np.asarray(q), np.zeros(n), np.zeros(n)),
        ImuRecord(t, np.asarray(quat, dtype=float)),
        WrenchRecord(t, "l_foot_ft"),
        WrenchRecord(t, "r_foot_ft"),
    )


def test_config_rejects_negative_gains() -> None:
    with pytest.raises(ConfigError, match="k = -1"):
        ComStabilizerConfig(k=-1.0)
    with pytest.raises(ConfigError, match="kp"):
        ComStabilizerConfig(kp=float("nan"))


@pytest.mark.parametrize("stance", STANCES)
@pytest.mark.parametrize("keep", [True, False])
def test_displacement_moves_the_com_and_keeps_the_contacts(robot, q0, stance, keep) -> None:
    st = ComStabilizer(ComStabilizerConfig(k=1.0, damping=0.0, keep_pelvis_orientation=keep), robot)
    tilt = pin.rpy.rpyToMatrix(0.02, -0.03, 0.1)  # a tilted, yawed pelvis
    q = st.configuration(q0 + 0.05 * np.sin(np.arange(robot.nj)), tilt)
    error = np.array([0.01, -0.02, 0.005])
    dv = st.displacement(q, error, stance)
    eps = 1e-6
    q_eps = pin.integrate(robot.model, q, eps * dv)
    np.testing.assert_allclose((st.com(q_eps, stance) - st.com(q, stance)) / eps, error, atol=1e-5)
    model, data = robot.model, robot.data
    soles = [robot.frame_id(f) for f, s in zip(("l_sole", "r_sole"), stance, strict=True) if s]
    pin.framesForwardKinematics(model, data, q)
    before = [data.oMf[f].copy() for f in soles]
    pin.framesForwardKinematics(model, data, q_eps)
    for f, T in zip(soles, before, strict=True):
        assert np.linalg.norm(pin.log6(T.actInv(data.oMf[f])).vector) / eps < 1e-5
    if keep:
        assert np.linalg.norm(dv[3:6]) < 1e-12
    swing = [i for side, s in enumerate(stance) if not s for i in st._legs[side]]
    assert np.all(dv[swing] == 0.0)  # only the support chain(s) move


@pytest.mark.parametrize("stance", STANCES)
def test_solve_posture_reaches_the_com_with_the_soles_in_place(robot, q0, stance) -> None:
    st = ComStabilizer(ComStabilizerConfig(), robot)
    C0 = st.com(st.configuration(q0, np.eye(3)), stance)  # noqa: N806
    C_d = C0 + np.array([0.03, 0.01, -0.02])  # noqa: N806
    q_d = st.solve_posture(q0, C_d, stance)
    np.testing.assert_allclose(st.com(st.configuration(q_d, np.eye(3)), stance), C_d, atol=1e-7)
    poses = []
    for q in (q0, q_d):  # sole poses in the pelvis frame (the IK floats the base)
        pin.framesForwardKinematics(robot.model, robot.data, st.configuration(q, np.eye(3)))
        poses.append([robot.data.oMf[robot.frame_id(f)].copy() for f in ("l_sole", "r_sole")])
    for side in np.flatnonzero(stance):  # pelvis upright, stance soles unmoved: same rotation
        np.testing.assert_allclose(poses[1][side].rotation, poses[0][side].rotation, atol=1e-7)
    if all(stance):  # closed chain: the soles keep their relative placement
        rel = [p[0].actInv(p[1]) for p in poses]
        assert np.linalg.norm(pin.log6(rel[0].actInv(rel[1])).vector) < 1e-7


def test_step_without_error_commands_q_d_in_position_mode(robot, q0) -> None:
    st = ComStabilizer(ComStabilizerConfig(kp=4000.0, kd=150.0), robot)
    C_d = st.com(st.configuration(q0, np.eye(3)))  # noqa: N806
    order = np.arange(robot.nj)[::-1]  # the message's joint order differs from the model's
    names = [robot.joint_names[i] for i in order]
    cmd = st.step(_readings(names, q0[order], t=1.5), q0, C_d)
    assert isinstance(cmd, JointCommandRecord) and cmd.t == 1.5 and cmd.names == robot.joint_names
    np.testing.assert_allclose(cmd.q_ref, q0, atol=1e-9)
    assert np.all(cmd.tau_ref == 0) and np.all(cmd.v_ref == 0)
    assert np.all(cmd.kp == 4000.0) and np.all(cmd.kd == 150.0)


def test_step_corrects_a_tilt_seen_by_the_imu(robot, q0) -> None:
    st = ComStabilizer(ComStabilizerConfig(k=1.0), robot)
    C_d = st.com(st.configuration(q0, np.eye(3)))  # noqa: N806
    pitch = pin.Quaternion(pin.rpy.rpyToMatrix(0.0, 0.02, 0.0))  # pelvis (and IMU) pitched forward
    quat = np.array(pitch.coeffs())
    cmd = st.step(_readings(robot.joint_names, q0, quat), q0, C_d)
    q_rev = st.configuration(cmd.q_ref, pitch.toRotationMatrix())
    # The revision brings the CoM back over the anchor by the full error (k = 1) to first order.
    moved = st.com(q_rev) - st.com(st.configuration(q0, pitch.toRotationMatrix()))
    error = C_d - st.com(st.configuration(q0, pitch.toRotationMatrix()))
    assert error[0] < -0.015  # tilted forward: the CoM is ahead of the target
    np.testing.assert_allclose(moved, error, atol=2e-3)


# -- closed loop ---------------------------------------------------------------------------------


@dataclass
class Trace:
    t: np.ndarray  # [s]
    com: np.ndarray  # (n, 3) true CoM - mean sole site [m]
    pelvis_z: np.ndarray  # [m]
    sole_slip: float  # [m] largest horizontal sole-site displacement (tilting moves it in z)


def _run(robot, q0, q_d, C_d, stabilizer, kp, kd, duration, disturbances=()) -> Trace:  # noqa: N803
    """Ramp q_d (and C_d) in over 1 s, then hold, in position mode with or without Eq. (5.1)."""
    sim = MujocoSimulator(SimConfig(variant=VARIANT, disturbances=disturbances))
    readings = sim.reset(q0)
    m, d = sim.model, sim.data
    sites = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, s) for s in ("l_sole", "r_sole")]
    sole0 = np.array([d.site_xpos[s] for s in sites])
    helper = ComStabilizer(ComStabilizerConfig(), robot)
    C0 = helper.com(helper.configuration(q0, np.eye(3)))  # noqa: N806
    n, t, com, z, motion = robot.nj, [], [], [], 0.0
    for _ in range(int(duration * 1000)):
        a = min(1.0, readings.t / 1.0)
        q_des, C_des = q0 + a * (q_d - q0), C0 + a * (C_d - C0)  # noqa: N806
        if stabilizer is None:
            zero = np.zeros(n)
            cmd = JointCommandRecord(
                readings.t, robot.joint_names, q_des, zero, zero, np.full(n, kp), np.full(n, kd)
            )
        else:
            cmd = stabilizer.step(readings, q_des, C_des)
        readings = sim.step(cmd)
        soles = np.array([d.site_xpos[s] for s in sites])
        motion = max(motion, float(np.max(np.linalg.norm((soles - sole0)[:, :2], axis=1))))
        t.append(readings.t)
        com.append(d.subtree_com[1] - soles.mean(axis=0))
        z.append(d.qpos[2])
    return Trace(np.array(t), np.array(com), np.array(z), motion)


@pytest.mark.slow
@pytest.mark.parametrize("kp", [3000.0, 1000.0], ids=["stiff", "soft"])
def test_com_offset_tracked_better_than_open_loop(robot, q0, kp) -> None:
    cfg = ComStabilizerConfig(k=1.0, kp=kp, kd=200.0)
    st = ComStabilizer(cfg, robot)
    C_d = st.com(st.configuration(q0, np.eye(3))) + np.array([0.03, 0.0, 0.0])  # noqa: N806
    q_d = st.solve_posture(q0, C_d)  # open-loop IK: exact on the model, off on the robot
    errors = {}
    for name, stab in (("open", None), ("stabilized", st)):
        run = _run(robot, q0, q_d, C_d, stab, cfg.kp, cfg.kd, duration=4.0)
        steady = run.t > 3.0
        errors[name] = float(np.linalg.norm(run.com[steady].mean(axis=0) - C_d))
        assert run.pelvis_z.min() > 0.95 * run.pelvis_z[0] and run.sole_slip < 0.005
    print(
        f"kp {kp}: steady CoM error open loop {errors['open']:.4f} m, "
        f"stabilized {errors['stabilized']:.4f} m"
    )
    assert errors["stabilized"] < 0.6 * errors["open"]
    assert errors["stabilized"] < 0.005


@pytest.mark.slow
@pytest.mark.parametrize(
    "force", [(250.0, 0.0, 0.0), (0.0, 150.0, 0.0)], ids=["forward_250N", "lateral_150N"]
)
def test_push_on_the_pelvis_is_recovered(robot, q0, force) -> None:
    cfg = ComStabilizerConfig(k=1.0)
    st = ComStabilizer(cfg, robot)
    C_d = st.com(st.configuration(q0, np.eye(3)))  # noqa: N806
    push = (Disturbance(t=2.0, duration=0.1, body="base_link", force=force),)
    peaks = {}
    for name, stab in (("open", None), ("stabilized", st)):
        run = _run(robot, q0, q0, C_d, stab, cfg.kp, cfg.kd, duration=6.0, disturbances=push)
        before = run.com[(run.t > 1.5) & (run.t < 2.0)].mean(axis=0)
        excursion = np.linalg.norm(run.com[:, :2] - before[:2], axis=1)
        peaks[name] = float(excursion[run.t > 2.0].max())
        assert run.pelvis_z.min() > 0.95 * run.pelvis_z[0], f"{name}: fell"
        assert run.sole_slip < 0.01, f"{name}: a foot slid or stepped"
        if stab is not None:
            assert np.all(excursion[run.t > 5.0] < 0.005)  # back at the target within 3 s
    print(
        f"push {force}: peak CoM excursion open loop {peaks['open']:.4f} m, "
        f"stabilized {peaks['stabilized']:.4f} m"
    )
    assert peaks["stabilized"] <= peaks["open"]
