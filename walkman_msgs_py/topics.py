"""The graph's topic table: name -> message type, QoS, frame id, rate (one place, STYLE P4).

`docs/interfaces.md` documents the same table for users; `tests/contract` checks they agree.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from enum import Enum

from walkman_msgs_py import frames


class Qos(Enum):
    """The QoS profiles the graph uses (see `qos.py` for the rclpy profiles)."""

    STREAM = "stream"  # the 1 kHz state: written reliable, keep last 10, volatile (the recorder
    # gets every sample); read best effort by the loop (SensorDataQoS: any driver matches; a
    # reliable writer keeps no acknowledgement state for them, which saves it CPU a message)
    SENSOR = "sensor"  # reliable, keep last 10, volatile (diagnostics, plots)
    COMMAND = "command"  # reliable, keep last 10, volatile
    LATCHED = "latched"  # reliable, keep last 1, transient local (late joiners get it)
    EVENTS = "events"  # reliable, keep last 100, volatile (footstep status, plans)
    CLOCK = "clock"  # written reliable, keep last 1; read best effort (as rclpy's /clock reader)


@dataclass(frozen=True)
class Topic:
    """One row of the contract.

    Attributes:
        name: topic name.
        type: ROS type, 'pkg/msg/Name'.
        qos: QoS profile.
        frame_id: header.frame_id published ('' when the type has no header or it varies).
        rate: nominal rate [Hz], 0 = on event.
        publisher: the node that publishes it.
        description: one line for the docs.
        ground_truth: True for simulator-only truth that controllers must not use.
    """

    name: str
    type: str
    qos: Qos
    frame_id: str
    rate: float
    publisher: str
    description: str
    ground_truth: bool = False


CLOCK = Topic(
    "/clock",
    "rosgraph_msgs/msg/Clock",
    Qos.CLOCK,
    "",
    1000.0,
    "sim_bridge",
    "simulation time, one per control tick",
)
JOINT_STATES = Topic(
    "/joint_states",
    "sensor_msgs/msg/JointState",
    Qos.STREAM,
    "",
    1000.0,
    "sim_bridge / robot driver",
    "joint encoders q [rad], v [rad/s], measured torque [N m]",
)
IMU = Topic(
    "/imu",
    "sensor_msgs/msg/Imu",
    Qos.STREAM,
    frames.IMU,
    1000.0,
    "sim_bridge / robot driver",
    "pelvis IMU: orientation (gravity aligned), angular velocity, specific force",
)
LEFT_FT = Topic(
    "/l_foot_ft",
    "geometry_msgs/msg/WrenchStamped",
    Qos.STREAM,
    frames.LEFT_FT,
    1000.0,
    "sim_bridge / robot driver",
    "left ankle F/T: wrench of the ground on the foot",
)
RIGHT_FT = Topic(
    "/r_foot_ft",
    "geometry_msgs/msg/WrenchStamped",
    Qos.STREAM,
    frames.RIGHT_FT,
    1000.0,
    "sim_bridge / robot driver",
    "right ankle F/T: wrench of the ground on the foot",
)
GROUND_TRUTH = Topic(
    "/ground_truth/odom",
    "nav_msgs/msg/Odometry",
    Qos.STREAM,
    frames.WORLD,
    1000.0,
    "sim_bridge",
    "SIMULATION ONLY: true pelvis pose and twist (child base_link)",
    True,
)
ROBOT_DESCRIPTION = Topic(
    "/robot_description",
    "std_msgs/msg/String",
    Qos.LATCHED,
    "",
    0.0,
    "orchestrator (description publisher)",
    "URDF of the running robot",
)
JOINT_COMMAND = Topic(
    "/joint_command",
    "walkman_msgs/msg/JointCommand",
    Qos.COMMAND,
    "",
    1000.0,
    "controller (standing_controller / wbc)",
    "q_ref, v_ref, tau_ref, kp, kd per joint; stamp = answered state's stamp",
)
CMD_VEL = Topic(
    "/cmd_vel",
    "geometry_msgs/msg/Twist",
    Qos.COMMAND,
    "",
    0.0,
    "user / commander",
    "walking velocity command: linear.x, linear.y [m/s], angular.z [rad/s], base frame",
)
FOOTSTEPS = Topic(
    "/footsteps",
    "walkman_msgs/msg/FootstepPlan",
    Qos.EVENTS,
    frames.ODOM,
    0.0,
    "user / scenario",
    "a footstep plan to walk (replaces the velocity command)",
)
ACTIVE_PLAN = Topic(
    "/footstep_plan/active",
    "walkman_msgs/msg/FootstepPlan",
    Qos.LATCHED,
    frames.ODOM,
    0.0,
    "footstep_planner",
    "the plan being walked",
)
FOOTSTEP_STATUS = Topic(
    "/footstep_status",
    "walkman_msgs/msg/FootstepStatus",
    Qos.EVENTS,
    frames.ODOM,
    0.0,
    "footstep_planner",
    "step started / completed (commanded and measured) / rejected / adjusted by a correction",
)
FOOTSTEP_CORRECTIONS = Topic(
    "/footstep_corrections",
    "walkman_msgs/msg/FootstepCorrection",
    Qos.EVENTS,
    frames.ODOM,
    0.0,
    "forward_model_replanner",
    "a corrected touch-down of one step not yet landed (the step in the air until "
    "corrections.lock_time before its touch-down, its timing kept; a later step's swing duration "
    "too); the footstep_planner merges it into the active plan (ADJUSTED / REJECTED on "
    "/footstep_status)",
)
REFERENCE = Topic(
    "/wbc/reference",
    "walkman_msgs/msg/LocomotionReference",
    Qos.COMMAND,
    frames.ODOM,
    1000.0,
    "mpc_planner",
    "CoM, ZMP, feet and contact references for the wbc (one per "
    "estimate; per `reference_period` if set: 250 Hz in lockstep runs)",
)
DIAGNOSTICS = Topic(
    "/wbc/diagnostics",
    "walkman_msgs/msg/WbcDiagnostics",
    Qos.SENSOR,
    frames.ODOM,
    1000.0,
    "wbc",
    "solve times, QP status, task errors, CoP/ZMP, contact wrenches",
)
ESTIMATED_STATE = Topic(
    "/estimated_state",
    "walkman_msgs/msg/EstimatedState",
    Qos.STREAM,
    frames.ODOM,
    1000.0,
    "wbc",
    "base and CoM estimate from IMU, encoders, F/T",
)
ZMP_REFERENCE = Topic(
    "/mpc/zmp_reference",
    "geometry_msgs/msg/PointStamped",
    Qos.SENSOR,
    frames.ODOM,
    10.0,
    "mpc_planner",
    "the MPC's current ZMP reference (for plots)",
)
COM_PATH = Topic(
    "/mpc/com_path",
    "nav_msgs/msg/Path",
    Qos.SENSOR,
    frames.ODOM,
    10.0,
    "mpc_planner",
    "the MPC's planned CoM path over its horizon (for plots)",
)
TF = Topic(
    "/tf",
    "tf2_msgs/msg/TFMessage",
    Qos.SENSOR,
    "",
    100.0,
    "recorder (written into the MCAP only)",
    "robot transforms for Foxglove, computed from the recorded state",
)
TF_STATIC = Topic(
    "/tf_static",
    "tf2_msgs/msg/TFMessage",
    Qos.LATCHED,
    "",
    0.0,
    "recorder (written into the MCAP only)",
    "fixed frames of the URDF (soles, IMU, F/T), once",
)
MARKERS = Topic(
    "/markers",
    "visualization_msgs/msg/MarkerArray",
    Qos.EVENTS,
    frames.ODOM,
    0.0,
    "recorder (written into the MCAP only)",
    "footsteps of the active plan and the MPC CoM path",
)

TOPICS: dict[str, Topic] = {
    t.name: t
    for t in (
        CLOCK,
        JOINT_STATES,
        IMU,
        LEFT_FT,
        RIGHT_FT,
        GROUND_TRUTH,
        ROBOT_DESCRIPTION,
        JOINT_COMMAND,
        CMD_VEL,
        FOOTSTEPS,
        ACTIVE_PLAN,
        FOOTSTEP_STATUS,
        FOOTSTEP_CORRECTIONS,
        REFERENCE,
        DIAGNOSTICS,
        ESTIMATED_STATE,
        ZMP_REFERENCE,
        COM_PATH,
        TF,
        TF_STATIC,
        MARKERS,
    )
}


def message_class(type_name: str) -> type:
    """Import and return the Python class of 'pkg/msg/Name' (e.g. 'sensor_msgs/msg/JointState')."""
    pkg, _, name = type_name.split("/")
    cls: type = getattr(importlib.import_module(f"{pkg}.msg"), name)
    return cls


def markdown_table() -> str:
    """The topic table as Markdown (docs/interfaces.md embeds it; a test keeps them equal)."""
    rows = [
        "| topic | type | QoS | frame_id | rate [Hz] | publisher | what |",
        "|---|---|---|---|---|---|---|",
    ]
    for t in TOPICS.values():
        rate = f"{t.rate:g}" if t.rate else "event"
        what = ("**ground truth, sim only** — " if t.ground_truth else "") + t.description
        rows.append(
            f"| `{t.name}` | `{t.type}` | {t.qos.value} | {t.frame_id or '—'} | {rate} | "
            f"{t.publisher} | {what} |"
        )
    return "\n".join(rows) + "\n"
