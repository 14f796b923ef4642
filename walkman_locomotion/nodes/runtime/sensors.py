"""The robot's sensors as one `SensorReadings` per tick, and the first answer held at start-up.

The node wakes for /joint_states only, which a driver publishes after /imu and both F/T of its
tick (docs/driver.md): those three are raw subscriptions on the node's polled helper, taken when
/joint_states comes, which spares the process a wake-up per message. Of a driver that sends them
later, a 1 ms steady timer, armed while a tick is incomplete, takes them. All are read by
`walkman_msgs_py.cdr` (no rclpy message built; the records are the same, tests/contract).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rclpy.clock import Clock
from rclpy.clock_type import ClockType

from walkman_locomotion.nodes.runtime.journal import JournaledPublisher
from walkman_locomotion.nodes.runtime.node import WalkmanNode
from walkman_locomotion.nodes.runtime.polling import take_raw
from walkman_locomotion.nodes.runtime.startup import declare_startup_readers
from walkman_msgs_py import cdr, topics
from walkman_msgs_py import conversions as cv
from walkman_msgs_py.qos import make_subscription
from walkman_msgs_py.records import LEFT, RIGHT, SensorReadings
from walkman_msgs_py.sync import StateAssembler

OnReadings = Callable[[SensorReadings], None]


def steady_clock() -> Any:
    """The wall clock timers use when sim time may stop (lockstep)."""
    return Clock(clock_type=ClockType.STEADY_TIME)


class AnswerGate:
    """Holds the newest tick until the answer publisher has matched the driver and the recorder.

    Checked every 10 ms of wall time; once open, the held tick (if any) is passed on: the first
    answer then reaches both, once. A journaled answer is not waited for by the recorder.

    Attributes:
        is_open: the answer's readers are there; ticks pass.
    """

    def __init__(
        self, node: WalkmanNode, answer: JournaledPublisher, readers: int, on_readings: OnReadings
    ) -> None:
        """Arm the check timer on `node`; `readers`: the node's `startup_readers`."""
        self.is_open = False
        self._answer, self._readers, self._on_readings = answer, readers, on_readings
        self._held: SensorReadings | None = None
        self._timer = node.create_timer(0.01, self._check, clock=steady_clock())

    def hold(self, readings: SensorReadings) -> None:
        """Keep `readings` (the newest) until the gate opens."""
        self._held = readings

    def _check(self) -> None:
        needed = 1 + (0 if self._answer.journaled else self._readers)
        if self._answer.get_subscription_count() < needed:
            return
        self._timer.cancel()  # type: ignore[no-untyped-call]  # rclpy's Timer.cancel is unannotated
        self.is_open = True
        if self._held is not None:
            held, self._held = self._held, None
            self._on_readings(held)


class SensorInput:
    """Subscribes /joint_states, /imu, both F/T (and ground truth); calls back per full tick.

    Attributes:
        assembler: the readings of each stamp, collected until complete.
    """

    def __init__(
        self,
        node: WalkmanNode,
        on_readings: OnReadings,
        ground_truth: bool = False,
        answer: JournaledPublisher | None = None,
    ) -> None:
        """Subscribe on `node`.

        Args:
            node: the node.
            on_readings: called with each complete tick.
            ground_truth: also wait for /ground_truth/odom.
            answer: the publisher of the answers (/joint_command): until it has matched the
                driver and the `startup_readers` (the recorder), the newest tick is held.
        """
        self.assembler = assembler = StateAssembler(expect_ground_truth=ground_truth)
        readers = declare_startup_readers(node)
        self._on_readings = on_readings
        self._add_wrench = assembler.add_wrench
        self._gate = None if answer is None else AnswerGate(node, answer, readers, on_readings)
        self._read_joint_state = cdr.JointStateReader()
        self._polled = [
            (node.polled_subscription(topics.IMU), self._add_imu),
            (node.polled_subscription(topics.LEFT_FT), self._add_left),
            (node.polled_subscription(topics.RIGHT_FT), self._add_right),
        ]
        self._retry = node.create_timer(0.001, self._on_retry, clock=steady_clock())
        self._retry.cancel()  # type: ignore[no-untyped-call]  # rclpy's Timer.cancel is unannotated
        make_subscription(node, topics.JOINT_STATES, self._on_joint_state, raw=True)
        if ground_truth:
            make_subscription(node, topics.GROUND_TRUTH, self._on_ground_truth)

    def _add_imu(self, data: bytes) -> SensorReadings | None:
        return self.assembler.add_imu(cdr.imu_from_cdr(data))

    def _add_left(self, data: bytes) -> SensorReadings | None:
        return self._add_wrench(LEFT, cdr.wrench_from_cdr(data))

    def _add_right(self, data: bytes) -> SensorReadings | None:
        return self._add_wrench(RIGHT, cdr.wrench_from_cdr(data))

    def _on_ground_truth(self, msg: Any) -> None:
        self._feed(self.assembler.add_ground_truth(cv.ground_truth_from_ros(msg)))

    def _feed(self, result: SensorReadings | None) -> None:
        if result is None:
            return
        if self._gate is not None and not self._gate.is_open:
            self._gate.hold(result)
            return
        self._on_readings(result)

    def _take_polled(self) -> None:
        for sub, add in self._polled:
            for data in take_raw(sub):
                self._feed(add(data))

    def _on_joint_state(self, data: bytes) -> None:
        self._take_polled()
        self._feed(self.assembler.add_joint_state(self._read_joint_state(data)))
        if self.assembler.pending:
            self._retry.reset()  # type: ignore[no-untyped-call]  # rclpy's Timer.reset is unannotated

    def _on_retry(self) -> None:
        self._take_polled()
        if not self.assembler.pending:
            self._retry.cancel()  # type: ignore[no-untyped-call]  # rclpy's Timer.cancel is unannotated
