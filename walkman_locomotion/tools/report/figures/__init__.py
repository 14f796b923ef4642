"""The report's figures, after the thesis' plots (Figs. 3-9, 3-11, 3-13 and 5-12).

Every figure function takes the decoded run and the plot context and returns a matplotlib
`Figure`, or raises `SkipFigure` saying which topics it lacks. Figures are built with the
object-oriented API on an Agg canvas (no pyplot state, no display needed).
"""

from __future__ import annotations

from collections.abc import Callable

from matplotlib.figure import Figure

from walkman_locomotion.tools.report.context import PlotContext
from walkman_locomotion.tools.report.figures.common import SkipFigure
from walkman_locomotion.tools.report.figures.locomotion import (
    com_zmp,
    footholds,
    lateral,
    support_polygon,
    tracking,
)
from walkman_locomotion.tools.report.figures.robot import (
    foot_forces,
    imu,
    joint_torques,
    pelvis_height,
    solve_times,
)
from walkman_locomotion.tools.report.series import RunSeries

FIGURES: dict[str, Callable[[RunSeries, PlotContext], Figure]] = {
    "tracking": tracking,
    "lateral": lateral,
    "com_zmp": com_zmp,
    "support_polygon": support_polygon,
    "joint_torques": joint_torques,
    "solve_times": solve_times,
    "pelvis_height": pelvis_height,
    "foot_forces": foot_forces,
    "imu": imu,
}
"""Figure name (the PNG's stem) -> function, in report order."""

__all__ = ["FIGURES", "SkipFigure", "footholds"]
