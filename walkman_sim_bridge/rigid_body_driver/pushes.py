"""Disturbances in the rigid-body driver: a wrench at the CoM of the named body's Pinocchio joint.

Push windows are quantized to physics steps like `perturbations.DisturbanceSchedule`'s.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

import walkman_description.params
from walkman_locomotion.exceptions import ConfigError
from walkman_msgs_py import frames
from walkman_sim_bridge.perturbations import Disturbance
from walkman_sim_bridge.rigid_body_driver.contact import LWA

PushWindow = tuple[int, int, int, np.ndarray, np.ndarray]
"""(start step, end step (excl.), joint id, CoM lever (3,) in the joint frame, wrench (6,))."""


def _skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def push_window(model: pin.Model, dist: Disturbance, dt: float) -> PushWindow:
    """The push window of disturbance `dist` at physics step `dt` [s].

    Raises:
        ConfigError: the disturbance's body is not a frame of `model`.
    """
    name = frames.BASE if dist.body == walkman_description.params.PELVIS else dist.body
    if not model.existFrame(name):
        raise ConfigError(
            f"disturbance body {dist.body!r} unknown; frames: {[f.name for f in model.frames]}"
        )
    joint = int(model.frames[model.getFrameId(name)].parentJoint)
    start = int(round(dist.t / dt))
    end = start + max(1, int(round(dist.duration / dt)))
    wrench = np.concatenate([np.asarray(dist.force, float), np.asarray(dist.torque, float)])
    return start, end, joint, np.array(model.inertias[joint].lever), wrench


def add_push_forces(
    F: np.ndarray, windows: list[PushWindow], physics_step: int, model: pin.Model, data: Any
) -> None:
    """Add to the generalized forces F (nv,) the pushes active at `physics_step`, in place.

    Each wrench (force, torque in world) acts at the CoM of its joint's body: J^T of the point
    Jacobian there, with `data`'s joint placements and Jacobians at the current configuration.
    """
    for start, end, joint, lever, wrench in windows:
        if start <= physics_step < end:
            Jj = pin.getJointJacobian(model, data, joint, LWA)
            r = data.oMi[joint].rotation @ lever
            F += (Jj[:3] - _skew(r) @ Jj[3:]).T @ wrench[:3] + Jj[3:].T @ wrench[3:]
