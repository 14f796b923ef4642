"""Planned paths and points for display: nav_msgs/Path and geometry_msgs/PointStamped (one way)."""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PointStamped, PoseStamped
from nav_msgs.msg import Path

from walkman_msgs_py import frames
from walkman_msgs_py.conversions.geometry import point_to_ros
from walkman_msgs_py.time import seconds_to_stamp


def path_to_ros(
    t: float, times: np.ndarray, points: np.ndarray, frame_id: str = frames.ODOM
) -> Path:
    """A planned path (e.g. the MPC's CoM knots) as nav_msgs/Path.

    Points (n, 3) [m] at `times` (n,) [s], identity orientations, stamped t.
    """
    path = Path()
    path.header.stamp = seconds_to_stamp(t)
    path.header.frame_id = frame_id
    for t_k, p in zip(times, points, strict=True):
        pose = PoseStamped()
        pose.header.stamp, pose.header.frame_id = seconds_to_stamp(float(t_k)), frame_id
        pose.pose.position = point_to_ros(p)
        path.poses.append(pose)
    return path


def point_stamped_to_ros(t: float, p: np.ndarray, frame_id: str = frames.ODOM) -> PointStamped:
    """A stamped point (e.g. the ZMP reference)."""
    m = PointStamped()
    m.header.stamp = seconds_to_stamp(t)
    m.header.frame_id = frame_id
    m.point = point_to_ros(p)
    return m
