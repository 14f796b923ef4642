"""LIPM MPC with predefined footsteps (eq. 3.4-3.5, 3.9): constraints, optimality, gait symmetry."""

import numpy as np
import pytest
import qpsolvers

from walkman_locomotion.exceptions import InfeasibleQP
from walkman_locomotion.planning.footsteps.contact_schedule import (
    ContactSchedule,
    FootPose,
    Support,
)
from walkman_locomotion.planning.footsteps.velocity import FootstepConfig, FootstepGenerator
from walkman_locomotion.planning.lipm.height_profile import StepHeightProfile
from walkman_locomotion.planning.lipm.model import GRAVITY, integrate_jerk
from walkman_locomotion.planning.lipm.mpc import LipmMpc, LipmMpcConfig
from walkman_locomotion.planning.lipm.qp import knot_polygons, make_dense_qp, solve
from walkman_locomotion.planning.support_polygon import halfplanes, polygon_violation
from walkman_msgs_py.records import LEFT, RIGHT

FOOT = FootstepConfig(n_steps=14)
LEFT0 = FootPose(np.array([0.0, 0.175, 0.0]), 0.0)
RIGHT0 = FootPose(np.array([0.0, -0.175, 0.0]), 0.0)


def walk(command=(0.3, 0.0, 0.0), config=FOOT, t0=0.0) -> ContactSchedule:
    """14 steps at `command`, then stop side by side."""
    gen = FootstepGenerator(config)
    steps = gen.generate(command, RIGHT, LEFT0, RIGHT0, first_step=True)
    feet = [LEFT0, RIGHT0]
    for s in steps:
        feet[s.side] = s.pose
    steps += gen.generate((0.0, 0.0, 0.0), 1 - steps[-1].side, feet[LEFT], feet[RIGHT])
    return ContactSchedule.from_footsteps(t0, LEFT0, RIGHT0, steps, config.foot_rectangle)


def receding(mpc, schedule, t_end, x0=None):
    """Run the MPC every knot from its own prediction; return the plans."""
    x, plans = np.zeros((3, 2)) if x0 is None else x0, []
    T = mpc.config.knot_period
    for k in range(int(round(t_end / T))):
        plan = mpc.step(x, k * T, schedule)
        plans.append(plan)
        x = plan.knot_state(1)
    return plans


def violation(schedule, t, zmp, margin):
    G, h = halfplanes(schedule.support_polygon(t, margin=margin))
    return polygon_violation(zmp, G, h)


def test_zmp_inside_support_polygon_at_and_between_knots():
    """Knot ZMPs sit in the margin-shrunk polygons; between knots the ZMP is their chord plus
    c(τ) minus its chord (c̈ is linear in τ, so -K c̈ is its own chord), bounded by T²/8 max|c̈|:
    that bound (about 1 mm here, far below the 1 cm margin) is the tolerance on the shrunk
    polygon, and the true soles must hold with no tolerance at all."""
    schedule = walk()
    cfg = LipmMpcConfig()
    mpc = LipmMpc(cfg)
    T, margin = cfg.knot_period, cfg.zmp_margin
    worst_bound = 0.0
    for plan in receding(mpc, schedule, 12.0)[::3]:
        G, h = knot_polygons(schedule, plan.t[1:], T)
        assert np.all(np.einsum("kij,kj->ki", G, plan.zmp[1:]) <= h - margin + 1e-6)
        for k in range(cfg.n_knots):
            x = plan.knot_state(k)
            bound = (
                T**2
                / 8
                * np.linalg.norm(
                    np.maximum(abs(plan.com_acceleration[k]), abs(plan.com_acceleration[k + 1]))
                )
            )
            worst_bound = max(worst_bound, bound)
            for tau in np.linspace(0.0, T, 11)[1:-1]:
                s = integrate_jerk(x, plan.jerk[k], tau)
                zmp = s[0] - plan.zmp_gain[k] * s[2]
                t = plan.t[k] + tau
                assert violation(schedule, t, zmp, margin) <= bound + 1e-6
                assert violation(schedule, t, zmp, 0.0) <= 0.0
    assert 0.0 < worst_bound < margin


def test_solution_matches_an_independent_solver():
    """The warm-started proxsuite answer equals daqp on the same QP (H, g, C, u)."""
    schedule = walk()
    mpc = LipmMpc(LipmMpcConfig())
    plans = receding(mpc, schedule, 3.0)
    captured = {}
    original = mpc._solve

    def spy(H, g, C, u):
        captured.update(g=g, C=C, u=u)
        return original(H, g, C, u)

    mpc._solve = spy
    x = plans[-1].knot_state(1)
    plan = mpc.step(x, 3.0, schedule)
    finite = captured["u"] < 1e19
    z = qpsolvers.solve_qp(
        mpc._H, captured["g"], captured["C"][finite], captured["u"][finite], solver="daqp"
    )
    np.testing.assert_allclose(plan.jerk, z.reshape(2, -1).T, atol=1e-3 * np.abs(z).max())
    cold = LipmMpc(LipmMpcConfig()).step(x, 3.0, schedule)
    np.testing.assert_allclose(plan.zmp, cold.zmp, atol=1e-5)


def test_straight_walk_is_mirror_symmetric_step_to_step():
    """Steady state: step i+1 repeats step i mirrored laterally and shifted by one stride."""
    schedule = walk()
    plans = receding(LipmMpc(LipmMpcConfig()), schedule, 12.0)
    t = np.array([p.t[0] for p in plans])
    c = np.array([p.com_position[0] for p in plans])
    period = FOOT.step_duration
    stride = 0.3 * period
    first = schedule.step_times(5)[0]  # lift-off of a steady-state step (the walk starts at 0)
    n = int(round(period / 0.1))
    i0 = int(round(first / 0.1))
    for i in (i0, i0 + n):
        a, b = c[i : i + n], c[i + n : i + 2 * n]
        np.testing.assert_allclose(b[:, 1], -a[:, 1], atol=2e-3)
        np.testing.assert_allclose(b[:, 0] - a[:, 0], stride, atol=2e-3)
    assert t[i0] == pytest.approx(first)


def test_rotated_soles_and_turning_hulls_hold():
    schedule = walk(command=(0.1, 0.0, 0.3))
    cfg = LipmMpcConfig()
    for plan in receding(LipmMpc(cfg), schedule, 10.0):
        for k in range(1, cfg.n_knots + 1):
            assert violation(schedule, plan.t[k], plan.zmp[k], 0.0) <= 0.0


def test_narrow_feet_walk_with_large_lateral_zmp_weight():
    """§3.3.2: 0.32 x 0.02 m soles, CoM at 0.76 m, feet 0.35 m apart. The walk stays feasible and
    γ_y >> γ_x keeps the single-support lateral ZMP on the sole line instead of on its edge."""
    narrow = FootstepConfig(
        n_steps=14, foot_rectangle=(-0.16, 0.16, -0.01, 0.01), min_feet_distance=0.1
    )
    schedule = walk(config=narrow)

    def single_support_lateral_error(gamma_y):
        cfg = LipmMpcConfig(com_height=0.76, zmp_weight_y=gamma_y, zmp_margin=0.002)
        err = []
        for plan in receding(LipmMpc(cfg), schedule, 8.0):
            for k in range(1, cfg.n_knots + 1):
                if schedule.phase_at(plan.t[k]).support != Support.DOUBLE:
                    err.append(plan.zmp[k, 1] - schedule.zmp_reference(plan.t[k])[1])
        return np.abs(err).max(), np.sqrt(np.mean(np.square(err)))

    worst_1, rms_1 = single_support_lateral_error(1.0)
    worst_100, rms_100 = single_support_lateral_error(100.0)
    assert max(worst_1, worst_100) <= 0.008 + 1e-6  # half width minus margin
    assert rms_100 < 0.5 * rms_1


def test_height_profile_sets_k_per_knot():
    """Eq. 3.9 on a 5 cm step up: K = h / (C̈_z + g) per knot, and the QP's Hessian follows."""
    steps = FootstepGenerator(FOOT).generate((0.2, 0.0, 0.0), RIGHT, LEFT0, RIGHT0, first_step=True)
    steps = [
        s
        if i < 2
        else type(s)(
            s.side,
            s.position + [0, 0, 0.05],
            s.yaw,
            s.swing_height,
            s.swing_duration,
            s.transfer_duration,
        )
        for i, s in enumerate(steps)
    ]
    schedule = ContactSchedule.from_footsteps(0.0, LEFT0, RIGHT0, steps)
    profile = StepHeightProfile(schedule, 0.92)
    mpc = LipmMpc(LipmMpcConfig())
    flat = mpc.step(np.zeros((3, 2)), 0.0, schedule)
    H_flat = mpc._H.copy()
    t_up = schedule.step_times(2)[0] - 0.3  # the climbing step (3) starts within the horizon
    plan = mpc.step(np.zeros((3, 2)), t_up, schedule, height_profile=profile)
    _, _, z_acc = profile.ground(plan.t)
    np.testing.assert_allclose(plan.zmp_gain, 0.92 / (z_acc + GRAVITY))
    assert np.ptp(plan.zmp_gain) > 1e-4
    np.testing.assert_allclose(
        plan.zmp, plan.com_position - plan.zmp_gain[:, None] * plan.com_acceleration
    )
    assert not np.allclose(mpc._H, H_flat)
    assert np.allclose(flat.zmp_gain, 0.92 / GRAVITY)


def test_solver_failure_raises_infeasible_qp_with_the_problem():
    mpc = LipmMpc(LipmMpcConfig(max_iter=1, eps_abs=1e-12))
    with pytest.raises(InfeasibleQP) as info:
        mpc.step(np.array([[0.0, 0.0], [0.3, 0.2], [0.0, 0.0]]), 0.0, walk())
    assert {"H", "g", "C", "u", "status"} <= set(info.value.problem)


def test_a_failed_solve_is_retried_from_scratch_not_from_its_result():
    """A warm start from a failed result failed again (walk_push: every later MPC solve failed
    after one false infeasibility); `solve` re-inits once from the unconstrained optimum."""
    n = 4
    H, C, free = np.eye(n), np.eye(n), np.full(n, 1e3)
    qp = make_dense_qp(n, n, 1e-9, max_iter=1)
    qp.init(H, np.full(n, -100.0), None, None, C, -free, np.full(n, 50.0))  # optimum on the bound
    with pytest.raises(InfeasibleQP):  # one iteration is not enough for it
        solve(qp, H, np.full(n, -100.0), C, -free, np.full(n, 50.0))
    g = np.ones(n)  # then an easy problem: unconstrained optimum -1, feasible
    qp.update(H=H, g=g, C=C, l=-free, u=free)
    qp.solve()
    assert qp.results.info.status.name != "PROXQP_SOLVED"  # warm from the failed result: fails
    qp.update(H=H, g=g, C=C, l=-free, u=free)
    x, status, _ = solve(qp, H, g, C, -free, free)
    assert status == "solved"
    np.testing.assert_allclose(x, -1.0, atol=1e-6)


def _lipm_linear_zmp(c0, v0, p0, p1, omega, T, tau):
    """LIPM (3.3) closed form with the ZMP linear from p0 to p1 over [0, T] (eq. 5.21 with a
    moving ZMP): c = p(τ) + (c0 - p0) cosh ωτ + (ċ0 - ṗ)/ω sinh ωτ, and its derivative."""
    pd = (p1 - p0) / T
    ch, sh = np.cosh(omega * tau), np.sinh(omega * tau)
    c = p0 + pd * tau + (c0 - p0) * ch + (v0 - pd) * sh / omega
    return c, pd + (c0 - p0) * omega * sh + (v0 - pd) * ch


def _closed_form_worst_ratio(plans, cfg, com_height):
    """Per knot interval of every plan: start the closed form at the plan's knot state, feed it
    the plan's knot ZMPs (linear between knots) and ω = sqrt(g / com_height), and compare with
    the plan's CoM (the cubic) at 5 instants and its velocity at the next knot.

    The plan's ZMP between knots is c - K c̈ of the cubic: -K c̈ is linear, and c minus its chord
    is at most δ = T²/8 max|c̈| (c̈ at the two knots). A ZMP error bounded by δ moves the LIPM
    CoM by at most δ (cosh ωτ - 1) and its velocity by δ ω sinh ωτ; returns the largest ratio
    error / that bound (<= 1 if the plan is the LIPM of its ZMP) and the largest error [m]."""
    T, omega = cfg.knot_period, np.sqrt(cfg.gravity / com_height)
    ratio, worst = 0.0, 0.0
    for plan in plans:
        for k in range(cfg.n_knots):
            x = plan.knot_state(k)
            acc = plan.com_acceleration
            d = T**2 / 8 * np.maximum(abs(acc[k]), abs(acc[k + 1]))
            for tau in np.linspace(0.0, T, 6)[1:]:
                c, v = _lipm_linear_zmp(x[0], x[1], plan.zmp[k], plan.zmp[k + 1], omega, T, tau)
                err = np.abs(c - integrate_jerk(x, plan.jerk[k], tau)[0])
                ratio = max(ratio, float(np.max(err / (d * (np.cosh(omega * tau) - 1) + 1e-12))))
                worst = max(worst, float(err.max()))
            err_v = np.abs(v - plan.com_velocity[k + 1])
            ratio = max(ratio, float(np.max(err_v / (d * omega * np.sinh(omega * T) + 1e-12))))
            np.testing.assert_allclose(  # the stored knot is the cubic's end
                integrate_jerk(x, plan.jerk[k], T), plan.knot_state(k + 1), atol=1e-9
            )
    return ratio, worst


def test_mpc_plans_follow_the_lipm_closed_form_between_knots():
    """Eq. 5.21 on the MPC's output: every knot interval of a receding walk's plans, integrated by
    the LIPM closed form from the plan's knot state with the plan's ZMP, lands on the plan's CoM
    within the jerk-vs-LIPM bound (about 0.08 mm here; measured 0.053 mm, 0.67 of the bound).
    The bound is tight enough to see the model: ω from a CoM height 5 % off breaks it."""
    cfg = LipmMpcConfig()
    plans = receding(LipmMpc(cfg), walk(), 8.0)
    ratio, worst = _closed_form_worst_ratio(plans, cfg, cfg.com_height)
    assert ratio <= 1.0
    assert worst < 1e-4
    for wrong in (0.95, 1.05):
        assert _closed_form_worst_ratio(plans, cfg, wrong * cfg.com_height)[0] > 1.0


class _CountingQp:
    """Delegates to a proxsuite QP and counts init/update calls."""

    def __init__(self, qp):
        self.qp, self.inits, self.updates, self.hessians = qp, 0, 0, 0

    def init(self, *args, **kwargs):
        self.inits += 1
        return self.qp.init(*args, **kwargs)

    def update(self, *args, **kwargs):
        self.updates += 1
        self.hessians += kwargs.get("H") is not None
        return self.qp.update(*args, **kwargs)

    def __getattr__(self, name):
        return getattr(self.qp, name)


def test_qp_is_built_once_and_updated_in_place(monkeypatch):
    """§3.2 "built once": one proxsuite QP serves every step (init once, then update), nothing is
    rebuilt per solve at constant height (no new QP, no new prediction matrices, the same
    Hessian object, never passed again), and each plan is the solver's latest result."""
    from walkman_locomotion.planning.lipm import mpc as lipm_mpc

    mpc = LipmMpc(LipmMpcConfig())
    qp, H, pred = mpc._qp, mpc._H, mpc._pred
    counting = _CountingQp(qp)
    mpc._qp = counting

    def forbidden(*args, **kwargs):
        raise AssertionError("rebuilt during a step")

    monkeypatch.setattr(lipm_mpc, "make_dense_qp", forbidden)
    monkeypatch.setattr(lipm_mpc, "prediction_matrices", forbidden)
    plans = receding(mpc, walk(), 2.0)
    assert len(plans) == 20 and all(p.status == "solved" for p in plans)
    assert (counting.inits, counting.updates, counting.hessians) == (1, 19, 0)
    assert mpc._qp is counting and counting.qp is qp
    assert mpc._H is H and mpc._pred is pred
    x = qp.results.x
    assert x.shape == (2 * mpc.config.n_knots,)
    np.testing.assert_allclose(plans[-1].jerk, x.reshape(2, -1).T)
