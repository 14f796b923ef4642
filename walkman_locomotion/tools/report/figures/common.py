"""What every report figure shares: the Agg figure factory, the skip signal, colours, helpers.

Colours follow the thesis: CoM blue, left foot red, right foot green; desired dashed, measured
solid (Fig. 3-11); in the CoM/ZMP figure measured is blue solid, desired red dash-dot (Fig. 5-12).
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from walkman_locomotion.tools.report.context import PlotContext
from walkman_locomotion.tools.report.kinematics import WorldKinematics, world_kinematics
from walkman_locomotion.tools.report.series import RunSeries
from walkman_msgs_py import topics

COM, LEFT, RIGHT = "tab:blue", "tab:red", "tab:green"
MEASURED, DESIRED, TRUTH = "-", "--", ":"
AXES = ("x", "y", "z")
GRAVITY = 9.81  # [m/s^2]


class SkipFigure(Exception):  # noqa: N818 - a control-flow signal, not an error
    """A figure cannot be drawn from this run; the message says why (e.g. missing topics)."""


def figure(
    rows: int, cols: int = 1, height: float = 2.3, width: float = 9.0, sharex: bool = True
) -> tuple[Figure, np.ndarray]:
    """An Agg figure with a (rows, cols) grid of axes (always 2-D), `height` [in] per row."""
    fig = Figure(figsize=(width, height * rows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, sharex=sharex, squeeze=False)
    return fig, axes


def need(run: RunSeries, *names: str) -> None:
    """Raise SkipFigure naming the topics of `names` the run lacks."""
    missing = [n for n in names if not run.has(n)]
    if missing:
        raise SkipFigure(f"topics {missing} not in the recording")


def ground_truth_kinematics(run: RunSeries, ctx: PlotContext) -> WorldKinematics | None:
    """True CoM and soles in world (ground truth + encoders), or None without model or topics."""
    if ctx.model is None or not run.has(topics.GROUND_TRUTH.name, topics.JOINT_STATES.name):
        return None
    gt = world_kinematics(
        ctx.model, run.series[topics.GROUND_TRUTH.name], run.series[topics.JOINT_STATES.name]
    )
    return gt if len(gt.t) else None
