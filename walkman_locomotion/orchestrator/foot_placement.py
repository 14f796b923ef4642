"""`foot_placement:` of a scenario as nodes and parameters (docs/scenarios.md).

How footholds react to disturbances, chosen before any process starts:

- `mpc`: the footstep-optimizing MPC (eq. 3.7-3.8), `walking.optimize_footsteps: true`;
- `forward_model`: the predefined-footstep MPC (eq. 3.4) and the chapter-4
  `forward_model_replanner` as its own process, which corrects the footholds;
- `none`: the predefined-footstep MPC alone.

A scenario without the key runs its `nodes` as written (the loader has checked that the key,
when present, does not contradict them).
"""

from __future__ import annotations

import copy
import dataclasses

from walkman_locomotion.exceptions import ScenarioError
from walkman_locomotion.scenario.schema import FOOT_PLACEMENT_OPTIMIZE, REPLANNER, Scenario

MPC = "mpc_planner"


def with_foot_placement(scenario: Scenario) -> Scenario:
    """`scenario` with the nodes and parameters its `foot_placement` implies (itself without).

    Sets `nodes.mpc_planner.walking.optimize_footsteps`; `forward_model` adds the
    `forward_model_replanner` node (with its own `nodes` parameters if the file gives any),
    started after the scenario's other nodes and before the sim bridge.
    """
    choice = scenario.foot_placement
    if choice is None:
        return scenario
    nodes = copy.deepcopy(scenario.nodes)
    walking = nodes.setdefault(MPC, {}).setdefault("walking", {})
    walking["optimize_footsteps"] = FOOT_PLACEMENT_OPTIMIZE[choice]
    if choice == "forward_model":
        nodes[REPLANNER] = nodes.pop(REPLANNER, {})
    return dataclasses.replace(scenario, nodes=nodes)


def override_foot_placement(scenario: Scenario, choice: str) -> Scenario:
    """`scenario` with foot placement `choice` instead of its own (`walkman run --foot-placement`).

    The scenario's own replanner parameters are dropped with another choice, and its explicit
    `optimize_footsteps` gives way to the one `choice` implies.

    Raises:
        ScenarioError: `choice` is not one of FOOT_PLACEMENT_OPTIMIZE, or the scenario has no
            mpc_planner (no walking graph to configure).
    """
    source = scenario.source or scenario.name
    if choice not in FOOT_PLACEMENT_OPTIMIZE:
        raise ScenarioError(
            f"{source}: foot_placement: expected one of {list(FOOT_PLACEMENT_OPTIMIZE)}, "
            f"got {choice!r}"
        )
    if MPC not in scenario.nodes:
        raise ScenarioError(
            f"{source}: foot_placement: expected a walking graph: the MPC it configures under "
            f"nodes.mpc_planner, got {sorted(scenario.nodes)}"
        )
    nodes = copy.deepcopy(scenario.nodes)
    if choice != "forward_model":
        nodes.pop(REPLANNER, None)
    walking = nodes.get(MPC, {}).get("walking")
    if isinstance(walking, dict):
        walking.pop("optimize_footsteps", None)
    return dataclasses.replace(scenario, nodes=nodes, foot_placement=choice)
