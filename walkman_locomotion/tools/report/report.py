"""A run's Markdown report: `report.md` beside `run.mcap`.

It holds the scenario, the pass/fail table from `summary.json`, the figures embedded and the
figures skipped (and why).

    python -m walkman_locomotion.tools.report.report runs/stand  # or report.write_report(run_dir)
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import Any

from walkman_locomotion.tools.report.context import context_for
from walkman_locomotion.tools.report.plots import FigureOutcome, make_figures
from walkman_locomotion.tools.report.series import DEFAULT_MAX_RATE, load_run

log = logging.getLogger(__name__)

FIGURE_CAPTIONS = {
    "tracking": "CoM (blue), left foot (red), right foot (green) in x, y, z; solid measured "
    "(estimate, odom), dashed desired (planner reference), dotted ground truth (world). "
    "Cf. thesis Figs. 3-9 and 3-11.",
    "lateral": "Lateral CoM and feet, desired vs measured (cf. thesis Fig. 3-13).",
    "com_zmp": "CoM and ZMP along X, Y and the CoM height; blue solid measured, red dash-dot "
    "desired (cf. thesis Fig. 5-12).",
    "support_polygon": "Top view: measured/desired ZMP, per-foot CoP and the sole rectangles at "
    "each foothold.",
    "joint_torques": "Measured joint torques with the torque limits (dashed).",
    "solve_times": "Whole-body controller compute time per tick and its distribution.",
    "pelvis_height": "Pelvis height (ground truth, estimate) and CoM height.",
    "foot_forces": "Foot F/T normal forces and their sum against the robot weight.",
    "imu": "Pelvis IMU tilt and specific force.",
}


def _fmt(value: Any) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, dict):
        return ", ".join(f"{k}={_fmt(v)}" for k, v in value.items()) or "—"
    return str(value)


def _verdict(passed: Any) -> str:
    return "**PASS**" if passed is True else "**FAIL**" if passed is False else "?"


def _summary_section(summary: dict[str, Any] | None) -> list[str]:
    if summary is None:
        return ["_no summary.json in the run directory: no pass/fail evaluation._", ""]
    lines = []
    passed = summary.get("passed")
    lines.append(f"Result: {_verdict(passed)}")
    lines.append("")
    fall = summary.get("fell", summary.get("fall"))
    if isinstance(fall, dict):
        fell = fall.get("value")
        when = (
            f" at t = {fall['t']:.3f} s" if fell and isinstance(fall.get("t"), (int, float)) else ""
        )
        lines.append(f"Fall ({fall.get('rule', '?')} {_fmt(fall.get('args'))}): {_fmt(fell)}{when}")
        lines.append("")
    criteria = summary.get("criteria") or []
    if criteria:
        lines += ["| criterion | args | value | min | max | result |", "|---|---|---|---|---|---|"]
        for c in criteria:
            unit = f" {c['unit']}" if c.get("unit") else ""
            value = _fmt(c.get("value")) + (unit if c.get("value") is not None else "")
            note = f" ({c['error']})" if c.get("error") else ""
            metric, args = c.get("metric", "?"), _fmt(c.get("args"))
            bounds = f"{_fmt(c.get('min'))} | {_fmt(c.get('max'))}"
            lines.append(
                f"| `{metric}` | {args} | {value} | {bounds} | {_verdict(c.get('passed'))}{note} |"
            )
        lines.append("")
    other = {
        k: v
        for k, v in summary.items()
        if k not in ("criteria", "fall", "fell", "passed", "scenario", "description")
        and isinstance(v, (str, int, float, bool))
    }
    if other:
        lines += (
            ["| run | |", "|---|---|"] + [f"| {k} | {_fmt(v)} |" for k, v in other.items()] + [""]
        )
    return lines


def _scenario_name(run_dir: Path, summary: dict[str, Any] | None) -> str:
    if summary:
        s = summary.get("scenario")
        if isinstance(s, dict):
            return str(s.get("name", run_dir.name))
        if s:
            return str(s)
    return run_dir.name


def _scenario_text(run_dir: Path) -> str | None:
    for name in ("scenario.yaml", "scenario.yml"):
        path = run_dir / name
        if path.is_file():
            return path.read_text()
    return None


def _scenario_facts(run_dir: Path) -> tuple[str | None, tuple[float, float] | None]:
    """(variant, foot_size) from the run's copy of its scenario, when there is one."""
    text = _scenario_text(run_dir)
    if text is None:
        return None, None
    try:
        import yaml

        data = yaml.safe_load(text) or {}
        robot = data.get("robot") or {}
        foot = robot.get("foot_size")
        return robot.get("variant"), (tuple(float(v) for v in foot) if foot else None)  # type: ignore[return-value]
    except Exception as exc:  # noqa: BLE001 - the report survives a malformed copy
        log.warning("scenario copy unreadable (%s)", exc)
        return None, None


def write_report(
    run_dir: str | Path, snapshots: bool = True, max_rate: float = DEFAULT_MAX_RATE
) -> Path:
    """Write `report.md` (and `figures/*.png`) into a run directory.

    Args:
        run_dir: the run directory holding `run.mcap` (and `summary.json`, `scenario.yaml` when the
            orchestrator wrote them).
        snapshots: also try a strip of MuJoCo snapshots (skipped cleanly without GL).
        max_rate: plotting resolution of the 1 kHz topics [Hz].

    Returns:
        The path of `report.md`.

    Raises:
        FileNotFoundError: no `run.mcap` in `run_dir`.
    """
    run_dir = Path(run_dir)
    mcap = run_dir / "run.mcap"
    if not mcap.is_file():
        raise FileNotFoundError(f"no run.mcap in {run_dir}")
    summary_path = run_dir / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.is_file() else None
    variant, foot_size = _scenario_facts(run_dir)
    run = load_run(mcap, max_rate=max_rate)
    ctx = context_for(run, variant=variant, foot_size=foot_size)
    outcomes: list[FigureOutcome] = make_figures(run, run_dir / "figures", ctx)
    snapshot_line = None
    if snapshots:
        from walkman_locomotion.tools.report.snapshots import render_strip

        strip, why = render_strip(
            mcap,
            run_dir / "figures" / "snapshots.png",
            variant=ctx.variant,
            foot_size=ctx.foot_size,
        )
        snapshot_line = (
            "![snapshots](figures/snapshots.png)" if strip else f"_snapshots skipped: {why}_"
        )

    name = _scenario_name(run_dir, summary)
    lines = [f"# Run report: {name}", ""]
    description = summary.get("description") if summary else None
    if description:
        lines += [str(description), ""]
    lines += [
        f"Recording: `{mcap.name}` ({mcap.stat().st_size / 1e6:.1f} MB); robot variant: "
        f"{ctx.variant or 'unknown'}.",
        "",
    ]
    lines += ["## Result", ""] + _summary_section(summary)
    lines += ["## Topics recorded", "", "| topic | messages |", "|---|---|"]
    lines += [f"| `{t}` | {n} |" for t, n in sorted(run.counts.items())] + [""]
    if snapshot_line:
        lines += ["## Snapshots", "", snapshot_line, ""]
    lines += ["## Figures", ""]
    for o in outcomes:
        if o.path is not None:
            rel = o.path.relative_to(run_dir).as_posix()
            lines += [
                f"### {o.name}",
                "",
                f"![{o.name}]({rel})",
                "",
                FIGURE_CAPTIONS.get(o.name, ""),
                "",
            ]
    skipped = [o for o in outcomes if o.path is None]
    if skipped or ctx.notes:
        lines += ["## Skipped", ""]
        lines += [f"- `{o.name}`: {o.reason}" for o in skipped]
        lines += [f"- note: {n}" for n in ctx.notes]
        lines.append("")
    text = _scenario_text(run_dir)
    if text is not None:
        lines += ["## Scenario", "", "```yaml", text.rstrip(), "```", ""]
    out = run_dir / "report.md"
    out.write_text("\n".join(lines))
    return out


def main(argv: list[str] | None = None) -> int:
    """CLI: write the report of a run directory."""
    parser = argparse.ArgumentParser(
        description="Write report.md (and figures/) for a run directory."
    )
    parser.add_argument("run_dir", type=Path)
    parser.add_argument(
        "--no-snapshots", action="store_true", help="skip the MuJoCo snapshot strip"
    )
    args = parser.parse_args(argv)
    try:
        path = write_report(args.run_dir, snapshots=not args.no_snapshots)
    except FileNotFoundError as exc:
        print(f"walkman report: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
