"""Whole-body torque controller node (thesis §5.3 + App. A): a thin adapter of WholeBodyController.

Subscribes the sensors (assembled per stamp; /ground_truth/odom only if
`estimator.use_ground_truth`) and /wbc/reference; per state publishes /joint_command stamped with
it, /estimated_state and /wbc/diagnostics (CDR written in place: `walkman_msgs_py.wire`); a
repeated state (a driver's start-up re-publication) gets the same command again.

The latest reference is used (none: the initial stance is held); with `reference_lockstep` (set
in lockstep runs with an mpc_planner) the one of this node's estimate of tick k-1 for tick k: the
planner computes while the simulator steps, deterministic whatever the load. The first state
waits for `estimate_readers`; after `reference_timeout` s (wall) a tick goes on with the latest
reference, logged. Parameters: `WbcNodeConfig`'s and `WbcConfig`'s (dotted: `qp.w_com`, ...).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from walkman_locomotion.control.wbc_config import WbcConfig
from walkman_locomotion.control.whole_body_controller import WholeBodyController
from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.nodes.common import CommandWriter, TickStats, run_node, subscribe_sensors
from walkman_msgs_py import topics
from walkman_msgs_py.params import declare_config
from walkman_msgs_py.qos import make_publisher, make_subscription
from walkman_msgs_py.records import OK, LocomotionReferenceRecord, SensorReadings
from walkman_msgs_py.time import seconds_to_nanoseconds
from walkman_msgs_py.wire import DiagnosticsWriter, EstimatedStateWire, ReferenceWire


@dataclass(frozen=True)
class WbcNodeConfig:
    """The wbc node's own parameters (the controller's are WbcConfig)."""

    reference_lockstep: bool = False  # tick k waits for the reference of the estimate of tick k-1
    reference_timeout: float = 10.0  # [s] wall clock, then the latest reference is used (logged)
    estimate_readers: int = 1  # lockstep: the first tick waits for this many estimate readers

    def __post_init__(self) -> None:
        """Reject a non-positive timeout or reader count."""
        if not (self.reference_timeout > 0.0 and self.estimate_readers >= 1):
            raise ConfigError(f"reference_timeout > 0 s and estimate_readers >= 1 expected: {self}")


class WbcNode(Node):
    """Sensors + reference in, WholeBodyController.command (published), then its report out.

    Attributes:
        node_config: the node's own parameters.  controller: the algorithm (injectable in tests).
        tick_stats: per-tick compute time (TICKSTATS line at shutdown).
    """

    def __init__(self, controller: WholeBodyController | None = None, **node_kwargs: Any) -> None:
        """Declare the parameters, build (or take: tests) the controller, wire the topics."""
        super().__init__("wbc", **node_kwargs)
        self.node_config = declare_config(self, WbcNodeConfig)
        config = declare_config(self, WbcConfig)
        self.controller = controller or WholeBodyController(config)
        self.tick_stats = TickStats(self.get_name())
        self._reference: LocomotionReferenceRecord | None = None
        self._waiting: SensorReadings | None = None  # a state waiting for its reference
        self._wait_start = 0.0  # [s] monotonic
        self._expected: int | None = None  # [ns] stamp of the reference the next tick needs
        self._answered: tuple[int, object] | None = None  # (stamp, command message)
        self._timeouts = 0
        self._command_pub = make_publisher(self, topics.JOINT_COMMAND)
        self._diagnostics_pub = make_publisher(self, topics.DIAGNOSTICS)
        self._estimate_pub = make_publisher(self, topics.ESTIMATED_STATE)
        self._reference_sub = make_subscription(self, topics.REFERENCE, self._on_reference,
                                                raw=True)
        self._write_command, self._write_diagnostics = CommandWriter(), DiagnosticsWriter()
        self._estimate_wire, self._reference_wire = EstimatedStateWire(), ReferenceWire()
        subscribe_sensors(
            self,
            self._on_readings,
            ground_truth=self.controller.config.estimator.use_ground_truth,
            answer=self._command_pub,
        )
        if self.node_config.reference_lockstep:  # wall clock: sim time stops while we wait
            steady = Clock(clock_type=ClockType.STEADY_TIME)
            self.create_timer(0.005, self._on_wait_timer, clock=steady)
        self._last_status = OK

    def _on_reference(self, data: bytes) -> None:  # raw: walkman_msgs_py.wire
        self._reference = self._reference_wire.from_cdr(data)
        self._try_step(timed_out=False)

    def _on_readings(self, readings: SensorReadings) -> None:
        stamp = seconds_to_nanoseconds(readings.t)
        if self._answered is not None and self._answered[0] == stamp:
            self._command_pub.publish(self._answered[1])  # the driver did not get it: again
            return
        if self._waiting is None or seconds_to_nanoseconds(self._waiting.t) != stamp:
            self._wait_start = time.monotonic()
        self._waiting = readings
        self._try_step(timed_out=False)

    def _on_wait_timer(self) -> None:
        if self._waiting is not None:
            self._try_step(time.monotonic() - self._wait_start > self.node_config.reference_timeout)

    def _ready(self) -> bool:
        """Lockstep: the first tick waits for the planner, the others for their reference."""
        if self._expected is None:
            readers = self._estimate_pub.get_subscription_count()
            return self._reference_sub.get_publisher_count() > 0 and (
                readers >= self.node_config.estimate_readers
            )
        ref = self._reference
        return ref is not None and seconds_to_nanoseconds(ref.t) == self._expected

    def _try_step(self, timed_out: bool) -> None:
        readings = self._waiting
        if readings is None:
            return
        if self.node_config.reference_lockstep and not self._ready():
            if not timed_out:
                return
            self._timeouts += 1
            got = "none" if self._reference is None else f"{self._reference.t:.3f} s"
            self.get_logger().warning(
                f"t={readings.t:.3f}: no reference for the estimate of "
                f"{(self._expected or 0) * 1e-9:.3f} s after "
                f"{self.node_config.reference_timeout} s "
                f"(wall); going on with the latest ({got}); {self._timeouts} timeouts so far"
            )
        self._waiting = None
        self.tick_stats.start()
        command = self.controller.command(readings, self._reference)
        command_msg = self._write_command(command)
        self._command_pub.publish(command_msg)
        self.tick_stats.stop()
        for side in self.controller.early_touchdown.new:
            early = "" if self._reference is None else f" {self._reference.contact_change_in:.3f} s"
            self.get_logger().info(
                f"t={readings.t:.3f}: {('left', 'right')[side]} sole touched down{early} before "
                "its schedule (early_touchdown: a contact from now on)")
        diagnostics, estimate = self.controller.report()  # the robot has its command already
        self._answered = (seconds_to_nanoseconds(readings.t), command_msg)
        self._expected = seconds_to_nanoseconds(estimate.t)
        self._estimate_pub.publish(self._estimate_wire.to_cdr(estimate))  # the planner's input first
        self._diagnostics_pub.publish(self._write_diagnostics(diagnostics))
        if diagnostics.status != self._last_status:  # log status changes, not every tick
            self.get_logger().info(f"status {diagnostics.status}: {diagnostics.message}")
            self._last_status = diagnostics.status


def main(args: list[str] | None = None) -> None:
    """Run the wbc node."""
    run_node(WbcNode, args)


if __name__ == "__main__":
    main()
