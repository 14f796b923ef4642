"""Foothold corrections merged into the active plan (the forward models of thesis ch. 4).

A correction (walkman_msgs/FootstepCorrection) moves the touch-down of one step, and may change
its swing duration, without replacing the plan: the velocity command (or the explicit plan) stays,
only that step changes. `merge_correction` adopts it in the reachable box that `validate_footsteps`
checks plans against: relative to the other sole as it will be when the step starts (the stance,
updated by the earlier steps),

    x_rel ∈ [-max_step_backward, max_step_forward],  y_rel ∈ lateral_bounds(side),
    |ψ - ψ_support| <= max_yaw_step,  |z - z_support| <= max_step_height,
    swing >= min_swing_duration,

clamped to it where it lies outside, and the later steps clamped in turn if the moved step put them
out of reach, so the merged plan always validates (the MPC planner drops plans that do not).

A correction names its step by the stamp of the active plan it was computed on and an index in
it. `CorrectionBook` numbers the steps over the whole walk (the n-th step to land), which a
plan's stamp fixes: a plan starts at a touch-down (or from standing), so its step i is step
(landings up to its stamp) + i of the walk, whatever plans were published since. The book also
pins adopted corrections to their walk numbers, so that a plan re-generated at a touch-down from
the velocity command (eq. 3.6) keeps them until the step lands.

The step in the air may be corrected too (Algorithm 1 chooses the touch-down of the foot swinging
now): its foothold moves and the swing is retargeted, but not its timing, and only until
`CorrectionConfig.lock_time` before its planned touch-down.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.footsteps.contact_schedule import FootPose
from walkman_locomotion.planning.footsteps.velocity import Footstep, FootstepConfig, lateral_bounds
from walkman_locomotion.planning.plan_messages import foot_pose_from_pose, status_record
from walkman_locomotion.planning.support_polygon import rotation_2d
from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.records import (
    ADJUSTED,
    LEFT,
    REJECTED,
    RIGHT,
    SIDE_NAMES,
    FootstepCorrectionRecord,
    FootstepStatusRecord,
)

STAMP_TOLERANCE = 1e-6  # [s] a plan stamp and a touch-down time this close are the same instant


@dataclass(frozen=True)
class CorrectionConfig:
    """When a correction of the step in the air is still taken.

    `lock_time` is that of the eq. 3.7 MPC (`FootstepMpcConfig.lock_time`), which frees a
    foothold only while its touch-down is more than this ahead: the swing needs time to reach the
    new foothold (the swing is retargeted continuously, `SwingTrajectory.retarget`, and the MPC
    planner takes the merged plan `plan_delay` later), and the CoM plan time to move its ZMP
    there. A correction arriving later than that is REJECTED and the step lands as planned.
    """

    lock_time: float = 0.15  # [s] no correction of a step within this of its planned touch-down

    def __post_init__(self) -> None:
        """Reject a negative lock time or one longer than a step."""
        if not 0.0 <= self.lock_time <= 1.0:
            raise ConfigError(f"corrections.lock_time = {self.lock_time} s: expected in [0, 1]")


def _wrap(angle: float) -> float:
    return float((angle + math.pi) % (2.0 * math.pi) - math.pi)


def clamp_step(
    step: Footstep, support: FootPose, config: FootstepConfig
) -> tuple[Footstep, tuple[str, ...]]:
    """Clamp a step to the reachable box from its support sole (the module docstring's limits).

    Args:
        step: the step (odom), its `side` the foot that moves.
        support: the other sole when the step starts (odom).
        config: the limits.

    Returns:
        (the step inside the box, the names of the limits it was clamped to; empty: unchanged).
    """
    R = rotation_2d(support.yaw)
    rel = R.T @ (np.asarray(step.position[:2], dtype=float) - support.xy)
    lo, hi = lateral_bounds(step.side, config)
    x = float(np.clip(rel[0], -config.max_step_backward, config.max_step_forward))
    y = float(np.clip(rel[1], lo, hi))
    dyaw = _wrap(step.yaw - support.yaw)
    yaw = float(np.clip(dyaw, -config.max_yaw_step, config.max_yaw_step))
    z_support = float(support.position[2])
    z = float(
        np.clip(
            step.position[2], z_support - config.max_step_height, z_support + config.max_step_height
        )
    )
    swing = max(step.swing_duration, config.min_swing_duration)
    hit: list[str] = []
    if x != rel[0]:
        hit.append("forward reach" if rel[0] > x else "backward reach")
    if y != rel[1]:
        inward = rel[1] < lo if step.side == LEFT else rel[1] > hi
        hit.append("min feet distance" if inward else "lateral reach")
    hit += [name for name, c in (("yaw", yaw != dyaw), ("step height", z != step.position[2])) if c]
    if swing != step.swing_duration:
        hit.append("min swing duration")
    if not hit:
        return step, ()
    xy = support.xy + R @ np.array([x, y])
    position = np.array([xy[0], xy[1], z])
    yaw_out = step.yaw if yaw == dyaw else support.yaw + yaw
    return replace(step, position=position, yaw=yaw_out, swing_duration=swing), tuple(hit)


@dataclass(frozen=True)
class CorrectionMerge:
    """A correction merged into a plan.

    Attributes:
        steps: the merged steps (the same list, step k and possibly later ones changed).
        adopted: step k as adopted (after clamping).
        limits: the limits step k was clamped to (empty: adopted as asked).
        followers: indices of the later steps clamped because of the move.
    """

    steps: tuple[Footstep, ...]
    adopted: Footstep
    limits: tuple[str, ...]
    followers: tuple[int, ...]


def merge_correction(
    steps: Sequence[Footstep],
    stance: tuple[FootPose, FootPose],
    k: int,
    pose: FootPose,
    duration_change: float,
    config: FootstepConfig,
) -> CorrectionMerge:
    """Move step k of a plan to `pose` and add `duration_change` [s] to its swing, within reach.

    Args:
        steps: the plan's steps from its start (odom); the sides are not changed.
        stance: (left, right) soles at the plan's start (odom).
        k: the index of the step to move, 0 <= k < len(steps).
        pose: the corrected touch-down (odom).
        duration_change: added to the step's swing duration [s].
        config: the reachable box.

    Returns:
        The merged plan, step k as adopted and what was clamped.
    """
    feet = list(stance)
    for s in steps[:k]:
        feet[s.side] = s.pose
    out = list(steps)
    target = replace(
        out[k],
        position=np.asarray(pose.position, dtype=float).copy(),
        yaw=float(pose.yaw),
        swing_duration=out[k].swing_duration + duration_change,
    )
    adopted, limits = clamp_step(target, feet[1 - target.side], config)
    out[k] = adopted
    feet[adopted.side] = adopted.pose
    followers = []
    for j in range(k + 1, len(out)):
        out[j], hit = clamp_step(out[j], feet[1 - out[j].side], config)
        feet[out[j].side] = out[j].pose
        if hit:
            followers.append(j)
    return CorrectionMerge(tuple(out), adopted, limits, tuple(followers))


def adjustment_reason(
    before: Footstep, merge: CorrectionMerge, asked: FootPose, correction: FootstepCorrectionRecord
) -> str:
    """The ADJUSTED status' reason: by how much the step moved, what was clamped, and why."""
    adopted = merge.adopted
    moved = float(np.linalg.norm(adopted.position[:2] - before.position[:2]))
    text = f"moved {moved:.3f} m"
    if merge.limits:
        wanted = float(np.linalg.norm(asked.xy - before.position[:2]))
        text += f" (clamped to the reachable box: {', '.join(merge.limits)}; asked {wanted:.3f} m)"
    if adopted.swing_duration != before.swing_duration:
        text += f", swing {adopted.swing_duration - before.swing_duration:+.3f} s"
    if merge.followers:
        text += f", later steps {list(merge.followers)} clamped to follow it"
    return text + (f"; {correction.reason}" if correction.reason else "")


def refusal(
    t: float, rec: FootstepCorrectionRecord, reason: str
) -> tuple[FootstepStatusRecord, str]:
    """The REJECTED status of a correction at t [s] (its pose as asked) and a note for the log."""
    side = rec.side if rec.side in (LEFT, RIGHT) else LEFT
    position = np.asarray(rec.pose.position, dtype=float).ravel()
    position = position if position.shape == (3,) else np.zeros(3)
    step = Footstep(side, position, 0.0, 0.0, 0.0, 0.0)
    status = status_record(t, REJECTED, rec.step_index, step, reason=reason)
    return status, f"footstep correction rejected: {reason}"


class CorrectionBook:
    """Walk-wide step numbers (the n-th step to land) and the corrections pinned to them.

    Attributes:
        landed: how many steps have landed so far.
        pins: walk number -> (side, corrected pose, swing-duration change [s]) of adopted
            corrections, re-applied to plans re-generated before their step lifts off.
    """

    landed: int
    pins: dict[int, tuple[int, FootPose, float]]

    def __init__(self, history: int = 1000) -> None:
        """No step landed; the touch-down times of the last `history` landings are kept."""
        self.landed = 0
        self.pins = {}
        self._landings: deque[float] = deque(maxlen=history)

    def touch_down(self, t: float) -> None:
        """A step landed at t [s]; pins of steps that have landed are dropped."""
        self.landed += 1
        self._landings.append(t)
        self.pins = {n: p for n, p in self.pins.items() if n >= self.landed}

    def walk_number(self, plan_t: float, index: int) -> int | None:
        """The walk number of step `index` of the plan stamped `plan_t` [s] (None: too old)."""
        later = sum(1 for t in self._landings if t > plan_t + STAMP_TOLERANCE)
        full = len(self._landings) == self._landings.maxlen
        if full and later == len(self._landings):
            return None
        return self.landed - later + index

    def target(
        self,
        rec: FootstepCorrectionRecord,
        steps: Sequence[Footstep],
        in_air: tuple[float, float] | None,
        lock_time: float,
    ) -> tuple[int, int]:
        """(index in `steps`, walk number) of the step a correction names.

        Args:
            rec: the (validated) correction.
            steps: the steps still to land; steps[0] is the next one.
            in_air: (now, planned touch-down) [s] when steps[0] has lifted off, else None.
            lock_time: [s] a step in the air is not corrected this close to its touch-down
                (`CorrectionConfig`).

        Raises:
            ContractError: the step has landed, is not in the plan, is of the other side, or is
                in the air and lands within `lock_time` (or the correction changes its swing
                duration); the message says which.
        """
        number = self.walk_number(rec.plan_t, rec.step_index)
        k = -1 if number is None else number - self.landed
        of = f"step {rec.step_index} of the plan of t={rec.plan_t:.3f} s"
        if number is None or k < 0:
            raise ContractError(f"{of} has already landed")
        if k >= len(steps):
            raise ContractError(f"unknown index: {of} is not in the active plan")
        if steps[k].side != rec.side:
            side = SIDE_NAMES[steps[k].side]
            raise ContractError(f"{of} is a {side} step, the correction's side is {rec.side}")
        if k == 0 and in_air is not None:
            t, touch_down = in_air
            if touch_down - t < lock_time - STAMP_TOLERANCE:
                raise ContractError(
                    f"{of} is in the air and lands in {touch_down - t:.3f} s, within the lock "
                    f"time {lock_time:g} s: too late for the swing to reach a new foothold"
                )
            if rec.duration_change != 0.0:
                raise ContractError(
                    f"{of} has lifted off: its swing duration is kept "
                    f"(duration_change {rec.duration_change:g} s)"
                )
        return k, number

    def adopt(
        self,
        rec: FootstepCorrectionRecord,
        k: int,
        number: int,
        steps: Sequence[Footstep],
        stance: tuple[FootPose, FootPose],
        config: FootstepConfig,
        t: float,
    ) -> tuple[tuple[Footstep, ...], FootstepStatusRecord, tuple[str, ...]]:
        """Merge a correction into step k (walk number `number`) of a plan and pin it.

        Args:
            rec: the correction.
            k: the step's index in `steps` (from `target`).
            number: its walk number (from `target`).
            steps: the plan's steps from its start (odom).
            stance: (left, right) soles at the plan's start (odom).
            config: the reachable box.
            t: now [s], the status' stamp.

        Returns:
            (the merged steps, the ADJUSTED status (index k), notes: the clamp, if any).
        """
        asked = foot_pose_from_pose(rec.pose)
        merge = merge_correction(steps, stance, k, asked, rec.duration_change, config)
        self.pins[number] = (rec.side, asked, rec.duration_change)
        reason = adjustment_reason(steps[k], merge, asked, rec)
        status = status_record(t, ADJUSTED, k, merge.adopted, reason=reason)
        notes = (f"footstep correction clamped: {reason}",) if merge.limits else ()
        return merge.steps, status, notes

    def reapply(
        self, steps: Sequence[Footstep], stance: tuple[FootPose, FootPose], config: FootstepConfig
    ) -> tuple[Footstep, ...] | None:
        """The pins merged into a plan re-generated at a touch-down (steps[0] on the ground).

        Returns:
            The merged steps, or None when no pin names one of them.
        """
        merged: tuple[Footstep, ...] | None = None
        for number, (side, pose, change) in sorted(self.pins.items()):
            k = number - self.landed
            if 0 <= k < len(steps) and steps[k].side == side:
                merged = merge_correction(merged or steps, stance, k, pose, change, config).steps
        return merged
