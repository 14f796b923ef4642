"""Scenario node: publishes /robot_description (latched) and the scenario's command schedule.

Velocity commands go to /cmd_vel from their sim time on (re-sent every `cmd_vel_period` s of sim
time so a late-joining planner gets the current one); footstep plans go to /footsteps once, at
their sim time, as soon as a subscriber is matched. Sim time comes from /clock, taken every
`clock_poll_period` s of wall time from a polled subscription (no wake-up per 1 kHz message).
"""

from __future__ import annotations

from typing import Any

from std_msgs.msg import String

from walkman_locomotion.nodes.parameters import ScenarioNodeConfig, foot_size_pair
from walkman_locomotion.nodes.runtime import WalkmanNode, run_node, take_raw
from walkman_locomotion.nodes.runtime.sensors import steady_clock
from walkman_locomotion.scenario.schedule import (
    CommandSchedule,
    commands_from_json,
    footstep_plan_record,
    velocity_record,
)
from walkman_locomotion.scenario.schema import FootstepCommand, VelocityCommand
from walkman_msgs_py import cdr, topics
from walkman_msgs_py import conversions as cv
from walkman_msgs_py.params import declare_config


def robot_description(config: ScenarioNodeConfig) -> str:
    """The URDF text to publish."""
    if config.urdf_file:
        with open(config.urdf_file) as f:
            return f.read()
    import walkman_description

    return walkman_description.urdf_string(config.variant, foot_size_pair(config.foot_size))


class ScenarioNode(WalkmanNode):
    """Publishes the description once and the schedule at its sim times."""

    def __init__(self, urdf: str | None = None, **kwargs: Any) -> None:
        """Build it (see the class docstring)."""
        super().__init__("scenario", **kwargs)
        config = declare_config(self, ScenarioNodeConfig)
        commands = commands_from_json(config.commands)
        description = self.publisher(topics.ROBOT_DESCRIPTION)
        description.publish(String(data=urdf if urdf is not None else robot_description(config)))
        self.config = config
        self._schedule = CommandSchedule(commands)
        self._description = description  # keep the latched publisher alive
        self._cmd_vel = self.publisher(topics.CMD_VEL)
        has_steps = any(isinstance(c, FootstepCommand) for c in commands)
        self._footsteps = self.publisher(topics.FOOTSTEPS) if has_steps else None
        self._waiting: list[FootstepCommand] = []
        self._velocity: VelocityCommand | None = None
        self._next_velocity_send = float("inf")
        if commands:  # only when there is a schedule to keep
            clock = self.polled_subscription(topics.CLOCK)
            self.create_timer(
                config.clock_poll_period, lambda: self._take_clock(clock), clock=steady_clock()
            )
        self.get_logger().info(f"{len(commands)} commands scheduled; robot_description published")

    def _take_clock(self, subscription: Any) -> None:
        if taken := take_raw(subscription):
            self._on_clock(taken[-1])

    def _on_clock(self, data: bytes) -> None:  # raw rosgraph_msgs/Clock
        t = cdr.stamp_ns(data) * 1e-9
        for c in self._schedule.due(t):
            if isinstance(c, VelocityCommand):
                self._velocity, self._next_velocity_send = c, -float("inf")
                self.get_logger().info(
                    f"t={t:.3f} s: cmd_vel vx={c.vx} vy={c.vy} wz={c.wz} (due {c.t} s)"
                )
            else:
                self._waiting.append(c)
        if self._velocity is not None and t >= self._next_velocity_send:
            self._cmd_vel.publish(cv.velocity_command_to_ros(velocity_record(self._velocity)))
            period = self.config.cmd_vel_period
            self._next_velocity_send = t + period if period > 0 else float("inf")
        while (
            self._waiting
            and self._footsteps is not None
            and self._footsteps.get_subscription_count() > 0
        ):
            c = self._waiting.pop(0)
            self._footsteps.publish(cv.footstep_plan_to_ros(footstep_plan_record(c)))
            self.get_logger().info(
                f"t={t:.3f} s: footstep plan of {len(c.steps)} steps ({c.frame_id}, due {c.t} s)"
            )


def main(args: list[str] | None = None) -> None:
    """Run the scenario node."""
    run_node(ScenarioNode, args)


if __name__ == "__main__":
    main()
