"""FootstepSequencer: rolling eq. 3.6 plans, timing, statuses, input checks, the MPC's timeline."""

from __future__ import annotations

import math

import numpy as np
import pytest

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.footsteps.contact_schedule import FootPose
from walkman_locomotion.planning.footsteps.sequencer import (
    FootstepSequencer,
    FootstepSequencerConfig,
)
from walkman_locomotion.planning.footsteps.velocity import FootstepConfig
from walkman_locomotion.planning.plan_messages import (
    footstep_from_record,
    quat_from_yaw,
    yaw_from_quat,
)
from walkman_locomotion.planning.walking_pattern import (
    WalkingPatternConfig,
    WalkingPatternGenerator,
)
from walkman_msgs_py.records import (
    COMPLETED,
    LEFT,
    REJECTED,
    RIGHT,
    STARTED,
    FootstepPlanRecord,
    FootstepRecord,
    Pose,
    VelocityCommandRecord,
)

FC = FootstepConfig(half_foot_distance=0.181)
L = FC.half_foot_distance
T_STEP = FC.step_duration
DT = 0.001


def stance(x: float = 0.0, yaw: float = 0.0) -> list[FootPose]:
    c, s = math.cos(yaw), math.sin(yaw)
    return [
        FootPose(np.array([x - s * L, c * L, 0.0]), yaw),
        FootPose(np.array([x + s * L, -c * L, 0.0]), yaw),
    ]


class Walker:
    """Drives a sequencer at 1 kHz with perfect tracking: soles land where commanded (+ offset)."""

    def __init__(
        self, config: FootstepSequencerConfig | None = None, landing_offset: float = 0.0
    ) -> None:
        self.seq = FootstepSequencer(
            config or FootstepSequencerConfig(footsteps=FC, start_delay=0.0)
        )
        self.soles = stance()
        self.t = 0.0
        self.plans: list[FootstepPlanRecord] = []
        self.statuses = []
        self.offset = np.array([landing_offset, 0.0, 0.0])

    def absorb(self, update) -> None:  # noqa: ANN001
        if update.plan is not None:
            self.plans.append(update.plan)
        self.statuses += list(update.statuses)

    def command(self, vx: float = 0.0, vy: float = 0.0, wz: float = 0.0):  # noqa: ANN201
        update = self.seq.velocity(VelocityCommandRecord(vx, vy, wz), self.t, tuple(self.soles))
        self.absorb(update)
        return update

    def run(self, duration: float) -> None:
        for _ in range(int(round(duration / DT))):
            self.t = round(self.t + DT, 9)
            # the sole lands at its command the tick of its touch-down, before the planner looks
            for step, (_, land) in self._timeline():
                if self.t - DT < land <= self.t + 1e-9:
                    self.soles[step.side] = FootPose(step.position + self.offset, step.yaw)
            self.absorb(self.seq.update(self.t, tuple(self.soles)))

    def _timeline(self):  # noqa: ANN202
        sched = self.seq._schedule  # the sequencer's own timing
        return [(s, sched.step_times(i)) for i, s in enumerate(self.seq.steps)]

    def completed(self) -> list:
        return [s for s in self.statuses if s.status == COMPLETED]


def test_standing_with_a_zero_command_plans_nothing() -> None:
    w = Walker()
    assert w.command().plan is None
    w.run(1.0)
    assert not w.plans and not w.statuses and not w.seq.walking


def test_forward_command_starts_a_rolling_plan_from_standing() -> None:
    w = Walker()
    w.t = 2.0
    update = w.command(vx=0.3)
    plan = update.plan
    assert plan is not None and plan.t == 2.0 and plan.frame_id == "odom"
    assert len(plan.steps) == FC.n_steps
    assert plan.steps[0].side == RIGHT  # vy = wz = 0: the right foot first
    assert plan.steps[0].transfer_duration == FC.first_transfer_duration
    assert all(
        s.swing_duration == FC.swing_duration and s.transfer_duration > 0 for s in plan.steps
    )
    x = [s.pose.position[0] for s in plan.steps]
    np.testing.assert_allclose(np.diff(x), 0.3 * T_STEP, atol=1e-12)  # eq. 3.6: M = v T_step
    np.testing.assert_allclose([abs(s.pose.position[1]) for s in plan.steps], L, atol=1e-12)


def test_a_plan_from_standing_starts_one_mpc_knot_after_its_command() -> None:
    w = Walker(FootstepSequencerConfig(footsteps=FC))  # default start_delay
    w.t = 2.0
    assert w.command(vx=0.3).plan.t == pytest.approx(2.1)
    plan = _explicit([0.2])
    w2 = Walker(FootstepSequencerConfig(footsteps=FC))
    assert w2.seq.footsteps(plan, 1.0, tuple(w2.soles)).plan.t == pytest.approx(1.1)
    w.run(0.55)  # lift-off at 2.1 + 0.4
    assert [round(s.t, 6) for s in w.statuses] == [2.5]


def test_statuses_follow_the_schedule_and_the_plan_rolls_from_each_landing() -> None:
    w = Walker(landing_offset=0.01)  # every foot lands 1 cm ahead of its command
    w.command(vx=0.3)
    w.run(1.9)
    started = [s for s in w.statuses if s.status == STARTED]
    done = w.completed()
    assert [round(s.t, 6) for s in started] == [0.4, 1.2]
    assert [round(s.t, 6) for s in done] == [1.0, 1.8]
    assert [s.side for s in done] == [RIGHT, LEFT]
    np.testing.assert_allclose(done[0].measured.position[0] - done[0].commanded.position[0], 0.01)
    # after each touch-down a new plan starts there, relative to the measured landing (§3.3.1)
    starts = [round(p.t, 6) for p in w.plans]
    assert starts == [0.0, 1.0, 1.8]
    landed = done[0].measured.position[0]
    assert w.plans[1].steps[0].pose.position[0] == pytest.approx(landed + 0.3 * T_STEP)


def test_zero_command_stops_side_by_side_in_double_support() -> None:
    w = Walker()
    w.command(vx=0.3)
    w.run(3.0)
    w.command()
    w.run(3.0)
    assert not w.seq.walking
    left, right = w.soles
    assert left.position[0] == pytest.approx(right.position[0], abs=1e-9)
    assert left.position[1] - right.position[1] == pytest.approx(2 * L, abs=1e-9)
    n = len(w.completed())
    w.run(2.0)
    assert len(w.completed()) == n  # it stays standing


def test_a_command_change_keeps_the_step_in_the_air() -> None:
    w = Walker()
    w.command(vx=0.3)
    w.run(0.7)  # the first step is in the air (0.4 .. 1.0 s)
    in_air = w.seq.steps[0]
    update = w.command(vx=0.1)
    assert update.plan is not None and update.plan.t == 0.0
    np.testing.assert_allclose(update.plan.steps[0].pose.position, in_air.position)
    assert update.plan.steps[1].pose.position[0] == pytest.approx(in_air.position[0] + 0.1 * T_STEP)
    w.run(0.4)
    assert [s.status for s in w.statuses].count(STARTED) == 1  # no second STARTED for the same step


def test_nan_and_infinite_commands_are_rejected_and_the_walk_goes_on() -> None:
    w = Walker()
    w.command(vx=0.3)
    w.run(0.5)
    for bad in (
        VelocityCommandRecord(math.nan, 0.0, 0.0),
        VelocityCommandRecord(0.0, math.inf, 0.0),
        VelocityCommandRecord(0.0, 0.0, -math.inf),
    ):
        update = w.seq.velocity(bad, w.t, tuple(w.soles))
        assert update.plan is None and len(update.notes) == 1 and "rejected" in update.notes[0]
    assert w.seq.command == VelocityCommandRecord(0.3, 0.0, 0.0)
    w.run(2.0)
    assert len(w.completed()) >= 2


def test_absurd_commands_are_clamped_to_feasible_steps() -> None:
    config = FootstepSequencerConfig(footsteps=FC, start_delay=0.0)
    w = Walker(config)
    update = w.command(vx=100.0, wz=-50.0)
    assert update.notes == ("cmd_vel.vx = 100 clamped to 0.35", "cmd_vel.wz = -50 clamped to -0.35")
    assert w.seq.command == VelocityCommandRecord(
        config.max_forward_speed, 0.0, -config.max_yaw_rate
    )
    assert w.command(vx=100.0, wz=-50.0) == type(update)()  # re-sent: nothing new, no new note


def test_speed_limits_must_stay_within_the_footstep_reach() -> None:
    with pytest.raises(ConfigError, match="max_forward_speed"):
        FootstepSequencerConfig(footsteps=FC, max_forward_speed=FC.max_step_forward / T_STEP)
    with pytest.raises(ConfigError, match="max_yaw_rate"):
        FootstepSequencerConfig(footsteps=FC, max_yaw_rate=0.0)


def _explicit(xs: list[float], frame: str = "odom", swing: float = 0.0) -> FootstepPlanRecord:
    steps = tuple(
        FootstepRecord(
            RIGHT if i % 2 == 0 else LEFT,
            Pose(np.array([x, -L if i % 2 == 0 else L, 0.0]), quat_from_yaw(0.0)),
            0.0,
            swing,
            0.0,
        )
        for i, x in enumerate(xs)
    )
    return FootstepPlanRecord(0.0, frame, steps)


def test_feasible_footstep_plan_is_walked_as_given() -> None:
    w = Walker()
    update = w.seq.footsteps(_explicit([0.2, 0.4, 0.4]), w.t, tuple(w.soles))
    w.absorb(update)
    assert not update.statuses and update.plan is not None
    assert update.plan.steps[0].transfer_duration == FC.first_transfer_duration  # from standing
    w.run(4.0)
    done = w.completed()
    assert [round(s.commanded.position[0], 6) for s in done] == [0.2, 0.4, 0.4]
    assert [s.step_index for s in done] == [0, 1, 2]  # indices in the plan as received
    assert len(w.plans) == 1  # an explicit plan does not roll


def test_a_sole_relative_plan_is_anchored_on_that_sole() -> None:
    w = Walker()
    rel = FootstepPlanRecord(
        0.0, "l_sole", (FootstepRecord(RIGHT, Pose(np.array([0.2, -2 * L, 0.0]))),)
    )
    update = w.seq.footsteps(rel, w.t, tuple(w.soles))
    np.testing.assert_allclose(update.plan.steps[0].pose.position, [0.2, -L, 0.0], atol=1e-12)


@pytest.mark.parametrize(
    "plan, reason",
    [
        (_explicit([0.6]), "out of reach"),
        (
            FootstepPlanRecord(
                0.0, "odom", (FootstepRecord(RIGHT, Pose(np.array([0.1, 0.25, 0.0]))),)
            ),
            "feet cross",
        ),
        (_explicit([0.2], swing=0.1), "too short"),
        (
            FootstepPlanRecord(
                0.0, "odom", (FootstepRecord(LEFT, Pose(np.array([math.nan, L, 0.0]))),)
            ),
            "non-finite",
        ),
        (FootstepPlanRecord(0.0, "base_link", (FootstepRecord(LEFT, Pose()),)), "frame_id"),
        (FootstepPlanRecord(0.0, "odom", ()), "no steps"),
    ],
)
def test_infeasible_plans_are_rejected_with_the_reason_and_the_walk_goes_on(
    plan, reason: str
) -> None:  # noqa: ANN001
    w = Walker()
    w.command(vx=0.2)
    w.run(0.5)
    steps_before = w.seq.steps
    update = w.seq.footsteps(plan, w.t, tuple(w.soles))
    assert update.plan is None and len(update.statuses) == 1
    status = update.statuses[0]
    assert status.status == REJECTED and reason in status.reason
    assert update.notes and reason in update.notes[0]
    assert w.seq.steps == steps_before and w.seq.command.vx == 0.2
    w.run(1.5)
    assert len(w.completed()) >= 2


def test_the_mpc_generator_walks_the_same_timeline() -> None:
    """Fed the active plans as the MPC node does, the generator lands each step at the same time."""
    w = Walker()
    gen = WalkingPatternGenerator(WalkingPatternConfig(footsteps=FC), 0.0, *w.soles)
    com = np.zeros((3, 3))
    com[0, 2] = 0.92
    events, pending = [], None
    w.command(vx=0.3, wz=0.2)
    for k in range(int(6.0 / DT)):
        if k == 3000:
            w.command()
        w.run(DT)
        target = gen.step(com, w.t, tuple(w.soles))
        com = np.stack([target.com_position, target.com_velocity, target.com_acceleration])
        events += [e for e in target.events if e.status == COMPLETED]
        for p in w.plans:
            pending = p
        w.plans.clear()
        if pending is not None and w.t >= pending.t:
            assert (
                gen.set_footstep_plan(
                    [footstep_from_record(s, FC) for s in pending.steps], pending.t
                )
                == []
            )
            pending = None
    done = w.completed()
    assert len(done) == len(events) >= 5
    for status, event in zip(done, events, strict=True):
        assert event.t == pytest.approx(status.t, abs=1e-9)
        np.testing.assert_allclose(
            event.commanded.position[:2], status.commanded.position[:2], atol=1e-9
        )
        assert event.commanded.yaw == pytest.approx(yaw_from_quat(status.commanded.quat), abs=1e-9)


def test_decision_instants_lie_half_a_period_off_the_grid() -> None:
    from walkman_locomotion.planning.footsteps.decisions import decision_instant

    ticks = [round(k * 0.001, 9) for k in range(1, 301)]
    due = [
        t for t, prev in zip(ticks[1:], ticks[:-1], strict=True) if decision_instant(t, prev, 0.1)
    ]
    assert due == [0.05, 0.15, 0.25]  # (n + 1/2) * 0.1 s, each once
    assert all(decision_instant(t, t - 0.001, 0.0) for t in ticks)  # period 0: every tick


def _late_walk(contact_delay: float | None) -> tuple[float, list, list, float]:
    """One right step of a plan; its sole's contact comes `contact_delay` s after its touch-down
    is due (None: contact not measured). Returns (due, sequencer statuses, generator events, the
    generator's swing sole height 50 ms after due)."""
    fc = FootstepConfig(half_foot_distance=0.181, late_touchdown_speed=0.4)  # depth 0.1: 0.25 s
    seq = FootstepSequencer(FootstepSequencerConfig(footsteps=fc, start_delay=0.0))
    soles = tuple(stance())
    plan = seq.footsteps(_explicit([0.2]), 0.0, soles).plan
    gen = WalkingPatternGenerator(WalkingPatternConfig(footsteps=fc), 0.0, *soles)
    assert gen.set_footstep_plan([footstep_from_record(s, fc) for s in plan.steps], plan.t) == []
    lift_off, due = seq._schedule.step_times(0)
    com = np.zeros((3, 3))
    com[0, 2] = 0.92
    statuses, events, z_late = [], [], math.nan
    for k in range(1, int(round((due + 0.6) / DT))):
        t = round(k * DT, 9)
        swinging = lift_off < t and (contact_delay is None or t < due + contact_delay)
        contact = None if contact_delay is None else (True, not swinging)
        statuses += [s for s in seq.update(t, soles, contact).statuses if s.status == COMPLETED]
        target = gen.step(com, t, soles, contact)
        events += [e for e in target.events if e.status == COMPLETED]
        if abs(t - (due + 0.05)) < 1e-9:
            z_late = float(target.feet[RIGHT].position[2])
            assert target.contact == ((True, False) if contact_delay else (True, True))
    return due, statuses, events, z_late


def test_a_late_touch_down_waits_for_its_contact_in_both_planners() -> None:
    """footsteps.late_touchdown_speed (blind steps down): a sole not in contact when its
    touch-down is due goes on down at that speed; sequencer and MPC generator both land it when
    its contact comes (at most depth / speed late), on the same tick."""
    due, statuses, events, z_late = _late_walk(0.1)
    assert [s.t for s in statuses] == [pytest.approx(due + 0.1)]
    assert [e.t for e in events] == [pytest.approx(due + 0.1)]
    assert z_late == pytest.approx(-0.4 * 0.05, abs=1e-6)  # 2 cm below its foothold
    due, statuses, events, _ = _late_walk(1.0)  # no ground within 10 cm: lands at 0.25 s
    assert [s.t for s in statuses] == [pytest.approx(due + 0.25)]
    assert [e.t for e in events] == [pytest.approx(due + 0.25)]
    due, statuses, events, z_late = _late_walk(None)  # contact not measured: on time
    assert [s.t for s in statuses] == [pytest.approx(due)] == [e.t for e in events]
    assert z_late == pytest.approx(0.0, abs=1e-9)
