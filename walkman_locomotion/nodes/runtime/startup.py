"""Start-up and exit handshakes: READY once the publishers reach their readers; acks at exit.

A message a publisher sends before its reader is matched is lost (volatile QoS), and a node
that exits first takes its unacknowledged messages along: so a node prints READY only once each
of its publishers has matched its `startup_readers` (the recorder), and waits for the
acknowledgements before it exits.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Collection
from typing import Any

READY = "WALKMAN NODE READY"
"""Printed by `run_node` once the node's publishers have their readers (the orchestrator waits)."""
STARTUP_READERS = "startup_readers"
"""ROS parameter: readers each publisher must have matched before READY (the recorder: 1)."""
NOT_RECORDED = ("/rosout", "/parameter_events")


def declare_startup_readers(node: Any) -> int:
    """The node's `startup_readers` parameter (declared, default 0, if not yet)."""
    if not node.has_parameter(STARTUP_READERS):
        node.declare_parameter(STARTUP_READERS, 0)
    return int(node.get_parameter(STARTUP_READERS).value)


def unmatched_publishers(node: Any, readers: int, journaled: Collection[str] = ()) -> list[str]:
    """Topics of `node`'s publishers (not rclpy's, not `journaled`) with < `readers` readers.

    The count is the DDS writer's matched readers: a message published once it is reached is
    delivered to them (reliable QoS), so a graph whose publishers all reach the recorder before
    the clock starts loses nothing to start-up discovery.
    """
    skipped = set(NOT_RECORDED) | set(journaled)
    return [
        p.topic_name
        for p in node.publishers
        if p.topic_name not in skipped and p.get_subscription_count() < readers
    ]


def wait_for_readers(
    node: Any,
    executor: Any,
    readers: int,
    journaled: Collection[str] = (),
    timeout: float = 30.0,
    stopped: Callable[[], bool] = lambda: False,
) -> None:
    """Spin until every publisher of `node` but the `journaled` has `readers` matched readers.

    Or until `timeout` [s] of wall time pass (logged), or `stopped()`. Discovery between two
    processes can take a second or more on a loaded machine.
    """
    from rclpy.utilities import ok

    deadline = time.monotonic() + timeout
    while (
        readers > 0
        and ok()
        and not stopped()
        and (missing := unmatched_publishers(node, readers, journaled))
    ):
        if time.monotonic() > deadline:
            node.get_logger().warning(f"starting although {missing} have < {readers} readers")
            return
        executor.spin_once(timeout_sec=0.01)


def wait_for_acks(node: Any, timeout: float = 3.0) -> None:
    """Wait (at most `timeout` s in all) until every reader acknowledged `node`'s messages.

    A recorder behind on a loaded machine would otherwise lose the run's last messages.
    """
    from rclpy.duration import Duration

    deadline = time.monotonic() + timeout
    for pub in list(node.publishers):
        if pub.topic_name not in NOT_RECORDED:
            pub.wait_for_all_acked(Duration(seconds=max(deadline - time.monotonic(), 0.0)))
