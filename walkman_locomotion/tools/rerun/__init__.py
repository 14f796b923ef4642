"""Re-run one node open loop on a recorded run with changed parameters (`walkman rerun`).

- `options`: `RerunOptions` (what to re-run and how), `RerunResult` (what it did).
- `node_setup`: the node (registry key or module), its parameters, readiness in the graph.
- `capture`: raw subscriptions to the node's outputs.  `lockstep`: the per-tick gate.
- `merge`: the original recording plus the new outputs.  `comparison`: new - old per field.
- `run`: `rerun`, the whole procedure on a private ROS domain.
- `cli`: the `walkman rerun` command (`python -m walkman_locomotion.tools.rerun`).
"""

from walkman_locomotion.tools.rerun.capture import Capture
from walkman_locomotion.tools.rerun.cli import build_parser, main
from walkman_locomotion.tools.rerun.comparison import TopicDiff, compare, format_diffs
from walkman_locomotion.tools.rerun.lockstep import LockstepGate
from walkman_locomotion.tools.rerun.merge import write_merged
from walkman_locomotion.tools.rerun.node_setup import (
    node_parameters,
    parse_overrides,
    resolve_node,
    table_outputs,
    wait_node_ready,
)
from walkman_locomotion.tools.rerun.options import IGNORED, MODES, RerunOptions, RerunResult
from walkman_locomotion.tools.rerun.run import rerun

__all__ = [
    "IGNORED",
    "MODES",
    "Capture",
    "LockstepGate",
    "RerunOptions",
    "RerunResult",
    "TopicDiff",
    "build_parser",
    "compare",
    "format_diffs",
    "main",
    "node_parameters",
    "parse_overrides",
    "rerun",
    "resolve_node",
    "table_outputs",
    "wait_node_ready",
    "write_merged",
]
