"""`walkman run`: start a scenario's nodes, wait for the sim bridge to finish, stop all, summarize.

The run ends when the sim bridge (the `terminal` node) exits 0 at the scenario duration; any
other exit of any node before that fails the run, naming the node and the tail of its log. Every
exit path (end, node failure, timeout, Ctrl-C, SIGTERM, exception) stops every node — the recorder
last, so it finalizes `run.mcap` with everything — then writes `run_info.json` and `summary.json`.
"""

from __future__ import annotations

import datetime
import json
import os
import shutil
import signal
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from walkman_locomotion.exceptions import ScenarioError
from walkman_locomotion.nodes.recorder_node import READY as RECORDER_READY
from walkman_locomotion.orchestrator.launch import PlannedNode, plan_run, write_params_file
from walkman_locomotion.orchestrator.processes import (
    NodeFailed,
    NodeSpec,
    ProcessGroup,
    allocate_domain_id,
    exit_description,
    node_environment,
)
from walkman_locomotion.orchestrator.progress import Console, loop_durations
from walkman_locomotion.orchestrator.registry import RECORDER, SIM_BRIDGE, NodeEntry
from walkman_locomotion.orchestrator.summary import RUN_INFO, SCENARIO_COPY, write_summary
from walkman_locomotion.scenario.schema import Scenario


class RunTimeout(Exception):
    """The run exceeded its wall-clock limit."""


# The recorder is not in the lockstep loop, but it runs at the nodes' priority: niced, it falls
# behind under load and loses messages.
RECORDER_NICENESS = 0


def default_out_dir(scenario: Scenario, root: Path = Path("runs")) -> Path:
    """runs/<scenario>-<YYYYmmdd-HHMMSS> (with a suffix if it exists)."""
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    out = root / f"{scenario.name}-{stamp}"
    i = 1
    while out.exists():
        out, i = root / f"{scenario.name}-{stamp}-{i}", i + 1
    return out


@contextmanager
def _signals_raise_interrupt() -> Iterator[None]:
    """SIGINT, SIGTERM and SIGHUP raise KeyboardInterrupt, so `finally` blocks run.

    SIGINT too: a process started in the background by a non-interactive shell (CI jobs, `cmd &`)
    inherits SIGINT ignored, and Python then installs no KeyboardInterrupt handler of its own.
    """

    def handler(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt(signal.Signals(signum).name)

    saved = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
    try:
        yield
    finally:
        for s, h in saved.items():
            signal.signal(s, h)


def _wait_for_end(
    group: ProcessGroup,
    terminal: str,
    console: Console,
    deadline: float,
    optional: dict[str, str] | None = None,
    dead: dict[str, dict[str, Any]] | None = None,
) -> None:
    """Return when `terminal` exits 0; NodeFailed for any other exit, RunTimeout at `deadline`.

    A node of `optional` (key -> what the run does without it) that exits is logged as a
    warning, recorded in `dead` (exit code, sim time, wall time since the start, its last
    output) and the run goes on without it.
    """
    optional = optional or {}
    dead = {} if dead is None else dead
    t0 = time.monotonic()
    while True:
        node = group.first_exited(skip=dead)
        if node is not None:
            code, name = node.exit_code(), node.spec.name
            if name == terminal and code == 0:
                return
            if name not in optional:
                raise NodeFailed(name, code, node.tail())
            sim = console.sim_time
            dead[name] = {
                "exit_code": code,
                "sim_time": sim,
                "wall_time": time.monotonic() - t0,
                "tail": node.tail(10),
            }
            at = f" at sim time {sim:.3f} s" if sim is not None else ""
            console.message(
                f"[walkman] WARNING: node '{name}' {exit_description(code)}{at}; "
                f"{optional[name]} (logs/{name}.log)"
            )
            continue
        if time.monotonic() > deadline:
            raise RunTimeout(
                f"run exceeded its wall-time limit; still running: {sorted(group.nodes)}"
            )
        console.tick()
        time.sleep(0.05)


def _prepare(
    scenario: Scenario,
    out: Path,
    run_mode: str,
    registry: dict[str, NodeEntry] | None,
    journal: bool,
    terminal: str,
) -> list[PlannedNode]:
    """Plan the nodes, then make the run directory: scenario copy and parameter files.

    Raises:
        ScenarioError: the scenario's parameters are invalid or it has no `terminal` node;
            raised before anything is written or started.
    """
    plan = plan_run(scenario, out, run_mode, registry, journal)
    if terminal not in [p.key for p in plan]:
        raise ScenarioError(
            f"{scenario.source or scenario.name}: nodes: the run needs '{terminal}' "
            f"(it ends the run); got {[p.key for p in plan]}"
        )
    out.mkdir(parents=True, exist_ok=True)
    if scenario.source is not None:
        shutil.copyfile(scenario.source, out / SCENARIO_COPY)
    for node in plan:
        write_params_file(node)
    return plan


def _start_nodes(
    group: ProcessGroup,
    plan: list[PlannedNode],
    terminal: str,
    ready_timeout: float,
    info: dict[str, Any],
) -> None:
    """Start the planned nodes in order, their pids into `info["pids"]`.

    The recorder is waited for at its start (its ready line: subscribed); the terminal node
    (the sim bridge, whose clock starts the run) only once every node before it printed its
    ready line, so all readers are matched before the first message.
    """
    pending: list[str] = []  # started, ready line not seen yet
    for node in plan:
        if node.key == terminal:
            group.wait_ready(pending, ready_timeout)
        recorder = node.key == RECORDER
        sigint_timeout, sigterm_timeout = node.entry.stop_timeouts
        started = group.start(
            NodeSpec(
                node.key,
                node.argv(),
                ready_line=RECORDER_READY if recorder else node.entry.ready_line,
                sigint_timeout=sigint_timeout,
                sigterm_timeout=sigterm_timeout,
                death_signal=signal.SIGTERM if recorder else signal.SIGKILL,
                niceness=RECORDER_NICENESS if recorder else 0,
            ),
            ready_timeout=ready_timeout,
            wait=recorder,
        )
        pending.append(node.key)
        info.setdefault("pids", {})[node.key] = started.pid


def run_scenario(
    scenario: Scenario,
    out_dir: Path | None = None,
    mode: str | None = None,
    timeout: float | None = None,
    console: Console | None = None,
    registry: dict[str, NodeEntry] | None = None,
    terminal: str = SIM_BRIDGE,
    ready_timeout: float = 60.0,
    journal: bool = True,
) -> dict[str, Any]:
    """Run `scenario` and return its summary (also written to OUT/summary.json).

    Args:
        scenario: the loaded scenario.
        out_dir: run directory (default `runs/<name>-<timestamp>`).
        mode: 'lockstep' or 'realtime' to override the scenario's.
        timeout: wall-clock limit [s] (default 120 + 20 x duration).
        console: output sink (default: stderr).
        registry: node key -> NodeEntry (default NODE_MODULES; tests pass their own nodes).
        terminal: key of the node whose exit 0 ends the run.
        ready_timeout: [s] to wait for a node's ready line (the recorder's).
        journal: the graph's own nodes journal their 1 kHz topics for the recorder to merge
            (recording/journal.py) instead of the recorder subscribing them over DDS.
    """
    out = (Path(out_dir) if out_dir is not None else default_out_dir(scenario)).absolute()
    run_mode = mode or scenario.mode
    limit = timeout if timeout is not None else 120.0 + 20.0 * scenario.duration
    console = console or Console(duration=scenario.duration)
    plan = _prepare(scenario, out, run_mode, registry, journal, terminal)
    domain, lock_fd = allocate_domain_id()
    env = node_environment(domain, out / "logs" / "ros")
    info: dict[str, Any] = {
        "scenario": scenario.name,
        "mode": run_mode,
        "domain_id": domain,
        "foot_placement": scenario.foot_placement,
        "status": "ok",
        "error": None,
        "started": datetime.datetime.now().isoformat(timespec="seconds"),
    }
    console.message(
        f"[walkman] run {scenario.name} ({run_mode}) -> {out}  (ROS_DOMAIN_ID={domain})"
    )
    t_start = time.monotonic()
    codes: dict[str, int] = {}
    try:
        with _signals_raise_interrupt(), ProcessGroup(out / "logs", env, console.line) as group:
            try:
                _start_nodes(group, plan, terminal, ready_timeout, info)
                t_sim = time.monotonic()
                optional = {p.key: p.entry.optional for p in plan if p.entry.optional}
                dead = info.setdefault("dead_nodes", {})
                _wait_for_end(group, terminal, console, t_start + limit, optional, dead)
                info["sim_wall_duration"] = (
                    group.nodes[terminal].ended or time.monotonic()
                ) - t_sim
            except NodeFailed as e:
                info.update(status="failed", error=str(e), failed_node=e.node)
            except RunTimeout as e:
                info.update(status="timeout", error=str(e))
            except KeyboardInterrupt as e:
                info.update(status="interrupted", error=f"interrupted ({e or 'SIGINT'})")
            finally:
                console.close()
                console.message("[walkman] stopping nodes")
                codes = group.stop_all(last=(RECORDER,))
    finally:
        os.close(lock_fd)
        info.update(wall_duration=time.monotonic() - t_start, exit_codes=codes)
        info.update(loop_durations(out / "logs" / f"{terminal}.log"))
        (out / RUN_INFO).write_text(json.dumps(info, indent=2) + "\n")
    if info["status"] != "ok":
        console.message(f"[walkman] run FAILED: {info['error']}")
    return write_summary(out, scenario)
