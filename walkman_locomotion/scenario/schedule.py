"""A scenario's command schedule: which commands are due at a sim time, as records (no rclpy).

The orchestrator hands the schedule to the scenario node as JSON (`registry.commands_json`);
`commands_from_json` reads it back into schema records; `CommandSchedule.due(t)` pops them in time
order; `velocity_record` / `footstep_plan_record` convert them for `walkman_msgs_py.conversions`.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from walkman_locomotion.exceptions import ScenarioError
from walkman_locomotion.scenario.schema import (
    CommandSpec,
    FootstepCommand,
    FootstepSpec,
    VelocityCommand,
)
from walkman_msgs_py.records import (
    LEFT,
    RIGHT,
    FootstepPlanRecord,
    FootstepRecord,
    Pose,
    VelocityCommandRecord,
)


def commands_from_json(text: str) -> tuple[CommandSpec, ...]:
    """Parse the scenario node's `commands` parameter.

    Raises:
        ScenarioError: not the JSON that `registry.commands_json` writes.
    """
    try:
        items: list[dict[str, Any]] = json.loads(text or "[]")
        out: list[CommandSpec] = []
        for d in items:
            kind = d.pop("kind")
            if kind == "VelocityCommand":
                out.append(VelocityCommand(**d))
            elif kind == "FootstepCommand":
                steps = tuple(
                    FootstepSpec(**{**s, "position": tuple(s["position"])}) for s in d.pop("steps")
                )
                out.append(FootstepCommand(steps=steps, **d))
            else:
                raise ValueError(f"unknown command kind {kind!r}")
    except (ValueError, TypeError, KeyError, AttributeError) as e:
        raise ScenarioError(f"commands parameter: {e}; got {text[:200]!r}") from e
    return tuple(sorted(out, key=lambda c: c.t))


class CommandSchedule:
    """Commands in time order; `due(t)` returns (and consumes) those with c.t <= t."""

    def __init__(self, commands: tuple[CommandSpec, ...]) -> None:
        """Build it (see the class docstring)."""
        self._pending = sorted(commands, key=lambda c: c.t)

    def due(self, t: float) -> list[CommandSpec]:
        """Commands whose time [s] has come, oldest first."""
        n = next((i for i, c in enumerate(self._pending) if c.t > t + 1e-9), len(self._pending))
        out, self._pending = self._pending[:n], self._pending[n:]
        return out

    def __len__(self) -> int:
        """Number of pending commands."""
        return len(self._pending)


def velocity_record(c: VelocityCommand) -> VelocityCommandRecord:
    """The velocity command record of a schedule entry."""
    return VelocityCommandRecord(vx=c.vx, vy=c.vy, wz=c.wz)


def footstep_plan_record(c: FootstepCommand) -> FootstepPlanRecord:
    """The footstep plan record of a schedule entry (stamp 0: start on receipt)."""
    steps = tuple(
        FootstepRecord(
            side=LEFT if s.side == "left" else RIGHT,
            pose=Pose(
                np.array(s.position, dtype=float),
                np.array([0.0, 0.0, math.sin(s.yaw / 2), math.cos(s.yaw / 2)]),
            ),
            swing_height=s.swing_height,
            swing_duration=s.swing_duration,
            transfer_duration=s.transfer_duration,
        )
        for s in c.steps
    )
    return FootstepPlanRecord(0.0, c.frame_id, steps)
