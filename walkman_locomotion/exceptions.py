"""Walkman's exception tree (STYLE principle 9): one base, a subclass per concern.

Messages state what was received and what was expected.
"""

from walkman_msgs_py.errors import ContractError, WalkmanError


class ScenarioError(WalkmanError):
    """A scenario file is malformed: names the file, the field and what was expected."""


class ConfigError(WalkmanError):
    """An algorithm configuration value is out of range or inconsistent."""


class InfeasibleQP(WalkmanError):
    """A QP solver found no solution; carries the problem for post-mortem.

    Attributes:
        problem: whatever the raiser found useful (matrices, status), may be None.
    """

    def __init__(self, message: str, problem: object | None = None) -> None:
        """The message, and the problem for post-mortem (None when there is none)."""
        super().__init__(message)
        self.problem = problem


class UnreachableFootstep(WalkmanError):
    """A commanded footstep is outside kinematic reach, crosses the other foot or has bad timing."""


class PlanningError(WalkmanError):
    """A planner cannot produce a plan (diverging forward simulation, no feasible footstep)."""


class EstimationError(WalkmanError):
    """The state estimator cannot produce a state (no contact, non-finite sensor data)."""


__all__ = [
    "ConfigError",
    "ContractError",
    "EstimationError",
    "InfeasibleQP",
    "PlanningError",
    "ScenarioError",
    "UnreachableFootstep",
    "WalkmanError",
]
