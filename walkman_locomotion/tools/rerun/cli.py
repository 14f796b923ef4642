"""Re-run one node open loop on a recorded run, with changed parameters, and compare its outputs.

Starts the node as its own process (`python -m MODULE --ros-args -r __node:=KEY --params-file F`,
use_sim_time on) on a private ROS domain, replays every recorded topic except the node's outputs
into it (with the recorded /clock), records what it publishes, and writes an MCAP holding the
whole original run plus the new outputs under a prefix (`/rerun/joint_command` beside
`/joint_command`). Prints, per output topic, the difference new - old of the numeric fields of
messages matched by stamp. The node's parameters are the original run's (`RUN_DIR/params/KEY.yaml`
when present) with `--set` on top. Example:

    walkman rerun runs/stand/run.mcap --node standing_controller --set kp=300
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from walkman_locomotion.tools.rerun.comparison import format_diffs
from walkman_locomotion.tools.rerun.node_setup import parse_overrides
from walkman_locomotion.tools.rerun.options import MODES, RerunOptions
from walkman_locomotion.tools.rerun.run import rerun
from walkman_msgs_py.errors import WalkmanError


def build_parser() -> argparse.ArgumentParser:
    """The `walkman rerun` argument parser."""
    parser = argparse.ArgumentParser(
        prog="walkman rerun",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add = parser.add_argument
    add("mcap", type=Path, help="recorded run (walkman run.mcap or rosbag2 .mcap)")
    add("--node", required=True, help="registry key (standing_controller, wbc, ...) or module")
    add(
        "--set",
        action="extend",
        nargs="+",
        default=[],
        metavar="NAME=VALUE",
        help="parameter overrides (values parsed as YAML), e.g. --set kp=300 mpc.horizon=16",
    )
    add("--out", type=Path, help="output MCAP (default RUN_DIR/rerun_KEY.mcap)")
    add(
        "--outputs",
        nargs="+",
        metavar="TOPIC",
        help="the node's output topics (default: topic table + what it advertises)",
    )
    add("--params-file", type=Path, help="original parameters (default RUN_DIR/params/KEY.yaml)")
    add(
        "--mode",
        choices=MODES,
        default="auto",
        help="lockstep: next tick once the node answered (controllers); timed: recorded timing "
        "x --rate (planners); auto: lockstep if it outputs /joint_command",
    )
    add(
        "--lockstep-topic",
        metavar="TOPIC",
        help="output answering each tick (default /joint_command, else the first stamped one)",
    )
    add("--rate", type=float, default=1.0, help="timed mode: replay speed factor (default 1)")
    add("--prefix", default="/rerun", help="topic prefix of the new outputs (default /rerun)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run `walkman rerun` (argv without the program name): exit 0, 2 bad usage, 3 node failure."""
    args = build_parser().parse_args(list(sys.argv[1:] if argv is None else argv))
    try:
        if not args.mcap.is_file():
            raise ValueError(f"no such file: {args.mcap}")
        options = RerunOptions(
            node=args.node,
            overrides=parse_overrides(args.set),
            out=args.out,
            outputs=tuple(args.outputs) if args.outputs else None,
            params_file=args.params_file,
            mode=args.mode,
            lockstep_topic=args.lockstep_topic,
            rate=args.rate,
            prefix=args.prefix,
        )
        result = rerun(args.mcap, options, progress=lambda line: print(line, flush=True))
    except (ValueError, WalkmanError) as exc:
        print(f"walkman rerun: error: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:
        print(f"walkman rerun: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 3
    print(f"output differences, new ({options.prefix}/...) - old:")
    print(format_diffs(result.diffs))
    return 0
