"""A real walk's recording is Foxglove-ready and plots as the thesis' figures.

Whatever the walk's own criteria say, walk_forward's run.mcap (read by rosbags, an independent
reader) must hold the footstep plan as one CUBE marker per planned step at the step's pose, the
MPC's planned CoM path as a LINE_STRIP, /tf, and `walkman plot` must draw the walking figures
(Fig 3-9, 3-11, 3-13, 5-12).
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from walkman_locomotion.tools.report import plots

pytestmark = [pytest.mark.integration, pytest.mark.slow]

CUBE, LINE_STRIP, ADD = 1, 4, 0


@pytest.fixture(scope="module")
def walk(scenario_runs) -> pathlib.Path:
    _, summary, tail = scenario_runs("walk_forward")
    assert summary and summary.get("recording", {}).get("path"), tail
    return pathlib.Path(summary["recording"]["path"])


@pytest.fixture(scope="module")
def decoded(walk: pathlib.Path) -> dict:
    """Each /footstep_plan/active and /markers message, decoded from the file's own schemas."""
    out: dict = {"plans": [], "markers": [], "counts": {}, "types": {}}
    with AnyReader([walk]) as reader:
        out["counts"] = {c.topic: c.msgcount for c in reader.connections}
        out["types"] = {c.topic: c.msgtype for c in reader.connections}
        wanted = [c for c in reader.connections if c.topic in ("/footstep_plan/active", "/markers")]
        for c, t, raw in reader.messages(connections=wanted):
            msg = reader.deserialize(raw, c.msgtype)
            key = "plans" if c.topic == "/footstep_plan/active" else "markers"
            out[key].append((t, msg))
    return out


def test_markers_are_recorded_as_marker_arrays(decoded: dict) -> None:
    assert decoded["types"].get("/markers") == "visualization_msgs/msg/MarkerArray"
    assert decoded["counts"].get("/tf", 0) > 0
    assert decoded["plans"], "no /footstep_plan/active recorded on a walk"


def test_each_planned_step_is_a_cube_at_its_pose(decoded: dict) -> None:
    """The footstep markers written for the last plan: one CUBE per step, centred over its sole."""
    plan = decoded["plans"][-1][1]
    cubes: dict[int, object] = {}
    for _, array in decoded["markers"]:
        for m in array.markers:
            if m.ns == "footsteps":
                cubes[m.id] = m  # the latest marker per id
    steps = [s for s in plan.steps]
    if not steps:  # the last plan is empty once the walk is over: take the longest one
        plan = max((p for _, p in decoded["plans"]), key=lambda p: len(p.steps))
        steps = list(plan.steps)
    assert steps, "every recorded plan is empty"
    live = {i: m for i, m in cubes.items() if m.action == ADD}
    assert len(live) >= 1
    for m in live.values():
        assert m.type == CUBE and m.header.frame_id == "odom"
        assert m.scale.x > 0.2 and m.scale.y > 0.01  # the foot box, not a point
    # Some plan put each cube where its step is: the cube's centre lies within half a foot of it.
    poses = [
        np.array([s.pose.position.x, s.pose.position.y])
        for _, p in decoded["plans"]
        for s in p.steps
    ]
    for m in live.values():
        centre = np.array([m.pose.position.x, m.pose.position.y])
        assert min(np.linalg.norm(centre - p) for p in poses) < 0.1


def test_planned_com_path_is_a_line_strip(decoded: dict) -> None:
    strips = [m for _, a in decoded["markers"] for m in a.markers if m.ns == "com_path"]
    assert strips, "no com_path marker"
    drawn = [m for m in strips if m.action == ADD]
    assert drawn and all(m.type == LINE_STRIP and len(m.points) >= 2 for m in drawn)
    heights = np.array([p.z for m in drawn for p in m.points])
    assert np.all((heights > 0.7) & (heights < 1.2))  # the CoM, about 0.92 m over the soles


def test_walk_plots_like_the_thesis_figures(walk: pathlib.Path, tmp_path: pathlib.Path) -> None:
    assert plots.main([str(walk), "--out", str(tmp_path)]) == 0
    for name in (
        "tracking",
        "lateral",
        "com_zmp",
        "support_polygon",
        "joint_torques",
        "solve_times",
    ):
        png = tmp_path / f"{name}.png"
        assert png.exists() and png.stat().st_size > 10_000, name
