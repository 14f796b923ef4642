"""rclpy QoS profiles of the contract and helpers to publish/subscribe a table row."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from walkman_msgs_py.topics import Qos, Topic, message_class


def qos_profile(**policies: Any) -> QoSProfile:
    """A QoSProfile from keyword policies (rclpy's constructor is unannotated: typed once here)."""
    make = cast("Callable[..., QoSProfile]", QoSProfile)
    return make(**policies)


_PROFILES = {
    Qos.STREAM: qos_profile(
        history=HistoryPolicy.KEEP_LAST,
        depth=10,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    ),
    Qos.SENSOR: qos_profile(
        history=HistoryPolicy.KEEP_LAST,
        depth=10,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    ),
    Qos.COMMAND: qos_profile(
        history=HistoryPolicy.KEEP_LAST,
        depth=10,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    ),
    Qos.LATCHED: qos_profile(
        history=HistoryPolicy.KEEP_LAST,
        depth=1,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    ),
    Qos.EVENTS: qos_profile(
        history=HistoryPolicy.KEEP_LAST,
        depth=100,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    ),
    Qos.CLOCK: qos_profile(
        history=HistoryPolicy.KEEP_LAST,
        depth=1,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    ),
}


BEST_EFFORT_READERS = (Qos.STREAM, Qos.CLOCK)
"""Profiles a control loop reads best effort: the latest sample matters, not every one."""


def qos_for(topic: Topic) -> QoSProfile:
    """The rclpy QoS profile of a contract topic (its writers', and a recorder's: every sample)."""
    return _PROFILES[topic.qos]


def reader_qos_for(topic: Topic) -> QoSProfile:
    """A control loop reader's QoS of a contract topic.

    Best effort for the 1 kHz state streams and /clock (matches a reliable or a best-effort
    writer; a lockstep driver re-publishes a state left unanswered, `startup_republish`; the wbc
    takes a later estimate's reference when one was lost), else the topic's.
    """
    qos = _PROFILES[topic.qos]
    if topic.qos in BEST_EFFORT_READERS:
        qos = qos_profile(
            history=qos.history,
            depth=qos.depth,
            reliability=ReliabilityPolicy.BEST_EFFORT,
            durability=qos.durability,
        )
    return qos


# Publishers keep a deep history: a reliable writer drops a sample a slow reader (the recorder,
# starved of CPU for a moment) has not acknowledged once its history is full. 5000 ticks = 5 s at
# 1 kHz: a reader stopped for seconds (a SIGSTOPped recorder in a lockstep run) loses no tick.
PUBLISHER_DEPTH = 5000


def publisher_qos_for(topic: Topic) -> QoSProfile:
    """A writer's QoS of a contract topic: the topic's, history deepened when volatile.

    See `PUBLISHER_DEPTH`.
    """
    qos = qos_for(topic)
    if qos.durability == DurabilityPolicy.VOLATILE:
        qos = qos_profile(
            history=qos.history,
            depth=max(qos.depth, PUBLISHER_DEPTH),
            reliability=qos.reliability,
            durability=qos.durability,
        )
    return qos


def make_publisher(node: Node, topic: Topic) -> Any:
    """Create a publisher for a contract topic with its type and writer QoS.

    The QoS is `publisher_qos_for`'s.
    """
    return node.create_publisher(message_class(topic.type), topic.name, publisher_qos_for(topic))


def make_subscription(
    node: Node, topic: Topic, callback: Callable[[Any], None], raw: bool = False
) -> Any:
    """Create a subscription for a contract topic with its type and reader QoS.

    The QoS is `reader_qos_for`'s; raw=True: bytes callback.
    """
    return node.create_subscription(
        message_class(topic.type), topic.name, callback, reader_qos_for(topic), raw=raw
    )
