"""The sagittal forward model of chapter 4: four links, prismatic support leg (eq. 4.1-4.2).

Fixed base at the support ankle (no slip). Joint coordinates q = [q1 ankle, q2 prismatic support
leg, q3 support hip (torso relative to the support leg), q4 swing hip (swing leg relative to the
torso)]; task coordinates s = [θ_sp, l, ψ, θ_sw] = A q with the constant

    A = [[1, 0, 0, 0], [0, 1, 0, 0], [1, 0, 1, 0], [1, 0, 1, 1]],

    M(q) q̈ + h(q, q̇) = τ                                   (4.1)
    M*(s) s̈ + h*(s, ṡ) = τ,   M* = M A⁻¹ (= M A†), h* = h     (4.2)

Bodies: the support shank (fixed distance from the ankle), the support thigh (moves with the hip),
the torso (pelvis + hip motors + load, pitch ψ) and the swing leg (one link of constant length,
angle θ_sw of its virtual leg). The closed loop the thesis folds into the model (§4.1.1, §4.3.1):

- τ1 = 0: the foot is an unactuated point (line) contact;
- τ2 = k_l (l_ref − l) − d_l l̇ + m_up g cos θ_sp: the support leg holds its length;
- τ4 = k_s (θ_ref(t) − θ_sw) + d_s (θ̇_ref − θ̇_sw): the swing hip tracks a cubic to the target
  touch-down angle p (the step's placement), from the state at the start of the step, at rest at T;
- τ3 = −k_t ψ − d_t ψ̇ + τ4: the support hip keeps the torso upright and cancels the swing reaction.

Angles follow `forward_model_base` (θ > 0: hip towards +x of the ankle; ψ: pelvis pitch, REP-103).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.forward_model.base import (
    GRAVITY,
    build_rollouts,
    cubic_to_rest,
    planar_jacobian_terms,
    potential_and_kinetic,
    rotate,
    touchdown_rate,
    unit,
)

A = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [1.0, 0, 1.0, 0], [1.0, 0, 1.0, 1.0]])  # s = A q


@dataclass(frozen=True)
class SagittalModelConfig:
    """Four-link sagittal model; defaults: WALK-MAN lower body (+20 kg pelvis load), zero posture.

    Masses, CoMs and inertias lumped from `walkman_description` (lower_body): the torso is the
    pelvis with the load and both hip roll/yaw bodies (they pitch with the pelvis), a leg is the
    thigh (from the hip pitch joint) and the shank (knee, ankle, foot). Total 85.58 kg.
    """

    leg_length: float = 0.8995  # [m] hip pitch joint to sole, straight leg (the swing leg length)
    support_length: float = 0.866  # [m] l_ref of the support leg (standing posture hip height)
    torso_mass: float = 50.666  # [kg]
    torso_com: tuple[float, float] = (-0.0377, 0.4296)  # [m] (forward, up) of the hip, torso frame
    torso_inertia: float = 4.742  # [kg m^2] about its CoM, pitch axis
    thigh_mass: float = 5.095  # [kg]
    thigh_com: float = 0.1931  # [m] below the hip along the leg
    thigh_inertia: float = 0.0443  # [kg m^2]
    shank_mass: float = 12.360  # [kg] shank + ankle + foot
    shank_com: float = 0.2652  # [m] above the sole along the leg
    shank_inertia: float = 0.5964  # [kg m^2]
    leg_stiffness: float = 30000.0  # [N/m] support-leg length servo
    leg_damping: float = 2000.0  # [N s/m]
    leg_gravity_compensation: bool = True  # feed-forward m_up g cos θ on the prismatic joint
    torso_kp: float = 3000.0  # [N m/rad] support hip, torso upright
    torso_kd: float = 340.0  # [N m s/rad]
    swing_kp: float = 1300.0  # [N m/rad] swing hip
    swing_kd: float = 140.0  # [N m s/rad]
    step_time: float = 0.4  # [s] nominal step (thesis §4.3.1)
    dt: float = 0.01  # [s] integration step at the nominal step time (RK4)
    gravity: float = GRAVITY  # [m/s^2]

    def __post_init__(self) -> None:
        """Reject non-physical values."""
        positive = ("leg_length", "support_length", "torso_mass", "step_time", "dt", "gravity")
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise ConfigError(
                    f"SagittalModelConfig.{name} must be > 0, got {getattr(self, name)}"
                )
        non_negative = (
            "thigh_mass",
            "shank_mass",
            "torso_inertia",
            "thigh_inertia",
            "shank_inertia",
            "leg_stiffness",
            "leg_damping",
            "torso_kp",
            "torso_kd",
            "swing_kp",
            "swing_kd",
        )
        for name in non_negative:
            if getattr(self, name) < 0.0:
                raise ConfigError(
                    f"SagittalModelConfig.{name} must be >= 0, got {getattr(self, name)}"
                )
        if len(self.torso_com) != 2:
            raise ConfigError(f"torso_com must be (forward, up), got {self.torso_com}")
        if not all(0.0 <= c <= self.leg_length for c in (self.shank_com, self.thigh_com)):
            raise ConfigError(
                f"leg CoMs must lie on the leg [0, {self.leg_length}] m, got "
                f"shank {self.shank_com}, thigh {self.thigh_com}"
            )
        if self.dt > self.step_time:
            raise ConfigError(f"dt {self.dt} s must not exceed step_time {self.step_time} s")

    @property
    def n_steps(self) -> int:
        """RK4 substeps per step."""
        return max(1, round(self.step_time / self.dt))

    @property
    def total_mass(self) -> float:
        """[kg]."""
        return self.torso_mass + 2.0 * (self.thigh_mass + self.shank_mass)

    @property
    def swing_leg(self) -> tuple[float, float, float]:
        """The swing leg as one rigid link: (mass [kg], CoM below the hip [m], inertia [kg m^2])."""
        m_t, m_s = self.thigh_mass, self.shank_mass
        d_t, d_s = self.thigh_com, self.leg_length - self.shank_com
        mass = m_t + m_s
        if mass == 0.0:
            return 0.0, 0.5 * self.leg_length, 0.0
        com = (m_t * d_t + m_s * d_s) / mass
        inertia = (
            self.thigh_inertia
            + self.shank_inertia
            + m_t * (d_t - com) ** 2
            + m_s * (d_s - com) ** 2
        )
        return mass, com, inertia

    @classmethod
    def planar_biped(cls) -> SagittalModelConfig:
        """The planar biped of Table 4.1 (torso 19.8 kg, thigh 2.8, shin 2.5, sole 0.35, PD 500/20).

        Torso CoM at half its 0.4 m length above the hip; thigh and shin CoMs at half length; the
        sole lumped at the ankle (leg length 0.5 m); straight support leg (§4.2.2).
        """
        shin, sole, half = 2.5, 0.35, 0.125
        shank_mass = shin + sole
        shank_com = shin * half / shank_mass
        shank_inertia = 0.020 + 0.001 + shin * (half - shank_com) ** 2 + sole * shank_com**2
        return cls(
            leg_length=0.5,
            support_length=0.5,
            torso_mass=19.8,
            torso_com=(0.0, 0.2),
            torso_inertia=0.3,
            thigh_mass=2.8,
            thigh_com=half,
            thigh_inertia=0.02,
            shank_mass=shank_mass,
            shank_com=shank_com,
            shank_inertia=shank_inertia,
            leg_stiffness=11000.0,
            leg_damping=800.0,
            torso_kp=500.0,
            torso_kd=20.0,
            swing_kp=500.0,
            swing_kd=20.0,
        )


class SagittalModel:
    """Eq. (4.1)-(4.2) with its closed loop, as casadi Functions built once (see `PlanarModel`).

    State x = [s, ṡ] = [θ_sp, l, ψ, θ_sw, θ̇_sp, l̇, ψ̇, θ̇_sw] (8,); parameter p = the swing leg's
    target angle θ_sw(T) of this step [rad].

    Attributes:
        config: the model parameters.
        nx: 8.
        n_steps: RK4 substeps per step.
        dynamics: (x, τ, c) -> ẋ, τ the time in the step, c the swing reference cubic (4,).
        reference: (x0, p, T) -> c, the cubic from the swing state at the start to p at T.
        mass_matrix: x -> (M(q) (4, 4), M*(s) (4, 4)) of eq. (4.1)-(4.2).
        rollout, rollout_end, touchdown, placement, energy: see `PlanarModel`.
    """

    config: SagittalModelConfig
    nx: int
    n_steps: int
    dynamics: ca.Function
    reference: ca.Function
    mass_matrix: ca.Function
    rollout: ca.Function
    rollout_end: ca.Function
    touchdown: ca.Function
    placement: ca.Function
    energy: ca.Function

    def __init__(self, config: SagittalModelConfig | None = None) -> None:
        """Derive eq. (4.1)-(4.2) symbolically and compile the Functions (default: WALK-MAN)."""
        cfg = config or SagittalModelConfig()
        x, t, c = ca.SX.sym("x", 8), ca.SX.sym("t"), ca.SX.sym("c", 4)
        s, ds = x[:4], x[4:]
        M_s, h_s = planar_jacobian_terms(s, ds, self._bodies(cfg, s), cfg.gravity)
        A_inv = np.linalg.inv(A)
        # Eq. (4.1) in joint space (M = Aᵀ M_s A, h = Aᵀ h_s), eq. (4.2): M* = M A⁻¹, h* = h.
        M_q = ca.mtimes([A.T, M_s, A])
        M_star, h_star = ca.mtimes(M_q, A_inv), ca.mtimes(A.T, h_s)
        tau = self._joint_torques(cfg, x, t, c)
        dds = ca.solve(M_star, tau - h_star)
        dynamics = ca.Function(
            "sagittal_dynamics", [x, t, c], [ca.cse(ca.vertcat(ds, dds))], ["x", "t", "c"], ["dx"]
        )
        mass_matrix = ca.Function(
            "sagittal_mass_matrix", [x], [M_q, M_star], ["x"], ["M", "M_star"]
        )

        x0, p, T = ca.SX.sym("x0", 8), ca.SX.sym("p"), ca.SX.sym("T")
        cubic = cubic_to_rest(x0[3], x0[7], p, T)
        reference = ca.Function("sagittal_reference", [x0, p, T], [cubic], ["x0", "p", "T"], ["c"])
        rollout, rollout_end = build_rollouts("sagittal", dynamics, reference, cfg.n_steps)
        energy = ca.Function(
            "sagittal_energy",
            [x],
            [
                potential_and_kinetic(s, ds, self._bodies(cfg, s), cfg.gravity)
                + 0.5 * cfg.leg_stiffness * (cfg.support_length - s[1]) ** 2
            ],
            ["x"],
            ["E"],
        )
        self.config, self.nx, self.n_steps = cfg, 8, cfg.n_steps
        self.dynamics, self.reference = dynamics, reference
        self.mass_matrix, self.energy = mass_matrix, energy
        self.rollout, self.rollout_end = rollout, rollout_end
        self.touchdown, self.placement = self._switch_functions()

    @staticmethod
    def _bodies(cfg: SagittalModelConfig, s: ca.SX) -> list[tuple[float, ca.SX, float, int]]:
        theta, length, psi, theta_sw = s[0], s[1], s[2], s[3]
        hip = length * unit(theta)
        m_sw, c_sw, i_sw = cfg.swing_leg
        return [
            (cfg.shank_mass, cfg.shank_com * unit(theta), cfg.shank_inertia, 0),
            (cfg.thigh_mass, hip - cfg.thigh_com * unit(theta), cfg.thigh_inertia, 0),
            (cfg.torso_mass, hip + rotate(psi, cfg.torso_com), cfg.torso_inertia, 2),
            (m_sw, hip - c_sw * unit(theta_sw), i_sw, 3),
        ]

    @staticmethod
    def _joint_torques(cfg: SagittalModelConfig, x: ca.SX, t: ca.SX, c: ca.SX) -> ca.SX:
        theta, length, psi, theta_sw = x[0], x[1], x[2], x[3]
        dlength, dpsi, dtheta_sw = x[5], x[6], x[7]
        ref = c[0] + c[1] * t + c[2] * t**2 + c[3] * t**3
        dref = c[1] + 2.0 * c[2] * t + 3.0 * c[3] * t**2
        tau_swing = cfg.swing_kp * (ref - theta_sw) + cfg.swing_kd * (dref - dtheta_sw)
        tau_torso = -cfg.torso_kp * psi - cfg.torso_kd * dpsi + tau_swing
        force = cfg.leg_stiffness * (cfg.support_length - length) - cfg.leg_damping * dlength
        if cfg.leg_gravity_compensation:
            force += (cfg.total_mass - cfg.shank_mass) * cfg.gravity * ca.cos(theta)
        return ca.vertcat(0.0, force, tau_torso, tau_swing)

    @staticmethod
    def _switch_functions() -> tuple[ca.Function, ca.Function]:
        """Touch-down: legs swap, energy along the new leg is lost (4.7), its foot on the ground."""
        x, theta_plus, p = ca.SX.sym("x", 8), ca.SX.sym("theta_plus"), ca.SX.sym("p")
        theta, length, psi, _, dtheta, _, dpsi, _ = ca.vertsplit(x)
        z_hip = length * ca.cos(theta)
        length_plus = z_hip / ca.cos(theta_plus)  # flat ground: the new foot at the stance height
        dtheta_plus = touchdown_rate(theta, theta_plus, dtheta, length / length_plus)
        # The old support leg swings from where it is, at its rate; the next target: the same angle
        # again (steady gait), until the step after is planned.
        x_plus = ca.vertcat(theta_plus, length_plus, psi, theta, dtheta_plus, 0.0, dpsi, dtheta)
        touchdown = ca.Function(
            "sagittal_touchdown",
            [x, theta_plus, p],
            [x_plus, theta_plus],
            ["x", "theta_plus", "p"],
            ["x_plus", "p_plus"],
        )
        du = length * ca.sin(theta) - z_hip * ca.tan(theta_plus)
        placement = ca.Function(
            "sagittal_placement", [x, theta_plus, p], [du], ["x", "theta_plus", "p"], ["du"]
        )
        return touchdown, placement
