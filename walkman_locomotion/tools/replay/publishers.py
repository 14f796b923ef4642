"""Writer QoS and publishers of the replayed topics (rclpy imported on first use)."""

from __future__ import annotations

import logging
from typing import Any

from walkman_msgs_py import topics as contract

log = logging.getLogger(__name__)


def _default_qos() -> Any:
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy

    from walkman_msgs_py.qos import qos_profile

    return qos_profile(
        history=HistoryPolicy.KEEP_LAST,
        depth=10,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


def qos_for_topic(name: str) -> Any:
    """Writer QoS of a topic: the graph's own writers' when known, else the default.

    The graph's own keep a deep history, so a lagging recorder misses nothing (e.g. of /clock's
    keep-last-1); the default is reliable, keep last 10, volatile.
    """
    from walkman_msgs_py.qos import publisher_qos_for

    return publisher_qos_for(contract.TOPICS[name]) if name in contract.TOPICS else _default_qos()


def is_latched(name: str) -> bool:
    """Whether topic `name` is latched in the topic table (last message kept for late joiners)."""
    return name in contract.TOPICS and contract.TOPICS[name].qos == contract.Qos.LATCHED


def make_publishers(node: Any, types: dict[str, str], skipped: dict[str, str]) -> dict[str, Any]:
    """Publishers of topic -> type; topics whose type is not importable go to `skipped`."""
    publishers: dict[str, Any] = {}
    for name, type_name in types.items():
        try:
            cls = contract.message_class(type_name)
        except (ImportError, AttributeError, ValueError) as exc:
            skipped[name] = f"type {type_name!r} not importable ({exc})"
            log.warning("not replaying %s: %s", name, skipped[name])
            continue
        publishers[name] = node.create_publisher(cls, name, qos_for_topic(name))
    return publishers
