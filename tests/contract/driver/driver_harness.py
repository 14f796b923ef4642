"""Harness of the driver contract suite: start a driver process on a private ROS domain and watch
it from an in-process probe node (its own rclpy context, spun in a background thread).

The probe records every sensor message with its wall receive time and can answer each
/joint_states with a command (a `responder`), like a controller would.
"""

from __future__ import annotations

import array
import bisect
import math
import os
import shlex
import signal
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import walkman_description as wd
from walkman_locomotion.orchestrator.processes import set_parent_death_signal

CONTRACT_TOPICS = ("/clock", "/joint_states", "/imu", "/l_foot_ft", "/r_foot_ft")
OPTIONAL_TOPICS = ("/ground_truth/odom",)

DEFAULT_DRIVER_CMD = (
    "python -m walkman_sim_bridge.node --ros-args -p mode:=realtime -p publish_ground_truth:=false"
)


@dataclass(frozen=True)
class DriverOptions:
    """The suite's command-line options (see conftest.py)."""

    cmd: str
    variant: str
    rate: float  # [Hz] nominal control rate
    min_rate_fraction: float
    command_timeout: float  # [s] the driver's
    startup_timeout: float  # [s]


def driver_argv(cmd: str) -> list[str]:
    """Split the command; a leading 'python' means this interpreter."""
    argv = shlex.split(cmd)
    if argv and argv[0] in ("python", "python3"):
        argv[0] = sys.executable
    return argv


class DriverProcess:
    """The driver under test, in its own session (so teardown can stop all it started)."""

    def __init__(self, cmd: str, env: dict[str, str], log_path: Path) -> None:
        self.log_path = log_path
        self._argv, self._env = driver_argv(cmd), env
        self._log = log_path.open("wb")
        self.proc = self._start()

    def _start(self) -> subprocess.Popen:
        return subprocess.Popen(
            self._argv,
            env=self._env,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
            preexec_fn=set_parent_death_signal,  # a dying pytest takes the driver with it
        )

    def restart(self, between: Callable[[], None] = lambda: None) -> None:
        """Stop the driver, call `between`, start it again (same command, same log file).

        `between` runs once the old process is gone: a probe forgetting it there cannot take a
        message still in flight from the old driver for the new one's.
        """
        self.stop()
        between()
        self._log = self.log_path.open("ab")
        self.proc = self._start()

    def alive(self) -> bool:
        """True while the process runs."""
        return self.proc.poll() is None

    def cpu_seconds(self) -> float | None:
        """CPU time [s] so far of the processes of the driver's session (/proc), None without it.

        The session is the one the driver was started in: a shell wrapper and its children too.
        """
        total, found = 0, False
        for stat in Path("/proc").glob("[0-9]*/stat"):
            try:
                fields = stat.read_text().rsplit(")", 1)[1].split()  # after the command name
            except (OSError, IndexError):
                continue  # gone meanwhile
            if int(fields[3]) == self.proc.pid:  # state ppid pgrp session ... utime(11) stime(12)
                total, found = total + int(fields[11]) + int(fields[12]), True
        return total / os.sysconf("SC_CLK_TCK") if found else None

    def output(self) -> str:
        """Everything it printed so far."""
        self._log.flush()
        return self.log_path.read_text(errors="replace")

    def interrupt(self, timeout: float = 10.0) -> int | None:
        """SIGINT, then wait up to `timeout` [s]; the exit code or None if it is still running."""
        if self.alive():
            self.proc.send_signal(signal.SIGINT)
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            return None

    def stop(self) -> None:
        """SIGINT, then SIGTERM, then SIGKILL the driver's process group."""
        if self.alive() and self.interrupt(5.0) is None:
            for sig in (signal.SIGTERM, signal.SIGKILL):
                try:
                    os.killpg(self.proc.pid, sig)
                except ProcessLookupError:
                    break
                try:
                    self.proc.wait(3.0)
                    break
                except subprocess.TimeoutExpired:
                    continue
        self._log.close()


Responder = Callable[[Any], Any]
"""Stamp (builtin_interfaces/Time) of a /joint_states -> JointCommand to publish, or None."""


def cdr_stamp(data: bytes) -> tuple[int, int]:
    """(sec, nanosec) of a serialized message that starts with a std_msgs/Header.

    CDR: a 4-byte encapsulation header, then Header.stamp = int32 sec, uint32 nanosec.
    """
    little = data[1] == 1  # encapsulation id 0x0001 = CDR little endian
    return struct.unpack_from("<iI" if little else ">iI", data, 4)


class Probe:
    """A controller-like node: records sensors, optionally answers every state with a command.

    Subscriptions are raw: a callback only stores the bytes (and, for /joint_states, reads the
    stamp off them to answer), so the probe keeps up at 1 kHz while the test thread computes;
    messages are deserialized when a test asks for them.
    """

    def __init__(self, domain_id: int, autohold: bool = True) -> None:
        """Join `domain_id`; with `autohold`, answer from the first state on with a `HoldCommand`.

        Holding from the very first state matters: a realtime driver damps after its command
        timeout, and a robot that sank at start-up is no good for the standing checks.
        """
        import rclpy
        from builtin_interfaces.msg import Time
        from rclpy.context import Context
        from rclpy.experimental import EventsExecutor
        from rclpy.node import Node

        from walkman_msgs_py import topics
        from walkman_msgs_py.qos import qos_for

        context = Context()
        rclpy.init(context=context, domain_id=domain_id)
        node = Node("driver_contract_probe", context=context)
        self._lock = threading.Lock()
        self._buffers: dict[str, list[tuple[float, Any]]] = {
            t: [] for t in CONTRACT_TOPICS + OPTIONAL_TOPICS
        }
        self._first: dict[str, bytes] = {}
        self._classes = {n: topics.message_class(topics.TOPICS[n].type) for n in self._buffers}
        for name in CONTRACT_TOPICS + OPTIONAL_TOPICS:
            node.create_subscription(
                self._classes[name],
                name,
                lambda m, n=name: self._record(n, m),
                qos_for(topics.TOPICS[name]),
                raw=True,
            )
        self._time = Time
        self.command_publisher = node.create_publisher(
            topics.message_class(topics.JOINT_COMMAND.type),
            topics.JOINT_COMMAND.name,
            qos_for(topics.JOINT_COMMAND),
        )
        self.responder: Responder | None = None
        self.hold: HoldCommand | None = None
        self.sent: list[float] = []  # wall (monotonic) time of each answer published [s]
        self._last_arrival = 0.0  # wall (monotonic) time of the last message received [s]
        self._autohold = autohold
        self.context, self.node = context, node
        self._executor = EventsExecutor(context=context)  # less CPU per message than the default
        self._executor.add_node(node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        self._thread.start()

    def _spin(self) -> None:
        while self._running and self.context.ok():
            try:
                self._executor.spin_once(timeout_sec=0.05)
            except Exception:  # noqa: BLE001 - shutdown races end the thread
                if not self._running:
                    return
                raise

    def _record(self, name: str, data: bytes) -> None:
        now = self._last_arrival = time.monotonic()
        with self._lock:
            self._buffers[name].append((now, data))
            self._first.setdefault(name, data)
        if name == "/joint_states" and self._autohold and self.hold is None:
            self.hold = HoldCommand(self._decode(name, data))
            self.hold.publisher = self.command_publisher
            self.responder = self.hold
        responder = self.responder
        if name == "/joint_states" and responder is not None:
            sec, nanosec = cdr_stamp(data)
            cmd = responder(self._time(sec=sec, nanosec=nanosec))
            if cmd is not None:
                self.command_publisher.publish(cmd)
                self.sent.append(time.monotonic())

    def command_gap(self, since: float) -> float:
        """The longest wall time [s] without an answer from the probe between `since` and now.

        The probe answers each state as it arrives: a gap means its answers were late (this process
        starved, or the states came late), whatever a driver does.
        """
        sent = self.sent[bisect.bisect_left(self.sent, since) :]
        return float(np.diff([since, *sent, time.monotonic()]).max())

    def _decode(self, name: str, data: bytes) -> Any:
        from rclpy.serialization import deserialize_message

        return deserialize_message(data, self._classes[name])

    def forget(self, quiet: float = 0.2, longest: float = 3.0) -> None:
        """Forget the driver seen so far (before a restart): hold from the next first state.

        Called once the old driver is gone; waits first until no message arrived for `quiet` [s]
        (at most `longest` [s]), so a backlog of its messages still being delivered (a starved
        machine) cannot become the new driver's first state.
        """
        deadline = time.monotonic() + longest
        while time.monotonic() - self._last_arrival < quiet and time.monotonic() < deadline:
            time.sleep(0.02)
        self.responder = None
        with self._lock:
            self.hold = None
            self._first.clear()
            self.sent.clear()
            for buffer in self._buffers.values():
                buffer.clear()

    def first(self, name: str) -> Any:
        """The first message received on `name`, deserialized (None if none yet)."""
        with self._lock:
            data = self._first.get(name)
        return None if data is None else self._decode(name, data)

    def clear(self) -> None:
        """Drop the recorded messages."""
        with self._lock:
            for buffer in self._buffers.values():
                buffer.clear()

    def record(self, seconds: float) -> dict[str, list[tuple[float, Any]]]:
        """Messages received during the next `seconds` [s] of wall time, per topic."""
        self.clear()
        time.sleep(seconds)
        with self._lock:
            raw = {name: list(buffer) for name, buffer in self._buffers.items()}
        return {name: [(t, self._decode(name, d)) for t, d in msgs] for name, msgs in raw.items()}

    def wait_for(self, name: str, timeout: float, alive: Callable[[], bool] = lambda: True) -> bool:
        """Wait for a message on `name` (False at the timeout or once `alive()` is False)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and alive():
            with self._lock:
                if name in self._first:
                    return True
            time.sleep(0.05)
        with self._lock:
            return name in self._first

    def close(self) -> None:
        """Stop spinning, shut the executor and the context down: the probe leaves the domain.

        The executor's shutdown matters: without it the probe's DDS participant outlives `close`
        while anything still refers to the executor (a reference cycle with the garbage collector
        off), and a driver started next on the domain takes that ghost's subscription for its
        controller (it starts ticking before the real one is matched, then damps).
        """
        self._running = False
        self.responder = None
        self._thread.join(timeout=2.0)
        self._executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


# --- message helpers ------------------------------------------------------------------------------


def stamp_ns(msg: Any) -> int:
    """header.stamp (or Clock.clock) of a message [ns]."""
    s = msg.clock if hasattr(msg, "clock") else msg.header.stamp
    return int(s.sec) * 1_000_000_000 + int(s.nanosec)


def floats(seq: Any) -> np.ndarray:
    """A float64 numpy copy of a ROS float64[] field."""
    if isinstance(seq, array.array):
        return np.frombuffer(seq, dtype=np.float64).copy()
    return np.asarray(seq, dtype=float)


def xyz(m: Any) -> np.ndarray:
    """Point / Vector3 -> (3,)."""
    return np.array([m.x, m.y, m.z])


class HoldCommand:
    """Answer every state with a stiff PD to `q_ref` (default: the first measured posture).

    Attributes:
        names: joint names (the first state's order).  q_ref: (n,) [rad].  kp, kd: gains.
        bad: if set, a function tick -> a malformed command (or None) published after the good one.
    """

    def __init__(self, first_state: Any, kp: float = 3000.0, kd: float = 60.0) -> None:
        from walkman_msgs.msg import JointCommand

        self.names = tuple(first_state.name)
        n = len(self.names)
        self.q_ref = floats(first_state.position)
        self.kp, self.kd = kp, kd
        self.tick = 0
        self.bad: Callable[[int, Any], Any] | None = None
        self.publisher: Any = None
        msg = JointCommand()
        msg.name = list(self.names)
        msg.velocity = array.array("d", [0.0] * n)
        msg.effort = array.array("d", [0.0] * n)
        msg.kp = array.array("d", [kp] * n)
        msg.kd = array.array("d", [kd] * n)
        self._msg = msg

    def __call__(self, stamp: Any) -> Any:
        msg = self._msg
        msg.header.stamp = stamp
        msg.position = array.array("d", self.q_ref.tolist())
        self.tick += 1
        if self.bad is not None and self.publisher is not None:
            self.publisher.publish(msg)
            return self.bad(self.tick, stamp)
        return msg


def malformed_commands(names: tuple[str, ...], q: np.ndarray) -> list[tuple[str, Any]]:
    """(what, command) pairs a driver must reject: NaN, inf, bad lengths, unknown joints, gains."""
    from walkman_msgs.msg import JointCommand

    n = len(names)

    def make(**over: Any) -> Any:
        m = JointCommand()
        fields = {
            "name": list(names),
            "position": q.tolist(),
            "velocity": [0.0] * n,
            "effort": [0.0] * n,
            "kp": [3000.0] * n,
            "kd": [60.0] * n,
            **over,
        }
        m.name = fields.pop("name")
        for key, value in fields.items():
            setattr(m, key, array.array("d", value))
        return m

    nan_q = q.tolist()
    nan_q[0] = math.nan
    return [
        ("NaN position", make(position=nan_q)),
        ("inf effort", make(effort=[math.inf] + [0.0] * (n - 1))),
        ("NaN gains", make(kp=[math.nan] * n)),
        ("short arrays", make(position=q.tolist()[:-1])),
        ("unknown joint", make(name=["NoSuchJoint"] + list(names[1:]))),
        ("negative gain", make(kd=[-1.0] * n)),
    ]


# --- checks shared by the test modules ---------------------------------------------------------


def damping_lines(process: DriverProcess) -> int:
    """How many times the driver logged entering damping mode ("damping", not leaving it)."""
    lines = (line.lower() for line in process.output().splitlines())
    return sum(1 for line in lines if "damping" in line and not ("leav" in line or "resum" in line))


LOG_LAG = 0.5  # [s] a damping line can come from answers this long before a window's start


def require_no_damping(
    process: DriverProcess,
    before: int,
    what: str,
    probe: Probe | None = None,
    answers_since: float | None = None,
    command_timeout: float = 0.1,
) -> None:
    """Judge a holding window: the driver must not have dropped into damping since `before`.

    A correct realtime driver damps when commands reach it later than its `command_timeout`.
    Not judged (skipped) when the commands were late: measured, with the probe and `answers_since`
    (monotonic [s]) given, as a gap of at least half the timeout in the probe's own answers since
    then; or, answers on time but a starved machine (load average >= CPUs) delaying their
    delivery. Failed otherwise.
    """
    import pytest

    episodes = damping_lines(process) - before
    if episodes <= 0:
        return
    load, cpus = os.getloadavg()[0], os.cpu_count() or 1
    where = f"load {load:.1f} on {cpus} CPUs"
    gap = None if probe is None or answers_since is None else probe.command_gap(answers_since)
    if gap is not None and gap >= 0.5 * command_timeout:
        pytest.skip(
            f"{what}: the driver entered damping {episodes}x; the probe's own answers had a "
            f"{gap * 1e3:.0f} ms gap (command timeout {command_timeout * 1e3:.0f} ms: late "
            f"commands, {where}); not judged"
        )
    answers = "" if gap is None else f" (probe answers on time: longest gap {gap * 1e3:.0f} ms)"
    if load >= cpus:
        pytest.skip(
            f"{what}: the driver entered damping {episodes}x as commands arrived late on an "
            f"overloaded machine ({where}){answers}; not judged"
        )
    raise AssertionError(
        f"{what}: the driver entered damping mode {episodes}x although a command answered every "
        f"state{answers}; {where}"
    )


def driver_pace(msgs: list) -> tuple[float, float]:
    """(sim time, wall time) [s] the driver covered over the window, from its own stamps.

    The sim time is the stamp span (every tick the driver made counts, received or not). The wall
    time is measured at the least delayed message of the first and of the last fifth of the window
    (smallest receive - stamp): a reader's delivery stalls delay messages, never advance them, so
    the lower envelope follows the driver's own publishing clock.
    """
    recv = np.array([t for t, _ in msgs])
    stamps = np.array([stamp_ns(m) for _, m in msgs]) * 1e-9
    lag = recv - stamps
    k = max(len(msgs) // 5, 1)
    a = int(np.argmin(lag[:k]))
    b = len(msgs) - k + int(np.argmin(lag[-k:]))
    return stamps[b] - stamps[a], recv[b] - recv[a]


def damping_free(
    process: DriverProcess,
    probe: Probe,
    what: str,
    command_timeout: float,
    attempt: Callable[[], Any],
    tries: int = 3,
    recover: float = 0.5,
) -> Any:
    """`attempt()`'s result from a run of it without damping (`require_no_damping`), up to `tries`.

    A run in which the driver damped because the probe's answers were measured late is not judged
    and tried again after `recover` [s] (the hold command restores the posture); a damping episode
    without late answers fails at once; late answers in every try skip the check.
    """
    import pytest

    for k in range(tries):
        before, since = damping_lines(process), time.monotonic()
        result = attempt()
        try:
            require_no_damping(process, before, what, probe, since - LOG_LAG, command_timeout)
            return result
        except pytest.skip.Exception as exc:
            if k == tries - 1:
                pytest.skip(f"{exc.msg} (in each of {tries} tries)")
            time.sleep(recover)
    raise AssertionError("unreachable")


def finite_sensors(window: dict) -> None:
    for _, m in window["/joint_states"]:
        for field in (m.position, m.velocity, m.effort):
            assert np.all(np.isfinite(floats(field))), "non-finite /joint_states"
    for name in ("/l_foot_ft", "/r_foot_ft"):
        for _, m in window[name]:
            w = m.wrench
            assert np.all(
                np.isfinite([w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z])
            )
    for _, m in window["/imu"]:
        assert np.all(
            np.isfinite([m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z])
        )


def robot_weight(variant: str) -> float:
    """m g of the description's robot [N]."""
    return 9.81 * sum(inertia.mass for inertia in wd.load_pinocchio(variant).inertias)


def effort_limits(variant: str) -> dict[str, float]:
    limits = wd.joint_limits(variant)
    return dict(zip(limits.names, (float(e) for e in limits.effort), strict=True))


def damping_fit(
    window: dict, names: tuple[str, ...], limits: dict[str, float]
) -> tuple[float, float]:
    """Fit tau = -k v over the window's joint states (|v| > 0.05, not saturated): (k, R^2)."""
    taus, vels = [], []
    for _, m in window["/joint_states"]:
        order = [list(m.name).index(n) for n in names]
        tau, v = floats(m.effort)[order], floats(m.velocity)[order]
        limit = np.array([limits[n] for n in names])
        keep = (np.abs(v) > 0.05) & (np.abs(tau) < 0.95 * limit)
        taus.append(tau[keep])
        vels.append(v[keep])
    tau, v = np.concatenate(taus), np.concatenate(vels)
    assert len(v) > 20, "the joints did not move after the commands stopped (no damping to observe)"
    k = -float(tau @ v / (v @ v))
    residual = tau + k * v
    r2 = 1.0 - float(residual @ residual) / float(tau @ tau)
    return k, r2
