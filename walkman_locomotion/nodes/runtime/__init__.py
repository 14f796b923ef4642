"""The node runtime: what every rclpy adapter of the graph shares, once (DEVELOPERS.md, "The loop").

- `node`: `WalkmanNode`, an rclpy node with journaled publishers and polled subscriptions, on
  `TypedNode` (rclpy's `Node`, its logger typed).
- `journal`: `JournaledPublisher`, DDS first, then the node's journal file.
- `polling`: taking messages outside the executor (polled subscriptions, leftovers).
- `sensors`: `SensorInput`, the sensors assembled per tick, the first answer held at start-up.
- `lockstep`: which reference (wbc) or command (bridge) answers which state.
- `startup`: the READY handshake (readers matched) and the acknowledgements at exit.
- `stats`: TICKSTATS and RECORDERSTATS lines and the optional profile.
- `discovery`: topics found at run time and the reader QoS that matches their publishers.
- `main`: `run_node` / `run_nodes`, the spin loop of a node process.
"""

from walkman_locomotion.nodes.runtime.journal import JournaledPublisher
from walkman_locomotion.nodes.runtime.main import run_node, run_nodes
from walkman_locomotion.nodes.runtime.node import TypedNode, WalkmanNode
from walkman_locomotion.nodes.runtime.polling import take_leftovers, take_raw, take_waiting
from walkman_locomotion.nodes.runtime.sensors import SensorInput
from walkman_locomotion.nodes.runtime.startup import (
    READY,
    declare_startup_readers,
    unmatched_publishers,
    wait_for_acks,
    wait_for_readers,
)
from walkman_locomotion.nodes.runtime.stats import TickStats, profiled

__all__ = [
    "READY",
    "JournaledPublisher",
    "SensorInput",
    "TickStats",
    "TypedNode",
    "WalkmanNode",
    "declare_startup_readers",
    "profiled",
    "run_node",
    "run_nodes",
    "take_leftovers",
    "take_raw",
    "take_waiting",
    "unmatched_publishers",
    "wait_for_acks",
    "wait_for_readers",
]
