"""Metrics and fall rules on a synthetic recording whose answers are known; summary.json."""

from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from walkman_locomotion.orchestrator.summary import build_summary, write_summary
from walkman_locomotion.recording.recorder import McapRecorder
from walkman_locomotion.recording.run_reader import RunRecording
from walkman_locomotion.scenario import criteria
from walkman_locomotion.scenario.criteria import METRICS, MetricError, arg_problems
from walkman_locomotion.scenario.loader import parse_scenario

NS = 1_000_000_000
RATE = 1000  # [Hz]
DURATION = 2.0  # [s]


def z_of(t: float) -> float:
    """Pelvis height: 0.9 m, sags 1.5 cm at t = 1 s, falls below 0.5 m from t = 1.8 s."""
    return 0.9 - 0.015 * np.sin(np.pi * min(t, 1.0)) ** 2 if t < 1.8 else 0.3


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    out = tmp_path_factory.mktemp("run")
    rec = McapRecorder(out / "run.mcap")
    c_clock = rec.add_channel("/clock", "rosgraph_msgs/msg/Clock")
    c_odom = rec.add_channel("/ground_truth/odom", "nav_msgs/msg/Odometry")
    for k in range(int(DURATION * RATE) + 1):
        t_ns = k * NS // RATE
        c = Clock()
        c.clock.sec, c.clock.nanosec = divmod(t_ns, NS)
        rec.set_clock(data := bytes(serialize_message(c)))
        rec.append(c_clock, data)
        if k % 2 == 0:  # ground truth at half rate
            m = Odometry()
            m.header.stamp = c.clock
            m.pose.pose.position.z = z_of(t_ns / NS)
            rec.append(c_odom, bytes(serialize_message(m)))
    rec.close()
    return out


def scenario(extra: str = "", duration: float = DURATION):
    text = f"name: synthetic\nduration: {duration}\n{extra}"
    import yaml

    return parse_scenario(yaml.safe_load(text), "synthetic.yaml", ["sim_bridge"])


def test_pelvis_height_deviation(run_dir: pathlib.Path) -> None:
    run = RunRecording(run_dir / "run.mcap")
    metric = METRICS["pelvis_height_deviation"].fn
    assert metric(run, scenario()) == pytest.approx(0.6)  # 0.9 -> 0.3 m: the fall
    assert metric(run, scenario(), after=1.9) == pytest.approx(0.0)  # z0 taken after the fall
    samples = run.messages("/ground_truth/odom")
    z = np.array([m.pose.pose.position.z for t, m in samples if t < 1.8])
    assert len(samples) == 1001 and np.max(np.abs(z - z[0])) == pytest.approx(0.015, abs=1e-6)


def test_fall_rule_reports_the_time_of_the_fall(run_dir: pathlib.Path) -> None:
    run = RunRecording(run_dir / "run.mcap")
    fell = criteria.evaluate_fall(
        run, scenario("fall: {rule: pelvis_height_below, threshold: 0.5}\n")
    )
    assert fell["value"] is True and fell["t"] == pytest.approx(1.8)
    safe = criteria.evaluate_fall(
        run, scenario("fall: {rule: pelvis_height_below, threshold: 0.2}\n")
    )
    assert safe == {
        "rule": "pelvis_height_below",
        "args": {"threshold": 0.2},
        "value": False,
        "t": None,
    }


def test_topic_rates_in_sim_time(run_dir: pathlib.Path) -> None:
    run = RunRecording(run_dir / "run.mcap")
    assert METRICS["topic_rate"].fn(run, scenario(), topic="/clock") == pytest.approx(1000.0)
    assert METRICS["topic_rate"].fn(run, scenario(), topic="/ground_truth/odom") == pytest.approx(
        500.0
    )
    assert METRICS["topic_rate"].fn(run, scenario(), topic="/imu") == 0.0
    assert METRICS["message_count"].fn(run, scenario(), topic="/clock") == 2001


def test_duration_reached(run_dir: pathlib.Path) -> None:
    run = RunRecording(run_dir / "run.mcap")
    assert METRICS["duration_reached"].fn(run, scenario()) == 1.0
    assert METRICS["duration_reached"].fn(run, scenario(duration=2.5)) == 0.0


def test_missing_topic_fails_the_criterion_with_a_reason(run_dir: pathlib.Path) -> None:
    run = RunRecording(run_dir / "run.mcap")
    s = scenario("criteria: [{metric: com_drift, max: 0.05}]\n")
    (c,) = s.criteria
    result = criteria.evaluate_criterion(run, s, c)
    assert (
        result["passed"] is False
        and result["value"] is None
        and "/estimated_state" in result["error"]
    )
    with pytest.raises(MetricError):
        METRICS["com_drift"].fn(run, s)


def test_summary_json(run_dir: pathlib.Path) -> None:
    s = scenario(
        "fall: {rule: pelvis_height_below, threshold: 0.5}\n"
        "criteria:\n  - {metric: topic_rate, topic: /clock, min: 990}\n"
        "  - {metric: pelvis_height_deviation, max: 0.02}\n  - {metric: duration_reached}\n"
    )
    (run_dir / "run_info.json").write_text(
        json.dumps({"status": "ok", "wall_duration": 4.0, "sim_wall_duration": 4.0})
    )
    summary = write_summary(run_dir, s)
    assert json.loads((run_dir / "summary.json").read_text()) == summary
    assert summary["scenario"] == "synthetic" and summary["sim_duration"] == pytest.approx(2.0)
    assert summary["real_time_factor"] == pytest.approx(0.5)
    assert summary["messages"] == {"/clock": 2001, "/ground_truth/odom": 1001}
    assert summary["fell"]["value"] is True
    assert [c["passed"] for c in summary["criteria"]] == [True, False, True]
    assert summary["criteria"][2]["min"] == 1.0  # boolean metric: implied bound
    assert summary["passed"] is False
    # with the bridge's SIMSTATS (the loop alone, start-up and exit left out): from them
    (run_dir / "run_info.json").write_text(
        json.dumps(
            {
                "status": "ok",
                "wall_duration": 9.0,
                "sim_wall_duration": 8.0,
                "loop_sim_duration": 2.0,
                "loop_wall_duration": 1.6,
            }
        )
    )
    assert write_summary(run_dir, s)["real_time_factor"] == pytest.approx(1.25)


def test_failed_run_status_fails_the_summary(run_dir: pathlib.Path) -> None:
    summary = build_summary(
        scenario("fall: {rule: pelvis_height_below, threshold: 0.1}\n"),
        run_dir,
        {"status": "failed", "error": "node 'x' exited with code 1"},
    )
    assert summary["fell"]["value"] is False and summary["passed"] is False


def test_arg_problems_from_signatures() -> None:
    fn = METRICS["topic_rate"].fn
    assert arg_problems(fn, {"topic": "/imu"}) == []
    assert arg_problems(fn, {}) == ["missing argument 'topic'"]
    assert arg_problems(METRICS["pelvis_height_deviation"].fn, {"after": 1}) == []  # int is a float


def test_a_new_metric_is_one_decorated_function(run_dir: pathlib.Path) -> None:
    @criteria.metric("test_clock_messages_per_second", unit="1/s")
    def clock_per_second(run: RunRecording, scenario, *, scale: float = 1.0) -> float:
        """Clock messages per sim second, times scale."""
        return scale * run.times("/clock").size / scenario.duration

    try:
        s = scenario("criteria: [{metric: test_clock_messages_per_second, scale: 2, min: 2000}]\n")
        result = criteria.evaluate_criterion(RunRecording(run_dir / "run.mcap"), s, s.criteria[0])
        assert result["passed"] and result["value"] == pytest.approx(2001.0)
    finally:
        del METRICS["test_clock_messages_per_second"]


def test_log_count_finds_a_node_sharing_its_process_by_its_logger_name(tmp_path) -> None:
    from types import SimpleNamespace

    from walkman_locomotion.scenario.walking_metrics import log_count

    logs = tmp_path / "logs"
    logs.mkdir()
    (logs / "mpc_planner.log").write_text(
        "[WARN] [footstep_planner]: cmd_vel rejected: cmd_vel.vx = nan\n"
        "[WARN] [mpc_planner]: cmd_vel rejected: cmd_vel.vx = nan\n"
        "[INFO] [footstep_planner]: active plan: 4 steps\n"
    )
    run = SimpleNamespace(path=tmp_path / "run.mcap")
    assert log_count(run, None, node="footstep_planner", pattern="rejected") == 1.0
    assert log_count(run, None, node="mpc_planner", pattern="rejected") == 2.0  # its own file
    with pytest.raises(MetricError, match="nor lines of"):
        log_count(run, None, node="wbc", pattern="rejected")
