"""Footstep generation from a velocity command with turning (eq. 3.6), and footstep-plan validation.

With the left foot supporting at P_l^k, heading θ^k, the next right footprint is (eq. 3.6)

    P_r^{k+1} = P_l^k + R(θ^k) [0, -L]ᵀ + R(θ^{k+1}) ([M_x, M_y]ᵀ + [0, -L]ᵀ),

the first two terms being the turning centre (the feet midpoint) and the last the turning vector;
mirrored (L -> -L) for a left step. Here θ^k is the support sole yaw, θ^{k+1} = θ^k + ω_z T_step and
M = (v_x, v_y) T_step with T_step = transfer + swing duration, each clamped to kinematic reach in
the support-sole frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.footsteps.contact_schedule import FootPose
from walkman_locomotion.planning.support_polygon import rotation_2d
from walkman_msgs_py.records import LEFT, RIGHT, SIDE_NAMES


@dataclass(frozen=True)
class Footstep:
    """One step: the swing foot `side` lands at (position, yaw) after a transfer and a swing.

    Attributes:
        side: LEFT (0) or RIGHT (1), the foot that moves.
        position: touch-down sole position [m], (3,).
        yaw: touch-down sole yaw [rad].
        swing_height: apex of the sole above the higher end point [m].
        swing_duration: single support of the other foot [s].
        transfer_duration: double support before lift-off [s].
    """

    side: int
    position: np.ndarray
    yaw: float
    swing_height: float
    swing_duration: float
    transfer_duration: float

    @property
    def pose(self) -> FootPose:
        """Touch-down pose."""
        return FootPose(np.asarray(self.position, dtype=float), float(self.yaw))


@dataclass(frozen=True)
class FootstepConfig:
    """Footstep generator and validator parameters (thesis §3.2.1, WALK-MAN lower body)."""

    half_foot_distance: float = 0.175  # [m] L of eq. 3.6 (feet 0.35 m apart, §3.3.2)
    swing_duration: float = 0.6  # [s]
    transfer_duration: float = 0.2  # [s] double support before each lift-off
    first_transfer_duration: float = 0.4  # [s] first step from standing
    final_transfer_duration: float = 0.4  # [s] double support after the last step
    swing_height: float = 0.06  # [m]
    n_steps: int = 4  # steps generated per command
    max_step_forward: float = 0.30  # [m] swing sole ahead of the support sole
    max_step_backward: float = 0.15  # [m]
    max_step_lateral: float = 0.15  # [m] beyond the nominal 2L, outwards
    min_feet_distance: float = 0.20  # [m] lateral sole distance, so the feet do not cross
    max_yaw_step: float = 0.30  # [rad] yaw change between the support and swing soles
    min_swing_duration: float = 0.3  # [s]
    min_transfer_duration: float = 0.1  # [s] (the ZMP must cross between the soles, > 0)
    max_swing_height: float = 0.25  # [m]
    max_step_height: float = 0.15  # [m] |z| difference between soles
    foot_rectangle: tuple[float, float, float, float] = (-0.16, 0.16, -0.08, 0.08)  # [m] left sole
    # [m/s] a sole not in contact (F/T) when its touch-down is due goes on down at this speed and
    # the touch-down waits for its contact (blind steps down; both planners); 0: on time always
    late_touchdown_speed: float = 0.0
    late_touchdown_depth: float = 0.10  # [m] at most this far below its foothold, then it lands

    @property
    def late_touchdown_wait(self) -> float:
        """The longest a touch-down waits for its contact [s] (0: late touch-downs off)."""
        speed = self.late_touchdown_speed
        return self.late_touchdown_depth / speed if speed > 0.0 else 0.0

    def waits_for_contact(self, due: float, t: float, in_contact: bool | None) -> bool:
        """Whether a touch-down due at `due` [s] still waits at t >= due.

        It waits while its sole is measured out of contact (None: not measured) and the longest
        wait has not passed.
        """
        return in_contact is False and t < due + self.late_touchdown_wait

    def __post_init__(self) -> None:
        """Reject inconsistent values."""
        if not (self.late_touchdown_speed >= 0.0 and self.late_touchdown_depth >= 0.0):
            raise ConfigError(
                f"late_touchdown_speed {self.late_touchdown_speed} and late_touchdown_depth "
                f"{self.late_touchdown_depth} must be >= 0"
            )
        positive = (
            "half_foot_distance",
            "swing_duration",
            "min_swing_duration",
            "min_transfer_duration",
            "max_step_forward",
            "max_yaw_step",
        )
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise ConfigError(f"FootstepConfig.{name} must be > 0, got {getattr(self, name)}")
        if (
            self.transfer_duration < self.min_transfer_duration
            or self.first_transfer_duration < self.min_transfer_duration
        ):
            raise ConfigError(
                "transfer durations must be >= min_transfer_duration "
                f"({self.min_transfer_duration} s)"
            )
        if self.swing_duration < self.min_swing_duration:
            raise ConfigError(
                f"swing_duration {self.swing_duration} < min_swing_duration "
                f"{self.min_swing_duration} s"
            )
        if not 0.0 < self.min_feet_distance <= 2.0 * self.half_foot_distance:
            raise ConfigError(
                f"min_feet_distance must be in (0, 2L = {2 * self.half_foot_distance}], "
                f"got {self.min_feet_distance}"
            )
        if self.n_steps < 1 or self.max_step_backward < 0.0 or self.max_step_lateral < 0.0:
            raise ConfigError(
                "n_steps >= 1, max_step_backward >= 0 and max_step_lateral >= 0 are required"
            )
        x0, x1, y0, y1 = self.foot_rectangle
        if not (x0 <= 0.0 <= x1 and y0 <= 0.0 <= y1 and x0 < x1 and y0 < y1):
            raise ConfigError(  # on an edge is fine: the narrow feet's soles start at the ankle
                f"foot_rectangle must contain the sole origin, got {self.foot_rectangle}"
            )

    @property
    def step_duration(self) -> float:
        """Transfer + swing [s]."""
        return self.transfer_duration + self.swing_duration


def _relative(support: FootPose, swing_xy: np.ndarray) -> np.ndarray:
    """Swing position in the support-sole frame, (2,)."""
    result: np.ndarray = rotation_2d(support.yaw).T @ (np.asarray(swing_xy)[:2] - support.xy)
    return result


def lateral_bounds(side: int, config: FootstepConfig) -> tuple[float, float]:
    """Allowed lateral offset of a `side` sole from the other (support) sole [m]."""
    far = 2.0 * config.half_foot_distance + config.max_step_lateral
    return (config.min_feet_distance, far) if side == LEFT else (-far, -config.min_feet_distance)


def _wrap(angle: float) -> float:
    return float((angle + np.pi) % (2.0 * np.pi) - np.pi)


class FootstepGenerator:
    """Next N footsteps from a velocity command (vx, vy, ωz) in the heading frame (eq. 3.6)."""

    config: FootstepConfig

    def __init__(self, config: FootstepConfig) -> None:
        """Store the configuration."""
        self.config = config

    def clamp(
        self, side: int, support: FootPose, xy: np.ndarray, yaw: float
    ) -> tuple[np.ndarray, float]:
        """Clamp a `side` touch-down to reach from the support sole (x, lateral, yaw).

        Returns:
            (xy (2,), yaw) clamped.
        """
        cfg = self.config
        dyaw = float(np.clip(_wrap(yaw - support.yaw), -cfg.max_yaw_step, cfg.max_yaw_step))
        rel = _relative(support, xy)
        lo, hi = lateral_bounds(side, cfg)
        rel = np.array(
            [np.clip(rel[0], -cfg.max_step_backward, cfg.max_step_forward), np.clip(rel[1], lo, hi)]
        )
        return support.xy + rotation_2d(support.yaw) @ rel, support.yaw + dyaw

    def generate(
        self,
        command: tuple[float, float, float],
        swing_side: int,
        left: FootPose,
        right: FootPose,
        first_step: bool = False,
    ) -> list[Footstep]:
        """Footsteps for a velocity command, alternating from `swing_side`.

        A zero command returns the (at most two) steps that put the feet side by side, 2L apart at
        the support yaw; none if they already are.

        Args:
            command: (vx [m/s], vy [m/s], ωz [rad/s]) in the support-sole heading frame.
            swing_side: the foot that moves first.
            left: current left sole pose.
            right: current right sole pose.
            first_step: starting from standing: the first step gets `first_transfer_duration` and
                lands 2L/2 = L off the stance's centre line (the feet may stand wider than 2L), so
                the walk follows the line the robot stood on.

        Returns:
            config.n_steps footsteps (or the stopping steps).
        """
        cfg = self.config
        L = cfg.half_foot_distance
        feet = [left, right]
        T_step = cfg.step_duration
        M = np.array(command[:2], dtype=float) * T_step
        dtheta = float(np.clip(command[2] * T_step, -cfg.max_yaw_step, cfg.max_yaw_step))
        moving = bool(np.any(np.abs(M) > 1e-6) or abs(dtheta) > 1e-6)
        steps: list[Footstep] = []
        side = swing_side
        for _ in range(cfg.n_steps if moving else 2):
            support = feet[1 - side]
            sign = -1.0 if side == RIGHT else 1.0  # L -> -L for a right step
            if moving:
                theta = support.yaw + dtheta
                centre = support.xy + rotation_2d(support.yaw) @ np.array([0.0, sign * L])
                if first_step and not steps:  # from standing: about the stance's centre line
                    offset = rotation_2d(support.yaw).T @ (feet[side].xy - support.xy)
                    centre = support.xy + rotation_2d(support.yaw) @ np.array([0.0, offset[1] / 2])
                xy = centre + rotation_2d(theta) @ (M + np.array([0.0, sign * L]))
            else:
                theta = support.yaw
                xy = support.xy + rotation_2d(theta) @ np.array([0.0, 2.0 * sign * L])
                current = feet[side]
                if (
                    np.linalg.norm(current.xy - xy) < 1e-3
                    and abs(_wrap(current.yaw - theta)) < 1e-3
                ):
                    break
            xy, theta = self.clamp(side, support, xy, theta)
            transfer = (
                cfg.first_transfer_duration if first_step and not steps else cfg.transfer_duration
            )
            position = np.array([xy[0], xy[1], support.position[2]])
            steps.append(
                Footstep(side, position, theta, cfg.swing_height, cfg.swing_duration, transfer)
            )
            feet[side] = steps[-1].pose
            side = 1 - side
        return steps


def validate_footsteps(
    plan: Sequence[Footstep], stance: tuple[FootPose, FootPose], config: FootstepConfig
) -> list[tuple[int, str]]:
    """Check an explicit footstep plan step by step against the reach and timing limits.

    Each step is checked against the other sole as it will be when the step starts (the stance,
    updated by the earlier steps of the plan); limits are inclusive up to 1e-9.

    Args:
        plan: the footsteps in order.
        stance: (left, right) current sole poses.
        config: limits.

    Returns:
        (index, reason) for every problem found; empty if the plan is valid.
    """
    tol = 1e-9
    problems: list[tuple[int, str]] = []
    feet = list(stance)
    for i, step in enumerate(plan):

        def bad(reason: str, i: int = i) -> None:
            problems.append((i, reason))

        position = np.asarray(step.position, dtype=float).ravel()
        timing = (step.yaw, step.swing_height, step.swing_duration, step.transfer_duration)
        if step.side not in (LEFT, RIGHT):
            bad(f"side must be LEFT (0) or RIGHT (1), got {step.side}")
            continue
        if position.size != 3 or not np.all(np.isfinite(np.r_[position, timing])):
            bad(
                f"non-finite or mis-shaped values: position {position}, "
                f"(yaw, height, swing, transfer) {timing}"
            )
            continue
        name = SIDE_NAMES[step.side]
        swing, transfer = step.swing_duration, step.transfer_duration
        if swing <= 0.0 or transfer <= 0.0:
            bad(f"non-positive duration: swing {swing} s, transfer {transfer} s")
        elif swing < config.min_swing_duration or transfer < config.min_transfer_duration:
            bad(
                f"too short: swing {swing} s (min {config.min_swing_duration}), "
                f"transfer {transfer} s (min {config.min_transfer_duration})"
            )
        if not 0.0 <= step.swing_height <= config.max_swing_height:
            bad(f"swing height {step.swing_height} m outside [0, {config.max_swing_height}]")
        support = feet[1 - step.side]
        rel = _relative(support, position)
        if not -config.max_step_backward - tol <= rel[0] <= config.max_step_forward + tol:
            bad(
                f"out of reach: {name} step {rel[0]:+.3f} m forward of the support sole, "
                f"allowed [{-config.max_step_backward}, {config.max_step_forward}]"
            )
        lo, hi = lateral_bounds(step.side, config)
        if (step.side == LEFT and rel[1] < lo - tol) or (step.side == RIGHT and rel[1] > hi + tol):
            bad(
                f"feet cross: {name} sole {rel[1]:+.3f} m lateral of the support sole, "
                f"need at least {config.min_feet_distance} m on the {name}"
            )
        elif not lo - tol <= rel[1] <= hi + tol:
            bad(f"out of reach: lateral {rel[1]:+.3f} m, allowed [{lo:.3f}, {hi:.3f}]")
        dyaw = _wrap(step.yaw - support.yaw)
        if abs(dyaw) > config.max_yaw_step + tol:
            bad(f"yaw change {dyaw:+.3f} rad exceeds {config.max_yaw_step}")
        rise = position[2] - support.position[2]
        if abs(rise) > config.max_step_height:
            bad(f"step height {rise:+.3f} m exceeds {config.max_step_height}")
        feet[step.side] = step.pose
    return problems


__all__ = [
    "Footstep",
    "FootstepConfig",
    "FootstepGenerator",
    "lateral_bounds",
    "validate_footsteps",
]
