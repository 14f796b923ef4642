"""Walking pattern generator: commands, explicit plans, footstep events, swings, re-anchoring."""

from dataclasses import replace

import numpy as np
import pytest

from walkman_locomotion.planning.footsteps.contact_schedule import FootPose, Support
from walkman_locomotion.planning.footsteps.velocity import Footstep
from walkman_locomotion.planning.walking_pattern import (
    WalkingPatternConfig,
    WalkingPatternGenerator,
)
from walkman_msgs_py.records import COMPLETED, LEFT, RIGHT, STARTED

L = 0.175
LEFT0 = FootPose(np.array([0.0, L, 0.0]), 0.0)
RIGHT0 = FootPose(np.array([0.0, -L, 0.0]), 0.0)
DT = 0.01


def make(**kw) -> WalkingPatternGenerator:
    return WalkingPatternGenerator(WalkingPatternConfig(**kw), 0.0, LEFT0, RIGHT0)


def run(wpg, t0, t1, soles=None):
    """Perfect tracking: the measured CoM is the previous target; returns the targets."""
    out = []
    state = getattr(wpg, "_test_state", np.zeros((3, 3)))
    for k in range(int(round(t0 / DT)), int(round(t1 / DT))):
        target = wpg.step(state, k * DT, soles(k * DT) if soles else None)
        state = np.stack([target.com_position, target.com_velocity, target.com_acceleration])
        out.append(target)
    wpg._test_state = state  # the next call continues from here
    return out


def events(targets):
    return [e for target in targets for e in target.events]


def walk_then_stop(stop: float, end: float):
    """Stand 0.2 s, walk at 0.3 m/s until `stop`, a zero command until `end`; (wpg, targets)."""
    wpg = make()
    targets = run(wpg, 0.0, 0.2)
    wpg.set_velocity_command(0.3, 0.0, 0.0, 0.2)
    targets += run(wpg, 0.2, stop)
    wpg.set_velocity_command(0.0, 0.0, 0.0, stop)
    targets += run(wpg, stop, end)
    return wpg, targets


def test_walk_then_stop_side_by_side():
    wpg, targets = walk_then_stop(4.0, 7.0)
    assert all(t.com.status == "solved" for t in targets)
    assert not any(t.com.triggered for t in targets[1:])  # perfect tracking: no event
    evs = events(targets)
    assert [e.status for e in evs[:4]] == [STARTED, COMPLETED, STARTED, COMPLETED]
    ids = [e.step_id for e in evs if e.status == COMPLETED]
    assert ids == sorted(ids) and len(set(ids)) == len(ids)
    assert all(e.plan_index == -1 for e in evs)
    last = targets[-1]
    assert last.support == Support.DOUBLE and last.contact == (True, True)
    left, right = last.feet
    assert left.yaw == pytest.approx(right.yaw)
    np.testing.assert_allclose(left.position - right.position, [0.0, 2 * L, 0.0], atol=1e-9)
    assert np.linalg.norm(last.com_velocity) < 0.02  # settling over the feet midpoint
    assert left.position[0] > 0.9
    assert not events(targets[-100:])  # standing still


def test_swing_foot_follows_its_trajectory_and_the_stance_foot_stays():
    wpg = make()
    run(wpg, 0.0, 0.1)
    wpg.set_velocity_command(0.3, 0.0, 0.0, 0.1)
    targets = run(wpg, 0.1, 2.0)
    started = next(e for e in events(targets) if e.status == STARTED)
    completed = next(e for e in events(targets) if e.status == COMPLETED)
    swing = [t for t in targets if started.t < t.t < completed.t]
    side = started.side
    assert all(t.contact[side] is False and t.contact[1 - side] is True for t in swing)
    assert max(t.feet[side].position[2] for t in swing) == pytest.approx(0.06, abs=2e-3)
    for t in swing:
        np.testing.assert_allclose(t.feet[1 - side].velocity, 0.0)
    after = next(t for t in targets if t.t >= completed.t)
    np.testing.assert_allclose(after.feet[side].position, completed.commanded.position, atol=1e-9)
    record = after.to_record()
    assert record.quat_base.shape == (4,) and record.contact == after.contact
    np.testing.assert_allclose(record.feet[side].pose.position, completed.commanded.position)


def test_the_reference_announces_each_contact_change_before_it_happens():
    """The look-ahead of the contact schedule: at every tick, the flags and the time until they
    change match what the following ticks then do (lift-off and touch-down alike)."""
    _, targets = walk_then_stop(3.0, 6.0)
    records = [t.to_record() for t in targets]
    changes = [k for k in range(1, len(records)) if records[k].contact != records[k - 1].contact]
    assert len(changes) >= 8  # lift-offs and touch-downs of several steps
    announced = 0
    for k in range(len(records) - 1):
        r = records[k]
        if np.isinf(r.contact_change_in):  # nothing planned: standing (until a command comes)
            assert r.contact == (True, True) and r.upcoming_contact == r.contact, k
            continue
        later = next(c for c in changes if c > k)
        announced += 1
        assert r.upcoming_contact == records[later].contact, k
        # the change falls within the tick it was announced for (DT steps of this test)
        assert records[later].t - DT - 1e-9 <= r.t + r.contact_change_in <= records[later].t + 1e-9
    assert announced > len(records) // 3  # walking: the next change is always known
    assert np.isinf(records[-1].contact_change_in) and records[-1].next_contact is None


def test_explicit_plan_is_validated_then_executed():
    wpg = make()
    run(wpg, 0.0, 0.1)
    plan = [
        Footstep(RIGHT, np.array([0.2, -L, 0.0]), 0.0, 0.05, 0.6, 0.4),
        Footstep(LEFT, np.array([0.4, L, 0.0]), 0.0, 0.05, 0.6, 0.2),
        Footstep(RIGHT, np.array([0.4, -L, 0.0]), 0.0, 0.05, 0.6, 0.2),
    ]
    bad = [plan[0], replace(plan[1], position=np.array([0.9, L, 0.0]))]
    problems = wpg.set_footstep_plan(bad, 0.1)
    assert [i for i, _ in problems] == [1] and "out of reach" in problems[0][1]
    assert wpg.schedule.steps == ()  # rejected: still standing
    assert wpg.set_footstep_plan(plan, 0.1) == []
    done = [e for e in events(run(wpg, 0.1, 4.0)) if e.status == COMPLETED]
    assert [e.plan_index for e in done] == [0, 1, 2]
    for e, step in zip(done, plan, strict=True):
        np.testing.assert_allclose(e.commanded.position, step.position)


def test_a_plan_moving_the_step_in_the_air_retargets_the_swing_and_the_mpc():
    """A correction of the swinging step (thesis ch. 4), handed over mid-swing as the plan from
    its start: the sole lands on the moved foothold from a continuous swing, the step keeps its
    id, and the CoM plan (eq. 3.4) puts the ZMP over the moved foothold; a walk without it does
    neither."""
    plan = [
        Footstep(RIGHT, np.array([0.2, -L, 0.0]), 0.0, 0.05, 0.6, 0.4),
        Footstep(LEFT, np.array([0.4, L, 0.0]), 0.0, 0.05, 0.6, 0.2),
        Footstep(RIGHT, np.array([0.4, -L, 0.0]), 0.0, 0.05, 0.6, 0.2),
    ]
    moved = [replace(plan[0], position=np.array([0.24, -L - 0.03, 0.0])), *plan[1:]]
    walks = []
    for correct in (False, True):
        wpg = make()
        run(wpg, 0.0, 0.1)
        assert wpg.set_footstep_plan(plan, 0.1) == []
        targets = run(wpg, 0.1, 0.8)  # the right swing: 0.5 .. 1.1 s
        if correct:
            assert wpg.set_footstep_plan(moved, 0.1) == []  # from the plan's start
        walks.append(targets + run(wpg, 0.8, 2.0))
    plain, corrected = ({round(t.t, 6): t for t in w} for w in walks)
    swing = [corrected[round(k * DT, 6)].feet[RIGHT] for k in range(79, 113)]  # to 1.12 s
    steps = [
        np.linalg.norm(b.position - a.position) for a, b in zip(swing, swing[1:], strict=False)
    ]
    assert max(steps) < 0.02  # continuous: no jump at the hand-over (0.79 -> 0.8 s) nor landing
    np.testing.assert_allclose(swing[-4].position[:2], moved[0].position[:2], atol=1e-3)  # 1.09 s
    np.testing.assert_allclose(corrected[1.2].feet[RIGHT].position, moved[0].position, atol=1e-9)
    np.testing.assert_allclose(plain[1.2].feet[RIGHT].position, plan[0].position, atol=1e-9)
    right = [e for e in events(walks[1]) if e.side == RIGHT]
    assert [e.status for e in right[:2]] == [STARTED, COMPLETED]
    assert right[0].step_id == right[1].step_id  # the same step of the walk
    np.testing.assert_allclose(right[1].commanded.position, moved[0].position)
    # the CoM plan re-made after the hand-over: the ZMP in the right stance (1.3 .. 1.9 s)
    for t in (0.85, 1.0):
        a, b = plain[t].com.plan, corrected[t].com.plan
        stance = (b.t >= 1.35) & (b.t <= 1.85)
        assert stance.sum() >= 3 and np.array_equal(a.t, b.t)
        shift = b.zmp[stance] - a.zmp[stance]
        np.testing.assert_allclose(shift.mean(axis=0), [0.04, -0.03], atol=0.01)
    zmp = [corrected[round(t, 6)].zmp - plain[round(t, 6)].zmp for t in np.arange(1.4, 1.8, DT)]
    np.testing.assert_allclose(np.mean(zmp, axis=0)[:2], [0.04, -0.03], atol=0.01)


def test_touch_down_reanchors_the_plan_on_the_measured_sole():
    """§3.3.1: the plan continues from where the sole really landed (support-foot frame)."""
    wpg = make()
    run(wpg, 0.0, 0.1)
    plan = [
        Footstep(RIGHT, np.array([0.2, -L, 0.0]), 0.0, 0.05, 0.6, 0.4),
        Footstep(LEFT, np.array([0.4, L, 0.0]), 0.0, 0.05, 0.6, 0.2),
    ]
    wpg.set_footstep_plan(plan, 0.1)
    touch_down = wpg.schedule.step_times(0)[1]
    offset = np.array([0.03, -0.01, 0.05])  # e.g. a 5 cm stair the planner did not know

    def soles(t):
        return LEFT0, FootPose(plan[0].position + offset, 0.0)

    targets = run(wpg, 0.1, touch_down + 0.05, soles=soles)
    assert wpg.schedule.steps[0].position == pytest.approx(plan[1].position + offset)
    # the CoM height follows the higher stance within the next step (eq. 3.9 profile)
    targets += run(wpg, touch_down + 0.05, touch_down + 1.2)
    assert targets[-1].com_position[2] == pytest.approx(0.92 + 0.05, abs=1e-6)
    # ... continuously: the re-anchored profile starts where the one in force was (no 2.5 cm
    # jump to the soles' mean height at the touch-down); 5 cm in ~0.8 s is ~1.2 mm per 10 ms
    assert np.max(np.abs(np.diff([t.com_position[2] for t in targets]))) < 2e-3


def test_turning_command_turns_the_base():
    wpg = make()
    run(wpg, 0.0, 0.1)
    wpg.set_velocity_command(0.0, 0.0, 0.3, 0.1)
    targets = run(wpg, 0.1, 6.0)
    yaw = np.unwrap([t.base_yaw for t in targets])
    assert yaw[-1] > 1.0
    assert events(targets)[0].side == LEFT  # turning left opens with the left foot
