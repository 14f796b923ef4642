"""From a scenario to node command lines and params files: order, parameters, checks."""

from __future__ import annotations

import dataclasses
import json
import pathlib
import textwrap

import numpy as np
import pytest
import yaml

from walkman_locomotion.exceptions import ScenarioError
from walkman_locomotion.orchestrator.launch import flatten, plan_run, write_params_file
from walkman_locomotion.orchestrator.registry import NODE_MODULES
from walkman_locomotion.scenario import load_scenario
from walkman_locomotion.scenario.schedule import (
    CommandSchedule,
    commands_from_json,
    footstep_plan_record,
)
from walkman_locomotion.scenario.schema import FootstepCommand, VelocityCommand

ROOT = next(p for p in pathlib.Path(__file__).resolve().parents if (p / "pyproject.toml").exists())
SCENARIO = """\
name: launch_case
duration: 2.0
robot: {foot_size: [0.3, 0.12]}
terrain:
  - {type: box, size: [0.4, 1.0, 0.1], position: [1.0, 0.0, 0.05], yaw: 0.1}
  - {type: slope, angle: 0.1, start_x: 2.0, length: 1.5, start_y: 0.5}
disturbances:
  - {t: 1.0, duration: 0.1, body: base_link, force: [200, 0, 0]}
commands:
  - {t: 0.5, cmd_vel: {vx: 0.2}}
  - {t: 1.0, footsteps: {steps: [{side: left, position: [0.2, 0.1, 0.0], yaw: 0.5}]}}
nodes:
  standing_controller: {kp: 500}
  sim_bridge: {seed: 3, noise: {q: 0.001}}
"""


@pytest.fixture()
def scenario(tmp_path: pathlib.Path):
    path = tmp_path / "launch_case.yaml"
    path.write_text(SCENARIO)
    return load_scenario(path)


def test_start_order_recorder_first_bridge_last(scenario, tmp_path: pathlib.Path) -> None:
    keys = [n.key for n in plan_run(scenario, tmp_path, "lockstep")]
    assert keys == ["recorder", "scenario", "standing_controller", "sim_bridge"]


def test_command_line_and_params_file(scenario, tmp_path: pathlib.Path) -> None:
    plan = {n.key: n for n in plan_run(scenario, tmp_path, "lockstep")}
    ctrl = plan["standing_controller"]
    argv = ctrl.argv()
    assert argv[1:] == [
        "-m",
        "walkman_locomotion.nodes.standing_controller_node",
        "--ros-args",
        "-r",
        "__node:=standing_controller",
        "--params-file",
        str(tmp_path / "params/standing_controller.yaml"),
    ]
    data = yaml.safe_load(write_params_file(ctrl).read_text())
    params = data["/standing_controller"]["ros__parameters"]
    assert params["kp"] == 500.0 and isinstance(params["kp"], float)  # int in YAML, float field
    assert params["use_sim_time"] is False and params["foot_size"] == [0.3, 0.12]  # no clock read
    bridge = plan["sim_bridge"].params
    assert (
        bridge["use_sim_time"] is False
        and bridge["mode"] == "lockstep"
        and bridge["duration"] == 2.0
    )
    assert bridge["seed"] == 3 and bridge["noise.q"] == 0.001  # nested mapping -> dotted name
    assert plan["recorder"].params["output"] == str(tmp_path / "run.mcap")


def test_driver_selects_the_sim_bridge_module(tmp_path: pathlib.Path) -> None:
    file = tmp_path / "rb.yaml"
    file.write_text("duration: 1\ndriver: rigid_body\nnodes: {sim_bridge: {seed: 1}}\n")
    plan = {n.key: n for n in plan_run(load_scenario(file), tmp_path, "lockstep")}
    assert plan["sim_bridge"].module == "walkman_sim_bridge.rigid_body_node"
    assert (
        plan["sim_bridge"].argv()[-3] == "__node:=sim_bridge"
        and plan["sim_bridge"].params["seed"] == 1
    )


def test_mode_override_reaches_the_bridge(scenario, tmp_path: pathlib.Path) -> None:
    plan = {n.key: n for n in plan_run(scenario, tmp_path, "realtime")}
    assert plan["sim_bridge"].params["mode"] == "realtime"


def test_lockstep_pipelines_the_planners_and_delays_the_commands_one_tick(
    tmp_path: pathlib.Path,
) -> None:
    """Lockstep walking: the wbc uses the reference of its estimate before the last; the bridge
    applies each answer one tick late and the wbc carries its state over that time, unless the
    scenario sets another command_delay (then the wbc's actuation_delay follows it)."""
    walk = load_scenario(ROOT / "scenarios" / "walk_forward.yaml")
    plan = {n.key: n for n in plan_run(walk, tmp_path, "lockstep")}
    assert plan["wbc"].params["reference_lockstep"] and plan["wbc"].params["reference_lag"] == 2
    assert plan["sim_bridge"].params["command_delay"] == 1
    assert plan["wbc"].params["actuation_delay"] == pytest.approx(0.001)
    realtime = {n.key: n for n in plan_run(walk, tmp_path, "realtime")}
    assert "reference_lag" not in realtime["wbc"].params
    assert "command_delay" not in realtime["sim_bridge"].params
    assert "actuation_delay" not in realtime["wbc"].params
    own = dataclasses.replace(walk, nodes={**walk.nodes, "sim_bridge": {"command_delay": 0}})
    plan = {n.key: n for n in plan_run(own, tmp_path, "lockstep")}
    assert plan["sim_bridge"].params["command_delay"] == 0
    assert plan["wbc"].params["actuation_delay"] == 0.0


def test_world_json_is_what_the_bridge_parses(scenario, tmp_path: pathlib.Path) -> None:
    from walkman_sim_bridge.config import BridgeConfig
    from walkman_sim_bridge.perturbations import disturbance_from_dict
    from walkman_sim_bridge.terrain import Box, Slope, terrain_from_dict

    params = {n.key: n for n in plan_run(scenario, tmp_path, "lockstep")}["sim_bridge"].params
    terrain, disturbances = BridgeConfig(
        terrain=params["terrain"], disturbances=params["disturbances"]
    ).world()
    box, slope = (terrain_from_dict(t) for t in terrain)
    assert isinstance(box, Box) and box.position == (1.0, 0.0, 0.05) and box.yaw == 0.1
    assert isinstance(slope, Slope) and slope.start == (2.0, 0.5) and slope.length == 1.5
    push = disturbance_from_dict(disturbances[0])
    assert push.force == (200.0, 0.0, 0.0) and push.body == "base_link"


def test_commands_json_round_trips_into_a_schedule(scenario, tmp_path: pathlib.Path) -> None:
    params = {n.key: n for n in plan_run(scenario, tmp_path, "lockstep")}["scenario"].params
    commands = commands_from_json(params["commands"])
    assert commands == scenario.commands
    schedule = CommandSchedule(commands)
    assert schedule.due(0.4) == [] and schedule.due(0.5) == [commands[0]] and len(schedule) == 1
    (steps,) = schedule.due(10.0)
    assert isinstance(steps, FootstepCommand) and isinstance(commands[0], VelocityCommand)
    plan = footstep_plan_record(steps)
    q = plan.steps[0].pose.quat
    assert plan.frame_id == "odom" and plan.t == 0.0 and plan.steps[0].side == 0
    assert np.allclose(q, [0, 0, np.sin(0.25), np.cos(0.25)])  # yaw 0.5 rad, xyzw


@pytest.mark.parametrize(
    "nodes, path, expected",
    [
        (
            "standing_controller: {stiffness: 3}",
            "nodes.standing_controller.stiffness",
            "no such parameter",
        ),
        ("standing_controller: {kp: fast}", "nodes.standing_controller.kp", "expected float"),
        (
            "standing_controller: {foot_size: 0.3}",
            "nodes.standing_controller.foot_size",
            "expected a list",
        ),
        ("sim_bridge: {noise: {qq: 0.1}}", "nodes.sim_bridge.noise.qq", "no such parameter"),
        ("sim_bridge: {seed: 1.5}", "nodes.sim_bridge.seed", "expected int"),
        (  # the planners too: a misspelt walking parameter is not silently ignored
            "mpc_planner: {walking: {swing_xy_fractoin: 0.8}}",
            "nodes.mpc_planner.walking.swing_xy_fractoin",
            "no such parameter",
        ),
        (
            "footstep_planner: {footsteps: {max_step_forward: far}}",
            "nodes.footstep_planner.footsteps.max_step_forward",
            "expected float",
        ),
    ],
)
def test_bad_node_parameters_fail_before_start(
    tmp_path: pathlib.Path, nodes: str, path: str, expected: str
) -> None:
    file = tmp_path / "bad.yaml"
    file.write_text(f"duration: 1\nnodes:\n  {nodes}\n")
    with pytest.raises(ScenarioError, match=rf"^{file}: {path}: {expected}"):
        plan_run(load_scenario(file), tmp_path, "lockstep")
    assert not (tmp_path / "params").exists()


def test_flatten() -> None:
    assert flatten({"a": 1, "b": {"c": 2, "d": {"e": [1.0]}}}) == {"a": 1, "b.c": 2, "b.d.e": [1.0]}


def test_scenario_without_listed_nodes_still_runs_recorder_and_scenario(
    tmp_path: pathlib.Path,
) -> None:
    file = tmp_path / "empty.yaml"
    file.write_text(textwrap.dedent("duration: 1\n"))
    assert [n.key for n in plan_run(load_scenario(file), tmp_path, "lockstep")] == [
        "recorder",
        "scenario",
    ]
    json.dumps(
        [n.params for n in plan_run(load_scenario(file), tmp_path, "lockstep")]
    )  # serializable


def test_the_planners_share_one_process_with_a_parameter_section_each(
    tmp_path: pathlib.Path,
) -> None:
    walk = load_scenario(ROOT / "scenarios" / "walk_forward.yaml")
    plan = {p.key: p for p in plan_run(walk, tmp_path, "lockstep")}
    assert "footstep_planner" not in plan
    host = plan["mpc_planner"]
    assert host.module == "walkman_locomotion.nodes.planning_process"
    assert [g.key for g in host.guests] == ["footstep_planner"]
    assert "__node:=mpc_planner" not in host.argv()  # each node keeps its name
    sections = yaml.safe_load(write_params_file(host).read_text())
    assert set(sections) == {"/mpc_planner", "/footstep_planner"}
    assert sections["/footstep_planner"]["ros__parameters"]["decision_period"] == 0.1
    assert sections["/mpc_planner"]["ros__parameters"]["plan_delay"] == 0.02
    own = dict(
        NODE_MODULES,
        mpc_planner=dataclasses.replace(NODE_MODULES["mpc_planner"], module="my_planner"),
    )
    apart = {p.key for p in plan_run(walk, tmp_path, "lockstep", own)}
    assert {"footstep_planner", "mpc_planner"} <= apart  # a replaced module runs on its own
