"""Chapter 4 forward models: dynamics (4.1-4.5), maps (4.6, 4.7), WALK-MAN presets."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.forward_model.sagittal import A
from walkman_locomotion.planning.forward_model.touchdown_correction import (
    LateralModel,
    LateralModelConfig,
    SagittalModel,
    SagittalModelConfig,
    hip_to_model,
    touchdown_rate,
)


@pytest.fixture(scope="module")
def sagittal() -> SagittalModel:
    return SagittalModel()


@pytest.fixture(scope="module")
def two_link() -> LateralModel:
    return LateralModel(LateralModelConfig.two_link())


@pytest.fixture(scope="module")
def lateral() -> LateralModel:
    return LateralModel()


def _r2(x: np.ndarray, y: np.ndarray) -> float:
    design = np.column_stack([x, np.ones_like(x)])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    return float(1.0 - np.sum((design @ coef - y) ** 2) / np.sum((y - y.mean()) ** 2))


# --- Fig. 4-2 -----------------------------------------------------------------------------------


@pytest.mark.parametrize("rate0", [-1.0, -0.5, 0.0, 0.5, 1.0])
def test_fig_4_2_end_velocity_is_almost_linear_in_the_initial_angle(
    two_link: LateralModel, rate0: float
) -> None:
    # Link 1 m, body 60 kg, g 9.81, 0.5 s: θ̇_end(θ_ini) for one initial rate.
    thetas = np.linspace(-0.3, 0.3, 13)
    ends = np.array([float(two_link.rollout_end([th, rate0], 0.0, 0.5)[1]) for th in thetas])
    assert _r2(thetas, ends) > 0.99
    assert np.all(np.diff(ends) > 0.0)  # monotonic: what Algorithm 1's search relies on


# --- integration and energy ---------------------------------------------------------------------


def test_passive_inverted_pendulum_conserves_energy(two_link: LateralModel) -> None:
    X = np.array(two_link.rollout([0.1, 0.3], 0.0, 0.4))
    E = np.array([float(two_link.energy(X[:, k], 0.0)) for k in range(X.shape[1])])
    assert np.ptp(E) / abs(E[0]) < 1e-9
    # and it is the pendulum ½ m L² θ̇² + m g L cos θ, falling away from the top
    th, rate = X[0, -1], X[1, -1]
    assert E[-1] == pytest.approx(0.5 * 60 * rate**2 + 60 * 9.81 * np.cos(th), rel=1e-12)
    assert th > 0.1 and rate > 0.3


def test_passive_four_link_model_conserves_energy() -> None:
    # Torques off, the prismatic leg a pure spring: eq. (4.1)-(4.2) conserve energy (RK4, 10 ms).
    cfg = dataclasses.replace(
        SagittalModelConfig(),
        torso_kp=0.0,
        torso_kd=0.0,
        swing_kp=0.0,
        swing_kd=0.0,
        leg_damping=0.0,
        leg_gravity_compensation=False,
    )
    model = SagittalModel(cfg)
    X = np.array(model.rollout([-0.15, 0.84, 0.05, 0.2, 0.9, 0.1, -0.2, -1.0], 0.0, 0.4))
    E = np.array([float(model.energy(X[:, k])) for k in range(X.shape[1])])
    assert np.ptp(E) / abs(E[0]) < 1e-6
    assert np.ptp(X[1]) > 1e-3  # the leg spring did move


def test_rk4_at_the_thesis_step_matches_a_fine_step() -> None:
    coarse = SagittalModel(SagittalModelConfig.planar_biped())
    fine = SagittalModel(dataclasses.replace(SagittalModelConfig.planar_biped(), dt=0.001))
    x0 = np.array([-0.2, 0.48, 0.0, 0.2, 1.6, 0.0, 0.0, -2.0])
    np.testing.assert_allclose(
        np.array(coarse.rollout_end(x0, -0.2, 0.4)).ravel(),
        np.array(fine.rollout_end(x0, -0.2, 0.4)).ravel(),
        atol=1e-3,
    )


def test_mass_matrices_of_eq_4_1_and_4_2(sagittal: SagittalModel) -> None:
    x = np.array([0.1, 0.85, -0.05, -0.2, 0.5, 0.0, 0.1, 1.0])
    M, M_star = (np.array(m) for m in sagittal.mass_matrix(x))
    np.testing.assert_allclose(M, M.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(M) > 0.0)
    np.testing.assert_allclose(M_star, M @ np.linalg.pinv(A), atol=1e-10)  # M* = M A†


def test_upright_closed_loop_holds_the_torso_and_the_leg(sagittal: SagittalModel) -> None:
    x0 = np.array([-0.17, 0.866, 0.0, 0.17, 0.95, 0.0, 0.0, -0.5])
    X = np.array(sagittal.rollout(x0, -0.17, 0.4))
    assert np.max(np.abs(X[2])) < 0.05  # ψ stays upright
    assert np.max(np.abs(X[1] - 0.866)) < 0.02  # leg length servo
    assert X[3, -1] == pytest.approx(-0.17, abs=0.03)  # the swing leg reached its target
    assert X[0, -1] > 0.0  # passed over the stance foot


# --- eq. (4.5) against the angular momentum about the ankle -------------------------------------


def test_eq_4_5_is_the_angular_momentum_balance_about_the_ankle(lateral: LateralModel) -> None:
    cfg = lateral.config
    L, (c_u, c_z), m_b = cfg.leg_length, cfg.body_com, cfg.body_mass
    m_l, r_l, I_l, g = cfg.leg_mass, cfg.leg_com, cfg.leg_inertia, cfg.gravity
    for theta, rate, sigma in [(0.1, 0.3, 1.0), (-0.2, -0.8, -1.0), (0.05, 1.2, -1.0)]:
        cu = sigma * c_u
        s, c = np.sin(theta), np.cos(theta)
        # d/dt H_ankle = Σ gravity moments, body translating (ψ ≡ 0): θ̈ from the closed form
        num = m_b * (g * (L * s + cu) - rate**2 * L * (cu * c - c_z * s)) + m_l * g * r_l * s
        den = m_b * (L**2 + L * cu * s + L * c_z * c) + m_l * r_l**2 + I_l
        ddtheta = float(lateral.dynamics([theta, rate], 0.0, sigma)[1])
        assert ddtheta == pytest.approx(num / den, rel=1e-10)
        m11, m12, h1 = (float(v) for v in lateral.inertia_terms(theta, rate, sigma))
        assert ddtheta == pytest.approx(-h1 / (m11 - m12), rel=1e-12)


# --- maps (4.6), (4.7) --------------------------------------------------------------------------


def test_hip_to_model_inverts_the_leg_kinematics() -> None:
    cases = [(0.2, -0.7, 0.85, 0.1), (-0.3, 1.1, 1.0, 0.0), (0.0, 0.4, 0.5, -0.2)]
    for theta, rate, length, dlength in cases:
        u, z = length * np.sin(theta), length * np.cos(theta)
        du = dlength * np.sin(theta) + length * np.cos(theta) * rate
        dz = dlength * np.cos(theta) - length * np.sin(theta) * rate
        th, r, ell = hip_to_model(u, z, du, dz)
        assert (th, r, ell) == pytest.approx((theta, rate, length), abs=1e-12)


def test_touchdown_rate_keeps_the_hip_velocity_normal_to_the_new_leg() -> None:
    theta_minus, theta_plus, rate = 0.25, -0.2, 1.3
    assert touchdown_rate(theta_minus, theta_plus, rate) == pytest.approx(rate * np.cos(-0.45))
    # mirror image: same magnitude
    assert touchdown_rate(-theta_minus, -theta_plus, -rate) == pytest.approx(-rate * np.cos(0.45))
    # geometric check: hip velocity l θ̇ ⊥ old leg, projected on the normal of the new leg
    v = rate * np.array([np.cos(theta_minus), -np.sin(theta_minus)])
    normal_new = np.array([np.cos(theta_plus), -np.sin(theta_plus)])
    assert touchdown_rate(theta_minus, theta_plus, rate) == pytest.approx(v @ normal_new)


def test_sagittal_touchdown_swaps_legs_on_flat_ground(sagittal: SagittalModel) -> None:
    x_end = np.array([0.18, 0.85, 0.02, -0.15, 1.1, 0.05, 0.1, 0.0])
    theta_plus = -0.22
    x_plus, p_plus = (np.array(v).ravel() for v in sagittal.touchdown(x_end, theta_plus, -0.15))
    z_hip = 0.85 * np.cos(0.18)
    assert x_plus[0] == theta_plus and float(p_plus[0]) == theta_plus
    assert x_plus[1] * np.cos(theta_plus) == pytest.approx(z_hip)  # the new foot on the ground
    assert x_plus[3] == pytest.approx(0.18) and x_plus[7] == pytest.approx(1.1)  # old leg swings
    assert x_plus[5] == 0.0  # energy along the new leg lost
    assert x_plus[4] == pytest.approx(1.1 * 0.85 / x_plus[1] * np.cos(theta_plus - 0.18))
    du = float(sagittal.placement(x_end, theta_plus, 0.0))
    assert du == pytest.approx(0.85 * np.sin(0.18) + z_hip * np.tan(0.22))  # ahead of the hip


def test_lateral_touchdown_swaps_the_body_side(lateral: LateralModel) -> None:
    x_plus, p_plus = (np.array(v).ravel() for v in lateral.touchdown([-0.05, -0.4], 0.1, -1.0))
    assert float(p_plus[0]) == 1.0
    assert x_plus[1] == pytest.approx(-0.4 * np.cos(0.15))
    # right foot under the other hip, hip_width towards the midline (-y from the left hip)
    du = float(lateral.placement([0.0, 0.0], 0.0, -1.0))
    assert du == pytest.approx(-lateral.config.hip_width)


# --- configs ------------------------------------------------------------------------------------


def test_configs_reject_non_physical_values() -> None:
    with pytest.raises(ConfigError, match="leg_length"):
        SagittalModelConfig(leg_length=0.0)
    with pytest.raises(ConfigError, match="dt"):
        SagittalModelConfig(dt=1.0)
    with pytest.raises(ConfigError, match="leg_com"):
        LateralModelConfig(leg_com=2.0)
    with pytest.raises(ConfigError, match="hip_width"):
        LateralModelConfig(hip_width=-0.1)


def test_table_4_1_preset() -> None:
    cfg = SagittalModelConfig.planar_biped()
    assert cfg.total_mass == pytest.approx(19.8 + 2 * (2.8 + 2.5 + 0.35))
    assert (cfg.torso_kp, cfg.torso_kd, cfg.swing_kp, cfg.swing_kd) == (500.0, 20.0, 500.0, 20.0)
    assert cfg.n_steps == 40  # 0.4 s at 0.01 s


def _walkman_lumps() -> dict[str, tuple[float, ...]]:
    """The WALK-MAN defaults recomputed from walkman_description (zero posture)."""
    import pinocchio as pin

    import walkman_description as wd

    model = wd.load_pinocchio("lower_body")
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    pin.updateFramePlacements(model, data)

    def lump(joints: list[str], axis: int) -> tuple[float, np.ndarray, float]:
        bodies = []
        for name in joints:
            j = 1 if name == "root_joint" else model.getJointId(name)
            inertia, placement = model.inertias[j], data.oMi[j]
            R = placement.rotation
            bodies.append((inertia.mass, placement.act(inertia.lever), R @ inertia.inertia @ R.T))
        mass = sum(b[0] for b in bodies)
        com = sum(b[0] * b[1] for b in bodies) / mass
        others = [i for i in range(3) if i != axis]
        inertia = sum(
            b[2][axis, axis] + b[0] * sum((b[1][i] - com[i]) ** 2 for i in others) for b in bodies
        )
        return mass, com, inertia

    hip = data.oMi[model.getJointId("RHipSag")].translation
    sole = data.oMf[model.getFrameId("r_sole")].translation
    pelvis = ["root_joint", "LHipLat", "LHipYaw", "RHipLat", "RHipYaw"]
    torso = lump(pelvis, 1)
    thigh = lump(["RHipSag"], 1)
    shank = lump(["RKneeSag", "RAnkSag", "RAnkLat"], 1)
    leg = lump(["RHipSag", "RKneeSag", "RAnkSag", "RAnkLat"], 0)
    body = lump(pelvis + ["LHipSag", "LKneeSag", "LAnkSag", "LAnkLat"], 0)
    left_hip = data.oMi[model.getJointId("LHipSag")].translation
    return {
        "total": (sum(i.mass for i in model.inertias),),
        "leg_length": (hip[2] - sole[2],),
        "torso": (torso[0], torso[1][0] - hip[0], torso[1][2] - hip[2], torso[2]),
        "thigh": (thigh[0], hip[2] - thigh[1][2], thigh[2]),
        "shank": (shank[0], shank[1][2] - sole[2], shank[2]),
        "leg": (leg[0], leg[1][2] - sole[2], leg[2]),
        "body": (body[0], body[1][1] - hip[1], body[1][2] - hip[2]),
        "hip_width": (left_hip[1] - hip[1],),
    }


def test_walkman_defaults_match_walkman_description() -> None:
    lumps = _walkman_lumps()
    sag, lat = SagittalModelConfig(), LateralModelConfig()
    close = dict(rel=2e-3, abs=2e-4)
    assert sag.total_mass == pytest.approx(lumps["total"][0], **close)
    assert lat.total_mass == pytest.approx(lumps["total"][0], **close)
    assert (sag.leg_length, lat.leg_length) == pytest.approx(lumps["leg_length"] * 2, **close)
    torso = (sag.torso_mass, *sag.torso_com, sag.torso_inertia)
    assert torso == pytest.approx(lumps["torso"], **close)
    thigh = (sag.thigh_mass, sag.thigh_com, sag.thigh_inertia)
    assert thigh == pytest.approx(lumps["thigh"], **close)
    shank = (sag.shank_mass, sag.shank_com, sag.shank_inertia)
    assert shank == pytest.approx(lumps["shank"], **close)
    assert (lat.leg_mass, lat.leg_com, lat.leg_inertia) == pytest.approx(lumps["leg"], **close)
    assert (lat.body_mass, *lat.body_com) == pytest.approx(lumps["body"], **close)
    assert lat.hip_width == pytest.approx(lumps["hip_width"][0], **close)
