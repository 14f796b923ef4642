"""The robot and its plans as the ROS messages Foxglove's 3D panel draws (plain dicts, no rclpy).

`RobotKinematics` gives the parent -> child placement of every URDF link through Pinocchio (the
tf tree a robot_state_publisher would broadcast); `transform`, `footstep_markers` and
`com_path_marker` build tf2_msgs / visualization_msgs message dicts for an encoder
(`mcap_ros2._dynamic.serialize_dynamic`). Used by the recorder's `TfWriter`.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from walkman_msgs_py import frames
from walkman_msgs_py.time import nanoseconds_to_stamp_fields

CUBE, LINE_STRIP, ADD, DELETE = 1, 4, 0, 2  # visualization_msgs/Marker constants
SOLES = {0: frames.LEFT_SOLE, 1: frames.RIGHT_SOLE}  # walkman_msgs/Footstep.LEFT / RIGHT
FOOT_COLORS = {0: (0.2, 0.45, 1.0, 0.6), 1: (1.0, 0.45, 0.2, 0.6)}  # left blue, right orange
COM_COLOR = (0.1, 0.8, 0.1, 1.0)
DEFAULT_FOOT_BOX = (np.array([0.32, 0.16, 0.015]), pin.SE3.Identity())  # when the URDF has none


def _link(element: ET.Element, tag: str) -> str:
    child = element.find(tag)
    return "" if child is None else child.get("link", "")


def _origin(element: ET.Element | None) -> pin.SE3:
    """SE3 of a URDF `<origin xyz rpy>` (identity when absent)."""
    if element is None:
        return pin.SE3.Identity()
    xyz = np.array([float(v) for v in element.get("xyz", "0 0 0").split()])
    rpy = [float(v) for v in element.get("rpy", "0 0 0").split()]
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)


class RobotKinematics:
    """The URDF's link tree through Pinocchio: parent -> child placement of every link.

    Attributes:
        root: the root link (`base_link`).  links: every URDF link.
        static_edges: (parent, child) of fixed joints.  moving_edges: (parent, child) of the others.
        foot_boxes: sole frame -> (box size (3,) [m], T_sole_box) from the collision box of the
            sole's parent link (for footstep markers).
    """

    root: str
    links: tuple[str, ...]
    static_edges: tuple[tuple[str, str], ...]
    moving_edges: tuple[tuple[str, str], ...]
    foot_boxes: dict[str, tuple[np.ndarray, pin.SE3]]

    def __init__(self, urdf: str) -> None:
        """Parse `urdf` (a URDF XML string) and build its free-flyer Pinocchio model.

        Raises:
            ValueError: not a tree of links with one root.
        """
        xml = ET.fromstring(urdf)
        model = pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer())
        links = tuple(e.get("name", "") for e in xml.findall("link"))
        joints = [
            (j.get("type"), _link(j, "parent"), _link(j, "child")) for j in xml.findall("joint")
        ]
        children = {c for _, _, c in joints}
        roots = [n for n in links if n not in children]
        if len(roots) != 1:
            raise ValueError(f"URDF: expected one root link, got {roots}")
        fid = {n: model.getFrameId(n, pin.FrameType.BODY) for n in links}
        q = pin.neutral(model)  # base at identity: placements relative to the root
        data = model.createData()
        pin.framesForwardKinematics(model, data, q)
        boxes = {}
        for sole in SOLES.values():
            parent = next((p for _, p, c in joints if c == sole), "")
            for collision in xml.findall(f"link[@name='{parent}']/collision"):
                box = collision.find("geometry/box")
                if box is None:
                    continue
                size = np.array([float(v) for v in box.get("size", "0 0 0").split()])
                T_parent_sole = data.oMf[fid[parent]].actInv(data.oMf[fid[sole]])
                boxes[sole] = (size, T_parent_sole.actInv(_origin(collision.find("origin"))))
                break
        self.root = roots[0]
        self.links = links
        self.static_edges = tuple((p, c) for t, p, c in joints if t == "fixed")
        self.moving_edges = tuple((p, c) for t, p, c in joints if t != "fixed")
        self.foot_boxes = boxes
        self._model, self._data, self._q, self._fid = model, data, q, fid
        self._joint_q = {  # joint name -> (index in q, nq): nq 2 = continuous (cos, sin)
            model.names[j]: (model.joints[j].idx_q, model.joints[j].nq)
            for j in range(2, model.njoints)
        }

    def _placements(self, edges: tuple[tuple[str, str], ...]) -> list[tuple[str, str, pin.SE3]]:
        oMf, fid = self._data.oMf, self._fid
        return [(p, c, oMf[fid[p]].actInv(oMf[fid[c]])) for p, c in edges]

    def static_transforms(self) -> list[tuple[str, str, pin.SE3]]:
        """(parent, child, T_parent_child) of every fixed joint (independent of the joints)."""
        pin.framesForwardKinematics(self._model, self._data, self._q)
        return self._placements(self.static_edges)

    def transforms(
        self, names: Sequence[str], positions: Sequence[float] | np.ndarray
    ) -> list[tuple[str, str, pin.SE3]]:
        """(parent, child, T_parent_child) of every moving joint at these joint positions.

        Args:
            names: joint names (a JointState's); unknown names are ignored, missing joints keep
                their last (initially zero) position.
            positions: [rad] or [m], same length as names.
        """
        q = self._q
        for name, value in zip(names, positions, strict=False):
            index = self._joint_q.get(name)
            if index is None or not math.isfinite(value):
                continue
            i, nq = index
            if nq == 1:
                q[i] = value
            else:
                q[i], q[i + 1] = math.cos(value), math.sin(value)
        pin.framesForwardKinematics(self._model, self._data, q)
        return self._placements(self.moving_edges)


def pose(T: pin.SE3) -> dict[str, dict[str, float]]:
    """geometry_msgs/Pose of `T`."""
    x, y, z, qx, qy, qz, qw = (float(v) for v in pin.SE3ToXYZQUAT(T))
    return {
        "position": {"x": x, "y": y, "z": z},
        "orientation": {"x": qx, "y": qy, "z": qz, "w": qw},
    }


def transform(parent: str, child: str, t_ns: int, T_parent_child: pin.SE3) -> dict[str, Any]:
    """geometry_msgs/TransformStamped: `child` placed in `parent` at `t_ns` [ns]."""
    p = pose(T_parent_child)
    return {
        "header": {"stamp": nanoseconds_to_stamp_fields(t_ns), "frame_id": parent},
        "child_frame_id": child,
        "transform": {"translation": p["position"], "rotation": p["orientation"]},
    }


def se3_from_pose(msg: Any) -> pin.SE3 | None:
    """SE3 of a decoded geometry_msgs/Pose; None when not finite or its quaternion is near zero."""
    p, o = msg.position, msg.orientation
    v = np.array([p.x, p.y, p.z, o.x, o.y, o.z, o.w], dtype=float)
    norm = np.linalg.norm(v[3:])
    if not np.all(np.isfinite(v)) or norm < 1e-6:
        return None
    v[3:] /= norm
    return pin.XYZQUATToSE3(v)


def _color(rgba: tuple[float, float, float, float]) -> dict[str, float]:
    return dict(zip("rgba", rgba, strict=True))


def footstep_markers(
    plan: Any,
    header: dict[str, Any],
    foot_boxes: dict[str, tuple[np.ndarray, pin.SE3]],
    previous: int = 0,
) -> list[dict[str, Any]]:
    """visualization_msgs/Marker list: a CUBE (the foot box) per step of a decoded FootstepPlan.

    Args:
        plan: decoded walkman_msgs/FootstepPlan (its steps' poses are sole poses).
        header: std_msgs/Header of the markers (the plan's frame).
        foot_boxes: `RobotKinematics.foot_boxes`.
        previous: steps of the previous plan: ids beyond this plan's are deleted.
    """
    markers = []
    for i, step in enumerate(plan.steps):
        T_frame_sole = se3_from_pose(step.pose)
        if T_frame_sole is None:
            continue
        size, T_sole_box = foot_boxes.get(SOLES.get(step.side, ""), DEFAULT_FOOT_BOX)
        sx, sy, sz = (float(v) for v in size)
        markers.append({
            "header": header, "ns": "footsteps", "id": i, "type": CUBE, "action": ADD,
            "pose": pose(T_frame_sole * T_sole_box), "scale": {"x": sx, "y": sy, "z": sz},
            "color": _color(FOOT_COLORS.get(step.side, (0.7, 0.7, 0.7, 0.6))),
        })  # fmt: skip
    for i in range(len(plan.steps), previous):
        markers.append({"header": header, "ns": "footsteps", "id": i, "action": DELETE})
    return markers


def com_path_marker(path: Any, header: dict[str, Any], width: float) -> dict[str, Any]:
    """visualization_msgs/Marker: LINE_STRIP through a decoded nav_msgs/Path (DELETE if < 2)."""
    points = [
        {"x": p.pose.position.x, "y": p.pose.position.y, "z": p.pose.position.z} for p in path.poses
    ]
    return {
        "header": header, "ns": "com_path", "id": 0, "type": LINE_STRIP,
        "action": ADD if len(points) >= 2 else DELETE, "pose": pose(pin.SE3.Identity()),
        "scale": {"x": width, "y": 0.0, "z": 0.0}, "color": _color(COM_COLOR), "points": points,
    }  # fmt: skip
