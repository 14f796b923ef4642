"""Support-polygon geometry: foot rectangles, convex hulls, half-plane form G p <= h (eq. 3.5).

The thesis bounds the ZMP per axis around its reference (eq. 3.5); with turning feet the region is
the rotated sole rectangle in single support and the convex hull of both soles in double support,
written here as linear inequalities with unit normals so a residual is a distance in metres.
"""

from __future__ import annotations

import numpy as np

MAX_EDGES = 8  # the hull of two rectangles has at most 8 edges


def rotation_2d(yaw: float) -> np.ndarray:
    """Planar rotation R(θ) of eq. (3.6), (2, 2)."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]])


def foot_vertices(
    position: np.ndarray,
    yaw: float,
    rectangle: tuple[float, float, float, float],
    margin: float = 0.0,
) -> np.ndarray:
    """Corners of a sole rectangle in the plan's frame, counter-clockwise.

    Args:
        position: sole origin, (2,) or (3,) (z ignored) [m].
        yaw: sole yaw [rad].
        rectangle: (x_min, x_max, y_min, y_max) of the contact area in the sole frame [m].
        margin: inward shrink on every side [m].

    Returns:
        (4, 2) vertices.
    """
    x0, x1, y0, y1 = rectangle
    local = np.array(
        [
            [x0 + margin, y0 + margin],
            [x1 - margin, y0 + margin],
            [x1 - margin, y1 - margin],
            [x0 + margin, y1 - margin],
        ]
    )
    result: np.ndarray = np.asarray(position, dtype=float)[:2] + local @ rotation_2d(yaw).T
    return result


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain; counter-clockwise vertices without collinear points.

    Args:
        points: (n, 2).

    Returns:
        (m, 2) hull vertices, m <= n.
    """
    pts = sorted(map(tuple, np.asarray(points, dtype=float)))

    def chain(seq: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for p in seq:
            while (
                len(out) >= 2
                and (out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])
                <= 1e-12
            ):
                out.pop()
            out.append(p)
        return out

    lower, upper = chain(pts), chain(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def halfplanes(vertices: np.ndarray, rows: int = MAX_EDGES) -> tuple[np.ndarray, np.ndarray]:
    """Half-plane form of a convex counter-clockwise polygon, padded with inactive rows.

    Args:
        vertices: (m, 2) counter-clockwise, m <= rows.
        rows: number of rows returned.

    Returns:
        G (rows, 2) with unit rows and h (rows,), such that the polygon is {p | G p <= h}; padding
        rows are G = 0, h = +inf.
    """
    edges = np.roll(vertices, -1, axis=0) - vertices
    normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    G = np.zeros((rows, 2))
    h = np.full(rows, np.inf)
    m = len(vertices)
    G[:m] = normals
    h[:m] = np.einsum("ij,ij->i", normals, vertices)
    return G, h


def polygon_violation(points: np.ndarray, G: np.ndarray, h: np.ndarray) -> np.ndarray:
    """How far points lie outside {G p <= h}: max_i (G_i p - h_i), > 0 outside [m].

    For a point outside near one edge this is its distance to that edge; inside it is minus the
    distance to the closest edge.

    Args:
        points: (2,) or (n, 2).
        G: (m, 2) unit rows.
        h: (m,).

    Returns:
        scalar or (n,).
    """
    finite = np.isfinite(h)
    result: np.ndarray = np.max(np.asarray(points) @ G[finite].T - h[finite], axis=-1)
    return result


__all__ = [
    "MAX_EDGES",
    "convex_hull",
    "foot_vertices",
    "halfplanes",
    "polygon_violation",
    "rotation_2d",
]
