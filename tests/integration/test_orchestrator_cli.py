"""The `walkman` CLI: list, bad scenarios rejected before any start, evaluate, delegates."""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys

import pytest
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from walkman_locomotion.recording.recorder import McapRecorder

ROOT = pathlib.Path(__file__).resolve().parents[2]


def walkman(*args: str, cwd: pathlib.Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "walkman_locomotion.orchestrator.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_list_shows_name_and_description() -> None:
    result = walkman("list")
    assert result.returncode == 0, result.stderr
    line = next(ln for ln in result.stdout.splitlines() if ln.startswith("stand "))
    assert "lower body stands 5 s" in line


def test_list_flags_invalid_files(tmp_path: pathlib.Path) -> None:
    (tmp_path / "broken.yaml").write_text("duration: -2\n")
    result = walkman("list", "--dir", str(tmp_path))
    assert (
        result.returncode == 0
        and "broken  INVALID:" in result.stdout
        and "duration" in result.stdout
    )


@pytest.mark.parametrize(
    "text, field",
    [
        (
            "duration: 1\ndisturbances: [{t: 1, duration: 0.1, body: base_link, force: [1, 2]}]\n",
            "disturbances[0].force",
        ),
        (
            "duration: 1\nnodes: {standing_controller: {stiffness: 1}}\n",
            "nodes.standing_controller.stiffness",
        ),
        ("duration: 1\n", "nodes"),  # no sim_bridge: nothing would end the run
    ],
)
def test_run_rejects_a_bad_scenario_before_starting_anything(
    tmp_path: pathlib.Path, text: str, field: str
) -> None:
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(text)
    out = tmp_path / "out"
    result = walkman("run", str(scenario), "--out", str(out))
    assert result.returncode == 2
    assert f"{scenario}: {field}" in result.stderr
    assert not out.exists()


def test_evaluate_recomputes_the_summary(tmp_path: pathlib.Path) -> None:
    rec = McapRecorder(tmp_path / "run.mcap")
    cid = rec.add_channel("/clock", "rosgraph_msgs/msg/Clock")
    for k in range(1001):
        c = Clock()
        c.clock.sec, c.clock.nanosec = divmod(k * 1_000_000, 1_000_000_000)
        rec.set_clock(data := bytes(serialize_message(c)))
        rec.append(cid, data)
    rec.close()
    (tmp_path / "scenario.yaml").write_text(
        "duration: 1.0\nfall: {rule: none}\ncriteria:\n"
        "  - {metric: topic_rate, topic: /clock, min: 990}\n"
        "  - {metric: duration_reached}\n"
    )
    (tmp_path / "run_info.json").write_text(
        json.dumps(
            {
                "scenario": "synthetic",
                "status": "ok",
                "wall_duration": 2.0,
                "sim_wall_duration": 2.0,
            }
        )
    )
    result = walkman("evaluate", str(tmp_path))
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert (
        summary["scenario"] == "synthetic"
        and summary["passed"]
        and summary["real_time_factor"] == 0.5
    )
    assert "PASSED" in result.stdout
    (tmp_path / "scenario.yaml").write_text(
        "duration: 2.0\nfall: {rule: none}\ncriteria: [{metric: duration_reached}]\n"
    )
    assert walkman("evaluate", str(tmp_path)).returncode == 1


def test_evaluate_recovers_a_killed_recording(tmp_path: pathlib.Path) -> None:
    rec = McapRecorder(tmp_path / "full.mcap", chunk_size=4096)
    cid = rec.add_channel("/clock", "rosgraph_msgs/msg/Clock")
    for k in range(2000):
        c = Clock()
        c.clock.nanosec = k * 100_000
        rec.append(cid, bytes(serialize_message(c)))
    rec.close()
    data = (tmp_path / "full.mcap").read_bytes()
    (tmp_path / "run.mcap").write_bytes(data[: len(data) // 2])
    (tmp_path / "scenario.yaml").write_text("duration: 1.0\nfall: {rule: none}\n")
    result = walkman("evaluate", str(tmp_path))
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["recording"]["recovered"] and 0 < summary["messages"]["/clock"] < 2000, (
        result.stderr
    )
    assert (tmp_path / "run.partial.mcap").exists()


def test_description_export_is_delegated(tmp_path: pathlib.Path) -> None:
    result = walkman("description", "export", "--variant", "lower_body", str(tmp_path))
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "walkman_lower_body.urdf").is_file()


def test_help_lists_every_subcommand() -> None:
    result = walkman("--help")
    for name in ("run", "list", "evaluate", "description", "replay", "rerun", "plot"):
        assert name in result.stdout
