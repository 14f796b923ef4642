"""Foothold corrections merged into the active plan: adopted, clamped to reach, or rejected."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_footstep_sequencer import FC, T_STEP, L, Walker, _explicit

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.footsteps.contact_schedule import FootPose
from walkman_locomotion.planning.footsteps.corrections import (
    CorrectionConfig,
    clamp_step,
    merge_correction,
)
from walkman_locomotion.planning.footsteps.sequencer import FootstepSequencerConfig
from walkman_locomotion.planning.footsteps.velocity import Footstep, validate_footsteps
from walkman_locomotion.planning.plan_messages import quat_from_yaw
from walkman_msgs_py.records import (
    ADJUSTED,
    COMPLETED,
    LEFT,
    REJECTED,
    RIGHT,
    STARTED,
    FootstepCorrectionRecord,
    Pose,
    VelocityCommandRecord,
)

VX = VelocityCommandRecord(0.3, 0.0, 0.0)


def _correct(
    w: Walker,
    plan_t: float,
    index: int,
    side: int,
    xyz: np.ndarray,
    yaw: float = 0.0,
    duration_change: float = 0.0,
):  # noqa: ANN202
    rec = FootstepCorrectionRecord(
        w.t, plan_t, index, side, Pose(np.asarray(xyz, float), quat_from_yaw(yaw)), duration_change
    )
    update = w.seq.correction(rec, w.t, tuple(w.soles))
    w.absorb(update)
    return update


def _walking(vx: float = 0.3, until: float = 1.1) -> Walker:
    """A walk on the velocity command, stopped in the double support after the first landing.

    Plans: P0 from 0 s (right step lands at 1.0 s), P1 rolled at 1.0 s: its step 0 (left) lifts
    off at 1.2 s, its step 1 (right) at 2.0 s and lands at 2.6 s.
    """
    w = Walker()
    w.command(vx=vx)
    w.run(until)
    assert [round(p.t, 6) for p in w.plans] == [0.0, 1.0]
    return w


def test_a_correction_inside_the_box_is_adopted_reported_and_walked() -> None:
    w = _walking()
    step = w.seq.steps[1]
    asked = step.position + np.array([0.03, -0.02, 0.0])
    update = _correct(w, 1.0, 1, RIGHT, asked)
    (status,) = update.statuses
    assert status.status == ADJUSTED and status.step_index == 1 and status.side == RIGHT
    np.testing.assert_allclose(status.commanded.position, asked)
    assert status.reason == "moved 0.036 m" and not update.notes
    assert update.plan is not None and update.plan.t == 1.0  # the merged plan, from the same start
    np.testing.assert_allclose(update.plan.steps[1].pose.position, asked)
    np.testing.assert_allclose(update.plan.steps[0].pose.position, w.seq.steps[0].position)
    assert w.seq.command == VX and not w.seq.explicit  # the velocity command is kept
    w.run(4.0)  # the plan rolls at 1.8 s: the correction is kept until its step lands at 2.6 s
    done = w.completed()
    assert [round(s.t, 6) for s in done[:3]] == [1.0, 1.8, 2.6]
    np.testing.assert_allclose(done[2].commanded.position, asked)
    assert len(done) >= 6  # and the walk goes on from the corrected landing
    assert done[3].commanded.position[0] > asked[0] + 0.1


def test_a_correction_outside_the_box_is_clamped_and_reported() -> None:
    w = _walking()
    support = w.seq.steps[0]  # the left step before it
    asked = w.seq.steps[1].position + np.array([0.5, 0.0, 0.0])
    update = _correct(w, 1.0, 1, RIGHT, asked)
    (status,) = update.statuses
    assert status.status == ADJUSTED
    assert "clamped to the reachable box: forward reach" in status.reason
    assert status.reason.startswith("moved 0.060 m") and "asked 0.500 m" in status.reason
    assert status.commanded.position[0] == pytest.approx(support.position[0] + FC.max_step_forward)
    assert update.notes and "clamped" in update.notes[0]
    assert w.seq.stance is not None
    assert validate_footsteps(w.seq.steps, w.seq.stance, FC) == []
    w.run(2.0)
    np.testing.assert_allclose(w.completed()[2].commanded.position, status.commanded.position)


@pytest.mark.parametrize(
    ("t", "plan_t", "index", "side", "words"),
    [
        (0.9, 0.0, 0, RIGHT, "within the lock time 0.15 s"),  # in the air, lands at 1.0 s
        (1.1, 0.0, 0, RIGHT, "already landed"),
        (1.1, 1.0, 9, RIGHT, "unknown index"),
        (1.1, 1.0, 1, LEFT, "is a right step"),
    ],
)
def test_corrections_of_walked_or_unknown_steps_are_rejected(
    t: float, plan_t: float, index: int, side: int, words: str
) -> None:
    w = Walker()
    w.command(vx=0.3)
    w.run(t)
    before = w.seq.steps
    update = _correct(w, plan_t, index, side, np.array([0.5, -L, 0.0]))
    (status,) = update.statuses
    assert status.status == REJECTED and words in status.reason and status.step_index == index
    assert update.plan is None and w.seq.steps is before
    assert update.notes and "footstep correction rejected" in update.notes[0]


def test_a_correction_of_the_step_in_the_air_moves_its_touch_down_not_its_timing() -> None:
    """Algorithm 1 chooses the touch-down of the foot swinging now: P0's first (right) step,
    lifted off at 0.4 s, is moved at 0.6 s; it stays STARTED and lands at 1.0 s where asked."""
    w = Walker()
    w.command(vx=0.3)
    w.run(0.6)
    step = w.seq.steps[0]
    asked = step.position + np.array([0.04, -0.03, 0.0])
    update = _correct(w, 0.0, 0, RIGHT, asked)
    (status,) = update.statuses
    assert status.status == ADJUSTED and status.step_index == 0 and status.reason == "moved 0.050 m"
    assert update.plan is not None and update.plan.t == 0.0  # from the last start, the same timing
    moved = update.plan.steps[0]
    np.testing.assert_allclose(moved.pose.position, asked)
    assert (moved.transfer_duration, moved.swing_duration) == (
        step.transfer_duration,
        step.swing_duration,
    )
    assert w.seq.command == VX and not w.seq.explicit
    w.run(0.5)
    assert [s.status for s in w.statuses].count(STARTED) == 1  # not lifted off again
    done = w.completed()
    assert [round(s.t, 6) for s in done] == [1.0]
    np.testing.assert_allclose(done[0].commanded.position, asked)
    assert w.plans[-1].t == 1.0  # the plan rolls on from the moved landing
    assert w.plans[-1].steps[0].pose.position[0] == pytest.approx(asked[0] + 0.3 * T_STEP)


def test_a_late_or_retimed_correction_of_the_step_in_the_air_is_rejected_with_why() -> None:
    w = Walker(FootstepSequencerConfig(footsteps=FC, start_delay=0.0))
    w.command(vx=0.3)
    w.run(0.85)  # 0.15 s before the touch-down: the lock time, still taken
    position = w.seq.steps[0].position
    (status,) = _correct(w, 0.0, 0, RIGHT, position, duration_change=0.05).statuses
    assert status.status == REJECTED and "its swing duration is kept" in status.reason
    (status,) = _correct(w, 0.0, 0, RIGHT, position + np.array([0.01, 0.0, 0.0])).statuses
    assert status.status == ADJUSTED
    w.run(0.001)
    update = _correct(w, 0.0, 0, RIGHT, position)
    (status,) = update.statuses
    assert status.status == REJECTED and update.plan is None
    assert status.reason == (
        "step 0 of the plan of t=0.000 s is in the air and lands in 0.149 s, within the lock time "
        "0.15 s: too late for the swing to reach a new foothold"
    )
    late = Walker(
        FootstepSequencerConfig(footsteps=FC, start_delay=0.0, corrections=CorrectionConfig(0.3))
    )
    late.command(vx=0.3)
    late.run(0.75)
    (status,) = _correct(late, 0.0, 0, RIGHT, position).statuses
    assert status.status == REJECTED and "within the lock time 0.3 s" in status.reason
    with pytest.raises(ConfigError, match="lock_time"):
        CorrectionConfig(-0.1)


def test_non_finite_corrections_are_rejected() -> None:
    w = _walking()
    for xyz in ([math.nan, -L, 0.0], [0.5, math.inf, 0.0]):
        (status,) = _correct(w, 1.0, 1, RIGHT, np.array(xyz)).statuses
        assert status.status == REJECTED and "non-finite" in status.reason
    (status,) = _correct(w, 1.0, 1, 7, np.array([0.5, -L, 0.0])).statuses
    assert status.status == REJECTED and "side = 7" in status.reason
    (status,) = _correct(w, 1.0, 1, RIGHT, np.zeros(3), duration_change=math.nan).statuses
    assert "duration_change" in status.reason
    assert w.seq.command == VX and len(w.plans) == 2


def test_a_correction_from_an_earlier_plan_names_the_same_step_of_the_walk() -> None:
    w = Walker()
    w.command(vx=0.3)
    w.run(0.5)  # P0: its step 2 (right) lands at 2.6 s
    asked = w.seq.steps[2].position + np.array([0.02, 0.0, 0.0])
    w.run(0.6)  # rolled at 1.0 s: that step is P1's step 1
    (status,) = _correct(w, 0.0, 2, RIGHT, asked).statuses
    assert status.status == ADJUSTED and status.step_index == 1
    w.run(2.0)
    np.testing.assert_allclose(w.completed()[2].commanded.position, asked)


def test_a_duration_change_lengthens_the_swing() -> None:
    w = _walking()
    asked = w.seq.steps[1].position
    (status,) = _correct(w, 1.0, 1, RIGHT, asked, duration_change=0.1).statuses
    assert status.reason == "moved 0.000 m, swing +0.100 s"
    assert w.seq.steps[1].swing_duration == pytest.approx(FC.swing_duration + 0.1)
    (status,) = _correct(w, 1.0, 1, RIGHT, asked, duration_change=-1.0).statuses
    assert "min swing duration" in status.reason
    w.run(2.0)
    assert [round(s.t, 6) for s in w.completed()[:3]] == [
        1.0,
        1.8,
        1.8 + 0.2 + FC.min_swing_duration,
    ]


def test_an_explicit_plan_is_corrected_and_stays_explicit() -> None:
    w = Walker()
    w.absorb(w.seq.footsteps(_explicit([0.2, 0.4, 0.4]), w.t, tuple(w.soles)))
    (status,) = _correct(w, 0.0, 2, RIGHT, np.array([0.45, -L - 0.02, 0.0])).statuses
    assert status.status == ADJUSTED and w.seq.explicit
    w.run(4.0)
    done = w.completed()
    assert [round(s.commanded.position[0], 6) for s in done] == [0.2, 0.4, 0.45]
    assert not w.seq.walking


def test_a_new_command_drops_the_pinned_corrections() -> None:
    w = _walking()
    asked = w.seq.steps[1].position + np.array([0.03, 0.0, 0.0])
    _correct(w, 1.0, 1, RIGHT, asked)
    w.command(vx=0.2)
    w.run(2.0)
    right = w.completed()[2]
    assert right.commanded.position[0] == pytest.approx(
        w.completed()[1].commanded.position[0] + 0.2 * T_STEP
    )
    assert [s.status for s in w.statuses].count(COMPLETED) >= 3


def test_clamping_keeps_the_reachable_box_that_validates_plans() -> None:
    rng = np.random.default_rng(3)
    support = FootPose(np.array([0.1, L, 0.0]), 0.2)
    for _ in range(200):
        position = np.array([*(support.xy + rng.uniform(-0.6, 0.6, 2)), rng.uniform(-0.3, 0.3)])
        step = Footstep(RIGHT, position, rng.uniform(-1.0, 1.0), 0.06, rng.uniform(0.1, 0.9), 0.2)
        clamped, hit = clamp_step(step, support, FC)
        assert validate_footsteps([clamped], (support, FootPose(np.zeros(3))), FC) == []
        valid = not validate_footsteps([step], (support, FootPose(np.zeros(3))), FC)
        assert (not hit) == valid  # a valid step is left as it is, an invalid one says why
        if valid:
            assert clamped is step


def test_later_steps_out_of_reach_of_the_moved_one_are_clamped_too() -> None:
    stance = (FootPose(np.array([0.0, L, 0.0])), FootPose(np.array([0.0, -L, 0.0])))
    steps = [
        Footstep(RIGHT, np.array([0.2, -L, 0.0]), 0.0, 0.06, 0.6, 0.2),
        Footstep(LEFT, np.array([0.45, L, 0.0]), 0.0, 0.06, 0.6, 0.2),
        Footstep(RIGHT, np.array([0.6, -L, 0.0]), 0.0, 0.06, 0.6, 0.2),
    ]
    assert validate_footsteps(steps, stance, FC) == []
    merge = merge_correction(steps, stance, 0, FootPose(np.array([0.05, -L, 0.0])), 0.0, FC)
    assert merge.limits == () and merge.followers == (1,)
    assert merge.steps[1].position[0] == pytest.approx(0.05 + FC.max_step_forward)
    assert merge.steps[2] is steps[2]  # 0.25 m ahead of the clamped left step: within reach
    assert validate_footsteps(merge.steps, stance, FC) == []
