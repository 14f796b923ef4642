"""Simulator bridge node: MuJoCo WALK-MAN on the ROS graph (DEVELOPERS.md, "The loop").

Publishes /imu, /l_foot_ft, /r_foot_ft, /joint_states (last of the sensors), /clock and
(/ground_truth/odom) per tick; applies /joint_command (lockstep: the answer to the last state, or
with `command_delay` 1 the one before; realtime: wall-paced, damping after `command_timeout`).
Prints `PROGRESS sim_time= rtf=` per wall second, `TICKSTATS ...` at exit:
    python -m walkman_sim_bridge.node --ros-args -p mode:=lockstep -p duration:=5.0
"""

from __future__ import annotations

import time
from typing import Any

from rclpy.serialization import serialize_message
from rclpy.utilities import ok

from walkman_locomotion.nodes.runtime import (
    TickStats,
    WalkmanNode,
    unmatched_publishers,
    wait_for_acks,
)
from walkman_locomotion.nodes.runtime.driver_loop import (
    publish_initial_state,
    run_driver,
    wait_for_answer,
    wait_until,
)
from walkman_locomotion.nodes.runtime.lockstep import StateAnswers
from walkman_msgs_py import topics
from walkman_msgs_py.params import declare_config
from walkman_msgs_py.qos import make_subscription
from walkman_msgs_py.records import JointCommandRecord
from walkman_msgs_py.validation import JointCommandValidator
from walkman_sim_bridge.config import BridgeConfig, SimParameters, sim_config_from_parameters
from walkman_sim_bridge.pacing import CommandSelector, CommandWatchdog, ProgressMeter
from walkman_sim_bridge.ros_messages import SensorMessages
from walkman_sim_bridge.simulator import MujocoSimulator


class SimBridgeNode(WalkmanNode):
    """Thin adapter around `MujocoSimulator` (injectable, for in-process tests)."""

    def __init__(self, simulator: MujocoSimulator | None = None, **node_kwargs: Any) -> None:
        """Declare the parameters, build (or take) the simulator, reset it, create the endpoints."""
        super().__init__("sim_bridge", **node_kwargs)
        self.bridge = bridge = declare_config(self, BridgeConfig)
        self.executor_kind = bridge.executor
        params: Any = declare_config(self, SimParameters)
        self.sim = simulator or MujocoSimulator(sim_config_from_parameters(params, *bridge.world()))
        self.tick_stats = TickStats(self.get_name())
        self.msgs = SensorMessages(self.sim.reset(), serialize_message)
        validate = JointCommandValidator(self.sim.joint_names, self.sim.effort_limit)
        self._commands_in = CommandSelector(validate, self._damping)
        self._out = [(self.publisher(t), p.buffer) for t, p in self.msgs.in_order]
        self._joint_states = next(pub for pub, _ in self._out if pub.topic_name == "/joint_states")
        self._commands = make_subscription(self, topics.JOINT_COMMAND, self._on_command, raw=True)
        self._realtime = bridge.mode == "realtime"
        self._inbox: list[Any] = []  # realtime: commands since the last tick
        self._answers = StateAnswers(self.msgs.stamp_ns, bridge.command_delay)  # lockstep
        self.watchdog = CommandWatchdog(bridge.command_timeout, time.monotonic())
        self._progress = ProgressMeter(time.monotonic(), 0.0)
        self._end_tick = round(bridge.duration * self.sim.config.control_rate)

    def _on_command(self, data: bytes) -> None:  # raw: read by walkman_msgs_py.cdr
        if self._realtime:
            self._inbox.append(data)
        else:
            self._answers.add(data)

    def publish(self) -> None:
        """Publish this tick's messages (serialized, refilled in place), in `msgs.in_order`."""
        for pub, buffer in self._out:
            pub.publish(bytes(buffer))

    def _damping(self) -> JointCommandRecord:
        sim = self.sim
        return JointCommandRecord.damping(sim.time, sim.joint_names, self.bridge.damping_kd)

    def advance(self, msgs: list[Any]) -> bool:
        """One tick: apply `msgs` (none: hold), step, publish. False once `duration` is reached."""
        self.tick_stats.start()
        cmd, good, errors = self._commands_in.select(msgs)
        for error in errors:  # rate-limited
            self.get_logger().warning(f"rejected /joint_command: {error}", throttle_duration_sec=1)
        if self._realtime:
            if transition := self.watchdog.update(good, time.monotonic()):
                self.get_logger().warning(transition)
                cmd = self._damping() if self.watchdog.damping else cmd
        self.msgs.fill(self.sim.step(cmd))
        if not self._realtime:
            self._answers.published(self.msgs.stamp_ns)
        self.publish()
        self.tick_stats.stop()
        if line := self._progress.update(time.monotonic(), self.sim.time):
            print(line, flush=True)
        return self._end_tick <= 0 or self.sim.tick < self._end_tick

    def _matched(self) -> bool:
        """Readers: /joint_states `expected_subscribers`, others `startup_readers`; a commander."""
        n = self.bridge.expected_subscribers
        return n == 0 or (
            self._joint_states.get_subscription_count() >= n
            and self._commands.get_publisher_count() >= 1
            and not unmatched_publishers(self, self.bridge.startup_readers, self.journaled_topics)
        )

    def run(self, executor: Any) -> None:
        """Publish the initial state until answered, then tick until `duration` or shutdown."""
        answered = self._answers.answered
        again = self.bridge.startup_republish
        publish_initial_state(
            executor, self._matched, lambda: self._realtime or bool(answered()), self.publish, again
        )
        self.watchdog.restart(time.monotonic())
        self._progress.restart(time.monotonic(), self.sim.time)
        period, deadline = 1.0 / self.sim.config.control_rate, time.monotonic()
        while self.sim.tick % 100 or ok():  # rclpy's ok() is not free: not every tick
            if not self._realtime:
                msgs = wait_for_answer(
                    self, executor, self._answers, self.publish, again, self.sim.time
                )
                if msgs is None:
                    return
            else:
                deadline = wait_until(executor, deadline, period)
                msgs, self._inbox = self._inbox, []
            if not self.advance(msgs):  # a lagging recorder gets everything before we exit
                print(self._progress.summary(), flush=True)
                wait_for_acks(self, timeout=10.0)
                return


def main(args: list[str] | None = None, node_class: type[SimBridgeNode] | None = None) -> None:
    """Run the bridge (or a subclass driving another simulator) until `duration` (exit 0)."""
    run_driver(node_class or SimBridgeNode, args)


if __name__ == "__main__":
    main()
