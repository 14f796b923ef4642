"""Which module runs each node key of a scenario, and what the scenario tells each node.

Scenario files name nodes by key (`nodes: {standing_controller: {...}}`); this table maps a key to
the Python module started as `python -m MODULE --ros-args -r __node:=KEY --params-file FILE`.
`scenario_parameters` gives the parameters every run derives from the scenario itself (nested
scenario data as JSON strings); the scenario's own `nodes.KEY` parameters are merged on top.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from walkman_locomotion.recording.journal import journal_file
from walkman_locomotion.scenario.schema import BallThrow, BoxTerrain, Scenario, SlopeTerrain


@dataclass(frozen=True)
class NodeEntry:
    """One runnable node.

    Attributes:
        module: Python module with a `main()` run by `python -m`.
        use_sim_time: follow /clock (False for the clock's source, the sim bridge, and for nodes
            that read no clock: each /clock reader costs the bridge and the reader CPU per tick).
        always: started in every run, whether or not the scenario lists it.
        config: 'module:Class[,module:Class]' of the node's config dataclasses, used to reject
            unknown parameter names and wrong types before start ('' = not checked).
        stop_timeouts: [s] waited after SIGINT, then after SIGTERM, before SIGKILL.
        ready_line: what the node prints once its publishers reach their readers (the run's
            clock starts after every such line; None: not waited for).
        journaled: its 1 kHz topics it appends to its own journal when recording, instead of
            the recorder subscribing them (recording/journal.py; the node side:
            nodes/runtime/journal.py).
        optional: non-empty: the node's death before the end does not fail the run; the
            orchestrator logs it with this text (what the run does without it), lists it in
            summary.json (`dead_nodes`) and goes on. Empty: its death fails the run.
    """

    module: str
    use_sim_time: bool = True
    always: bool = False
    config: str = ""
    stop_timeouts: tuple[float, float] = (5.0, 3.0)
    ready_line: str | None = None
    journaled: tuple[str, ...] = ()
    optional: str = ""


NODE_READY = "WALKMAN NODE READY"  # = walkman_locomotion.nodes.runtime.READY

SIM_BRIDGE = "sim_bridge"
SCENARIO = "scenario"
RECORDER = "recorder"

NODE_MODULES: dict[str, NodeEntry] = {
    SIM_BRIDGE: NodeEntry(
        "walkman_sim_bridge.node",
        use_sim_time=False,
        journaled=(
            "/clock",
            "/joint_states",
            "/imu",
            "/l_foot_ft",
            "/r_foot_ft",
            "/ground_truth/odom",
        ),
        config="walkman_sim_bridge.config:BridgeConfig,walkman_sim_bridge.config:SimParameters",
    ),
    "standing_controller": NodeEntry(  # no clock: it answers each state with the state's stamp
        "walkman_locomotion.nodes.standing_controller_node",
        ready_line=NODE_READY,
        use_sim_time=False,
        journaled=("/joint_command",),
        config="walkman_locomotion.control.standing_controller:StandingConfig",
    ),
    # wbc and planners: no clock either, they answer each message with its stamp (each /clock
    # reader costs the bridge a send per tick, and the reader's process a take)
    "wbc": NodeEntry(
        "walkman_locomotion.nodes.wbc_node",
        ready_line=NODE_READY,
        use_sim_time=False,
        journaled=("/joint_command", "/estimated_state", "/wbc/diagnostics"),
        config="walkman_locomotion.control.wbc.config:WbcConfig,"
        "walkman_locomotion.nodes.parameters:WbcNodeConfig",
    ),
    "footstep_planner": NodeEntry(
        "walkman_locomotion.nodes.footstep_planner_node",
        ready_line=NODE_READY,
        use_sim_time=False,
        config="walkman_locomotion.nodes.parameters:FootstepPlannerNodeConfig,"
        "walkman_locomotion.planning.footsteps.sequencer:FootstepSequencerConfig",
    ),
    "mpc_planner": NodeEntry(
        "walkman_locomotion.nodes.mpc_planner_node",
        ready_line=NODE_READY,
        use_sim_time=False,
        journaled=("/wbc/reference",),
        config="walkman_locomotion.nodes.parameters:MpcPlannerConfig",
    ),
    "forward_model_replanner": NodeEntry(
        "walkman_locomotion.nodes.forward_model_replanner_node",
        ready_line=NODE_READY,
        optional="the walk goes on with unmodified footholds",  # the footstep planner's plan
        config="walkman_locomotion.nodes.parameters:ForwardModelReplannerNodeConfig",
    ),
    SCENARIO: NodeEntry(  # times its schedule by its own /clock subscription
        "walkman_locomotion.nodes.scenario_node",
        ready_line=NODE_READY,
        use_sim_time=False,
        always=True,
        config="walkman_locomotion.nodes.parameters:ScenarioNodeConfig",
    ),
    RECORDER: NodeEntry(  # logs at stamps, reading /clock itself (raw): no second /clock reader
        "walkman_locomotion.nodes.recorder_node",
        use_sim_time=False,
        always=True,
        config="walkman_locomotion.recording.recorder:RecorderConfig",
        stop_timeouts=(15.0, 5.0),
    ),
}


REFERENCE_PERIOD = 0.004  # [s] the lockstep planner's: 250 Hz of references, carried to each tick
WALKING_COMMAND_DELAY = 1
"""[ticks] The bridge's `command_delay` in a lockstep run with an mpc_planner: each answer acts one
control period after its state, as over a robot's bus, and the bridge steps while the wbc
computes (a higher real-time factor: docs/performance.md); the wbc's `actuation_delay` is set to
the same time (a scenario's `nodes.sim_bridge.command_delay` sets both)."""
DECISION_PERIOD = 0.1
"""[s] The footstep planner's grid of decision instants in lockstep (both planners know it)."""
PLANNER_LOCKSTEP: dict[str, dict[str, Any]] = {
    # tick k uses the reference of the estimate of k-2 (the planner computes while the wbc does),
    # or the last the planner answered by then: it answers one estimate per REFERENCE_PERIOD
    "wbc": {"reference_lockstep": True, "reference_lag": 2, "reference_period": REFERENCE_PERIOD},
    # [s] inputs at (n + 1/2) 0.1 s, or touch-downs; footstep corrections on the same grid
    "footstep_planner": {"decision_period": DECISION_PERIOD},
    # [s] a plan re-made at a touch-down (or at a decision instant, for a correction) is taken
    # 20 ticks on
    "mpc_planner": {
        "plan_delay": 0.02,
        "decision_period": DECISION_PERIOD,
        "reference_period": REFERENCE_PERIOD,
    },
    SIM_BRIDGE: {"command_delay": WALKING_COMMAND_DELAY},
}
"""What a lockstep run with an mpc_planner adds: the planners join the lockstep (deterministic),
and the bridge applies each answer one tick late (WALKING_COMMAND_DELAY)."""
ESTIMATE_READERS = ("mpc_planner", "footstep_planner", "forward_model_replanner")
"""Nodes subscribing /estimated_state (the wbc's `estimate_readers`, with the recorder)."""

SHARED_PROCESSES: dict[tuple[str, ...], str] = {
    ("mpc_planner", "footstep_planner"): "walkman_locomotion.nodes.planning_process",
}
"""Node keys run in one process (this module) when a run has all of them with their registry
modules; the first key names the process and its log. Those nodes share one /estimated_state
subscription (`nodes/planning_process.py`)."""


def shared_processes(keys: list[str], registry: dict[str, NodeEntry]) -> dict[tuple[str, ...], str]:
    """The SHARED_PROCESSES groups a run of `keys` (with `registry`) starts as one process."""
    return {
        group: module
        for group, module in SHARED_PROCESSES.items()
        if all(
            k in keys and k in registry and registry[k].module == NODE_MODULES[k].module
            for k in group
        )
    }


DRIVER_MODULES = {
    "mujoco": "walkman_sim_bridge.node",
    "rigid_body": "walkman_sim_bridge.rigid_body_node",
}
"""Scenario `driver:` -> module run under the node key `sim_bridge` (same parameters for all)."""


def _bridge_terrain(scenario: Scenario) -> str:
    """The terrain in the sim bridge's dict form (walkman_sim_bridge.terrain.terrain_from_dict)."""
    out: list[dict[str, Any]] = []
    for t in scenario.terrain:
        if isinstance(t, SlopeTerrain):
            out.append(
                {
                    "type": "slope",
                    "angle": t.angle,
                    "start": [t.start_x, t.start_y],
                    "length": t.length,
                    "width": t.width,
                    "yaw": t.yaw,
                    "thickness": t.thickness,
                }
            )
        elif isinstance(t, BoxTerrain):
            out.append(
                {"type": "box", "size": list(t.size), "position": list(t.position), "yaw": t.yaw}
            )
        else:
            out.append({"type": "flat"})
    return json.dumps(out)


def _bridge_disturbances(scenario: Scenario) -> str:
    """Pushes and balls in the sim bridge's dict form (walkman_sim_bridge.perturbations, .balls).

    A ball carries `"kind": "ball"`; a push no kind (the bridge's default).
    """
    return json.dumps(
        [
            {"kind": "ball", **asdict(d)} if isinstance(d, BallThrow) else asdict(d)
            for d in scenario.disturbances
        ]
    )


def commands_json(scenario: Scenario) -> str:
    """The schedule for the scenario node: [{'kind': 'VelocityCommand'|'FootstepCommand', ...}]."""
    return json.dumps([{"kind": type(c).__name__, **asdict(c)} for c in scenario.commands])


def robot_parameters(scenario: Scenario) -> dict[str, Any]:
    """Variant and foot_size [m] (the description's default when the scenario sets none)."""
    size = scenario.robot.foot_size
    if size is None:
        from walkman_description.params import DEFAULT_FOOT_SIZE

        size = DEFAULT_FOOT_SIZE
    return {"variant": scenario.robot.variant, "foot_size": [float(x) for x in size]}


def scenario_parameters(
    key: str,
    scenario: Scenario,
    run_dir: Path,
    mode: str,
    recording: bool = True,
    journals: dict[str, tuple[str, ...]] | None = None,
) -> dict[str, Any]:
    """Parameters node `key` gets from the scenario (before the scenario's `nodes.KEY` overrides).

    Args:
        key: node key.
        scenario: the loaded scenario.
        run_dir: the run's output directory.
        mode: 'lockstep' or 'realtime' (the scenario's, or the command line override).
        recording: the recorder runs (the bridge then also waits for its /joint_states reader).
        journals: node key -> the topics it journals in this run (`NodeEntry.journaled`; the
            recorder merges them and does not subscribe them).
    """
    entry = NODE_MODULES.get(key)
    journals = journals or {}
    journaled = {t for topics in journals.values() for t in topics}
    params: dict[str, Any] = {"use_sim_time": entry.use_sim_time if entry else True}
    if key != RECORDER:  # every publisher reaches the recorder before the clock starts
        params.update(startup_readers=1 if recording else 0)
    if key in journals:
        params.update(
            journal=str(journal_file(run_dir, key)), journal_topics=",".join(journals[key])
        )
    if key == RECORDER:
        params.update(output=str(run_dir / "run.mcap"))
        if journals:
            params.update(
                journals=",".join(str(journal_file(run_dir, k)) for k in journals),
                journal=str(journal_file(run_dir, RECORDER)),
                exclude=",".join(sorted(journaled)),
            )
        return params
    params.update(robot_parameters(scenario))
    if key == SIM_BRIDGE:
        params.update(
            duration=float(scenario.duration),
            mode=mode,
            physics_rate=float(scenario.physics.rate),
            control_rate=float(scenario.physics.control_rate),
            friction=float(scenario.physics.friction),
            publish_ground_truth=True,
            expected_subscribers=2 if recording and "/joint_states" not in journaled else 1,
            terrain=_bridge_terrain(scenario),
            disturbances=_bridge_disturbances(scenario),
        )
    elif key == SCENARIO:
        params.update(commands=commands_json(scenario))
    if mode == "lockstep" and "mpc_planner" in scenario.nodes:
        params.update(PLANNER_LOCKSTEP.get(key, {}))
        if key == "wbc":  # carries its state over the bridge's delay (a scenario's own, if set)
            delay = scenario.nodes.get(SIM_BRIDGE, {}).get("command_delay", WALKING_COMMAND_DELAY)
            params.update(actuation_delay=delay / float(scenario.physics.control_rate))
            # its first tick waits until the planners (and recorder) read estimates
            recorded = recording and "/estimated_state" not in journaled
            keys = list(scenario.nodes)
            shared = sum(
                len(g) - 1 for g in shared_processes(keys, NODE_MODULES) if g[0] in ESTIMATE_READERS
            )  # one subscription per process
            readers = sum(k in keys for k in ESTIMATE_READERS) - shared + int(recorded)
            params.update(estimate_readers=readers)
    return params
