"""Speed of the simulator and the sim bridge: physics step, per-tick overhead, lockstep round trip.

1. physics: one MuJoCo step of the world (robot + floor), and one `MujocoSimulator.step` (a control
   tick: physics plus the sensor readings), in-process.
2. bridge overhead in-process: `SimBridgeNode.advance` (command validation, step, message refill,
   publication of the 5 topics) with nobody subscribed, and its parts.
3. lockstep round trip: the bridge as its own process (`python -m walkman_sim_bridge.node`) and a
   trivial answering node in this process (echoes a hold command per state), for the executor
   combinations; prints ticks per wall second (= real-time factor at 1 kHz) and the bridge's
   TICKSTATS line.
Figures are printed, not asserted; they move with machine load (run alone to compare).
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np


def _row(label: str, samples: list[float]) -> None:
    print(f"{label:48s} {_stats(samples)}")


def _stats(samples: list[float]) -> str:
    us = np.asarray(samples) * 1e6
    return f"median {np.median(us):7.1f} us  p99 {np.percentile(us, 99):7.1f} us  (n={len(us)})"


def _time(fn: Any, n: int) -> list[float]:
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def bench_physics(n: int) -> None:
    """MuJoCo step and simulator tick, in-process."""
    import mujoco

    from walkman_sim_bridge.config import SimConfig
    from walkman_sim_bridge.simulator import MujocoSimulator

    sim = MujocoSimulator(SimConfig())
    sim.reset()
    m, d = sim.model, sim.data
    _row(f"physics  mj_step (nv={m.nv}, ncon={d.ncon})", _time(lambda: mujoco.mj_step(m, d), n))
    sim.reset()
    _row("physics  MujocoSimulator.step (1 kHz tick)", _time(lambda: sim.step(None), n))
    gt = MujocoSimulator(SimConfig(publish_ground_truth=True))
    gt.reset()
    _row("physics  ... with ground truth", _time(lambda: gt.step(None), n))


def bench_bridge_in_process(n: int) -> None:
    """SimBridgeNode.advance with nobody subscribed (a private domain), and its parts."""
    import rclpy

    from walkman_msgs_py import conversions as cv
    from walkman_msgs_py.validation import validate_joint_command
    from walkman_sim_bridge.node import SimBridgeNode

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=_free_domain())
    try:
        node = SimBridgeNode(context=context)
        sim = node.sim
        msg = cv.joint_command_to_ros(sim.hold_command)
        _row("bridge   advance (validate+step+fill+publish)", _time(lambda: node.advance([msg]), n))
        rec = cv.joint_command_from_ros(msg)
        readings = sim.step(None)
        parts = {
            "joint_command_from_ros": lambda: cv.joint_command_from_ros(msg),
            "validate_joint_command": lambda: validate_joint_command(
                rec, sim.joint_names, sim.effort_limit
            ),
            "MujocoSimulator.step": lambda: sim.step(rec),
            "SensorMessages.fill": lambda: node.msgs.fill(readings),
            "publish 5 topics": node.publish,
        }
        for name, fn in parts.items():
            _row(f"bridge     {name}", _time(fn, n))
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def _free_domain() -> int:
    from walkman_locomotion.orchestrator.processes import allocate_domain_id

    domain, fd = allocate_domain_id(lo=101, hi=232)
    _HELD.append(fd)
    return domain


_HELD: list[int] = []


def bench_round_trip(seconds: float, bridge_executor: str, answer_executor: str) -> None:
    """Lockstep: bridge process + answering node here; ticks per wall second over `seconds`."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    import walkman_description as wd
    from walkman_locomotion.orchestrator.processes import NodeSpec, ProcessGroup, node_environment
    from walkman_msgs_py import conversions as cv
    from walkman_msgs_py import topics
    from walkman_msgs_py.qos import make_publisher, make_subscription
    from walkman_msgs_py.records import JointCommandRecord

    domain = _free_domain()
    tmp = Path(tempfile.mkdtemp(prefix="bench_sim_"))
    env = node_environment(domain, tmp / "ros_log")
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")})
    names = wd.joint_names("lower_body")
    q0 = np.array(list(wd.standing_posture("lower_body").values()))
    n = len(names)
    hold = cv.joint_command_to_ros(
        JointCommandRecord(
            0.0, names, q0, np.zeros(n), np.zeros(n), np.full(n, 2000.0), np.full(n, 80.0)
        )
    )
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    try:
        node = rclpy.create_node("answer", context=context)
        publisher = make_publisher(node, topics.JOINT_COMMAND)
        arrivals: list[float] = []

        def on_state(msg: Any) -> None:
            arrivals.append(time.perf_counter())
            hold.header.stamp = msg.header.stamp
            publisher.publish(hold)

        make_subscription(node, topics.JOINT_STATES, on_state)
        if answer_executor == "events":
            from rclpy.experimental import EventsExecutor

            executor = EventsExecutor(context=context)
        else:
            executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        argv = [
            sys.executable,
            "-m",
            "walkman_sim_bridge.node",
            "--ros-args",
            "-p",
            "expected_subscribers:=1",
            "-p",
            f"executor:={bridge_executor}",
            "-p",
            f"duration:={seconds + 2.0}",
        ]
        with ProcessGroup(tmp / "logs", env) as group:
            bridge = group.start(
                NodeSpec(
                    "sim_bridge", argv, ready_line="SIM_BRIDGE READY", death_signal=signal.SIGKILL
                ),
                ready_timeout=60.0,
            )
            while bridge.exit_code() is None:
                executor.spin_once(timeout_sec=0.05)
            tail = bridge.tail(60)
        ticks = np.diff(np.asarray(arrivals))
        ticks = ticks[len(ticks) // 5 :]  # skip start-up
        tickstats = re.search(r"TICKSTATS .*", tail)
        rtf = 1.0 / np.mean(ticks) / 1000.0
        _row(
            f"lockstep bridge={bridge_executor} answer={answer_executor}: {rtf:4.2f} x real time",
            list(ticks),
        )
        print(
            f"{'':9s}bridge {tickstats.group(0) if tickstats else 'no TICKSTATS: ' + tail[-300:]}"
        )
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def main(argv: list[str] | None = None) -> int:
    """Run the three benchmarks."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=3000, help="samples per in-process figure")
    parser.add_argument("--seconds", type=float, default=5.0, help="sim seconds per round-trip run")
    parser.add_argument("--skip-round-trip", action="store_true")
    args = parser.parse_args(argv)
    try:
        bench_physics(args.n)
        bench_bridge_in_process(args.n)
        if not args.skip_round_trip:
            for bridge_executor, answer_executor in (
                ("single", "single"),
                ("events", "single"),
                ("single", "events"),
                ("events", "events"),
            ):
                bench_round_trip(args.seconds, bridge_executor, answer_executor)
    except KeyboardInterrupt:
        return 130
    finally:
        for fd in _HELD:
            os.close(fd)
    return 0


if __name__ == "__main__":
    sys.exit(main())
