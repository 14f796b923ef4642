"""`stance_joint` on a synthetic recording: the stance leg's joint in single support only."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from geometry_msgs.msg import WrenchStamped
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from walkman_locomotion.recording.recorder import McapRecorder
from walkman_locomotion.recording.run_reader import RunRecording
from walkman_locomotion.scenario import criteria
from walkman_locomotion.scenario.criteria import MetricError
from walkman_locomotion.scenario.loader import parse_scenario

NS = 1_000_000_000
RATE = 100  # [Hz]


def phase(t: float) -> tuple[float, float]:
    """(left, right) normal force [N]: double 0-1 s, left stance 1-2 s, right stance 2-3 s."""
    if t < 1.0:
        return 400.0, 400.0
    return (800.0, 0.0) if t < 2.0 else (10.0, 790.0)


def knees(t: float) -> tuple[float, float]:
    """(left, right) knee angle [rad]: the stance knee 0.05 + 0.1 (t mod 1), the other 0.6."""
    left_stance, right_stance = 1.0 <= t < 2.0, t >= 2.0
    s = 0.05 + 0.1 * (t % 1.0)
    return (s if left_stance else 0.6), (s if right_stance else 0.6)


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> RunRecording:
    path = tmp_path_factory.mktemp("stance") / "run.mcap"
    rec = McapRecorder(path)
    js_channel = rec.add_channel("/joint_states", "sensor_msgs/msg/JointState")
    ft_channels = [
        rec.add_channel(t, "geometry_msgs/msg/WrenchStamped") for t in ("/l_foot_ft", "/r_foot_ft")
    ]
    for k in range(3 * RATE):
        t = k / RATE
        js = JointState()
        js.header.stamp.sec, js.header.stamp.nanosec = divmod(k * NS // RATE, NS)
        js.name = ["LKneeSag", "RKneeSag"]
        js.position = [float(a) for a in knees(t)]
        js.velocity = [0.0, 0.0]
        js.effort = [-100.0 * a for a in knees(t)]  # [N m] minus 100 x the angle
        rec.append(js_channel, bytes(serialize_message(js)))
        for channel, fz in zip(ft_channels, phase(t), strict=True):
            w = WrenchStamped()
            w.header.stamp = js.header.stamp
            w.wrench.force.z = fz
            rec.append(channel, bytes(serialize_message(w)))
    rec.close()
    return RunRecording(path)


def value(run: RunRecording, args: str) -> float:
    criterion = f"{{metric: stance_joint, joint: KneeSag, {args}, max: 1000000.0}}"
    text = f"name: s\nduration: 3.0\ncriteria: [{criterion}]\n"
    s = parse_scenario(yaml.safe_load(text), "s.yaml", ["sim_bridge"])
    result = criteria.evaluate_criterion(run, s, s.criteria[0])
    if "error" in result:
        raise MetricError(result["error"])
    return result["value"]


def test_stance_knee_statistics_in_single_support_only(run: RunRecording) -> None:
    stance = 0.05 + 0.1 * (np.arange(RATE) / RATE)  # each stance second: 0.05 -> 0.149
    assert value(run, "stat: median") == pytest.approx(np.median(stance))
    assert value(run, "stat: max") == pytest.approx(stance.max())  # the swing knee's 0.6 is out
    assert value(run, "stat: min, after: 2.5") == pytest.approx(stance[50])  # right stance only
    rms = np.sqrt(np.mean(np.square(100.0 * stance)))
    assert value(run, "quantity: torque, stat: rms") == pytest.approx(rms)


def test_bad_arguments_and_no_single_support_are_errors(run: RunRecording) -> None:
    with pytest.raises(MetricError, match="expected angle or torque"):
        value(run, "stat: mode")
    with pytest.raises(MetricError, match="no single-support sample"):
        value(run, "before: 0.9")
