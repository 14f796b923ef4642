"""Foxglove-ready recordings: `/tf`, `/tf_static` and `/markers` computed from the recorded state.

A tap of the recorder's writer thread (`McapRecorder(tap=TfWriter())`): it sees the serialized
messages of its input topics as they are written and returns new serialized messages for the same
file. No rclpy and no tf2_msgs package: messages decode and encode with `mcap_ros2` from the ros2msg
schema text (`walkman_msgs_py.schemas`, which bundles tf2_msgs/msg/TFMessage), except on the hot
path: `/joint_states` is read and `/tf` written by `walkman_msgs_py.cdr` (the same bytes, several
times faster than the generic codec).

Tree (REP-105): `world -> odom -> base_link -> every URDF link`.

- `odom -> base_link`: `/estimated_state.base_pose`; when no estimate is recorded (or none within
  `estimate_timeout`), the simulator's ground truth `/ground_truth/odom` (frame `world`) instead,
  and then `world -> odom` is the identity. With both, `world -> odom` is the estimator's drift:
  T_world_odom = T_world_base(ground truth) T_odom_base(estimate)^-1.
- URDF links: parent = the URDF parent link, child = the link (Foxglove's URDF layer and the tf tree
  agree), from `/joint_states` through Pinocchio's forward kinematics of the URDF recorded on
  `/robot_description`. Links on fixed joints (`l_sole`, `imu_link`, ...) go once to `/tf_static`.
- Everything on `/tf` is decimated to `rate` [Hz] of sim time, per source topic, and stamped (header
  and MCAP log time) with the stamp of the message it was computed from.
- `/markers` (visualization_msgs/MarkerArray): a CUBE per step of `/footstep_plan/active` (the foot
  box of the URDF at the step's sole pose) and the planned CoM path of `/mpc/com_path` (LINE_STRIP).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import pinocchio as pin
from mcap_ros2._dynamic import generate_dynamic, serialize_dynamic

from walkman_locomotion.tools.report import foxglove
from walkman_locomotion.tools.report.foxglove import RobotKinematics, se3_from_pose, transform
from walkman_msgs_py import cdr, frames, schemas, topics
from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.time import nanoseconds_to_stamp_fields, stamp_to_nanoseconds

TF = "/tf"
TF_STATIC = "/tf_static"
MARKERS = "/markers"
TF_TYPE = "tf2_msgs/msg/TFMessage"
MARKERS_TYPE = "visualization_msgs/msg/MarkerArray"
Output = tuple[str, int, bytes]  # (topic, log time [ns], CDR bytes)


@dataclass(frozen=True)
class TfWriterConfig:
    """What the recorder computes for Foxglove.

    Attributes:
        rate: [Hz] of sim time, /tf per source topic; 0 = no /tf, /tf_static or /markers.
        markers: write /markers (footstep plan, planned CoM path).
        estimate_timeout: [s] sim time; the ground truth drives odom -> base_link only when no
            /estimated_state is this recent.
        com_path_width: [m] line width of the CoM path.
    """

    rate: float = 100.0
    markers: bool = True
    estimate_timeout: float = 0.1
    com_path_width: float = 0.01

    def __post_init__(self) -> None:
        """Validate the fields."""
        if not (self.rate >= 0.0 and self.estimate_timeout > 0.0 and self.com_path_width > 0.0):
            raise ValueError(
                f"rate {self.rate} must be >= 0, estimate_timeout {self.estimate_timeout} and "
                f"com_path_width {self.com_path_width} > 0"
            )


class TfWriter:
    """The recorder tap writing /tf, /tf_static and /markers (see the module docstring).

    Attributes:
        config: its parameters.  inputs: topics it reads.  outputs: topic -> type it writes.
        robot: the kinematics of the last /robot_description (None before one arrives).
    """

    config: TfWriterConfig
    inputs: frozenset[str]
    outputs: dict[str, str]
    robot: RobotKinematics | None

    def __init__(self, config: TfWriterConfig | None = None) -> None:
        """Build it (see the class docstring)."""
        cfg = config or TfWriterConfig()
        handlers: dict[str, Callable[[int, int, bytes], list[Output]]] = {
            topics.ROBOT_DESCRIPTION.name: self._on_description,
            topics.JOINT_STATES.name: self._on_joints,
            topics.GROUND_TRUTH.name: self._on_ground_truth,
            topics.ESTIMATED_STATE.name: self._on_estimate,
        }
        outputs = {TF: TF_TYPE, TF_STATIC: TF_TYPE}
        if cfg.markers:
            handlers[topics.ACTIVE_PLAN.name] = self._on_plan
            handlers[topics.COM_PATH.name] = self._on_com_path
            outputs[MARKERS] = MARKERS_TYPE
        self.config = cfg
        self.inputs = frozenset(handlers)
        self.outputs = outputs
        self.robot = None
        self._handlers = handlers
        self._types = {t.name: t.type for t in topics.TOPICS.values()}
        self._decoders: dict[str, Callable[[bytes], Any]] = {}
        self._encoders: dict[str, Callable[[Any], bytes]] = {}
        self._period_ns = round(1e9 / cfg.rate) if cfg.rate > 0 else 0
        self._timeout_ns = round(cfg.estimate_timeout * 1e9)
        self._next_due: dict[str, int] = {}
        self._urdf = ""
        self._ground_truth: tuple[int, bytes] | None = None  # the latest (stamp [ns], CDR)
        self._estimate_ns: int | None = None
        self._plan_size = 0
        self._joints = cdr.JointStateReader()

    def feed(self, topic: str, log_ns: int, clock_ns: int, data: bytes) -> list[Output]:
        """Take one recorded message; return the messages to write (topic, log time [ns], CDR).

        Args:
            topic: one of `inputs`.
            log_ns: its log time in the file (its header stamp) [ns].
            clock_ns: the latest /clock when it was received [ns].
            data: its CDR bytes.
        """
        return self._handlers[topic](log_ns, clock_ns, data)

    def decode(self, topic: str, data: bytes) -> Any:
        """Decode CDR bytes of `topic` (a topic-table row) from its schema text."""
        type_name = self._types[topic]
        if type_name not in self._decoders:
            text = schemas.schema_text(type_name)
            self._decoders[type_name] = generate_dynamic(type_name, text)[type_name]
        return self._decoders[type_name](data)

    def encode(self, type_name: str, message: dict[str, Any]) -> bytes:
        """CDR bytes of `message` (a dict) of `type_name` ('pkg/msg/Name'), from its schema text."""
        if type_name not in self._encoders:
            text = schemas.schema_text(type_name)
            self._encoders[type_name] = serialize_dynamic(type_name, text)[type_name]
        return self._encoders[type_name](message)

    def _tf(self, topic: str, t_ns: int, transforms: list[dict[str, Any]]) -> list[Output]:
        return [(topic, t_ns, cdr.tf_message_to_cdr(transforms))]  # = self.encode(TF_TYPE, ...)

    def _due(self, topic: str, t_ns: int) -> bool:
        """True for the first message at or after each multiple of the period (sim time)."""
        if not self._period_ns or t_ns < self._next_due.get(topic, -1):
            return False
        self._next_due[topic] = (t_ns // self._period_ns + 1) * self._period_ns
        return True

    def _base(self) -> str:
        return self.robot.root if self.robot is not None else frames.BASE

    def _on_description(self, t_ns: int, clock_ns: int, data: bytes) -> list[Output]:
        urdf = self.decode(topics.ROBOT_DESCRIPTION.name, data).data
        if urdf == self._urdf:
            return []
        robot = RobotKinematics(urdf)
        self.robot, self._urdf = robot, urdf
        statics = [transform(p, c, t_ns, T) for p, c, T in robot.static_transforms()]
        return self._tf(TF_STATIC, t_ns, statics)

    def _on_joints(self, t_ns: int, clock_ns: int, data: bytes) -> list[Output]:
        if self.robot is None or not self._due(topics.JOINT_STATES.name, t_ns):
            return []
        try:
            joints = self._joints(data)
            names, positions = joints.names, joints.q
        except ContractError:  # not little-endian plain CDR: the generic decoder
            msg = self.decode(topics.JOINT_STATES.name, data)
            names, positions = msg.name, msg.position
        moving = self.robot.transforms(names, positions)
        return self._tf(TF, t_ns, [transform(p, c, t_ns, T) for p, c, T in moving])

    def _on_ground_truth(self, t_ns: int, clock_ns: int, data: bytes) -> list[Output]:
        self._ground_truth = (t_ns, data)
        if not self._due(topics.GROUND_TRUTH.name, t_ns) or (
            self._estimate_ns is not None and t_ns - self._estimate_ns <= self._timeout_ns
        ):
            return []
        T_world_base = se3_from_pose(self.decode(topics.GROUND_TRUTH.name, data).pose.pose)
        if T_world_base is None:
            return []
        world_odom = transform(frames.WORLD, frames.ODOM, t_ns, pin.SE3.Identity())
        return self._tf(
            TF, t_ns, [world_odom, transform(frames.ODOM, self._base(), t_ns, T_world_base)]
        )

    def _on_estimate(self, t_ns: int, clock_ns: int, data: bytes) -> list[Output]:
        self._estimate_ns = t_ns
        if not self._due(topics.ESTIMATED_STATE.name, t_ns):
            return []
        T_odom_base = se3_from_pose(self.decode(topics.ESTIMATED_STATE.name, data).base_pose)
        if T_odom_base is None:
            return []
        out = [transform(frames.ODOM, self._base(), t_ns, T_odom_base)]
        truth = self._ground_truth  # published before the state the estimate answers: same tick
        if truth is not None and abs(truth[0] - t_ns) < self._period_ns:
            T_world_base = se3_from_pose(self.decode(topics.GROUND_TRUTH.name, truth[1]).pose.pose)
            if T_world_base is not None:
                T_world_odom = T_world_base * T_odom_base.inverse()
                out.insert(0, transform(frames.WORLD, frames.ODOM, t_ns, T_world_odom))
        return self._tf(TF, t_ns, out)

    @staticmethod
    def _header(header: Any, t_ns: int) -> tuple[int, dict[str, Any]]:
        """(t_ns or else the header's stamp [ns], marker header in the message's frame)."""
        t_ns = t_ns or stamp_to_nanoseconds(header.stamp)
        return t_ns, {
            "stamp": nanoseconds_to_stamp_fields(t_ns),
            "frame_id": header.frame_id or frames.ODOM,
        }

    def _on_plan(self, t_ns: int, clock_ns: int, data: bytes) -> list[Output]:
        plan = self.decode(topics.ACTIVE_PLAN.name, data)
        # Shown from when it was received: a plan's stamp is its start (maybe later) or 0 ("now").
        stamp, header = self._header(plan.header, clock_ns)
        boxes = self.robot.foot_boxes if self.robot is not None else {}
        markers = foxglove.footstep_markers(plan, header, boxes, self._plan_size)
        self._plan_size = len(plan.steps)
        return [(MARKERS, stamp, self.encode(MARKERS_TYPE, {"markers": markers}))]

    def _on_com_path(self, t_ns: int, clock_ns: int, data: bytes) -> list[Output]:
        path = self.decode(topics.COM_PATH.name, data)
        stamp, header = self._header(
            path.header, stamp_to_nanoseconds(path.header.stamp) or clock_ns
        )
        marker = foxglove.com_path_marker(path, header, self.config.com_path_width)
        return [(MARKERS, stamp, self.encode(MARKERS_TYPE, {"markers": [marker]}))]
