"""Topics found in the graph at run time, and the QoS of a reader that matches their publishers.

A reader receives from a writer only if their QoS are compatible: a reliable reader does not
match a best-effort writer, and a transient-local reader does not match a volatile writer. The
reader policies given here match every publisher discovered on the topic.
"""

from __future__ import annotations

from collections.abc import Container, Iterator, Sequence
from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from walkman_msgs_py.qos import qos_profile


def matching_policies(publishers: Sequence[Any]) -> tuple[ReliabilityPolicy, DurabilityPolicy]:
    """The reliability and durability of a reader that matches every one of `publishers`.

    Best effort if any publisher is best effort (a reliable reader would miss it); transient
    local only if all publishers are (a transient-local reader would miss a volatile one).

    Args:
        publishers: rclpy `TopicEndpointInfo`s of the topic (`Node.get_publishers_info_by_topic`).

    Returns:
        (reliability, durability) of the reader.
    """
    best_effort = any(
        p.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for p in publishers
    )
    latched = all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers)
    return (
        ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def discovered_topics(
    node: Node, known: Container[str]
) -> Iterator[tuple[str, str, ReliabilityPolicy, DurabilityPolicy]]:
    """The topics of the graph not in `known` that have publishers, with matching reader policies.

    Lazy: each topic's publishers are queried when the caller takes it, after it has subscribed
    to the ones before.

    Args:
        node: the node whose view of the graph is queried.
        known: names to skip (already subscribed, or never to be).

    Yields:
        (name, first type name, reliability, durability) per topic (`matching_policies`).
    """
    for name, types in node.get_topic_names_and_types():
        if name in known or not types:
            continue
        publishers = node.get_publishers_info_by_topic(name)
        if not publishers:
            continue
        yield (name, types[0], *matching_policies(publishers))


def recording_qos(reliability: Any, durability: Any, depth: int) -> QoSProfile:
    """The QoS of a reader that keeps every sample: a queue of `depth`, 1 for a latched topic.

    A transient-local topic holds one state (its latest sample is what a late reader gets), so a
    queue of one is all it needs.
    """
    queue = 1 if durability == DurabilityPolicy.TRANSIENT_LOCAL else depth
    return qos_profile(depth=queue, reliability=reliability, durability=durability)
