"""Standing controller node: joint PD around the initial posture + gravity compensation.

Subscribes the robot's sensors (encoders, IMU, foot F/T), publishes /joint_command stamped with the
stamp of the state it answers. The simplest controller that closes the loop end to end.
"""

from __future__ import annotations

import numpy as np

import walkman_description as wd
from walkman_locomotion.control.standing_controller import StandingConfig, StandingController
from walkman_locomotion.nodes.parameters import foot_size_pair
from walkman_locomotion.nodes.runtime import SensorInput, TickStats, WalkmanNode, run_node
from walkman_msgs_py import topics
from walkman_msgs_py.params import declare_config
from walkman_msgs_py.records import SensorReadings
from walkman_msgs_py.wire import CommandWriter


def build_controller(config: StandingConfig) -> StandingController:
    """The controller for the configured robot variant, holding its standing posture."""
    model = wd.load_pinocchio(config.variant, foot_size_pair(config.foot_size))
    names = wd.joint_names(config.variant)
    posture = wd.standing_posture(config.variant)
    return StandingController(config, model, names, np.array([posture.get(n, 0.0) for n in names]))


class StandingControllerNode(WalkmanNode):
    """Thin adapter: sensors in, StandingController.step, joint command out.

    Attributes:
        controller: the algorithm (injectable in tests).  tick_stats: per-tick compute time.
    """

    def __init__(self, controller: StandingController | None = None) -> None:
        """Declare the parameters, build (or take: tests) the controller, wire the topics."""
        super().__init__("standing_controller")
        config = declare_config(self, StandingConfig)
        self.controller = controller or build_controller(config)
        self.tick_stats = TickStats(self.get_name())
        self._publisher = self.publisher(topics.JOINT_COMMAND)
        self._serialize = CommandWriter()
        self._sensors = SensorInput(self, self._on_readings, answer=self._publisher)

    def _on_readings(self, readings: SensorReadings) -> None:
        self.tick_stats.start()
        command = self.controller.step(readings)
        self._publisher.publish(self._serialize(command))
        self.tick_stats.stop()


def main(args: list[str] | None = None) -> None:
    """Run the standing controller node."""
    run_node(StandingControllerNode, args)


if __name__ == "__main__":
    main()
