"""The MJCF robot stands: dropped on a floor in the standing configuration, posture held by PD."""

import mujoco
import numpy as np
import pytest

import walkman_description as wd

KP, KD = 8000.0, 80.0  # [N m/rad], [N m s/rad] stiff leg PD
DURATION = 1.0  # [s]
G = 9.81  # [m/s^2]


def pd_gains(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """Stiff PD gains that the explicit (ctrl) loop at dt can integrate.

    The legs get KP, KD: with a foot on the ground their effective inertia is the body's, and
    KD * dt / I < 2 still holds for a free ankle (I >= 0.046 kg m^2). Arm, neck and waist gains are
    capped at (0.3 / dt)^2 I and 0.2 I / dt with I = 1 / (M^-1)_ii, the joint's effective inertia
    with the rest of the floating robot free: a light wrist would otherwise make the loop unstable.
    """
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    inertia = 1.0 / np.diag(np.linalg.inv(M))[6:]
    dt = model.opt.timestep
    kp, kd = np.minimum(KP, (0.3 / dt) ** 2 * inertia), np.minimum(KD, 0.2 * inertia / dt)
    kp[:12], kd[:12] = KP, KD  # the legs come first in joint order
    return kp, kd


def foot_contacts(model: mujoco.MjModel, data: mujoco.MjData) -> dict[str, list[float]]:
    """Normal forces [N] of the floor contacts, per foot body."""
    forces: dict[str, list[float]] = {"LFoot": [], "RFoot": []}
    floor = model.geom(wd.FLOOR).id
    wrench = np.zeros(6)
    for i in range(data.ncon):
        geoms = set(data.contact.geom[i])
        assert floor in geoms, "only the feet may touch, and only the floor"
        (foot_geom,) = geoms - {floor}
        mujoco.mj_contactForce(model, data, i, wrench)
        forces[model.body(model.geom_bodyid[foot_geom]).name].append(wrench[0])
    return forces


@pytest.mark.parametrize("foot_size", [wd.DEFAULT_FOOT_SIZE, wd.NARROW_FOOT_SIZE])
@pytest.mark.parametrize("variant", wd.VARIANTS)
def test_robot_stands_on_the_floor(variant: str, foot_size: tuple[float, float]) -> None:
    model = wd.load_mujoco(variant, foot_size, floor=True)
    data = mujoco.MjData(model)
    q, height = wd.standing_configuration(variant, foot_size)
    q_ref = q[7:].copy()
    data.qpos[:3] = q[:3] + [0.0, 0.0, 0.001]  # dropped from 1 mm
    data.qpos[3:7] = [1.0, 0.0, 0.0, 0.0]  # upright (wxyz)
    data.qpos[7:] = q_ref
    mujoco.mj_forward(model, data)
    kp, kd = pd_gains(model, data)
    weight = mujoco.mj_getTotalmass(model) * G
    for step in range(round(DURATION / model.opt.timestep)):
        data.ctrl[:] = kp * (q_ref - data.qpos[7:]) - kd * data.qvel[6:]
        mujoco.mj_step(model, data)
        if step >= 50:  # landed: both feet keep touching the floor
            assert all(foot_contacts(model, data).values()), f"a foot left the floor at step {step}"
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))

    # No sinking, no drift, no explosion: base within a few mm / 2 cm / 2 degrees of the start.
    assert data.qpos[2] == pytest.approx(height, abs=0.004)
    assert np.linalg.norm(data.qpos[:2]) < 0.02
    tilt = 2.0 * np.arccos(min(1.0, abs(data.qpos[3])))
    assert tilt < 0.035
    assert np.abs(data.qvel).max() < 0.2
    for sole in ("l_sole", "r_sole"):
        assert abs(data.site(sole).xpos[2]) < 0.002
    # The floor carries the robot, shared by both feet.
    forces = foot_contacts(model, data)
    assert sum(map(sum, forces.values())) == pytest.approx(weight, rel=0.03)
    assert all(sum(f) > 0.3 * weight for f in forces.values())
    if variant == "lower_body":
        assert all(len(f) == 4 for f in forces.values())  # box flat on the plane: 4 corners

    # The IMU at rest: specific force ~ +g up, no rotation rate, level.
    accel = data.sensor(wd.IMU_SENSORS["accelerometer"]).data
    np.testing.assert_allclose(accel, [0.0, 0.0, G], atol=0.5)
    assert np.abs(data.sensor(wd.IMU_SENSORS["gyro"]).data).max() < 0.1
    quat_wxyz = data.sensor(wd.IMU_SENSORS["framequat"]).data
    assert abs(quat_wxyz[0]) > np.cos(0.02)
