"""The sim bridge node in its own process over real DDS, driven by an in-test rclpy command node.

Each test gets a private ROS domain (locked ids 101..232, shared with the other integration tests).
"""

from __future__ import annotations

import os
import signal
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import walkman_description as wd
from walkman_locomotion.orchestrator.processes import (
    NodeProcess,
    NodeSpec,
    ProcessGroup,
    allocate_domain_id,
    node_environment,
)
from walkman_msgs_py import topics
from walkman_msgs_py.records import JointCommandRecord
from walkman_sim_bridge.config import SimConfig
from walkman_sim_bridge.simulator import MujocoSimulator

pytestmark = pytest.mark.integration

PY = sys.executable
NAMES = wd.joint_names("lower_body")
Q0 = np.array(list(wd.standing_posture("lower_body").values()))
MS = 1_000_000  # [ns] one control tick at 1 kHz


@pytest.fixture
def ros(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[tuple[ProcessGroup, Any]]:
    """(process group, rclpy context) on a private domain."""
    import rclpy

    domain, fd = allocate_domain_id(lo=101, hi=232)
    env = node_environment(domain, tmp_path / "ros_log")
    for key in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_LOG_DIR"):
        monkeypatch.setenv(key, env[key])
    monkeypatch.delenv("ROS_LOCALHOST_ONLY", raising=False)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    try:
        with ProcessGroup(tmp_path / "logs", env) as group:
            yield group, context
    finally:
        rclpy.try_shutdown(context=context)
        os.close(fd)


def start_bridge(group: ProcessGroup, **params: Any) -> NodeProcess:
    """The bridge as `python -m walkman_sim_bridge.node --ros-args -p k:=v ...`."""
    argv = [PY, "-m", "walkman_sim_bridge.node", "--ros-args"]
    for key, value in params.items():
        argv += ["-p", f"{key}:={str(value).lower() if isinstance(value, bool) else value}"]
    spec = NodeSpec("sim_bridge", argv, ready_line="SIM_BRIDGE READY", death_signal=signal.SIGKILL)
    return group.start(spec, ready_timeout=60.0)


class Commander:
    """In-test node: records /joint_states and /clock, answers states through `answer(stamp_ns)`."""

    def __init__(self, context: Any, answer: Callable[[int], Any | None]) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        from walkman_msgs_py import topics
        from walkman_msgs_py.qos import make_publisher, make_subscription

        self.node = rclpy.create_node("commander", context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.publisher = make_publisher(self.node, topics.JOINT_COMMAND)
        self.states: list[Any] = []
        self.clock: list[int] = []
        self.answered: set[int] = set()
        self._answer = answer
        make_subscription(self.node, topics.JOINT_STATES, self._on_state)
        make_subscription(self.node, topics.CLOCK, lambda m: self.clock.append(_ns(m.clock)))

    def _on_state(self, msg: Any) -> None:
        self.states.append(msg)
        stamp = _ns(msg.header.stamp)
        if stamp in self.answered:
            return  # a start-up re-publication of a state already answered
        reply = self._answer(stamp)
        if reply is not None:
            self.answered.add(stamp)
            self.publisher.publish(reply)

    def spin(self, seconds: float, until: Callable[[], bool] = lambda: False) -> None:
        """Spin for `seconds` or until `until()`."""
        end = time.monotonic() + seconds
        while time.monotonic() < end and not until():
            self.executor.spin_once(timeout_sec=0.01)

    def stamps(self) -> list[int]:
        """Distinct /joint_states stamps in arrival order [ns]."""
        return list(dict.fromkeys(_ns(m.header.stamp) for m in self.states))


def _ns(stamp: Any) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def command(stamp_ns: int, q: np.ndarray = Q0, names: tuple[str, ...] = NAMES) -> Any:
    """A walkman_msgs/JointCommand holding `q` with a stiff PD."""
    from walkman_msgs.msg import JointCommand

    msg = JointCommand()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    n = len(names)
    msg.name = list(names)
    msg.position, msg.velocity, msg.effort = [float(x) for x in q[:n]], [0.0] * n, [0.0] * n
    msg.kp, msg.kd = [2000.0] * n, [80.0] * n
    return msg


def record_of(msg: Any) -> JointCommandRecord:
    """The command a message stands for (names already in model order)."""
    return JointCommandRecord(
        _ns(msg.header.stamp) / 1e9,
        tuple(msg.name),
        np.array(msg.position),
        np.array(msg.velocity),
        np.array(msg.effort),
        np.array(msg.kp),
        np.array(msg.kd),
    )


def test_lockstep_advances_exactly_one_tick_per_answer(ros: tuple[ProcessGroup, Any]) -> None:
    group, context = ros
    bridge = start_bridge(group, mode="lockstep", expected_subscribers=1, publish_ground_truth=True)
    n_answers = 25
    cmdr = Commander(context, lambda s: command(s) if s < n_answers * MS else None)
    cmdr.spin(60.0, until=lambda: len(cmdr.answered) == n_answers)
    assert len(cmdr.answered) == n_answers, bridge.tail()
    cmdr.spin(1.5)  # nothing more may come: the 25th answer gave state 25, which is unanswered
    assert cmdr.stamps() == [k * MS for k in range(n_answers + 1)], (cmdr.stamps(), bridge.tail())
    ticks = [_ns(m.header.stamp) for m in cmdr.states]
    # only tick 0 and the unanswered last state repeat (again every startup_republish s)
    assert all(ticks.count(k * MS) == 1 for k in range(1, n_answers))
    clock = sorted(set(cmdr.clock))  # keep-last-1 by contract: a reader may skip some
    assert set(clock) <= {k * MS for k in range(n_answers + 1)} and clock[-1] == n_answers * MS

    stale = command(3 * MS)  # an old stamp is ignored ...
    cmdr.publisher.publish(stale)
    cmdr.spin(0.5)
    assert cmdr.stamps()[-1] == n_answers * MS
    cmdr.publisher.publish(command(n_answers * MS))  # ... the right one advances one tick
    cmdr.spin(5.0, until=lambda: cmdr.stamps()[-1] == (n_answers + 1) * MS)
    cmdr.spin(0.3)
    assert cmdr.stamps()[-1] == (n_answers + 1) * MS

    last = cmdr.states[-1]
    assert tuple(last.name) == NAMES and len(last.position) == len(NAMES)
    assert np.allclose(last.position, Q0, atol=0.05)
    assert bridge.stop() == 0
    assert "TICKSTATS node=sim_bridge" in bridge.tail() and f"n={n_answers + 1}" in bridge.tail()


def test_lockstep_rejects_a_nan_command_and_keeps_the_last_good_one(
    ros: tuple[ProcessGroup, Any],
) -> None:
    group, context = ros
    bridge = start_bridge(group, mode="lockstep", expected_subscribers=1)
    q_wave = [Q0 + 0.02 * np.sin(0.3 * k) for k in range(40)]
    sent: dict[int, Any] = {}

    def answer(stamp: int) -> Any | None:
        k = stamp // MS
        if k >= 30:
            return None
        if k == 10:
            msg = command(stamp, q_wave[k])
            msg.position[4] = float("nan")
        elif k == 11:
            msg = command(stamp, q_wave[k], names=NAMES[:-1])  # a joint missing
        else:
            msg = command(stamp, q_wave[k])
        sent[k] = msg
        return msg

    cmdr = Commander(context, answer)
    cmdr.spin(60.0, until=lambda: len(cmdr.stamps()) == 31)
    cmdr.spin(0.3)
    assert cmdr.stamps() == [k * MS for k in range(31)], bridge.tail()
    tail = bridge.tail(40)
    rejected = [line for line in tail.splitlines() if "rejected /joint_command" in line]
    assert len(rejected) == 1, tail  # the second rejection, 1 ms later, is rate-limited
    assert "non-finite" in rejected[0] and "joint_command.q_ref" in rejected[0]

    # The same run in-process: rejected commands mean "hold the last good one" (None).
    sim = MujocoSimulator(SimConfig())
    sim.reset()
    replica = [sim.step(None if k in (10, 11) else record_of(sent[k])).joints.q for k in range(30)]
    received = {_ns(m.header.stamp) // MS: np.array(m.position) for m in cmdr.states}
    for k in range(30):
        assert np.array_equal(received[k + 1], replica[k]), f"tick {k + 1} differs"
    assert bridge.stop() == 0


def test_lockstep_command_delay_applies_the_answer_to_the_state_before(
    ros: tuple[ProcessGroup, Any],
) -> None:
    """command_delay 1: the step from state k applies the answer to state k-1 (the first two the
    answer to state 0); a state never answered (lost) is replaced by the later state's answer."""
    group, context = ros
    bridge = start_bridge(group, mode="lockstep", expected_subscribers=1, command_delay=1)
    q_wave = [Q0 + 0.02 * np.sin(0.3 * k) for k in range(40)]
    sent: dict[int, Any] = {}

    def answer(stamp: int) -> Any | None:
        k = stamp // MS
        if k >= 30 or k == 12:  # state 12 is never answered
            return None
        sent[k] = command(stamp, q_wave[k])
        return sent[k]

    cmdr = Commander(context, answer)
    cmdr.spin(60.0, until=lambda: len(cmdr.stamps()) == 32)
    cmdr.spin(0.3)  # the answer to state 29 made state 31, the last
    assert cmdr.stamps() == [k * MS for k in range(32)], bridge.tail()
    applied = {0: 0, 1: 0, 13: 13, 14: 13} | {k: k - 1 for k in range(2, 31) if k not in (13, 14)}
    sim = MujocoSimulator(SimConfig())
    sim.reset()
    replica = [sim.step(record_of(sent[applied[k]])).joints.q for k in range(31)]
    received = {_ns(m.header.stamp) // MS: np.array(m.position) for m in cmdr.states}
    for k in range(31):
        assert np.array_equal(received[k + 1], replica[k]), f"tick {k + 1} differs"
    assert bridge.stop() == 0


def test_lockstep_publishes_an_unanswered_state_again(ros: tuple[ProcessGroup, Any]) -> None:
    """A state whose answer does not come within startup_republish (a best-effort reader lost
    it) is published again; its answer then advances the loop."""
    group, context = ros
    bridge = start_bridge(group, mode="lockstep", expected_subscribers=1, startup_republish=0.3)
    seen: dict[int, int] = {}

    def answer(stamp: int) -> Any | None:
        k = stamp // MS
        seen[k] = seen.get(k, 0) + 1
        return None if k >= 20 or (k == 12 and seen[k] == 1) else command(stamp)

    cmdr = Commander(context, answer)
    cmdr.spin(60.0, until=lambda: len(cmdr.stamps()) == 21)
    cmdr.spin(0.2)
    assert cmdr.stamps() == [k * MS for k in range(21)], bridge.tail()
    assert seen[12] == 2 and all(seen[k] == 1 for k in range(1, 12)), seen
    assert "publishing the state again" in bridge.tail(40)
    assert bridge.stop() == 0


def test_realtime_without_commands_enters_damping_and_leaves_on_commands(
    ros: tuple[ProcessGroup, Any],
) -> None:
    group, context = ros
    bridge = start_bridge(
        group, mode="realtime", expected_subscribers=0, command_timeout=0.2, duration=4.0
    )
    cmdr = Commander(context, lambda s: None)
    cmdr.spin(30.0, until=lambda: "damping mode" in bridge.tail())
    assert "no valid /joint_command for 0.2 s: damping mode" in bridge.tail(), bridge.tail()
    end = time.monotonic() + 0.5
    while time.monotonic() < end:  # commands at ~100 Hz: stamps do not matter in realtime
        cmdr.publisher.publish(command(0))
        cmdr.spin(0.01)
    cmdr.spin(30.0, until=lambda: bridge.exit_code() is not None)
    assert bridge.exit_code() == 0, bridge.tail()
    tail = bridge.tail(40)
    entered, left = (
        tail.count("s: damping mode"),
        tail.count("commands resumed: leaving damping mode"),
    )
    assert left >= 1 and entered == left + 1, tail  # logged per transition; ends in damping

    assert "PROGRESS sim_time=" in tail and "TICKSTATS node=sim_bridge" in tail
    cmdr.spin(0.5)
    assert cmdr.stamps()[-1] == 4000 * MS  # the last tick reached the reader before exit


def test_node_drives_an_injected_simulator_in_process(ros: tuple[ProcessGroup, Any]) -> None:
    """The node adapts the simulator it is given; `advance` is one tick (no DDS peer needed)."""
    from rclpy.parameter import Parameter

    from walkman_sim_bridge.node import SimBridgeNode

    _, context = ros
    sim = MujocoSimulator(SimConfig(control_rate=500.0, physics_rate=1000.0))
    overrides = [Parameter("expected_subscribers", Parameter.Type.INTEGER, 0)]
    node = SimBridgeNode(simulator=sim, context=context, parameter_overrides=overrides)
    try:
        assert node.sim is sim and node.msgs.stamp_ns == 0
        good = command(0)
        assert node.advance([good]) and node.msgs.stamp_ns == 2 * MS  # 500 Hz ticks
        nan = command(2 * MS)
        nan.kd[0] = float("nan")
        assert node.advance([good, nan])  # the newest valid one of a tick is applied
        assert node.advance([nan])  # rejected: the last good one is held
        from rclpy.serialization import deserialize_message
        from sensor_msgs.msg import JointState

        data = dict((t.name, d) for t, d in node.msgs.payloads())[topics.JOINT_STATES.name]
        position = deserialize_message(data, JointState).position
        assert sim.tick == 3 and np.array_equal(position, sim.data.qpos[7:])
    finally:
        node.destroy_node()
