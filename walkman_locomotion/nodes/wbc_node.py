"""Whole-body torque controller node (thesis §5.3 + App. A): a thin adapter of WholeBodyController.

Subscribes the sensors (`runtime.SensorInput`; ground truth only if `estimator.use_ground_truth`)
and /wbc/reference; per state publishes /joint_command stamped with it, /estimated_state and
/wbc/diagnostics (CDR written in place); a repeated state gets the same command again. The latest
reference is used (none: the initial stance is held), with `reference_lockstep` the one of this
node's estimate of tick k - `reference_lag` (`runtime.lockstep`, deterministic whatever the load),
carried to the tick's time by the controller. Parameters: `WbcNodeConfig`'s and
`WbcConfig`'s (dotted: `qp.w_com`, ...).
"""

from __future__ import annotations

from typing import Any

from walkman_locomotion.control.wbc.config import WbcConfig
from walkman_locomotion.control.wbc.controller import WholeBodyController
from walkman_locomotion.nodes.parameters import WbcNodeConfig
from walkman_locomotion.nodes.runtime import SensorInput, TickStats, WalkmanNode, run_node
from walkman_locomotion.nodes.runtime.lockstep import ReferenceLockstep, WaitingStates
from walkman_locomotion.nodes.runtime.sensors import steady_clock
from walkman_msgs_py import topics
from walkman_msgs_py.params import declare_config
from walkman_msgs_py.qos import make_subscription
from walkman_msgs_py.records import OK, LocomotionReferenceRecord, SensorReadings
from walkman_msgs_py.time import seconds_to_nanoseconds
from walkman_msgs_py.wire import CommandWriter, DiagnosticsWriter, EstimatedStateWire, ReferenceWire


class WbcNode(WalkmanNode):
    """Sensors + reference in, WholeBodyController.command (published), then its report out.

    Attributes:
        node_config: the node's own parameters.  controller: the algorithm (injectable in tests).
        tick_stats: per-tick compute time (TICKSTATS line at shutdown).
    """

    def __init__(self, controller: WholeBodyController | None = None, **node_kwargs: Any) -> None:
        """Declare the parameters, build (or take: tests) the controller, wire the topics."""
        super().__init__("wbc", **node_kwargs)
        self.node_config = nc = declare_config(self, WbcNodeConfig)
        config = declare_config(self, WbcConfig)
        self.controller = controller or WholeBodyController(config)
        self.tick_stats = TickStats(self.get_name())
        self._reference: LocomotionReferenceRecord | None = None
        self._waiting = WaitingStates(nc.reference_timeout)  # states waiting for their reference
        period = seconds_to_nanoseconds(nc.reference_period)
        self._lockstep = (
            ReferenceLockstep(nc.reference_lag, period) if nc.reference_lockstep else None
        )
        self._answered: tuple[int, object] | None = None  # (stamp, command message)
        self._timeouts = 0
        self._command_pub = self.publisher(topics.JOINT_COMMAND)
        self._diagnostics_pub = self.publisher(topics.DIAGNOSTICS)
        self._estimate_pub = self.publisher(topics.ESTIMATED_STATE)
        self._reference_sub = make_subscription(
            self, topics.REFERENCE, self._on_reference, raw=True
        )
        self._write_command, self._write_diagnostics = CommandWriter(), DiagnosticsWriter()
        self._estimate_wire, self._reference_wire = EstimatedStateWire(), ReferenceWire()
        use_ground_truth = self.controller.config.estimator.use_ground_truth
        self._sensors = SensorInput(self, self._on_readings, use_ground_truth, self._command_pub)
        if self._lockstep is not None:  # wall clock: sim time stops while we wait
            self.create_timer(0.005, self._on_wait_timer, clock=steady_clock())
        self._last_status = OK

    def _on_reference(self, data: bytes) -> None:  # raw: walkman_msgs_py.wire
        self._reference = reference = self._reference_wire.from_cdr(data)
        if self._lockstep is not None:
            self._lockstep.add_reference(reference)
        self._try_step(timed_out=False)

    def _on_readings(self, readings: SensorReadings) -> None:
        stamp = seconds_to_nanoseconds(readings.t)
        if self._answered is not None and self._answered[0] == stamp:
            self._command_pub.publish(self._answered[1])  # the driver did not get it: again
            return
        self._waiting.add(readings)  # more than one only in reference_lockstep
        self._try_step(timed_out=False)

    def _on_wait_timer(self) -> None:
        if self._waiting:
            self._try_step(self._waiting.expired())

    def _planner_ready(self) -> bool:
        """Lockstep, the first tick: the planner's reference and estimate readers are there."""
        readers = self._estimate_pub.get_subscription_count()
        return bool(self._reference_sub.get_publisher_count() > 0) and (
            readers >= self.node_config.estimate_readers
        )

    def _try_step(self, timed_out: bool) -> None:
        while self._waiting and self._step(timed_out):
            timed_out = False

    def _log_timeout(self, lockstep: ReferenceLockstep, t: float) -> None:
        self._timeouts += 1
        got = "none" if self._reference is None else f"{self._reference.t:.3f} s"
        expected = lockstep.expected() if lockstep.started else 0
        self.get_logger().warning(
            f"t={t:.3f}: no reference for the estimate of {expected * 1e-9:.3f} s after "
            f"{self.node_config.reference_timeout} s (wall); going on with the latest ({got}); "
            f"{self._timeouts} timeouts so far"
        )

    def _step(self, timed_out: bool) -> bool:
        """Answer the oldest waiting state if its reference is there (or `timed_out`)."""
        readings, lockstep = self._waiting.oldest, self._lockstep
        if lockstep is not None and not lockstep.ready(self._planner_ready):
            if not timed_out:
                return False
            self._log_timeout(lockstep, readings.t)
        self._waiting.pop()
        self.tick_stats.start()
        reference = self._reference
        if lockstep is not None and lockstep.started:
            reference = lockstep.reference() or reference  # None: timed out, the latest
        command_msg = self._write_command(self.controller.command(readings, reference))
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
        if lockstep is not None:
            lockstep.published(estimate.t)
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
