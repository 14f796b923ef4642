"""Real processes: clean stop, named failures, SIGKILL escalation, no leftovers."""

from __future__ import annotations

import io
import json
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import time

import pytest
from rosbags.highlevel import AnyReader

from walkman_locomotion.orchestrator.progress import Console
from walkman_locomotion.orchestrator.registry import NODE_MODULES, NodeEntry
from walkman_locomotion.orchestrator.run import run_scenario
from walkman_locomotion.scenario.loader import parse_scenario

pytestmark = pytest.mark.integration

NODES_DIR = pathlib.Path(__file__).parent / "nodes"
REGISTRY = {
    "recorder": NODE_MODULES["recorder"],
    "talker": NodeEntry("walkman_test_talker", use_sim_time=False),
    "crasher": NodeEntry("walkman_test_crasher"),
    "stubborn": NodeEntry("walkman_test_stubborn", stop_timeouts=(0.5, 0.5)),
}


@pytest.fixture(autouse=True)
def test_nodes_importable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(
        "PYTHONPATH", os.pathsep.join(filter(None, [str(NODES_DIR), os.environ.get("PYTHONPATH")]))
    )


def processes_mentioning(text: str) -> list[tuple[int, str]]:
    """Live (non-zombie) processes whose command line contains `text` (a /proc scan, no psutil)."""
    found = []
    for entry in pathlib.Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            state = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if text in cmdline and state != "Z":
            found.append((int(entry.name), cmdline))
    return found


def assert_gone(out: pathlib.Path, pids: dict[str, int] | None = None) -> None:
    assert processes_mentioning(str(out)) == []
    for name, pid in (pids or {}).items():
        assert not pathlib.Path(f"/proc/{pid}/cmdline").exists() or str(out) not in pathlib.Path(
            f"/proc/{pid}/cmdline"
        ).read_text(errors="replace"), f"{name} (pid {pid}) left behind"


def run(tmp_path: pathlib.Path, nodes: dict, **kwargs):
    scenario = parse_scenario(
        {
            "name": "orchestrator_test",
            "duration": 0.2,
            "nodes": nodes,
            "fall": {"rule": "none"},
            "criteria": [{"metric": "message_count", "topic": "/clock", "min": 1}],
        },
        "orchestrator_test.yaml",
        REGISTRY,
    )
    stream = io.StringIO()
    out = tmp_path / "run"
    summary = run_scenario(
        scenario,
        out,
        registry=REGISTRY,
        terminal="talker",
        console=Console(stream=stream),
        **kwargs,
    )
    return summary, out, json.loads((out / "run_info.json").read_text()), stream.getvalue()


def test_clean_run_records_stops_and_summarizes(tmp_path: pathlib.Path) -> None:
    summary, out, info, console = run(tmp_path, {"talker": {"count": 200}})
    assert info["status"] == "ok", info
    assert info["exit_codes"] == {"talker": 0, "recorder": 0}
    assert summary["passed"] and summary["messages"]["/clock"] == 200
    assert summary["messages"]["/chatter"] >= 150  # a topic outside the table, found by discovery
    params = (out / "params" / "talker.yaml").read_text()
    assert "/talker:" in params and "ros__parameters:" in params and "count: 200" in params
    assert "TALKER START" in (out / "logs" / "talker.log").read_text()
    assert "[talker] TALKER START" in console  # shown prefixed
    assert "PROGRESS" not in console.replace("[walkman]", "")  # progress lines are not echoed
    with AnyReader([out / "run.mcap"]) as reader:
        assert {c.topic: c.msgcount for c in reader.connections}["/clock"] == 200
    assert_gone(out, info["pids"])


def test_a_dying_node_fails_the_run_naming_it_with_its_log(tmp_path: pathlib.Path) -> None:
    summary, out, info, console = run(tmp_path, {"talker": {"count": 100000}, "crasher": {}})
    assert info["status"] == "failed" and info["failed_node"] == "crasher"
    assert "node 'crasher' exited with code 1" in info["error"]
    assert "boom: walkman_test_crasher gives up" in info["error"]  # the tail of its log
    assert summary["passed"] is False and "crasher" in summary["error"]
    assert info["exit_codes"]["crasher"] == 1 and info["exit_codes"]["recorder"] == 0
    assert info["wall_duration"] < 60
    assert_gone(out, info["pids"])


def test_a_node_ignoring_sigint_and_sigterm_is_killed(tmp_path: pathlib.Path) -> None:
    t0 = time.monotonic()
    summary, out, info, _ = run(tmp_path, {"talker": {"count": 100}, "stubborn": {}})
    assert info["status"] == "ok"
    assert info["exit_codes"]["stubborn"] == -signal.SIGKILL
    assert time.monotonic() - t0 < 60
    assert_gone(out, info["pids"])


DRIVER = textwrap.dedent("""
    import io, sys
    sys.path.insert(0, {tests!r})
    from test_orchestrator import REGISTRY
    from walkman_locomotion.orchestrator.progress import Console
    from walkman_locomotion.orchestrator.run import run_scenario
    from walkman_locomotion.scenario.loader import parse_scenario
    s = parse_scenario({{"name": "driver", "duration": 100.0, "fall": {{"rule": "none"}},
                        "nodes": {{"talker": {{"count": 1000000}}}}}},
                       "driver.yaml", REGISTRY)
    run_scenario(s, {out!r}, registry=REGISTRY, terminal="talker",
                 console=Console(stream=sys.stdout))
""")


def _as_background_job() -> None:
    """Start as `cmd &` from a non-interactive shell (CI) does: with SIGINT ignored."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def start_driver(out: pathlib.Path) -> subprocess.Popen:
    code = DRIVER.format(tests=str(pathlib.Path(__file__).parent), out=str(out))
    proc = subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        preexec_fn=_as_background_job,
    )
    deadline = time.monotonic() + 60
    log = out / "logs" / "talker.log"
    while not (log.exists() and "TALKER START" in log.read_text()):
        assert proc.poll() is None and time.monotonic() < deadline, (
            "driver did not start the talker"
        )
        time.sleep(0.1)
    return proc


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_stopping_the_orchestrator_stops_everything(tmp_path: pathlib.Path, sig: int) -> None:
    out = tmp_path / "run"
    proc = start_driver(out)
    time.sleep(0.5)
    proc.send_signal(sig)
    assert proc.wait(timeout=60) == 0
    info = json.loads((out / "run_info.json").read_text())
    assert info["status"] == "interrupted" and info["exit_codes"]["recorder"] == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["passed"] is False and summary["messages"]["/clock"] > 0
    assert summary["recording"]["recovered"] is False  # the recorder finalized its file
    assert_gone(out, info["pids"])


def test_a_killed_orchestrator_leaves_no_node_behind(tmp_path: pathlib.Path) -> None:
    out = tmp_path / "run"
    proc = start_driver(out)
    assert len(processes_mentioning(str(out))) >= 2
    proc.kill()
    proc.wait()
    deadline = time.monotonic() + 10
    while processes_mentioning(str(out)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert_gone(out)


CLI_WITH_TEST_NODES = textwrap.dedent("""
    import sys
    sys.path.insert(0, {tests!r})
    from test_orchestrator import REGISTRY
    from walkman_locomotion.orchestrator import registry
    from walkman_locomotion.orchestrator.cli import main
    # the test nodes instead of the stack's; the talker ends the run like the sim bridge would
    registry.NODE_MODULES.clear()
    registry.NODE_MODULES.update(REGISTRY, sim_bridge=REGISTRY["talker"])
    sys.exit(main(sys.argv[1:]))
""")


def test_the_cli_exits_non_zero_naming_a_dying_node(tmp_path: pathlib.Path) -> None:
    """`walkman run` (the CLI's main, exit code of the process): a node dies -> exit 3, named."""
    scenario = tmp_path / "dies.yaml"
    scenario.write_text(
        "name: dies\nduration: 100.0\nfall: {rule: none}\n"
        "nodes: {sim_bridge: {count: 100000}, crasher: {}}\n"
    )
    out = tmp_path / "run"
    code = CLI_WITH_TEST_NODES.format(tests=str(pathlib.Path(__file__).parent))
    t0 = time.monotonic()
    result = subprocess.run(
        [sys.executable, "-c", code, "run", str(scenario), "--out", str(out), "--no-report"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    output = result.stdout + result.stderr
    assert result.returncode == 3, output  # EXIT_ERROR: a node died
    assert "scenario dies: FAILED" in result.stdout, output
    assert "error: node 'crasher' exited with code 1" in result.stdout, output
    assert "[crasher] boom: walkman_test_crasher gives up" in result.stderr, output  # its log line
    info = json.loads((out / "run_info.json").read_text())
    assert info["failed_node"] == "crasher" and info["exit_codes"]["recorder"] == 0
    assert time.monotonic() - t0 < 60  # not the 100 s of the scenario
    assert_gone(out, info["pids"])
