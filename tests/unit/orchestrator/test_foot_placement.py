"""Foot placement as nodes and parameters; balls to the bridge; a dead optional node."""

from __future__ import annotations

import dataclasses
import io
import json
import pathlib
import sys

import pytest

from walkman_locomotion.exceptions import ScenarioError
from walkman_locomotion.orchestrator.foot_placement import override_foot_placement
from walkman_locomotion.orchestrator.launch import plan_run
from walkman_locomotion.orchestrator.processes import NodeFailed, NodeSpec, ProcessGroup
from walkman_locomotion.orchestrator.progress import Console
from walkman_locomotion.orchestrator.run import _wait_for_end
from walkman_locomotion.scenario import load_scenario
from walkman_locomotion.scenario.schema import BallThrow

ROOT = next(p for p in pathlib.Path(__file__).resolve().parents if (p / "pyproject.toml").exists())
SCENARIOS = ROOT / "scenarios"


def planned(scenario, tmp_path: pathlib.Path) -> dict:
    """Process key -> PlannedNode, guests included."""
    out = {}
    for node in plan_run(scenario, tmp_path, "lockstep"):
        out[node.key] = node
        out.update({g.key: g for g in node.guests})
    return out


@pytest.mark.parametrize(
    ("placement", "optimize", "replanner"),
    [("mpc", True, False), ("forward_model", False, True), ("none", False, False)],
)
def test_each_choice_sets_the_mpc_and_the_replanner(
    tmp_path: pathlib.Path, placement: str, optimize: bool, replanner: bool
) -> None:
    base = load_scenario(SCENARIOS / "fm_push_sagittal.yaml")
    nodes = planned(override_foot_placement(base, placement), tmp_path)
    assert nodes["mpc_planner"].params["walking.optimize_footsteps"] is optimize
    assert ("forward_model_replanner" in nodes) is replanner
    # the wbc's first tick waits for one more /estimated_state reader with the replanner
    assert nodes["wbc"].params["estimate_readers"] == 1 + int(replanner)
    keys = [n.key for n in plan_run(override_foot_placement(base, placement), tmp_path, "lockstep")]
    assert keys[-1] == "sim_bridge"
    if replanner:  # its own process, recorded like the others (params file, log)
        node = nodes["forward_model_replanner"]
        assert node.module == "walkman_locomotion.nodes.forward_model_replanner_node"
        assert node.entry.optional and node.params_file.name == "forward_model_replanner.yaml"


def test_without_the_key_the_nodes_run_as_written(tmp_path: pathlib.Path) -> None:
    push = load_scenario(SCENARIOS / "walk_push.yaml")
    assert push.foot_placement is None
    nodes = planned(push, tmp_path)
    assert nodes["mpc_planner"].params["walking.optimize_footsteps"] is True
    assert "forward_model_replanner" not in nodes
    walk = planned(load_scenario(SCENARIOS / "walk_forward.yaml"), tmp_path)
    assert "walking.optimize_footsteps" not in walk["mpc_planner"].params


def test_override_replaces_the_files_choice_and_needs_a_walking_graph() -> None:
    push = load_scenario(SCENARIOS / "walk_push.yaml")
    none = override_foot_placement(push, "none")
    assert none.foot_placement == "none"
    assert "optimize_footsteps" not in none.nodes["mpc_planner"]["walking"]
    assert push.nodes["mpc_planner"]["walking"]["optimize_footsteps"] is True  # not mutated
    with pytest.raises(ScenarioError, match="expected a walking graph"):
        override_foot_placement(load_scenario(SCENARIOS / "stand.yaml"), "mpc")
    with pytest.raises(ScenarioError, match="expected one of"):
        override_foot_placement(push, "raibert")


def test_balls_reach_the_bridge_with_their_kind(tmp_path: pathlib.Path) -> None:
    base = load_scenario(SCENARIOS / "fm_push_sagittal.yaml")
    ball = BallThrow(3.0, 1.0, 0.1, (0.5, 1.0, 1.6), (0.0, -10.0, 0.0))
    scenario = dataclasses.replace(base, disturbances=(*base.disturbances, ball))
    sent = json.loads(planned(scenario, tmp_path)["sim_bridge"].params["disturbances"])
    assert [d.get("kind", "push") for d in sent] == ["push", "push", "ball"]
    assert sent[2]["velocity"] == [0.0, -10.0, 0.0] and sent[2]["mass"] == 1.0
    with pytest.raises(ScenarioError, match="thrown balls are MuJoCo free bodies"):
        plan_run(dataclasses.replace(scenario, driver="rigid_body"), tmp_path, "lockstep")


def _group(tmp_path: pathlib.Path, scripts: dict[str, str]) -> ProcessGroup:
    group = ProcessGroup(tmp_path / "logs", env={"PATH": "/usr/bin:/bin"})
    for name, code in scripts.items():
        group.start(NodeSpec(name, [sys.executable, "-c", code]), wait=False)
    return group


def test_a_dead_optional_node_is_reported_and_the_run_goes_on(tmp_path: pathlib.Path) -> None:
    stream = io.StringIO()
    with _group(
        tmp_path,
        {
            "bridge": "import time; time.sleep(1.5)",
            "replanner": "import sys; print('replanner gives up'); sys.exit(4)",
        },
    ) as group:
        dead: dict = {}
        optional = {"replanner": "the walk goes on with unmodified footholds"}
        _wait_for_end(group, "bridge", Console(stream=stream), 1e12, optional, dead)
        assert group.nodes["bridge"].exit_code() == 0  # the run reached its end
    assert dead["replanner"]["exit_code"] == 4
    assert "replanner gives up" in dead["replanner"]["tail"]
    assert (
        "node 'replanner' exited with code 4; the walk goes on with unmodified footholds"
        in stream.getvalue()
    )


def test_a_dead_required_node_still_fails_the_run(tmp_path: pathlib.Path) -> None:
    with (
        _group(
            tmp_path, {"bridge": "import time; time.sleep(5)", "wbc": "raise SystemExit(2)"}
        ) as group,
        pytest.raises(NodeFailed, match="node 'wbc' exited with code 2"),
    ):
        _wait_for_end(group, "bridge", Console(stream=io.StringIO()), 1e12, {"x": "y"}, {})


def test_summary_lists_the_dead_nodes_and_the_choice(tmp_path: pathlib.Path) -> None:
    from walkman_locomotion.orchestrator.summary import format_summary, write_summary

    scenario = load_scenario(SCENARIOS / "fm_push_sagittal.yaml")
    death = {"exit_code": -9, "sim_time": 4.2, "wall_time": 30.0, "tail": "killed"}
    info = {
        "status": "ok",
        "foot_placement": "none",
        "dead_nodes": {"forward_model_replanner": death},
    }
    (tmp_path / "run_info.json").write_text(json.dumps(info))
    summary = write_summary(tmp_path, scenario)
    assert summary["dead_nodes"] == {"forward_model_replanner": death}
    assert summary["foot_placement"] == "none" and summary["passed"] is False  # no recording
    assert "node forward_model_replanner died at sim 4.200 s" in format_summary(summary)
