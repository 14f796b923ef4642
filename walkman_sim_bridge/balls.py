"""Thrown balls: MuJoCo free bodies that hit the robot through contact (not applied forces).

Each ball is a sphere body with a free joint, added to the world after the robot (so the robot's
bodies, joints and qpos / qvel addresses are unchanged). Until its release time it rests on the
floor far from the robot (`PARK_ORIGIN`); in the state of physics step ``round(t / dt)`` its
centre is at `position` with linear velocity `velocity` (no spin), then it flies under gravity
(MuJoCo has no drag with the default zero medium density) until it touches something.

The robot's collision geoms are its sole boxes only; with balls in the world, its visual geoms
(class ``visual``: pelvis, torso load, legs) also collide, with balls only: they get the contact
bit `BALL_BIT` in ``conaffinity`` (contype stays 0), which only the balls' ``contype`` carries.
Visual geoms carry no mass (``inertiafromgeom="false"``), so the robot's dynamics are unchanged
and a world without balls is compiled exactly as before. The controllers see a ball only through
what it does to the robot (encoders, IMU, F/T).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from walkman_locomotion.exceptions import ConfigError

BALL_PREFIX = "thrown_ball_"
"""Name of ball i's body, free joint and geom: BALL_PREFIX + str(i)."""
BALL_BIT = 2
"""Contact bit the balls' contype and the robot's visual geoms' conaffinity share."""
PARK_ORIGIN = (-1000.0, 1000.0)  # [m] (x, y) where balls rest before release, 1 m apart in x


@dataclass(frozen=True)
class Ball:
    """A ball released at `t` from `position` with `velocity`.

    Attributes:
        t: release time [s] (simulation time since reset).
        mass: [kg].  radius: [m].
        position: (3,) centre at release in world [m].
        velocity: (3,) linear velocity at release in world [m/s].
    """

    t: float
    mass: float
    radius: float
    position: tuple[float, float, float]
    velocity: tuple[float, float, float]

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field, the value and what is expected)."""
        if not (math.isfinite(self.t) and self.t >= 0.0):
            raise ConfigError(f"ball.t = {self.t} s, expected >= 0")
        for name in ("mass", "radius"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"ball.{name} = {value}, expected a positive number")
        for name in ("position", "velocity"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise ConfigError(
                    f"ball.{name} = {getattr(self, name)!r}, expected 3 finite numbers"
                )


def ball_from_dict(d: Mapping[str, Any] | Ball) -> Ball:
    """A Ball from its dict form (the record's fields, plus `kind: ball`; records pass through).

    Raises:
        ConfigError: missing/unknown keys or bad values.
    """
    if isinstance(d, Ball):
        return d
    try:
        args = {k: v for k, v in dict(d).items() if k != "kind"}
        for key in ("position", "velocity"):
            if key in args:
                args[key] = tuple(float(v) for v in args[key])
        return Ball(**args)
    except (TypeError, ValueError) as exc:
        raise ConfigError(
            f"ball {d!r}: {exc}; expected keys kind, t, mass, radius, position, velocity"
        ) from exc


def is_ball(name: str | None) -> bool:
    """True for the name of a ball's body, joint or geom."""
    return bool(name) and str(name).startswith(BALL_PREFIX)


def park_position(i: int, radius: float) -> list[float]:
    """Where ball i rests before its release: on the floor, far from the robot [m]."""
    return [PARK_ORIGIN[0] - float(i), PARK_ORIGIN[1], radius]


def add_balls(spec: mujoco.MjSpec, balls: Sequence[Ball], friction: float) -> None:
    """Add one parked free sphere per ball and let the robot's visual geoms collide with them.

    Args:
        spec: the world being built (the robot already in it).
        balls: the balls (nothing is changed when empty).
        friction: sliding friction coefficient of the balls [-].
    """
    if not balls:
        return
    for geom in spec.geoms:
        if geom.contype == 0 and geom.conaffinity == 0:  # the robot's visuals
            geom.conaffinity = BALL_BIT
    for i, ball in enumerate(balls):
        name = f"{BALL_PREFIX}{i}"
        inertia = 0.4 * ball.mass * ball.radius**2  # [kg m^2] solid sphere
        body = spec.worldbody.add_body(
            name=name,
            pos=park_position(i, ball.radius),
            ipos=[0.0, 0.0, 0.0],  # the centre (MjSpec otherwise puts the CoM at `pos`)
            mass=ball.mass,
            inertia=[inertia, inertia, inertia],
            explicitinertial=True,
        )
        body.add_freejoint(name=name)
        body.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[ball.radius, 0.0, 0.0],
            contype=1 | BALL_BIT,
            conaffinity=1,
            condim=3,
            friction=[friction, 0.005, 0.0001],
            rgba=[0.9, 0.2, 0.2, 1.0],
        )


class BallLauncher:
    """The balls of a compiled world and their release steps.

    Attributes:
        releases: per ball (release physics step, qpos address, qvel address, position (3,),
            velocity (3,)), in release order.
    """

    releases: list[tuple[int, int, int, np.ndarray, np.ndarray]]

    def __init__(self, model: mujoco.MjModel, balls: Sequence[Ball], dt: float) -> None:
        """Find ball i's free joint in `model` and quantize its release to physics steps of `dt`."""
        releases = []
        for i, ball in enumerate(balls):
            joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{BALL_PREFIX}{i}")
            if joint < 0:
                raise ConfigError(f"the world has no ball joint {BALL_PREFIX}{i}: use add_balls")
            releases.append(
                (
                    int(round(ball.t / dt)),
                    int(model.jnt_qposadr[joint]),
                    int(model.jnt_dofadr[joint]),
                    np.asarray(ball.position, dtype=float),
                    np.asarray(ball.velocity, dtype=float),
                )
            )
        self.releases = sorted(releases, key=lambda r: r[0])

    def release(self, model: mujoco.MjModel, data: mujoco.MjData, step: int) -> bool:
        """Set the balls released at physics step `step` to their position and velocity.

        Call when `data` holds the state of time `step` dt (after that step's ``mj_step1``); the
        position- and velocity-dependent quantities are recomputed (``mj_step1``) when a ball
        was set. Returns True if one was.
        """
        released = False
        for start, qadr, vadr, position, velocity in self.releases:
            if start == step:
                data.qpos[qadr : qadr + 3] = position
                data.qpos[qadr + 3 : qadr + 7] = (1.0, 0.0, 0.0, 0.0)
                data.qvel[vadr : vadr + 3] = velocity
                data.qvel[vadr + 3 : vadr + 6] = 0.0
                released = True
        if released:
            mujoco.mj_step1(model, data)
        return released

    @property
    def last_step(self) -> int:
        """The last release step (-1 without balls): no release happens after it."""
        return self.releases[-1][0] if self.releases else -1
