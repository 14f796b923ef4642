"""walkman: run, list and evaluate scenarios; export the robot description; replay, rerun, plot.

    walkman run scenarios/stand.yaml [--out DIR] [--realtime] [--timeout S] [--quiet]
                                     [--foot-placement mpc|forward_model|none]
    walkman list [--dir scenarios]
    walkman evaluate RUN_DIR
    walkman description export --variant lower_body DIR

Exit codes of `run` / `evaluate`: 0 passed, 1 criteria failed or fell, 2 bad scenario or usage,
3 a node died, the run timed out or was interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
from collections.abc import Sequence
from pathlib import Path

from walkman_locomotion.exceptions import ScenarioError
from walkman_locomotion.scenario.schema import FOOT_PLACEMENTS

# Subcommands implemented elsewhere: name -> (module with main(argv) -> int, help). They get the
# rest of the command line untouched. Register later commands (rerun, plot...) here.
DELEGATES: dict[str, tuple[str, str]] = {
    "description": ("walkman_description.cli", "export the URDF / MJCF of a variant"),
    "replay": ("walkman_locomotion.tools.replay", "replay a recorded run.mcap on ROS 2"),
    "rerun": ("walkman_locomotion.tools.rerun", "re-run the controllers on a recorded run"),
    "plot": ("walkman_locomotion.tools.report.plots", "plot a recorded run (PNG figures)"),
    "report": ("walkman_locomotion.tools.report.report", "write report.md for a run directory"),
    "shm-clean": (
        "walkman_locomotion.tools.shm_cleanup",
        "remove killed processes' Fast DDS shared-memory files (nothing ROS running)",
    ),
}

EXIT_PASSED, EXIT_FAILED, EXIT_USAGE, EXIT_ERROR = 0, 1, 2, 3


def default_scenarios_dir() -> Path:
    """./scenarios if it exists, else the checkout's scenarios/ (editable install)."""
    local = Path("scenarios")
    return local if local.is_dir() else Path(__file__).resolve().parents[2] / "scenarios"


def _run(args: argparse.Namespace) -> int:
    from walkman_locomotion.orchestrator.progress import Console
    from walkman_locomotion.orchestrator.run import default_out_dir, run_scenario
    from walkman_locomotion.orchestrator.summary import format_summary
    from walkman_locomotion.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    if args.foot_placement is not None:
        from walkman_locomotion.orchestrator.foot_placement import override_foot_placement

        scenario = override_foot_placement(scenario, args.foot_placement)
    out = (args.out or default_out_dir(scenario)).absolute()
    summary = run_scenario(
        scenario,
        out,
        mode="realtime" if args.realtime else None,
        timeout=args.timeout,
        console=Console(duration=scenario.duration, quiet=args.quiet),
    )
    print(format_summary(summary))
    if not args.no_report and (out / "run.mcap").exists():
        from walkman_locomotion.tools.report.report import write_report

        try:
            report = write_report(out, snapshots=args.snapshots)
            print(f"report: {report}")
        except Exception as e:  # noqa: BLE001 - a plotting failure must not hide the verdict
            print(f"report: not written ({type(e).__name__}: {e})", file=sys.stderr)
    print(f"recording: {out / 'run.mcap'}\nsummary: {out / 'summary.json'}")
    if summary["status"] != "ok":
        return EXIT_ERROR
    return EXIT_PASSED if summary["passed"] else EXIT_FAILED


def _list(args: argparse.Namespace) -> int:
    from walkman_locomotion.scenario import load_scenario

    files = sorted(Path(args.dir).glob("*.yaml"))
    if not files:
        print(f"no scenarios in {args.dir}")
    width = max((len(f.stem) for f in files), default=0)
    for f in files:
        try:
            s = load_scenario(f)
            print(f"{s.name:<{width}}  {s.description}")
        except ScenarioError as e:
            print(f"{f.stem:<{width}}  INVALID: {e}")
    return EXIT_PASSED


def _evaluate(args: argparse.Namespace) -> int:
    from walkman_locomotion.orchestrator.summary import format_summary, write_summary

    summary = write_summary(Path(args.run_dir))
    print(format_summary(summary))
    return EXIT_PASSED if summary["passed"] else EXIT_FAILED


def build_parser() -> argparse.ArgumentParser:
    """The `walkman` argument parser."""
    parser = argparse.ArgumentParser(
        prog="walkman", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run = sub.add_parser("run", help="run a scenario, record run.mcap, write summary.json")
    run.add_argument("scenario", type=Path, help="scenario YAML file")
    run.add_argument(
        "--out", type=Path, default=None, help="run directory (default runs/<name>-<time>)"
    )
    run.add_argument(
        "--realtime", action="store_true", help="wall-clock paced instead of the scenario's mode"
    )
    run.add_argument(
        "--timeout",
        type=float,
        default=None,
        help="wall-time limit [s] (default 120 + 20 x duration)",
    )
    run.add_argument(
        "-q", "--quiet", action="store_true", help="show only warnings and errors of the nodes"
    )
    run.add_argument(
        "--foot-placement",
        choices=FOOT_PLACEMENTS,
        default=None,
        help="run a walking scenario with this foot placement instead of its own "
        "(its foot_placement key: docs/scenarios.md)",
    )
    run.add_argument("--no-report", action="store_true", help="skip report.md and the figures")
    run.add_argument(
        "--snapshots", action="store_true", help="add MuJoCo snapshots to the report (needs EGL)"
    )
    run.set_defaults(func=_run)
    lst = sub.add_parser("list", help="list scenarios (name and description)")
    lst.add_argument("--dir", type=Path, default=default_scenarios_dir(), help="scenario directory")
    lst.set_defaults(func=_list)
    ev = sub.add_parser("evaluate", help="recompute RUN_DIR/summary.json from its recording")
    ev.add_argument("run_dir", type=Path)
    ev.set_defaults(func=_evaluate)
    for name, (_, help_text) in DELEGATES.items():
        sub.add_parser(name, help=help_text, add_help=False)
    return parser


def _delegate(name: str, argv: list[str]) -> int:
    module_name = DELEGATES[name][0]
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as e:
        if e.name and module_name.startswith(e.name):
            print(
                f"walkman {name}: not available yet ({module_name} is not written)", file=sys.stderr
            )
            return EXIT_USAGE
        raise
    return int(module.main(argv) or 0)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `walkman` console script."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    logging.basicConfig(level=logging.INFO, format="[walkman] %(levelname)s %(name)s: %(message)s")
    if args_list and args_list[0] in DELEGATES:
        return _delegate(args_list[0], args_list[1:])
    parser = build_parser()
    args = parser.parse_args(args_list)
    try:
        return int(args.func(args))
    except ScenarioError as e:
        print(f"walkman {args.command}: {e}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return EXIT_ERROR


if __name__ == "__main__":
    sys.exit(main())
