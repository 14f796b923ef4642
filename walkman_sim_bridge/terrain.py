"""The simulated world around the robot: a floor plane plus static boxes (steps) and slopes.

Terrain elements are frozen records; `terrain_from_dict` reads the scenario/JSON form
(``{"type": "box", "size": [...], "position": [...], "yaw": 0.0}``). `add_terrain` adds them to a
`mujoco.MjSpec` as static geoms of the world body. Terrain geoms get contact priority 1, so the
configured friction is the one used against the robot's geoms (MuJoCo otherwise takes the max).

World frame: REP-103 (x forward, y left, z up); the floor is the plane z = 0.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from walkman_locomotion.exceptions import ConfigError

FLOOR_NAME = "floor"
TERRAIN_PRIORITY = 1  # > the robot's default 0: the terrain's friction wins in a contact pair


@dataclass(frozen=True)
class Flat:
    """The floor plane z = 0 (always present; listing it is allowed and changes nothing)."""


@dataclass(frozen=True)
class Box:
    """A static box: a step, a stair tread, a platform.

    Attributes:
        size: full extents (x, y, z) in the box frame [m].
        position: box centre in world [m], (3,).
        yaw: rotation about world z [rad].
    """

    size: tuple[float, float, float]
    position: tuple[float, float, float]
    yaw: float = 0.0

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field, the value and what is expected)."""
        _check_vector("box.size", self.size, 3, positive=True)
        _check_vector("box.position", self.position, 3)
        _check_vector("box.yaw", (self.yaw,), 1)


@dataclass(frozen=True)
class Slope:
    """A static inclined plate rising along its heading.

    Its top face starts on the floor along the bottom edge (centre `start`) and rises with
    `angle` over the horizontal run `length`, ending at height ``length * tan(angle)``; the plate
    extends below the floor, so no edge sticks out at the bottom. Compose slopes and boxes for
    up-and-down profiles (a down slope is an up slope with yaw + pi).

    Attributes:
        angle: inclination [rad], in (0, pi/3].
        start: bottom edge centre (x, y) in world [m].
        length: horizontal run along the heading [m].
        width: extent across the heading [m].
        yaw: heading of the rise about world z [rad] (0: rises towards +x).
        thickness: plate thickness [m].
    """

    angle: float
    start: tuple[float, float]
    length: float
    width: float
    yaw: float = 0.0
    thickness: float = 0.1

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field, the value and what is expected)."""
        if not (math.isfinite(self.angle) and 0.0 < self.angle <= math.pi / 3):
            raise ConfigError(f"slope.angle = {self.angle} rad, expected in (0, pi/3]")
        _check_vector("slope.start", self.start, 2)
        _check_vector(
            "slope.length/width/thickness",
            (self.length, self.width, self.thickness),
            3,
            positive=True,
        )
        _check_vector("slope.yaw", (self.yaw,), 1)


TerrainElement = Flat | Box | Slope


def _check_vector(name: str, values: Sequence[float], n: int, positive: bool = False) -> None:
    a = np.asarray(values, dtype=float)
    if a.shape != (n,) or not np.all(np.isfinite(a)) or (positive and np.any(a <= 0.0)):
        kind = "positive finite" if positive else "finite"
        raise ConfigError(f"{name} = {values!r}, expected {n} {kind} numbers")


def terrain_from_dict(d: Mapping[str, Any] | TerrainElement) -> TerrainElement:
    """Build a terrain record from its dict form (records pass through).

    Accepted: ``{"type": "flat"}``; ``{"type": "box" | "step", "size": (3,), "position": (3,) or
    (2,), "yaw": 0}`` (a (2,) position puts the box on the floor: z = size_z / 2);
    ``{"type": "slope", "angle", "start": (2,), "length", "width", "yaw": 0, "thickness": 0.1}``.

    Raises:
        ConfigError: unknown type, missing or extra keys, bad values.
    """
    if isinstance(d, (Flat, Box, Slope)):
        return d
    if not isinstance(d, Mapping) or "type" not in d:
        raise ConfigError(
            f"terrain element {d!r}: expected a mapping with a 'type' (flat, box, slope)"
        )
    kind = d["type"]
    args = {k: v for k, v in d.items() if k != "type"}
    try:
        if kind == "flat" and not args:
            return Flat()
        if kind in ("box", "step"):
            size = tuple(float(v) for v in args.pop("size"))
            position = [float(v) for v in args.pop("position")]
            if len(position) == 2 and len(size) == 3:
                position.append(0.5 * size[2])
            return Box(size, tuple(position), float(args.pop("yaw", 0.0)), **args)  # type: ignore[arg-type]
        if kind == "slope":
            start = tuple(float(v) for v in args.pop("start"))
            return Slope(start=start, **{k: float(v) for k, v in args.items()})  # type: ignore[arg-type]
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"terrain element {dict(d)!r}: {exc!r}") from exc
    raise ConfigError(f"terrain element {dict(d)!r}: type must be 'flat', 'box'/'step' or 'slope'")


def _quat_wxyz(yaw: float, pitch: float = 0.0) -> np.ndarray:
    """MuJoCo quaternion of R = Rz(yaw) Ry(pitch)."""
    qz = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    qy = np.array([math.cos(pitch / 2), 0.0, math.sin(pitch / 2), 0.0])
    out = np.zeros(4)
    mujoco.mju_mulQuat(out, qz, qy)
    return out


def slope_box(s: Slope) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The box geom of a slope: (half sizes (3,), centre in world (3,), quaternion wxyz (4,))."""
    c, sn = math.cos(s.angle), math.sin(s.angle)
    half = np.array([0.5 * s.length / c, 0.5 * s.width, 0.5 * s.thickness])
    # Slope frame: x along the rise (horizontal), z up. Top-face centre, then down its normal.
    top_centre = np.array([0.5 * s.length, 0.0, 0.5 * s.length * sn / c])
    normal = np.array([-sn, 0.0, c])
    local = top_centre - half[2] * normal
    cy, sy = math.cos(s.yaw), math.sin(s.yaw)
    world = np.array(
        [
            s.start[0] + cy * local[0] - sy * local[1],
            s.start[1] + sy * local[0] + cy * local[1],
            local[2],
        ]
    )
    # Ry(-angle) tilts the box's +x upwards.
    return half, world, _quat_wxyz(s.yaw, -s.angle)


def add_terrain(spec: mujoco.MjSpec, terrain: Sequence[TerrainElement], friction: float) -> None:
    """Add the floor plane and the terrain elements to `spec` as static world geoms.

    Args:
        spec: the world being built (the robot already in it).
        terrain: terrain records (see `terrain_from_dict`).
        friction: sliding friction coefficient of every terrain geom [-].
    """
    fr = [friction, 0.005, 0.0001]
    spec.worldbody.add_geom(
        name=FLOOR_NAME,
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0.0, 0.0, 0.05],
        friction=fr,
        priority=TERRAIN_PRIORITY,
        rgba=[0.8, 0.8, 0.8, 1.0],
    )
    for i, element in enumerate(terrain):
        if isinstance(element, Box):
            spec.worldbody.add_geom(
                name=f"terrain_{i}_box",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=0.5 * np.asarray(element.size),
                pos=element.position,
                quat=_quat_wxyz(element.yaw),
                friction=fr,
                priority=TERRAIN_PRIORITY,
                rgba=[0.6, 0.5, 0.4, 1.0],
            )
        elif isinstance(element, Slope):
            half, pos, quat = slope_box(element)
            spec.worldbody.add_geom(
                name=f"terrain_{i}_slope",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=half,
                pos=pos,
                quat=quat,
                friction=fr,
                priority=TERRAIN_PRIORITY,
                rgba=[0.5, 0.6, 0.4, 1.0],
            )
