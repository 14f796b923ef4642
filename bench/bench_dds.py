"""Benchmark one lockstep tick's DDS traffic between two processes, by reader reliability.

A driver process publishes 4 sensor-sized messages (JointState of 12 joints) per tick, as the
bridge does, and waits for the answer; a controller process answers after the 4th. Reported per
tick: the wall time of the round trip and each process's CPU. The QoS profiles are the contract's
(`walkman_msgs_py.qos`): the sensors' writers reliable with the deep history
(`publisher_qos_for`), their readers reliable (`qos_for`) or best effort (`reader_qos_for`, what
the loop uses); the answer is a /joint_command (reliable).
    python bench/bench_dds.py [--ticks 5000]
Figures are printed, not asserted: they move with machine load.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

N_TOPICS = 4


def run_side(role: str, reliable_reader: bool, ticks: int) -> None:
    """One process: 'driver' (publishes, times) or 'controller' (answers)."""
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from walkman_msgs_py import topics
    from walkman_msgs_py.qos import publisher_qos_for, qos_for, reader_qos_for

    rclpy.init()
    node = rclpy.create_node(f"bench_dds_{role}")
    sensors = topics.JOINT_STATES  # the contract's profiles, as the graph uses them
    writer = publisher_qos_for(sensors)
    reader = qos_for(sensors) if reliable_reader else reader_qos_for(sensors)
    answer_writer, answer_reader = (
        publisher_qos_for(topics.JOINT_COMMAND),
        qos_for(topics.JOINT_COMMAND),
    )
    state = JointState(
        name=[f"joint_{i}" for i in range(12)],
        position=[0.1] * 12,
        velocity=[0.0] * 12,
        effort=[0.0] * 12,
    )
    payload = serialize_message(state)
    count = [0]
    executor = EventsExecutor()
    executor.add_node(node)
    if role == "driver":
        pubs = [
            node.create_publisher(JointState, f"/bench_dds/s{i}", writer) for i in range(N_TOPICS)
        ]
        node.create_subscription(
            JointState,
            "/bench_dds/answer",
            lambda _: count.__setitem__(0, count[0] + 1),
            answer_reader,
            raw=True,
        )
        while (
            any(p.get_subscription_count() == 0 for p in pubs)
            or node.count_publishers("/bench_dds/answer") == 0
        ):
            executor.spin_once(timeout_sec=0.01)
        time.sleep(0.5)
        cpu, wall = time.process_time(), time.monotonic()
        for k in range(ticks):
            for pub in pubs:
                pub.publish(payload)
            while count[0] <= k:
                executor.spin_once(timeout_sec=0.05)
                if count[0] <= k:  # a best-effort sample lost: publish the tick again
                    for pub in pubs:
                        pub.publish(payload)
        cpu, wall = time.process_time() - cpu, time.monotonic() - wall
        print(f"RESULT wall_us={1e6 * wall / ticks:.0f} cpu_us={1e6 * cpu / ticks:.0f}", flush=True)
        time.sleep(0.5)
    else:
        answer = node.create_publisher(JointState, "/bench_dds/answer", answer_writer)

        def on_sample(_: bytes) -> None:
            count[0] += 1
            if count[0] % N_TOPICS == 0:
                answer.publish(payload)

        for i in range(N_TOPICS):
            node.create_subscription(JointState, f"/bench_dds/s{i}", on_sample, reader, raw=True)
        cpu, end = None, time.monotonic() + 120
        while count[0] < N_TOPICS * ticks and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.1)
            if cpu is None and count[0]:
                cpu = time.process_time()
        print(f"RESULT cpu_us={1e6 * (time.process_time() - (cpu or 0)) / ticks:.0f}", flush=True)
    rclpy.shutdown()


def measure(reliable_reader: bool, ticks: int) -> str:
    """Both processes on a private domain; their RESULT lines joined."""
    env = {
        **os.environ,
        "ROS_DOMAIN_ID": str(200 + os.getpid() % 30),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
    }
    argv = [
        sys.executable,
        __file__,
        "--ticks",
        str(ticks),
        "--reader",
        "reliable" if reliable_reader else "best_effort",
        "--role",
    ]
    controller = subprocess.Popen([*argv, "controller"], env=env, stdout=subprocess.PIPE, text=True)
    driver = subprocess.run(
        [*argv, "driver"], env=env, stdout=subprocess.PIPE, text=True, check=True
    )
    answer = controller.communicate(timeout=60)[0]
    d = dict(kv.split("=") for kv in driver.stdout.split("RESULT")[-1].split())
    c = dict(kv.split("=") for kv in answer.split("RESULT")[-1].split())
    return (
        f"tick {d['wall_us']:>4} us wall, driver CPU {d['cpu_us']:>4} us, "
        f"controller CPU {c['cpu_us']:>4} us"
    )


def main() -> int:
    """Run the benchmark (or, with --role, one of its processes)."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--ticks", type=int, default=5000)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--role", choices=("driver", "controller"))
    parser.add_argument("--reader", choices=("reliable", "best_effort"), default="reliable")
    args = parser.parse_args()
    if args.role:
        run_side(args.role, args.reader == "reliable", args.ticks)
        return 0
    print(f"load average (1, 5, 15 min) {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(
        f"{N_TOPICS} JointState samples + 1 answer per tick, {args.ticks} ticks, reliable writers"
    )
    for _ in range(args.repeat):
        for reliable in (True, False):
            label = "reliable readers   " if reliable else "best-effort readers"
            print(f"   {label} {measure(reliable, args.ticks)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
