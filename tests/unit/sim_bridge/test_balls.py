"""Thrown balls (walkman_sim_bridge.balls): parked free bodies, ballistic flight, real impacts."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from walkman_locomotion.exceptions import ConfigError
from walkman_sim_bridge.balls import BALL_PREFIX, Ball, ball_from_dict
from walkman_sim_bridge.config import SimConfig, SimParameters, sim_config_from_parameters
from walkman_sim_bridge.simulator import MujocoSimulator

G = np.array([0.0, 0.0, -9.81])  # [m/s^2]
T_RELEASE = 0.2  # [s]
# 1 kg at 10 m/s from the robot's left (+y), at the height of the torso load (z = 1.62 m standing)
BALL = {
    "kind": "ball",
    "t": T_RELEASE,
    "mass": 1.0,
    "radius": 0.1,
    "position": [-0.05, 1.0, 1.64],
    "velocity": [0.0, -10.0, 0.0],
}


def _world_velocity(sim: MujocoSimulator) -> np.ndarray:
    """Ground-truth pelvis linear velocity in world [m/s]."""
    free = sim._base_vadr
    return sim.data.qvel[free : free + 3].copy()


def _ball_state(sim: MujocoSimulator) -> tuple[np.ndarray, np.ndarray]:
    """(position (3,), linear velocity (3,)) of ball 0 in world."""
    joint = sim.model.joint(f"{BALL_PREFIX}0")
    q, v = joint.qposadr[0], joint.dofadr[0]
    return sim.data.qpos[q : q + 3].copy(), sim.data.qvel[v : v + 3].copy()


def _ball_touches_robot(sim: MujocoSimulator) -> bool:
    ball = sim.model.geom(f"{BALL_PREFIX}0").id
    floor = sim.model.geom("floor").id
    d = sim.data
    return any(
        ball in (c.geom1, c.geom2) and floor not in (c.geom1, c.geom2) for c in d.contact[: d.ncon]
    )


@pytest.fixture(scope="module")
def thrown() -> dict[str, np.ndarray]:
    """A ball thrown at the standing robot's torso: per tick time, ball and pelvis states."""
    config = sim_config_from_parameters(
        SimParameters(publish_ground_truth=True), disturbances=[BALL]
    )
    sim = MujocoSimulator(config)
    sim.reset()
    t, p_ball, v_ball, v_base, contact = [], [], [], [], []
    for _ in range(400):
        sim.step(None)  # the stiff hold command of reset
        p, v = _ball_state(sim)
        t.append(sim.time)
        p_ball.append(p)
        v_ball.append(v)
        v_base.append(_world_velocity(sim))
        contact.append(_ball_touches_robot(sim))
    return {
        "t": np.array(t),
        "p_ball": np.array(p_ball),
        "v_ball": np.array(v_ball),
        "v_base": np.array(v_base),
        "contact": np.array(contact),
    }


def test_the_ball_rests_parked_until_its_release(thrown: dict[str, np.ndarray]) -> None:
    before = thrown["t"] < T_RELEASE - 1e-9
    assert np.all(np.abs(thrown["v_ball"][before]) < 1e-3)  # [m/s] at rest
    assert np.all(np.linalg.norm(thrown["p_ball"][before, :2], axis=1) > 100.0)  # [m] far away


def test_the_flight_before_impact_is_ballistic(thrown: dict[str, np.ndarray]) -> None:
    t, contact = thrown["t"], thrown["contact"]
    impact = int(np.argmax(contact))
    assert contact.any(), "the ball never touched the robot"
    flight = (t >= T_RELEASE - 1e-9) & (np.arange(len(t)) < impact)
    assert flight.sum() >= 50  # [ticks] 0.075 s to fly 0.75 m
    tau = t[flight] - T_RELEASE
    p0, v0 = np.array(BALL["position"]), np.array(BALL["velocity"])
    # semi-implicit Euler of a free body: v exact, p within g dt t / 2 of the parabola
    v_expected = v0 + np.outer(tau, G)
    p_expected = p0 + np.outer(tau, v0) + 0.5 * np.outer(tau**2, G)
    assert np.allclose(thrown["v_ball"][flight], v_expected, atol=1e-9)
    assert np.max(np.abs(thrown["p_ball"][flight] - p_expected)) < 1e-3  # [m]


def test_the_impact_transfers_momentum_to_the_robot(thrown: dict[str, np.ndarray]) -> None:
    contact, v_base, v_ball = thrown["contact"], thrown["v_base"], thrown["v_ball"]
    impact = int(np.argmax(contact))
    before, after = v_base[impact - 1], v_base[impact + 20]
    assert abs(before[1]) < 1e-3  # [m/s] standing still
    assert after[1] < -0.02  # [m/s] pushed towards -y, the ball's direction
    dv_ball = v_ball[impact + 20, 1] - v_ball[impact - 1, 1]
    assert dv_ball > 3.0  # [m/s] the ball bounced off (it came at -10 m/s)


def test_no_ball_no_change_in_the_world() -> None:
    plain = MujocoSimulator(SimConfig())
    parked = MujocoSimulator(SimConfig(balls=(ball_from_dict({**BALL, "t": 10.0}),)))
    assert plain.model.nbody + 1 == parked.model.nbody
    assert plain.model.nq + 7 == parked.model.nq
    r0, r1 = plain.reset(), parked.reset()
    for _ in range(100):
        r0, r1 = plain.step(None), parked.step(None)
    assert np.allclose(r0.joints.q, r1.joints.q, atol=1e-9)
    assert np.allclose(r0.ft_left.force, r1.ft_left.force, atol=1e-6)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"mass": 0.0}, "ball.mass"),
        ({"radius": -0.1}, "ball.radius"),
        ({"position": [0.0, 1.0]}, "ball.position"),
        ({"t": -1.0}, "ball.t"),
        ({"spin": 3.0}, "expected keys"),
    ],
)
def test_ball_fields_are_validated(change: dict, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        ball_from_dict({**BALL, **change})


def test_ball_dicts_are_split_from_the_pushes() -> None:
    push = {"t": 1.0, "duration": 0.1, "body": "base_link", "force": [1.0, 0.0, 0.0]}
    config = sim_config_from_parameters(SimParameters(), disturbances=[push, BALL])
    assert len(config.disturbances) == 1 and config.balls == (ball_from_dict(BALL),)
    assert isinstance(config.balls[0], Ball)
    model = MujocoSimulator(config).model
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{BALL_PREFIX}0") > 0
