"""What the chapter-4 forward models share: the planar conventions, eq. (4.6), (4.7), RK4 in casadi.

Each model lives in one vertical plane with a horizontal axis u (x for the sagittal plane, y for
the lateral one) and z up; the origin is the support ankle (the sole point under it), the base is
fixed there (no slip). A leg angle θ is the angle of the virtual leg (ankle -> hip line) from the
vertical, **positive when the hip is towards +u of the foot**: θ = atan2(u_h, z_h). The thesis
measures the opposite sign (θ_sp = arctan(-x_h/z_h), Fig. 4-1); this is its mirror image, chosen
so that walking forward is θ̇ > 0. The switch (4.7) is unchanged by the mirror (cos is even).

A model is a `PlanarModel`: casadi Functions built once at construction,

    dynamics(x, τ, c)      -> ẋ             τ: time since the start of the step
    reference(x0, p, T)    -> c             closed-loop reference, fixed at the start of a step
    rollout(x0, p, T)      -> X (nx, N+1)   states at t = 0, T/N, ..., T (RK4, N fixed)
    rollout_end(x0, p, T)  -> x_T (nx,)     (`build_step`: its substep k, for a compiled loop)
    touchdown(x, θ⁺, p)    -> (x0⁺ (nx,), p⁺)  state and parameter of the next step
    placement(x, θ⁺, p)    -> Δu  next foot relative to the current stance foot [m]

with x = [θ_sp, ..., θ̇_sp, ...] (angle first, its rate at index nx/2) and p one scalar model
parameter (the sagittal swing-leg target, the lateral body offset side).
"""

from __future__ import annotations

from typing import Protocol

import casadi as ca
import numpy as np

GRAVITY = 9.81  # [m/s^2]


class PlanarModel(Protocol):
    """A chapter-4 forward model (see the module docstring)."""

    nx: int
    n_steps: int
    dynamics: ca.Function
    reference: ca.Function
    rollout: ca.Function
    rollout_end: ca.Function
    touchdown: ca.Function
    placement: ca.Function
    energy: ca.Function


def hip_to_model(u_h: float, z_h: float, du_h: float, dz_h: float) -> tuple[float, float, float]:
    """Eq. (4.6): virtual support-leg angle and rate from the hip position and velocity.

    θ = atan2(u_h, z_h) and θ̇ = (u̇_h cos θ − ż_h sin θ) / ℓ with ℓ = |(u_h, z_h)|: the hip velocity
    component normal to the virtual leg, "without the movement along the virtual leg". The thesis
    writes -ẋ_h cos θ - ż_h sin θ (its mirrored θ, and a unit leg: dividing by ℓ makes it rad/s).

    Args:
        u_h: hip relative to the support ankle along u [m].
        z_h: hip height above the support ankle [m].
        du_h: hip velocity along u [m/s].
        dz_h: hip velocity along z [m/s].

    Returns:
        (θ [rad], θ̇ [rad/s], ℓ [m]).
    """
    theta = float(np.arctan2(u_h, z_h))
    length = float(np.hypot(u_h, z_h))
    rate = (du_h * np.cos(theta) - dz_h * np.sin(theta)) / length
    return theta, float(rate), length


def touchdown_rate(
    theta_minus: ca.SX | float,
    theta_plus: ca.SX | float,
    rate_minus: ca.SX | float,
    length_ratio: ca.SX | float = 1.0,
) -> ca.SX | float:
    """Eq. (4.7): the new support leg's rate after touch-down, θ̇⁺ = θ̇⁻ cos(θ⁺ − θ⁻).

    The hip velocity component along the new support leg is lost in the impact; the normal component
    is kept. With legs of different lengths the kept component gives θ̇⁺ = θ̇⁻ (ℓ⁻/ℓ⁺) cos(θ⁺ − θ⁻);
    `length_ratio` = ℓ⁻/ℓ⁺ (1 is the thesis' equation).

    Args:
        theta_minus: old support-leg angle at the end of the step [rad].
        theta_plus: new support-leg angle at touch-down [rad] (the foot placement).
        rate_minus: old support-leg rate [rad/s].
        length_ratio: ℓ⁻/ℓ⁺ [-].

    Returns:
        θ̇⁺ [rad/s] (casadi expression or float, like the arguments).
    """
    return rate_minus * length_ratio * ca.cos(theta_plus - theta_minus)  # ca.cos(float) is a float


def cubic_to_rest(x0: ca.SX, v0: ca.SX, x1: ca.SX, duration: ca.SX) -> ca.SX:
    """Coefficients (4,) of the cubic from (x0, v0) at τ = 0 to (x1, 0) at τ = duration."""
    c2 = (3.0 * (x1 - x0) - 2.0 * v0 * duration) / duration**2
    c3 = (-2.0 * (x1 - x0) + v0 * duration) / duration**3
    return ca.vertcat(x0, v0, c2, c3)


def _rk4(f: ca.Function, x: ca.SX, t: ca.SX, c: ca.SX, h: ca.SX) -> ca.SX:
    """One classical Runge-Kutta step of ẋ = f(x, t, c)."""
    k1 = f(x, t, c)
    k2 = f(x + h / 2 * k1, t + h / 2, c)
    k3 = f(x + h / 2 * k2, t + h / 2, c)
    k4 = f(x + h * k3, t + h, c)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def build_rollouts(
    name: str, dynamics: ca.Function, reference: ca.Function, n_steps: int
) -> tuple[ca.Function, ca.Function]:
    """RK4 over one step of duration T with a fixed number of substeps (h = T / n_steps).

    The whole rollout is one SX graph (the dynamics inlined), evaluated by casadi's virtual machine
    in one call: no Python per integration step.

    Args:
        name: Function name prefix.
        dynamics: ẋ = f(x, τ, c), τ the time since the start of the step.
        reference: c = reference(x0, p, T), coefficients fixed at the start of the step.
        n_steps: RK4 substeps per step (the thesis' step / integration period).

    Returns:
        (rollout(x0, p, T) -> (nx, n_steps + 1), rollout_end(x0, p, T) -> (nx,)).
    """
    nx = dynamics.size1_in(0)
    x0, p, T = ca.SX.sym("x0", nx), ca.SX.sym("p"), ca.SX.sym("T")
    c = reference(x0, p, T)
    h = T / n_steps
    x, states = x0, [x0]
    for k in range(n_steps):
        x = _rk4(dynamics, x, k * h, c, h)
        states.append(x)
    names = ["x0", "p", "T"]
    rollout = ca.Function(f"{name}_rollout", [x0, p, T], [ca.horzcat(*states)], names, ["X"])
    rollout_end = ca.Function(f"{name}_rollout_end", [x0, p, T], [x], names, ["x_end"])
    return rollout, rollout_end


def build_step(name: str, dynamics: ca.Function, n_steps: int) -> ca.Function:
    """Substep k of `build_rollouts`' RK4 as a Function of k, for a compiled loop (codegen.py).

    The same expressions as the rollout's substep k: h = T / n_steps, t = k h, so a loop over
    k = 0..n_steps-1 computes the rollout's states operation for operation.

    Args:
        name: Function name.
        dynamics: ẋ = f(x, τ, c).
        n_steps: RK4 substeps per step.

    Returns:
        step(x (nx,), k, c (nc,), T) -> x after substep k (nx,).
    """
    nx, nc = dynamics.size1_in(0), dynamics.size1_in(2)
    x, k, c, T = ca.SX.sym("x", nx), ca.SX.sym("k"), ca.SX.sym("c", nc), ca.SX.sym("T")
    h = T / n_steps
    x_next = _rk4(dynamics, x, k * h, c, h)
    return ca.Function(name, [x, k, c, T], [x_next], ["x", "k", "c", "T"], ["x_next"])


def build_interval(name: str, dynamics: ca.Function, n_substeps: int) -> ca.Function:
    """One shooting interval: (x, c, t0, H) -> x after `n_substeps` RK4 steps of H / n_substeps."""
    nx, nc = dynamics.size1_in(0), dynamics.size1_in(2)
    x0, c, t0, H = ca.SX.sym("x0", nx), ca.SX.sym("c", nc), ca.SX.sym("t0"), ca.SX.sym("H")
    h = H / n_substeps
    x = x0
    for k in range(n_substeps):
        x = _rk4(dynamics, x, t0 + k * h, c, h)
    return ca.Function(f"{name}_interval", [x0, c, t0, H], [x], ["x0", "c", "t0", "H"], ["x_end"])


def planar_jacobian_terms(
    s: ca.SX, ds: ca.SX, bodies: list[tuple[float, ca.SX, float, int]], gravity: float
) -> tuple[ca.SX, ca.SX]:
    """Mass matrix and bias of a planar chain in absolute coordinates s (Lagrange via Jacobians).

    M_s = Σ m Jᵀ J + I e_a e_aᵀ and h_s = Σ m Jᵀ (J̇ ṡ + g e_z) for bodies whose CoM p(s) and whose
    orientation is the coordinate s[a] (absolute angles: J̇_ω = 0).

    Args:
        s: coordinates (n,).
        ds: their rates (n,).
        bodies: (mass [kg], CoM (u, z) as an expression of s (2,), inertia about the CoM
            [kg m^2], index a of the body's angle in s).
        gravity: [m/s^2].

    Returns:
        (M_s (n, n), h_s (n,)): M_s s̈ + h_s = generalized forces in s.
    """
    n = s.shape[0]
    M, h = ca.SX.zeros(n, n), ca.SX.zeros(n, 1)
    for mass, p, inertia, a in bodies:
        J = ca.jacobian(p, s)
        bias = ca.jtimes(ca.mtimes(J, ds), s, ds)
        M += mass * ca.mtimes(J.T, J)
        h += mass * ca.mtimes(J.T, bias + ca.vertcat(0.0, gravity))
        M[a, a] += inertia
    return M, h


def potential_and_kinetic(
    s: ca.SX, ds: ca.SX, bodies: list[tuple[float, ca.SX, float, int]], gravity: float
) -> ca.SX:
    """Mechanical energy Σ ½ m |ṗ|² + ½ I ṡ_a² + m g z of the bodies of `planar_jacobian_terms`."""
    energy = ca.SX(0.0)
    for mass, p, inertia, a in bodies:
        v = ca.jtimes(p, s, ds)
        energy += 0.5 * mass * ca.dot(v, v) + 0.5 * inertia * ds[a] ** 2 + mass * gravity * p[1]
    return energy


def unit(angle: ca.SX) -> ca.SX:
    """(sin θ, cos θ): the unit vector of a leg at angle θ from the vertical, foot -> hip."""
    return ca.vertcat(ca.sin(angle), ca.cos(angle))


def rotate(angle: ca.SX, offset: tuple[ca.SX | float, ca.SX | float]) -> ca.SX:
    """A body-fixed (u, z) offset of a body pitched by `angle` (positive tips +z towards +u)."""
    du, dz = offset
    c, s = ca.cos(angle), ca.sin(angle)
    return ca.vertcat(du * c + dz * s, -du * s + dz * c)


def lipm_sagittal_rate(
    step_length: float, step_time: float, height: float, gravity: float = GRAVITY
) -> float:
    """Desired θ̇ at the end of a step of a periodic LIP gait with steps of `step_length`.

    Symmetric step from -s/2 to s/2 in T: ẋ_end = (s/2) ω coth(ωT/2), ω = √(g/h); θ̇ = ẋ cos θ / ℓ at
    the end-of-step angle θ = atan(s / 2h), ℓ = √(h² + s²/4). A seed for θ̇_des of Algorithm 1,
    whose nonlinear model then finds the placement.
    """
    if step_length == 0.0:
        return 0.0
    omega = np.sqrt(gravity / height)
    velocity = 0.5 * step_length * omega / np.tanh(0.5 * omega * step_time)
    theta = np.arctan2(0.5 * step_length, height)
    return float(velocity * np.cos(theta) / np.hypot(height, 0.5 * step_length))


def lipm_lateral_rate(
    step_width: float, step_time: float, height: float, gravity: float = GRAVITY
) -> float:
    """Desired θ̇ at the end of a lateral step of a periodic LIP gait, feet `step_width` apart.

    The body leaves the feet midpoint towards the stance foot, turns and is back at the midpoint at
    T: v = (w/2) ω tanh(ωT/2), moving towards the next foot; signed like `step_width` (u of the next
    stance foot minus u of this one), θ̇ = v / h.
    """
    omega = np.sqrt(gravity / height)
    return float(0.5 * step_width * omega * np.tanh(0.5 * omega * step_time) / height)
