"""The lockstep decision grid: when the footstep planner applies inputs (DEVELOPERS.md, "The loop").

In a lockstep run (`decision_period` > 0) inputs are applied at fixed instants of sim time, so
that a run is the same whatever their delivery delay: standing, the estimates crossing
(n + 1/2) * decision_period; walking, the touch-downs, and for foothold corrections (thesis ch. 4:
the step in the air too) also the decision instants half a period or more after the active plan's
start. The MPC planner, which takes a plan re-made while walking `plan_delay` after it was made,
tells from the plan's start and the time it came when that was (`plan_decided_at`).
"""

from __future__ import annotations

import math

CORRECTION = 1  # the kind of a foothold correction; 0: any other input (velocity, plan)


def _instants(x: float, period: float) -> int:
    """How many instants (n + 1/2) * period lie in (-inf, x]; 1e-9: 0.15 / 0.1 < 1.5 in floats."""
    return math.floor(x / period - 0.5 + 1e-9)


def decision_instant(t: float, previous: float, period: float) -> bool:
    """Whether an instant (n + 1/2) * `period` of sim time lies in (previous, t] [s].

    Inputs applied only there make a run independent of their delivery delay; `period` <= 0
    (or no previous estimate, -inf): every t is one.
    """
    if period <= 0.0 or previous == -math.inf:
        return True
    return _instants(t, period) > _instants(previous, period)


def plan_decided_at(t0: float, t: float, period: float) -> float:
    """When the footstep planner made a plan starting at `t0` [s] that is current at `t` [s].

    A plan is made at its start (a touch-down), before it (from standing) or, merging a
    correction while a step is walked, at a decision instant at least period / 2 after its start
    (`inputs_due`). Seen less than period / 2 after being made, it was made at the last decision
    instant by `t` if that lies period / 2 or more after t0, else at t0. `period` <= 0: t0.
    """
    if period <= 0.0:
        return t0
    last = (_instants(t, period) + 0.5) * period
    return last if last >= t0 + 0.5 * period - 1e-9 else t0


def inputs_due(
    kinds: set[int], walking: bool, t0: float, t: float, previous: float, period: float
) -> tuple[bool, bool]:
    """(other inputs, corrections) to apply at the estimate of `t` [s], but at a touch-down.

    Args:
        kinds: the kinds of the inputs waiting (CORRECTION or 0).
        walking: a step remains to be walked.
        t0: the active plan's start [s].
        t: the estimate's time [s].
        previous: the last estimate's time [s] (-inf: none).
        period: `decision_period` [s] (<= 0: every input at every estimate).

    Returns:
        Whether those waiting are due; at a touch-down every input is (the caller's rule).
    """
    instant = bool(kinds) and decision_instant(t, previous, period)
    other, corrections = instant and 0 in kinds, instant and CORRECTION in kinds
    if not (walking and period > 0.0):
        return other, corrections
    return False, corrections and plan_decided_at(t0, t, period) > t0


__all__ = ["CORRECTION", "decision_instant", "inputs_due", "plan_decided_at"]
