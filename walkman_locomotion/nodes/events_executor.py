"""`run_node` on rclpy's EventsExecutor: the planner nodes' 1 kHz subscriptions at ~1/3 the CPU.

Measured here (Jazzy, one /estimated_state subscription): rclpy.spin's SingleThreadedExecutor
costs ~270 us of CPU per message, the EventsExecutor ~50 us (+~90 us to deserialize). Now an
option of `nodes.common.run_node`; this name stays for the nodes that import it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from walkman_locomotion.nodes.common import run_node


def run_node_events(make_node: Callable[[], Any], args: list[str] | None = None) -> None:
    """Spin a node on an EventsExecutor until shutdown (Ctrl-C, SIGTERM); print its TICKSTATS."""
    run_node(make_node, args, executor="events")
