"""Benchmark the stand scenario in lockstep: real-time factor and per-tick time of each node.

Runs `scenarios/stand.yaml` with the recorder (and, with --compare, once more without it), then
parses the nodes' `TICKSTATS node=.. median_us=.. p99_us=.. n=.. cpu_us_per_tick=..` lines (the
tick's compute and publish time, and the whole process's CPU time per tick: executor, DDS
threads, callbacks), `CPUSTATS` of the nodes without ticks and the recorder's `RECORDERSTATS`.
Figures are printed, not asserted; wall times move a lot with machine load (the load average is
printed with each run), CPU per tick much less: compare runs made one after the other.
"""

from __future__ import annotations

import argparse
import dataclasses
import io
import os
import pathlib
import re
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from machine import machine  # noqa: E402

from walkman_locomotion.orchestrator.progress import TICKSTATS, Console  # noqa: E402
from walkman_locomotion.orchestrator.registry import NODE_MODULES, RECORDER  # noqa: E402
from walkman_locomotion.orchestrator.run import run_scenario  # noqa: E402
from walkman_locomotion.scenario import load_scenario  # noqa: E402

RECORDERSTATS = re.compile(r"RECORDERSTATS messages=(\d+) cpu_s=([0-9.]+)(?: run_cpu_s=([0-9.]+))?")
CPU_PER_TICK = re.compile(r"TICKSTATS node=(\S+) .*cpu_us_per_tick=([0-9.]+)")
CPUSTATS = re.compile(r"CPUSTATS node=(\S+) cpu_s=([0-9.]+)")


def parse_logs(
    log_dir: pathlib.Path,
) -> tuple[list[tuple[str, float, float, int]], dict[str, float], tuple[int, float, float] | None]:
    """(TICKSTATS rows (node, median_us, p99_us, n), node -> run CPU [s] or CPU per tick [us]
    ('<node>/tick'), recorder (messages, cpu_s, run_cpu_s) or None)."""
    ticks, cpu, recorder = [], {}, None
    for log in sorted(log_dir.glob("*.log")):
        for line in log.read_text(errors="replace").splitlines():
            if m := TICKSTATS.search(line):
                ticks.append((m.group(1), float(m.group(2)), float(m.group(3)), int(m.group(4))))
                if c := CPU_PER_TICK.search(line):
                    cpu[f"{c.group(1)}/tick"] = float(c.group(2))
            elif m := CPUSTATS.search(line):
                cpu[m.group(1)] = float(m.group(2))
            elif m := RECORDERSTATS.search(line):
                recorder = (int(m.group(1)), float(m.group(2)), float(m.group(3) or "nan"))
    return ticks, cpu, recorder


def bench(scenario_path: pathlib.Path, out: pathlib.Path, with_recorder: bool) -> None:
    """One run; prints its figures."""
    scenario = load_scenario(scenario_path)
    registry = dict(NODE_MODULES)
    if not with_recorder:
        registry[RECORDER] = dataclasses.replace(registry[RECORDER], always=False)
    summary = run_scenario(
        scenario, out, mode="lockstep", registry=registry, console=Console(stream=io.StringIO())
    )
    import json

    info = json.loads((out / "run_info.json").read_text())
    sim = scenario.duration if not with_recorder else summary["sim_duration"]
    bridge = info.get("sim_wall_duration") or float("nan")
    loop_sim, loop_wall = info.get("loop_sim_duration", 0.0), info.get("loop_wall_duration", 0.0)
    rtf = loop_sim / loop_wall if loop_wall else float("nan")
    label = "with recorder" if with_recorder else "without recorder"
    print(
        f"== {scenario.name}, lockstep, {label}: status {info['status']}, "
        f"real-time factor {rtf:.3f} (the loop: sim {loop_sim:.2f} s in {loop_wall:.2f} s wall; "
        f"the bridge process {bridge:.2f} s in all with start-up and exit: {sim / bridge:.3f}), "
        f"run start-up {info['wall_duration'] - bridge:.1f} s; "
        f"load average after it {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs"
    )
    ticks, cpu, recorder = parse_logs(out / "logs")
    n_ticks = max((n for _, _, _, n in ticks), default=1)
    for node, median, p99, n in ticks:
        per_tick = cpu.get(f"{node}/tick", float("nan"))
        print(
            f"   {node:<22} tick median {median:8.1f} us   p99 {p99:8.1f} us   n {n}   "
            f"process CPU {per_tick:7.1f} us/tick"
        )
    for node, seconds in sorted(cpu.items()):
        if "/" not in node and f"{node}/tick" not in cpu:
            print(f"   {node:<22} process CPU {1e6 * seconds / n_ticks:7.1f} us/tick (no ticks)")
    if recorder:
        messages, total, run = recorder
        print(
            f"   {'recorder':<22} {messages} messages, process CPU {1e6 * run / n_ticks:7.1f} "
            f"us/tick ({1e6 * run / max(messages, 1):.1f} us per message; {total:.2f} s with "
            f"start-up)"
        )


def main() -> int:
    """Run the benchmark."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--scenario", type=pathlib.Path, default=ROOT / "scenarios" / "stand.yaml")
    parser.add_argument("--compare", action="store_true", help="also run without the recorder")
    parser.add_argument("--out", type=pathlib.Path, default=None, help="keep the runs here")
    args = parser.parse_args()
    print(machine("mujoco", "rclpy"))
    with tempfile.TemporaryDirectory(prefix="walkman-bench-") as tmp:
        root = args.out or pathlib.Path(tmp)
        try:
            bench(args.scenario, root / "with_recorder", True)
            if args.compare:
                bench(args.scenario, root / "without_recorder", False)
        except KeyboardInterrupt:
            return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
