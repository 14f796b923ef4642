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

import sys
import time
from typing import Any

from rclpy.utilities import try_shutdown

from walkman_locomotion.nodes.runtime.discovery import discovered_topics, recording_qos
from walkman_locomotion.nodes.runtime.main import init_with_stop_flag
from walkman_locomotion.nodes.runtime.node import TypedNode
from walkman_locomotion.nodes.runtime.polling import drain, take_batch, take_in_arrival_order
from walkman_locomotion.nodes.runtime.stats import recorder_stats_line
from walkman_locomotion.recording.recorder import McapRecorder, RecorderConfig
from walkman_locomotion.recording.tf_writer import TfWriter
from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.params import declare_config
from walkman_msgs_py.qos import qos_for, reader_qos_for
from walkman_msgs_py.topics import TOPICS, message_class

READY = "RECORDER READY"
NEVER_RECORDED = ("/rosout", "/parameter_events")  # logs are in logs/*.log; stamps are not sim time


class RecorderNode(TypedNode):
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
        qos = recording_qos(reliability, durability, self.config.depth)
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
        event per message; and it takes what is there, whatever events said.
        """
        return take_in_arrival_order(self._subscriptions_by_topic.values())

    def matched(self) -> dict[str, int]:
        """Topic -> number of matched publishers (for the closing log line)."""
        return {k: s.get_publisher_count() for k, s in self._subscriptions_by_topic.items()}

    def discover(self) -> None:
        """Subscribe to topics of the graph not yet known, matching their publishers' QoS."""
        for name, type_name, *policies in discovered_topics(self, self._known | self._excluded):
            self.get_logger().info(f"recording discovered topic {name} ({type_name})")
            self._subscribe(name, type_name, *policies)


def report(node: RecorderNode) -> None:
    """Log what was recorded and print the RECORDERSTATS line (after the file is closed)."""
    counts = {k: v for k, v in node.recorder.counts.items() if v}
    matched = {k: v for k, v in node.matched().items() if v}
    stats = recorder_stats_line(node.recorder)  # the CPU time before the log line's
    node.get_logger().info(
        f"RECORDER CLOSED {node.config.output}: messages {counts}, matched publishers {matched}"
    )
    print(stats, flush=True)


def main(args: list[str] | None = None) -> int:
    """Run the recorder until SIGINT/SIGTERM, then finalize the MCAP file."""
    stop = init_with_stop_flag(args)
    node = None
    try:
        node = RecorderNode()  # polled, not spun by an executor (RecorderNode.take_all)
        node.get_logger().info(f"{READY}: writing {node.config.output}")
        next_discovery = 0.0
        while not stop:
            take_batch(node.take_all)
            if time.monotonic() >= next_discovery:
                node.discover()
                next_discovery = time.monotonic() + node.config.discovery_period
        drain(node.take_all)
    finally:
        if node is not None:
            node.recorder.close()
            report(node)
            node.destroy_node()
        try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
