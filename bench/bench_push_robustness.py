"""How robust is push recovery? A scenario (default `scenarios/walk_push.yaml`) in lockstep over a
grid of planner periods, footstep weights and push strengths, one run each, with a pass / fail
table.

The planners' and the wbc's `reference_period` (the registry's 4 ms in lockstep), the footstep
MPC's δ (`walking.footstep_mpc.footstep_weight`, eq. 3.7) and a factor on every disturbance's
force and torque are overridden per run; nothing else changes. A controller whose recovery has
margin passes the whole grid; a pass at one setting and a fall at its neighbours says the
scenario's outcome is decided by chance (the recovery is chaotic), whatever its criteria at the
default setting say. Per run it prints pass / FALL / fail, the largest touch-down offset from the
nominal step (`touchdown_position_error`) and the criteria that failed. Figures are printed, not
asserted; one run takes ~25-35 s here.

    python bench/bench_push_robustness.py [--periods 1 2 4 5] [--weights 10 30] [--push 1 1.5]
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import io
import pathlib
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from walkman_locomotion.orchestrator.progress import Console  # noqa: E402
from walkman_locomotion.orchestrator.run import run_scenario  # noqa: E402
from walkman_locomotion.scenario import load_scenario  # noqa: E402
from walkman_locomotion.scenario.schema import Scenario  # noqa: E402


def variant(
    scenario: Scenario, period_ms: float, footstep_weight: float | None, push: float = 1.0
) -> Scenario:
    """`scenario` with the reference period [ms] of its wbc and mpc_planner, the footstep δ and
    its disturbances' wrenches times `push` (a node the scenario does not run is not added)."""
    nodes = copy.deepcopy(scenario.nodes)
    for key in ("wbc", "mpc_planner"):
        if key in nodes:
            nodes[key]["reference_period"] = period_ms * 1e-3
    if footstep_weight is not None and "mpc_planner" in nodes:
        walking = nodes["mpc_planner"].setdefault("walking", {})
        walking.setdefault("footstep_mpc", {})["footstep_weight"] = footstep_weight
    pushes = tuple(  # thrown balls are kept as they are: the factor scales applied wrenches
        dataclasses.replace(
            d, force=tuple(push * f for f in d.force), torque=tuple(push * m for m in d.torque)
        )
        if d in scenario.pushes
        else d
        for d in scenario.disturbances
    )
    return dataclasses.replace(scenario, nodes=nodes, disturbances=pushes)


def one_run(scenario: Scenario, out: pathlib.Path) -> str:
    """Run `scenario` in lockstep; its table cell: verdict, touch-down offset, failed criteria."""
    summary = run_scenario(
        scenario, out, mode="lockstep", timeout=3000.0, console=Console(stream=io.StringIO())
    )
    criteria = summary.get("criteria", [])
    offset = next(
        (c["value"] for c in criteria if c["metric"] == "touchdown_position_error"), float("nan")
    )
    failed = [c["metric"] for c in criteria if not c["passed"]]
    fell = (summary.get("fell") or {}).get("value")
    verdict = "pass" if summary.get("passed") else ("FALL" if fell else "fail")
    return f"{verdict:<4}  touchdown offset {100 * offset:5.1f} cm  {' '.join(failed)}"


def main() -> int:
    """Run the grid and print it."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--scenario", type=pathlib.Path, default=ROOT / "scenarios" / "walk_push.yaml"
    )
    parser.add_argument(
        "--periods",
        type=float,
        nargs="+",
        default=[1.0, 2.0, 4.0, 5.0],
        help="reference periods [ms]",
    )
    parser.add_argument(
        "--weights",
        type=float,
        nargs="+",
        default=None,
        help="footstep weights δ [1/m^2] (default: the scenario's)",
    )
    parser.add_argument(
        "--push",
        type=float,
        nargs="+",
        default=[1.0],
        help="factors on the disturbances' forces (default 1: the scenario's)",
    )
    args = parser.parse_args()
    scenario = load_scenario(args.scenario)
    passed = total = 0
    with tempfile.TemporaryDirectory(prefix="walkman-bench-push-") as tmp:
        grid = [(w, p, f) for f in args.push for w in args.weights or [None] for p in args.periods]
        for weight, period, push in grid:
            label = (
                f"δ {'scenario' if weight is None else f'{weight:g}':>8}, {period:g} ms, "
                f"pushes x{push:g}"
            )
            out = pathlib.Path(tmp) / f"w{weight}_p{period}_f{push}"
            cell = one_run(variant(scenario, period, weight, push), out)
            passed, total = passed + cell.startswith("pass"), total + 1
            print(f"{scenario.name} {label}: {cell}", flush=True)
    print(f"{passed} of {total} runs passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
