"""The chapter-4 scenarios under each foot placement: which survive, and what the footholds did.

Runs every `scenarios/fm_*.yaml` (or the given scenarios) once per foot placement (`mpc`: the
footstep-optimizing MPC, eq. 3.7; `forward_model`: ch. 4 on the predefined-footstep MPC, eq. 3.4;
`none`), in lockstep, two at a time, and prints one Markdown table (docs/forward_models.md):

    python bench/foot_placement_table.py [--out runs/foot_placement] [--jobs 2] [SCENARIO ...]

Per run: passed, fell (and when), the footstep corrections adopted and rejected (from
/footstep_status), the smallest ZMP support margin and the largest CoP excursion out of a sole
(from summary.json's criteria, where the scenario has them).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from walkman_locomotion.recording import mcap_io

ROOT = Path(__file__).resolve().parents[1]
PLACEMENTS = ("forward_model", "mpc", "none")
ADJUSTED, REJECTED = 3, 2  # walkman_msgs/FootstepStatus


def run(scenario: Path, placement: str, out: Path) -> Path:
    """`walkman run SCENARIO --foot-placement PLACEMENT`; the run's folder."""
    folder = out / f"{scenario.stem}-{placement}"
    command = [sys.executable, "-m", "walkman_locomotion.orchestrator.cli", "run", str(scenario)]
    command += ["--out", str(folder), "--quiet", "--no-report", "--foot-placement", placement]
    subprocess.run(command, cwd=ROOT, capture_output=True, check=False)
    return folder


def statuses(folder: Path) -> tuple[int, int]:
    """How many corrections /footstep_status reports ADJUSTED and REJECTED-by-correction."""
    adjusted = rejected = 0
    for _raw, msg in mcap_io.iter_decoded(folder / "run.mcap", ["/footstep_status"]):
        adjusted += msg.status == ADJUSTED
        rejected += msg.status == REJECTED and "correction" in msg.reason
    return adjusted, rejected


def row(folder: Path) -> str:
    """One table row from a run's summary.json and recording."""
    path = folder / "summary.json"
    if not path.exists():
        return f"| {folder.name} | no summary (the run did not finish) | | | | |"
    summary = json.loads(path.read_text())
    values = {c["metric"]: c.get("value") for c in summary.get("criteria", [])}
    fell = summary.get("fell", {})
    fall = f"falls at {fell.get('t', 0.0):.2f} s" if fell.get("value") else "no"
    adjusted, rejected = statuses(folder) if (folder / "run.mcap").exists() else (0, 0)
    margin, cop = values.get("zmp_support_margin"), values.get("cop_outside_sole")
    scenario, placement = folder.name.rsplit("-", 1)
    return (
        f"| {scenario} | {placement} | {'passes' if summary.get('passed') else 'fails'} | {fall} "
        f"| {adjusted} / {rejected} | "
        f"{'' if margin is None else f'{1000 * margin:.1f} mm'} / "
        f"{'' if cop is None else f'{1000 * cop:.2f} mm'} |"
    )


def main(argv: list[str] | None = None) -> int:
    """Run the grid and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=Path)
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "foot_placement")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--placement", action="append", choices=PLACEMENTS)
    args = parser.parse_args(argv)
    scenarios = args.scenarios or sorted((ROOT / "scenarios").glob("fm_*.yaml"))
    grid = [(s, p) for s in scenarios for p in (args.placement or PLACEMENTS)]
    with ThreadPoolExecutor(max_workers=max(args.jobs, 1)) as pool:
        folders = list(pool.map(lambda sp: run(sp[0], sp[1], args.out), grid))
    print(
        "| scenario | foot placement | verdict | fall | corrections adopted / rejected "
        "| ZMP margin / CoP out of sole |"
    )
    print("|---|---|---|---|---|---|")
    for folder in folders:
        print(row(folder))
    return 0


if __name__ == "__main__":
    sys.exit(main())
