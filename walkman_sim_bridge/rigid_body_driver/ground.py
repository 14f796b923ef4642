"""The rigid-body driver's ground: the floor z = 0 and the tops of terrain boxes (height steps).

Boxes have no side walls; slopes are not supported (ConfigError).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from walkman_locomotion.exceptions import ConfigError
from walkman_sim_bridge.terrain import Box, Flat

GroundBox = tuple[np.ndarray, np.ndarray, float]
"""A terrain box: centre (3,) [m], half sizes (3,) [m], yaw [rad]."""


def ground_boxes(terrain: tuple[Any, ...]) -> list[GroundBox]:
    """(centre (3,), half sizes (3,), yaw) of the terrain boxes; ConfigError for the rest."""
    boxes = []
    for element in terrain:
        if isinstance(element, Flat):
            continue
        if isinstance(element, Box):
            boxes.append(
                (
                    np.asarray(element.position, float),
                    0.5 * np.asarray(element.size, float),
                    float(element.yaw),
                )
            )
            continue
        raise ConfigError(
            f"terrain {element!r}: the rigid-body driver supports flat ground and boxes only"
        )
    return boxes


def ground_height(boxes: list[GroundBox], p: np.ndarray) -> np.ndarray:
    """Ground height [m] under each point of p (k, 3): the floor, or the top of a box."""
    h = np.zeros(len(p))
    for centre, half, yaw in boxes:
        c, s = np.cos(yaw), np.sin(yaw)
        dx, dy = p[:, 0] - centre[0], p[:, 1] - centre[1]
        inside = (np.abs(c * dx + s * dy) <= half[0]) & (np.abs(-s * dx + c * dy) <= half[1])
        h = np.where(inside, np.maximum(h, centre[2] + half[2]), h)
    return h
