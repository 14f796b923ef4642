"""Quasi-static Cartesian impedance (thesis §5.2.1, Eqs. (5.2)-(5.3)) and the IPM gait state machine
(§5.2.2, Fig. 5-5).

Mathematics: the leg IK, the static balance of the gravity compensation, the sign of J^T F.
Closed loop with MujocoSimulator in-process: a 3 cm pelvis height set-point in double support.
State machine: transitions on a scripted contact sequence.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import walkman_description as wd
from walkman_locomotion.control.position.impedance import (
    CartesianImpedance,
    ImpedanceConfig,
    IpmGait,
    IpmGaitConfig,
    IpmPhase,
    pelvis_shifted_targets,
)
from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.model.robot_model import RobotModel
from walkman_msgs_py.records import (
    LEFT,
    RIGHT,
    ImuRecord,
    JointStateRecord,
    SensorReadings,
    WrenchRecord,
)
from walkman_sim_bridge.config import SimConfig
from walkman_sim_bridge.simulator import MujocoSimulator

VARIANT = "lower_body"


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel(wd.load_pinocchio(VARIANT, wd.DEFAULT_FOOT_SIZE))


@pytest.fixture(scope="module")
def q0() -> np.ndarray:
    return np.array(list(wd.standing_posture(VARIANT).values()))


def _readings(names, q, v=None, t=0.0) -> SensorReadings:
    n = len(names)
    v = np.zeros(n) if v is None else v
    return SensorReadings(
        t,
        JointStateRecord(t, tuple(names), np.asarray(q), np.asarray(v), np.zeros(n)),
        ImuRecord(t),
        WrenchRecord(t, "l_foot_ft"),
        WrenchRecord(t, "r_foot_ft"),
    )


def test_configs_validate() -> None:
    with pytest.raises(ConfigError, match="k_cp"):
        ImpedanceConfig(k_cp=(1.0, 2.0))
    with pytest.raises(ConfigError, match="k_jd"):
        ImpedanceConfig(k_jd=-1.0)
    with pytest.raises(ConfigError, match="stretch_duration"):
        IpmGaitConfig(stretch_duration=0.0)
    with pytest.raises(ConfigError, match="first_side"):
        IpmGaitConfig(first_side=2)


def test_inverse_kinematics_reaches_the_sole_targets(robot, q0) -> None:
    ctl = CartesianImpedance(ImpedanceConfig(), robot)
    X0 = ctl.sole_poses(q0)  # noqa: N806
    targets = (
        pin.SE3(pin.rpy.rpyToMatrix(0.05, -0.1, 0.1), X0[0].translation + [0.05, 0.02, 0.04]),
        pin.SE3(X0[1].rotation, X0[1].translation + [-0.04, -0.01, -0.03]),
    )
    q_d = ctl.inverse_kinematics(targets, q0, iterations=10)
    for X, T in zip(ctl.sole_poses(q_d), targets, strict=True):  # noqa: N806
        assert np.linalg.norm(pin.log6(X.actInv(T)).vector) < 1e-9
    q_left = ctl.inverse_kinematics((targets[0], None), q0, iterations=10)
    np.testing.assert_array_equal(q_left[ctl.legs[RIGHT] - 6], q0[ctl.legs[RIGHT] - 6])


@pytest.mark.parametrize("contact", [(True, True), (True, False), (False, True)])
def test_gravity_compensation_is_a_static_balance(robot, q0, contact) -> None:
    ctl = CartesianImpedance(ImpedanceConfig(), robot)
    R = pin.rpy.rpyToMatrix(0.03, -0.05, 0.2)  # noqa: N806
    tau = ctl.gravity_torque(R, q0, contact)
    model, data = robot.model, robot.data
    q = np.concatenate((np.zeros(3), pin.Quaternion(R).coeffs(), q0))
    g = pin.computeGeneralizedGravity(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    soles = [robot.frame_id(f) for f, c in zip(("l_sole", "r_sole"), contact, strict=True) if c]
    J_c = np.vstack([pin.getFrameJacobian(model, data, f, pin.LOCAL) for f in soles])  # noqa: N806
    lam = np.linalg.lstsq(J_c.T, g - np.concatenate((np.zeros(6), tau)), rcond=None)[0]
    residual = np.concatenate((np.zeros(6), tau)) + J_c.T @ lam - g
    assert np.max(np.abs(residual)) < 1e-8  # S^T tau + J_c^T lambda = g(q) is solvable
    if sum(contact) == 1:  # single support: all the weight on the stance sole
        assert np.linalg.norm(lam[:3]) == pytest.approx(robot.mass * 9.81, rel=1e-6)


def test_impedance_torque_pulls_towards_the_target(robot, q0) -> None:
    cfg = ImpedanceConfig(gravity_compensation=False)
    ctl = CartesianImpedance(cfg, robot)
    X0 = ctl.sole_poses(q0)  # noqa: N806
    cmd = ctl.step(_readings(robot.joint_names, q0), X0)
    np.testing.assert_allclose(cmd.tau_ref, 0.0, atol=1e-9)  # at X_d, at rest: F_d = 0
    np.testing.assert_allclose(cmd.q_ref, q0, atol=1e-9)
    down = pelvis_shifted_targets(X0, pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.01])))
    ctl = CartesianImpedance(cfg, robot)
    cmd = ctl.step(_readings(robot.joint_names, q0), down)
    dq = cmd.q_ref - q0
    assert cmd.tau_ref @ dq > 0  # the torque does positive work towards q_d = IK(X_d)
    # Quasi-static: J^T F_d with F_d = K_cp * (X_d - X): the sole is pushed 1 cm down.
    model, data = robot.model, robot.data
    q = np.concatenate((np.zeros(6), [1.0], q0))
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    for side, sole in enumerate(("l_sole", "r_sole")):
        leg = ctl.legs[side]
        J = pin.getFrameJacobian(model, data, robot.frame_id(sole), pin.LOCAL_WORLD_ALIGNED)  # noqa: N806
        F = np.linalg.solve(J[:, leg].T, cmd.tau_ref[leg - 6])  # noqa: N806
        np.testing.assert_allclose(F, [0, 0, -0.01 * cfg.k_cp[2], 0, 0, 0], atol=1e-6)
    # Velocity damping: a sole moving up is pushed down.
    v = np.zeros(robot.nj)
    v[ctl.legs[LEFT] - 6] = np.linalg.solve(
        pin.getFrameJacobian(model, data, robot.frame_id("l_sole"), pin.LOCAL_WORLD_ALIGNED)[
            :, ctl.legs[LEFT]
        ],
        [0, 0, 0.1, 0, 0, 0],
    )
    cmd = CartesianImpedance(cfg, robot).step(_readings(robot.joint_names, q0, v), X0)
    assert cmd.tau_ref @ v < 0


@pytest.mark.slow
def test_pelvis_height_set_point_tracked_in_double_support(robot, q0) -> None:
    ctl = CartesianImpedance(ImpedanceConfig(), robot)
    sim = MujocoSimulator(SimConfig(variant=VARIANT))
    readings = sim.reset(q0)
    m, d = sim.model, sim.data
    sites = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, s) for s in ("l_sole", "r_sole")]

    def height() -> float:  # ground truth: pelvis above the mean sole
        return float(d.qpos[2] - np.mean([d.site_xpos[s][2] for s in sites]))

    X0 = ctl.sole_poses(readings.joints.q)  # noqa: N806
    up = pelvis_shifted_targets(X0, pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.03])))
    h0, t, h, tilt = height(), [], [], []
    for _ in range(4000):
        readings = sim.step(ctl.step(readings, X0 if readings.t < 1.0 else up))
        t.append(readings.t)
        h.append(height() - h0)
        R = np.zeros(9)  # noqa: N806
        mujoco.mju_quat2Mat(R, d.qpos[3:7])
        tilt.append(np.arccos(np.clip(R[8], -1, 1)))
    t, h = np.array(t), np.array(h)
    assert np.max(np.abs(h[t < 1.0])) < 0.001  # holds the start
    steady = h[t > 2.0]
    print(f"pelvis height: steady error {np.max(np.abs(steady - 0.03)) * 1000:.2f} mm")
    assert np.max(np.abs(steady - 0.03)) < 0.005
    assert np.max(np.abs(h - 0.03)[t > 1.3]) < 0.005  # settles within 0.3 s
    assert max(tilt) < 0.05  # upright, no fall


# -- IPM gait state machine -----------------------------------------------------------------------


def _script(t: float) -> tuple[bool, bool]:
    """Left lifts off at 0.3 s and lands at 1.0 s; right lifts off at 1.3 s and lands at 2.0 s."""
    if 0.3 <= t < 1.0:
        return (False, True)
    if 1.3 <= t < 2.0:
        return (True, False)
    return (True, True)


def test_gait_transitions_follow_the_contacts_in_order() -> None:
    cfg = IpmGaitConfig(
        landing_duration=0.05, stretch_duration=0.4, retract_duration=0.25, step_length=0.08
    )
    gait = IpmGait(cfg)
    events, states = [], {}
    for k in range(2601):
        t = k * 1e-3
        s = gait.step(t, _script(t))
        if not events or events[-1][1:] != (s.phase, s.side):
            events.append((round(t, 3), s.phase, s.side))
        states[k] = s
    L, S, R, H = IpmPhase.LANDING, IpmPhase.STRETCHING, IpmPhase.RETRACTING, IpmPhase.HOLDING  # noqa: N806
    assert events == [
        (0.0, L, LEFT),
        (0.05, S, LEFT),  # landing time elapsed
        (0.3, R, LEFT),  # left lift-off ends the stretch
        (0.55, H, LEFT),  # retract time elapsed
        (1.0, L, RIGHT),  # touch-down: the other leg's cycle
        (1.05, S, RIGHT),
        (1.3, R, RIGHT),
        (1.55, H, RIGHT),
        (2.0, L, LEFT),
        (2.05, S, LEFT),
        (2.45, R, LEFT),  # no lift-off this time: the stretch ends on its 0.4 s limit
    ]
    ext = np.array([states[k].extension for k in sorted(states)])
    assert np.max(np.abs(np.diff(ext, axis=0))) < 1e-3  # continuous leg lengths
    assert 0.0 < states[299].extension[LEFT] < cfg.stretch_length  # stretched until lift-off
    assert states[2449].extension[LEFT] == pytest.approx(cfg.stretch_length, abs=1e-6)
    assert states[549].extension[LEFT] == pytest.approx(-cfg.retract_length, abs=1e-4)
    assert states[999].extension[LEFT] == pytest.approx(0.0, abs=1e-9)  # lowered to land
    assert np.all(ext[:, RIGHT][:1000] == 0.0)  # the stance leg keeps its length
    # Half a step each: the swing foot forward, the stance foot back (pelvis frame).
    np.testing.assert_allclose(states[999].forward, [0.02, -0.02], atol=1e-9)
    np.testing.assert_allclose(states[1999].forward, [-0.02, 0.02], atol=1e-9)
    targets = gait.targets((pin.SE3.Identity(), pin.SE3.Identity()))
    last = states[2600]
    np.testing.assert_allclose(
        targets[LEFT].translation, [last.forward[LEFT], 0.0, -last.extension[LEFT]]
    )
