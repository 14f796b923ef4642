"""Recorder node: every topic of the graph, serialized CDR bytes untouched, into one MCAP file.

Subscribes (raw) to every row of the topic table with its QoS from the start, and to topics that
appear later (polled every `discovery_period` s of wall time). The main loop takes the messages
every 5 ms (no executor); SIGINT/SIGTERM make it return; the file is finalized on every exit
path. Prints `RECORDER READY` once subscribed.
With `tf.rate` > 0 the file also gets /tf, /tf_static and /markers, computed from the recorded
state by a `TfWriter` in the writer thread (docs/foxglove.md); those topics are not subscribed to.
With `journals`, what the graph's own nodes journaled (orchestrator/journal.py; those topics are in
`exclude`) is merged into the file when it closes. An excluded /clock is still read: it times the
unstamped messages.
"""

from __future__ import annotations

import resource
import signal
import sys
import time
from typing import Any

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from walkman_locomotion.recording.recorder import McapRecorder, RecorderConfig
from walkman_locomotion.recording.tf_writer import TfWriter
from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.params import declare_config
from walkman_msgs_py.qos import qos_for, reader_qos_for
from walkman_msgs_py.topics import TOPICS, message_class

READY = "RECORDER READY"
NEVER_RECORDED = ("/rosout", "/parameter_events")  # logs are in logs/*.log; stamps are not sim time


class RecorderNode(Node):
    """Subscribes raw to the graph's topics and hands the bytes to a McapRecorder."""

    def __init__(self, recorder: McapRecorder | None = None, **kwargs: Any) -> None:
        """Build it (see the class docstring)."""
        super().__init__("recorder", **kwargs)
        config = declare_config(self, RecorderConfig)
        self.config = config
        tap = TfWriter(config.tf) if config.tf.rate > 0 else None
        journals = [j for j in config.journals.split(",") if j]
        self.recorder = recorder or McapRecorder(
            config.output,
            config.chunk_size,
            config.compression,
            tap=tap,
            journals=journals,
            own_journal=config.journal or None,
        )
        written = set(self.recorder.tap.outputs) if self.recorder.tap else set()  # not subscribed
        self._excluded = set(NEVER_RECORDED) | written | {t for t in config.exclude.split(",") if t}
        self._known: set[str] = set()
        self._subscriptions_by_topic: dict[str, Any] = {}
        for topic in TOPICS.values():
            profile = qos_for(topic)
            self._subscribe(topic.name, topic.type, profile.reliability, profile.durability)

    def _subscribe(self, name: str, type_name: str, reliability: Any, durability: Any) -> None:
        self._known.add(name)
        if name == "/clock" and name in self._excluded:  # journaled: still the unstamped's time
            qos = reader_qos_for(TOPICS[name])  # the latest time, not every sample
            self._subscriptions_by_topic[name] = self.create_subscription(
                message_class(type_name), name, self.recorder.set_clock, qos, raw=True
            )
            return
        if name in self._excluded:
            return
        try:
            cls = message_class(type_name)
            cid = self.recorder.add_channel(name, type_name)
        except (ImportError, AttributeError, ContractError) as e:
            self.get_logger().warning(f"not recording {name} ({type_name}): {e}")
            return
        depth = 1 if durability == DurabilityPolicy.TRANSIENT_LOCAL else self.config.depth
        qos = QoSProfile(depth=depth, reliability=reliability, durability=durability)
        rec = self.recorder
        if name == "/clock":

            def callback(data: bytes) -> None:
                rec.set_clock(data)
                rec.append(cid, data)
        else:

            def callback(data: bytes) -> None:
                rec.append(cid, data)

        self._subscriptions_by_topic[name] = self.create_subscription(
            cls, name, callback, qos, raw=True
        )

    def take_all(self) -> int:
        """Take every message waiting in every subscription (main loop: no executor); count them.

        Polling every few ms takes messages in batches, without a thread wake-up and an executor
        event per message (~90 -> ~50 us of CPU per message here). And it takes what is there,
        whatever events said: rclpy's EventsExecutor was seen to leave messages untaken (the
        last 412 /r_foot_ft of a loaded 5 s run never reached the file).
        """
        batch: list[tuple[int, int, Any, bytes]] = []
        for sub in self._subscriptions_by_topic.values():
            with sub.handle:
                while (msg_info := sub.handle.take_message(sub.msg_type, True)) is not None:
                    received = msg_info[1].get("received_timestamp", 0)
                    batch.append((received, len(batch), sub.callback, msg_info[0]))
        batch.sort(key=lambda m: m[:2])  # arrival order across topics: an unstamped message
        for _, _, callback, data in batch:  # is logged at the /clock of its arrival
            callback(data)
        return len(batch)

    def matched(self) -> dict[str, int]:
        """Topic -> number of matched publishers (for the closing log line)."""
        return {k: s.get_publisher_count() for k, s in self._subscriptions_by_topic.items()}

    def discover(self) -> None:
        """Subscribe to topics of the graph not yet known, matching their publishers' QoS."""
        for name, types in self.get_topic_names_and_types():
            if name in self._known or name in self._excluded or not types:
                continue
            pubs = self.get_publishers_info_by_topic(name)
            if not pubs:
                continue
            best_effort = any(
                p.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for p in pubs
            )
            latched = all(
                p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in pubs
            )
            self.get_logger().info(f"recording discovered topic {name} ({types[0]})")
            self._subscribe(
                name,
                types[0],
                ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
                DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
            )


def take_batch(node: RecorderNode, period: float = 0.005) -> int:
    """Sleep `period` s, then take every message that arrived meanwhile; returns how many."""
    time.sleep(period)
    return node.take_all()


def drain(node: RecorderNode, idle: float = 0.3, limit: float = 5.0) -> None:
    """Take what DDS already delivered before closing: stopping must not drop received samples.

    Takes until `idle` s pass without a message (the queues can hold seconds of data), at most
    `limit` s.
    """
    end, last = time.monotonic() + limit, time.monotonic()
    while time.monotonic() < end and time.monotonic() - last < idle:
        if take_batch(node, 0.02):
            last = time.monotonic()


def main(args: list[str] | None = None) -> int:
    """Run the recorder until SIGINT/SIGTERM, then finalize the MCAP file."""
    stop = []
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop.append(signum))
    node = None
    try:
        node = RecorderNode()  # polled, not spun by an executor (RecorderNode.take_all)
        node.get_logger().info(f"{READY}: writing {node.config.output}")
        next_discovery = 0.0
        while not stop:
            take_batch(node)
            if time.monotonic() >= next_discovery:
                node.discover()
                next_discovery = time.monotonic() + node.config.discovery_period
        drain(node)
    finally:
        if node is not None:
            node.recorder.close()
            counts = {k: v for k, v in node.recorder.counts.items() if v}
            matched = {k: v for k, v in node.matched().items() if v}
            usage = resource.getrusage(resource.RUSAGE_SELF)
            node.get_logger().info(
                f"RECORDER CLOSED {node.config.output}: messages {counts}, "
                f"matched publishers {matched}"
            )
            cpu = usage.ru_utime + usage.ru_stime
            print(
                f"RECORDERSTATS messages={node.recorder.received} cpu_s={cpu:.3f} "
                f"run_cpu_s={cpu - (node.recorder.cpu_at_first or cpu):.3f} "
                f"writer_cpu_s={node.recorder.writer_cpu:.3f} "
                f"journaled={node.recorder.journaled}",
                flush=True,
            )
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
