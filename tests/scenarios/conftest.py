"""Run a scenario through the real CLI (every node its own process over DDS) and load its summary."""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


WALL_LIMIT = 3000.0  # [s] per scenario run: CI machines ran the walking graph at RTF 0.01-0.03


def run_scenario_cli(name: str, out: pathlib.Path, wall_limit: float = WALL_LIMIT
                     ) -> tuple[int, dict, str]:
    """`walkman run scenarios/NAME.yaml --out OUT --timeout WALL_LIMIT`; returns (exit code,
    summary, output tail)."""
    cmd = [sys.executable, "-m", "walkman_locomotion.orchestrator.cli", "run",
           str(ROOT / "scenarios" / f"{name}.yaml"), "--out", str(out), "--quiet", "--no-report",
           "--timeout", str(wall_limit)]
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=wall_limit + 120.0,
                            cwd=ROOT)
    summary_path = out / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.exists() else {}
    return result.returncode, summary, (result.stdout + result.stderr)[-4000:]


@pytest.fixture(scope="session")
def scenario_runs(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """Cache: each scenario runs once per session however many tests (and modules) look at it.

    `get(name)` -> (exit code, summary, output tail); `get.folder(name)`: the run's folder.
    """
    cache: dict[str, tuple[int, dict, str]] = {}
    folders: dict[str, pathlib.Path] = {}

    def get(name: str) -> tuple[int, dict, str]:
        if name not in cache:
            folders[name] = tmp_path_factory.mktemp(name)
            cache[name] = run_scenario_cli(name, folders[name])
        return cache[name]

    def folder(name: str) -> pathlib.Path:
        get(name)
        return folders[name]

    get.folder = folder  # type: ignore[attr-defined]
    return get  # type: ignore[return-value]


@pytest.fixture(scope="session")
def failing():
    """The failed_criteria helper, as a fixture (test modules here are not a package)."""
    return failed_criteria


def failed_criteria(summary: dict) -> list[str]:
    """One line per failing criterion (or the fall), for assertion messages."""
    lines = [f"{c['metric']} {c.get('args', {})} = {c.get('value')} (min {c.get('min')}, max {c.get('max')})"
             f"{' error: ' + c['error'] if c.get('error') else ''}"
             for c in summary.get("criteria", []) if not c.get("passed")]
    if summary.get("fell", {}).get("value"):
        lines.append(f"fell at t = {summary['fell'].get('t')}")
    return lines

