"""Predefined CoM height from the footstep heights, for the height-change MPC (eq. 3.9).

The ground (ZMP plane) height moves from one stance sole to the next with a quintic smooth-step
over each transfer and the single support after it (the whole step, so that knots T apart sample
its acceleration), and to the soles' mean height over the final transfer. The CoM keeps
`com_height` above it: C_z = ground + h, C̈_z = ground'' and, per knot, K = h / (C̈_z + g).
On flat ground K = h/g, the constant-height case of eq. (3.2).
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from walkman_locomotion.planning.footsteps.contact_schedule import (
    ContactPhase,
    ContactSchedule,
    FootPose,
    Support,
)
from walkman_msgs_py.records import LEFT, RIGHT


def _sole(phase: ContactPhase, side: int) -> FootPose:
    """The pose of a sole that carries the robot in `phase` (it is on the ground)."""
    pose = phase.feet[side]
    assert pose is not None, f"sole {side} carries the robot in {phase.support!r}, so it has a pose"
    return pose


def _stance_height(schedule: ContactSchedule, i: int) -> float:
    """Sole height carrying the robot at the end of phase i (the mean of both in a final stance)."""
    phase = schedule.phases[i]
    if phase.support == Support.LEFT:
        return float(_sole(phase, LEFT).position[2])
    if phase.support == Support.RIGHT:
        return float(_sole(phase, RIGHT).position[2])
    if phase.step_index >= 0:
        stance = 1 - schedule.steps[phase.step_index].side
        return float(_sole(phase, stance).position[2])
    return float(0.5 * (_sole(phase, LEFT).position[2] + _sole(phase, RIGHT).position[2]))


class StepHeightProfile:
    """CoM height profile following the soles; callable as a planning.lipm.qp.HeightProfile.

    Attributes:
        schedule: the contact schedule.
        com_height: CoM height above the ground [m].
    """

    schedule: ContactSchedule
    com_height: float

    def __init__(
        self, schedule: ContactSchedule, com_height: float, ground_start: float | None = None
    ) -> None:
        """Tabulate the blend segments (start, duration, from, to) of the ground height.

        Args:
            schedule: the contact schedule.
            com_height: CoM height above the ground [m].
            ground_start: ground height at the schedule's start [m]: the previous profile's there,
                so that a schedule re-anchored at a touch-down on a step (its soles at different
                heights) continues it; None: the mean height of the first phase's soles.
        """
        phases = schedule.phases
        first = phases[0]
        z = (
            float(np.mean([f.position[2] for f in first.feet if f is not None]))
            if ground_start is None
            else float(ground_start)
        )
        segments = []
        for i, phase in enumerate(phases):
            if phase.support != Support.DOUBLE:
                continue
            if phase.step_index >= 0:  # the transfer and the single support that follows
                z1 = _stance_height(schedule, i)
                segments.append((phase.t_start, phases[i + 1].t_end - phase.t_start, z, z1))
            else:
                z1 = _stance_height(schedule, i)
                segments.append((phase.t_start, phase.t_end - phase.t_start, z, z1))
            z = z1
        table = np.array(segments, dtype=float)
        self.schedule = schedule
        self.com_height = com_height
        self._t0_list, self._segments = table[:, 0].tolist(), table.tolist()

    def _ground_at(self, t: float) -> tuple[float, float, float]:
        """Ground height [m], rate [m/s] and acceleration [m/s^2] at t: its segment's smoothstep."""
        i = min(max(bisect.bisect_right(self._t0_list, t) - 1, 0), len(self._t0_list) - 1)
        t0, D, z0, z1 = self._segments[i]
        D = D if math.isfinite(D) and D > 0.0 else math.inf
        s = min(max((t - t0) / D, 0.0), 1.0)
        dz = z1 - z0
        z = z0 + dz * (s**3 * (10.0 - 15.0 * s + 6.0 * s**2))
        if not 0.0 < s < 1.0:
            return z, 0.0, 0.0
        rate = 30.0 * s**2 * (1.0 - s) ** 2 / D
        acc = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / D**2
        return z, dz * rate, dz * acc

    def ground_at(self, t: float) -> float:
        """Ground height at t [m]."""
        return self._ground_at(t)[0]

    def ground(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ground height [m], its rate [m/s] and acceleration [m/s^2] at times t, (n,) each."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        table = np.array([self._ground_at(ti) for ti in t.tolist()]).reshape(-1, 3)
        return table[:, 0], table[:, 1], table[:, 2]

    def com_z(self, t: float) -> np.ndarray:
        """CoM height, vertical velocity and acceleration at t, (3,)."""
        z, rate, acc = self._ground_at(t)
        return np.array([z + self.com_height, rate, acc])

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(CoM height above the ZMP plane, C̈_z) at times t, for K of eq. (3.9)."""
        _, _, ddz = self.ground(t)
        return np.full(len(ddz), self.com_height), ddz


__all__ = ["StepHeightProfile"]
