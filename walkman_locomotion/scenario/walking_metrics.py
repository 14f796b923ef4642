"""Walking metrics: distance, heading, stopping, touch-downs, ZMP support margin, spin, log lines.

Registered on import by `criteria.py`.

Ground truth (/ground_truth/odom, simulation only) judges where the robot went; the footstep
planner's /footstep_status judges the touch-downs against their commands (both in odom); the
whole-body controller's /wbc/diagnostics gives the measured ZMP. Displacements are expressed in
the pelvis heading frame at the start time `after`, so "x" is the robot's forward at that instant.
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np
import pinocchio as pin

import walkman_description as wd
from walkman_locomotion.planning.support_polygon import convex_hull, foot_vertices, halfplanes
from walkman_locomotion.recording.run_reader import RunRecording
from walkman_locomotion.scenario.contact_metrics import FT_TOPICS, SIDES, SOLES, _foot_size, _model
from walkman_locomotion.scenario.criteria import GROUND_TRUTH, MetricError, _require, metric
from walkman_locomotion.scenario.schema import Scenario
from walkman_msgs_py.time import stamp_to_nanoseconds

STATUS_CODES = {"started": 0, "completed": 1, "rejected": 2}  # walkman_msgs/FootstepStatus


def _yaw(q: Any) -> float:
    """Heading of a geometry_msgs/Quaternion (xyzw) [rad]."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z)


def _pelvis(run: RunRecording, after: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ground-truth pelvis from t >= after: (t (n,), xyz (n, 3), unwrapped yaw (n,))."""
    msgs = [(t, m) for t, m in _require(run, GROUND_TRUTH) if t >= after]
    if not msgs:
        raise MetricError(f"no {GROUND_TRUTH} sample after t = {after} s")
    t = np.array([m[0] for m in msgs])
    p = [m[1].pose.pose.position for m in msgs]
    xyz = np.array([[q.x, q.y, q.z] for q in p])
    yaw = np.unwrap([_yaw(m[1].pose.pose.orientation) for m in msgs])
    return t, xyz, yaw


def _displacement(run: RunRecording, after: float) -> np.ndarray:
    """Final minus start pelvis position in the start heading frame [m], (2,)."""
    _, xyz, yaw = _pelvis(run, after)
    c, s = math.cos(yaw[0]), math.sin(yaw[0])
    d = xyz[-1, :2] - xyz[0, :2]
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


@metric("pelvis_displacement", unit="m")
def pelvis_displacement(
    run: RunRecording, scenario: Scenario, *, axis: str = "x", after: float = 0.0
) -> float:
    """Ground-truth pelvis displacement from t = after to the end, in the start heading frame.

    axis: 'x' (forward), 'y' (left), 'norm' (horizontal distance) or 'z' (up: a climbed step).
    """
    if axis not in ("x", "y", "norm", "z"):
        raise MetricError(f"pelvis_displacement axis {axis!r}: expected 'x', 'y', 'norm' or 'z'")
    if axis == "z":
        _, xyz, _ = _pelvis(run, after)
        return float(xyz[-1, 2] - xyz[0, 2])
    d = _displacement(run, after)
    return float(np.linalg.norm(d)) if axis == "norm" else float(d["xy".index(axis)])


@metric("final_position_error", unit="m")
def final_position_error(
    run: RunRecording, scenario: Scenario, *, x: float, y: float, after: float = 0.0
) -> float:
    """Distance of the final pelvis displacement (start heading frame) from (x, y) [m]."""
    return float(np.linalg.norm(_displacement(run, after) - np.array([x, y])))


@metric("yaw_change", unit="rad")
def yaw_change(run: RunRecording, scenario: Scenario, *, after: float = 0.0) -> float:
    """Ground-truth pelvis yaw at the end minus at t = after (unwrapped, left turn > 0) [rad]."""
    _, _, yaw = _pelvis(run, after)
    return float(yaw[-1] - yaw[0])


@metric("final_speed", unit="m/s")
def final_speed(run: RunRecording, scenario: Scenario, *, window: float = 0.5) -> float:
    """Max horizontal ground-truth pelvis speed over the last `window` s (standing: near 0)."""
    msgs = _require(run, GROUND_TRUTH)
    t_end = msgs[-1][0]
    v = [
        math.hypot(m.twist.twist.linear.x, m.twist.twist.linear.y)
        for t, m in msgs
        if t >= t_end - window
    ]
    return float(max(v))


def _statuses(run: RunRecording, status: str) -> list[Any]:
    if status not in STATUS_CODES:
        raise MetricError(f"footstep status {status!r}: expected one of {sorted(STATUS_CODES)}")
    return [m for _, m in run.messages("/footstep_status") if m.status == STATUS_CODES[status]]


@metric("footstep_count", unit="")
def footstep_count(run: RunRecording, scenario: Scenario, *, status: str = "completed") -> float:
    """Number of /footstep_status events of `status` ('started', 'completed', 'rejected')."""
    return float(len(_statuses(run, status)))


def _completed(run: RunRecording) -> list[Any]:
    done = _statuses(run, "completed")
    if not done:
        raise MetricError("no COMPLETED event on /footstep_status")
    return done


@metric("touchdown_position_error", unit="m")
def touchdown_position_error(run: RunRecording, scenario: Scenario) -> float:
    """Worst horizontal distance of a touch-down from its command (/footstep_status COMPLETED)."""
    return float(
        max(
            math.hypot(
                m.measured_pose.position.x - m.commanded_pose.position.x,
                m.measured_pose.position.y - m.commanded_pose.position.y,
            )
            for m in _completed(run)
        )
    )


@metric("touchdown_yaw_error", unit="rad")
def touchdown_yaw_error(run: RunRecording, scenario: Scenario) -> float:
    """Worst |heading| difference of a touch-down from its command (/footstep_status COMPLETED)."""
    return float(
        max(
            abs(
                math.remainder(
                    _yaw(m.measured_pose.orientation) - _yaw(m.commanded_pose.orientation),
                    2 * math.pi,
                )
            )
            for m in _completed(run)
        )
    )


def _by_stamp(run: RunRecording, topic: str) -> dict[int, Any]:
    return {stamp_to_nanoseconds(m.header.stamp): m for _, m in _require(run, topic)}


@metric("zmp_support_margin", unit="m")
def zmp_support_margin(
    run: RunRecording,
    scenario: Scenario,
    *,
    min_force: float = 1.0,
    after: float = 0.0,
    stride: int = 5,
) -> float:
    """Min distance of the measured ZMP inside the support polygon (< 0: outside) [m].

    ZMP: /wbc/diagnostics zmp_measured (odom; ticks with status OK, where the controller computed
    it). Polygon: convex hull of the sole rectangles of the feet loaded above `min_force` [N]
    (ankle F/T: every foot the ZMP depends on), at the /estimated_state sole poses of the same
    stamp. Every `stride`-th diagnostics sample from t >= after [s].
    """
    size = _foot_size(scenario)
    rects = [wd.sole_rectangle(s, size) for s in SIDES]
    estimates = _by_stamp(run, "/estimated_state")
    forces = [
        {k: m.wrench.force.z for k, m in _by_stamp(run, topic).items()} for topic in FT_TOPICS
    ]
    worst = math.inf
    for t, d in _require(run, "/wbc/diagnostics")[:: max(1, stride)]:
        key = stamp_to_nanoseconds(d.header.stamp)
        est = estimates.get(key)
        if t < after or est is None or d.status != 0:
            continue
        soles = (est.left_sole_pose, est.right_sole_pose)
        points = [
            foot_vertices(np.array([p.position.x, p.position.y]), _yaw(p.orientation), rects[i])
            for i, p in enumerate(soles)
            if forces[i].get(key, 0.0) > min_force
        ]
        if not points:
            continue
        G, h = halfplanes(convex_hull(np.vstack(points)))
        finite = np.isfinite(h)
        zmp = np.array([d.zmp_measured.x, d.zmp_measured.y])
        worst = min(worst, float(np.min(h[finite] - G[finite] @ zmp)))
    if not math.isfinite(worst):
        raise MetricError(f"no loaded foot on /wbc/diagnostics stamps after t = {after} s")
    return worst


@metric("foot_spin", unit="rad")
def foot_spin(
    run: RunRecording, scenario: Scenario, *, min_force: float = 100.0, stride: int = 5
) -> float:
    """Max yaw rotation of a sole while loaded (f_z > min_force [N]) since the load began [rad].

    Sole yaw in `world` from the ground-truth pelvis and the encoders (forward kinematics), every
    `stride`-th /joint_states sample: a foot that spins on the floor while turning shows here
    (`foot_slip` measures the translation).
    """
    model = _model(scenario.robot.variant, _foot_size(scenario))
    data = model.createData()
    gt = _by_stamp(run, GROUND_TRUTH)
    ft = [_by_stamp(run, topic) for topic in FT_TOPICS]
    joints = _require(run, "/joint_states")
    names = list(joints[0][1].name)
    order = [names.index(n) for n in wd.joint_names(scenario.robot.variant)]
    ids = [model.getFrameId(s) for s in SOLES]
    anchor: list[float | None] = [None, None]
    worst = 0.0
    for _, js in joints[:: max(1, stride)]:
        key = stamp_to_nanoseconds(js.header.stamp)
        base = gt.get(key)
        if base is None:
            continue
        p, o = base.pose.pose.position, base.pose.pose.orientation
        q = np.r_[p.x, p.y, p.z, o.x, o.y, o.z, o.w, np.asarray(js.position)[order]]
        pin.framesForwardKinematics(model, data, q)
        for side in (0, 1):
            wrench = ft[side].get(key)
            if wrench is None or wrench.wrench.force.z <= min_force:
                anchor[side] = None
                continue
            R = data.oMf[ids[side]].rotation
            yaw = math.atan2(R[1, 0], R[0, 0])
            start = anchor[side]
            if start is None:
                start = anchor[side] = yaw
            worst = max(worst, abs(math.remainder(yaw - start, 2 * math.pi)))
    return worst


@metric("log_count", unit="")
def log_count(run: RunRecording, scenario: Scenario, *, node: str, pattern: str) -> float:
    """Number of lines of the run's logs/<node>.log matching the regular expression `pattern`.

    A node sharing its process (registry.SHARED_PROCESSES) has no log of its own: its lines are
    those of the logs with its logger's name, `[<node>]`.
    """
    logs = run.path.parent / "logs"
    path = logs / f"{node}.log"
    if path.is_file():
        lines = path.read_text(errors="replace").splitlines()
    else:
        lines = [
            line
            for p in sorted(logs.glob("*.log"))
            for line in p.read_text(errors="replace").splitlines()
            if f"[{node}]" in line
        ]
        if not lines:
            raise MetricError(f"no log file {path}, nor lines of [{node}] in {logs}")
    regex = re.compile(pattern)
    return float(sum(1 for line in lines if regex.search(line)))


__all__ = [
    "final_position_error",
    "final_speed",
    "foot_spin",
    "footstep_count",
    "log_count",
    "pelvis_displacement",
    "touchdown_position_error",
    "touchdown_yaw_error",
    "yaw_change",
    "zmp_support_margin",
]
