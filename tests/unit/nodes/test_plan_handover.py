"""PlanHandover: the MPC planner takes a footstep plan at a fixed sim instant, whenever it came."""

from __future__ import annotations

import pytest

from walkman_locomotion.nodes.runtime.lockstep import PlanHandover

DELAY, PERIOD = 0.02, 0.1  # [s] the lockstep plan_delay and decision_period


def _taken_at(handover: PlanHandover, t0: float, arrival: float) -> float:
    """The first 1 ms tick at which the plan offered at `arrival` is handed over."""
    handover.offer(["step"], t0, arrival)
    t = arrival
    while (handed := handover.due(t)) is None:
        t = round(t + 0.001, 9)
        assert t < arrival + 2.0, "never handed over"
    assert handed == (["step"], t0)
    return t


@pytest.mark.parametrize("period", [0.0, PERIOD])
def test_plans_from_standing_and_touch_downs_keep_their_instants(period: float) -> None:
    """From standing: at the start; re-made at a touch-down: plan_delay after it, for any
    delivery delay below it (the timing of every plan without corrections, grid or not)."""
    for arrival in (1.05, 1.06, 1.12):  # a start_delay (0.1 s) before it, at most plan_delay late
        assert _taken_at(PlanHandover(DELAY, period), 1.15, arrival) == pytest.approx(1.15)
    for t0 in (1.15, 1.123):  # on the grid, and a late touch-down
        for lag in (0.0, 0.004, 0.019):
            taken = _taken_at(PlanHandover(DELAY, period), t0, round(t0 + lag, 3))
            assert taken == pytest.approx(round(t0 + DELAY, 3), abs=1e-9)


def test_a_plan_changed_mid_step_is_taken_plan_delay_after_its_decision_instant() -> None:
    """A correction merged at the decision instant 1.45 s into the plan of the touch-down at
    1.15 s: taken at 1.47 s whenever it came before; without the grid, on receipt."""
    for lag in (0.0, 0.003, 0.015, 0.019):
        arrival = round(1.45 + lag, 3)
        assert _taken_at(PlanHandover(DELAY, PERIOD), 1.15, arrival) == pytest.approx(1.47)
        assert _taken_at(PlanHandover(DELAY), 1.15, arrival) == arrival
    handover = PlanHandover(DELAY, PERIOD)  # a later plan replaces one not yet handed over
    handover.offer(["old"], 1.15, 1.451)
    assert handover.due(1.46) is None
    handover.offer(["new"], 1.15, 1.462)
    assert handover.due(1.469) is None and handover.due(1.47) == (["new"], 1.15)
