"""Contact and actuation metrics measured on the recorded sensors.

CoP in the sole, friction use, torque limits, foot lift and slip, CoM drift and tracking, joint
excursion.

They read what a robot measures (/l_foot_ft, /r_foot_ft, /joint_states) and, for foot slip and the
`source: ground_truth` CoM metrics, the ground-truth pelvis (/ground_truth/odom) with forward
kinematics of the encoders: the true CoM, where /estimated_state holds the controller's own
estimate. Registered on import by `criteria.py`.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from functools import lru_cache
from typing import Any

import numpy as np
import pinocchio as pin

import walkman_description as wd
from walkman_locomotion.recording.run_reader import RunRecording
from walkman_locomotion.scenario.criteria import GROUND_TRUTH, MetricError, _require, metric
from walkman_locomotion.scenario.schema import Scenario

FT_TOPICS = ("/l_foot_ft", "/r_foot_ft")
SIDES = ("left", "right")
SOLES = ("l_sole", "r_sole")
SENSORS = ("l_foot_ft", "r_foot_ft")


def _foot_size(scenario: Scenario) -> tuple[float, float]:
    if not scenario.robot.foot_size:
        return wd.DEFAULT_FOOT_SIZE
    length, width = scenario.robot.foot_size  # a pair from YAML may be a list
    return (length, width)


@lru_cache(maxsize=4)
def _model(variant: str, foot_size: tuple[float, float]) -> pin.Model:
    return wd.load_pinocchio(variant, foot_size)


def _sensor_in_sole(scenario: Scenario, side: int) -> np.ndarray:
    """Position of the F/T sensor origin in its sole frame (same orientation) [m], (3,)."""
    model = _model(scenario.robot.variant, _foot_size(scenario))
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    sole = data.oMf[model.getFrameId(SOLES[side])]
    sensor = data.oMf[model.getFrameId(SENSORS[side])]
    offset: np.ndarray = (sole.inverse() * sensor).translation
    return offset


def _wrenches(run: RunRecording, side: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, force (n, 3), torque (n, 3)) of one foot sensor."""
    msgs = _require(run, FT_TOPICS[side])
    t = np.array([m[0] for m in msgs])
    f = np.array([[m[1].wrench.force.x, m[1].wrench.force.y, m[1].wrench.force.z] for m in msgs])
    tau = np.array(
        [[m[1].wrench.torque.x, m[1].wrench.torque.y, m[1].wrench.torque.z] for m in msgs]
    )
    return t, f, tau


def _outside(xy: np.ndarray, rect: tuple[float, float, float, float]) -> np.ndarray:
    """Distance of each point (n, 2) outside the rectangle (0 inside) [m]."""
    x_min, x_max, y_min, y_max = rect
    dx = np.maximum(np.maximum(x_min - xy[:, 0], xy[:, 0] - x_max), 0.0)
    dy = np.maximum(np.maximum(y_min - xy[:, 1], xy[:, 1] - y_max), 0.0)
    distance: np.ndarray = np.hypot(dx, dy)
    return distance


@metric("cop_outside_sole", unit="m")
def cop_outside_sole(
    run: RunRecording, scenario: Scenario, *, min_force: float = 50.0, after: float = 0.0
) -> float:
    """Max distance of a loaded foot's measured CoP outside its sole rectangle (0: always inside).

    CoP from the ankle F/T wrench moved to the sole: tau_sole = tau + r x f,
    p = (-tau_y, tau_x) / f_z, for samples with f_z > min_force [N] and t >= after [s].
    """
    worst = 0.0
    for side in (0, 1):
        t, f, tau = _wrenches(run, side)
        r = _sensor_in_sole(scenario, side)
        tau_sole = tau + np.cross(r, f)
        loaded = (f[:, 2] > min_force) & (t >= after)
        if not loaded.any():
            continue
        cop = np.column_stack([-tau_sole[loaded, 1], tau_sole[loaded, 0]]) / f[loaded, 2:3]
        worst = max(
            worst, float(_outside(cop, wd.sole_rectangle(SIDES[side], _foot_size(scenario))).max())
        )
    return worst


@metric("friction_ratio", unit="")
def friction_ratio(
    run: RunRecording, scenario: Scenario, *, min_force: float = 50.0, after: float = 0.0
) -> float:
    """Max tangential-to-normal force ratio |f_t| / f_z of a loaded foot (compare with mu)."""
    worst = 0.0
    for side in (0, 1):
        t, f, _ = _wrenches(run, side)
        loaded = (f[:, 2] > min_force) & (t >= after)
        if loaded.any():
            worst = max(worst, float((np.hypot(f[loaded, 0], f[loaded, 1]) / f[loaded, 2]).max()))
    return worst


@metric("min_foot_force", unit="N")
def min_foot_force(run: RunRecording, scenario: Scenario, *, after: float = 0.0) -> float:
    """Smallest normal force of either foot after t [s]: > 0 means no foot ever lifted."""
    lows = []
    for side in (0, 1):
        t, f, _ = _wrenches(run, side)
        sel = t >= after
        if not sel.any():
            raise MetricError(f"no {FT_TOPICS[side]} sample after t = {after} s")
        lows.append(float(f[sel, 2].min()))
    return min(lows)


def _joint_arrays(run: RunRecording) -> tuple[np.ndarray, list[str], np.ndarray, np.ndarray]:
    msgs = _require(run, "/joint_states")
    names = list(msgs[0][1].name)
    t = np.array([m[0] for m in msgs])
    q = np.array([list(m[1].position) for m in msgs])
    tau = np.array([list(m[1].effort) for m in msgs])
    return t, names, q, tau


@metric("torque_limit_ratio", unit="")
def torque_limit_ratio(run: RunRecording, scenario: Scenario) -> float:
    """Max over joints and time of |tau| / torque limit on /joint_states (<= 1: within limits)."""
    _, names, _, tau = _joint_arrays(run)
    limits = wd.joint_limits(scenario.robot.variant)
    effort = dict(zip(limits.names, limits.effort, strict=True))
    if tau.size == 0:
        raise MetricError("/joint_states carries no effort")
    return float(np.max(np.abs(tau) / np.array([effort[n] for n in names])))


@metric("joint_excursion", unit="rad")
def joint_excursion(
    run: RunRecording, scenario: Scenario, *, joints: str, after: float = 0.0
) -> float:
    """Peak |q(t) - q(t0)| over the joints whose names match the regex `joints`.

    t0 is the first sample time >= `after` [s].
    """
    t, names, q, _ = _joint_arrays(run)
    cols = [i for i, n in enumerate(names) if re.fullmatch(joints, n)]
    if not cols:
        raise MetricError(f"no joint matches {joints!r}; joints: {names}")
    sel = q[t >= after][:, cols]
    return float(np.abs(sel - sel[0]).max())


STATS: dict[str, Callable[[np.ndarray], Any]] = {
    "mean": np.mean,
    "median": np.median,
    "max": np.max,
    "min": np.min,
    "rms": lambda x: np.sqrt(np.mean(np.square(x))),
}


@metric("stance_joint", unit="rad or N m")
def stance_joint(
    run: RunRecording,
    scenario: Scenario,
    *,
    joint: str,
    quantity: str = "angle",
    stat: str = "median",
    after: float = 0.0,
    before: float = float("inf"),
    min_force: float = 50.0,
) -> float:
    """`stat` of the stance leg's joint `joint` (side-less: "KneeSag") in single support.

    Single support: the measured normal force above `min_force` [N] on one foot only (F/T);
    the stance leg's joint is then L<joint> or R<joint>. quantity: "angle" (rad, /joint_states
    position) or "torque" (|effort|, N m); stat: mean, median, max, min or rms; over
    [after, before) s.
    """
    if quantity not in ("angle", "torque") or stat not in STATS:
        raise MetricError(
            f"quantity {quantity!r}, stat {stat!r}: expected angle or torque and "
            f"one of {sorted(STATS)}"
        )
    t, names, q, tau = _joint_arrays(run)
    values = q if quantity == "angle" else np.abs(tau)
    loaded = []
    for side in (0, 1):
        t_ft, f, _ = _wrenches(run, side)
        i = np.clip(np.searchsorted(t_ft, t), 0, len(t_ft) - 1)
        loaded.append(f[i, 2] > min_force)
    window = (t >= after) & (t < before)
    samples = []
    for side, prefix in ((0, "L"), (1, "R")):
        if prefix + joint not in names:
            raise MetricError(f"no joint {prefix + joint!r}; joints: {names}")
        stance = window & loaded[side] & ~loaded[1 - side]
        samples.append(values[stance, names.index(prefix + joint)])
    picked = np.concatenate(samples)
    if picked.size == 0:
        raise MetricError(f"no single-support sample in [{after}, {before}) s")
    return float(STATS[stat](picked))


SOURCES = ("estimate", "ground_truth")


def _check_source(name: str, source: str) -> None:
    if source not in SOURCES:
        raise MetricError(f"{name}: source must be one of {SOURCES}, got {source!r}")


def _pose_array(pose: Any) -> np.ndarray:
    """geometry_msgs/Pose -> [x, y, z, qx, qy, qz, qw] (Pinocchio's free-flyer order)."""
    p, o = pose.position, pose.orientation
    return np.array([p.x, p.y, p.z, o.x, o.y, o.z, o.w])


def ground_truth_configurations(
    run: RunRecording, scenario: Scenario
) -> tuple[np.ndarray, np.ndarray]:
    """(t, true Pinocchio configurations (n, nq)) at each /joint_states sample.

    The base pose of /ground_truth/odom (the first sample at or after t, i.e. the same tick) plus
    the encoders.
    """
    gt = _require(run, GROUND_TRUTH)
    t_gt = np.array([m[0] for m in gt])
    t, names, q, _ = _joint_arrays(run)
    order = [names.index(n) for n in wd.joint_names(scenario.robot.variant)]
    idx = np.clip(np.searchsorted(t_gt, t), 0, len(gt) - 1)
    base = np.array([_pose_array(gt[i][1].pose.pose) for i in idx])
    return t, np.hstack([base, q[:, order]])


def ground_truth_com(run: RunRecording, scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """(t, true CoM in world (n, 3)) from ground-truth pelvis + encoders (Pinocchio)."""
    model = _model(scenario.robot.variant, _foot_size(scenario))
    data = model.createData()
    t, Q = ground_truth_configurations(run, scenario)  # noqa: N806
    return t, np.array([pin.centerOfMass(model, data, qk, False) for qk in Q])


def _odom_from_world(run: RunRecording) -> pin.SE3:
    """Odom <- world from the first /estimated_state base pose and the true one of the same tick.

    The frames as the estimator anchored them at its start (its later drift is not removed).
    """
    est = _require(run, "/estimated_state")
    gt = _require(run, GROUND_TRUTH)
    t_gt = np.array([m[0] for m in gt])
    i = int(np.clip(np.searchsorted(t_gt, est[0][0]), 0, len(gt) - 1))
    if abs(t_gt[i] - est[0][0]) > 1e-6:
        raise MetricError(f"no {GROUND_TRUTH} sample at the first /estimated_state ({est[0][0]} s)")
    odom_base = pin.XYZQUATToSE3(_pose_array(est[0][1].base_pose))
    world_base = pin.XYZQUATToSE3(_pose_array(gt[i][1].pose.pose))
    return odom_base * world_base.inverse()


@metric("com_drift", unit="m")
def com_drift(
    run: RunRecording, scenario: Scenario, *, after: float = 0.0, source: str = "estimate"
) -> float:
    """Max horizontal distance of the CoM from its value at t >= after [s].

    source: 'estimate' (/estimated_state, else /wbc/diagnostics: the controller's own estimate) or
    'ground_truth' (ground-truth pelvis + /joint_states through Pinocchio).
    """
    _check_source("com_drift", source)
    if source == "ground_truth":
        t, p = ground_truth_com(run, scenario)
        xy = p[t >= after, :2]
        if xy.size == 0:
            raise MetricError(f"no /joint_states sample after t = {after} s")
        return float(np.max(np.linalg.norm(xy - xy[0], axis=1)))
    for topic in ("/estimated_state", "/wbc/diagnostics"):
        msgs = run.messages(topic)
        if msgs:
            t = np.array([m[0] for m in msgs])
            xy = np.array([[m[1].com_position.x, m[1].com_position.y] for m in msgs])[t >= after]
            if xy.size:
                return float(np.max(np.linalg.norm(xy - xy[0], axis=1)))
    raise MetricError(
        f"com_drift needs /estimated_state or /wbc/diagnostics; recorded: {sorted(run.topics)}"
    )


@metric("com_tracking_rms", unit="m")
def com_tracking_rms(
    run: RunRecording,
    scenario: Scenario,
    *,
    after: float = 0.0,
    axis: str = "xy",
    source: str = "estimate",
) -> float:
    """RMS of the CoM minus the desired CoM on /wbc/diagnostics, over `axis` ('x', 'y', 'xy').

    source: 'estimate' (the estimated CoM on /wbc/diagnostics) or 'ground_truth' (the true CoM,
    ground-truth pelvis + /joint_states, taken into odom by the frames' relation at the
    estimator's first sample: estimator drift since then counts as tracking error).
    """
    _check_source("com_tracking_rms", source)
    msgs = _require(run, "/wbc/diagnostics")
    t = np.array([m[0] for m in msgs])
    desired = np.array([[m[1].com_desired.x, m[1].com_desired.y, m[1].com_desired.z] for m in msgs])
    if source == "ground_truth":
        t_gt, com = ground_truth_com(run, scenario)
        idx = np.clip(np.searchsorted(t_gt, t), 0, len(t_gt) - 1)
        same = np.abs(t_gt[idx] - t) < 1e-6
        if not same.any():
            raise MetricError("no /wbc/diagnostics sample has a /joint_states of the same tick")
        odom = _odom_from_world(run)
        measured = com[idx] @ odom.rotation.T + odom.translation
        t, err = t[same], (measured - desired)[same]
    else:
        err = np.array([[m[1].com_position.x, m[1].com_position.y, 0.0] for m in msgs]) - desired
    err = err[t >= after]
    cols = {"x": [0], "y": [1], "xy": [0, 1]}[axis]
    if err.size == 0:
        raise MetricError(f"no /wbc/diagnostics sample after t = {after} s")
    return float(np.sqrt(np.mean(np.sum(err[:, cols] ** 2, axis=1))))


def sole_positions(run: RunRecording, scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """(t, world sole positions (n, 2, 3)) from the ground-truth pelvis and encoders (FK)."""
    model = _model(scenario.robot.variant, _foot_size(scenario))
    data = model.createData()
    t, Q = ground_truth_configurations(run, scenario)  # noqa: N806
    sole_ids = [model.getFrameId(s) for s in SOLES]
    out = np.zeros((len(t), 2, 3))
    for k in range(len(t)):
        pin.framesForwardKinematics(model, data, Q[k])
        for s, fid in enumerate(sole_ids):
            out[k, s] = data.oMf[fid].translation
    return t, out


@metric("foot_slip", unit="m")
def foot_slip(run: RunRecording, scenario: Scenario, *, min_force: float = 100.0) -> float:
    """Max horizontal travel of a sole while loaded (f_z > min_force [N]) since the load began."""
    t, soles = sole_positions(run, scenario)
    worst = 0.0
    for side in (0, 1):
        t_ft, f, _ = _wrenches(run, side)
        loaded = f[np.clip(np.searchsorted(t_ft, t), 0, len(t_ft) - 1), 2] > min_force
        anchor = None
        for k in range(len(t)):
            if not loaded[k]:
                anchor = None
                continue
            if anchor is None:
                anchor = soles[k, side, :2]
            worst = max(worst, float(np.linalg.norm(soles[k, side, :2] - anchor)))
    return worst


@metric("base_travel", unit="m")
def base_travel(run: RunRecording, scenario: Scenario, *, axis: str = "x") -> float:
    """Ground-truth pelvis displacement [m] from the first to the last sample along `axis`.

    `axis` is 'x' or 'y'.
    """
    msgs = _require(run, GROUND_TRUTH)
    i = {"x": 0, "y": 1}[axis]

    def get(m: Any) -> Any:
        return m.pose.pose.position.x if i == 0 else m.pose.pose.position.y

    return float(get(msgs[-1][1]) - get(msgs[0][1]))
