"""Whole-body torque controller node (thesis §5.3 + App. A): a thin adapter of WholeBodyController.

Subscribes the sensors (assembled per stamp; /ground_truth/odom only if
`estimator.use_ground_truth`) and /wbc/reference; per state publishes /joint_command stamped with
it, /estimated_state and /wbc/diagnostics (CDR written in place: `walkman_msgs_py.wire`); a
repeated state (a driver's start-up re-publication) gets the same command again.

The latest reference is used (none: the initial stance is held); with `reference_lockstep` (set
in lockstep runs with an mpc_planner) the one of this node's estimate of tick k - `reference_lag`
for tick k: the planner computes while the simulator steps (lag 1) or while this node computes too
(lag 2), deterministic whatever the load; with a `reference_period` (the planner's), the last one
the planner answered by then. The controller carries the reference to the tick's time
(`reference_extrapolation`). The first state
waits for `estimate_readers`; after `reference_timeout` s (wall) a tick goes on with the latest
reference, logged. Parameters: `WbcNodeConfig`'s and `WbcConfig`'s (dotted: `qp.w_com`, ...).
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from walkman_locomotion.control.wbc.config import WbcConfig
from walkman_locomotion.control.wbc.controller import WholeBodyController
from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.nodes.common import CommandWriter, TickStats, run_node, subscribe_sensors
from walkman_msgs_py import topics
from walkman_msgs_py.params import declare_config
from walkman_msgs_py.qos import make_publisher, make_subscription
from walkman_msgs_py.records import OK, LocomotionReferenceRecord, SensorReadings
from walkman_msgs_py.time import opens_period, seconds_to_nanoseconds
from walkman_msgs_py.wire import DiagnosticsWriter, EstimatedStateWire, ReferenceWire


@dataclass(frozen=True)
class WbcNodeConfig:
    """The wbc node's own parameters (the controller's are WbcConfig)."""

    reference_lockstep: bool = False  # tick k waits for the reference of an estimate before
    reference_lag: int = 1  # [ticks] lockstep: tick k uses the reference of the estimate of k - lag
    # [s] lockstep: the planner answers the first estimate of each period (its `reference_period`)
    reference_period: float = 0.0
    reference_timeout: float = 10.0  # [s] wall clock, then the latest reference is used (logged)
    estimate_readers: int = 1  # lockstep: the first tick waits for this many estimate readers

    def __post_init__(self) -> None:
        """Reject a non-positive timeout, reader count or lag, a period outside [0, 0.1] s."""
        if not (
            self.reference_timeout > 0.0
            and self.estimate_readers >= 1
            and self.reference_lag >= 1
            and 0.0 <= self.reference_period <= 0.1
        ):
            raise ConfigError(
                "reference_timeout > 0 s, estimate_readers >= 1, reference_lag >= 1 "
                f"and reference_period in [0, 0.1] s expected: {self}"
            )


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
        self._waiting: deque[SensorReadings] = deque()  # states waiting for their reference
        self._wait_start = 0.0  # [s] monotonic
        # [ns] stamps of the last reference_lag estimates: the next tick needs the oldest's
        self._estimates: deque[int] = deque(maxlen=self.node_config.reference_lag)
        # [ns] those of them the planner answers (`reference_period`) and the one before
        self._planned: deque[int] = deque(maxlen=self.node_config.reference_lag + 1)
        self._period = seconds_to_nanoseconds(self.node_config.reference_period)
        self._references: dict[int, LocomotionReferenceRecord] = {}  # lockstep: by stamp [ns]
        self._answered: tuple[int, object] | None = None  # (stamp, command message)
        self._timeouts = 0
        self._command_pub = make_publisher(self, topics.JOINT_COMMAND)
        self._diagnostics_pub = make_publisher(self, topics.DIAGNOSTICS)
        self._estimate_pub = make_publisher(self, topics.ESTIMATED_STATE)
        self._reference_sub = make_subscription(
            self, topics.REFERENCE, self._on_reference, raw=True
        )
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
        self._reference = reference = self._reference_wire.from_cdr(data)
        if self.node_config.reference_lockstep:
            self._references[seconds_to_nanoseconds(reference.t)] = reference
        self._try_step(timed_out=False)

    def _on_readings(self, readings: SensorReadings) -> None:
        stamp = seconds_to_nanoseconds(readings.t)
        if self._answered is not None and self._answered[0] == stamp:
            self._command_pub.publish(self._answered[1])  # the driver did not get it: again
            return
        waiting = self._waiting  # non-empty only in reference_lockstep
        if waiting and seconds_to_nanoseconds(waiting[-1].t) == stamp:
            waiting[-1] = readings  # a re-publication
        else:
            if not waiting:
                self._wait_start = time.monotonic()
            waiting.append(readings)  # each answered, in order (a driver with command_delay 1)
        self._try_step(timed_out=False)

    def _on_wait_timer(self) -> None:
        if self._waiting:
            self._try_step(time.monotonic() - self._wait_start > self.node_config.reference_timeout)

    def _ready(self) -> bool:
        """Lockstep: the first tick waits for the planner, the others for their reference."""
        if not self._estimates:
            readers = self._estimate_pub.get_subscription_count()
            return self._reference_sub.get_publisher_count() > 0 and (
                readers >= self.node_config.estimate_readers
            )
        return self._lockstep_reference() is not None

    def _expected(self) -> int:
        """[ns] The estimate whose reference tick k uses.

        That of k - `reference_lag` or, with a `reference_period`, the last the planner answered
        by then.
        """
        oldest = self._estimates[0]
        return max((s for s in self._planned if s <= oldest), default=oldest)

    def _lockstep_reference(self) -> LocomotionReferenceRecord | None:
        """The reference of the `_expected` estimate, if it came.

        Else a later estimate's (that estimate or its reference was lost: DDS keeps a writer's
        order), else None.
        """
        expected = self._expected()
        if expected in self._references:
            return self._references[expected]
        later = [stamp for stamp in self._references if stamp > expected]
        return self._references[max(later)] if later else None

    def _try_step(self, timed_out: bool) -> None:
        while self._waiting and self._step(timed_out):
            timed_out = False

    def _step(self, timed_out: bool) -> bool:
        """Answer the oldest waiting state if its reference is there (or `timed_out`)."""
        readings = self._waiting[0]
        if self.node_config.reference_lockstep and not self._ready():
            if not timed_out:
                return False
            self._timeouts += 1
            got = "none" if self._reference is None else f"{self._reference.t:.3f} s"
            expected = self._expected() if self._estimates else 0
            self.get_logger().warning(
                f"t={readings.t:.3f}: no reference for the estimate of "
                f"{expected * 1e-9:.3f} s after "
                f"{self.node_config.reference_timeout} s "
                f"(wall); going on with the latest ({got}); {self._timeouts} timeouts so far"
            )
        self._waiting.popleft()
        self._wait_start = time.monotonic()
        self.tick_stats.start()
        reference = self._reference
        if self.node_config.reference_lockstep and self._estimates:
            reference = self._lockstep_reference() or reference  # None: timed out, the latest
        command = self.controller.command(readings, reference)
        command_msg = self._write_command(command)
        self._command_pub.publish(command_msg)
        self.tick_stats.stop()
        for side in self.controller.early_touchdown.new:
            early = "" if reference is None else f" {reference.contact_change_in:.3f} s"
            self.get_logger().info(
                f"t={readings.t:.3f}: {('left', 'right')[side]} sole touched down{early} before "
                "its schedule (early_touchdown: a contact from now on)"
            )
        diagnostics, estimate = self.controller.report()  # the robot has its command already
        self._answered = (seconds_to_nanoseconds(readings.t), command_msg)
        if self.node_config.reference_lockstep:
            stamp = seconds_to_nanoseconds(estimate.t)
            if opens_period(stamp, self._estimates[-1] if self._estimates else None, self._period):
                self._planned.append(stamp)
            self._estimates.append(stamp)
            expected = self._expected()
            for stamp in [s for s in self._references if s < expected]:
                del self._references[stamp]
        self._estimate_pub.publish(self._estimate_wire.to_cdr(estimate))  # the planner's input 1st
        self._diagnostics_pub.publish(self._write_diagnostics(diagnostics))
        if diagnostics.status != self._last_status:  # log status changes, not every tick
            self.get_logger().info(f"status {diagnostics.status}: {diagnostics.message}")
            self._last_status = diagnostics.status
        return True


def main(args: list[str] | None = None) -> None:
    """Run the wbc node."""
    run_node(WbcNode, args)


if __name__ == "__main__":
    main()
