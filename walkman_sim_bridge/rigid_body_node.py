"""Rigid-body bridge node: the Pinocchio penalty-contact robot (`rigid_body_driver/`) on ROS.

The same node as `walkman_sim_bridge.node` (same name `sim_bridge`, topics, parameters, lockstep
and realtime behaviour, damping after `command_timeout`), with `RigidBodySimulator` injected in
place of MuJoCo: swapping drivers changes nothing else in the graph.

    python -m walkman_sim_bridge.rigid_body_node --ros-args -p mode:=lockstep -p duration:=5.0
"""

from __future__ import annotations

from typing import Any

from walkman_locomotion.nodes.runtime.node import TypedNode
from walkman_msgs_py.params import declare_config
from walkman_sim_bridge.config import (
    BridgeConfig,
    SimConfig,
    SimParameters,
    sim_config_from_parameters,
)
from walkman_sim_bridge.node import SimBridgeNode
from walkman_sim_bridge.node import main as bridge_main
from walkman_sim_bridge.rigid_body_driver import RigidBodySimulator


def sim_config_from_ros(**node_kwargs: Any) -> SimConfig:
    """The SimConfig the bridge node would build, read through a short-lived probe node.

    The probe has the bridge's name, so command-line remaps and params files apply to it alike.
    """
    probe = TypedNode("sim_bridge", **node_kwargs)
    try:
        world = declare_config(probe, BridgeConfig).world()
        return sim_config_from_parameters(declare_config(probe, SimParameters), *world)
    finally:
        probe.destroy_node()


class RigidBodyBridgeNode(SimBridgeNode):
    """`SimBridgeNode` around a `RigidBodySimulator` (injectable, like the MuJoCo one)."""

    def __init__(self, simulator: RigidBodySimulator | None = None, **node_kwargs: Any) -> None:
        """Take `simulator`, or build one from the ROS parameters the bridge declares."""
        sim = simulator or RigidBodySimulator(sim_config_from_ros(**node_kwargs))
        super().__init__(sim, **node_kwargs)  # type: ignore[arg-type]


def main(args: list[str] | None = None) -> None:
    """Run the rigid-body bridge until `duration` (exit 0), Ctrl-C or SIGTERM (as `node.main`)."""
    bridge_main(args, RigidBodyBridgeNode)


if __name__ == "__main__":
    main()
