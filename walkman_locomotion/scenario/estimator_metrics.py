"""The estimator against ground truth: /estimated_state (odom) vs /ground_truth/odom (world).

odom is where the estimator put it at its start (soles' mean at the origin, the IMU's yaw); world
is the simulator's. Both are compared as displacements since their first common tick, the
estimate's taken into world axes by the frames' relation at that tick, so what remains is the
estimator's drift: leg odometry through contact switches, slip, pushes. Registered on import by
`criteria.py`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from walkman_locomotion.recording.run_reader import RunRecording
from walkman_locomotion.scenario.criteria import GROUND_TRUTH, MetricError, _require, metric
from walkman_locomotion.scenario.schema import Scenario

ESTIMATE = "/estimated_state"


def _poses(
    msgs: list[tuple[float, Any]], get: Callable[[Any], Any]
) -> tuple[np.ndarray, np.ndarray]:
    """(t (n,), [x y z qx qy qz qw] (n, 7)) of the poses `get(msg)`."""
    t = np.array([m[0] for m in msgs])
    out = np.empty((len(msgs), 7))
    for k, (_, m) in enumerate(msgs):
        p, o = get(m).position, get(m).orientation
        out[k] = (p.x, p.y, p.z, o.x, o.y, o.z, o.w)
    return t, out


def _yaw(xyzw: np.ndarray) -> np.ndarray:
    x, y, z, w = xyzw.T
    yaw: np.ndarray = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return yaw


def estimate_errors(
    run: RunRecording, after: float = 0.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, pelvis position error (n, 3) [m], yaw error (n,) [rad]) of the estimate.

    At the ticks that have both, from the first common tick at or after `after`: the estimated
    displacement (in world axes) minus the true one.
    """
    t_e, est = _poses(_require(run, ESTIMATE), lambda m: m.base_pose)
    t_g, gt = _poses(_require(run, GROUND_TRUTH), lambda m: m.pose.pose)
    idx = np.clip(np.searchsorted(t_g, t_e), 0, len(t_g) - 1)
    same = (np.abs(t_g[idx] - t_e) < 1e-6) & (t_e >= after)
    if not same.any():
        raise MetricError(f"no {ESTIMATE} sample after {after} s has a {GROUND_TRUTH} of its tick")
    t, est, gt = t_e[same], est[same], gt[idx[same]]
    world_from_odom = pin.XYZQUATToSE3(gt[0]).rotation @ pin.XYZQUATToSE3(est[0]).rotation.T
    d_est = (est[:, :3] - est[0, :3]) @ world_from_odom.T
    d_gt = gt[:, :3] - gt[0, :3]
    dyaw = (_yaw(est[:, 3:]) - _yaw(est[0, 3:])) - (_yaw(gt[:, 3:]) - _yaw(gt[0, 3:]))
    return t, d_est - d_gt, (dyaw + math.pi) % (2.0 * math.pi) - math.pi


@metric("base_estimate_error", unit="m")
def base_estimate_error(
    run: RunRecording, scenario: Scenario, *, after: float = 0.0, horizontal: bool = False
) -> float:
    """Max distance between the estimated and the true pelvis displacement [m].

    Since the first tick at or after `after` [s] (/estimated_state vs /ground_truth/odom);
    horizontal: x, y only.
    """
    _, err, _ = estimate_errors(run, after)
    return float(np.max(np.linalg.norm(err[:, :2] if horizontal else err, axis=1)))


@metric("base_yaw_estimate_error", unit="rad")
def base_yaw_estimate_error(run: RunRecording, scenario: Scenario, *, after: float = 0.0) -> float:
    """Max |estimated - true pelvis yaw change| since the first tick at or after `after` [s]."""
    _, _, err = estimate_errors(run, after)
    return float(np.max(np.abs(err)))
