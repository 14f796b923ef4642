"""The robot's readings: /clock, joint states, IMU, foot wrenches and the simulator's ground truth.

Stamps convert through `walkman_msgs_py.time`; the frame ids are those of `walkman_msgs_py.frames`.
"""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState

from walkman_msgs_py import frames
from walkman_msgs_py.conversions.common import float_array, float_sequence
from walkman_msgs_py.conversions.geometry import (
    pose_from_ros,
    pose_to_ros,
    quat_from_ros,
    quat_to_ros,
    twist_from_ros,
    twist_to_ros,
    vector3_to_ros,
    xyz_from_ros,
)
from walkman_msgs_py.records import (
    GroundTruthRecord,
    ImuRecord,
    JointStateRecord,
    Pose,
    WrenchRecord,
)
from walkman_msgs_py.time import seconds_to_stamp, stamp_to_seconds


def clock_to_ros(t: float) -> Clock:
    """Sim time [s] -> rosgraph_msgs/Clock."""
    return Clock(clock=seconds_to_stamp(t))


def clock_from_ros(m: Clock) -> float:
    """rosgraph_msgs/Clock -> sim time [s]."""
    return stamp_to_seconds(m.clock)


def joint_state_to_ros(r: JointStateRecord) -> JointState:
    """JointStateRecord -> sensor_msgs/JointState."""
    m = JointState()
    m.header.stamp = seconds_to_stamp(r.t)
    m.name = list(r.names)
    m.position, m.velocity, m.effort = (
        float_sequence(r.q),
        float_sequence(r.v),
        float_sequence(r.tau),
    )
    return m


def joint_state_from_ros(m: JointState) -> JointStateRecord:
    """sensor_msgs/JointState -> JointStateRecord (effort may be empty: zeros)."""
    q = float_array(m.position)
    tau = float_array(m.effort) if len(m.effort) else np.zeros_like(q)
    v = float_array(m.velocity) if len(m.velocity) else np.zeros_like(q)
    return JointStateRecord(stamp_to_seconds(m.header.stamp), tuple(m.name), q, v, tau)


def imu_to_ros(r: ImuRecord) -> Imu:
    """ImuRecord -> sensor_msgs/Imu (frame imu_link; covariances unknown = 0)."""
    m = Imu()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = frames.IMU
    m.orientation = quat_to_ros(r.quat_world_imu)
    m.angular_velocity = vector3_to_ros(r.omega_imu)
    m.linear_acceleration = vector3_to_ros(r.accel_imu)
    return m


def imu_from_ros(m: Imu) -> ImuRecord:
    """sensor_msgs/Imu -> ImuRecord."""
    return ImuRecord(
        stamp_to_seconds(m.header.stamp),
        quat_from_ros(m.orientation),
        xyz_from_ros(m.angular_velocity),
        xyz_from_ros(m.linear_acceleration),
    )


def wrench_to_ros(r: WrenchRecord) -> WrenchStamped:
    """WrenchRecord -> geometry_msgs/WrenchStamped."""
    m = WrenchStamped()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = r.frame_id
    m.wrench.force = vector3_to_ros(r.force)
    m.wrench.torque = vector3_to_ros(r.torque)
    return m


def wrench_from_ros(m: WrenchStamped) -> WrenchRecord:
    """geometry_msgs/WrenchStamped -> WrenchRecord."""
    return WrenchRecord(
        stamp_to_seconds(m.header.stamp),
        m.header.frame_id,
        xyz_from_ros(m.wrench.force),
        xyz_from_ros(m.wrench.torque),
    )


def ground_truth_to_ros(r: GroundTruthRecord) -> Odometry:
    """GroundTruthRecord -> nav_msgs/Odometry (world -> base_link, twist in base_link)."""
    m = Odometry()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = frames.WORLD
    m.child_frame_id = frames.BASE
    m.pose.pose = pose_to_ros(Pose(r.p_world_base, r.quat_world_base))
    m.twist.twist = twist_to_ros(np.concatenate([r.v_base, r.omega_base]))
    return m


def ground_truth_from_ros(m: Odometry) -> GroundTruthRecord:
    """nav_msgs/Odometry -> GroundTruthRecord."""
    p = pose_from_ros(m.pose.pose)
    tw = twist_from_ros(m.twist.twist)
    return GroundTruthRecord(stamp_to_seconds(m.header.stamp), p.position, p.quat, tw[:3], tw[3:])
