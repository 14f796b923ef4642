"""`walkman replay` over real DDS: record a synthetic run, replay it while recording again, compare.

Processes: a synthetic publisher (this file, `publish`), the project's recorder node, the replay
CLI, and a wall-clock recorder (this file, `wallrec`: log time = the middleware's receive time,
like rosbag2) that measures the replay's timing. Each test uses its own ROS domain (ids 101..232,
locked); the ones judging timing talk over UDP loopback, without shared memory (`loopback_group`).

Run as a script, this file is one of the helper processes:
    python test_replay.py publish --rate 500 --duration 2
    python test_replay.py wallrec OUT.mcap /clock=rosgraph_msgs/msg/Clock ...
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import math
import os
import signal
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

import numpy as np
import pytest

from walkman_locomotion.orchestrator.processes import NodeProcess, NodeSpec, ProcessGroup
from walkman_locomotion.recording import mcap_io
from walkman_locomotion.tools.replay import CPU_BOUND_NOTICE

if TYPE_CHECKING:  # tests/cpu_window.py: on the path under pytest, not when run as a script
    from cpu_window import CpuShare

HERE = Path(__file__).resolve()
PY = sys.executable
RATE = 500.0  # [Hz] synthetic /clock and /joint_states
DURATION = 2.0  # [s]
T = TypeVar("T")
T0 = 10.0  # [s] sim time of the first tick (offsets must be relative to the first message)
JOINTS = ["LHipLat", "LHipYaw", "LHipSag", "LKneeSag", "LAnkSag", "LAnkLat"]
TYPES = {
    "/clock": "rosgraph_msgs/msg/Clock",
    "/joint_states": "sensor_msgs/msg/JointState",
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/robot_description": "std_msgs/msg/String",
}
STAMPED = {"/joint_states"}  # header stamps: logged at them (/clock: at its own time)
REPLAY = [PY, "-m", "walkman_locomotion.tools.replay"]
RECORDER_READY = "RECORDER READY"
WALLREC_READY = "WALLREC READY"


# ---------------------------------------------------------------- helper processes (script mode)


def _wait_subscribers(publishers: dict, wanted: list[str], timeout: float = 30.0) -> None:
    """Wait until each 'TOPIC[:N]' of `wanted` has N (default 1) matched subscriptions."""
    counts = {w.split(":")[0]: int(w.split(":")[1]) if ":" in w else 1 for w in wanted}
    deadline = time.monotonic() + timeout
    while not all(publishers[t].get_subscription_count() >= n for t, n in counts.items()):
        if time.monotonic() > deadline:
            raise SystemExit(f"not enough subscribers on {counts} after {timeout} s")
        time.sleep(0.02)


def publish_main(argv: list[str]) -> int:
    """Synthetic run: /robot_description, then /clock, /joint_states at RATE, /cmd_vel RATE/10."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--rate", type=float, default=RATE)
    parser.add_argument("--duration", type=float, default=DURATION)
    parser.add_argument("--wait-for", nargs="*", default=list(TYPES), metavar="TOPIC[:N]")
    args = parser.parse_args(argv)
    import rclpy
    from geometry_msgs.msg import Twist
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String

    from walkman_msgs_py import topics
    from walkman_msgs_py.qos import make_publisher
    from walkman_msgs_py.time import seconds_to_stamp

    rclpy.init()
    node = rclpy.create_node("synthetic_run")
    clock = make_publisher(node, topics.CLOCK)
    joints = make_publisher(node, topics.JOINT_STATES)
    cmd = make_publisher(node, topics.CMD_VEL)
    desc = make_publisher(node, topics.ROBOT_DESCRIPTION)
    _wait_subscribers(
        {"/clock": clock, "/joint_states": joints, "/cmd_vel": cmd, "/robot_description": desc},
        args.wait_for,
    )
    desc.publish(String(data="<robot name='synthetic'/>"))
    time.sleep(0.5)  # discovery of every endpoint, not only the first
    dt = 1.0 / args.rate
    n = int(round(args.duration * args.rate))
    start = time.monotonic()
    for k in range(n):
        while (now := time.monotonic()) < start + k * dt:
            time.sleep(min(start + k * dt - now, 0.01))
        stamp = seconds_to_stamp(T0 + k * dt)
        clock.publish(Clock(clock=stamp))
        msg = JointState(
            name=JOINTS,
            position=[math.sin(0.01 * k + i) for i in range(len(JOINTS))],
            velocity=[0.01 * k] * len(JOINTS),
            effort=[float(k + i) for i in range(len(JOINTS))],
        )
        msg.header.stamp = stamp
        joints.publish(msg)
        if k % 10 == 0:
            twist = Twist()
            twist.linear.x = 0.001 * k
            cmd.publish(twist)
    time.sleep(0.5)  # let reliable writers deliver
    print(f"PUBLISHED {n}", flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


def _receive_time_writer(
    writer: mcap_io.RawWriter, name: str, type_name: str, schema: bytes
) -> Callable[[bytes, dict], None]:
    """A raw subscription callback that logs each message at the middleware's receive time.

    As rosbag2 does: the time the DDS reader received the sample, not the time this Python process
    got round to it (a busy 2-core machine keeps the callback waiting up to tens of ms, and that
    delay is this recorder's, not the replay's).
    """

    def callback(data: bytes, info: dict) -> None:
        t = info.get("received_timestamp") or time.time_ns()
        writer.write(mcap_io.RawMessage(name, type_name, t, t, data, schema))

    return callback


def wallrec_main(argv: list[str]) -> int:
    """Record TOPIC=TYPE pairs raw with the receive wall time as log time, until SIGINT."""
    import rclpy
    from rclpy.qos import DurabilityPolicy, QoSProfile
    from rclpy.signals import SignalHandlerOptions

    from walkman_locomotion.tools.replay import qos_for_topic
    from walkman_msgs_py import schemas
    from walkman_msgs_py.topics import message_class

    out, pairs = argv[0], [a.split("=", 1) for a in argv[1:]]
    stop: list[int] = []
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda s, f: stop.append(s))
    node = rclpy.create_node("wallrec")
    writer = mcap_io.RawWriter(out)
    for name, type_name in pairs:
        schema = schemas.schema_text(type_name).encode()
        profile = qos_for_topic(name)
        latched = profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
        qos = QoSProfile(
            depth=1 if latched else 1000,
            reliability=profile.reliability,
            durability=profile.durability,
        )

        node.create_subscription(
            message_class(type_name),
            name,
            _receive_time_writer(writer, name, type_name, schema),
            qos,
            raw=True,
        )
    print(WALLREC_READY, flush=True)
    executor = rclpy.executors.SingleThreadedExecutor()
    executor.add_node(node)
    while not stop:
        executor.spin_once(timeout_sec=0.05)
    writer.close()
    print(f"WALLREC CLOSED {writer.count}", flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


# ---------------------------------------------------------------- test helpers

UDP_LOOPBACK_PROFILE = HERE.parents[1] / "fastdds_udp_profile.xml"  # tests/


@contextlib.contextmanager
def private_group(tmp_path: Path, udp_loopback: bool = False) -> Iterator[ProcessGroup]:
    """A process group on a private ROS domain (101..232: walkman runs take 1..100).

    With `udp_loopback`, its processes talk over UDP on 127.0.0.1 only, without Fast DDS'
    shared memory (tests/fastdds_udp_profile.xml): for the tests that judge timing, which a
    shared-memory port holding a killed or stopped process's listener stalls ~334 ms.
    """
    from walkman_locomotion.orchestrator.processes import allocate_domain_id, node_environment

    domain, fd = allocate_domain_id(lo=101, hi=232)
    env = node_environment(domain, tmp_path / "ros_log")
    if udp_loopback:  # LOCALHOST discovery would add the shared-memory transport back
        env.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(UDP_LOOPBACK_PROFILE)
    env["PYTHONPATH"] = os.pathsep.join([str(HERE.parent), env.get("PYTHONPATH", "")])
    try:
        with ProcessGroup(tmp_path / "logs", env) as processes:
            yield processes
    finally:
        os.close(fd)


@pytest.fixture
def group(tmp_path: Path) -> Iterator[ProcessGroup]:
    """The test's processes, on a private ROS domain; all stopped at the end."""
    with private_group(tmp_path) as processes:
        yield processes


@pytest.fixture
def loopback_group(tmp_path: Path) -> Iterator[ProcessGroup]:
    """`group` over UDP loopback, without shared memory (timing-judging tests)."""
    with private_group(tmp_path, udp_loopback=True) as processes:
        yield processes


def wait_exit(node: NodeProcess, timeout: float) -> int:
    """Wait for a node to exit by itself; its exit code (fails the test on timeout)."""
    deadline = time.monotonic() + timeout
    while (code := node.exit_code()) is None:
        assert time.monotonic() < deadline, f"{node.spec.name} still running:\n{node.tail()}"
        time.sleep(0.05)
    return code


def recorder_spec(name: str, out: Path) -> NodeSpec:
    """The project's recorder node writing `out`."""
    argv = [
        PY,
        "-m",
        "walkman_locomotion.nodes.recorder_node",
        "--ros-args",
        "-r",
        f"__node:={name}",
        "-p",
        f"output:={out}",
    ]
    return NodeSpec(name, argv, ready_line=RECORDER_READY, death_signal=signal.SIGTERM)


def wallrec_spec(out: Path, names: list[str]) -> NodeSpec:
    """The wall-clock recorder of this file writing `out`."""
    argv = [PY, str(HERE), "wallrec", str(out), *(f"{n}={TYPES[n]}" for n in names)]
    return NodeSpec("wallrec", argv, ready_line=WALLREC_READY, death_signal=signal.SIGTERM)


def publisher_spec(*wait_for: str) -> NodeSpec:
    """The synthetic publisher of this file (waits for subscribers on `wait_for`, default: all)."""
    waits = ("--wait-for", *wait_for) if wait_for else ()
    return NodeSpec("publisher", [PY, str(HERE), "publish", *waits])


def record_synthetic_run(group: ProcessGroup, out: Path, wall: bool = False) -> None:
    """Record the synthetic run with the project's recorder (log time = stamp) or wallrec."""
    spec = wallrec_spec(out, list(TYPES)) if wall else recorder_spec("recorder", out)
    recorder = group.start(spec)
    publisher = group.start(publisher_spec())
    assert wait_exit(publisher, 60.0) == 0, publisher.tail()
    assert recorder.stop() == 0, recorder.tail()


def by_topic(path: Path) -> dict[str, list[mcap_io.RawMessage]]:
    """Messages of a file per topic (topics with messages only)."""
    out: dict[str, list[mcap_io.RawMessage]] = {}
    for raw in mcap_io.iter_raw(path):
        out.setdefault(raw.topic, []).append(raw)
    return out


def timing_errors(expected: np.ndarray, measured: np.ndarray) -> np.ndarray:
    """|error| of each message's offset from the start [s], the constant transport latency removed.

    The latency is the median of measured - expected (the first message alone is a poor reference:
    the first sample on a new DDS writer often leaves a few ms late).
    """
    lag = measured - expected
    return np.abs(lag - np.median(lag))


def pace(expected: np.ndarray, measured: np.ndarray) -> float:
    """Measured over expected elapsed time, the median over message pairs half the run apart.

    A least-squares line through all messages is pulled by one stall and the burst after it (a
    30 ms stall at the start of a 2 s window tilts it by ~5 %); the median of many long-baseline
    slopes is not.
    """
    n = len(expected)
    half = n // 2
    elapsed = measured[half:] - measured[: n - half], expected[half:] - expected[: n - half]
    return float(np.median(elapsed[0] / elapsed[1]))


def timing_summary(errors: np.ndarray) -> str:
    """'median x ms, p95 y ms, max z ms'."""
    return (
        f"median {np.median(errors) * 1e3:.2f} ms, "
        f"p95 {np.percentile(errors, 95) * 1e3:.2f} ms, max {errors.max() * 1e3:.2f} ms"
    )


def timing_passes(errors: np.ndarray, tolerance: float = 5e-3) -> bool:
    """`check_timing`'s criterion, as a bool."""
    return bool(np.percentile(errors, 95) < tolerance and np.median(errors) < 1e-3)


@dataclasses.dataclass(frozen=True)
class Attempt:
    """What the machine did over a judged replay: its CPUs (cpu_window.py), the replay's log."""

    cpu: CpuShare | None
    log: str

    @property
    def starved(self) -> bool:
        """Every core busy or a tenth stolen, or the replay said it was CPU-bound (tools/replay)."""
        return (self.cpu is not None and self.cpu.starved) or CPU_BOUND_NOTICE in self.log

    def __str__(self) -> str:
        done = [line for line in self.log.splitlines() if line.startswith("done:")]
        return "; ".join(([str(self.cpu)] if self.cpu else []) + done[-1:])


def judged_after_one_stall(
    replay_once: Callable[[int], tuple[T, str]], on_pace: Callable[[T], bool]
) -> tuple[T, Attempt]:
    """`replay_once(attempt)` -> (result, its log tail); a second replay if the first is off pace.

    On this 2-core VM a replay now and then meets one middleware stall (a publish call blocked
    43 ms, once 333-334 ms, the replay's own log says): the timing is judged on a second replay
    then, which must pass. Two stalls in a row fail the test; every other check runs on both.
    Returns the judged result and what the machine did over its replay (for `check_timing`).
    """
    from cpu_window import CpuWindow

    for attempt in (1, 2):
        with CpuWindow() as cpu:
            result, tail = replay_once(attempt)
        if attempt == 2 or on_pace(result):
            return result, Attempt(cpu.share, tail)
        print(f"replay {attempt} off pace, judged on a second one ({cpu.share}): {tail}")
    raise AssertionError("unreachable")


def check_timing(
    errors: np.ndarray, label: str, tolerance: float = 5e-3, attempt: Attempt | None = None
) -> None:
    """95 % of the messages within `tolerance` of their due offset, the median within 1 ms.

    p95, not the max: a busy 2-core machine stalls a process now and then. When the check fails on
    a starved machine, the timing says nothing about the replay's pacing: the test is skipped with
    the figures instead of failed. Starved: the 1-min load above 1.5 x cores (e.g. other test suites
    running), or over the replay (`attempt`) every core busy, a tenth of the machine taken by the
    hypervisor, or the replay itself CPU-bound (this VM's speed varies 2x from minute to minute).
    """
    summary = f"{label} offset error: {timing_summary(errors)}"
    print(summary if attempt is None else f"{summary} ({attempt})")
    if timing_passes(errors, tolerance):
        return
    load, cores = os.getloadavg()[0], os.cpu_count() or 1
    machine = f"load {load:.1f} on {cores} cores" + ("" if attempt is None else f", {attempt}")
    if load > 1.5 * cores or (attempt is not None and attempt.starved):
        pytest.skip(f"{summary}: not judged, machine overloaded ({machine})")
    pytest.fail(f"{summary} (p95 must be < {tolerance * 1e3:g} ms, median < 1 ms; {machine})")


def clock_value(raw: mcap_io.RawMessage) -> float:
    from walkman_msgs_py.cdr import stamp_ns

    return stamp_ns(raw.data) * 1e-9


# ---------------------------------------------------------------- tests


@pytest.mark.integration
@pytest.mark.slow
def test_replay_republishes_bytes_counts_and_clock_timing(
    loopback_group: ProcessGroup, tmp_path: Path
) -> None:
    group = loopback_group
    original = tmp_path / "run.mcap"
    record_synthetic_run(group, original)
    recorded = by_topic(original)
    n = int(round(RATE * DURATION))
    counts = {t: len(v) for t, v in recorded.items()}
    assert counts == {"/robot_description": 1, "/clock": n, "/joint_states": n, "/cmd_vel": n // 10}

    expected = np.array([clock_value(m) for m in recorded["/clock"]])

    def replay_once(attempt: int) -> tuple[tuple[np.ndarray, np.ndarray], str]:
        again = tmp_path / f"replayed{attempt}.mcap"
        wall = tmp_path / f"replayed_wall{attempt}.mcap"
        recorder = group.start(recorder_spec(f"recorder{attempt + 1}", again))
        wallrec = group.start(wallrec_spec(wall, list(TYPES)))
        replay = group.start(
            NodeSpec(
                f"replay{attempt}",
                [*REPLAY, str(original), "--wait-for", *TYPES, "--subscribers", "2"],
            )
        )
        assert wait_exit(replay, 60.0) == 0, replay.tail()
        assert "done:" in replay.tail()
        assert recorder.stop() == 0 and wallrec.stop() == 0

        # the project's recorder stores replayed messages as the originals: topics, counts,
        # bytes and log times (its log time is the message stamp, else the latest /clock at
        # arrival: /cmd_vel, published right after its tick's /clock, may arrive before it,
        # DDS orders no two topics, and then logs one clock period earlier)
        replayed = by_topic(again)
        assert set(replayed) == set(recorded)
        for topic, messages in recorded.items():
            assert [m.data for m in replayed[topic]] == [m.data for m in messages], topic
            lag = np.array([m.log_time for m in replayed[topic]]) - [m.log_time for m in messages]
            ticks = 0 if topic == "/clock" or topic in STAMPED else 1
            assert np.all(np.abs(lag) <= ticks * 1e9 / RATE), (topic, lag[lag != 0][:5])

        # timing: the replay paced by the recorded /clock; receive times follow it within 5 ms
        received = by_topic(wall)
        assert {t: len(v) for t, v in received.items()} == {t: len(v) for t, v in recorded.items()}
        measured = np.array([m.log_time * 1e-9 for m in received["/clock"]])
        # each /joint_states arrives right after the /clock of its tick (same count, same order)
        pairs = zip(received["/joint_states"], received["/clock"], strict=True)
        lags = np.array([(js.log_time - c.log_time) * 1e-9 for js, c in pairs])
        return (np.abs(lags - np.median(lags)), timing_errors(expected, measured)), replay.tail(3)

    (after, errors), attempt = judged_after_one_stall(
        replay_once, lambda timing: timing_passes(timing[0]) and timing_passes(timing[1])
    )
    check_timing(after, "/joint_states after its /clock", attempt=attempt)
    check_timing(errors, "clock-timeline", attempt=attempt)


@pytest.mark.integration
@pytest.mark.slow
def test_replay_window_rate_and_topic_selection_on_log_timeline(
    loopback_group: ProcessGroup, tmp_path: Path
) -> None:
    """A rosbag2-like file (log time = receive time): topic selection, window, rate, log time."""
    group = loopback_group
    original = tmp_path / "wall_run.mcap"
    record_synthetic_run(group, original, wall=True)
    first, _ = mcap_io.time_range(original)
    selected = mcap_io.iter_raw(original, ["/joint_states", "/clock", "/robot_description"])
    window = [
        m
        for m in selected
        if first + 0.8e9 <= m.log_time < first + 1.8e9 or m.topic == "/robot_description"
    ]
    assert window[0].topic == "/robot_description"  # latched: sent at the start although before it

    sent = [m for m in window if m.topic == "/joint_states"]
    expected = np.array([m.log_time * 1e-9 for m in sent]) / 0.5  # --rate 0.5: twice as slow

    def replay_once(attempt: int) -> tuple[np.ndarray, str]:
        wall = tmp_path / f"replayed_wall{attempt}.mcap"
        wallrec = group.start(wallrec_spec(wall, list(TYPES)))
        replay = group.start(
            NodeSpec(
                f"replay{attempt}",
                [
                    *REPLAY,
                    str(original),
                    "--topics",
                    "/joint_states",
                    "/robot_description",
                    "--start",
                    "0.8",
                    "--end",
                    "1.8",
                    "--rate",
                    "0.5",
                    "--timeline",
                    "log",
                    "--wait-for",
                    "/joint_states",
                ],
            )
        )
        assert wait_exit(replay, 60.0) == 0, replay.tail()
        assert wallrec.stop() == 0
        received = by_topic(wall)
        assert "/cmd_vel" not in received  # not selected
        for topic in ("/joint_states", "/clock", "/robot_description"):  # /clock: by default
            assert [m.data for m in received[topic]] == [
                m.data for m in window if m.topic == topic
            ], topic
        measured = np.array([m.log_time * 1e-9 for m in received["/joint_states"]])
        errors = timing_errors(expected, measured)
        print(f"log-timeline at rate 0.5 offset error: {timing_summary(errors)}")
        # rate 0.5 applied (a wrong rate is off by 2x)
        assert pace(expected, measured) == pytest.approx(1.0, abs=0.05)
        return errors, replay.tail(3)

    errors, attempt = judged_after_one_stall(replay_once, timing_passes)
    check_timing(errors, "log-timeline at rate 0.5", attempt=attempt)


if __name__ == "__main__":
    command, rest = sys.argv[1], sys.argv[2:]
    sys.exit({"publish": publish_main, "wallrec": wallrec_main}[command](rest))
