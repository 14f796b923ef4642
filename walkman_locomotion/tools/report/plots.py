"""Plot a recorded run: `walkman plot RUN.mcap [--out DIR]` writes one PNG per figure.

The figures follow the thesis' (Figs. 3-9/3-11/3-13: CoM and feet, desired dashed vs measured
solid; Fig. 5-12: CoM and ZMP), plus ZMP/CoP against the support polygon, joint torques against
their limits, WBC solve times, pelvis height, foot F/T forces and the IMU. A figure whose topics
the run lacks is skipped and the reason printed (a stand run has no planner reference).
"""

from __future__ import annotations

import argparse
import logging
import sys
from dataclasses import dataclass
from pathlib import Path

from walkman_locomotion.tools.report.context import PlotContext, context_for
from walkman_locomotion.tools.report.figures import FIGURES, SkipFigure
from walkman_locomotion.tools.report.series import DEFAULT_MAX_RATE, RunSeries, load_run

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class FigureOutcome:
    """What happened to one figure.

    Attributes:
        name: figure name (PNG stem).
        path: the written PNG, or None if skipped.
        reason: why it was skipped ('' if written).
    """

    name: str
    path: Path | None
    reason: str = ""


def make_figures(
    run: RunSeries,
    out_dir: str | Path,
    ctx: PlotContext | None = None,
    only: tuple[str, ...] = (),
    dpi: int = 110,
) -> list[FigureOutcome]:
    """Draw every figure the run supports into `out_dir`/<name>.png.

    Args:
        run: the decoded recording (`series.load_run`).
        out_dir: directory for the PNGs (created).
        ctx: robot facts (default: `context_for(run)`).
        only: restrict to these figure names.
        dpi: PNG resolution.

    Returns:
        One outcome per figure, written or skipped, in report order.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ctx = ctx if ctx is not None else context_for(run)
    outcomes = []
    for name, draw in FIGURES.items():
        if only and name not in only:
            continue
        try:
            fig = draw(run, ctx)
        except SkipFigure as exc:
            outcomes.append(FigureOutcome(name, None, str(exc)))
            continue
        except Exception as exc:  # noqa: BLE001 - one broken figure must not lose the others
            log.exception("figure %s failed", name)
            outcomes.append(FigureOutcome(name, None, f"failed: {type(exc).__name__}: {exc}"))
            continue
        path = out / f"{name}.png"
        fig.savefig(path, dpi=dpi)
        outcomes.append(FigureOutcome(name, path))
    return outcomes


def plot_run(
    mcap_path: str | Path,
    out_dir: str | Path | None = None,
    variant: str | None = None,
    foot_size: tuple[float, float] | None = None,
    max_rate: float = DEFAULT_MAX_RATE,
) -> tuple[list[FigureOutcome], PlotContext]:
    """Load a run and write its figures (default directory: `figures/` beside the MCAP)."""
    mcap_path = Path(mcap_path)
    run = load_run(mcap_path, max_rate=max_rate)
    ctx = context_for(run, variant=variant, foot_size=foot_size)
    out = Path(out_dir) if out_dir is not None else mcap_path.parent / "figures"
    return make_figures(run, out, ctx), ctx


def main(argv: list[str] | None = None) -> int:
    """CLI entry point (`walkman plot`); returns the exit status (2: no such file)."""
    parser = argparse.ArgumentParser(prog="walkman plot", description=__doc__.splitlines()[0])
    parser.add_argument("mcap", type=Path, help="the run's MCAP file (runs/<name>/run.mcap)")
    parser.add_argument(
        "--out", type=Path, default=None, help="output directory (default: figures/ beside it)"
    )
    parser.add_argument(
        "--variant",
        choices=("lower_body", "full_body"),
        default=None,
        help="robot variant (default: inferred from the joint names)",
    )
    parser.add_argument(
        "--foot-size",
        type=float,
        nargs=2,
        default=None,
        metavar=("LENGTH", "WIDTH"),
        help="sole size [m] (default: the description's)",
    )
    parser.add_argument(
        "--max-rate",
        type=float,
        default=DEFAULT_MAX_RATE,
        help="decimate 1 kHz topics to this rate [Hz]; 0 = every message",
    )
    args = parser.parse_args(argv)
    if not args.mcap.is_file():
        print(f"walkman plot: {args.mcap}: no such file", file=sys.stderr)
        return 2
    foot = tuple(args.foot_size) if args.foot_size else None
    outcomes, ctx = plot_run(args.mcap, args.out, args.variant, foot, args.max_rate)
    for note in ctx.notes:
        print(f"note: {note}")
    for o in outcomes:
        print(f"wrote {o.path}" if o.path else f"skipped {o.name}: {o.reason}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
