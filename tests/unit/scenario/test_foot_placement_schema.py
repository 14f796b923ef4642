"""`foot_placement:` and ball disturbances in scenario files: what loads, what is refused."""

from __future__ import annotations

import pathlib
import textwrap

import pytest

from walkman_locomotion.exceptions import ScenarioError
from walkman_locomotion.scenario import load_scenario
from walkman_locomotion.scenario.schema import BallThrow, Disturbance

ROOT = next(p for p in pathlib.Path(__file__).resolve().parents if (p / "pyproject.toml").exists())

WALK = """\
duration: 3.0
foot_placement: {placement}
disturbances:
  - {{t: 1.0, duration: 0.1, body: base_link, force: [100, 0, 0]}}
  - {{kind: ball, t: 1.5, mass: 1.0, radius: 0.1, position: [0.0, 1.0, 1.6], velocity: [0, -10, 0]}}
nodes:
  sim_bridge: {{}}
  wbc: {{}}
  footstep_planner: {{}}
  mpc_planner: {{walking: {{replanning: {{strategy: event}}}}}}
"""


def write(tmp_path: pathlib.Path, text: str) -> pathlib.Path:
    path = tmp_path / "case.yaml"
    path.write_text(textwrap.dedent(text))
    return path


@pytest.mark.parametrize("placement", ["mpc", "forward_model", "none"])
def test_each_foot_placement_loads(tmp_path: pathlib.Path, placement: str) -> None:
    s = load_scenario(write(tmp_path, WALK.format(placement=placement)))
    assert s.foot_placement == placement
    assert s.nodes["mpc_planner"] == {"walking": {"replanning": {"strategy": "event"}}}


def test_pushes_and_balls_load_in_file_order(tmp_path: pathlib.Path) -> None:
    s = load_scenario(write(tmp_path, WALK.format(placement="none")))
    push, ball = s.disturbances
    assert isinstance(push, Disturbance) and push.force == (100.0, 0.0, 0.0)
    assert ball == BallThrow(1.5, 1.0, 0.1, (0.0, 1.0, 1.6), (0.0, -10.0, 0.0))
    assert s.pushes == (push,) and s.balls == (ball,)


def test_shipped_scenarios_keep_their_nodes() -> None:
    """Only the ch.-4 scenarios choose: every other file runs its nodes as written."""
    for path in sorted((ROOT / "scenarios").glob("*.yaml")):
        s = load_scenario(path)
        assert (s.foot_placement is not None) == path.stem.startswith("fm_"), path.name


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            "foot_placement: {placement}",
            "foot_placement: footstep",
            "foot_placement: expected one of ['mpc', 'forward_model', 'none'], got 'footstep'",
        ),
        (
            "  mpc_planner: {{walking: {{replanning: {{strategy: event}}}}}}",
            "  standing_controller: {{}}",
            "foot_placement: expected a walking graph: the MPC it configures under "
            "nodes.mpc_planner",
        ),
        (
            "{{walking: {{replanning: {{strategy: event}}}}}}",
            "{{walking: {{optimize_footsteps: true}}}}",
            "nodes.mpc_planner.walking.optimize_footsteps: expected False or unset "
            "(foot_placement: none sets it), got True",
        ),
        (
            "  wbc: {{}}",
            "  wbc: {{}}\n  forward_model_replanner: {{}}",
            "nodes.forward_model_replanner: expected no such node with foot_placement: none",
        ),
        ("kind: ball", "kind: rock", "disturbances[1].kind: expected one of ['push', 'ball']"),
        (", velocity: [0, -10, 0]", "", "disturbances[1].velocity: expected a value"),
        ("mass: 1.0", "mass: 0.0", "disturbances[1].mass: expected a number > 0.0, got 0.0"),
        (
            "position: [0.0, 1.0, 1.6]",
            "position: [0.0, 1.0]",
            "disturbances[1].position: expected a list of 3 numbers [x, y, z] in m",
        ),
    ],
)
def test_errors_name_the_field(tmp_path: pathlib.Path, old: str, new: str, message: str) -> None:
    assert old in WALK
    text = WALK.replace(old, new).format(placement="none")
    with pytest.raises(ScenarioError) as info:
        load_scenario(write(tmp_path, text))
    assert message in str(info.value) and "case.yaml" in str(info.value)
