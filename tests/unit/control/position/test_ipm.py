"""LIPM vs IPM walking patterns (thesis Fig. 5-3/5-4) and the straight-leg ZMP analysis (§5.3.3).

The fast paths (closed form, quadrature, Eq. (5.24)) are checked against slow references written
here independently: RK4 integration of the pendulum ODEs with secant shooting on the symmetric-gait
condition of Eq. (5.4), and the ZMP definition (5.23) with the arc's vertical acceleration taken by
finite differences.

Tolerances on the thesis' numbers: it states "less than 1 cm" (lateral) — asserted as stated — and
"around 6 cm" (sagittal), read from a plot whose grid is 1-2 cm; we accept 6 +- 0.5 cm (we get
6.09 cm). Fig. 5-3/5-4 are plots without numbers: their stated trends are asserted on the full grid
(feet distance 0.02-1.0 m x CoM height 0.6-1.0 m, T = 1 s).
"""

from __future__ import annotations

import numpy as np
import pytest

from walkman_locomotion.control.position import ipm
from walkman_locomotion.exceptions import ConfigError

G = 9.81
FEET = np.linspace(0.02, 1.0, 50)  # [m] feet distance 2 r_ft
HEIGHTS = np.linspace(0.6, 1.0, 5)  # [m]


def _rk4(accel, x0: float, v0: float, T: float, n: int = 4000) -> tuple[np.ndarray, np.ndarray]:  # noqa: N803
    """Positions and velocities at n + 1 uniform times over [0, T] of x'' = accel(x)."""
    dt, x, v = T / n, x0, v0
    xs, vs = [x], [v]
    for _ in range(n):
        k1x, k1v = v, accel(x)
        k2x, k2v = v + 0.5 * dt * k1v, accel(x + 0.5 * dt * k1x)
        k3x, k3v = v + 0.5 * dt * k2v, accel(x + 0.5 * dt * k2x)
        k4x, k4v = v + dt * k3v, accel(x + dt * k3x)
        x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        xs.append(x)
        vs.append(v)
    return np.array(xs), np.array(vs)


def _shoot(accel, x0: float, v_guess: float, T: float) -> tuple[float, float]:  # noqa: N803
    """Secant on v0 for the symmetric step of Eq. (5.4): x'(T) = -v0; returns (v0, x(T/2))."""

    def residual(v0: float) -> float:
        return _rk4(accel, x0, v0, T)[1][-1] + v0

    a, b = 0.9 * v_guess, 1.1 * v_guess
    fa, fb = residual(a), residual(b)
    for _ in range(30):
        if abs(fb) < 1e-12 or fb == fa:
            break
        a, b, fa = b, b - fb * (b - a) / (fb - fa), fb
        fb = residual(b)
    xs, _ = _rk4(accel, x0, b, T)
    return b, xs[len(xs) // 2]


@pytest.mark.parametrize("d, h0", [(0.02, 0.6), (0.35, 0.8), (1.0, 0.6), (1.0, 1.0)])
def test_lipm_closed_form_matches_shooting(d: float, h0: float) -> None:
    r_ft = d / 2
    v0, y_half = _shoot(lambda y: G / h0 * y, r_ft, -r_ft / np.sqrt(h0 / G), 1.0)
    assert ipm.lipm_displacement(r_ft, h0) == pytest.approx(r_ft - abs(y_half), abs=1e-9)


@pytest.mark.parametrize("d, h0", [(0.02, 0.6), (0.35, 0.8), (1.0, 0.6), (1.0, 1.0)])
def test_ipm_quadrature_matches_shooting(d: float, h0: float) -> None:
    r_ft = d / 2
    r, phi_0 = np.hypot(h0, r_ft), np.arctan2(r_ft, h0)
    phi_m, phidot_0 = ipm.ipm_symmetric_gait(r_ft, h0)
    v0, phi_half = _shoot(lambda p: G / r * np.sin(p), phi_0, -phidot_0 * 1.01, 1.0)
    assert abs(v0) == pytest.approx(phidot_0, rel=1e-7)
    assert phi_m == pytest.approx(phi_half, abs=1e-8)
    assert ipm.ipm_displacement(r_ft, h0) == pytest.approx(r_ft - r * np.sin(phi_half), abs=1e-8)
    assert ipm.ipm_impact_velocity(r_ft, h0) == pytest.approx(abs(v0) * r * np.sin(phi_0), rel=1e-7)
    # Energy: at rest at phi_m, at phidot_0 on the middle plane.
    assert 0.5 * phidot_0**2 + G / r * np.cos(phi_0) == pytest.approx(G / r * np.cos(phi_m))


@pytest.fixture(scope="module")
def maps() -> dict[str, np.ndarray]:
    return ipm.displacement_maps(FEET, HEIGHTS, T=1.0)


def test_fig_5_3_displacement_grows_with_feet_distance_and_faster_for_lipm(maps) -> None:
    lipm, ipm_ = maps["lipm"], maps["ipm"]
    assert lipm.shape == ipm_.shape == (len(HEIGHTS), len(FEET))
    assert np.all(np.diff(lipm, axis=1) > 0) and np.all(np.diff(ipm_, axis=1) > 0)
    assert np.all(lipm >= ipm_)  # "the CoM displacement of LIPM increases faster"
    assert np.all(np.diff(lipm, axis=1) >= np.diff(ipm_, axis=1))
    # Same model in the small-angle limit (r -> h0), clearly apart at 1 m feet distance.
    assert np.all(np.abs(lipm[:, 0] / ipm_[:, 0] - 1) < 1e-3)
    assert np.all(lipm[:, -1] / ipm_[:, -1] > 1.08)
    # Higher CoM, smaller displacement (slower divergence over the same T).
    assert np.all(np.diff(lipm, axis=0) < 0) and np.all(np.diff(ipm_, axis=0) < 0)


def test_fig_5_4_impact_velocity_smaller_for_narrow_feet_and_high_com(maps) -> None:
    impact = maps["impact"]
    assert np.all(impact > 0)
    assert np.all(np.diff(impact, axis=1) > 0)  # "decreases if the feet distance is smaller"
    assert np.all(np.diff(impact, axis=0) < 0)  # "higher initial CoM can also alleviate" it


@pytest.mark.parametrize(
    "c0, v0, mirror, bound",
    [(-0.3, 0.98, 0.3, (0.055, 0.065)), (-0.16, 0.48, -0.16, (0.0, 0.01))],
    ids=["sagittal", "lateral"],
)
def test_straight_leg_zmp_deviation(c0: float, v0: float, mirror: float, bound) -> None:
    t, c, dP = ipm.straight_leg_deviation(c0, v0, h=1.0, r=1.0)  # noqa: N806
    assert c[-1] == pytest.approx(mirror, abs=1e-9)  # one symmetric single support
    assert 1.2 < t[-1] < 1.25  # both initial states describe a ~1.23 s step
    assert bound[0] < np.max(np.abs(dP)) < bound[1]
    # The largest deviation is at the ends of the step (largest |C| and speed), none in between.
    assert np.argmax(np.abs(dP)) in (0, len(t) - 1)


def test_zmp_deviation_matches_zmp_definition_on_the_arc() -> None:
    t = np.linspace(0.0, 1.2, 24001)
    c, v, a = ipm.lipm_trajectory(-0.3, 0.98, 1.0, t)
    z = np.sqrt(1.0 - c**2)
    z_dd = np.gradient(np.gradient(z, t), t)  # finite differences, not Eq. (5.22)
    p = c - z / (z_dd + G) * a  # Eq. (5.23)
    dP = ipm.zmp_deviation(c, v, a, r=1.0)  # noqa: N806
    assert np.max(np.abs(p[5:-5] - dP[5:-5])) < 1e-6


def test_lipm_trajectory_keeps_the_zmp_at_the_foot() -> None:
    t = np.linspace(0, 1, 11)
    c, _, a = ipm.lipm_trajectory(-0.16, 0.48, 1.0, t)
    np.testing.assert_allclose(c - 1.0 / G * a, 0.0, atol=1e-12)  # Eq. (5.20) with P = 0


def test_bad_inputs_raise() -> None:
    with pytest.raises(ConfigError, match="h0"):
        ipm.lipm_displacement(0.1, -1.0)
    with pytest.raises(ConfigError, match="towards the foot"):
        ipm.symmetric_duration(0.3, 0.98, 1.0)
