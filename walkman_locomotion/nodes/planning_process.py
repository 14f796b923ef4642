"""The planning process: the footstep_planner and mpc_planner nodes in one process (thesis §3.2).

Both nodes keep their names, parameters (one params file with both sections), topics and logic;
/footstep_plan/active still goes from one to the other over DDS. What they share is one
/estimated_state subscription: each estimate goes to the MPC planner first (the wbc waits for its
reference), then to the footstep planner, which acts on a few estimates a step; a subscription of
its own would cost the wbc a send and this process a take per tick for those few. The
orchestrator runs this module when a run has both nodes (`registry.SHARED_PROCESSES`); each still
runs alone too.
"""

from __future__ import annotations

from typing import Any

from walkman_locomotion.nodes.footstep_planner_node import FootstepPlannerNode
from walkman_locomotion.nodes.mpc_planner_node import MpcPlannerNode
from walkman_locomotion.nodes.runtime import TickStats, run_nodes
from walkman_msgs_py import topics
from walkman_msgs_py.qos import make_subscription


def make_planning_nodes() -> list[Any]:
    """The MPC planner (host of the shared subscription) and the footstep planner."""
    mpc = MpcPlannerNode(subscribe_estimate=False)
    footstep = FootstepPlannerNode(subscribe_estimate=False)
    footstep.tick_stats = TickStats(footstep.get_name(), process_cpu=False)  # the host's line

    def on_estimate(data: bytes) -> None:
        mpc.on_estimate(data)
        footstep.on_estimate(data)

    make_subscription(mpc, topics.ESTIMATED_STATE, on_estimate, raw=True)
    return [mpc, footstep]


def main(args: list[str] | None = None) -> None:
    """Run both planner nodes in this process."""
    run_nodes(make_planning_nodes, args)


if __name__ == "__main__":
    main()
