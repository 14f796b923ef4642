"""Pure conversions between ROS messages and the numpy records of `walkman_msgs_py.records`.

`x_to_ros` / `x_from_ros` pairs, one module per message family; each pair round-trips exactly
(tests/contract/test_conversions.py). Quaternions are xyzw on both sides; stamps convert through
`walkman_msgs_py.time`; walkman_msgs types are imported on first use (`common.walkman_msgs`).

- `geometry`: points, vectors, quaternions, poses, twists, accelerations, wrenches.
- `sensors`: /clock, joint states, IMU, foot wrenches, ground truth.
- `commands`: joint commands, velocity commands.
- `locomotion`: locomotion reference, estimated state, WBC diagnostics.
- `footsteps`: footstep plans, status and corrections.
- `paths`: planned paths and stamped points (display only, no `_from_ros`).
"""

from walkman_msgs_py.conversions.commands import (
    joint_command_from_ros,
    joint_command_to_ros,
    velocity_command_from_ros,
    velocity_command_to_ros,
)
from walkman_msgs_py.conversions.footsteps import (
    footstep_correction_from_ros,
    footstep_correction_to_ros,
    footstep_plan_from_ros,
    footstep_plan_to_ros,
    footstep_status_from_ros,
    footstep_status_to_ros,
)
from walkman_msgs_py.conversions.geometry import (
    accel_from_ros,
    accel_to_ros,
    point_to_ros,
    pose_from_ros,
    pose_to_ros,
    quat_from_ros,
    quat_to_ros,
    twist_from_ros,
    twist_to_ros,
    vector3_to_ros,
    wrench6_from_ros,
    wrench6_to_ros,
    xyz_from_ros,
)
from walkman_msgs_py.conversions.locomotion import (
    diagnostics_from_ros,
    diagnostics_to_ros,
    estimated_state_from_ros,
    estimated_state_to_ros,
    reference_from_ros,
    reference_to_ros,
)
from walkman_msgs_py.conversions.paths import path_to_ros, point_stamped_to_ros
from walkman_msgs_py.conversions.sensors import (
    clock_from_ros,
    clock_to_ros,
    ground_truth_from_ros,
    ground_truth_to_ros,
    imu_from_ros,
    imu_to_ros,
    joint_state_from_ros,
    joint_state_to_ros,
    wrench_from_ros,
    wrench_to_ros,
)

__all__ = [
    "accel_from_ros",
    "accel_to_ros",
    "clock_from_ros",
    "clock_to_ros",
    "diagnostics_from_ros",
    "diagnostics_to_ros",
    "estimated_state_from_ros",
    "estimated_state_to_ros",
    "footstep_correction_from_ros",
    "footstep_correction_to_ros",
    "footstep_plan_from_ros",
    "footstep_plan_to_ros",
    "footstep_status_from_ros",
    "footstep_status_to_ros",
    "ground_truth_from_ros",
    "ground_truth_to_ros",
    "imu_from_ros",
    "imu_to_ros",
    "joint_command_from_ros",
    "joint_command_to_ros",
    "joint_state_from_ros",
    "joint_state_to_ros",
    "path_to_ros",
    "point_stamped_to_ros",
    "point_to_ros",
    "pose_from_ros",
    "pose_to_ros",
    "quat_from_ros",
    "quat_to_ros",
    "reference_from_ros",
    "reference_to_ros",
    "twist_from_ros",
    "twist_to_ros",
    "vector3_to_ros",
    "velocity_command_from_ros",
    "velocity_command_to_ros",
    "wrench6_from_ros",
    "wrench6_to_ros",
    "wrench_from_ros",
    "wrench_to_ros",
    "xyz_from_ros",
]
