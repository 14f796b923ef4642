"""Scenarios: the YAML schema, its loader, the command schedule and the pass/fail criteria.

from walkman_locomotion.scenario import load_scenario
scenario = load_scenario("scenarios/stand.yaml")   # ScenarioError names file + field on errors
"""

from walkman_locomotion.scenario.loader import load_scenario, parse_scenario
from walkman_locomotion.scenario.schema import (
    BoxTerrain,
    Criterion,
    Disturbance,
    FallRule,
    FlatTerrain,
    FootstepCommand,
    FootstepSpec,
    PhysicsSpec,
    RobotSpec,
    Scenario,
    SlopeTerrain,
    VelocityCommand,
)

__all__ = [
    "BoxTerrain",
    "Criterion",
    "Disturbance",
    "FallRule",
    "FlatTerrain",
    "FootstepCommand",
    "FootstepSpec",
    "PhysicsSpec",
    "RobotSpec",
    "Scenario",
    "SlopeTerrain",
    "VelocityCommand",
    "load_scenario",
    "parse_scenario",
]
