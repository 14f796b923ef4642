"""Walking pattern generator: footsteps (3.6), MPC (3.4/3.7, 3.9), re-planning (3.10-3.11), swings.

`WalkingPatternGenerator.step(com_state, t, soles)` is the one call a planner node makes at its
rate; it returns a LocomotionTarget (CoM, ZMP, both soles with derivatives, contact flags, base
yaw) and the footstep events since the last call. Velocity commands regenerate the footsteps that
have not lifted off yet; an explicit footstep plan is validated first and replaces them. At each
touch-down the schedule is re-anchored on the landed sole, measured if given, so that tracking
is relative to the support foot (§3.3.1) and global drift does not accumulate in the plan.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.footsteps.contact_schedule import (
    ContactPhase,
    ContactSchedule,
    FootPose,
)
from walkman_locomotion.planning.footsteps.swing import FootTrajectoryPoint, SwingTrajectory
from walkman_locomotion.planning.footsteps.velocity import (
    Footstep,
    FootstepConfig,
    FootstepGenerator,
    validate_footsteps,
)
from walkman_locomotion.planning.lipm.footstep_mpc import FootstepMpc, FootstepMpcConfig
from walkman_locomotion.planning.lipm.height_profile import StepHeightProfile
from walkman_locomotion.planning.lipm.mpc import LipmMpc, LipmMpcConfig, MpcPlan
from walkman_locomotion.planning.lipm.replanning import Replanner, ReplanningConfig
from walkman_locomotion.planning.locomotion_target import FootstepEvent, LocomotionTarget
from walkman_locomotion.planning.support_polygon import rotation_2d
from walkman_msgs_py.records import COMPLETED, LEFT, RIGHT, STARTED


@dataclass(frozen=True)
class WalkingPatternConfig:
    """Composition of the planners' parameters."""

    footsteps: FootstepConfig = field(default_factory=FootstepConfig)
    mpc: LipmMpcConfig = field(default_factory=LipmMpcConfig)  # eq. 3.4-3.5
    footstep_mpc: FootstepMpcConfig = field(default_factory=FootstepMpcConfig)  # eq. 3.7-3.8
    replanning: ReplanningConfig = field(default_factory=ReplanningConfig)
    optimize_footsteps: bool = False  # use footstep_mpc instead of mpc
    retarget_margin: float = 0.0  # [m] a swing is retargeted when its foothold moves more
    # share of each swing the sole takes to get over its foothold (then it comes down vertically)
    swing_xy_fraction: float = 1.0

    def __post_init__(self) -> None:
        """Reject a swing_xy_fraction outside (0, 1]."""
        if not 0.0 < self.swing_xy_fraction <= 1.0:
            raise ConfigError(f"swing_xy_fraction={self.swing_xy_fraction}: expected in (0, 1]")

    @property
    def active_mpc(self) -> LipmMpcConfig:
        """The MPC configuration in use."""
        return self.footstep_mpc if self.optimize_footsteps else self.mpc


def _mean_angle(angles: Sequence[float]) -> float:
    """The circular mean of angles [rad]: the angle of the sum of their unit vectors."""
    return math.atan2(sum(math.sin(a) for a in angles), sum(math.cos(a) for a in angles))


class WalkingPatternGenerator:
    """Composes FootstepGenerator, (Footstep)LipmMpc, Replanner and swing trajectories.

    Attributes:
        config: parameters.
        schedule: the current contact schedule, from the last touch-down (or start) on.
    """

    config: WalkingPatternConfig
    schedule: ContactSchedule

    def __init__(
        self, config: WalkingPatternConfig, t: float, left: FootPose, right: FootPose
    ) -> None:
        """Stand in double support on (left, right) from t; the first step() plans from its CoM."""
        mpc = (
            FootstepMpc(config.footstep_mpc, config.footsteps)
            if config.optimize_footsteps
            else LipmMpc(config.mpc)
        )
        self.config = config
        self._generator = FootstepGenerator(config.footsteps)
        self._replanner = Replanner(config.replanning, mpc)
        self._command: np.ndarray | None = np.zeros(3)
        self._next_id = 0
        # per scheduled step: (running step id, index in an explicit plan or -1)
        self._meta: list[tuple[int, int]] = []
        self._anchor: tuple[float, FootPose, FootPose, np.ndarray | None] = (t, left, right, None)
        self._swing: SwingTrajectory | None = None
        self._last_t = t
        self._events: list[FootstepEvent] = []
        self._nominal = np.zeros((0, 2))
        self._profile: StepHeightProfile | None = None
        self._late_since: float | None = None  # a late touch-down's due time [s]
        self._rebuild([], [])

    # -- inputs ----------------------------------------------------------------------------------

    def set_velocity_command(self, vx: float, vy: float, wz: float, t: float) -> None:
        """Walk at (vx, vy) [m/s] and turn at wz [rad/s] in the heading frame; zero stops.

        Steps not yet lifted off are regenerated (eq. 3.6); a zero command ends with the feet side
        by side in double support.

        Args:
            vx: forward velocity [m/s].
            vy: lateral velocity [m/s].
            wz: yaw rate [rad/s].
            t: time of the command [s].
        """
        self._command = np.array([vx, vy, wz], dtype=float)
        kept, left, right, swing_side, standing = self._prepare(t)
        if swing_side is None:
            swing_side = LEFT if (vy > 0.0 or (vy == 0.0 and wz > 0.0)) else RIGHT
        new = self._generator.generate((vx, vy, wz), swing_side, left, right, first_step=standing)
        if not kept and not standing and new and self.schedule.steps:
            new[0] = replace(new[0], transfer_duration=self.schedule.steps[0].transfer_duration)
        nominal = np.r_[
            self._nominal[: len(kept)], np.array([s.position[:2] for s in new]).reshape(-1, 2)
        ]
        self._rebuild(
            kept + new, self._meta[: len(kept)] + self._reuse_meta(len(kept), len(new)), nominal
        )

    def set_footstep_plan(self, steps: Sequence[Footstep], t: float) -> list[tuple[int, str]]:
        """Replace the steps not yet lifted off at t by an explicit plan, if it is valid.

        A plan from the last touch-down (t = its start) replaces the step in the air too, which
        keeps its id: if its foothold moved (a correction, thesis ch. 4), the swing is retargeted
        from the last `step` time on, as for the eq. 3.7 MPC's footholds, and the MPC (eq. 3.4)
        plans over the moved foothold at its next re-plan.

        Args:
            steps: footsteps in the plan's frame, durations > 0 (fill defaults beforehand).
            t: time of the request [s] (a plan's start: the steps from then on are replaced).

        Returns:
            validate_footsteps' (index, reason) list; empty when the plan was accepted.
        """
        kept, left, right, _, _ = self._prepare(t, dry_run=True)
        problems = validate_footsteps(steps, (left, right), self.config.footsteps)
        if problems:
            return problems
        kept, left, right, _, _ = self._prepare(t)
        self._command = None
        meta = [(self._next_id + i, i) for i in range(len(steps))]
        self._next_id += len(steps)
        old = self.schedule.steps
        in_air = bool(not kept and self._swing is not None and steps)
        in_air = in_air and steps[0].side == old[0].side
        if in_air:  # the step in the air is steps[0]: the same step of the walk
            meta[0] = (self._meta[0][0], 0)
        nominal = np.r_[
            self._nominal[: len(kept)], np.array([s.position[:2] for s in steps]).reshape(-1, 2)
        ]
        self._rebuild(kept + list(steps), self._meta[: len(kept)] + meta, nominal)
        if in_air:
            self._retarget(self._last_t)
        return []

    # -- the tick --------------------------------------------------------------------------------

    def step(
        self,
        com_state: np.ndarray,
        t: float,
        soles: tuple[FootPose, FootPose] | None = None,
        contact: tuple[bool, bool] | None = None,
    ) -> LocomotionTarget:
        """Advance to t and return the target.

        Args:
            com_state: measured CoM [[c], [ċ], [c̈]] (3, 3), xyz columns, in the plan's frame.
            t: [s], non-decreasing.
            soles: measured (left, right) sole poses; used at touch-down to re-anchor the plan.
            contact: measured (left, right) contact (F/T), for `footsteps.late_touchdown_speed`.

        Returns:
            The LocomotionTarget at t.
        """
        self._advance(t, soles, contact)
        cfg = self.config
        profile = self._height_profile()
        vref = None if self._command is None else rotation_2d(self._heading(t)) @ self._command[:2]
        options = {"nominal": self._nominal} if cfg.optimize_footsteps else {}
        com = self._replanner.step(
            np.asarray(com_state, dtype=float)[:, :2], t, self.schedule, vref, profile, **options
        )
        if com.replanned and len(com.plan.footstep_indices):
            self._apply_footholds(com.plan, t)
        index = self.schedule.index_at(t)
        phase = self.schedule.phases[index]
        upcoming = self.schedule.phases[min(index + 1, len(self.schedule.phases) - 1)]
        feet = self._foot_targets(phase, t)
        zc = profile.com_z(t)
        events, self._events = tuple(self._events), []
        return LocomotionTarget(
            t,
            np.array([*com.position, zc[0]]),
            np.array([*com.velocity, zc[1]]),
            np.array([*com.acceleration, zc[2]]),
            np.array([*com.zmp, zc[0] - cfg.active_mpc.com_height]),
            (feet[0], feet[1]),
            phase.contact,
            _mean_angle((feet[0].yaw, feet[1].yaw)),
            phase.support,
            events,
            com,
            phase.t_end,
            upcoming.contact,
        )

    # -- internals -------------------------------------------------------------------------------

    def _height_profile(self) -> StepHeightProfile:
        """The CoM height profile (eq. 3.9) of the current schedule, made once per schedule.

        A new profile continues from the ground height the previous one reached at the start of
        the new schedule.
        """
        if self._profile is None or self._profile.schedule is not self.schedule:
            start = (
                None
                if self._profile is None
                else self._profile.ground_at(self.schedule.phases[0].t_start)
            )
            self._profile = StepHeightProfile(
                self.schedule, self.config.active_mpc.com_height, start
            )
        return self._profile

    def _foot_targets(
        self, phase: ContactPhase, t: float
    ) -> tuple[FootTrajectoryPoint, FootTrajectoryPoint]:
        """(left, right) sole targets at t: still on the ground, or on the swing trajectory."""
        feet = []
        for side in (LEFT, RIGHT):
            pose = phase.feet[side]
            if pose is None and self._swing is not None:
                feet.append(self._lowered(self._swing.sample(t), t))
            else:
                anchor = self._anchor[1] if side == LEFT else self._anchor[2]
                feet.append(FootTrajectoryPoint.still(pose if pose is not None else anchor))
        return feet[0], feet[1]

    def _heading(self, t: float) -> float:
        """Mean yaw of the soles on the ground at t [rad]."""
        return _mean_angle([f.yaw for f in self.schedule.phase_at(t).feet if f is not None])

    def _prepare(
        self, t: float, dry_run: bool = False
    ) -> tuple[list[Footstep], FootPose, FootPose, int | None, bool]:
        """Split the steps at t: (kept = lifted off, soles after they land, next swing, standing).

        Standing (no step pending), the schedule is re-anchored at t unless `dry_run`.
        """
        steps = self.schedule.steps
        t0, left, right, _ = self._anchor
        if steps and self.schedule.step_times(0)[0] <= t:  # step 0 in swing: it is kept
            kept = [steps[0]]
            left, right = (steps[0].pose, right) if steps[0].side == LEFT else (left, steps[0].pose)
            return kept, left, right, 1 - steps[0].side, False
        if steps:  # in the transfer of step 0
            return [], left, right, steps[0].side, False
        if not dry_run:
            self._anchor = (t, left, right, self.schedule.zmp_reference(t))
        return [], left, right, None, True

    def _reuse_meta(self, start: int, n: int) -> list[tuple[int, int]]:
        """Ids for n regenerated steps from position `start`: reuse the replaced steps' ids."""
        old = [m for m in self._meta[start:] if m[1] < 0]
        meta = old[:n]
        for _ in range(n - len(meta)):
            meta.append((self._next_id, -1))
            self._next_id += 1
        return meta

    def _rebuild(
        self, steps: list[Footstep], meta: list[tuple[int, int]], nominal: np.ndarray | None = None
    ) -> None:
        """New schedule from the anchor; `nominal` footholds (n, 2) default to the steps' own."""
        t0, left, right, zmp = self._anchor
        fc = self.config.footsteps
        self.schedule = ContactSchedule.from_footsteps(
            t0, left, right, steps, fc.foot_rectangle, 0.0, fc.final_transfer_duration, zmp
        )
        self._meta = meta
        self._nominal = (
            np.array([s.position[:2] for s in steps]).reshape(-1, 2) if nominal is None else nominal
        )

    def _lowered(self, point: FootTrajectoryPoint, t: float) -> FootTrajectoryPoint:
        """A late swing sole (`footsteps.late_touchdown_speed`), lowered below its foothold.

        It is lowered by the speed x the time since its touch-down was due.
        """
        if self._late_since is None or t <= self._late_since:
            return point
        fc = self.config.footsteps
        depth = fc.late_touchdown_speed * (t - self._late_since)
        speed = fc.late_touchdown_speed if depth < fc.late_touchdown_depth else 0.0
        position = point.position - np.array([0.0, 0.0, min(depth, fc.late_touchdown_depth)])
        velocity = np.array([point.velocity[0], point.velocity[1], -speed])
        return replace(point, position=position, velocity=velocity)

    def _late(
        self, step: Footstep, touch_down: float, t: float, contact: tuple[bool, bool] | None
    ) -> bool:
        """Whether step 0's touch-down, due at `touch_down` <= t, waits for its contact.

        Once, its swing is stretched by the longest wait, so that the MPC keeps the CoM over the
        stance sole meanwhile (the contact re-anchors the plan when it comes).
        """
        fc = self.config.footsteps
        if self._late_since is not None or not fc.waits_for_contact(
            touch_down, t, None if contact is None else contact[step.side]
        ):
            return False  # on time, or as deep as it goes: it lands
        self._late_since = touch_down
        steps = list(self.schedule.steps)
        stretch = (t - touch_down) + fc.late_touchdown_wait
        steps[0] = replace(step, swing_duration=step.swing_duration + stretch)
        self._rebuild(steps, self._meta, self._nominal)
        return True

    def _advance(
        self,
        t: float,
        soles: tuple[FootPose, FootPose] | None,
        contact: tuple[bool, bool] | None = None,
    ) -> None:
        """Emit lift-off and touch-down events in (last_t, t]; re-anchor after each touch-down.

        A late touch-down (`footsteps.late_touchdown_speed`) re-anchors when its contact comes.
        """
        while self.schedule.steps:
            lift_off, touch_down = self.schedule.step_times(0)
            step = self.schedule.steps[0]
            if self._late_since is not None and contact is not None and contact[step.side]:
                self._touch_down(step, t, soles)  # the late sole found the ground
                continue
            if self._swing is None and lift_off <= t:
                start = self.schedule.phases[0].feet[step.side]
                assert start is not None, "phase 0 is the step's transfer: both soles are down"
                self._swing = SwingTrajectory.plan(
                    start,
                    step.pose,
                    lift_off,
                    touch_down,
                    step.swing_height,
                    self.config.swing_xy_fraction,
                )
                self._events.append(
                    FootstepEvent(lift_off, STARTED, *self._meta[0], step.side, step.pose)
                )
            if touch_down > t or self._late(step, touch_down, t, contact):
                break
            self._touch_down(step, touch_down, soles)
        self._last_t = t

    def _touch_down(
        self, step: Footstep, t_td: float, soles: tuple[FootPose, FootPose] | None
    ) -> None:
        """Complete step 0 at t_td: re-anchor on the landed sole, shift or regenerate the rest."""
        self._events.append(FootstepEvent(t_td, COMPLETED, *self._meta[0], step.side, step.pose))
        landed = step.pose if soles is None else soles[step.side]
        R = rotation_2d(landed.yaw - step.yaw)  # rigid correction planned -> landed (§3.3.1)
        rest = [
            replace(
                s,
                position=np.r_[
                    landed.xy + R @ (s.position[:2] - step.position[:2]),
                    s.position[2] + landed.position[2] - step.position[2],
                ],
                yaw=s.yaw + landed.yaw - step.yaw,
            )
            for s in self.schedule.steps[1:]
        ]
        nominal = landed.xy + (self._nominal[1:] - step.position[:2]) @ R.T
        _, left, right, _ = self._anchor
        left, right = (landed, right) if step.side == LEFT else (left, landed)
        self._anchor = (t_td, left, right, self.schedule.zmp_reference(t_td))
        self._swing, self._late_since = None, None
        meta = self._meta[1:]
        if self._command is not None and np.any(self._command != 0.0):
            rest = self._generator.generate(
                (self._command[0], self._command[1], self._command[2]), 1 - step.side, left, right
            )
            self._meta = meta
            meta = self._reuse_meta(0, len(rest))
            nominal = None
        self._rebuild(rest, meta, nominal)

    def _apply_footholds(self, plan: MpcPlan, t: float) -> None:
        """Write the MPC's optimised footholds (eq. 3.7) into the schedule; retarget the swing."""
        steps = list(self.schedule.steps)
        for j, xy in zip(plan.footstep_indices, plan.footsteps, strict=True):
            steps[j] = replace(steps[j], position=np.r_[xy, steps[j].position[2]])
        self._rebuild(steps, self._meta, self._nominal)
        self._retarget(t)

    def _retarget(self, t: float) -> None:
        """Retarget the swing in progress at t [s] to step 0's foothold if that moved.

        It moved: by more than `retarget_margin` horizontally, or in yaw.
        """
        if self._swing is None or not self.schedule.steps:
            return
        target = self.schedule.steps[0]
        moved = np.linalg.norm(self._swing.end.xy - target.position[:2])
        turned = abs(math.remainder(self._swing.end.yaw - target.yaw, 2.0 * math.pi)) > 1e-9
        if moved > self.config.retarget_margin or turned:
            self._swing = self._swing.retarget(target.pose, t)


__all__ = ["FootstepEvent", "LocomotionTarget", "WalkingPatternConfig", "WalkingPatternGenerator"]
