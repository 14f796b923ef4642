"""A planner's reference carried forward to the control tick's time.

The reference the wbc tracks at tick t is stamped earlier: one or two ticks in lockstep
(`reference_lag`), up to a `reference_period` more when the planner answers one estimate per
period, the planner's latency in a timed run. It is a point of trajectories that are smooth
between knots (CoM jerk constant, thesis eq. 3.3; quintic swing feet), so a second-order step
from its stamp gives the tick's point: c + ċ dt + c̈ dt²/2, the feet likewise, and the contact
flags switch if the schedule's change falls in between (`contact_change_in`).
"""

from __future__ import annotations

import math

import numpy as np

from walkman_msgs_py.records import FootTarget, LocomotionReferenceRecord, Pose

_STILL = [0.0] * 6


def _rotated(quat_xyzw: list[float], x: float, y: float, z: float) -> np.ndarray:
    """exp((x, y, z)) ⊗ quat: a world-frame rotation vector applied to an xyzw quaternion."""
    angle = math.sqrt(x * x + y * y + z * z)
    qx, qy, qz, qw = quat_xyzw
    if angle < 1e-12:
        return np.array(quat_xyzw)
    s, w = math.sin(angle / 2.0) / angle, math.cos(angle / 2.0)
    x, y, z = x * s, y * s, z * s
    return np.array(
        [
            w * qx + x * qw + y * qz - z * qy,
            w * qy - x * qz + y * qw + z * qx,
            w * qz + x * qy - y * qx + z * qw,
            w * qw - x * qx - y * qy - z * qz,
        ]
    )


def _foot_advanced(foot: FootTarget, dt: float) -> FootTarget:
    """Second order on the pose, first on the velocity (in plain floats: a tick's budget)."""
    v, a = foot.velocity.tolist(), foot.acceleration.tolist()
    if v == _STILL and a == _STILL:  # a foot in contact (or still): nothing moves
        return foot
    half = 0.5 * dt * dt
    step = [vi * dt + ai * half for vi, ai in zip(v, a, strict=True)]  # linear, angular
    p = foot.pose.position.tolist()
    pose = Pose(
        np.array([p[0] + step[0], p[1] + step[1], p[2] + step[2]]),
        _rotated(foot.pose.quat.tolist(), *step[3:]),
    )
    return FootTarget(
        pose, np.array([vi + ai * dt for vi, ai in zip(v, a, strict=True)]), foot.acceleration
    )


def advanced(
    reference: LocomotionReferenceRecord, t: float, horizon: float
) -> LocomotionReferenceRecord:
    """`reference` at time t (at most `horizon` s past its stamp; none before it).

    Second order on the CoM and the feet (accelerations held); the ZMP and pelvis orientation
    held; the contact flags become `next_contact` if t passes `contact_change_in`.
    """
    dt = min(t - reference.t, horizon)
    if dt <= 0.0:
        return reference
    contact, change_in, upcoming = reference.contact, reference.contact_change_in, None
    if dt >= change_in:
        contact, change_in = reference.upcoming_contact, math.inf
    else:
        change_in, upcoming = change_in - dt, reference.next_contact
    v, a = reference.v_com, reference.a_com
    left, right = reference.feet
    return LocomotionReferenceRecord(
        reference.t + dt,
        reference.p_com + (v * dt + a * (0.5 * dt * dt)),
        v + a * dt,
        a,
        reference.p_zmp,
        reference.quat_base,
        (_foot_advanced(left, dt), _foot_advanced(right, dt)),
        contact,
        change_in,
        upcoming,
    )
