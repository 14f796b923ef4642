"""Benchmark the walking graph in lockstep: real-time factor, per-node tick times, MPC vs qpmpc.

Runs a walking scenario (default `scenarios/walk_forward.yaml`: sim bridge + wbc + the planning
process (footstep_planner + mpc_planner) + scenario + recorder, each its own process over DDS),
then prints the real-time factor (sim time / wall time of the simulated part; target >= 1.0), the
nodes' `TICKSTATS node=.. median_us=.. p99_us=.. n=..` lines from DIR/logs/<node>.log and how old
the reference the wbc used was: the planners are in the lockstep (the wbc's `reference_lockstep`,
`reference_lag` 2, `reference_period` 4 ms), so it is 2 to 5 ticks (the reference of the last
estimate the planner answered, one per 4 ms, by the estimate before the last), carried by the wbc
to the tick's time. The bridge's `command_delay` is the walking graph's 1 (the step applies the
answer to the state before the last: one control period of actuation delay, as over a robot's
bus; the bridge steps while the wbc computes, and the wbc carries its state over the delay);
`--command-delay 0` applies each answer to the state it answers. Then, unless `--no-mpc`, the
MPC solve times against the same LIPM problem in qpmpc (bench_mpc.py: a nominal walk and one
with lateral pushes, `--mpc-repeat` replays). The machine's load average is printed first.
Figures are printed, not asserted: they move a lot with machine load.
"""

from __future__ import annotations

import argparse
import dataclasses
import io
import json
import os
import pathlib
import sys
import tempfile

import numpy as np
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import machine  # noqa: E402
from bench_stand import parse_logs  # noqa: E402

from walkman_locomotion.control.wbc.config import WbcConfig  # noqa: E402
from walkman_locomotion.orchestrator.progress import Console  # noqa: E402
from walkman_locomotion.orchestrator.run import run_scenario  # noqa: E402
from walkman_locomotion.recording.run_reader import RunRecording  # noqa: E402
from walkman_locomotion.scenario import load_scenario  # noqa: E402


def reference_lag(path: pathlib.Path, delay: float = 0.0) -> tuple[float, float, float, float]:
    """How old the reference the wbc used was: (median, p99, max [ms], references per estimate).

    The wbc carries the reference's CoM to when the tick's command acts (the tick's time + its
    `actuation_delay` `delay` [s]; `reference_extrapolation`: c + ċ dt + c̈ dt²/2) into
    /wbc/diagnostics `com_desired`; the reference of the last 20 ms that gives that CoM is the one
    it used, so tick stamp - reference stamp is its age.
    """
    horizon = WbcConfig().reference_extrapolation
    run = RunRecording(path)
    refs = [
        (t, [(v.x, v.y, v.z) for v in (m.com_position, m.com_velocity, m.com_acceleration)])
        for t, m in run.messages("/wbc/reference")
    ]
    if not refs:
        return (float("nan"),) * 4  # type: ignore[return-value]
    stamps = np.array([t for t, _ in refs])
    p, v, a = (np.array([r[1][i] for r in refs]) for i in range(3))
    ages = []
    for t, m in run.messages("/wbc/diagnostics"):
        near = np.flatnonzero((stamps <= t + 1e-9) & (stamps >= t - 0.02))
        dt = np.minimum(t + delay - stamps[near], horizon)[:, None]
        com = p[near] + v[near] * dt + a[near] * (0.5 * dt * dt)
        desired = np.array([m.com_desired.x, m.com_desired.y, m.com_desired.z])
        match = near[np.abs(com - desired).max(axis=1) < 1e-9]
        if match.size:
            ages.append(t - stamps[match[-1]])
    if not ages:
        return (float("nan"),) * 4  # type: ignore[return-value]
    lag = np.array(ages) * 1e3
    share = len(refs) / max(run.times("/estimated_state").size, 1)
    return float(np.median(lag)), float(np.percentile(lag, 99)), float(lag.max()), share


def bench(scenario_path: pathlib.Path, out: pathlib.Path, command_delay: int | None = None) -> None:
    """One run (the bridge's `command_delay` overridden unless None); prints its figures."""
    scenario = load_scenario(scenario_path)
    if command_delay is not None:
        bridge = {**scenario.nodes.get("sim_bridge", {}), "command_delay": command_delay}
        scenario = dataclasses.replace(scenario, nodes={**scenario.nodes, "sim_bridge": bridge})
    summary = run_scenario(
        scenario, out, mode="lockstep", timeout=3000.0, console=Console(stream=io.StringIO())
    )
    info = json.loads((out / "run_info.json").read_text())

    def parameters(node: str) -> dict:
        return next(iter(yaml.safe_load((out / "params" / f"{node}.yaml").read_text()).values()))[
            "ros__parameters"
        ]

    delay = parameters("sim_bridge").get("command_delay", 0)
    wall = info.get("sim_wall_duration") or float("nan")
    sim = summary.get("sim_duration", 0.0)
    loop_sim, loop_wall = info.get("loop_sim_duration", 0.0), info.get("loop_wall_duration", 0.0)
    print(
        f"== {scenario.name}, lockstep (command_delay {delay}): status "
        f"{info['status']}, passed {summary['passed']}, "
        f"real-time factor {summary.get('real_time_factor') or float('nan'):.3f} (loop: sim "
        f"{loop_sim:.2f} s in {loop_wall:.2f} s wall; target >= 1.0); the bridge process "
        f"{wall:.1f} s in all ({sim / wall:.3f}), run start-up {info['wall_duration'] - wall:.1f} s"
    )
    parsed = parse_logs(out / "logs")  # (ticks, recorder) or (ticks, cpu, recorder)
    ticks, recorder = parsed[0], parsed[-1]
    cpu = parsed[1] if len(parsed) == 3 else {}
    for node, median, p99, n in ticks:
        per_tick = cpu.get(f"{node}/tick")
        extra = "" if per_tick is None else f"   CPU {per_tick:7.1f} us/tick"
        print(f"   {node:<22} tick median {median:8.1f} us   p99 {p99:8.1f} us   n {n}{extra}")
    if recorder:
        print(f"   {'recorder':<22} {recorder[0]} messages, CPU {recorder[1]:.2f} s")
    if (out / "run.mcap").is_file():
        actuation = float(parameters("wbc").get("actuation_delay", 0.0))
        median, p99, worst, share = reference_lag(out / "run.mcap", actuation)
        print(
            f"   age of the reference the wbc used: median {median:.1f} ms, p99 {p99:.0f} ms, "
            f"max {worst:.0f} ms (lockstep: 2-5 ms); {share:.3f} references per estimate "
            "(reference_period 4 ms: 0.25)"
        )
    for c in summary.get("criteria", []):
        print(
            f"   [{'ok' if c['passed'] else 'FAIL'}] {c['metric']} {c['args'] or ''} = {c['value']}"
        )


def main() -> int:
    """Run the benchmark."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--scenario", type=pathlib.Path, default=ROOT / "scenarios" / "walk_forward.yaml"
    )
    parser.add_argument("--out", type=pathlib.Path, default=None, help="keep the run here")
    parser.add_argument("--no-mpc", action="store_true", help="skip the MPC vs qpmpc replay")
    parser.add_argument(
        "--command-delay",
        type=int,
        default=None,
        help="the bridge's command_delay [ticks] (default: the run's, 1)",
    )
    parser.add_argument("--mpc-repeat", type=int, default=3, help="replays of each MPC walk")
    args = parser.parse_args()
    print(f"load average (1, 5, 15 min) {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    before = machine.speed()
    with tempfile.TemporaryDirectory(prefix="walkman-bench-walk-") as tmp:
        try:
            bench(args.scenario, (args.out or pathlib.Path(tmp)) / "walk", args.command_delay)
            print(
                f"machine speed: a fixed workload took {before:.0f} us before the run, "
                f"{machine.speed():.0f} us after (bench/machine.py `speed`; lower is faster)"
            )
            if not args.no_mpc:
                import bench_mpc

                print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
                bench_mpc.main(["--repeat", str(args.mpc_repeat)])
        except KeyboardInterrupt:
            return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
