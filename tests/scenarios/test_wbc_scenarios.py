"""The whole-body QP node balances WALK-MAN in MuJoCo, end to end, judged on the recording.

Each scenario's criteria (scenarios/*.yaml) are computed from run.mcap: CoP of each loaded foot in
its sole, |f_t| <= mu f_z, torques within limits, no foot lift or slip, plus the scenario's own
ones.
"""

from __future__ import annotations

import pytest

pytestmark = [pytest.mark.integration, pytest.mark.slow]

SCENARIOS = ["stand_wbc", "com_sway", "push_stand", "balance_with_arms"]


@pytest.mark.parametrize("name", SCENARIOS)
def test_scenario_passes(name: str, scenario_runs, failing) -> None:
    code, summary, tail = scenario_runs(name)
    assert summary, f"{name}: no summary.json\n{tail}"
    assert summary["status"] == "ok", f"{name}: {summary.get('error')}\n{tail}"
    assert not summary["fell"]["value"], f"{name}: fell ({summary['fell']})"
    assert summary["passed"], f"{name}: failing criteria: {failing(summary)}"
    assert code == 0


def test_shoulders_move_to_balance(scenario_runs) -> None:
    """§5.3.2: with low shoulder weights the arms take part in the balance (peak excursion)."""
    _, summary, _ = scenario_runs("balance_with_arms")
    excursion = [c for c in summary["criteria"] if c["metric"] == "joint_excursion"]
    assert excursion and excursion[0]["value"] is not None and excursion[0]["value"] >= 0.02
    print(f"balance_with_arms: peak shoulder excursion {excursion[0]['value']:.3f} rad")
