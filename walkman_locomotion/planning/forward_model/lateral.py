"""The lateral forward model of chapter 4: two links, support leg + lumped body (eq. 4.3-4.5).

Link 1 is the support leg at full length (straight knee, §4.1.2), link 2 one body lumping the upper
body and the swing leg, jointed at the support hip. With q = [q1 ankle, q2 hip] and

    [θ_sp, ψ]ᵀ = [[1, 0], [1, 1]] [q1, q2]ᵀ                                  (4.4)
    [[m11, m12], [m21, m22]] q̈ + [h1, h2]ᵀ = [τ1, τ2]ᵀ                       (4.3)

the first row with a perfectly tracked body posture ψ(t) eliminates the hip torque τ2:

    θ̈_sp = (τ1 − m12 ψ̈ − h1) / (m11 − m12)                                  (4.5)

(the angular momentum balance about the ankle). Here ψ ≡ 0 (upright, §4.2.2) and τ1 = 0 (the foot
is an unactuated line contact). The lumped body's CoM sits at (σ c_u, c_z) from the support hip,
c_u towards the robot's midline: σ = p = +1 when the midline is towards +u of the support hip
(u = y: right foot in support), -1 otherwise; the touch-down swaps it, and the next support leg
starts at the other hip, σ w_hip away.

Angles follow `forward_model_base` (θ > 0: hip towards +u = +y of the ankle).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.forward_model.base import (
    GRAVITY,
    build_rollouts,
    planar_jacobian_terms,
    potential_and_kinetic,
    rotate,
    touchdown_rate,
    unit,
)

A = np.array([[1.0, 0.0], [1.0, 1.0]])  # (4.4): s = A q


@dataclass(frozen=True)
class LateralModelConfig:
    """Two-link lateral model; defaults: WALK-MAN lower body (+20 kg pelvis load), zero posture.

    The leg is the thigh (from the hip pitch joint) + shank + foot; the body lumps the pelvis with
    the load, both hip roll/yaw bodies and the swing leg (`walkman_description` lower_body,
    85.58 kg in all).
    """

    leg_length: float = 0.8995  # [m] sole to hip pitch joint, straight leg
    leg_mass: float = 17.455  # [kg]
    leg_com: float = 0.3940  # [m] above the sole along the leg
    leg_inertia: float = 1.339  # [kg m^2] about its CoM, roll axis
    body_mass: float = 68.121  # [kg]
    body_com: tuple[float, float] = (0.2292, 0.1900)  # [m] (towards the midline, up) of the hip
    body_inertia: float = 18.354  # [kg m^2] (no effect while ψ is held constant)
    hip_width: float = 0.3621  # [m] between the hip pitch joints: the new leg's hip at touch-down
    step_time: float = 0.4  # [s] nominal step (thesis §4.3.3)
    dt: float = 0.002  # [s] integration step at the nominal step time (RK4)
    gravity: float = GRAVITY  # [m/s^2]

    def __post_init__(self) -> None:
        """Reject non-physical values."""
        for name in ("leg_length", "body_mass", "step_time", "dt", "gravity"):
            if not getattr(self, name) > 0.0:
                raise ConfigError(
                    f"LateralModelConfig.{name} must be > 0, got {getattr(self, name)}"
                )
        for name in ("leg_mass", "leg_inertia", "body_inertia", "hip_width"):
            if getattr(self, name) < 0.0:
                raise ConfigError(
                    f"LateralModelConfig.{name} must be >= 0, got {getattr(self, name)}"
                )
        if not 0.0 <= self.leg_com <= self.leg_length:
            raise ConfigError(
                f"leg_com must lie on the leg [0, {self.leg_length}] m, got {self.leg_com}"
            )
        if len(self.body_com) != 2:
            raise ConfigError(f"body_com must be (towards midline, up), got {self.body_com}")
        if self.dt > self.step_time:
            raise ConfigError(f"dt {self.dt} s must not exceed step_time {self.step_time} s")

    @property
    def n_steps(self) -> int:
        """RK4 substeps per step."""
        return max(1, round(self.step_time / self.dt))

    @property
    def total_mass(self) -> float:
        """[kg]."""
        return self.leg_mass + self.body_mass

    @classmethod
    def two_link(
        cls,
        leg_length: float = 1.0,
        body_mass: float = 60.0,
        step_time: float = 0.5,
        dt: float = 0.002,
    ) -> LateralModelConfig:
        """Fig. 4-2's model: massless 1 m link, 60 kg point body at the hip, g = 9.81."""
        return cls(
            leg_length=leg_length,
            leg_mass=0.0,
            leg_com=0.0,
            leg_inertia=0.0,
            body_mass=body_mass,
            body_com=(0.0, 0.0),
            body_inertia=0.0,
            hip_width=0.0,
            step_time=step_time,
            dt=dt,
        )


class LateralModel:
    """Eq. (4.3)-(4.5) as casadi Functions built once (see `PlanarModel`).

    State x = [θ_sp, θ̇_sp] (2,); parameter p = σ, the side of the midline (+1 / -1).

    Attributes:
        config: the model parameters.
        nx: 2.
        n_steps: RK4 substeps per step.
        dynamics: (x, τ, c) -> ẋ, eq. (4.5) (c = σ; no time dependence).
        reference: (x0, p, T) -> c = p.
        inertia_terms: (θ, θ̇, σ) -> (m11, m12, h1) of eq. (4.3) at ψ = ψ̇ = 0.
        rollout, rollout_end, touchdown, placement, energy: see `PlanarModel`.
    """

    config: LateralModelConfig
    nx: int
    n_steps: int
    dynamics: ca.Function
    reference: ca.Function
    inertia_terms: ca.Function
    rollout: ca.Function
    rollout_end: ca.Function
    touchdown: ca.Function
    placement: ca.Function
    energy: ca.Function

    def __init__(self, config: LateralModelConfig | None = None) -> None:
        """Derive eq. (4.3)-(4.5) symbolically and compile the Functions (default: WALK-MAN)."""
        cfg = config or LateralModelConfig()
        theta, dtheta, sigma = ca.SX.sym("theta"), ca.SX.sym("dtheta"), ca.SX.sym("sigma")
        s, ds = ca.SX.sym("s", 2), ca.SX.sym("ds", 2)
        bodies = self._bodies(cfg, s, sigma)
        M_s, h_s = planar_jacobian_terms(s, ds, bodies, cfg.gravity)
        M_q, h_q = ca.mtimes([A.T, M_s, A]), ca.mtimes(A.T, h_s)  # eq. (4.3) in joint space
        upright = ca.vertcat(theta, 0.0, dtheta, 0.0)  # ψ = ψ̇ = 0
        m11, m12, h1 = ca.vertsplit(
            ca.substitute(ca.vertcat(M_q[0, 0], M_q[0, 1], h_q[0]), ca.vertcat(s, ds), upright)
        )
        tau1, ddpsi = 0.0, 0.0
        ddtheta = (tau1 - m12 * ddpsi - h1) / (m11 - m12)  # eq. (4.5)
        inertia_terms = ca.Function(
            "lateral_inertia_terms",
            [theta, dtheta, sigma],
            [m11, m12, h1],
            ["theta", "dtheta", "sigma"],
            ["m11", "m12", "h1"],
        )
        x, t, c = ca.SX.sym("x", 2), ca.SX.sym("t"), ca.SX.sym("c")
        f = ca.Function("f", [theta, dtheta, sigma], [ddtheta])
        dx = ca.cse(ca.vertcat(x[1], f(x[0], x[1], c)))
        dynamics = ca.Function("lateral_dynamics", [x, t, c], [dx], ["x", "t", "c"], ["dx"])
        x0, p, T = ca.SX.sym("x0", 2), ca.SX.sym("p"), ca.SX.sym("T")
        reference = ca.Function("lateral_reference", [x0, p, T], [p], ["x0", "p", "T"], ["c"])
        rollout, rollout_end = build_rollouts("lateral", dynamics, reference, cfg.n_steps)
        e = potential_and_kinetic(s, ds, bodies, cfg.gravity)
        e_upright = ca.substitute(e, ca.vertcat(s, ds), ca.vertcat(x[0], 0.0, x[1], 0.0))
        energy = ca.Function("lateral_energy", [x, sigma], [e_upright], ["x", "sigma"], ["E"])
        self.config, self.nx, self.n_steps = cfg, 2, cfg.n_steps
        self.dynamics, self.reference = dynamics, reference
        self.inertia_terms, self.energy = inertia_terms, energy
        self.rollout, self.rollout_end = rollout, rollout_end
        self.touchdown, self.placement = self._switch_functions(cfg)

    @staticmethod
    def _bodies(
        cfg: LateralModelConfig, s: ca.SX, sigma: ca.SX
    ) -> list[tuple[float, ca.SX, float, int]]:
        theta, psi = s[0], s[1]
        hip = cfg.leg_length * unit(theta)
        offset = (sigma * cfg.body_com[0], cfg.body_com[1])
        return [
            (cfg.leg_mass, cfg.leg_com * unit(theta), cfg.leg_inertia, 0),
            (cfg.body_mass, hip + rotate(psi, offset), cfg.body_inertia, 1),
        ]

    @staticmethod
    def _switch_functions(cfg: LateralModelConfig) -> tuple[ca.Function, ca.Function]:
        """Touch-down (4.7) with legs of equal length; the lumped body changes side.

        The new support leg ends at the other hip, `hip_width` towards the midline (σ), which moves
        with the old one (ψ̇ = 0): its velocity normal to the new leg is kept, eq. (4.7).
        """
        x, theta_plus, p = ca.SX.sym("x", 2), ca.SX.sym("theta_plus"), ca.SX.sym("p")
        x_plus = ca.vertcat(theta_plus, touchdown_rate(x[0], theta_plus, x[1]))
        touchdown = ca.Function(
            "lateral_touchdown",
            [x, theta_plus, p],
            [x_plus, -p],
            ["x", "theta_plus", "p"],
            ["x_plus", "p_plus"],
        )
        length = cfg.leg_length
        u_hip = length * ca.sin(x[0]) + p * cfg.hip_width  # the new support leg's hip
        du = u_hip - length * ca.cos(x[0]) * ca.tan(theta_plus)
        placement = ca.Function(
            "lateral_placement", [x, theta_plus, p], [du], ["x", "theta_plus", "p"], ["du"]
        )
        return touchdown, placement
