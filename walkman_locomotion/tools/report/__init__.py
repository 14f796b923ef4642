"""Plots and reports of recorded runs (reads MCAP without rclpy).

`plots.main` is `walkman plot RUN.mcap [--out DIR]`; `report.write_report(run_dir)` writes
`report.md` beside `run.mcap` with the pass/fail table and the figures. The submodules are
imported on first use (so `python -m walkman_locomotion.tools.report.plots` runs cleanly).
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "FigureOutcome": "plots",
    "make_figures": "plots",
    "plot_run": "plots",
    "write_report": "report",
    "RunSeries": "series",
    "Series": "series",
    "load_run": "series",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    """Lazy re-export of the public API."""
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
