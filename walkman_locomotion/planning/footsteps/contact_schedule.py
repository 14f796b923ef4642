"""Contact schedule: timed double/single-support phases, their support polygons and ZMP references.

A footstep plan (eq. 3.6) becomes, per step, a transfer phase in double support then a swing phase
in single support on the other foot; the ZMP reference "lies in the center of the support polygon
decided by the predefined foot placements" (§3.2.1): the stance sole centre in single support, and
a straight line from one sole centre to the next in double support (the feet midpoint at the
start and at the end of the walk).
"""

from __future__ import annotations

import bisect
import enum
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from walkman_locomotion.planning.support_polygon import (
    MAX_EDGES,
    convex_hull,
    foot_vertices,
    halfplanes,
)
from walkman_msgs_py.records import LEFT, RIGHT

if TYPE_CHECKING:  # velocity.py imports FootPose from here: a run-time import would be a cycle
    from walkman_locomotion.planning.footsteps.velocity import Footstep


class Support(enum.IntEnum):
    """Which feet carry the robot in a phase."""

    DOUBLE = 0
    LEFT = 1
    RIGHT = 2


@dataclass(frozen=True)
class FootPose:
    """A planar sole pose in the plan's frame: position [m] (3,) and yaw [rad]."""

    position: np.ndarray
    yaw: float = 0.0

    @property
    def xy(self) -> np.ndarray:
        """Horizontal position [m], (2,)."""
        return np.asarray(self.position[:2], dtype=float)


@dataclass(frozen=True)
class ContactPhase:
    """One contact phase of the schedule.

    Attributes:
        support: DOUBLE, LEFT or RIGHT.
        t_start, t_end: [s]; the last phase ends at +inf.
        feet: (left, right) sole poses; None for a foot in swing.
        step_index: index in the schedule's steps of the step this phase prepares (double support)
            or swings (single support); -1 for the final double support.
        zmp_start, zmp_end: ZMP reference at t_start and t_end [m], (2,), linear in between.
        G, h: support polygon {p | G p <= h}, shrunk by the schedule margin, (8, 2) and (8,).
        foot_steps: (left, right) index of the step each sole pose comes from, -1 for the stance
            the schedule started from.
    """

    support: Support
    t_start: float
    t_end: float
    feet: tuple[FootPose | None, FootPose | None]
    step_index: int
    zmp_start: np.ndarray
    zmp_end: np.ndarray
    G: np.ndarray = field(repr=False)
    h: np.ndarray = field(repr=False)
    foot_steps: tuple[int, int] = (-1, -1)

    def zmp_reference(self, t: float) -> np.ndarray:
        """ZMP reference at t [m], (2,)."""
        if not np.isfinite(self.t_end) or self.t_end <= self.t_start:
            return self.zmp_end
        s = np.clip((t - self.t_start) / (self.t_end - self.t_start), 0.0, 1.0)
        zmp: np.ndarray = (1.0 - s) * self.zmp_start + s * self.zmp_end
        return zmp

    @property
    def contact(self) -> tuple[bool, bool]:
        """(left, right) contact flags."""
        return (self.feet[LEFT] is not None, self.feet[RIGHT] is not None)


def side_rectangle(
    side: int, rectangle: tuple[float, float, float, float]
) -> tuple[float, float, float, float]:
    """A sole's contact rectangle (x_min, x_max, y_min, y_max) from the left one (mirrored in y)."""
    x0, x1, y0, y1 = rectangle
    return rectangle if side == LEFT else (x0, x1, -y1, -y0)


def _sole_centre(
    side: int, pose: FootPose, rectangle: tuple[float, float, float, float]
) -> np.ndarray:
    """Centre of a sole's contact rectangle in the plane [m], (2,)."""
    vertices = foot_vertices(pose.position, pose.yaw, side_rectangle(side, rectangle))
    centre: np.ndarray = vertices.mean(axis=0)
    return centre


def _support_halfplanes(
    pair: Sequence[FootPose | None], rectangle: tuple[float, float, float, float], margin: float
) -> tuple[np.ndarray, np.ndarray]:
    """G, h of the hull of the soles on the ground, shrunk by `margin` [m]: (8, 2) and (8,)."""
    pts = [
        foot_vertices(p.position, p.yaw, side_rectangle(s, rectangle), margin)
        for s, p in enumerate(pair)
        if p is not None
    ]
    return halfplanes(convex_hull(np.vstack(pts)), MAX_EDGES)


def _step_phases(
    i: int,
    step: Footstep,
    feet: Sequence[FootPose],
    origin: Sequence[int],
    t: float,
    zmp: np.ndarray,
    rectangle: tuple[float, float, float, float],
    margin: float,
) -> tuple[ContactPhase, ContactPhase]:
    """The two phases of step i (§3.2.1): a transfer, then a swing of `step.side`.

    The transfer (double support on `feet`) moves the ZMP reference in a straight line from `zmp`
    to the stance sole centre; the swing (single support on the stance sole) holds it there.

    Args:
        i: index of the step in the schedule's steps.
        step: the footstep (side, position, yaw, durations).
        feet: (left, right) sole poses before the step.
        origin: (left, right) index of the step each sole pose comes from, -1 for the start.
        t: start of the transfer [s].
        zmp: ZMP reference at t [m], (2,).
        rectangle: left sole rectangle in the sole frame [m].
        margin: inward shrink for the G, h constraints [m].

    Returns:
        (transfer, swing).
    """
    stance = RIGHT if step.side == LEFT else LEFT
    target = _sole_centre(stance, feet[stance], rectangle)
    pair = (feet[LEFT], feet[RIGHT])
    transfer = ContactPhase(
        Support.DOUBLE,
        t,
        t + step.transfer_duration,
        pair,
        i,
        zmp,
        target,
        *_support_halfplanes(pair, rectangle, margin),
        (origin[0], origin[1]),
    )
    t += step.transfer_duration
    single: list[FootPose | None] = [None, None]
    single[stance] = feet[stance]
    swing = ContactPhase(
        Support.LEFT if stance == LEFT else Support.RIGHT,
        t,
        t + step.swing_duration,
        (single[0], single[1]),
        i,
        target,
        target,
        *_support_halfplanes(single, rectangle, margin),
        (origin[0], origin[1]),
    )
    return transfer, swing


def _final_phases(
    feet: Sequence[FootPose],
    origin: Sequence[int],
    t: float,
    zmp: np.ndarray,
    walked: bool,
    final_transfer_duration: float,
    rectangle: tuple[float, float, float, float],
    margin: float,
) -> list[ContactPhase]:
    """The closing double support on the last stance, ZMP reference to the feet midpoint.

    After a walk, a transfer of `final_transfer_duration` moves the ZMP reference from `zmp` to
    the midpoint of the sole centres, then the unbounded last phase holds it; without steps only
    the unbounded phase, from `zmp` to the midpoint.

    Args:
        feet: (left, right) sole poses after the last step.
        origin: (left, right) index of the step each sole pose comes from, -1 for the start.
        t: start of the closing phases [s].
        zmp: ZMP reference at t [m], (2,).
        walked: whether the schedule holds steps.
        final_transfer_duration: [s].
        rectangle: left sole rectangle in the sole frame [m].
        margin: inward shrink for the G, h constraints [m].

    Returns:
        One or two phases, the last ending at +inf.
    """
    pair = (feet[LEFT], feet[RIGHT])
    mid = 0.5 * (
        _sole_centre(LEFT, feet[LEFT], rectangle) + _sole_centre(RIGHT, feet[RIGHT], rectangle)
    )
    G, h = _support_halfplanes(pair, rectangle, margin)
    phases: list[ContactPhase] = []
    if walked:
        phases.append(
            ContactPhase(
                Support.DOUBLE,
                t,
                t + final_transfer_duration,
                pair,
                -1,
                zmp,
                mid,
                G,
                h,
                (origin[0], origin[1]),
            )
        )
        t += final_transfer_duration
        zmp = mid
    phases.append(
        ContactPhase(Support.DOUBLE, t, np.inf, pair, -1, zmp, mid, G, h, (origin[0], origin[1]))
    )
    return phases


class ContactSchedule:
    """Timed contact phases built from a stance and a footstep list.

    Attributes:
        phases: the phases in time order, contiguous, the last ending at +inf.
        steps: the footsteps the schedule was built from.
        rectangle: left sole contact rectangle (x_min, x_max, y_min, y_max) [m].
        margin: inward shrink of every sole rectangle in the phases' G, h [m].
        G, h: the phases' polygons stacked, (n_phases, 8, 2) and (n_phases, 8).
        supports: the phases' Support values, (n_phases,); support_list the same as a list.
    """

    phases: tuple[ContactPhase, ...]
    G: np.ndarray
    h: np.ndarray
    supports: np.ndarray
    support_list: list[int]
    steps: tuple[Footstep, ...]
    rectangle: tuple[float, float, float, float]
    margin: float

    def __init__(
        self,
        phases: Sequence[ContactPhase],
        steps: Sequence[Footstep],
        rectangle: tuple[float, float, float, float],
        margin: float,
    ) -> None:
        """Wrap already-built phases; use `from_footsteps` to build them."""
        starts = np.array([p.t_start for p in phases])
        ends = np.array([p.t_end for p in phases])
        self.phases = tuple(phases)
        self.steps = tuple(steps)
        self.rectangle = rectangle
        self.margin = margin
        self.G = np.stack([p.G for p in phases])
        self.h = np.stack([p.h for p in phases])
        self.supports = np.array([int(p.support) for p in phases])
        self.support_list = [int(p.support) for p in phases]
        self._starts, self._starts_list = starts, starts.tolist()
        self._durations = np.where(np.isfinite(ends), ends - starts, np.inf)
        self._zmp_start = np.stack([p.zmp_start for p in phases])
        self._zmp_end = np.stack([p.zmp_end for p in phases])

    @classmethod
    def from_footsteps(
        cls,
        t0: float,
        left: FootPose,
        right: FootPose,
        steps: Sequence[Footstep],
        rectangle: tuple[float, float, float, float] = (-0.16, 0.16, -0.08, 0.08),
        margin: float = 0.0,
        final_transfer_duration: float = 0.4,
        initial_zmp: np.ndarray | None = None,
    ) -> ContactSchedule:
        """Build the phases: per step a transfer (double support) then a swing of `step.side`.

        Args:
            t0: start of the first phase [s].
            left: left sole pose at t0.
            right: right sole pose at t0.
            steps: Footstep records (side, position, yaw, durations).
            rectangle: left sole rectangle in the sole frame [m].
            margin: inward shrink for the G, h constraints [m].
            final_transfer_duration: double support after the last step, ZMP to the midpoint [s].
            initial_zmp: ZMP reference at t0 (default: the midpoint of the sole centres) [m], (2,).

        Returns:
            The schedule.
        """
        feet: list[FootPose] = [left, right]
        origin = [-1, -1]
        phases: list[ContactPhase] = []
        t = t0
        zmp = (
            0.5 * (_sole_centre(LEFT, left, rectangle) + _sole_centre(RIGHT, right, rectangle))
            if initial_zmp is None
            else np.asarray(initial_zmp, dtype=float)
        )
        for i, step in enumerate(steps):
            transfer, swing = _step_phases(i, step, feet, origin, t, zmp, rectangle, margin)
            phases += [transfer, swing]
            t += step.transfer_duration
            t += step.swing_duration
            feet[step.side] = FootPose(np.asarray(step.position, dtype=float), float(step.yaw))
            origin[step.side] = i
            zmp = swing.zmp_end
        phases += _final_phases(
            feet, origin, t, zmp, bool(steps), final_transfer_duration, rectangle, margin
        )
        return cls(phases, steps, rectangle, margin)

    def phase_index(self, t: float | np.ndarray) -> int | np.ndarray:
        """Index of the phase containing t (the first phase for t before it)."""
        i = np.searchsorted(self._starts, t, side="right") - 1
        return np.minimum(np.maximum(i, 0), len(self.phases) - 1)

    def zmp_references(self, ts: np.ndarray) -> np.ndarray:
        """ZMP references at several times [m], (n, 2) (vectorised `zmp_reference`)."""
        i = self.phase_index(ts)
        # s in [0, 1] along the phase; the unbounded last phase has duration inf and uses its end
        s = (ts - self._starts[i]) / self._durations[i]
        s = np.minimum(np.maximum(s, 0.0), 1.0)[:, None]
        s[~np.isfinite(self._durations[i])] = 1.0
        zmp: np.ndarray = self._zmp_start[i] + s * (self._zmp_end[i] - self._zmp_start[i])
        return zmp

    def index_at(self, t: float) -> int:
        """`phase_index` of one time, in plain floats (a per-tick call)."""
        i = bisect.bisect_right(self._starts_list, t) - 1
        return min(max(i, 0), len(self.phases) - 1)

    def phase_at(self, t: float) -> ContactPhase:
        """The phase containing t."""
        return self.phases[self.index_at(t)]

    def zmp_reference(self, t: float) -> np.ndarray:
        """ZMP reference at t [m], (2,)."""
        return self.phase_at(t).zmp_reference(t)

    def support_polygon(self, t: float, margin: float | None = None) -> np.ndarray:
        """Support polygon at t: the stance sole, or the hull of both soles (CCW vertices, (m, 2)).

        Args:
            t: [s].
            margin: inward shrink [m]; default the schedule's.
        """
        m = self.margin if margin is None else margin
        feet = self.phase_at(t).feet
        pts = [
            foot_vertices(p.position, p.yaw, side_rectangle(s, self.rectangle), m)
            for s, p in enumerate(feet)
            if p is not None
        ]
        return convex_hull(np.vstack(pts))

    def end_time(self) -> float:
        """Start of the final, unbounded double support [s]."""
        return self.phases[-1].t_start

    def step_times(self, i: int) -> tuple[float, float]:
        """(lift-off, touch-down) times of step i [s]."""
        return self.phases[2 * i + 1].t_start, self.phases[2 * i + 1].t_end


__all__ = ["ContactPhase", "ContactSchedule", "FootPose", "Support", "side_rectangle"]
