"""Helpers shared by the conversion modules: ROS sequences <-> float64 arrays, walkman_msgs types.

walkman_msgs types are imported lazily (`walkman_msgs`) so that the common_interfaces conversions
work before the interface package is built.
"""

from __future__ import annotations

import array
from typing import Any

import numpy as np


def walkman_msgs() -> Any:
    """The `walkman_msgs.msg` module, imported on first use."""
    import walkman_msgs.msg

    return walkman_msgs.msg


def float_array(seq: Any) -> np.ndarray:
    """A float64 numpy copy of a ROS sequence (array.array or list)."""
    if isinstance(seq, array.array):
        return np.frombuffer(seq, dtype=np.float64).copy() if len(seq) else np.zeros(0)
    return np.asarray(seq, dtype=float).copy()


def float_sequence(a: np.ndarray) -> array.array[float]:
    """A ROS float64 sequence (array.array 'd') of the flattened array `a`."""
    return array.array("d", np.asarray(a, dtype=float).ravel().tolist())
