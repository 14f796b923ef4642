"""Small rigid-body helpers (rotations, inertia algebra) used by the model builders.

Everything is numpy; a rotation ``R_a_b`` maps vectors in frame b to frame a.
"""

import numpy as np
from numpy.typing import NDArray

from walkman_description.inertials import Inertial

Array = NDArray[np.float64]


def rpy_to_matrix(rpy: tuple[float, float, float] | Array) -> Array:
    """URDF roll-pitch-yaw (fixed axes x, y, z) to a rotation matrix Rz(y) Ry(p) Rx(r).

    Args:
        rpy: (roll, pitch, yaw) [rad].

    Returns:
        (3, 3) rotation matrix.
    """
    r, p, y = (float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_to_rpy(R: Array) -> Array:
    """Inverse of :func:`rpy_to_matrix` (pitch in [-pi/2, pi/2]).

    Args:
        R: (3, 3) rotation matrix.

    Returns:
        (3,) roll, pitch, yaw [rad].
    """
    pitch = np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0]))
    return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])


def rotation_z_to(direction: Array) -> Array:
    """A rotation whose z axis points along ``direction`` (for cylinders and capsules).

    Args:
        direction: (3,) non-zero vector.

    Returns:
        (3, 3) rotation matrix R with R @ e_z = direction / |direction|.
    """
    z = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def inertia_matrix(inertia: tuple[float, ...]) -> Array:
    """(xx, xy, xz, yy, yz, zz) to the symmetric (3, 3) matrix [kg m^2]."""
    xx, xy, xz, yy, yz, zz = inertia
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def merge_inertials(parts: list[tuple[Inertial, Array, Array]]) -> Inertial:
    """Lump rigidly attached links into one body (parallel-axis theorem).

    Args:
        parts: (inertial of a link, R_body_link (3, 3), p_body_link (3,)) per link.

    Returns:
        The composite inertial in the body frame, inertia about the composite CoM.
    """
    if len(parts) == 1 and np.array_equal(parts[0][1], np.eye(3)) and not np.any(parts[0][2]):
        return parts[0][0]  # a body that is exactly one link keeps its transcribed numbers
    masses = np.array([part.mass for part, _, _ in parts])
    coms = np.array([p + R @ np.asarray(part.com) for part, R, p in parts])
    mass = float(masses.sum())
    com = masses @ coms / mass
    inertia = np.zeros((3, 3))
    for (part, R, _), m, c in zip(parts, masses, coms, strict=True):
        d = c - com
        inertia += R @ inertia_matrix(part.inertia) @ R.T + m * (d @ d * np.eye(3) - np.outer(d, d))
    inertia = 0.5 * (inertia + inertia.T)
    return Inertial(
        mass,
        (float(com[0]), float(com[1]), float(com[2])),
        (
            float(inertia[0, 0]),
            float(inertia[0, 1]),
            float(inertia[0, 2]),
            float(inertia[1, 1]),
            float(inertia[1, 2]),
            float(inertia[2, 2]),
        ),
    )
