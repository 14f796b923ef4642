"""Scenario files: valid ones load, every kind of error names the file and the field."""

from __future__ import annotations

import math
import pathlib
import textwrap

import pytest

from walkman_locomotion.exceptions import ScenarioError
from walkman_locomotion.orchestrator.registry import NODE_MODULES
from walkman_locomotion.scenario import (
    BoxTerrain,
    FlatTerrain,
    FootstepCommand,
    SlopeTerrain,
    VelocityCommand,
    load_scenario,
)

ROOT = next(p for p in pathlib.Path(__file__).resolve().parents if (p / "pyproject.toml").exists())
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))

VALID = """\
name: full_example
description: every section
robot: {variant: full_body, foot_size: [0.3, 0.1]}
duration: 2.5
mode: realtime
physics: {rate: 2000, control_rate: 500, friction: 0.8}
terrain:
  - {type: flat}
  - {type: box, size: [0.4, 1.0, 0.1], position: [1.0, 0.0, 0.05], yaw: 0.1}
  - {type: slope, angle: 0.1, start_x: 2.0, length: 1.5}
disturbances:
  - {t: 1.0, duration: 0.1, body: Waist, force: [200, 0, 0]}
  - {t: 1.5, duration: 0.2, body: base_link, force: [0, 50, 0], torque: [0, 0, 5]}
commands:
  - {t: 0.0, cmd_vel: {vx: 0.2}}
  - t: 1.0
    footsteps:
      frame_id: l_sole
      steps:
        - {side: right, position: [0.2, -0.2, 0.0], yaw: 0.1, swing_height: 0.05}
        - {side: left, position: [0.4, 0.0, 0.0]}
nodes:
  sim_bridge: {seed: 3}
  standing_controller: {kp: 500, gravity_compensation: true}
  wbc: {mpc: {horizon: 16}}
fall: {rule: pelvis_height_below, threshold: 0.4}
criteria:
  - {metric: pelvis_height_deviation, max: 0.02, after: 0.5}
  - {metric: topic_rate, topic: /imu, min: 990}
  - {metric: duration_reached}
"""


def write(tmp_path: pathlib.Path, text: str, name: str = "case.yaml") -> pathlib.Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_valid_file_loads_every_section(tmp_path: pathlib.Path) -> None:
    s = load_scenario(write(tmp_path, VALID))
    assert s.name == "full_example" and s.duration == 2.5 and s.mode == "realtime"
    assert s.robot.variant == "full_body" and s.robot.foot_size == (0.3, 0.1)
    assert (s.physics.rate, s.physics.control_rate, s.physics.friction) == (2000.0, 500.0, 0.8)
    assert isinstance(s.terrain[0], FlatTerrain)
    assert s.terrain[1] == BoxTerrain(size=(0.4, 1.0, 0.1), position=(1.0, 0.0, 0.05), yaw=0.1)
    assert isinstance(s.terrain[2], SlopeTerrain) and s.terrain[2].width == 2.0
    assert s.disturbances[0].torque == (0.0, 0.0, 0.0) and s.disturbances[1].torque == (
        0.0,
        0.0,
        5.0,
    )
    assert s.commands[0] == VelocityCommand(0.0, 0.2, 0.0, 0.0)
    steps = s.commands[1]
    assert (
        isinstance(steps, FootstepCommand) and steps.frame_id == "l_sole" and len(steps.steps) == 2
    )
    assert steps.steps[0].swing_height == 0.05 and steps.steps[1].yaw == 0.0
    assert s.nodes["wbc"] == {"mpc": {"horizon": 16}}
    assert s.fall.args == {"threshold": 0.4}
    assert s.criteria[0].args == {"after": 0.5} and s.criteria[0].max == 0.02
    assert s.criteria[2].min is None and s.criteria[2].max is None  # boolean metric: implied min 1
    assert s.source == tmp_path / "case.yaml"


def test_minimal_file_gets_defaults(tmp_path: pathlib.Path) -> None:
    s = load_scenario(write(tmp_path, "duration: 1.0\n", "my_case.yaml"))
    assert s.name == "my_case" and s.mode == "lockstep" and s.robot.variant == "lower_body"
    assert s.terrain == (FlatTerrain(),) and s.commands == () and s.criteria == ()
    assert s.fall.rule == "pelvis_height_below"


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_every_shipped_scenario_loads(path: pathlib.Path) -> None:
    s = load_scenario(path)
    assert s.duration > 0 and s.description
    assert set(s.nodes) <= set(NODE_MODULES)


def test_stand_scenario_is_what_the_issue_asks() -> None:
    s = load_scenario(ROOT / "scenarios" / "stand.yaml")
    assert (s.robot.variant, s.duration, s.mode) == ("lower_body", 5.0, "lockstep")
    assert set(s.nodes) == {"sim_bridge", "standing_controller"}
    metrics = {c.metric: c for c in s.criteria}
    assert metrics["pelvis_height_deviation"].max == 0.02
    rated = {c.args["topic"] for c in s.criteria if c.metric == "topic_rate"}
    assert {
        "/clock",
        "/joint_states",
        "/imu",
        "/l_foot_ft",
        "/r_foot_ft",
        "/joint_command",
    } <= rated


BAD = [
    # (yaml, field path in the message, a word of what was expected)
    ("duration: -1\n", "duration", ">"),
    ("duration: fast\n", "duration", "number"),
    ("description: x\n", "duration", "required"),
    ("duration: 1\nspeed: 3\n", "speed", "allowed keys"),
    ("duration: 1\nmode: turbo\n", "mode", "lockstep"),
    ("duration: 1\ndriver: gazebo\n", "driver", "rigid_body"),
    ("duration: 1\nname: Bad Name\n", "name", "lowercase"),
    ("duration: 1\nrobot: {variant: upper_body}\n", "robot.variant", "lower_body"),
    ("duration: 1\nrobot: {foot_size: [0.3]}\n", "robot.foot_size", "2 numbers"),
    ("duration: 1\nrobot: {foot_size: [0.3, -0.1]}\n", "robot.foot_size[1]", ">"),
    ("duration: 1\nrobot: [lower_body]\n", "robot", "mapping"),
    ("duration: 1\nphysics: {rate: 1000, control_rate: 300}\n", "physics.control_rate", "dividing"),
    ("duration: 1\nterrain: {type: flat}\n", "terrain", "list"),
    ("duration: 1\nterrain: [{type: lava}]\n", "terrain[0].type", "box"),
    ("duration: 1\nterrain: [{size: [1, 1, 1]}]\n", "terrain[0]", "type"),
    (
        "duration: 1\nterrain: [{type: flat}, {type: box, size: [1, 1], position: [0, 0, 0]}]\n",
        "terrain[1].size",
        "3 numbers",
    ),
    ("duration: 1\nterrain: [{type: box, size: [1, 1, 1]}]\n", "terrain[0].position", "required"),
    (
        "duration: 1\nterrain: [{type: box, size: [1, 1, 1], position: [0, 0, 0], colour: red}]\n",
        "terrain[0].colour",
        "allowed keys",
    ),
    (
        "duration: 1\nterrain: [{type: slope, angle: 2.0, start_x: 0, length: 1}]\n",
        "terrain[0].angle",
        "<=",
    ),
    (
        "duration: 1\ndisturbances: [{t: 1, duration: 0.1, body: Waist, force: [1, 2, 3]},"
        " {t: 1, duration: 0.1, body: Waist, force: [1, 2]}]\n",
        "disturbances[1].force",
        "[fx, fy, fz]",
    ),
    (
        "duration: 1\ndisturbances: [{t: 1, duration: 0, body: Waist, force: [1, 2, 3]}]\n",
        "disturbances[0].duration",
        ">",
    ),
    (
        "duration: 1\ndisturbances: [{t: 1, duration: 1, force: [1, 2, 3]}]\n",
        "disturbances[0].body",
        "required",
    ),
    (
        "duration: 1\ndisturbances: [{t: 1, duration: 1, body: W, force: [1, .nan, 3]}]\n",
        "disturbances[0].force[1]",
        "finite",
    ),
    (
        "duration: 1\ncommands: [{t: 0, cmd_vel: {vx: 0.1, vz: 1}}]\n",
        "commands[0].cmd_vel.vz",
        "allowed keys",
    ),
    ("duration: 1\ncommands: [{t: 0}]\n", "commands[0]", "exactly one"),
    (
        "duration: 1\ncommands: [{t: 1, cmd_vel: {}}, {t: 0.5, cmd_vel: {}}]\n",
        "commands[1].t",
        "sorted",
    ),
    (
        "duration: 1\ncommands: [{t: 0, footsteps: {steps: []}}]\n",
        "commands[0].footsteps.steps",
        "at least one",
    ),
    (
        "duration: 1\ncommands: [{t: 0, footsteps: {steps: [{side: mid, position: [0, 0, 0]}]}}]\n",
        "commands[0].footsteps.steps[0].side",
        "left",
    ),
    (
        "duration: 1\ncommands: [{t: 0, footsteps: {frame_id: map,"
        " steps: [{side: left, position: [0, 0, 0]}]}}]\n",
        "commands[0].footsteps.frame_id",
        "odom",
    ),
    ("duration: 1\nnodes: {teleporter: {}}\n", "nodes.teleporter", "allowed keys"),
    ("duration: 1\nnodes: {wbc: [1, 2]}\n", "nodes.wbc", "mapping"),
    ("duration: 1\nnodes: {wbc: {gains: [1, true]}}\n", "nodes.wbc.gains", "list"),
    (
        "duration: 1\nnodes: {wbc: {gains: {}}}\n",
        "nodes.wbc.gains",
        "mapping",
    ),  # empty nested: not a value
    ("duration: 1\nfall: {rule: tipped_over}\n", "fall.rule", "pelvis_height_below"),
    ("duration: 1\nfall: {rule: pelvis_height_below}\n", "fall", "threshold"),
    ("duration: 1\nfall: {rule: pelvis_height_below, threshold: low}\n", "fall", "float"),
    ("duration: 1\ncriteria: [{metric: happiness, min: 1}]\n", "criteria[0].metric", "topic_rate"),
    (
        "duration: 1\ncriteria: [{metric: topic_rate, min: 1}]\n",
        "criteria[0]",
        "missing argument 'topic'",
    ),
    (
        "duration: 1\ncriteria: [{metric: topic_rate, topic: /imu, hz: 1, min: 1}]\n",
        "criteria[0]",
        "unknown argument 'hz'",
    ),
    (
        "duration: 1\ncriteria: [{metric: topic_rate, topic: 3, min: 1}]\n",
        "criteria[0]",
        "expected str",
    ),
    ("duration: 1\ncriteria: [{metric: pelvis_height_deviation}]\n", "criteria[0]", "min"),
    (
        "duration: 1\ncriteria: [{metric: pelvis_height_deviation, max: big}]\n",
        "criteria[0].max",
        "number",
    ),
    ("duration: 1\ncriteria: {metric: duration_reached}\n", "criteria", "list"),
]


@pytest.mark.parametrize(
    "text, path, expected", BAD, ids=[f"{i}:{b[1]}" for i, b in enumerate(BAD)]
)
def test_every_error_names_file_field_and_expectation(
    tmp_path: pathlib.Path, text: str, path: str, expected: str
) -> None:
    file = write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(file)
    message = str(info.value)
    assert message.startswith(f"{file}: {path}: "), message
    assert expected in message, message


def test_yaml_syntax_error_names_file_and_line(tmp_path: pathlib.Path) -> None:
    file = write(tmp_path, "duration: 1\nterrain: [\n")
    with pytest.raises(ScenarioError, match=rf"{file}: invalid YAML at line 3"):
        load_scenario(file)


def test_duplicate_keys_are_rejected(tmp_path: pathlib.Path) -> None:
    file = write(tmp_path, "duration: 1\nduration: 2\n")
    with pytest.raises(ScenarioError, match="duplicate key 'duration'"):
        load_scenario(file)


def test_missing_file(tmp_path: pathlib.Path) -> None:
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path / "nope.yaml")


def test_top_level_must_be_a_mapping(tmp_path: pathlib.Path) -> None:
    with pytest.raises(ScenarioError, match="<top level>: expected a mapping"):
        load_scenario(write(tmp_path, "- duration: 1\n"))


def test_numbers_are_finite_floats(tmp_path: pathlib.Path) -> None:
    s = load_scenario(
        write(
            tmp_path, "duration: 3\nterrain: [{type: slope, angle: 0.2, start_x: 1, length: 2}]\n"
        )
    )
    assert isinstance(s.duration, float) and math.isclose(s.terrain[0].angle, 0.2)
    with pytest.raises(ScenarioError, match="duration: expected a finite number"):
        load_scenario(write(tmp_path, "duration: .inf\n"))
    with pytest.raises(ScenarioError, match="duration: expected a finite number, got True"):
        load_scenario(write(tmp_path, "duration: true\n"))
