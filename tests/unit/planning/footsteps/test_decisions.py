"""The lockstep decision grid: which inputs the footstep planner applies at an estimate, and when
the MPC planner can tell a plan was made."""

from __future__ import annotations

import math

import pytest

from walkman_locomotion.planning.footsteps.decisions import (
    CORRECTION,
    decision_instant,
    inputs_due,
    plan_decided_at,
)

P = 0.1  # [s] the decision period of lockstep runs
BOTH = {0, CORRECTION}


def _ticks(t0: float, t1: float) -> list[float]:
    return [round(k * 0.001, 9) for k in range(round(t0 * 1000), round(t1 * 1000) + 1)]


def test_standing_every_input_waits_for_a_decision_instant() -> None:
    due = [t for t in _ticks(0.001, 0.3) if any(inputs_due(BOTH, False, 0.0, t, t - 0.001, P))]
    assert due == [0.05, 0.15, 0.25]
    assert inputs_due(BOTH, False, 0.0, 0.15, 0.149, P) == (True, True)
    assert inputs_due({CORRECTION}, False, 0.0, 0.15, 0.149, P) == (False, True)


def test_walking_corrections_wait_for_an_instant_half_a_period_after_the_plan_start() -> None:
    """Plan from 1.15 s (a touch-down): other inputs only at the next touch-down (the caller's
    rule); corrections at 1.25 s, 1.35 s, ... but not at an instant closer to the start."""
    t0 = 1.15
    due = [t for t in _ticks(1.15, 1.5) if inputs_due(BOTH, True, t0, t, t - 0.001, P)[1]]
    assert due == [1.25, 1.35, 1.45]
    assert not any(inputs_due(BOTH, True, t0, t, t - 0.001, P)[0] for t in _ticks(1.15, 1.5))
    late = 1.123  # a late touch-down: the instant 1.15 s is 27 ms after it, too close
    due = [t for t in _ticks(1.124, 1.3) if inputs_due(BOTH, True, late, t, t - 0.001, P)[1]]
    assert due == [1.25]
    assert inputs_due(BOTH, True, t0, 1.2, 1.199, 0.0) == (True, True)  # no grid: at once


def test_without_a_grid_every_input_is_due_at_every_estimate() -> None:
    for walking in (False, True):
        assert inputs_due(BOTH, walking, 0.0, 0.123, 0.122, 0.0) == (True, True)
    assert inputs_due(set(), False, 0.0, 0.15, 0.149, P) == (False, False)
    assert decision_instant(0.02, -math.inf, P)  # the first estimate


@pytest.mark.parametrize(
    ("t0", "now", "made"),
    [
        (1.15, 1.15, 1.15),  # made at the touch-down, seen at once
        (1.15, 1.169, 1.15),  # ... or up to plan_delay (<= P / 2) later
        (1.123, 1.16, 1.123),  # a late touch-down, the instant 1.15 s within P / 2 after it
        (1.15, 1.25, 1.25),  # a correction merged at 1.25 s
        (1.15, 1.268, 1.25),
        (1.123, 1.251, 1.25),
        (2.15, 1.9, 2.15),  # from standing, starting later
    ],
)
def test_the_mpc_planner_tells_when_a_plan_was_made(t0: float, now: float, made: float) -> None:
    assert plan_decided_at(t0, now, P) == pytest.approx(made, abs=1e-12)
    assert plan_decided_at(t0, now, 0.0) == t0
