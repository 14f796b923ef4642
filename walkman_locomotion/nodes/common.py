"""What every node adapter shares: sensor subscriptions assembled per tick, tick timing, main()."""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
from rclpy.clock import Clock, ClockType

from walkman_locomotion.recording.journal import JournalWriter
from walkman_msgs_py import cdr, topics
from walkman_msgs_py import conversions as cv
from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.qos import make_subscription, reader_qos_for
from walkman_msgs_py.records import LEFT, RIGHT, JointCommandRecord, SensorReadings
from walkman_msgs_py.sync import StateAssembler
from walkman_msgs_py.time import seconds_to_nanoseconds
from walkman_msgs_py.topics import message_class

READY = "WALKMAN NODE READY"
"""Printed by `run_node` once the node's publishers have their readers (the orchestrator waits)."""
STARTUP_READERS = "startup_readers"
"""ROS parameter: readers each publisher must have matched before READY (the recorder: 1)."""
JOURNAL, JOURNAL_TOPICS = "journal", "journal_topics"
"""ROS parameters: a journal file, and the comma-separated topics journaled there
(orchestrator/journal.py; set by the orchestrator, '' = none)."""
NOT_RECORDED = ("/rosout", "/parameter_events")


def subscribe_sensors(
    node: Any,
    on_readings: Callable[[SensorReadings], None],
    ground_truth: bool = False,
    answer: Any = None,
) -> StateAssembler:
    """Subscribe /joint_states, /imu, both F/T (and ground truth if asked); call back per full tick.

    Args:
        node: the rclpy node.
        on_readings: called with each complete tick.
        ground_truth: also wait for /ground_truth/odom.
        answer: the publisher of the answers (/joint_command). Until it has matched the driver
            and the `startup_readers` (the recorder), the newest tick is held, not passed on
            (checked every 10 ms of wall time): the first answer then reaches both, once.
    """
    assembler = StateAssembler(expect_ground_truth=ground_truth)
    recorder = declare_startup_readers(node)
    held: list[SensorReadings] = []
    gate: list[Any] = []  # the wall timer while the answer publisher lacks readers

    def release() -> None:  # a journaled answer is not waited for by the recorder
        journaled = answer.topic_name in getattr(node, "_walkman_journaled", set())
        if answer.get_subscription_count() < 1 + (0 if journaled else recorder):
            return
        gate.pop().cancel()
        if held:
            on_readings(held.pop())

    if answer is not None:
        gate.append(node.create_timer(0.01, release, clock=Clock(clock_type=ClockType.STEADY_TIME)))

    def feed(result: SensorReadings | None) -> None:
        if result is None:
            return
        if gate:
            held[:] = [result]
            return
        on_readings(result)

    # Raw subscriptions read by walkman_msgs_py.cdr: ~5-10 us a message instead of ~35-50 us to
    # build rclpy's Python message and convert it (the records are the same, tests/contract).
    # One wake-up a tick: the executor wakes for /joint_states only, which a driver publishes
    # after /imu and both F/T of its tick (docs/driver.md); those three are on a helper node no
    # executor spins and are taken when it comes (~90 us of the wbc's CPU a tick less than a
    # wake-up each, bench_walk). Of a driver that sends them later, a 1 ms steady timer, armed
    # while a tick is incomplete, takes them.
    read_joint_state = cdr.JointStateReader()
    add_wrench = assembler.add_wrench
    polled = [
        (polled_subscription(node, topics.IMU), lambda b: assembler.add_imu(cdr.imu_from_cdr(b))),
        (
            polled_subscription(node, topics.LEFT_FT),
            lambda b: add_wrench(LEFT, cdr.wrench_from_cdr(b)),
        ),
        (
            polled_subscription(node, topics.RIGHT_FT),
            lambda b: add_wrench(RIGHT, cdr.wrench_from_cdr(b)),
        ),
    ]

    def take_polled() -> None:
        for sub, add in polled:
            for data in take_raw(sub):
                feed(add(data))

    def on_joint_state(data: bytes) -> None:
        take_polled()
        feed(assembler.add_joint_state(read_joint_state(data)))
        if assembler.pending:
            retry.reset()

    def on_retry() -> None:
        take_polled()
        if not assembler.pending:
            retry.cancel()

    retry = node.create_timer(0.001, on_retry, clock=Clock(clock_type=ClockType.STEADY_TIME))
    retry.cancel()
    make_subscription(node, topics.JOINT_STATES, on_joint_state, raw=True)
    if ground_truth:
        make_subscription(
            node,
            topics.GROUND_TRUTH,
            lambda m: feed(assembler.add_ground_truth(cv.ground_truth_from_ros(m))),
        )
    node._walkman_sensor_assembler = assembler  # keep alive with the node
    return assembler


def polled_subscription(node: Any, topic: topics.Topic) -> Any:
    """A raw subscription to `topic` (reader QoS) that no executor wakes for (`take_raw`).

    A wake-up per message costs a process ~35 us of CPU. It belongs to a helper node
    `<name>_polled` with the node's namespace and topic remaps (not the process's `__node`
    remap), made once and destroyed with the node.
    """
    helper = getattr(node, "_walkman_polled_node", None)
    if helper is None:
        import rclpy

        helper = rclpy.create_node(
            f"{node.get_name()}_polled",
            namespace=node.get_namespace(),
            context=node.context,
            use_global_arguments=False,
            start_parameter_services=False,
        )
        node._walkman_polled_node, destroy = helper, node.destroy_node

        def destroy_both() -> None:
            helper.destroy_node()
            destroy()

        node.destroy_node = destroy_both
    name = node.resolve_topic_name(topic.name)
    return helper.create_subscription(
        message_class(topic.type), name, _untaken, reader_qos_for(topic), raw=True
    )


def take_waiting(subscription: Any) -> list[tuple[Any, dict]]:
    """Every (message, info) waiting in `subscription` (oldest first; bytes if it is raw)."""
    taken = []
    with subscription.handle:
        handle, msg_type, raw = subscription.handle, subscription.msg_type, subscription.raw
        while (msg_info := handle.take_message(msg_type, raw)) is not None:
            taken.append(msg_info)
    return taken


def take_raw(subscription: Any) -> list[bytes]:
    """Every message waiting in a raw `subscription` (oldest first)."""
    return [data for data, _ in take_waiting(subscription)]


def _untaken(data: bytes) -> None:
    """The callback of a `polled_subscription` (never called: its messages are taken)."""


class CommandWriter:
    """JointCommandRecord -> walkman_msgs/JointCommand CDR bytes, for `publisher.publish(bytes)`.

    The message is built by the contract's `joint_command_to_ros` and serialized once per joint
    order; later commands only rewrite its stamp and numbers in place (~3 instead of ~25 us).
    """

    def __init__(self) -> None:
        """Nothing serialized yet."""
        self._names: tuple[str, ...] | None = None
        self._buffer = bytearray()
        self._arrays: list[np.ndarray] = []

    def __call__(self, r: JointCommandRecord) -> bytes:
        """The serialized command."""
        values = (r.q_ref, r.v_ref, r.tau_ref, r.kp, r.kd)
        if r.names == self._names and all(
            a.shape == np.shape(v) for a, v in zip(self._arrays, values, strict=True)
        ):
            cdr.set_stamp(self._buffer, seconds_to_nanoseconds(r.t))
            for a, v in zip(self._arrays, values, strict=True):
                a[:] = v
        else:
            from rclpy.serialization import serialize_message

            self._arrays = []  # release the views before replacing the buffer
            self._buffer = bytearray(serialize_message(cv.joint_command_to_ros(r)))
            offsets = cdr.JointCommandReader().offsets(bytes(self._buffer))
            self._arrays = [np.frombuffer(self._buffer, "<f8", n, o) for o, n in offsets]
            self._names = r.names
        return bytes(self._buffer)


class TickStats:
    """Per-tick compute time; `line()` is the parsable TICKSTATS line the benchmarks read.

    Also the process CPU time from the first tick on (all threads: executor, DDS, callbacks),
    unless `process_cpu` is False (a node sharing its process: the host's line has it).
    """

    def __init__(self, node_name: str, process_cpu: bool = True) -> None:
        self.node_name = node_name
        self.process_cpu = process_cpu
        self._samples: list[float] = []
        self._t0 = 0.0
        self._cpu0: float | None = None

    def start(self) -> None:
        """Mark the beginning of a tick."""
        self._t0 = time.perf_counter()
        if self._cpu0 is None:
            self._cpu0 = time.process_time()

    def stop(self) -> None:
        """Mark the end of a tick."""
        self._samples.append(time.perf_counter() - self._t0)

    def line(self) -> str:
        """'TICKSTATS node=<name> median_us=<x> p99_us=<y> n=<n> cpu_us_per_tick=<z>'."""
        if not self._samples:
            return f"TICKSTATS node={self.node_name} median_us=nan p99_us=nan n=0"
        s = np.array(self._samples) * 1e6
        line = (
            f"TICKSTATS node={self.node_name} median_us={np.median(s):.1f} "
            f"p99_us={np.percentile(s, 99):.1f} n={len(s)}"
        )
        if not self.process_cpu:
            return line
        cpu = (time.process_time() - (self._cpu0 or 0.0)) * 1e6 / len(s)
        return f"{line} cpu_us_per_tick={cpu:.1f}"


def declare_startup_readers(node: Any) -> int:
    """The node's `startup_readers` parameter (declared, default 0, if not yet)."""
    if not node.has_parameter(STARTUP_READERS):
        node.declare_parameter(STARTUP_READERS, 0)
    return int(node.get_parameter(STARTUP_READERS).value)


def unmatched_publishers(node: Any, readers: int) -> list[str]:
    """Topics of `node`'s publishers (not rclpy's, not journaled) with < `readers` readers.

    The count is the DDS writer's matched readers: a message published once it is reached is
    delivered to them (reliable QoS), so a graph whose publishers all reach the recorder before
    the clock starts loses nothing to start-up discovery.
    """
    skipped = set(NOT_RECORDED) | getattr(node, "_walkman_journaled", set())
    return [
        p.topic_name
        for p in node.publishers
        if p.topic_name not in skipped and p.get_subscription_count() < readers
    ]


def journal_publications(node: Any) -> JournalWriter | None:
    """Also append what `node` publishes on its `journal_topics` to its `journal` file.

    Call once its publishers exist. Each such publisher's `publish` is wrapped: DDS first, then
    the journal (bytes as given, a message object serialized). Those topics are then not waited
    for by `unmatched_publishers` (the recorder does not subscribe them). None when `journal`
    is '' (the default: a node started by hand publishes as any ROS node).

    Raises:
        ContractError: a journal topic not in the topic table, or without a header stamp.
    """
    from rclpy.serialization import serialize_message

    for name in (JOURNAL, JOURNAL_TOPICS):
        if not node.has_parameter(name):
            node.declare_parameter(name, "")
    path = str(node.get_parameter(JOURNAL).value)
    wanted = {t for t in str(node.get_parameter(JOURNAL_TOPICS).value).split(",") if t}
    if not path or not wanted:
        return None
    writer = JournalWriter(path)
    for pub in node.publishers:
        if pub.topic_name not in wanted:
            continue
        topic = topics.TOPICS.get(pub.topic_name)
        if topic is None:
            raise ContractError(f"journal topic {pub.topic_name} is not in the topic table")
        channel, publish = writer.channel(topic.name, topic.type), pub.publish

        def publish_and_journal(msg: Any, publish: Any = publish, channel: int = channel) -> None:
            publish(msg)
            writer.write(channel, msg if isinstance(msg, bytes) else serialize_message(msg))

        pub.publish = publish_and_journal
    node._walkman_journaled = wanted
    return writer


def wait_for_readers(
    node: Any,
    executor: Any,
    readers: int,
    timeout: float = 30.0,
    stopped: Callable[[], bool] = lambda: False,
) -> None:
    """Spin until every publisher of `node` has `readers` matched readers (or `timeout` [s] wall,
    or `stopped()`).

    Discovery between two processes can take a second or more on a loaded machine: a message a
    publisher sends before its reader is matched is lost (volatile QoS).
    """
    import rclpy

    deadline = time.monotonic() + timeout
    while (
        readers > 0
        and rclpy.ok()
        and not stopped()
        and (missing := unmatched_publishers(node, readers))
    ):
        if time.monotonic() > deadline:
            node.get_logger().warning(f"starting although {missing} have < {readers} readers")
            return
        executor.spin_once(timeout_sec=0.01)


def take_leftovers(node: Any) -> int:
    """Take and handle, outside the executor, every message waiting in `node`'s subscriptions.

    rclpy's EventsExecutor handles as many messages as the middleware's event said; a message
    an event missed would stay untaken (seen in the recorder under load). In lockstep one such
    message stalls the loop, so the spin loops call this when they have been idle for a while.
    """
    from rclpy.subscription import Subscription

    taken = 0
    for sub in list(node.subscriptions):
        for msg_info in take_waiting(sub):
            if sub._callback_type is Subscription.CallbackType.MessageOnly:
                sub.callback(msg_info[0])
            else:
                sub.callback(*msg_info)
            taken += 1
    return taken


@contextlib.contextmanager
def profiled(name: str) -> Iterator[None]:
    """CProfile the block into `$WALKMAN_PROFILE/<name>.prof` when that variable names a folder.

    The main thread only (the executor's callbacks run there); `python -m pstats FILE` reads it.
    """
    folder = os.environ.get("WALKMAN_PROFILE")
    if not folder:
        yield
        return
    import cProfile

    profile = cProfile.Profile()
    profile.enable()
    try:
        yield
    finally:
        profile.disable()
        os.makedirs(folder, exist_ok=True)
        profile.dump_stats(os.path.join(folder, f"{name}.prof"))


def wait_for_acks(node: Any, timeout: float = 3.0) -> None:
    """Wait (at most `timeout` s in all) until every reader acknowledged `node`'s messages.

    A node that exits first takes its unacknowledged messages along: a recorder a few hundred
    ticks behind (loaded machine) would lose the run's last commands.
    """
    from rclpy.duration import Duration

    deadline = time.monotonic() + timeout
    for pub in list(node.publishers):
        if pub.topic_name not in NOT_RECORDED:
            pub.wait_for_all_acked(Duration(seconds=max(deadline - time.monotonic(), 0.0)))


def run_node(
    make_node: Callable[[], Any], args: list[str] | None = None, executor: str = "events"
) -> None:
    """Spin one node: `run_nodes` with a single node."""
    run_nodes(lambda: [make_node()], args, executor)


def run_nodes(
    make_nodes: Callable[[], list[Any]], args: list[str] | None = None, executor: str = "events"
) -> None:
    """Spin the nodes of one process until SIGINT, SIGTERM or shutdown; then clean up.

    Before spinning, waits until each node's publishers have matched its `startup_readers`
    parameter's number of readers (set by the orchestrator: the recorder), then prints READY per
    node. At the end, waits (<= 3 s) until their messages are acknowledged (`wait_for_acks`).

    Args:
        make_nodes: builds the nodes (after rclpy.init).
        args: command line (ROS arguments).
        executor: 'events' (rclpy.experimental.EventsExecutor: several times less CPU per
            message than the default executor) or 'single' (rclpy's SingleThreadedExecutor).

    Prints each node's TICKSTATS line at exit if it has a `tick_stats` attribute, and CPUSTATS
    (the process's, under the first node's name).
    """
    import signal

    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.experimental import EventsExecutor
    from rclpy.signals import SignalHandlerOptions

    stop: list[int] = []  # not rclpy's handlers: they shut the context down before the acks
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop.append(signum))
    nodes: list[Any] = []
    journals: list[JournalWriter] = []
    cpu0 = None
    try:
        nodes = make_nodes()
        journals = [j for j in map(journal_publications, nodes) if j is not None]
        spinner = EventsExecutor() if executor == "events" else SingleThreadedExecutor()
        for node in nodes:
            spinner.add_node(node)
        for node in nodes:
            wait_for_readers(
                node, spinner, declare_startup_readers(node), stopped=lambda: bool(stop)
            )
        for node in nodes:
            print(f"{READY} {node.get_name()}", flush=True)
        cpu0 = time.process_time()
        with profiled(nodes[0].get_name()):
            sweep = time.monotonic() + 0.1
            while not stop:  # not spin(): EventsExecutor.spin() dispatches nothing
                spinner.spin_once(timeout_sec=0.1)
                if time.monotonic() >= sweep:  # a message no event announced: take it now
                    if not rclpy.ok():  # here, not every event (~3 us a call)
                        break
                    for node in nodes:
                        take_leftovers(node)
                    sweep = time.monotonic() + 0.1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in nodes:
            stats = getattr(node, "tick_stats", None)
            if stats is not None:
                print(stats.line(), flush=True)
        if nodes and cpu0 is not None:
            print(
                f"CPUSTATS node={nodes[0].get_name()} cpu_s={time.process_time() - cpu0:.3f}",
                flush=True,
            )
        for node in nodes:
            if rclpy.ok():
                wait_for_acks(node)
            node.destroy_node()
        for journal in journals:
            journal.close()
        rclpy.try_shutdown()
