"""LIPM versus IPM walking patterns (thesis §5.2.2, Fig. 5-3/5-4) and straight-leg ZMP (§5.3.3).

Lateral plane, symmetric walking, step time T. The CoM starts on the middle plane between the
feet, r_ft (half the feet distance) from the support foot, moves towards it, stops at T/2 and
leaves through the middle plane with the opposite velocity at T (Eq. (5.4)):

    r_com = r_ft - |f(h0, r_ft, ydot0, T/2)|   s.t.   f'(h0, r_ft, ydot0, T) = -ydot0      (5.4)

- LIPM: y'' = (g/h) y with h = h0; then f(T/2) = r_ft / cosh(T / (2 T_c)), T_c = sqrt(h/g).
- IPM (rigid body rotating about the support foot): phi'' = (g/r) sin(phi), r = sqrt(h0^2 + r_ft^2)
  constant; y = r sin(phi). The turning angle phi_m with t(phi_m -> phi_0) = T/2 follows from
  energy conservation, phidot^2 = 2 g/r (cos phi_m - cos phi), and a quadrature. The CoM impact
  velocity (Fig. 5-4) is the vertical CoM velocity on the middle plane, r phidot_0 sin(phi_0).

Straight legs (§5.3.3): a LIPM plan of height h (5.20)-(5.21) executed on the arc
C_z = sqrt(r^2 - C^2) of a stretched leg (5.22) moves the ZMP by Delta P of Eq. (5.24).
"""

from __future__ import annotations

import numpy as np

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.lipm.model import GRAVITY

_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(64)


def _positive(**values: float) -> None:
    for name, value in values.items():
        if not (np.isfinite(value) and value > 0.0):
            raise ConfigError(f"{name} = {value}, expected a finite number > 0")


# -- Fig. 5-3 / 5-4: CoM displacement and impact velocity --------------------------------------


def lipm_displacement(r_ft: float, h0: float, T: float = 1.0, g: float = GRAVITY) -> float:  # noqa: N803
    """r_com of Eq. (5.4) for the LIPM [m]: r_ft (1 - 1 / cosh(T / (2 T_c))).

    Args:
        r_ft: half the feet distance [m].
        h0: CoM height [m] (constant).
        T: step time [s].
        g: gravity [m/s^2].
    """
    _positive(r_ft=r_ft, h0=h0, T=T)
    return float(r_ft * (1.0 - 1.0 / np.cosh(0.5 * T / np.sqrt(h0 / g))))


def ipm_stop_time(phi_m: float, phi_0: float, r: float, g: float = GRAVITY) -> float:
    """Time [s] the IPM takes from its turning angle phi_m (at rest) to phi_0 > phi_m [rad].

    t = int_{phi_m}^{phi_0} dphi / sqrt(2 g/r (cos phi_m - cos phi)); with phi = phi_m + u^2 the
    integrand is smooth for phi_m > 0 (Gauss-Legendre, 64 nodes).
    """
    u_max = np.sqrt(phi_0 - phi_m)
    u = 0.5 * u_max * (_NODES + 1.0)
    gap = np.cos(phi_m) - np.cos(phi_m + u * u)
    return float(0.5 * u_max * np.sum(_WEIGHTS * 2.0 * u / np.sqrt(2.0 * g / r * gap)))


def ipm_symmetric_gait(
    r_ft: float,
    h0: float,
    T: float = 1.0,
    g: float = GRAVITY,  # noqa: N803
) -> tuple[float, float]:
    """The symmetric IPM step of Eq. (5.4): (turning angle phi_m [rad], speed phidot_0 [rad/s]).

    Bisection on phi_m in (0, phi_0) for ipm_stop_time = T/2 (monotone decreasing in phi_m).
    """
    _positive(r_ft=r_ft, h0=h0, T=T)
    r, phi_0 = np.hypot(h0, r_ft), np.arctan2(r_ft, h0)
    lo, hi = 0.0, phi_0  # t(lo) = inf > T/2 > t(hi) = 0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if ipm_stop_time(mid, phi_0, r, g) > 0.5 * T:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-15:
            break
    phi_m = 0.5 * (lo + hi)
    return phi_m, float(np.sqrt(2.0 * g / r * (np.cos(phi_m) - np.cos(phi_0))))


def ipm_displacement(r_ft: float, h0: float, T: float = 1.0, g: float = GRAVITY) -> float:  # noqa: N803
    """r_com of Eq. (5.4) for the IPM [m]: r_ft - r sin(phi_m), r = sqrt(h0^2 + r_ft^2)."""
    phi_m, _ = ipm_symmetric_gait(r_ft, h0, T, g)
    return float(r_ft - np.hypot(h0, r_ft) * np.sin(phi_m))


def ipm_impact_velocity(r_ft: float, h0: float, T: float = 1.0, g: float = GRAVITY) -> float:  # noqa: N803
    """CoM impact velocity of Fig. 5-4 [m/s]: vertical CoM speed on the middle plane."""
    _, phidot_0 = ipm_symmetric_gait(r_ft, h0, T, g)
    return float(phidot_0 * r_ft)  # r phidot sin(phi_0), r sin(phi_0) = r_ft


def displacement_maps(
    feet_distances: np.ndarray,
    heights: np.ndarray,
    T: float = 1.0,  # noqa: N803
) -> dict[str, np.ndarray]:
    """The grids of Fig. 5-3 and 5-4.

    Args:
        feet_distances: feet distances 2 r_ft [m], (n_d,) (thesis: 0.02 to 1.0 m).
        heights: initial CoM heights h0 [m], (n_h,) (thesis: 0.6 to 1.0 m).
        T: step time [s] (thesis: 1 s).

    Returns:
        'lipm', 'ipm': CoM displacement r_com [m], (n_h, n_d); 'impact': IPM CoM impact
        velocity [m/s], (n_h, n_d) (the LIPM's is 0: constant height).
    """
    shape = (len(heights), len(feet_distances))
    lipm, ipm, impact = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    for i, h0 in enumerate(heights):
        for j, d in enumerate(feet_distances):
            r_ft = 0.5 * float(d)
            phi_m, phidot_0 = ipm_symmetric_gait(r_ft, float(h0), T)
            lipm[i, j] = lipm_displacement(r_ft, float(h0), T)
            ipm[i, j] = r_ft - np.hypot(h0, r_ft) * np.sin(phi_m)
            impact[i, j] = phidot_0 * r_ft
    return {"lipm": lipm, "ipm": ipm, "impact": impact}


# -- §5.3.3: ZMP deviation of straight-leg walking ----------------------------------------------


def lipm_trajectory(
    c0: float, v0: float, h: float, t: np.ndarray, g: float = GRAVITY
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """C, Cdot, Cddot of Eq. (5.21) (ZMP at the foot centre, P = 0) at times t [s], (n,) each."""
    _positive(h=h)
    omega = np.sqrt(g / h)  # 1 / T_c
    ch, sh = (
        np.cosh(omega * np.asarray(t, dtype=float)),
        np.sinh(omega * np.asarray(t, dtype=float)),
    )
    c = c0 * ch + v0 / omega * sh
    return c, c0 * omega * sh + v0 * ch, omega**2 * c


def zmp_deviation(
    c: np.ndarray, v: np.ndarray, a: np.ndarray, r: float, g: float = GRAVITY
) -> np.ndarray:
    """Delta P of Eq. (5.24): the ZMP of the LIPM motion (c, v, a) carried on the arc of radius r.

    Args:
        c: horizontal CoM position relative to the foot centre [m], (n,), |c| < r.
        v: horizontal CoM velocity [m/s], (n,).
        a: horizontal CoM acceleration [m/s^2], (n,).
        r: CoM's maximum reachable length (stretched leg) [m].
        g: gravity [m/s^2].

    Returns:
        Delta P [m], (n,) (the planned ZMP is 0).
    """
    c, v, a = (np.asarray(x, dtype=float) for x in (c, v, a))
    z = np.sqrt(r * r - c * c)  # (5.22)
    result: np.ndarray = c - z**4 * a / ((g * z - c * a - v * v) * z * z - (c * v) ** 2)
    return result


def symmetric_duration(c0: float, v0: float, h: float, g: float = GRAVITY) -> float:
    """Duration [s] of the LIPM single support from (c0, v0) to its mirror state.

    Moving towards the foot (c0 v0 < 0): with positive orbital energy v0^2 - (g/h) c0^2 the CoM
    passes over the foot (mirror c = -c0), otherwise it turns back (mirror c = c0, v = -v0).
    Either way the motion is symmetric about the crossing or the turning instant t_s; returns 2 t_s.

    Raises:
        ConfigError: the CoM is not moving towards the foot.
    """
    _positive(h=h)
    if not c0 * v0 < 0.0:
        raise ConfigError(f"c0 = {c0} m, v0 = {v0} m/s: expected the CoM moving towards the foot")
    Tc = np.sqrt(h / g)  # noqa: N806
    ratio = -c0 / (Tc * v0) if v0 * v0 * Tc * Tc > c0 * c0 else -Tc * v0 / c0  # tanh(t_s / Tc)
    return float(2.0 * Tc * np.arctanh(ratio))


def straight_leg_deviation(
    c0: float, v0: float, h: float = 1.0, r: float = 1.0, n: int = 1001
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """§5.3.3 analysis (Fig. 5-9/5-10): the LIPM plan of height h walked with stretched legs r.

    Args:
        c0: initial CoM position relative to the support foot [m] (thesis: sagittal -0.3 m,
            lateral -0.16 m).
        v0: initial CoM velocity [m/s] (thesis: sagittal 0.98 m/s, lateral 0.48 m/s).
        h: LIPM height of the plan [m] (thesis: 1 m).
        r: reachable CoM length, the stretched leg [m] (thesis: 1 m).
        n: samples over the symmetric single support (`symmetric_duration`).

    Returns:
        t [s], C [m], Delta P [m], (n,) each.
    """
    t = np.linspace(0.0, symmetric_duration(c0, v0, h), n)
    c, v, a = lipm_trajectory(c0, v0, h, t)
    return t, c, zmp_deviation(c, v, a, r)


__all__ = [
    "displacement_maps",
    "ipm_displacement",
    "ipm_impact_velocity",
    "ipm_stop_time",
    "ipm_symmetric_gait",
    "lipm_displacement",
    "lipm_trajectory",
    "straight_leg_deviation",
    "symmetric_duration",
    "zmp_deviation",
]
