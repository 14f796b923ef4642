"""`walkman run` and its report, without a simulation: the CLI around a stubbed run.

The real thing (a stand run through the CLI writing report.md and the figures beside run.mcap) is
checked in tests/integration/test_stand_e2e.py; here: what the CLI does when the report fails.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from walkman_locomotion.orchestrator import cli
from walkman_locomotion.orchestrator import run as run_module
from walkman_locomotion.tools.report import report as report_module

ROOT = next(p for p in Path(__file__).resolve().parents if (p / "pyproject.toml").exists())


@pytest.fixture
def stub_run(monkeypatch: pytest.MonkeyPatch) -> list[dict]:
    """run_scenario replaced by one that writes an (empty) run.mcap and returns a summary."""
    calls: list[dict] = []

    def fake_run_scenario(scenario, out, **kwargs):  # noqa: ANN001, ANN003, ANN202
        calls.append({"scenario": scenario.name, "out": out, **kwargs})
        out.mkdir(parents=True, exist_ok=True)
        (out / "run.mcap").write_bytes(b"")
        return {
            "scenario": scenario.name,
            "passed": True,
            "status": "ok",
            "fell": {"value": False, "rule": "pelvis_height", "args": {}},
            "criteria": [],
        }

    monkeypatch.setattr(run_module, "run_scenario", fake_run_scenario)
    return calls


def test_a_failing_report_is_reported_and_keeps_the_verdict(
    stub_run: list[dict],
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture,
    tmp_path: Path,
) -> None:
    def broken(run_dir, snapshots=True, **kwargs):  # noqa: ANN001, ANN003, ANN202
        raise RuntimeError("matplotlib exploded")

    monkeypatch.setattr(report_module, "write_report", broken)
    out = tmp_path / "run"
    code = cli.main(["run", str(ROOT / "scenarios" / "stand.yaml"), "--out", str(out)])
    printed = capsys.readouterr()
    assert stub_run and stub_run[0]["out"] == out
    assert "report: not written (RuntimeError: matplotlib exploded)" in printed.err
    assert "report:" not in printed.out  # no report path claimed
    assert "scenario stand: PASSED" in printed.out
    assert f"recording: {out / 'run.mcap'}" in printed.out
    assert code == cli.EXIT_PASSED  # the run passed; a plotting failure does not hide that


def test_the_report_is_written_unless_no_report(
    stub_run: list[dict],
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture,
    tmp_path: Path,
) -> None:
    written: list[tuple[Path, bool]] = []

    def fake_report(run_dir, snapshots=True, **kwargs):  # noqa: ANN001, ANN003, ANN202
        written.append((Path(run_dir), snapshots))
        return Path(run_dir) / "report.md"

    monkeypatch.setattr(report_module, "write_report", fake_report)
    scenario = str(ROOT / "scenarios" / "stand.yaml")
    assert cli.main(["run", scenario, "--out", str(tmp_path / "a")]) == 0
    assert written == [(tmp_path / "a", False)]  # beside run.mcap, no snapshots by default
    assert f"report: {tmp_path / 'a' / 'report.md'}" in capsys.readouterr().out
    assert cli.main(["run", scenario, "--out", str(tmp_path / "b"), "--snapshots"]) == 0
    assert written[-1] == (tmp_path / "b", True)
    capsys.readouterr()
    assert cli.main(["run", scenario, "--out", str(tmp_path / "c"), "--no-report"]) == 0
    assert len(written) == 2 and "report:" not in capsys.readouterr().out
