"""Raw subscriptions to the re-run node's outputs, logged at the replay's latest log time."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

from walkman_locomotion.recording import mcap_io
from walkman_locomotion.tools.replay import Replayer, qos_for_topic
from walkman_msgs_py import topics as contract
from walkman_msgs_py.cdr import stamp_ns
from walkman_msgs_py.errors import WalkmanError


class Capture:
    """Raw subscriptions to the node's outputs; a message is logged at the latest replayed log time.

    Attributes:
        topics: the output topics (original names).
        stamped: those whose type starts with a header or a time (their stamps are tracked).
        messages: the outputs received, under their prefixed topics.
        stamps: original topic -> latest leading stamp received [ns] (stamped outputs only).
        replayer: the replay feeding the node (None before it exists).
        last_arrival: wall time of the latest output (time.monotonic) [s].
        subscriptions: the rclpy subscriptions.
    """

    def __init__(self, node: Any, outputs: dict[str, mcap_io.TopicInfo], prefix: str) -> None:
        """Subscribe `node` to `outputs` (topic -> type and schema); messages go under `prefix`."""
        from rclpy.qos import DurabilityPolicy

        from walkman_msgs_py import schemas
        from walkman_msgs_py.qos import qos_profile

        self.topics = set(outputs)
        self.messages: list[mcap_io.RawMessage] = []
        self.stamps: dict[str, int] = {}
        self.replayer: Replayer | None = None
        self.last_arrival = time.monotonic()
        self.subscriptions: list[Any] = []
        self.stamped = {n for n, info in outputs.items() if _has_leading_stamp(schemas, info.type)}
        self._answered = threading.Condition()
        for name, info in outputs.items():
            profile = qos_for_topic(name)
            depth = 1 if profile.durability == DurabilityPolicy.TRANSIENT_LOCAL else 1000
            qos = qos_profile(
                depth=depth, reliability=profile.reliability, durability=profile.durability
            )
            callback = self._callback(name, prefix + name, info)
            self.subscriptions.append(
                node.create_subscription(
                    contract.message_class(info.type), name, callback, qos, raw=True
                )
            )

    def _callback(self, name: str, topic: str, info: mcap_io.TopicInfo) -> Callable[[bytes], None]:
        stamped = name in self.stamped

        def on_message(data: bytes) -> None:
            t = self.replayer.last_log_time if self.replayer is not None else 0
            self.messages.append(mcap_io.RawMessage(topic, info.type, t, t, data, info.schema))
            self.last_arrival = time.monotonic()
            if stamped:
                with self._answered:
                    self.stamps[name] = max(self.stamps.get(name, 0), stamp_ns(data))
                    self._answered.notify_all()

        return on_message

    def wait_stamp(self, name: str, stamp: int, timeout: float) -> bool:
        """Wait until output `name` was received with a stamp >= `stamp` [ns]; False on timeout."""
        with self._answered:
            return self._answered.wait_for(lambda: self.stamps.get(name, -1) >= stamp, timeout)


def _has_leading_stamp(schemas: Any, type_name: str) -> bool:
    try:
        return bool(schemas.has_leading_stamp(type_name))
    except WalkmanError:  # .msg files not installed: treat as unstamped
        return False


def output_info(
    recorded: dict[str, mcap_io.TopicInfo], name: str, graph_type: str | None
) -> mcap_io.TopicInfo:
    """Type and schema of an output: as recorded, else from the topic table / graph + .msg files."""
    if name in recorded:
        return recorded[name]
    from walkman_msgs_py import schemas

    type_name = contract.TOPICS[name].type if name in contract.TOPICS else graph_type
    if type_name is None:
        raise ValueError(f"output {name}: not recorded, not in the topic table, not advertised")
    schema = schemas.schema_text(type_name).encode()
    return mcap_io.TopicInfo(name, type_name, 0, "cdr", schema, "ros2msg")
