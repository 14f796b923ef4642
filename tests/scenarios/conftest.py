"""Run a scenario through the real CLI (each node its own process over DDS), load its summary."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
from concurrent.futures import Future, ThreadPoolExecutor

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


WALL_LIMIT = 3000.0  # [s] per scenario run: generous, for slow, heavily loaded CI machines


def run_scenario_cli(
    name: str, out: pathlib.Path, wall_limit: float = WALL_LIMIT
) -> tuple[int, dict, str]:
    """`walkman run scenarios/NAME.yaml --out OUT --timeout WALL_LIMIT`; returns (exit code,
    summary, output tail)."""
    cmd = [
        sys.executable,
        "-m",
        "walkman_locomotion.orchestrator.cli",
        "run",
        str(ROOT / "scenarios" / f"{name}.yaml"),
        "--out",
        str(out),
        "--quiet",
        "--no-report",
        "--timeout",
        str(wall_limit),
    ]
    result = subprocess.run(
        cmd, capture_output=True, text=True, timeout=wall_limit + 120.0, cwd=ROOT
    )
    summary_path = out / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.exists() else {}
    return result.returncode, summary, (result.stdout + result.stderr)[-4000:]


JOBS = int(os.environ.get("WALKMAN_TEST_SCENARIO_JOBS", "2"))  # scenario runs at a time
_PLANNED: list[str] = []  # every scenario a collected test gets from scenario_runs, in order


def pytest_collection_finish(session: pytest.Session) -> None:
    """Note the scenarios the selected tests will ask `scenario_runs` for (their `name`)."""
    for item in session.items:
        name = getattr(item, "callspec", None) and item.callspec.params.get("name")
        if "scenario_runs" in getattr(item, "fixturenames", ()) and name and name not in _PLANNED:
            _PLANNED.append(name)


@pytest.fixture(scope="session")
def scenario_runs(tmp_path_factory: pytest.TempPathFactory):  # noqa: ANN201
    """Cache: each scenario runs once per session however many tests (and modules) look at it.

    The first request starts every planned scenario (the collected tests' `name` parameters), JOBS
    at a time (environment variable WALKMAN_TEST_SCENARIO_JOBS, default 2): they are lockstep
    runs, the same whatever the machine's load (test_walking_scenarios checks it), and one graph
    leaves the cores idle in its DDS round trips, so two at a time finish sooner than one after
    the other.

    `get(name)` -> (exit code, summary, output tail); `get.folder(name)`: the run's folder.
    """
    pool = ThreadPoolExecutor(max_workers=max(JOBS, 1), thread_name_prefix="scenario")
    runs: dict[str, Future] = {}
    folders: dict[str, pathlib.Path] = {}

    def submit(name: str) -> None:
        if name not in runs:
            folders[name] = tmp_path_factory.mktemp(name)
            runs[name] = pool.submit(run_scenario_cli, name, folders[name])

    def get(name: str) -> tuple[int, dict, str]:
        for planned in _PLANNED:
            submit(planned)
        submit(name)
        return runs[name].result()

    def folder(name: str) -> pathlib.Path:
        get(name)
        return folders[name]

    get.folder = folder  # type: ignore[attr-defined]
    yield get
    pool.shutdown(wait=True, cancel_futures=True)


@pytest.fixture(scope="session")
def failing():
    """The failed_criteria helper, as a fixture (test modules here are not a package)."""
    return failed_criteria


def failed_criteria(summary: dict) -> list[str]:
    """One line per failing criterion (or the fall), for assertion messages."""
    lines = [
        f"{c['metric']} {c.get('args', {})} = {c.get('value')} "
        f"(min {c.get('min')}, max {c.get('max')})"
        f"{' error: ' + c['error'] if c.get('error') else ''}"
        for c in summary.get("criteria", [])
        if not c.get("passed")
    ]
    if summary.get("fell", {}).get("value"):
        lines.append(f"fell at t = {summary['fell'].get('t')}")
    return lines
