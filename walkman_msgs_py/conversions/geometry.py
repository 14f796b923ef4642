"""geometry_msgs points, vectors, quaternions, poses, twists, accelerations and wrenches <-> numpy.

Quaternions are xyzw on both sides; 6-vectors are linear (or force) first, then angular (or
torque).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from geometry_msgs.msg import Accel, Point, Quaternion, Twist, Vector3, Wrench
from geometry_msgs.msg import Pose as PoseMsg

from walkman_msgs_py.records import Pose


def point_to_ros(p: np.ndarray) -> Point:
    """(3,) -> geometry_msgs/Point."""
    return Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))


def vector3_to_ros(v: np.ndarray) -> Vector3:
    """(3,) -> geometry_msgs/Vector3."""
    return Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def xyz_from_ros(m: Any) -> np.ndarray:
    """geometry_msgs/Point or Vector3 -> (3,)."""
    return np.array([m.x, m.y, m.z])


def quat_to_ros(q: np.ndarray) -> Quaternion:
    """Xyzw (4,) -> geometry_msgs/Quaternion."""
    return Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))


def quat_from_ros(m: Quaternion) -> np.ndarray:
    """geometry_msgs/Quaternion -> xyzw (4,)."""
    return np.array([m.x, m.y, m.z, m.w])


def pose_to_ros(p: Pose) -> PoseMsg:
    """Pose record -> geometry_msgs/Pose."""
    return PoseMsg(position=point_to_ros(p.position), orientation=quat_to_ros(p.quat))


def pose_from_ros(m: PoseMsg) -> Pose:
    """geometry_msgs/Pose -> Pose record."""
    return Pose(xyz_from_ros(m.position), quat_from_ros(m.orientation))


def twist_to_ros(v6: np.ndarray) -> Twist:
    """(6,) linear then angular -> geometry_msgs/Twist."""
    return Twist(linear=vector3_to_ros(v6[:3]), angular=vector3_to_ros(v6[3:]))


def twist_from_ros(m: Twist) -> np.ndarray:
    """geometry_msgs/Twist -> (6,) linear then angular."""
    return np.concatenate([xyz_from_ros(m.linear), xyz_from_ros(m.angular)])


def accel_to_ros(a6: np.ndarray) -> Accel:
    """(6,) linear then angular -> geometry_msgs/Accel."""
    return Accel(linear=vector3_to_ros(a6[:3]), angular=vector3_to_ros(a6[3:]))


def accel_from_ros(m: Accel) -> np.ndarray:
    """geometry_msgs/Accel -> (6,)."""
    return np.concatenate([xyz_from_ros(m.linear), xyz_from_ros(m.angular)])


def wrench6_to_ros(w6: np.ndarray) -> Wrench:
    """(6,) force then torque -> geometry_msgs/Wrench."""
    return Wrench(force=vector3_to_ros(w6[:3]), torque=vector3_to_ros(w6[3:]))


def wrench6_from_ros(m: Wrench) -> np.ndarray:
    """geometry_msgs/Wrench -> (6,) force then torque."""
    return np.concatenate([xyz_from_ros(m.force), xyz_from_ros(m.torque)])
