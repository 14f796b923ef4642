"""External pushes: a force and torque on a body for a time window (MuJoCo ``xfrc_applied``).

The wrench is expressed in `world` and applied at the body's centre of mass (MuJoCo's
convention for ``xfrc_applied``). Times are simulation seconds since `reset`; the window is
quantized to physics steps: steps k with ``start <= k dt < start + duration`` carry the wrench,
so the impulse is exactly ``force * round(duration / dt) * dt``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from walkman_description.params import PELVIS
from walkman_locomotion.exceptions import ConfigError
from walkman_msgs_py import frames
from walkman_sim_bridge.balls import is_ball


@dataclass(frozen=True)
class Disturbance:
    """A push (thesis ch. 3: 200 N x 0.1 s on the waist).

    Attributes:
        t: start time [s] (simulation time since reset).
        duration: [s].
        body: MJCF body name, or an alias: `base_link` or WALK-MAN's `Waist` (the floating base),
            or a site name (`l_sole`, `imu_link`...) meaning the body carrying it.
        force: [N] in world, (3,).
        torque: [N m] in world, (3,).
    """

    t: float
    duration: float
    body: str = frames.BASE
    force: tuple[float, float, float] = (0.0, 0.0, 0.0)
    torque: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field, the value and what is expected)."""
        if not (math.isfinite(self.t) and self.t >= 0.0):
            raise ConfigError(f"disturbance.t = {self.t} s, expected >= 0")
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            raise ConfigError(f"disturbance.duration = {self.duration} s, expected > 0")
        for name in ("force", "torque"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise ConfigError(
                    f"disturbance.{name} = {getattr(self, name)!r}, expected 3 finite numbers"
                )
        if not self.body:
            raise ConfigError("disturbance.body is empty, expected a body name or base_link")


def disturbance_from_dict(d: Mapping[str, Any] | Disturbance) -> Disturbance:
    """Build a Disturbance from its dict form (the record's fields, optional `kind: push`).

    Records pass through.

    Raises:
        ConfigError: missing/unknown keys or bad values.
    """
    if isinstance(d, Disturbance):
        return d
    try:
        args = dict(d)
        if args.pop("kind", "push") != "push":
            raise ValueError(f"kind {d['kind']!r} is not a push (balls: walkman_sim_bridge.balls)")
        for key in ("force", "torque"):
            if key in args:
                args[key] = tuple(float(v) for v in args[key])
        for key in ("t", "duration"):
            if key in args:
                args[key] = float(args[key])
        return Disturbance(**args)
    except (TypeError, ValueError) as exc:
        raise ConfigError(
            f"disturbance {d!r}: {exc}; expected keys t, duration, body, force, torque"
        ) from exc


def resolve_body(model: mujoco.MjModel, name: str) -> int:
    """Body id of a body name or alias (`base_link`/`Waist` = the floating base, a site = its body).

    Raises:
        ConfigError: no such body, site or alias; the message lists the bodies.
    """
    body: int = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if body >= 0:
        return body
    if name in (frames.BASE, PELVIS):
        for j in range(model.njnt):
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE and not is_ball(model.joint(j).name):
                return int(model.jnt_bodyid[j])
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)
    if site >= 0:
        return int(model.site_bodyid[site])
    bodies = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(1, model.nbody)]
    raise ConfigError(
        f"disturbance body {name!r} unknown; expected base_link, a site or one of {bodies}"
    )


class DisturbanceSchedule:
    """The disturbances of a run, compiled to physics-step windows.

    Attributes:
        windows: (start step, end step exclusive, body id, wrench (6,) force then torque).
    """

    windows: list[tuple[int, int, int, np.ndarray]]

    def __init__(
        self, model: mujoco.MjModel, disturbances: Sequence[Disturbance], dt: float
    ) -> None:
        """Quantize each disturbance to physics steps of `dt` [s] and resolve its body."""
        windows = []
        for dist in disturbances:
            start = int(round(dist.t / dt))
            end = start + max(1, int(round(dist.duration / dt)))
            windows.append(
                (
                    start,
                    end,
                    resolve_body(model, dist.body),
                    np.concatenate([np.asarray(dist.force, float), np.asarray(dist.torque, float)]),
                )
            )
        self.windows = windows

    def active(self, step: int) -> bool:
        """True if any window covers physics step `step` (xfrc_applied must be rewritten)."""
        return any(start <= step < end for start, end, _, _ in self.windows)

    def apply(self, xfrc_applied: np.ndarray, step: int) -> None:
        """Write the sum of the wrenches active at `step` into MjData.xfrc_applied (nbody, 6)."""
        xfrc_applied[:] = 0.0
        for start, end, body, wrench in self.windows:
            if start <= step < end:
                xfrc_applied[body] += wrench
