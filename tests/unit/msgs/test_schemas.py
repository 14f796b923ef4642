"""ros2msg schema text for MCAP: parsed by independent readers, complete, and decoding real CDR."""

from __future__ import annotations

import importlib

import pytest
from rclpy.serialization import serialize_message
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from walkman_msgs_py import schemas
from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.topics import TOPICS, message_class


def _installed(type_name: str) -> bool:
    try:
        message_class(type_name)
        schemas.msg_path(type_name)
        return True
    except (ImportError, AttributeError, ContractError):
        return False


TYPES = sorted({t.type for t in TOPICS.values()})
INSTALLED = [t for t in TYPES if _installed(t)]


def test_most_contract_types_are_installed() -> None:
    missing = sorted(set(TYPES) - set(INSTALLED))
    assert set(missing) <= {"tf2_msgs/msg/TFMessage"} | {
        t for t in TYPES if t.startswith("walkman_msgs/")
    }, missing


@pytest.mark.parametrize("type_name", INSTALLED)
def test_rosbags_parses_every_generated_schema(type_name: str) -> None:
    text = schemas.schema_text(type_name)
    types = get_types_from_msg(text, type_name)
    deps = {"/msg/".join(d.split("/")) for d in schemas.dependencies(type_name)}
    assert set(types) == {type_name} | deps  # the root and every dependency, nothing missing


@pytest.mark.parametrize("type_name", INSTALLED)
def test_schema_layout_is_rosbag2s(type_name: str) -> None:
    text = schemas.schema_text(type_name)
    blocks = text.split("\n" + "=" * 80 + "\n")
    assert blocks[0].rstrip("\n") == schemas.msg_text(type_name).rstrip("\n")
    names = [b.split("\n", 1)[0] for b in blocks[1:]]
    assert names == [f"MSG: {d}" for d in schemas.dependencies(type_name)]
    assert len(set(names)) == len(names)


def _sample(type_name: str):
    msg = message_class(type_name)()
    if hasattr(msg, "header"):
        msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id = 12, 345, "odom"
    if type_name == "sensor_msgs/msg/JointState":
        msg.name, msg.position, msg.velocity, msg.effort = (
            ["a", "b"],
            [1.0, 2.0],
            [3.0, 4.0],
            [5.0, 6.0],
        )
    if type_name == "nav_msgs/msg/Odometry":
        msg.pose.pose.position.z, msg.child_frame_id = 0.9, "base_link"
    if type_name == "rosgraph_msgs/msg/Clock":
        msg.clock.sec, msg.clock.nanosec = 7, 8
    if type_name == "std_msgs/msg/String":
        msg.data = "<robot/>"
    return msg


@pytest.mark.parametrize("type_name", INSTALLED)
def test_real_cdr_decodes_with_the_generated_schema(type_name: str) -> None:
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(schemas.schema_text(type_name), type_name))
    msg = _sample(type_name)
    raw = bytes(serialize_message(msg))  # rmw_serialize may over-allocate: ignore trailing bytes
    msgdef = store.get_msgdef(type_name)
    decoded, pos = msgdef.deserialize_cdr_le(raw[4:], 0, msgdef.cls, store)
    assert pos + 4 <= len(raw)
    if hasattr(msg, "header"):
        assert (decoded.header.stamp.sec, decoded.header.stamp.nanosec) == (12, 345)
        assert decoded.header.frame_id == "odom"
    if type_name == "sensor_msgs/msg/JointState":
        assert list(decoded.name) == ["a", "b"] and list(decoded.effort) == [5.0, 6.0]
    if type_name == "nav_msgs/msg/Odometry":
        assert decoded.pose.pose.position.z == 0.9 and decoded.child_frame_id == "base_link"


def test_mcap_ros2_decodes_with_the_generated_schema() -> None:
    from mcap.records import Schema
    from mcap_ros2.decoder import DecoderFactory

    t = "nav_msgs/msg/Odometry"
    schema = Schema(id=1, name=t, encoding="ros2msg", data=schemas.schema_text(t).encode())
    decode = DecoderFactory().decoder_for("cdr", schema)
    assert decode(bytes(serialize_message(_sample(t)))).pose.pose.position.z == 0.9


@pytest.mark.parametrize(
    "type_name, stamped",
    [
        ("sensor_msgs/msg/JointState", True),
        ("rosgraph_msgs/msg/Clock", True),
        ("std_msgs/msg/String", False),
        ("geometry_msgs/msg/Twist", False),
        ("nav_msgs/msg/Odometry", True),
    ],
)
def test_leading_stamp_detection(type_name: str, stamped: bool) -> None:
    assert schemas.has_leading_stamp(type_name) is stamped


def test_walkman_types_when_installed() -> None:
    pytest.importorskip("walkman_msgs.msg")
    for name in ("JointCommand", "FootstepPlan", "WbcDiagnostics"):
        t = f"walkman_msgs/msg/{name}"
        types = get_types_from_msg(schemas.schema_text(t), t)
        assert t in types and schemas.has_leading_stamp(t)
    assert "MSG: walkman_msgs/Footstep" in schemas.schema_text("walkman_msgs/msg/FootstepPlan")


def test_unknown_type_names_where_it_looked() -> None:
    with pytest.raises(ContractError, match="no .msg file for nope_msgs/msg/Nope; looked in"):
        schemas.schema_text("nope_msgs/msg/Nope")
    with pytest.raises(ContractError, match="expected 'pkg/msg/Name'"):
        schemas.msg_path("JointState")


def test_constants_and_bounded_types_are_not_dependencies() -> None:
    assert importlib.import_module("walkman_msgs_py.schemas")._field_types(
        "uint8 LEFT=0\nstring FOO = 'x'\nstring<=10 name\nfloat64[<=3] v\n"
        "Header h  # c\nPose[] poses\n"
    ) == ["string", "float64", "Header", "Pose"]
