"""Simulator bridge node: MuJoCo WALK-MAN on the ROS graph (DEVELOPERS.md, "The loop").

Publishes /imu, /l_foot_ft, /r_foot_ft, /joint_states (last of the sensors), /clock and
(/ground_truth/odom) per tick;
applies /joint_command (lockstep: the answer to the last state, or with `command_delay` 1 the one
before it, stepping while the controller computes; realtime: wall-paced, damping after
`command_timeout`). Prints `PROGRESS sim_time= rtf=` per wall second, `TICKSTATS ...` at exit:
    python -m walkman_sim_bridge.node --ros-args -p mode:=lockstep -p duration:=5.0
"""

from __future__ import annotations

import time
from collections import OrderedDict
from typing import Any

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.serialization import serialize_message

from walkman_locomotion.nodes import common
from walkman_msgs_py import cdr, topics
from walkman_msgs_py.params import declare_config
from walkman_msgs_py.qos import make_publisher, make_subscription
from walkman_msgs_py.records import JointCommandRecord
from walkman_msgs_py.validation import JointCommandValidator
from walkman_sim_bridge.config import BridgeConfig, SimParameters, sim_config_from_parameters
from walkman_sim_bridge.pacing import CommandWatchdog, ProgressMeter
from walkman_sim_bridge.ros_messages import SensorMessages, newest_valid_command
from walkman_sim_bridge.simulator import MujocoSimulator


class SimBridgeNode(Node):
    """Thin adapter around `MujocoSimulator` (injectable, for in-process tests)."""

    def __init__(self, simulator: MujocoSimulator | None = None, **node_kwargs: Any) -> None:
        """Declare the parameters, build (or take) the simulator, reset it, create the endpoints."""
        super().__init__("sim_bridge", **node_kwargs)
        self.bridge = bridge = declare_config(self, BridgeConfig)
        params: Any = declare_config(self, SimParameters)
        self.sim = simulator or MujocoSimulator(sim_config_from_parameters(params, *bridge.world()))
        self.tick_stats = common.TickStats(self.get_name())
        self.msgs = SensorMessages(self.sim.reset(), serialize_message)
        self._validate = JointCommandValidator(self.sim.joint_names, self.sim.effort_limit)
        self._out = [(make_publisher(self, t), p.buffer) for t, p in self.msgs.in_order]
        self._joint_states = next(pub for pub, _ in self._out if pub.topic_name == "/joint_states")
        self._commands = make_subscription(self, topics.JOINT_COMMAND, self._on_command, raw=True)
        self._realtime = bridge.mode == "realtime"
        self._inbox: list[Any] = []  # realtime: commands since the last tick
        # lockstep: answers per state stamp, the last command_delay + 1 states published
        self._answers: OrderedDict[int, list[Any]] = OrderedDict({self.msgs.stamp_ns: []})
        self._good: JointCommandRecord | None = None
        self.watchdog = CommandWatchdog(bridge.command_timeout, time.monotonic())
        self._progress = ProgressMeter(time.monotonic(), 0.0)
        self._end_tick = round(bridge.duration * self.sim.config.control_rate)

    def _on_command(self, data: bytes) -> None:  # raw: read by walkman_msgs_py.cdr
        if self._realtime:
            self._inbox.append(data)
        elif len(data) >= 12 and (answers := self._answers.get(cdr.stamp_ns(data))) is not None:
            answers.append(data)

    def _answered(self) -> list[Any]:
        """Lockstep: the answers to the state the next step applies (command_delay states back).

        If none but a later state's (that state or its answer was lost: DDS keeps the order of a
        writer's samples), the latest answered state's.
        """
        answers = list(self._answers.values())
        if answers[0]:
            return answers[0]
        return next((a for a in reversed(answers) if a), answers[0])

    def publish(self) -> None:
        """Publish this tick's messages (serialized, refilled in place), in `msgs.in_order`."""
        for pub, buffer in self._out:
            pub.publish(bytes(buffer))

    def _accept(self, msgs: list[Any]) -> tuple[JointCommandRecord | None, bool]:
        """(command to apply, any valid): the newest valid of `msgs`, else None (hold) or damping.

        Damping only if no valid command ever came. Rejections are logged, rate-limited.
        """
        good, errors = newest_valid_command(msgs, self._validate)
        for error in errors:
            self.get_logger().warning(f"rejected /joint_command: {error}", throttle_duration_sec=1)
        if good is not None:
            self._good = good
            return good, True
        return (self._damping() if msgs and self._good is None else None), False

    def _damping(self) -> JointCommandRecord:
        sim = self.sim
        return JointCommandRecord.damping(sim.time, sim.joint_names, self.bridge.damping_kd)

    def advance(self, msgs: list[Any]) -> bool:
        """One tick: apply `msgs` (none: hold), step, publish. False once `duration` is reached."""
        self.tick_stats.start()
        cmd, good = self._accept(msgs)
        if self._realtime:
            if transition := self.watchdog.update(good, time.monotonic()):
                self.get_logger().warning(transition)
                cmd = self._damping() if self.watchdog.damping else cmd
        self.msgs.fill(self.sim.step(cmd))
        if not self._realtime:
            self._answers[self.msgs.stamp_ns] = []
            while len(self._answers) > self.bridge.command_delay + 1:
                self._answers.popitem(last=False)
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
            and not common.unmatched_publishers(self, self.bridge.startup_readers)
        )

    def run(self, executor: Any) -> None:
        """Once matched, publish the initial state (again every `startup_republish` s until, in
        lockstep, answered); then tick until `duration` (returns) or shutdown. In lockstep a state
        left unanswered `startup_republish` s is published again (a best-effort reader lost it).
        """
        republish = None
        while rclpy.ok() and not (republish and (self._realtime or self._answered())):
            if republish is None and self._matched():
                republish = time.monotonic()
            if republish and time.monotonic() >= republish:
                self.publish()
                republish = time.monotonic() + self.bridge.startup_republish
            executor.spin_once(timeout_sec=0.005)
        self.watchdog.restart(time.monotonic())
        self._progress.restart(time.monotonic(), self.sim.time)
        period, deadline = 1.0 / self.sim.config.control_rate, time.monotonic()
        bridge = self.bridge
        while self.sim.tick % 100 or rclpy.ok():  # (~3 us a call: not every tick)
            if not self._realtime:
                since = time.monotonic()
                while not (msgs := self._answered()):
                    executor.spin_once(timeout_sec=0.1)
                    if msgs := self._answered():
                        break
                    if not rclpy.ok():
                        return
                    common.take_leftovers(self)  # an answer no event announced
                    if not self._answered() and time.monotonic() - since > bridge.startup_republish:
                        self.get_logger().warning(
                            f"t={self.sim.time:.3f}: no answer for {bridge.startup_republish} s "
                            "(wall): publishing the state again"
                        )
                        self.publish()
                        since = time.monotonic()
            else:
                executor.spin_once(timeout_sec=0.0)  # a late tick still reads its commands
                while (wait := deadline - time.monotonic()) > 0.0:
                    executor.spin_once(timeout_sec=wait)
                deadline = max(deadline + period, time.monotonic() - 20 * period)  # catch up <= 20
                msgs, self._inbox = self._inbox, []
            if not self.advance(msgs):  # a lagging recorder gets everything before we exit
                print(self._progress.summary(), flush=True)
                common.wait_for_acks(self, timeout=10.0)
                return


def main(args: list[str] | None = None, node_class: type[SimBridgeNode] | None = None) -> None:
    """Run the bridge (or a subclass driving another simulator) until `duration` (exit 0), Ctrl-C
    or SIGTERM.
    """
    rclpy.init(args=args)
    node, journal = None, None
    try:
        node = (node_class or SimBridgeNode)()
        journal = common.journal_publications(node)
        events = node.bridge.executor == "events"
        executor = EventsExecutor() if events else SingleThreadedExecutor()
        executor.add_node(node)
        print("SIM_BRIDGE READY", flush=True)
        with common.profiled(node.get_name()):
            node.run(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        if rclpy.ok():  # a real error, not a publish racing the Ctrl-C / SIGTERM shutdown
            raise
    finally:
        if node is not None:
            print(node.tick_stats.line(), flush=True)
            node.destroy_node()
        if journal is not None:
            journal.close()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
