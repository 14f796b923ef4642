"""Frame ids and conventions (REP-103 axes and units, REP-105 odom/world, REP-120 humanoid frames).

- x forward, y left, z up; SI units.
- Quaternions are xyzw in every record and message (ROS and Pinocchio order). MuJoCo stores wxyz:
  convert only with `quat_wxyz_to_xyzw` / `quat_xyzw_to_wxyz` below; a quaternion becomes a
  rotation matrix only through `quat_xyzw_to_matrix`.
- `world`: the simulator's inertial frame (ground truth only). `odom`: the estimator's frame,
  continuous but drifting, where planner references are expressed (the thesis plans in the
  support-foot frame, §3.3.1, so drift does not matter to walking).
- Foot F/T wrenches: exerted by the ground on the foot, in the sensor frame, at its origin.
"""

from __future__ import annotations

import numpy as np

WORLD = "world"
ODOM = "odom"
BASE = "base_link"
LEFT_SOLE = "l_sole"
RIGHT_SOLE = "r_sole"
SOLES = (LEFT_SOLE, RIGHT_SOLE)
LEFT_FT = "l_foot_ft"
RIGHT_FT = "r_foot_ft"
FT_FRAMES = (LEFT_FT, RIGHT_FT)
IMU = "imu_link"


def quat_wxyz_to_xyzw(q: np.ndarray) -> np.ndarray:
    """MuJoCo order (w, x, y, z) -> ROS/Pinocchio order (x, y, z, w)."""
    return np.array([q[1], q[2], q[3], q[0]], dtype=float)


def quat_xyzw_to_wxyz(q: np.ndarray) -> np.ndarray:
    """ROS/Pinocchio order (x, y, z, w) -> MuJoCo order (w, x, y, z)."""
    return np.array([q[3], q[0], q[1], q[2]], dtype=float)


def quat_xyzw_to_matrix(quat: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) of a quaternion (4,) in xyzw order, normalised first.

    Pinocchio's (Eigen's) arithmetic, so that every layer rotates with the same bits as the
    controller. Pinocchio is imported on the first call: the contract package itself imports
    without it.
    """
    import pinocchio as pin

    matrix: np.ndarray = (
        pin.Quaternion(np.asarray(quat, dtype=float)).normalized().toRotationMatrix()
    )
    return matrix


def matrix_to_quat_xyzw(R: np.ndarray) -> np.ndarray:  # noqa: N803
    """Quaternion (4,) in xyzw order of a rotation matrix (3, 3), with Pinocchio's arithmetic."""
    import pinocchio as pin

    quat = pin.Quaternion(R)  # keep it alive: coeffs() does not own its memory
    return np.array(quat.coeffs())
