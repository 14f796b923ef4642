"""End to end: `walkman run scenarios/stand.yaml` (5 s lockstep), read back by rosbags; the CLI
also writes report.md and its figures beside run.mcap (no `--no-report`)."""

from __future__ import annotations

import json
import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

pytestmark = [pytest.mark.integration, pytest.mark.slow]

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXPECTED_RATES = {  # [Hz] nominal, in sim time
    "/clock": 1000.0,
    "/joint_states": 1000.0,
    "/imu": 1000.0,
    "/l_foot_ft": 1000.0,
    "/r_foot_ft": 1000.0,
    "/ground_truth/odom": 1000.0,
    "/joint_command": 1000.0,
}


def run_stand(out: pathlib.Path) -> dict:
    cmd = [
        sys.executable,
        "-m",
        "walkman_locomotion.orchestrator.cli",
        "run",
        str(ROOT / "scenarios" / "stand.yaml"),
        "--out",
        str(out),
        "--quiet",
        "--timeout",
        "400",
    ]
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    (out / "cli_output.txt").write_text(result.stdout + "\n--- stderr ---\n" + result.stderr)
    return json.loads((out / "summary.json").read_text())


def joint_positions(path: pathlib.Path) -> tuple[np.ndarray, np.ndarray]:
    with AnyReader([path]) as reader:
        conns = [c for c in reader.connections if c.topic == "/joint_states"]
        rows = [
            (t, np.array(reader.deserialize(raw, c.msgtype).position))
            for c, t, raw in reader.messages(conns)
        ]
    return np.array([r[0] for r in rows]), np.array([r[1] for r in rows])


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> list[tuple[pathlib.Path, dict]]:
    out = []
    for i in range(2):
        d = tmp_path_factory.mktemp(f"stand{i}")
        out.append((d, run_stand(d)))
    return out


def test_stand_passes_its_criteria(runs) -> None:
    _, summary = runs[0]
    assert summary["passed"], json.dumps(summary, indent=1)
    assert summary["fell"]["value"] is False
    deviation = next(c for c in summary["criteria"] if c["metric"] == "pelvis_height_deviation")
    assert deviation["value"] < 0.02  # [m]
    assert summary["sim_duration"] == pytest.approx(5.0, abs=0.01)


def test_recording_holds_every_expected_topic_at_its_rate(runs) -> None:
    out, _ = runs[0]
    with AnyReader([out / "run.mcap"]) as reader:
        times: dict[str, list[int]] = {}
        for c, t, raw in reader.messages():
            reader.deserialize(raw, c.msgtype)  # every message decodes with its embedded schema
            times.setdefault(c.topic, []).append(t)
    assert len(times.get("/robot_description", [])) == 1
    for topic, rate in EXPECTED_RATES.items():
        t = np.array(times[topic]) * 1e-9
        assert (len(t) - 1) / (t[-1] - t[0]) == pytest.approx(rate, rel=0.01), topic
        assert t[-1] == pytest.approx(5.0, abs=1e-6), topic
        assert np.all(np.diff(np.sort(t)) > 0), f"{topic}: duplicate stamps"


def test_a_second_run_gives_the_same_joint_states(runs) -> None:
    (a, _), (b, _) = runs
    ta, qa = joint_positions(a / "run.mcap")
    tb, qb = joint_positions(b / "run.mcap")
    common = np.intersect1d(ta, tb)  # tick 0 can be missed by a late-matching recorder
    assert common.size >= 4990
    ia, ib = np.searchsorted(ta, common), np.searchsorted(tb, common)
    np.testing.assert_array_equal(qa[ia], qb[ib])


def test_the_cli_writes_the_report_and_its_figures_beside_the_recording(runs) -> None:
    out, summary = runs[0]
    printed = (out / "cli_output.txt").read_text()
    assert f"report: {out / 'report.md'}" in printed and "report: not written" not in printed
    text = (out / "report.md").read_text()
    assert "# Run report: stand" in text and "**PASS**" in text
    linked = re.findall(r"!\[(\w+)\]\(figures/(\w+)\.png\)", text)
    assert all(alt == stem for alt, stem in linked)
    stems = {stem for _, stem in linked}
    # a stand run has no planner: these four (the planner figures are skipped, with the reason)
    assert stems == {"joint_torques", "pelvis_height", "foot_forces", "imu"}, text
    on_disk = {p.stem for p in (out / "figures").glob("*.png")}
    assert on_disk == stems  # every figure written is in the report, and only those
    for stem in stems:
        data = (out / "figures" / f"{stem}.png").read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, stem
    assert "failed:" not in text  # no figure broke (a broken one is listed as skipped, failed)
    rows = dict(re.findall(r"^\| `(/[^`]+)` \| (\d+) \|$", text, flags=re.MULTILINE))
    assert int(rows["/joint_states"]) == summary["messages"]["/joint_states"] > 4990
