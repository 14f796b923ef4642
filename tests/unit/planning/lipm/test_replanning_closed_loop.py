"""Closed loop: a LIPM plant (exact integration) driven by the walking pattern generator.

The plant is the LIPM of eq. (3.3) integrated exactly under a zero-order-hold ZMP. The ZMP it
gets stands in for the whole-body controller's CoM feedback: the MPC's ZMP plus a capture-point
correction, p = p_ref + k (ξ - ξ_ref), clipped to the real support polygon (the ground cannot push
outside the soles). Pushes are velocity impulses (200 N x 0.1 s on about 80 kg is 0.25 m/s).
"""

from dataclasses import dataclass

import numpy as np
import pytest

from walkman_locomotion.planning.footsteps.contact_schedule import FootPose
from walkman_locomotion.planning.lipm.model import GRAVITY, integrate_lipm
from walkman_locomotion.planning.lipm.replanning import ReplanningConfig
from walkman_locomotion.planning.support_polygon import halfplanes, polygon_violation
from walkman_locomotion.planning.walking_pattern import (
    WalkingPatternConfig,
    WalkingPatternGenerator,
)
from walkman_msgs_py.records import COMPLETED

DT = 0.01  # [s] planner and plant rate
K_XI = 2.0  # capture-point feedback gain of the stand-in controller

pytestmark = pytest.mark.slow


@dataclass
class Run:
    t: np.ndarray
    com: np.ndarray  # (n, 2)
    zmp_ref_violation: np.ndarray  # reference ZMP outside the soles [m]
    zmp_cmd_violation: np.ndarray  # commanded ZMP outside the soles, before clipping [m]
    touch_downs: list  # (t, commanded FootPose)
    statuses: set
    fell: bool


def simulate(t_end, optimize=False, pushes=(), strategy="event", stop_at=None) -> Run:
    cfg = WalkingPatternConfig(
        optimize_footsteps=optimize, replanning=ReplanningConfig(strategy=strategy)
    )
    h = cfg.active_mpc.com_height
    omega = np.sqrt(GRAVITY / h)
    wpg = WalkingPatternGenerator(
        cfg, 0.0, FootPose(np.array([0.0, 0.175, 0.0])), FootPose(np.array([0.0, -0.175, 0.0]))
    )
    c, v, a = np.zeros(2), np.zeros(2), np.zeros(2)
    log = dict(t=[], com=[], ref=[], cmd=[])
    touch_downs, statuses, fell = [], set(), False
    for k in range(int(round(t_end / DT)) + 1):
        t = k * DT
        if k == int(round(0.5 / DT)):
            wpg.set_velocity_command(0.3, 0.0, 0.0, t)
        if stop_at is not None and k == int(round(stop_at / DT)):
            wpg.set_velocity_command(0.0, 0.0, 0.0, t)
        for t_push, dv in pushes:
            if k == int(round(t_push / DT)):
                v = v + dv
        state = np.zeros((3, 3))
        state[:, :2] = np.stack([c, v, a])
        state[0, 2] = h
        target = wpg.step(state, t)
        statuses.add(target.com.status)
        touch_downs += [(e.t, e.commanded) for e in target.events if e.status == COMPLETED]
        G, hh = halfplanes(wpg.schedule.support_polygon(t, margin=0.0))
        xi_ref = target.com_position[:2] + target.com_velocity[:2] / omega
        p = target.zmp[:2] + K_XI * (c + v / omega - xi_ref)
        log["ref"].append(polygon_violation(target.zmp[:2], G, hh))
        log["cmd"].append(polygon_violation(p, G, hh))
        if log["cmd"][-1] > 0.0:  # clip along the segment to the (inside) reference
            lo, hi = 0.0, 1.0
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                lo, hi = (
                    (mid, hi)
                    if polygon_violation(target.zmp[:2] + mid * (p - target.zmp[:2]), G, hh) <= 0
                    else (lo, mid)
                )
            p = target.zmp[:2] + lo * (p - target.zmp[:2])
        a = omega**2 * (c - p)
        c, v = integrate_lipm(c, v, p, omega, DT)
        log["t"].append(t)
        log["com"].append(c.copy())
        if np.abs(c[1]) > 1.0:
            fell = True
            break
    return Run(
        np.array(log["t"]),
        np.array(log["com"]),
        np.array(log["ref"]),
        np.array(log["cmd"]),
        touch_downs,
        statuses,
        fell,
    )


@pytest.fixture(scope="module")
def nominal() -> Run:
    return simulate(9.0)


def test_ten_steps_at_0_3_m_s_keep_the_zmp_on_the_soles(nominal):
    assert not nominal.fell and nominal.statuses == {"solved"}
    assert len(nominal.touch_downs) >= 10
    t3, t10 = nominal.touch_downs[2][0], nominal.touch_downs[9][0]
    x = np.interp([t3, t10], nominal.t, nominal.com[:, 0])
    assert (x[1] - x[0]) / (t10 - t3) == pytest.approx(0.3, abs=0.01)
    assert nominal.com[-1, 0] > 2.2  # [m] walked
    assert np.max(nominal.zmp_ref_violation) <= 0.0  # the plan's ZMP, sampled at 100 Hz
    assert np.max(nominal.zmp_cmd_violation) <= 0.0  # the feedback never needed clipping


def test_constant_rate_replanning_with_tanh_reshaping_walks_too():
    run = simulate(6.0, strategy="constant_rate")
    assert not run.fell and len(run.touch_downs) >= 6
    assert run.com[-1, 0] > 1.3
    # the measured-state join makes the reference jump a little at every re-plan (Fig. 3-7 red)
    assert np.max(run.zmp_ref_violation) < 0.03


def lateral_gap(run: Run, reference: Run, t0: float) -> float:
    """Largest lateral CoM difference to `reference` after t0 [m]."""
    keep = run.t >= t0
    return float(
        np.max(np.abs(run.com[keep, 1] - np.interp(run.t[keep], reference.t, reference.com[:, 1])))
    )


def test_lateral_push_is_absorbed_with_predefined_footsteps(nominal):
    """0.2 m/s sideways at mid-walk: the ZMP saturates on the soles, the MPC re-plans from the
    measured state (event trigger at 2 cm) and the gait is back on the nominal one within two
    steps."""
    run = simulate(9.0, pushes=[(5.0, np.array([0.0, 0.2]))])
    assert not run.fell and run.statuses == {"solved"}
    assert np.max(run.zmp_cmd_violation) > 0.02  # the push really saturated the ankles
    # The re-plan starts at the measured, saturated ZMP on the sole edge (no margin left), and the
    # first segment bulges by at most T^2/8 |c̈| (|c̈| ~ 3 m/s^2 after the push): a few mm.
    assert np.max(run.zmp_ref_violation) <= 0.005
    assert lateral_gap(run, nominal, 5.0 + 2 * 0.8) < 0.02


def test_strong_lateral_push_needs_optimised_footsteps(nominal):
    """0.35 m/s to the right while the right sole carries the robot (§3.3.3): the predefined
    footsteps fall; optimised footsteps (eq. 3.7) move the next footholds with the push and
    walking resumes at the commanded speed."""
    push = (5.0, np.array([0.0, -0.35]))
    assert simulate(7.0, pushes=[push]).fell
    run = simulate(9.0, optimize=True, pushes=[push])
    assert not run.fell and run.statuses == {"solved"}
    assert np.max(run.zmp_ref_violation) <= 0.005  # see the predefined-footstep push test
    landed = {round(t, 2): pose for t, pose in run.touch_downs}
    planned = {round(t, 2): pose for t, pose in nominal.touch_downs}
    first = min(t for t in landed if t > push[0])
    assert landed[first].xy[1] - planned[first].xy[1] < -0.05  # [m] stepped with the push
    t8, t9 = [t for t, _ in run.touch_downs][7:9]
    x = np.interp([t8, t9], run.t, run.com[:, 0])
    assert (x[1] - x[0]) / (t9 - t8) == pytest.approx(0.3, abs=0.02)
    sway = np.ptp(run.com[run.t >= 7.5, 1])  # lateral sway back to about its nominal amplitude
    assert sway == pytest.approx(np.ptp(nominal.com[nominal.t >= 7.5, 1]), abs=0.06)


def test_three_pushes_like_the_thesis():
    """§3.3.3: three 0.25 m/s sideways pushes (200 N x 0.1 s on about 80 kg), each mid-swing and
    towards the stance foot, with event-triggered re-planning and optimised footsteps: normal
    walking is back within two steps of each push."""
    pushes = [
        (3.4, np.array([0.0, -0.25])),
        (5.8, np.array([0.0, 0.25])),
        (8.2, np.array([0.0, -0.25])),
    ]
    unpushed = simulate(11.5, optimize=True)
    run = simulate(11.5, optimize=True, pushes=pushes)
    assert not run.fell and run.statuses == {"solved"}
    assert np.max(run.zmp_ref_violation) <= 0.005  # see the predefined-footstep push test
    for t_push, _ in pushes:  # two steps after each push: speed and sway as without pushes
        window = (run.t >= t_push + 1.6) & (run.t < t_push + 2.4)
        ref = (unpushed.t >= t_push + 1.6) & (unpushed.t < t_push + 2.4)
        speed = np.ptp(run.com[window, 0]) / 0.8
        assert speed == pytest.approx(np.ptp(unpushed.com[ref, 0]) / 0.8, abs=0.03)
        assert np.ptp(run.com[window, 1]) == pytest.approx(np.ptp(unpushed.com[ref, 1]), abs=0.02)
