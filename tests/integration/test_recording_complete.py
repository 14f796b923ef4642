"""Every message published after a lockstep run starts is in its recording, however slow the
recorder: one /joint_command per bridge tick plus the answer to the initial state, one state of
each stamp (the initial one possibly re-published while its answer is held), none missing.

Two recorders that lost messages before the fix: one that subscribes /joint_command 0.5 s after the
first state, as a slow discovery does (lost the first 378-710 commands; CI 313-930), and one
stopped (SIGSTOP) for 3 s mid-run, as on a loaded machine (lost ~250-500 ticks of every topic).
"""

from __future__ import annotations

import collections
import dataclasses
import os
import pathlib
import re
import signal
import threading
import time
from collections.abc import Callable

import pytest
from mcap.reader import make_reader

from walkman_locomotion.orchestrator.registry import NODE_MODULES, RECORDER
from walkman_locomotion.orchestrator.run import run_scenario
from walkman_locomotion.scenario.loader import load_scenario

pytestmark = [pytest.mark.integration, pytest.mark.slow]

ROOT = pathlib.Path(__file__).resolve().parents[2]
NODES_DIR = pathlib.Path(__file__).parent / "nodes"
TOPICS = (
    "/clock",
    "/joint_states",
    "/imu",
    "/l_foot_ft",
    "/r_foot_ft",
    "/ground_truth/odom",
    "/joint_command",
)


def recorded_stamps(path: pathlib.Path) -> dict[str, list[int]]:
    """Topic -> log times [ns] (= header stamps) in the file."""
    out: dict[str, list[int]] = collections.defaultdict(list)
    with path.open("rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            out[channel.topic].append(message.log_time)
    return out


def to_the_recorder(out: pathlib.Path, action: Callable[[int], None]) -> threading.Thread:
    """A thread that calls `action(recorder pid)` once the bridge reports progress."""

    def wait_then_act() -> None:
        log, deadline = out / "logs" / "sim_bridge.log", time.monotonic() + 120.0
        while time.monotonic() < deadline:
            if log.exists() and "PROGRESS" in log.read_text(errors="replace"):
                break
            time.sleep(0.05)
        pid = recorder_pid(out)
        if pid is not None:
            action(pid)

    thread = threading.Thread(target=wait_then_act, daemon=True)
    thread.start()
    return thread


def stop_recorder_for(out: pathlib.Path, seconds: float) -> threading.Thread:
    """A thread that SIGSTOPs the run's recorder for `seconds` once the bridge reports progress."""

    def pause(pid: int) -> None:
        os.kill(pid, signal.SIGSTOP)
        time.sleep(seconds)
        os.kill(pid, signal.SIGCONT)

    return to_the_recorder(out, pause)


@pytest.mark.parametrize("recorder", ["late_subscriber", "stopped_3s", "stopped_3s_journaled"])
def test_a_slow_recorder_misses_nothing(
    recorder: str, tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Over DDS (journal=False: the recorder subscribes everything) and with the nodes' journals."""
    pytest.importorskip("walkman_msgs.msg")
    registry = dict(NODE_MODULES)
    if recorder == "late_subscriber":
        monkeypatch.setenv(
            "PYTHONPATH",
            os.pathsep.join(filter(None, [str(NODES_DIR), os.environ.get("PYTHONPATH")])),
        )
        registry[RECORDER] = dataclasses.replace(
            registry[RECORDER], module="walkman_test_late_recorder"
        )
    scenario = dataclasses.replace(load_scenario(ROOT / "scenarios" / "stand.yaml"), duration=2.0)
    out = tmp_path / "run"
    pauser = stop_recorder_for(out, 3.0) if recorder.startswith("stopped_3s") else None
    summary = run_scenario(
        scenario, out_dir=out, registry=registry, journal=recorder.endswith("journaled")
    )
    if pauser is not None:
        pauser.join(timeout=10.0)
    assert summary["status"] == "ok", summary.get("error")
    ticks = int(
        re.search(
            r"TICKSTATS node=sim_bridge .* n=(\d+)", (out / "logs" / "sim_bridge.log").read_text()
        ).group(1)
    )
    assert ticks == 2000
    assert_every_tick_recorded(out / "run.mcap", ticks)


def assert_every_tick_recorded(path: pathlib.Path, ticks: int) -> None:
    """One message of each of TOPICS per tick 0..ticks (the initial state possibly twice)."""
    stamps = recorded_stamps(path)
    expected = [k * 1_000_000 for k in range(ticks + 1)]  # [ns] t = 0, 1 ms, ..., 2 s
    wrong = []
    for topic in TOPICS:
        got = sorted(t for t in stamps[topic] if t <= expected[-1])
        if topic != "/joint_command":  # the bridge may re-publish its initial state (1 s period)
            got = [t for i, t in enumerate(got) if t != 0 or i == 0]  # while the answer is held
        missing = sorted(set(expected) - set(got))
        if got != expected:
            wrong.append(
                f"{topic}: {len(got)} recorded, {len(missing)} missing (first "
                f"{[m / 1e6 for m in missing[:3]]} ms), {len(got) - len(set(got))} twice"
            )
    assert not wrong, f"expected {len(expected)} of each: " + "; ".join(wrong)


def test_a_killed_recorder_leaves_journals_that_make_the_recording(tmp_path: pathlib.Path) -> None:
    """SIGKILL the recorder mid-run: the run fails naming it, and its summary merges the journals
    (the nodes', and the recorder's own: /robot_description) into a complete run.mcap."""
    pytest.importorskip("walkman_msgs.msg")
    scenario = dataclasses.replace(load_scenario(ROOT / "scenarios" / "stand.yaml"), duration=3.0)
    out = tmp_path / "run"
    killer = to_the_recorder(out, lambda pid: os.kill(pid, signal.SIGKILL))
    summary = run_scenario(scenario, out_dir=out)
    killer.join(timeout=10.0)
    assert summary["status"] == "failed" and "recorder" in summary["error"]
    assert (out / "run.partial.mcap").exists() and not (out / "journals").exists()
    stamps = recorded_stamps(out / "run.mcap")
    assert len(stamps["/robot_description"]) == 1
    last = max(stamps["/joint_states"]) // 1_000_000
    assert last > 100, "the bridge ran on after the recorder's death for a while"
    assert_every_tick_recorded(out / "run.mcap", last - 10)  # the last answers may be missing


def recorder_pid(out: pathlib.Path) -> int | None:
    """The recorder's pid, from its command line (run_info.json is written at the end)."""
    marker = f"recorder_node --ros-args -r __node:=recorder --params-file {out}/"
    for entry in pathlib.Path("/proc").iterdir():
        try:
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except (OSError, UnicodeDecodeError):
            continue
        if entry.name.isdigit() and marker in cmdline:
            return int(entry.name)
    return None
