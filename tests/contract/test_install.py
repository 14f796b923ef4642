"""The install made by `make venv`: walkman_msgs built into the venv root, the walkman script.

These tests check the environment they run in (`.venv/bin/python -m pytest`), not the sources:
a failure here means `make venv` did not do its job (or the venv predates a .msg change).
"""

from __future__ import annotations

import importlib
import math
import pathlib
import sys
import sysconfig

import pytest
from rclpy.serialization import deserialize_message, serialize_message

ROOT = pathlib.Path(__file__).resolve().parents[2]
SOURCE_MSG_DIR = ROOT / "walkman_msgs_py" / "walkman_msgs" / "msg"
VENV = pathlib.Path(sys.prefix)
MSG_TYPES = (
    "EstimatedState",
    "Footstep",
    "FootstepCorrection",
    "FootstepPlan",
    "FootstepStatus",
    "JointCommand",
    "LocomotionReference",
    "WbcDiagnostics",
)


def _pose(x: float, y: float, z: float):
    from geometry_msgs.msg import Pose

    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = x, y, z
    c = math.cos(0.25)
    pose.orientation.z, pose.orientation.w = math.sqrt(1.0 - c * c), c
    return pose


def _filled(name: str):
    """One message of type `name` with non-default values in every kind of field it has."""
    from walkman_msgs import msg

    m = getattr(msg, name)()
    if hasattr(m, "header"):
        m.header.stamp.sec, m.header.stamp.nanosec = 12, 345_000_000
        m.header.frame_id = "odom"
    if name == "JointCommand":
        m.name = ["LHipLat", "LHipYaw", "LHipSag"]
        m.position = [0.1, -0.2, 0.3]
        m.velocity = [0.0, 1.5, -1.5]
        m.effort = [10.0, -20.0, 30.0]
        m.kp = [300.0, 300.0, 500.0]
        m.kd = [3.0, 3.0, 5.0]
    elif name == "Footstep":
        m.side = msg.Footstep.RIGHT
        m.pose = _pose(0.2, -0.1, 0.0)
        m.swing_height, m.swing_duration, m.transfer_duration = 0.05, 0.8, 0.2
    elif name == "FootstepPlan":
        m.steps = [
            _filled("Footstep"),
            msg.Footstep(side=msg.Footstep.LEFT, pose=_pose(0.4, 0.1, 0.0)),
        ]
    elif name == "FootstepStatus":
        m.status = msg.FootstepStatus.REJECTED
        m.step_index = 3
        m.side = msg.Footstep.LEFT
        m.commanded_pose = _pose(0.4, 0.1, 0.0)
        m.measured_pose = _pose(0.39, 0.11, 0.001)
        m.reason = "outside the reachable region"
    elif name == "FootstepCorrection":
        m.step_index = 7
        m.plan_stamp.sec, m.plan_stamp.nanosec = 11, 250_000_000
        m.side = msg.Footstep.RIGHT
        m.pose = _pose(0.55, -0.12, 0.0)
        m.duration_change = -0.05
        m.reason = "forward model: next touch-down moved"
    elif name == "EstimatedState":
        m.base_pose = _pose(0.0, 0.0, 1.1)
        m.base_twist.linear.x, m.base_twist.angular.z = 0.3, -0.1
        m.com_position.z, m.com_velocity.x = 0.95, 0.2
        m.left_sole_pose, m.right_sole_pose = _pose(0.0, 0.1, 0.0), _pose(0.0, -0.1, 0.0)
        m.left_contact, m.right_contact = True, False
    elif name == "LocomotionReference":
        m.com_position.z = 0.95
        m.com_velocity.x, m.com_acceleration.y = 0.2, -0.4
        m.zmp.x, m.zmp.y = 0.05, 0.08
        m.base_orientation.w = 1.0
        m.left_foot_pose, m.right_foot_pose = _pose(0.1, 0.1, 0.02), _pose(0.0, -0.1, 0.0)
        m.left_foot_velocity.linear.z = 0.4
        m.left_foot_acceleration.angular.y = -1.0
        m.right_foot_velocity.angular.x = 0.1
        m.right_foot_acceleration.linear.x = 2.0
        m.left_contact, m.right_contact = False, True
    elif name == "WbcDiagnostics":
        m.status = msg.WbcDiagnostics.QP_FAILED
        m.message = "proxsuite: max iterations"
        m.dynamics_time, m.assembly_time, m.solve_time = 1e-4, 2e-4, 3e-4
        m.qp_iterations = -1
        m.task_names = ["com", "left_foot", "posture"]
        m.task_errors = [1e-3, 2e-3, 0.5]
        m.com_position.z, m.com_desired.z = 0.94, 0.95
        m.cop_left.x, m.cop_right.y, m.zmp_measured.x, m.zmp_desired.y = 0.01, -0.1, 0.02, 0.03
        m.wrench_left.force.z, m.wrench_right.torque.y = 450.0, -3.0
        m.left_contact, m.right_contact = True, True
    else:  # a new .msg file: add values for it above
        pytest.fail(f"no test values for walkman_msgs/msg/{name}")
    return m


def test_msg_type_list_matches_the_sources() -> None:
    assert sorted(p.stem for p in SOURCE_MSG_DIR.glob("*.msg")) == sorted(MSG_TYPES)


@pytest.mark.parametrize("name", MSG_TYPES)
def test_message_round_trips_through_rclpy_serialization(name: str) -> None:
    msg = _filled(name)
    cls = type(msg)
    data = serialize_message(msg)
    assert isinstance(data, bytes) and len(data) > 4
    back = deserialize_message(data, cls)
    assert back == msg
    assert back != cls(), "the test message must differ from the default one"


def test_messages_come_from_the_installed_package() -> None:
    walkman_msgs = importlib.import_module("walkman_msgs")
    path = pathlib.Path(walkman_msgs.__file__).resolve()
    assert path.is_relative_to(VENV.resolve()), f"walkman_msgs imported from {path}, not the venv"
    assert not path.is_relative_to(ROOT.resolve() / "walkman_msgs_py")


@pytest.mark.parametrize("name", MSG_TYPES)
def test_msg_definition_installed_under_share(name: str) -> None:
    installed = VENV / "share" / "walkman_msgs" / "msg" / f"{name}.msg"
    assert installed.is_file(), f"{installed} missing: run `make venv`"
    source = (SOURCE_MSG_DIR / f"{name}.msg").read_text()
    assert installed.read_text() == source, f"{installed} is older than the source: run `make venv`"


def test_package_registered_in_the_ament_index() -> None:
    index = VENV / "share" / "ament_index" / "resource_index"
    assert (index / "packages" / "walkman_msgs").is_file()
    assert (index / "rosidl_interfaces" / "walkman_msgs").is_file()
    assert (VENV / "share" / "walkman_msgs" / "package.xml").is_file()


def test_walkman_console_script_installed() -> None:
    script = pathlib.Path(sysconfig.get_path("scripts")) / "walkman"
    assert script.is_file(), f"{script} missing: run `make venv`"
    text = script.read_text()
    assert "walkman_locomotion.orchestrator.cli" in text and "main" in text
