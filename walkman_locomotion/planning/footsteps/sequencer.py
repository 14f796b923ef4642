"""The walking timeline: which footsteps are walked, when each lifts off and lands (thesis §3.2.1).

`FootstepSequencer` is the footstep planner node's algorithm. It owns the rolling footstep
generation from a velocity command (eq. 3.6, `FootstepGenerator`), the validation of explicit
footstep plans (`validate_footsteps`) and the timing: an *active plan* is the list of steps from
its start time t0 on (the last touch-down, or the instant walking starts from standing), each with
its transfer (double support) and swing durations, so that step i lifts off and lands at the
times of `ContactSchedule.step_times(i)` built from t0. The MPC planner node walks exactly that
plan with the same schedule arithmetic; it never generates footsteps itself.

Rules:
- A new velocity command replaces the steps that have not lifted off; a step in the air is kept.
  While the command is non-zero the plan rolls: at every touch-down n_steps new steps are
  generated from the *measured* landed sole (§3.3.1, support-foot relative: no global
  localization) and the plan restarts there. A zero command walks the (at most two) steps that
  put the feet side by side and stops in double support; standing, a zero command does nothing.
- An explicit plan replaces the velocity command the same way (steps not lifted off), if
  `validate_footsteps` accepts it against the stance it will start from; it is then walked as
  given. The latest *distinct* velocity command wins again (re-sent identical ones are ignored).
- Velocity commands are checked at the boundary: NaN / inf are rejected (the previous command is
  kept), values beyond the configured speeds are clamped; both are reported as messages.
- A foothold correction (/footstep_corrections, thesis ch. 4) adjusts one step not yet landed of
  whatever plan is walked, clamped to reach (`corrections.merge_correction`), and keeps the
  velocity command: ADJUSTED (by how much, what was clamped) or REJECTED (landed, in the air
  within `corrections.lock_time` of its touch-down or with a timing change, unknown index, side,
  invalid values). The step in the air keeps its timing; the MPC planner retargets its swing.
  An adopted correction is pinned to its step: the plan re-generated at a touch-down keeps it; a
  new command or plan drops the pins.

Each input returns a `SequencerUpdate`: the new active plan to publish (if it changed), footstep
statuses (STARTED at lift-off, COMPLETED at touch-down with the measured sole, REJECTED with the
reason, ADJUSTED with the pose adopted) and human-readable notes for the node's log.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.footsteps.contact_schedule import ContactSchedule, FootPose
from walkman_locomotion.planning.footsteps.corrections import (
    CorrectionBook,
    CorrectionConfig,
    refusal,
)
from walkman_locomotion.planning.footsteps.velocity import (
    Footstep,
    FootstepConfig,
    FootstepGenerator,
    validate_footsteps,
)
from walkman_locomotion.planning.plan_messages import plan_record, status_record, steps_from_plan
from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.records import (
    COMPLETED,
    LEFT,
    REJECTED,
    RIGHT,
    STARTED,
    FootstepCorrectionRecord,
    FootstepPlanRecord,
    FootstepStatusRecord,
    VelocityCommandRecord,
)
from walkman_msgs_py.validation import validate_footstep_correction, validate_velocity_command


@dataclass(frozen=True)
class FootstepSequencerConfig:
    """Footstep planner parameters: the footstep model and the velocity command limits.

    The limits must keep a straight step within reach (speed x step duration < the reach of
    `footsteps`), so clamped commands give feasible plans. `start_delay` (one MPC knot) lets the
    plan reach the MPC planner and enter its horizon before the first double support begins.
    """

    footsteps: FootstepConfig = field(default_factory=FootstepConfig)
    corrections: CorrectionConfig = field(default_factory=CorrectionConfig)
    max_forward_speed: float = 0.35  # [m/s] vx
    max_backward_speed: float = 0.15  # [m/s] -vx
    max_lateral_speed: float = 0.15  # [m/s] |vy|
    max_yaw_rate: float = 0.35  # [rad/s] |wz|
    start_delay: float = 0.1  # [s] a plan from standing starts this long after its command

    def __post_init__(self) -> None:
        """Reject non-positive limits and limits beyond the footstep reach."""
        fc, T = self.footsteps, self.footsteps.step_duration
        reach = {
            "max_forward_speed": fc.max_step_forward,
            "max_backward_speed": fc.max_step_backward,
            "max_lateral_speed": fc.max_step_lateral,
            "max_yaw_rate": fc.max_yaw_step,
        }
        if not 0.0 <= self.start_delay <= 1.0:
            raise ConfigError(f"start_delay = {self.start_delay} s: expected in [0, 1]")
        for name, limit in reach.items():
            value = getattr(self, name)
            if not 0.0 < value * T < limit:
                raise ConfigError(
                    f"FootstepSequencerConfig.{name} = {value}: expected > 0 and x "
                    f"step duration {T} s < {limit} (the footstep reach)"
                )


@dataclass(frozen=True)
class SequencerUpdate:
    """What an input changed.

    Attributes:
        plan: the new active plan to publish (odom, stamp = its start time), or None.
        statuses: footstep events, in time order.
        notes: warnings for the log (rejected or clamped input), empty when all was well.
    """

    plan: FootstepPlanRecord | None = None
    statuses: tuple[FootstepStatusRecord, ...] = ()
    notes: tuple[str, ...] = ()


def _clamp_notes(raw: VelocityCommandRecord, out: VelocityCommandRecord) -> tuple[str, ...]:
    return tuple(
        f"cmd_vel.{k} = {getattr(raw, k):g} clamped to {getattr(out, k):g}"
        for k in ("vx", "vy", "wz")
        if getattr(raw, k) != getattr(out, k)
    )


class FootstepSequencer:
    """Active plan, step timeline and footstep statuses (see the module docstring).

    Attributes:
        config: parameters.
        command: the current (clamped) velocity command; zero when walking an explicit plan.
        t0: time of the last touch-down, or of the start from standing [s].
        stance: (left, right) sole poses at t0 (the landed one measured), odom.
        steps: the steps still to land, from t0 on (the first may be in the air).
        explicit: the active plan came from /footsteps (it does not roll).
    """

    config: FootstepSequencerConfig
    command: VelocityCommandRecord
    t0: float
    stance: tuple[FootPose, FootPose] | None
    steps: tuple[Footstep, ...]
    explicit: bool

    def __init__(self, config: FootstepSequencerConfig) -> None:
        """Stand, with a zero command, until the first input gives the soles."""
        fc = config.footsteps
        self.config = config
        self.command = VelocityCommandRecord()
        self.t0 = 0.0
        self.stance = None
        self.steps = ()
        self.explicit = False
        self._generator = FootstepGenerator(fc)
        self._raw: VelocityCommandRecord | None = None
        self._offset = 0  # index of steps[0] in the published active plan
        self._started = False  # steps[0] has lifted off (STARTED sent)
        self._late = False  # steps[0]'s touch-down is due and waits for its contact
        self._book = CorrectionBook()  # walk-wide step numbers, pinned corrections
        origin = FootPose(np.zeros(3))
        self._schedule = ContactSchedule.from_footsteps(
            0.0, origin, origin, (), fc.foot_rectangle, 0.0, fc.final_transfer_duration
        )

    @property
    def walking(self) -> bool:
        """A step remains to be walked."""
        return bool(self.steps)

    @property
    def next_event(self) -> float:
        """Time of the next lift-off or touch-down [s] (+inf standing): `update` matters then."""
        if not self.steps:
            return float("inf")
        lift_off, touch_down = self._schedule.step_times(0)
        return touch_down if self._started else lift_off

    # -- inputs ----------------------------------------------------------------------------------

    def velocity(
        self, raw: VelocityCommandRecord, t: float, soles: tuple[FootPose, FootPose]
    ) -> SequencerUpdate:
        """A /cmd_vel message at t [s] with the current (left, right) soles (odom)."""
        try:
            validate_velocity_command(raw)
        except ContractError as e:
            c = self.command
            return SequencerUpdate(
                notes=(f"cmd_vel rejected: {e}; keeping vx={c.vx:g} vy={c.vy:g} wz={c.wz:g}",)
            )
        if raw == self._raw:  # the commander re-sends its command periodically
            return SequencerUpdate()
        cfg = self.config
        clamped = VelocityCommandRecord(
            float(np.clip(raw.vx, -cfg.max_backward_speed, cfg.max_forward_speed)),
            float(np.clip(raw.vy, -cfg.max_lateral_speed, cfg.max_lateral_speed)),
            float(np.clip(raw.wz, -cfg.max_yaw_rate, cfg.max_yaw_rate)),
        )
        notes = _clamp_notes(raw, clamped)
        self._raw = raw
        if clamped == self.command and not self.explicit:
            return SequencerUpdate(notes=notes)
        self.command, self.explicit = clamped, False
        self._book.pins.clear()
        return replace(self._regenerate(t, soles), notes=notes)

    def footsteps(
        self, plan: FootstepPlanRecord, t: float, soles: tuple[FootPose, FootPose]
    ) -> SequencerUpdate:
        """A /footsteps plan at t [s]: adopted if feasible from its start stance, else REJECTED."""
        fc = self.config.footsteps
        try:
            steps = steps_from_plan(plan, soles, fc, first_transfer=not self.walking)
        except ContractError as e:
            return self._reject(t, plan, 0, str(e))
        if not steps:
            return self._reject(t, plan, 0, "the plan has no steps")
        kept, stance = self._kept(t) if self.walking else ([], soles)
        problems = validate_footsteps(steps, stance, fc)
        if problems:
            reason = "; ".join(f"step {i}: {r}" for i, r in problems)
            return self._reject(t, plan, problems[0][0], reason, steps)
        if not self.walking:
            self._restart(max(t + self.config.start_delay, plan.t), soles)
        self.command, self.explicit = VelocityCommandRecord(), True
        self._book.pins.clear()
        return self._activate(kept + steps, t)

    def correction(
        self, rec: FootstepCorrectionRecord, t: float, soles: tuple[FootPose, FootPose]
    ) -> SequencerUpdate:
        """A /footstep_corrections message at t [s]: merged into the active plan, else REJECTED.

        Its step is found by walk number (`CorrectionBook`), so it may come from an earlier plan;
        the step in the air is taken until `corrections.lock_time` before its touch-down.
        """
        in_air = (t, self._schedule.step_times(0)[1]) if self._lifted_off(t) else None
        try:
            validate_footstep_correction(rec)
            lock_time = self.config.corrections.lock_time
            k, number = self._book.target(rec, self.steps, in_air, lock_time)
        except ContractError as e:
            status, note = refusal(t, rec, str(e))
            return SequencerUpdate(statuses=(status,), notes=(note,))
        assert self.stance is not None
        fc = self.config.footsteps
        steps, status, notes = self._book.adopt(rec, k, number, self.steps, self.stance, fc, t)
        self.steps, self._offset = steps, 0
        self._rebuild()
        return SequencerUpdate(plan_record(self.t0, self.steps), (status,), notes)

    def update(
        self,
        t: float,
        soles: tuple[FootPose, FootPose],
        contact: tuple[bool, bool] | None = None,
    ) -> SequencerUpdate:
        """Advance the timeline to t [s] with the measured soles (odom) and contact (F/T).

        A due touch-down waits for its contact with `footsteps.late_touchdown_speed`, the MPC
        planner's rule, and then happens at t.
        """
        if self.stance is None:
            self.t0, self.stance = t, soles
        statuses: list[FootstepStatusRecord] = []
        plan = None
        while self.steps:
            step = self.steps[0]
            lift_off, touch_down = self._schedule.step_times(0)
            if not self._started and t >= lift_off:
                statuses.append(status_record(lift_off, STARTED, self._offset, step))
                self._started = True
            if t < touch_down:
                break
            if self.config.footsteps.waits_for_contact(
                touch_down, t, None if contact is None else contact[step.side]
            ):
                self._late = True
                break
            if self._late:  # it waited: it lands now (contact, or as deep as it goes)
                touch_down, self._late = t, False
            landed = soles[step.side]
            statuses.append(status_record(touch_down, COMPLETED, self._offset, step, landed))
            self._book.touch_down(touch_down)
            stance = list(self.stance)
            stance[step.side] = landed  # §3.3.1: the rest is relative to the measured landing
            self.t0, self.stance = touch_down, (stance[LEFT], stance[RIGHT])
            self.steps, self._offset, self._started = self.steps[1:], self._offset + 1, False
            self._rebuild()
            if not self.explicit and self._nonzero():
                plan = self._regenerate(t, soles, 1 - step.side).plan
                plan = self._pinned() or plan
        return SequencerUpdate(plan, tuple(statuses))

    # -- internals -------------------------------------------------------------------------------

    def _nonzero(self) -> bool:
        c = self.command
        return bool(c.vx or c.vy or c.wz)

    def _pinned(self) -> FootstepPlanRecord | None:
        """Re-apply the pinned corrections to a re-generated plan; the merged plan, if any."""
        assert self.stance is not None
        steps = self._book.reapply(self.steps, self.stance, self.config.footsteps)
        if steps is None:
            return None
        self.steps = steps
        self._rebuild()
        return plan_record(self.t0, self.steps)

    def _lifted_off(self, t: float) -> bool:
        """steps[0] has lifted off by t [s]."""
        return bool(self.steps) and (self._started or t >= self._schedule.step_times(0)[0])

    def _restart(self, t: float, soles: tuple[FootPose, FootPose]) -> None:
        """Start from standing at t on the measured soles."""
        self.t0, self.stance, self.steps, self._started = t, soles, (), False

    def _kept(self, t: float) -> tuple[list[Footstep], tuple[FootPose, FootPose]]:
        """The step in the air at t (if any) and the stance once it has landed."""
        assert self.stance is not None
        if not self.steps or t < self._schedule.step_times(0)[0]:
            return [], self.stance
        s = list(self.stance)
        s[self.steps[0].side] = self.steps[0].pose
        return [self.steps[0]], (s[LEFT], s[RIGHT])

    def _regenerate(
        self, t: float, soles: tuple[FootPose, FootPose], side: int | None = None
    ) -> SequencerUpdate:
        """Steps for the current command from t0 on, the step in the air kept.

        Args:
            t: now [s].
            soles: measured soles, used when starting from standing.
            side: the foot to move next right after a touch-down (None: from the plan).
        """
        c = self.command
        if not self.walking and side is None:
            if not self._nonzero():
                return SequencerUpdate()
            self._restart(t + self.config.start_delay, soles)
            first = LEFT if (c.vy > 0.0 or (c.vy == 0.0 and c.wz > 0.0)) else RIGHT
            return self._activate(
                self._generator.generate((c.vx, c.vy, c.wz), first, *soles, first_step=True), t
            )
        kept, stance = self._kept(t)
        if kept:
            side = 1 - kept[0].side
        elif self.steps:
            side = self.steps[0].side
        # walking: self.steps holds a step; standing: the caller named the side (else returned)
        assert side is not None, "the side to move next is known here"
        new = self._generator.generate((c.vx, c.vy, c.wz), side, *stance)
        if not kept and new and self.steps:  # keep the double support in progress
            new[0] = replace(new[0], transfer_duration=self.steps[0].transfer_duration)
        return self._activate(kept + new, t)

    def _activate(self, steps: list[Footstep], t: float) -> SequencerUpdate:
        """Make `steps` (from t0 on) the active plan; a kept first step stays STARTED.

        A first step still on the ground lifts off no earlier than t + min_transfer_duration:
        its double support is extended rather than its lift-off put in the past.
        """
        in_air = bool(
            steps
            and self.steps
            and steps[0] is self.steps[0]
            and t >= self._schedule.step_times(0)[0]
        )
        if not in_air:
            self._started = False
            earliest = t - self.t0 + self.config.footsteps.min_transfer_duration
            if steps and steps[0].transfer_duration < earliest:
                steps = [replace(steps[0], transfer_duration=earliest), *steps[1:]]
        self.steps, self._offset = tuple(steps), 0
        self._rebuild()
        return SequencerUpdate(plan_record(self.t0, self.steps))

    def _rebuild(self) -> None:
        assert self.stance is not None
        fc = self.config.footsteps
        self._schedule = ContactSchedule.from_footsteps(
            self.t0, *self.stance, self.steps, fc.foot_rectangle, 0.0, fc.final_transfer_duration
        )

    def _reject(
        self,
        t: float,
        plan: FootstepPlanRecord,
        index: int,
        reason: str,
        steps: list[Footstep] | None = None,
    ) -> SequencerUpdate:
        side = int(plan.steps[index].side) if index < len(plan.steps) else LEFT
        step = steps[index] if steps else Footstep(side, np.zeros(3), 0.0, 0.0, 0.0, 0.0)
        note = f"footstep plan of {len(plan.steps)} steps ({plan.frame_id}) rejected: {reason}"
        return SequencerUpdate(
            statuses=(status_record(t, REJECTED, index, step, reason=reason),), notes=(note,)
        )


__all__ = ["FootstepSequencer", "FootstepSequencerConfig", "SequencerUpdate"]
