"""/tf, /tf_static, /markers from recorded state: decodable by independent readers, equal to FK."""

from __future__ import annotations

import pathlib

import numpy as np
import pinocchio as pin
import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from nav_msgs.msg import Odometry, Path
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String

import walkman_description
from walkman_locomotion.recording.recorder import McapRecorder
from walkman_locomotion.recording.tf_writer import TfWriter, TfWriterConfig
from walkman_locomotion.tools.report.foxglove import RobotKinematics
from walkman_msgs_py import schemas

NS = 1_000_000_000
MS = 1_000_000
VARIANT = "lower_body"
RNG = np.random.default_rng(7)


def stamp(msg, t_ns: int):
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t_ns, NS)
    return msg


def description(variant: str = VARIANT) -> bytes:
    return bytes(serialize_message(String(data=walkman_description.urdf_string(variant))))


def joint_state(t_ns: int, q: np.ndarray, variant: str = VARIANT) -> bytes:
    names = list(walkman_description.joint_names(variant))
    js = JointState(name=names[::-1], position=[float(v) for v in q[::-1]])  # order by name
    return bytes(serialize_message(stamp(js, t_ns)))


def odometry(t_ns: int, xyzquat: np.ndarray) -> bytes:
    m = stamp(Odometry(), t_ns)
    p, o = m.pose.pose.position, m.pose.pose.orientation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = (float(v) for v in xyzquat)
    m.header.frame_id, m.child_frame_id = "world", "base_link"
    return bytes(serialize_message(m))


def estimated_state(writer: TfWriter, t_ns: int, xyzquat: np.ndarray) -> bytes:
    x, y, z, qx, qy, qz, qw = (float(v) for v in xyzquat)
    sec, nanosec = divmod(t_ns, NS)
    msg = {
        "header": {"stamp": {"sec": sec, "nanosec": nanosec}, "frame_id": "odom"},
        "base_pose": {
            "position": {"x": x, "y": y, "z": z},
            "orientation": {"x": qx, "y": qy, "z": qz, "w": qw},
        },
    }
    return writer.encode("walkman_msgs/msg/EstimatedState", msg)


def pose_stamped(x: float) -> PoseStamped:
    p = PoseStamped()
    p.pose.position.x, p.pose.position.z, p.pose.orientation.w = x, 0.9, 1.0
    return p


def random_pose() -> np.ndarray:
    quat = RNG.normal(size=4)
    return np.concatenate([RNG.normal(size=3), quat / np.linalg.norm(quat)])


def tf_messages(path: pathlib.Path) -> dict[str, list[tuple[int, object]]]:
    """Topic -> [(log time, message)] of /tf, /tf_static, /markers, decoded by mcap_ros2."""
    out: dict[str, list[tuple[int, object]]] = {}
    factory = DecoderFactory()
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            if channel.topic in ("/tf", "/tf_static", "/markers"):
                decode = factory.decoder_for(channel.message_encoding, schema)
                out.setdefault(channel.topic, []).append((message.log_time, decode(message.data)))
    return out


def as_se3(t) -> pin.SE3:
    v, r = t.transform.translation, t.transform.rotation
    return pin.XYZQUATToSE3(np.array([v.x, v.y, v.z, r.x, r.y, r.z, r.w]))


def tree(path: pathlib.Path) -> dict[str, tuple[str, pin.SE3]]:
    """child -> (parent, T_parent_child): /tf_static, then the last /tf of each child."""
    edges = {}
    msgs = tf_messages(path)
    for _, m in msgs["/tf_static"] + msgs["/tf"]:
        for t in m.transforms:
            edges[t.child_frame_id] = (t.header.frame_id, as_se3(t))
    return edges


def chain(edges: dict[str, tuple[str, pin.SE3]], root: str, frame: str) -> pin.SE3:
    T = pin.SE3.Identity()
    while frame != root:
        parent, T_parent_frame = edges[frame]
        T, frame = T_parent_frame * T, parent
    return T


def record(path: pathlib.Path, feed, config: TfWriterConfig | None = None) -> McapRecorder:
    rec = McapRecorder(path, tap=TfWriter(config))
    channels = {}
    types = {
        "/robot_description": "std_msgs/msg/String",
        "/joint_states": "sensor_msgs/msg/JointState",
        "/ground_truth/odom": "nav_msgs/msg/Odometry",
        "/estimated_state": "walkman_msgs/msg/EstimatedState",
        "/footstep_plan/active": "walkman_msgs/msg/FootstepPlan",
        "/mpc/com_path": "nav_msgs/msg/Path",
        "/clock": "rosgraph_msgs/msg/Clock",
    }
    for topic, data in feed(rec.tap):
        if topic not in channels:
            channels[topic] = rec.add_channel(topic, types[topic])
        if topic == "/clock":
            rec.set_clock(data)
        rec.append(channels[topic], data)
    rec.close()
    return rec


def test_tf_message_decodes_with_rosbags_and_mcap_ros2(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "run.mcap"
    q = RNG.uniform(-0.3, 0.3, 12)
    record(
        path,
        lambda _: [("/robot_description", description()), ("/joint_states", joint_state(NS, q))],
    )
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schema = next(s for s in summary.schemas.values() if s.name == "tf2_msgs/msg/TFMessage")
        raw = next(m.data for _, c, m in reader.iter_messages() if c.topic == "/tf")
    assert schema.encoding == "ros2msg"
    assert schema.data.decode() == schemas.schema_text("tf2_msgs/msg/TFMessage")
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(schema.data.decode(), "tf2_msgs/msg/TFMessage"))
    by_rosbags = store.deserialize_cdr(raw, "tf2_msgs/msg/TFMessage")
    by_mcap = DecoderFactory().decoder_for("cdr", schema)(raw)
    assert len(by_rosbags.transforms) == len(by_mcap.transforms) == 12  # one per moving joint
    for a, b in zip(by_rosbags.transforms, by_mcap.transforms, strict=True):
        assert a.child_frame_id == b.child_frame_id and a.header.frame_id == b.header.frame_id
        assert (a.header.stamp.sec, a.header.stamp.nanosec) == (1, 0)
        assert a.transform.rotation.w == b.transform.rotation.w
    with AnyReader([path]) as reader:  # rosbags' own reader, from the file's schemas
        counts = {c.topic: c.msgcount for c in reader.connections}
        ours = [c for c in reader.connections if c.topic in ("/tf", "/tf_static")]
        for c, _, data in reader.messages(ours):  # (rclpy's serialize pads the test inputs)
            assert reader.deserialize(data, c.msgtype).transforms
    assert counts["/tf"] == 1 and counts["/tf_static"] == 1


@pytest.mark.parametrize("source", ["ground_truth", "estimate"])
def test_transforms_match_pinocchio_forward_kinematics(tmp_path: pathlib.Path, source) -> None:
    path = tmp_path / "run.mcap"
    q_joints = RNG.uniform(-0.5, 0.5, 12)
    pose = random_pose()

    def feed(writer):
        yield "/robot_description", description()
        yield "/ground_truth/odom", odometry(NS, pose)
        if source == "estimate":
            yield "/estimated_state", estimated_state(writer, NS, pose)
        yield "/joint_states", joint_state(NS, q_joints)

    record(path, feed)
    model = walkman_description.load_pinocchio(VARIANT)  # built apart from the writer's
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.concatenate([pose, q_joints]))
    edges = tree(path)
    assert edges["base_link"][0] == "odom" and edges["odom"][0] == "world"
    if source == "ground_truth":  # no estimate: odom = world
        assert edges["odom"][1].isApprox(pin.SE3.Identity(), 1e-12)
    for frame in [f.name for f in model.frames if f.type == pin.FrameType.BODY]:
        T = chain(edges, "odom", frame)
        np.testing.assert_allclose(
            T.homogeneous, data.oMf[model.getFrameId(frame)].homogeneous, atol=1e-9, err_msg=frame
        )


def test_world_to_odom_is_the_estimator_drift(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "run.mcap"
    truth, estimate = random_pose(), random_pose()

    def feed(writer):
        yield "/robot_description", description()
        yield "/ground_truth/odom", odometry(NS, truth)
        yield "/estimated_state", estimated_state(writer, NS, estimate)

    record(path, feed)
    edges = tree(path)
    assert chain(edges, "odom", "base_link").isApprox(pin.XYZQUATToSE3(estimate), 1e-12)
    assert chain(edges, "world", "base_link").isApprox(pin.XYZQUATToSE3(truth), 1e-12)


@pytest.mark.parametrize("variant", sorted(walkman_description.VARIANTS))
def test_every_urdf_link_has_one_parent_and_fixed_ones_are_static(variant: str) -> None:
    robot = RobotKinematics(walkman_description.urdf_string(variant))
    children = [c for _, c in robot.static_edges + robot.moving_edges]
    assert sorted(children + [robot.root]) == sorted(robot.links)
    assert robot.root == "base_link"
    assert {"l_sole", "r_sole", "imu_link", "l_foot_ft", "r_foot_ft"} <= {
        c for _, c in robot.static_edges
    }
    assert len(robot.moving_edges) == len(walkman_description.joint_names(variant))


def test_decimated_to_the_rate_in_sim_time(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "run.mcap"
    q = np.zeros(12)

    def feed(_):
        yield "/robot_description", description()
        for k in range(1, 1001):  # 1 kHz for 1 s
            yield "/ground_truth/odom", odometry(k * MS, np.array([0, 0, 1.0, 0, 0, 0, 1]))
            yield "/joint_states", joint_state(k * MS, q)

    rec = record(path, feed, TfWriterConfig(rate=50.0))
    msgs = tf_messages(path)
    times = {}
    for log_time, m in msgs["/tf"]:
        for t in m.transforms:
            assert t.header.stamp.sec * NS + t.header.stamp.nanosec == log_time
            times.setdefault(t.child_frame_id, []).append(log_time)
    assert set(times) == {"odom", "base_link"} | {c for _, c in rec.tap.robot.moving_edges}
    for child, t in times.items():
        assert t == [MS] + [k * 20 * MS for k in range(1, 51)], child  # first, then every 20 ms
    assert len(msgs["/tf_static"]) == 1


def test_ground_truth_yields_to_an_estimate(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "run.mcap"
    pose, lower = np.array([0, 0, 1.0, 0, 0, 0, 1]), np.array([0, 0, 0.5, 0, 0, 0, 1])

    def feed(writer):
        for k in range(0, 200):  # estimates from 0.1 s on, one tick late
            yield "/ground_truth/odom", odometry(k * MS, pose)
            if k >= 101:
                yield "/estimated_state", estimated_state(writer, (k - 1) * MS, lower)

    record(path, feed)
    parents = [
        (log_time, t.header.frame_id, t.transform.translation.z)
        for log_time, m in tf_messages(path)["/tf"]
        for t in m.transforms
        if t.child_frame_id == "base_link"
    ]
    by_truth = [k * 10 * MS for k in range(11)]  # up to the first estimate (stamp 0.1 s) ...
    by_estimate = [k * 10 * MS for k in range(10, 20)]  # ... then only the estimates
    assert [p[0] for p in parents] == by_truth + by_estimate
    assert [p[2] for p in parents] == [1.0] * 11 + [0.5] * 10
    assert all(p[1] == "odom" for p in parents)


def test_footstep_and_com_path_markers(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "run.mcap"

    def plan(writer, n: int) -> bytes:
        steps = [
            {
                "side": k % 2,
                "pose": {
                    "position": {"x": 0.2 * k, "y": 0.1 - 0.2 * (k % 2)},
                    "orientation": {"w": 1.0},
                },
            }
            for k in range(n)
        ]
        header = {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "odom"}  # 0 = start now
        return writer.encode("walkman_msgs/msg/FootstepPlan", {"header": header, "steps": steps})

    com = stamp(Path(), 2 * NS)
    com.header.frame_id = "odom"
    com.poses = [pose_stamped(0.1 * k) for k in range(5)]

    def feed(writer):
        yield "/robot_description", description()
        yield "/clock", bytes(serialize_message(Clock(clock=Time(sec=1, nanosec=500_000_000))))
        yield "/footstep_plan/active", plan(writer, 3)
        yield "/footstep_plan/active", plan(writer, 2)
        yield "/mpc/com_path", bytes(serialize_message(com))

    record(path, feed)
    markers = tf_messages(path)["/markers"]
    first, second, path_msg = (m.markers for _, m in markers)
    assert [(m.ns, m.id, m.type, m.action) for m in first] == [
        ("footsteps", i, 1, 0) for i in range(3)
    ]
    assert (first[1].scale.x, first[1].scale.y, first[1].scale.z) == pytest.approx(
        (0.32, 0.16, 0.015)
    )
    size, center = walkman_description.foot_box("right")  # the URDF's box, in the sole frame
    p = first[1].pose.position
    assert (p.x, p.y, p.z) == pytest.approx((0.2 + center[0], -0.1 + center[1], center[2]))
    assert first[1].header.frame_id == "odom"
    assert [(m.id, m.action) for m in second] == [(0, 0), (1, 0), (2, 2)]  # step 2 deleted
    (line,) = path_msg
    assert (line.ns, line.type, len(line.points)) == ("com_path", 4, 5)
    assert line.points[3].x == pytest.approx(0.3)
    assert [t for t, _ in markers] == [1.5 * NS, 1.5 * NS, 2 * NS]  # plans: when received
    with AnyReader([path]) as reader:  # rosbags decodes them from the file's schema too
        (c,) = [c for c in reader.connections if c.topic == "/markers"]
        decoded = [reader.deserialize(raw, c.msgtype) for _, _, raw in reader.messages([c])]
    assert c.msgtype == "visualization_msgs/msg/MarkerArray"
    assert decoded[0].markers[1].scale.x == pytest.approx(0.32)
    assert decoded[0].markers[1].header.stamp.sec == 1


def test_a_failing_tap_does_not_stop_the_recording(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "run.mcap"
    rec = record(
        path,
        lambda _: [
            ("/robot_description", b"\x00\x01\x00\x00garbage"),
            ("/joint_states", joint_state(NS, np.zeros(12))),
        ],
    )
    assert rec.counts["/joint_states"] == 1 and rec.counts["/robot_description"] == 1
    assert "/tf" not in rec.counts


def test_config_validation() -> None:
    with pytest.raises(ValueError, match="rate"):
        TfWriterConfig(rate=-1.0)
    assert TfWriter(TfWriterConfig(markers=False)).outputs == {
        "/tf": "tf2_msgs/msg/TFMessage",
        "/tf_static": "tf2_msgs/msg/TFMessage",
    }
