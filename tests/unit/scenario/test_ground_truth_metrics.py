"""Criteria on ground truth, not on the controller's own estimate: the true CoM (ground-truth pelvis
+ encoders through Pinocchio) for com_drift / com_tracking_rms, and the estimator's pelvis error.

A synthetic recording where the estimator sees nothing: the robot (rigid, standing joints) slides
1 cm/s forward and yaws 0.05 rad/s while /estimated_state stays still and the wbc's desired CoM
follows the estimate. The estimate-based criteria see a perfect stand; the ground-truth ones see
the drift, and the answers are known in closed form.
"""

from __future__ import annotations

import pathlib

import numpy as np
import pinocchio as pin
import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from walkman_msgs.msg import EstimatedState, WbcDiagnostics

import walkman_description as wd
from walkman_locomotion.recording.recorder import McapRecorder
from walkman_locomotion.recording.run_reader import RunRecording
from walkman_locomotion.scenario.criteria import METRICS
from walkman_locomotion.scenario.loader import parse_scenario

VARIANT = "lower_body"
RATE = 100  # [Hz]
DURATION = 2.0  # [s]
SPEED = 0.01  # [m/s] true pelvis slide along world x
YAW_RATE = 0.05  # [rad/s] true pelvis yaw rate
ODOM_IN_WORLD = np.array([0.4, -0.3, 0.05])  # [m] where odom's origin sits in world


def _true_base(t: float) -> tuple[np.ndarray, float]:
    q0, _ = wd.standing_configuration(VARIANT)
    return q0[:3] + [SPEED * t, 0.0, 0.0], YAW_RATE * t


def _yaw_quat(yaw: float) -> tuple[float, float, float, float]:
    return 0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)


def _set_pose(pose, p, yaw: float) -> None:  # noqa: ANN001
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in p)
    o = pose.orientation
    o.x, o.y, o.z, o.w = _yaw_quat(yaw)


def _com_offset() -> np.ndarray:
    """CoM minus pelvis position at the standing configuration, pelvis axes = world axes."""
    model = wd.load_pinocchio(VARIANT)
    q0, _ = wd.standing_configuration(VARIANT)
    return pin.centerOfMass(model, model.createData(), q0) - q0[:3]


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> RunRecording:
    out: pathlib.Path = tmp_path_factory.mktemp("gt_run")
    rec = McapRecorder(out / "run.mcap")
    channels = {
        "/joint_states": rec.add_channel("/joint_states", "sensor_msgs/msg/JointState"),
        "/ground_truth/odom": rec.add_channel("/ground_truth/odom", "nav_msgs/msg/Odometry"),
        "/estimated_state": rec.add_channel("/estimated_state", "walkman_msgs/msg/EstimatedState"),
        "/wbc/diagnostics": rec.add_channel("/wbc/diagnostics", "walkman_msgs/msg/WbcDiagnostics"),
    }
    q0, _ = wd.standing_configuration(VARIANT)
    names = wd.joint_names(VARIANT)
    com_estimate = q0[:3] + _com_offset() - ODOM_IN_WORLD  # it believes nothing moves
    for k in range(int(DURATION * RATE) + 1):
        t = k / RATE
        stamp = divmod(k * 1_000_000_000 // RATE, 1_000_000_000)
        js = JointState()
        js.name = list(reversed(names))  # the metric must reorder by name
        js.position = [float(v) for v in reversed(q0[7:])]
        gt = Odometry()
        _set_pose(gt.pose.pose, *_true_base(t))
        est = EstimatedState()
        _set_pose(est.base_pose, q0[:3] - ODOM_IN_WORLD, 0.0)
        c = est.com_position
        c.x, c.y, c.z = (float(v) for v in com_estimate)
        diag = WbcDiagnostics()
        diag.com_position = est.com_position
        diag.com_desired = est.com_position
        for topic, m in (
            ("/joint_states", js),
            ("/ground_truth/odom", gt),
            ("/estimated_state", est),
            ("/wbc/diagnostics", diag),
        ):
            m.header.stamp.sec, m.header.stamp.nanosec = stamp
            rec.append(channels[topic], bytes(serialize_message(m)))
    rec.close()
    return RunRecording(out / "run.mcap")


def _scenario():
    return parse_scenario(
        {"name": "synthetic", "duration": DURATION, "robot": {"variant": VARIANT}},
        "synthetic.yaml",
        ["sim_bridge"],
    )


def _true_com_xy(t: np.ndarray) -> np.ndarray:
    r = _com_offset()
    yaw = YAW_RATE * t
    x = SPEED * t + np.cos(yaw) * r[0] - np.sin(yaw) * r[1]
    y = np.sin(yaw) * r[0] + np.cos(yaw) * r[1]
    return np.column_stack([x, y])


def test_com_drift_on_ground_truth_sees_what_the_estimate_misses(run: RunRecording) -> None:
    fn, s = METRICS["com_drift"].fn, _scenario()
    assert fn(run, s, after=0.5) == 0.0
    t = np.arange(50, 201) / RATE
    xy = _true_com_xy(t)
    expected = np.linalg.norm(xy - xy[0], axis=1).max()
    assert expected > 0.01
    assert fn(run, s, after=0.5, source="ground_truth") == pytest.approx(expected, rel=1e-6)


def test_com_tracking_rms_on_ground_truth_counts_the_estimator_drift(run: RunRecording) -> None:
    """The desired CoM follows the estimate (RMS 0 on the estimate). On ground truth the error is
    the true CoM's motion since the estimator's start, whatever odom's offset from world."""
    fn, s = METRICS["com_tracking_rms"].fn, _scenario()
    assert fn(run, s, after=1.0) == 0.0
    t = np.arange(100, 201) / RATE
    err = _true_com_xy(t) - _true_com_xy(np.zeros(1))
    for axis, cols in (("x", [0]), ("y", [1]), ("xy", [0, 1])):
        expected = np.sqrt(np.mean(np.sum(err[:, cols] ** 2, axis=1)))
        value = fn(run, s, after=1.0, axis=axis, source="ground_truth")
        assert value == pytest.approx(expected, rel=1e-6)
    assert fn(run, s, after=1.0, source="ground_truth") > 0.01


def test_base_estimate_error_is_the_estimators_drift(run: RunRecording) -> None:
    """Displacements since the start: the estimate's is 0, the truth's 2 cm and 0.1 rad."""
    s = _scenario()
    assert METRICS["base_estimate_error"].fn(run, s) == pytest.approx(SPEED * DURATION)
    assert METRICS["base_estimate_error"].fn(run, s, after=1.5) == pytest.approx(SPEED * 0.5)
    yaw = METRICS["base_yaw_estimate_error"].fn(run, s)
    assert yaw == pytest.approx(YAW_RATE * DURATION)


def test_unknown_source_is_an_error(run: RunRecording) -> None:
    from walkman_locomotion.scenario.criteria import MetricError

    with pytest.raises(MetricError, match="source"):
        METRICS["com_drift"].fn(run, _scenario(), source="truth")
