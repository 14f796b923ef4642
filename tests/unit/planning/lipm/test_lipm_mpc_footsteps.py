"""LIPM MPC with optimised footsteps (eq. 3.7-3.8)."""

from dataclasses import replace

import numpy as np
import pytest

from walkman_locomotion.planning.footsteps.contact_schedule import ContactSchedule, FootPose
from walkman_locomotion.planning.footsteps.velocity import FootstepConfig, FootstepGenerator
from walkman_locomotion.planning.lipm.footstep_mpc import FootstepMpc, FootstepMpcConfig
from walkman_locomotion.planning.lipm.mpc import LipmMpc, LipmMpcConfig
from walkman_locomotion.planning.support_polygon import (
    foot_vertices,
    halfplanes,
    polygon_violation,
    rotation_2d,
)
from walkman_msgs_py.records import LEFT, RIGHT

FOOT = FootstepConfig(n_steps=8)
LEFT0 = FootPose(np.array([0.0, 0.175, 0.0]), 0.0)
RIGHT0 = FootPose(np.array([0.0, -0.175, 0.0]), 0.0)


def walk() -> ContactSchedule:
    steps = FootstepGenerator(FOOT).generate((0.3, 0.0, 0.0), RIGHT, LEFT0, RIGHT0, first_step=True)
    return ContactSchedule.from_footsteps(0.0, LEFT0, RIGHT0, steps, FOOT.foot_rectangle)


def nominal_state(schedule, t):
    """Follow the predefined-footstep MPC from rest up to t."""
    mpc, x = LipmMpc(LipmMpcConfig()), np.zeros((3, 2))
    for k in range(int(round(t / 0.1))):
        x = mpc.step(x, 0.1 * k, schedule).knot_state(1)
    return x


def test_heavy_footstep_weight_reduces_to_predefined_footsteps():
    schedule = walk()
    x = nominal_state(schedule, 1.2)
    fixed = LipmMpc(LipmMpcConfig(eps_abs=1e-9)).step(x, 1.2, schedule)
    # tight tolerance: δ = 1e4 makes the Hessian badly scaled for the default 1e-7
    cfg = FootstepMpcConfig(velocity_weight=0.0, footstep_weight=1e4, eps_abs=1e-9)
    free = FootstepMpc(cfg, FOOT).step(x, 1.2, schedule)
    np.testing.assert_allclose(free.zmp, fixed.zmp, atol=2e-4)
    nominal = [schedule.steps[j].position[:2] for j in free.footstep_indices]
    np.testing.assert_allclose(free.footsteps, nominal, atol=1e-4)


def test_lateral_push_in_swing_moves_the_swing_foothold_out_within_reach():
    """A push towards the swinging (left) foot: the left foot steps out (the side step of
    §3.3.3) within reach, the plan stays capturable, the predefined-footstep plan does not."""
    schedule = walk()
    lift_off, touch_down = schedule.step_times(1)  # step 1 swings the left foot
    t = lift_off + 0.1
    x = nominal_state(schedule, t)
    x[1, 1] += 0.25  # [m/s] lateral velocity impulse to the left
    plan = FootstepMpc(FootstepMpcConfig(), FOOT).step(x, t, schedule)
    assert plan.footstep_indices[0] == 1
    moved = plan.footsteps[0] - schedule.steps[1].position[:2]
    assert moved[1] > 0.05  # outwards, to the left
    stance = schedule.phases[3].feet[RIGHT]
    rel = rotation_2d(stance.yaw).T @ (plan.footsteps[0] - stance.xy)
    assert -FOOT.max_step_backward - 1e-6 <= rel[0] <= FOOT.max_step_forward + 1e-6
    assert (
        FOOT.min_feet_distance - 1e-6
        <= rel[1]
        <= 2 * FOOT.half_foot_distance + FOOT.max_step_lateral + 1e-6
    )

    omega = np.sqrt(9.81 / 0.92)

    def lateral_dcm(p):
        return p.com_position[:, 1] + p.com_velocity[:, 1] / omega

    fixed = LipmMpc(LipmMpcConfig()).step(x, t, schedule)
    assert abs(lateral_dcm(plan)[-1]) < 0.1  # back between the feet at the horizon end
    assert lateral_dcm(fixed)[-1] > 0.5  # beyond any foothold: falling


def test_single_support_zmp_stays_on_the_moved_stance_sole():
    schedule = walk()
    t = schedule.step_times(1)[0] + 0.1
    x = nominal_state(schedule, t)
    x[1, 1] += 0.25
    mpc = FootstepMpc(FootstepMpcConfig(), FOOT)
    plan = mpc.step(x, t, schedule)
    where = dict(zip(plan.footstep_indices, plan.footsteps, strict=True))
    for k in range(1, len(plan.t)):
        phase = schedule.phase_at(plan.t[k])
        if phase.contact == (True, True):
            continue
        side = LEFT if phase.contact[LEFT] else RIGHT
        origin = phase.foot_steps[side]
        pose = phase.feet[side]
        xy = where.get(origin, pose.xy)
        G, h = halfplanes(
            foot_vertices(xy, pose.yaw, (-0.16, 0.16, -0.08, 0.08), mpc.config.zmp_margin)
        )
        assert polygon_violation(plan.zmp[k], G, h) <= 1e-6


def test_steps_close_to_touch_down_are_locked():
    schedule = walk()
    mpc = FootstepMpc(FootstepMpcConfig(lock_time=0.15), FOOT)
    touch_down = schedule.step_times(1)[1]
    assert mpc.free_steps(touch_down - 0.2, schedule)[0] == 1
    assert 1 not in mpc.free_steps(touch_down - 0.1, schedule)


def test_nominal_footholds_anchor_the_footstep_cost():
    """With `nominal` the δ term pulls to the planned footholds, not to the schedule's."""
    schedule = walk()
    x = nominal_state(schedule, 1.2)
    shifted = [
        replace(s, position=s.position + [0.0, 0.05, 0.0]) if i > 0 else s
        for i, s in enumerate(schedule.steps)
    ]
    moved = ContactSchedule.from_footsteps(0.0, LEFT0, RIGHT0, shifted, FOOT.foot_rectangle)
    nominal = np.array([s.position[:2] for s in schedule.steps])
    cfg = FootstepMpcConfig(footstep_weight=1e6, velocity_weight=0.0)
    plan = FootstepMpc(cfg, FOOT).step(x, 1.2, moved, nominal=nominal)
    np.testing.assert_allclose(plan.footsteps, nominal[plan.footstep_indices], atol=1e-4)
    assert FootstepMpc(cfg, FOOT).step(x, 1.2, moved).footsteps[-1, 1] == pytest.approx(
        nominal[plan.footstep_indices[-1], 1] + 0.05, abs=1e-4
    )
