"""The recorder node over real DDS: in-process, as a process at 1 kHz, and killed mid-run."""

from __future__ import annotations

import os
import pathlib
import signal
import sys
import time

import pytest
import rclpy
import rclpy.qos
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from walkman_locomotion.nodes.recorder_node import READY, RecorderNode
from walkman_locomotion.orchestrator.processes import (
    NodeSpec,
    ProcessGroup,
    allocate_domain_id,
    node_environment,
)
from walkman_locomotion.recording.mcap_io import is_complete, recover_mcap
from walkman_locomotion.recording.run_reader import RunRecording
from walkman_msgs_py import topics
from walkman_msgs_py.qos import make_publisher, qos_for
from walkman_msgs_py.topics import message_class

pytestmark = pytest.mark.integration


@pytest.fixture()
def domain(monkeypatch: pytest.MonkeyPatch):
    domain_id, fd = allocate_domain_id()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain_id))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    yield domain_id, context
    context.try_shutdown()
    os.close(fd)


def lossless_publisher(node: Node, topic: topics.Topic):
    """A publisher with the topic's reliability/durability but KEEP_ALL history: the writer never
    overwrites an unacknowledged sample, so a recorder starved of CPU by other processes on the
    shared test machine still gets everything (the topic table's KEEP_LAST 10 would drop)."""
    profile = qos_for(topic)
    qos = rclpy.qos.QoSProfile(
        history=rclpy.qos.HistoryPolicy.KEEP_ALL,
        depth=1,
        reliability=profile.reliability,
        durability=profile.durability,
    )
    return node.create_publisher(message_class(topic.type), topic.name, qos)


def stamped(k: int) -> tuple[Clock, JointState]:
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = divmod(k * 1_000_000, 1_000_000_000)
    js = JointState(name=["LHipLat"], position=[k * 1e-3], velocity=[0.0], effort=[0.0])
    js.header.stamp = clock.clock
    return clock, js


def test_in_process_recording_with_latched_description(domain, tmp_path: pathlib.Path) -> None:
    _, context = domain
    talker = Node("talker", context=context)
    make_publisher(talker, topics.ROBOT_DESCRIPTION).publish(String(data="<robot name='walkman'/>"))
    clock_pub, js_pub = (
        lossless_publisher(talker, topics.CLOCK),
        lossless_publisher(talker, topics.JOINT_STATES),
    )
    output = tmp_path / "run.mcap"
    recorder = RecorderNode(
        context=context, parameter_overrides=[Parameter("output", value=str(output))]
    )
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(talker)
    executor.add_node(recorder)
    deadline = time.monotonic() + 20
    while js_pub.get_subscription_count() < 1 and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
    for k in range(1, 301):
        clock, js = stamped(k)
        clock_pub.publish(clock)
        js_pub.publish(js)
        if k == 1:  # volatile: only samples sent after the reader side matched are delivered
            assert js_pub.wait_for_all_acked(Duration(seconds=10)) and clock_pub.wait_for_all_acked(
                Duration(seconds=10)
            )
        executor.spin_once(timeout_sec=0.001)
    end = time.monotonic() + 10  # a lost sample is repaired at the next heartbeat (seconds)
    while time.monotonic() < end and recorder.recorder.received < 2 * 300 + 1:  # + the description
        executor.spin_once(timeout_sec=0.01)
    recorder.recorder.close()
    executor.shutdown()
    recorder.destroy_node()
    talker.destroy_node()
    with AnyReader([output]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections if c.msgcount}
        assert (
            counts["/robot_description"] == 1
        )  # transient local: published before the recorder existed
        got = [
            round(reader.deserialize(raw, c.msgtype).position[0] * 1e3)
            for c, _, raw in reader.messages()
            if c.topic == "/joint_states"
        ]
        assert counts["/joint_states"] == 300 and counts["/clock"] == 300, sorted(
            set(range(1, 301)) - set(got)
        )
        times = [t for c, t, _ in reader.messages() if c.topic == "/joint_states"]
        assert times == [k * 1_000_000 for k in range(1, 301)]  # header stamps, not receive time


def start_recorder(group: ProcessGroup, output: pathlib.Path, chunk_size: int = 64 * 1024):
    argv = [
        sys.executable,
        "-m",
        "walkman_locomotion.nodes.recorder_node",
        "--ros-args",
        "-r",
        "__node:=recorder",
        "-p",
        f"output:={output}",
        "-p",
        f"chunk_size:={chunk_size}",
    ]
    return group.start(
        NodeSpec("recorder", argv, ready_line=READY, death_signal=signal.SIGTERM), 30
    )


def publish_ticks(context, n: int, rate: float = 1000.0) -> int:
    """Publish n ticks of /clock + /joint_states at about `rate` Hz once the recorder is matched."""
    node = Node("ticker", context=context)
    clock_pub, js_pub = (
        lossless_publisher(node, topics.CLOCK),
        lossless_publisher(node, topics.JOINT_STATES),
    )
    deadline = time.monotonic() + 20
    while (
        js_pub.get_subscription_count() < 1 or clock_pub.get_subscription_count() < 1
    ) and time.monotonic() < deadline:
        time.sleep(0.01)
    t0 = time.perf_counter()
    for k in range(1, n + 1):
        clock, js = stamped(k)
        clock_pub.publish(clock)
        js_pub.publish(js)
        if k == 1:  # every matched reader acknowledged: the recorder receives from here on
            assert js_pub.wait_for_all_acked(Duration(seconds=10)) and clock_pub.wait_for_all_acked(
                Duration(seconds=10)
            )
        if (ahead := t0 + k / rate - time.perf_counter()) > 0:
            time.sleep(ahead)
    assert js_pub.wait_for_all_acked(Duration(seconds=20)) and clock_pub.wait_for_all_acked(
        Duration(seconds=20)
    )
    node.destroy_node()
    return n


def test_recorder_process_records_everything_at_1khz_and_finalizes_on_sigint(
    domain, tmp_path: pathlib.Path
) -> None:
    domain_id, context = domain
    output = tmp_path / "run.mcap"
    with ProcessGroup(tmp_path / "logs", node_environment(domain_id, tmp_path / "ros")) as group:
        start_recorder(group, output)
        n = publish_ticks(context, 3000)
        time.sleep(0.5)
        codes = group.stop_all()
    assert codes == {"recorder": 0}
    assert is_complete(output)
    with AnyReader([output]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections if c.msgcount}
    assert counts == {"/clock": n, "/joint_states": n}, (
        tmp_path / "logs" / "recorder.log"
    ).read_text()


def test_a_killed_recorder_leaves_a_readable_file(domain, tmp_path: pathlib.Path) -> None:
    domain_id, context = domain
    output = tmp_path / "run.mcap"
    with ProcessGroup(tmp_path / "logs", node_environment(domain_id, tmp_path / "ros")) as group:
        node = start_recorder(group, output, chunk_size=16 * 1024)
        publish_ticks(context, 2000)
        time.sleep(1.0)
        os.kill(node.pid, signal.SIGKILL)
        assert group.stop_all() == {"recorder": -signal.SIGKILL}
    assert not is_complete(output)
    partial = RunRecording(output)
    n = partial.counts().get("/joint_states", 0)
    assert n > 1000  # everything up to the last complete chunk
    assert list(partial.times("/joint_states")) == pytest.approx(
        [k * 1e-3 for k in range(1, n + 1)]
    )
    fixed = tmp_path / "fixed.mcap"
    recover_mcap(output, fixed)
    with AnyReader([fixed]) as reader:
        assert {c.topic: c.msgcount for c in reader.connections}["/joint_states"] == n
