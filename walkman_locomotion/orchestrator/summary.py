"""summary.json of a run: durations, messages per topic, fall, each criterion, overall pass.

Computed from the run directory alone (`scenario.yaml`, `run_info.json`, `run.mcap`), so
`walkman evaluate RUN_DIR` recomputes it at any time. A recording left unfinalized by a killed
recorder is first recovered (the original kept as `run.partial.mcap`), from the journals it left
when the nodes journaled.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

from walkman_locomotion.recording.journal import JOURNALS_DIR
from walkman_locomotion.recording.mcap_io import is_complete, recover_mcap
from walkman_locomotion.recording.recorder import merge_journals
from walkman_locomotion.recording.run_reader import RunRecording
from walkman_locomotion.recording.tf_writer import TfWriter, TfWriterConfig
from walkman_locomotion.scenario import criteria
from walkman_locomotion.scenario.loader import load_scenario
from walkman_locomotion.scenario.schema import Scenario

log = logging.getLogger(__name__)

RUN_INFO = "run_info.json"
SUMMARY = "summary.json"
SCENARIO_COPY = "scenario.yaml"
RECORDING = "run.mcap"


def ensure_finalized(path: Path) -> bool:
    """Recover `path` in place if it lacks its summary; True if a recovery was needed.

    A recorder killed while the nodes journaled (recording/journal.py) left its file empty and
    the journals beside it: they are merged instead.
    """
    journals = sorted((path.parent / JOURNALS_DIR).glob("*.journal"))
    if (path.is_file() and is_complete(path)) or not (path.is_file() or journals):
        return False
    partial = path.with_suffix(".partial.mcap")
    if path.is_file():
        path.rename(partial)
    if journals:
        n = merge_journals(path, journals, TfWriter(TfWriterConfig()))
        log.warning(
            "%s was not finalized (killed recorder?): merged %d messages from %s",
            path,
            n,
            [j.name for j in journals],
        )
        return True
    n = recover_mcap(partial, path)
    log.warning(
        "%s was not finalized (killed recorder?): recovered %d messages, original kept as %s",
        path,
        n,
        partial,
    )
    return True


def build_summary(scenario: Scenario, run_dir: Path, info: dict[str, Any]) -> dict[str, Any]:
    """The summary dict of a run (see module docstring; keys documented in docs/scenarios.md)."""
    path = run_dir / RECORDING
    recovered = ensure_finalized(path)
    out: dict[str, Any] = {
        "scenario": scenario.name,
        "description": scenario.description,
        "mode": info.get("mode", scenario.mode),
        "status": info.get("status", "unknown"),
        "error": info.get("error"),
        "wall_duration": info.get("wall_duration"),
        "foot_placement": info.get("foot_placement", scenario.foot_placement),
        # optional nodes (registry NodeEntry.optional) that died during the run, the run went on
        "dead_nodes": info.get("dead_nodes", {}),
    }
    if not path.is_file():
        return {
            **out,
            "passed": False,
            "error": out["error"] or f"no recording at {path}",
            "sim_duration": 0.0,
            "real_time_factor": None,
            "messages": {},
            "fell": {"value": None, "rule": scenario.fall.rule},
            "criteria": [],
        }
    run = RunRecording(path)
    t0, t1 = run.sim_span()
    # the simulation loop's own rate (the bridge's SIMSTATS), else the bridge process's lifetime
    loop = info.get("loop_sim_duration"), info.get("loop_wall_duration")
    sim_wall = info.get("sim_wall_duration") or info.get("wall_duration")
    fell = criteria.evaluate_fall(run, scenario)
    results = [criteria.evaluate_criterion(run, scenario, c) for c in scenario.criteria]
    passed = out["status"] == "ok" and fell["value"] is False and all(r["passed"] for r in results)
    return {
        **out,
        "passed": passed,
        "sim_duration": t1 - t0,
        "real_time_factor": (
            loop[0] / loop[1] if loop[0] and loop[1] else (t1 - t0) / sim_wall if sim_wall else None
        ),
        "messages": dict(sorted(run.counts().items())),
        "fell": fell,
        "criteria": results,
        "recording": {"path": str(path), "recovered": recovered},
    }


def write_summary(run_dir: Path, scenario: Scenario | None = None) -> dict[str, Any]:
    """Compute and write `run_dir/summary.json` (scenario from `run_dir/scenario.yaml` if None)."""
    run_dir = Path(run_dir)
    info_path = run_dir / RUN_INFO
    info = json.loads(info_path.read_text()) if info_path.is_file() else {}
    if scenario is None:
        scenario = load_scenario(run_dir / SCENARIO_COPY, default_name=info.get("scenario"))
    summary = build_summary(scenario, run_dir, info)
    (run_dir / SUMMARY).write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def format_summary(summary: dict[str, Any]) -> str:
    """A few human-readable lines of a summary."""
    rtf = summary.get("real_time_factor")
    lines = [
        f"scenario {summary['scenario']}: {'PASSED' if summary['passed'] else 'FAILED'} "
        f"(status {summary['status']}, sim {summary.get('sim_duration', 0):.3f} s, "
        f"wall {summary.get('wall_duration') or 0:.1f} s, rtf {rtf:.2f})"
        if rtf
        else f"scenario {summary['scenario']}: {'PASSED' if summary['passed'] else 'FAILED'} "
        f"(status {summary['status']})"
    ]
    if summary.get("error"):
        lines.append(f"  error: {summary['error'].splitlines()[0]}")
    for name, death in (summary.get("dead_nodes") or {}).items():
        sim = death.get("sim_time")
        at = f" at sim {sim:.3f} s" if sim is not None else ""
        lines.append(f"  node {name} died{at} (exit code {death.get('exit_code')}); run went on")
    fell = summary.get("fell", {})
    lines.append(f"  fell: {fell.get('value')} ({fell.get('rule')} {fell.get('args', {})})")
    for c in summary.get("criteria", []):
        bound = " ".join(f"{k} {c[k]}" for k in ("min", "max") if c.get(k) is not None)
        value = "n/a" if c["value"] is None else f"{c['value']:.6g}"
        lines.append(
            f"  [{'ok' if c['passed'] else 'FAIL'}] {c['metric']} {c['args'] or ''} = {value} "
            f"{c['unit']} ({bound}){'  ' + c['error'] if c.get('error') else ''}"
        )
    return "\n".join(lines)
