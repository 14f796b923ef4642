"""Pure conversions between ROS messages and the numpy records of `records.py` (`x_to_ros`/`x_from_ros`).

Each pair round-trips exactly (tests/contract/test_conversions.py). Quaternions are xyzw on both
sides; stamps convert through `time.py`. walkman_msgs types are imported lazily so the common part
works before the interface package is built.
"""

from __future__ import annotations

import array
import math
from typing import Any

import numpy as np
from geometry_msgs.msg import (
    Accel,
    Point,
    PointStamped,
    PoseStamped,
    Quaternion,
    Twist,
    Vector3,
    Wrench,
    WrenchStamped,
)
from geometry_msgs.msg import Pose as PoseMsg
from nav_msgs.msg import Odometry, Path
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState

from walkman_msgs_py import frames
from walkman_msgs_py.records import (
    EstimatedStateRecord,
    FootstepPlanRecord,
    FootstepRecord,
    FootstepStatusRecord,
    FootTarget,
    GroundTruthRecord,
    ImuRecord,
    JointCommandRecord,
    JointStateRecord,
    LocomotionReferenceRecord,
    Pose,
    VelocityCommandRecord,
    WbcDiagnosticsRecord,
    WrenchRecord,
)
from walkman_msgs_py.time import seconds_to_stamp, stamp_to_seconds


def _walkman_msgs() -> Any:
    import walkman_msgs.msg

    return walkman_msgs.msg


def _arr(seq: Any) -> np.ndarray:
    """A float64 numpy copy of a ROS sequence (array.array or list)."""
    if isinstance(seq, array.array):
        return np.frombuffer(seq, dtype=np.float64).copy() if len(seq) else np.zeros(0)
    return np.asarray(seq, dtype=float).copy()


def _seq(a: np.ndarray) -> array.array:
    return array.array("d", np.asarray(a, dtype=float).ravel().tolist())


# --- geometry helpers -------------------------------------------------------------------------------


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


# --- sensors ----------------------------------------------------------------------------------------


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
    m.position, m.velocity, m.effort = _seq(r.q), _seq(r.v), _seq(r.tau)
    return m


def joint_state_from_ros(m: JointState) -> JointStateRecord:
    """sensor_msgs/JointState -> JointStateRecord (effort may be empty: zeros)."""
    q = _arr(m.position)
    tau = _arr(m.effort) if len(m.effort) else np.zeros_like(q)
    v = _arr(m.velocity) if len(m.velocity) else np.zeros_like(q)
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


# --- commands ---------------------------------------------------------------------------------------


def joint_command_to_ros(r: JointCommandRecord) -> Any:
    """JointCommandRecord -> walkman_msgs/JointCommand."""
    m = _walkman_msgs().JointCommand()
    m.header.stamp = seconds_to_stamp(r.t)
    m.name = list(r.names)
    m.position, m.velocity, m.effort = _seq(r.q_ref), _seq(r.v_ref), _seq(r.tau_ref)
    m.kp, m.kd = _seq(r.kp), _seq(r.kd)
    return m


def joint_command_from_ros(m: Any) -> JointCommandRecord:
    """walkman_msgs/JointCommand -> JointCommandRecord (no validation: see validation.py)."""
    return JointCommandRecord(
        stamp_to_seconds(m.header.stamp),
        tuple(m.name),
        _arr(m.position),
        _arr(m.velocity),
        _arr(m.effort),
        _arr(m.kp),
        _arr(m.kd),
    )


def velocity_command_to_ros(r: VelocityCommandRecord) -> Twist:
    """VelocityCommandRecord -> geometry_msgs/Twist."""
    return Twist(linear=Vector3(x=float(r.vx), y=float(r.vy)), angular=Vector3(z=float(r.wz)))


def velocity_command_from_ros(m: Twist) -> VelocityCommandRecord:
    """geometry_msgs/Twist -> VelocityCommandRecord (other components ignored)."""
    return VelocityCommandRecord(m.linear.x, m.linear.y, m.angular.z)


def _foot_target_to_ros(f: FootTarget) -> tuple:
    return pose_to_ros(f.pose), twist_to_ros(f.velocity), accel_to_ros(f.acceleration)


def reference_to_ros(r: LocomotionReferenceRecord) -> Any:
    """LocomotionReferenceRecord -> walkman_msgs/LocomotionReference (frame odom)."""
    m = _walkman_msgs().LocomotionReference()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = frames.ODOM
    m.com_position = point_to_ros(r.p_com)
    m.com_velocity = vector3_to_ros(r.v_com)
    m.com_acceleration = vector3_to_ros(r.a_com)
    m.zmp = point_to_ros(r.p_zmp)
    m.base_orientation = quat_to_ros(r.quat_base)
    m.left_foot_pose, m.left_foot_velocity, m.left_foot_acceleration = _foot_target_to_ros(
        r.feet[0]
    )
    m.right_foot_pose, m.right_foot_velocity, m.right_foot_acceleration = _foot_target_to_ros(
        r.feet[1]
    )
    m.left_contact, m.right_contact = bool(r.contact[0]), bool(r.contact[1])
    m.contact_change_in = float(r.contact_change_in)
    m.next_left_contact, m.next_right_contact = map(bool, r.upcoming_contact)
    return m


def reference_from_ros(m: Any) -> LocomotionReferenceRecord:
    """walkman_msgs/LocomotionReference -> LocomotionReferenceRecord."""
    feet = (
        FootTarget(
            pose_from_ros(m.left_foot_pose),
            twist_from_ros(m.left_foot_velocity),
            accel_from_ros(m.left_foot_acceleration),
        ),
        FootTarget(
            pose_from_ros(m.right_foot_pose),
            twist_from_ros(m.right_foot_velocity),
            accel_from_ros(m.right_foot_acceleration),
        ),
    )
    return LocomotionReferenceRecord(
        stamp_to_seconds(m.header.stamp),
        xyz_from_ros(m.com_position),
        xyz_from_ros(m.com_velocity),
        xyz_from_ros(m.com_acceleration),
        xyz_from_ros(m.zmp),
        quat_from_ros(m.base_orientation),
        feet,
        (bool(m.left_contact), bool(m.right_contact)),
        float(m.contact_change_in),
        (bool(m.next_left_contact), bool(m.next_right_contact))
        if math.isfinite(m.contact_change_in)
        else None,
    )


def estimated_state_to_ros(r: EstimatedStateRecord) -> Any:
    """EstimatedStateRecord -> walkman_msgs/EstimatedState (frame odom)."""
    m = _walkman_msgs().EstimatedState()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = frames.ODOM
    m.base_pose = pose_to_ros(r.base)
    m.base_twist = twist_to_ros(np.concatenate([r.v_base, r.omega_base]))
    m.com_position = point_to_ros(r.p_com)
    m.com_velocity = vector3_to_ros(r.v_com)
    m.left_sole_pose, m.right_sole_pose = pose_to_ros(r.soles[0]), pose_to_ros(r.soles[1])
    m.left_contact, m.right_contact = bool(r.contact[0]), bool(r.contact[1])
    return m


def estimated_state_from_ros(m: Any) -> EstimatedStateRecord:
    """walkman_msgs/EstimatedState -> EstimatedStateRecord."""
    tw = twist_from_ros(m.base_twist)
    return EstimatedStateRecord(
        stamp_to_seconds(m.header.stamp),
        pose_from_ros(m.base_pose),
        tw[:3],
        tw[3:],
        xyz_from_ros(m.com_position),
        xyz_from_ros(m.com_velocity),
        (pose_from_ros(m.left_sole_pose), pose_from_ros(m.right_sole_pose)),
        (bool(m.left_contact), bool(m.right_contact)),
    )


def diagnostics_to_ros(r: WbcDiagnosticsRecord) -> Any:
    """WbcDiagnosticsRecord -> walkman_msgs/WbcDiagnostics."""
    m = _walkman_msgs().WbcDiagnostics()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = frames.ODOM
    m.status, m.message = int(r.status), r.message
    m.dynamics_time, m.assembly_time, m.solve_time = r.dynamics_time, r.assembly_time, r.solve_time
    m.qp_iterations = int(r.qp_iterations)
    m.task_names, m.task_errors = list(r.task_names), _seq(r.task_errors)
    m.com_position, m.com_desired = point_to_ros(r.com_position), point_to_ros(r.com_desired)
    m.cop_left, m.cop_right = point_to_ros(r.cop_left), point_to_ros(r.cop_right)
    m.cop_left_desired = point_to_ros(r.cop_left_desired)
    m.cop_right_desired = point_to_ros(r.cop_right_desired)
    m.zmp_measured, m.zmp_desired = point_to_ros(r.zmp_measured), point_to_ros(r.zmp_desired)
    m.wrench_left, m.wrench_right = wrench6_to_ros(r.wrench_left), wrench6_to_ros(r.wrench_right)
    m.left_contact, m.right_contact = bool(r.contact[0]), bool(r.contact[1])
    return m


def diagnostics_from_ros(m: Any) -> WbcDiagnosticsRecord:
    """walkman_msgs/WbcDiagnostics -> WbcDiagnosticsRecord."""
    return WbcDiagnosticsRecord(
        stamp_to_seconds(m.header.stamp),
        m.status,
        m.message,
        m.dynamics_time,
        m.assembly_time,
        m.solve_time,
        m.qp_iterations,
        tuple(m.task_names),
        _arr(m.task_errors),
        xyz_from_ros(m.com_position),
        xyz_from_ros(m.com_desired),
        xyz_from_ros(m.cop_left),
        xyz_from_ros(m.cop_right),
        xyz_from_ros(m.cop_left_desired),
        xyz_from_ros(m.cop_right_desired),
        xyz_from_ros(m.zmp_measured),
        xyz_from_ros(m.zmp_desired),
        wrench6_from_ros(m.wrench_left),
        wrench6_from_ros(m.wrench_right),
        (bool(m.left_contact), bool(m.right_contact)),
    )


# --- footsteps --------------------------------------------------------------------------------------


def footstep_plan_to_ros(r: FootstepPlanRecord) -> Any:
    """FootstepPlanRecord -> walkman_msgs/FootstepPlan."""
    wm = _walkman_msgs()
    m = wm.FootstepPlan()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = r.frame_id
    m.steps = [
        wm.Footstep(
            side=int(s.side),
            pose=pose_to_ros(s.pose),
            swing_height=float(s.swing_height),
            swing_duration=float(s.swing_duration),
            transfer_duration=float(s.transfer_duration),
        )
        for s in r.steps
    ]
    return m


def footstep_plan_from_ros(m: Any) -> FootstepPlanRecord:
    """walkman_msgs/FootstepPlan -> FootstepPlanRecord (no validation: the planner validates)."""
    steps = tuple(
        FootstepRecord(
            int(s.side),
            pose_from_ros(s.pose),
            s.swing_height,
            s.swing_duration,
            s.transfer_duration,
        )
        for s in m.steps
    )
    return FootstepPlanRecord(stamp_to_seconds(m.header.stamp), m.header.frame_id, steps)


def footstep_status_to_ros(r: FootstepStatusRecord) -> Any:
    """FootstepStatusRecord -> walkman_msgs/FootstepStatus."""
    m = _walkman_msgs().FootstepStatus()
    m.header.stamp = seconds_to_stamp(r.t)
    m.header.frame_id = frames.ODOM
    m.status, m.step_index, m.side = int(r.status), int(r.step_index), int(r.side)
    m.commanded_pose, m.measured_pose = pose_to_ros(r.commanded), pose_to_ros(r.measured)
    m.reason = r.reason
    return m


def footstep_status_from_ros(m: Any) -> FootstepStatusRecord:
    """walkman_msgs/FootstepStatus -> FootstepStatusRecord."""
    return FootstepStatusRecord(
        stamp_to_seconds(m.header.stamp),
        m.status,
        m.step_index,
        m.side,
        pose_from_ros(m.commanded_pose),
        pose_from_ros(m.measured_pose),
        m.reason,
    )


def path_to_ros(
    t: float, times: np.ndarray, points: np.ndarray, frame_id: str = frames.ODOM
) -> Path:
    """A planned path (e.g. the MPC's CoM knots) as nav_msgs/Path: points (n, 3) [m] at `times`
    (n,) [s], identity orientations, stamped t.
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
