"""Replay a recorded run (MCAP, ROS 2 profile) on ROS 2 with its original timing.

Republishes the recorded CDR bytes as they are (no deserialization) on their recorded topics and
types, paced by the recording's log times relative to its first message, or by the recorded
/clock when there is one (then nodes with use_sim_time follow the replayed clock). Reads walkman
recordings and rosbag2 MCAP files alike. Example:

    walkman replay runs/stand/run.mcap --rate 0.5 --topics /joint_states /imu --start 2 --end 5
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from walkman_locomotion.tools.replay.options import (
    CPU_BOUND_NOTICE,
    TIMELINES,
    ReplayOptions,
    ReplayStats,
)
from walkman_locomotion.tools.replay.replayer import Replayer
from walkman_msgs_py import dds


def build_parser() -> argparse.ArgumentParser:
    """The `walkman replay` argument parser."""
    parser = argparse.ArgumentParser(
        prog="walkman replay",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add = parser.add_argument
    add(
        "mcap",
        type=Path,
        help="recording to replay: a .mcap file (walkman or rosbag2) or a rosbag2 bag directory",
    )
    add("--rate", type=float, default=1.0, help="speed factor (default 1)")
    add("--topics", nargs="+", metavar="TOPIC", help="only these topics (default: all)")
    add("--loop", action="store_true", help="start again at the end until Ctrl-C")
    add("--start", type=float, metavar="S", help="start S seconds after the first message")
    add("--end", type=float, metavar="E", help="stop E seconds after the first message")
    add(
        "--timeline",
        choices=TIMELINES,
        default="auto",
        help="pace by log times or by the recorded /clock (auto: clock when recorded)",
    )
    add("--no-clock", action="store_true", help="do not republish the recorded /clock")
    add("--delay", type=float, default=0.5, help="wait before the first message [s] (discovery)")
    add(
        "--wait-for",
        nargs="+",
        default=[],
        metavar="TOPIC",
        help="wait until these topics have subscribers before starting",
    )
    add(
        "--subscribers",
        type=int,
        default=1,
        metavar="N",
        help="with --wait-for: subscribers each topic needs (default 1)",
    )
    return parser


def options_from_args(args: argparse.Namespace) -> ReplayOptions:
    """ReplayOptions from parsed `walkman replay` arguments."""
    return ReplayOptions(
        rate=args.rate,
        topics=tuple(args.topics) if args.topics else None,
        loop=args.loop,
        start=args.start,
        end=args.end,
        timeline=args.timeline,
        clock=not args.no_clock,
        delay=args.delay,
        wait_for=tuple(args.wait_for),
        subscribers=args.subscribers,
    )


def _print_progress(offset: float, stats: ReplayStats) -> None:
    print(f"  t={offset:8.2f} s  {sum(stats.counts.values()):8d} messages", flush=True)


def recording_file(path: Path) -> Path:
    """The .mcap to replay: `path` itself, or the one .mcap of a rosbag2 bag directory (or run dir).

    Raises:
        ValueError: no such file, or a directory without exactly one .mcap file.
    """
    if path.is_dir():
        files = sorted(path.glob("*.mcap"))
        if len(files) != 1:
            raise ValueError(f"{path}: a bag directory with one .mcap expected, found {len(files)}")
        return files[0]
    if not path.is_file():
        raise ValueError(f"no such file: {path}")
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """Run `walkman replay` (argv without the program name; ROS arguments after --ros-args)."""
    import rclpy
    from rclpy.utilities import ok, remove_ros_args

    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(remove_ros_args(["walkman-replay", *argv])[1:])
    try:
        options = options_from_args(args)
        args.mcap = recording_file(args.mcap)
    except ValueError as exc:
        print(f"walkman replay: error: {exc}", file=sys.stderr)
        return 2
    from rclpy.signals import SignalHandlerOptions

    # Ctrl-C / SIGTERM raise KeyboardInterrupt here, not rclpy's context shutdown (a publish on a
    # shut-down context raises RCLError); set explicitly: started as `cmd &` from a
    # non-interactive shell, the process inherits SIGINT ignored.
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.default_int_handler)
    os.environ.update(dds.environment())  # the graph's Fast DDS profile (before the participant)
    rclpy.init(args=["walkman-replay", *argv], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("walkman_replay")
    try:
        replayer = Replayer(node, args.mcap, options)
        for name, reason in replayer.stats.skipped.items():
            print(f"skipping {name}: {reason}", flush=True)
        looping = ", looping" if options.loop else ""
        print(
            f"replaying {args.mcap}: {len(replayer.publishers)} topics, rate {options.rate:g}"
            f"{looping} (Ctrl-C stops)",
            flush=True,
        )
        stats = replayer.run(_print_progress)
        time.sleep(0.2)  # let reliable writers deliver the last messages before the node goes away
        topic, at = stats.late_at
        print(
            f"done: {sum(stats.counts.values())} messages in {stats.duration:.2f} s "
            f"(latest {stats.max_lateness * 1e3:.1f} ms behind schedule, {topic} due at "
            f"{at:.3f} s; longest publish {stats.max_publish * 1e3:.1f} ms; CPU "
            f"{stats.cpu:.2f} s)",
            flush=True,
        )
        if options.paced and stats.cpu_bound():
            print(
                f"{CPU_BOUND_NOTICE}: {stats.cpu / stats.duration:.0%} of a core; this "
                f"machine cannot publish these topics at rate {options.rate:g} (try a lower "
                "--rate or fewer --topics)",
                flush=True,
            )
    except ValueError as exc:
        print(f"walkman replay: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("stopped", flush=True)
    finally:
        node.destroy_node()  # type: ignore[no-untyped-call]  # rclpy's Node: unannotated
        if ok():
            rclpy.shutdown()
    return 0
