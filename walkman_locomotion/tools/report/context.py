"""What the figures need besides the recording: the robot variant, its feet, limits and model.

The variant is inferred from the recorded joint names (`walkman_description.joint_names`), the
foot size comes from the scenario when the caller knows it. Everything degrades gracefully: a
missing description leaves the limits and the model out, and the figures say so.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from walkman_locomotion.tools.report.series import RunSeries
from walkman_msgs_py import topics

log = logging.getLogger(__name__)

VARIANTS = ("lower_body", "full_body")


@dataclass
class PlotContext:
    """Robot facts for the figures (built once per run by `context_for`).

    Attributes:
        variant: 'lower_body' / 'full_body', or None if unknown.
        foot_size: sole (length, width) [m], or None for the description's default.
        effort_limit: joint name -> torque limit [N m] (empty if unknown).
        mass: total robot mass [kg], or None.
        model: the Pinocchio free-flyer model, or None (no ground-truth kinematics then).
        notes: remarks the report prints (e.g. why the limits are missing).
    """

    variant: str | None = None
    foot_size: tuple[float, float] | None = None
    effort_limit: dict[str, float] = field(default_factory=dict)
    mass: float | None = None
    model: Any = None
    notes: list[str] = field(default_factory=list)

    def sole_rectangle(self, side: str) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of a sole in its frame [m] (description's definition)."""
        import walkman_description as wd

        if self.foot_size is None:
            return wd.sole_rectangle(side)
        length, width = self.foot_size  # a pair from YAML or the CLI may be a list
        return wd.sole_rectangle(side, (length, width))


def infer_variant(names: tuple[str, ...]) -> str | None:
    """The variant whose joint set equals the recorded joint names, or None."""
    try:
        import walkman_description as wd

        for variant in VARIANTS:
            if set(wd.joint_names(variant)) == set(names):
                return variant
    except Exception as exc:  # noqa: BLE001 - the description is optional for plotting
        log.warning("walkman_description unavailable (%s): no variant inference", exc)
    return None


def context_for(
    run: RunSeries,
    variant: str | None = None,
    foot_size: tuple[float, float] | None = None,
    kinematics: bool = True,
) -> PlotContext:
    """Build the plot context of a run.

    Args:
        run: the decoded run.
        variant: force the variant (default: inferred from /joint_states names).
        foot_size: the run's foot size [m] (default: the description's).
        kinematics: also load the Pinocchio model (for ground-truth CoM and feet).
    """
    ctx = PlotContext(foot_size=tuple(foot_size) if foot_size is not None else None)  # type: ignore[arg-type]
    joints = run.get(topics.JOINT_STATES.name)
    if variant is None and joints is not None:
        variant = infer_variant(joints.names)
    ctx.variant = variant
    if variant is None:
        ctx.notes.append(
            "robot variant unknown (joint names match no description variant): "
            "no torque limits, no ground-truth kinematics"
        )
        return ctx
    try:
        import walkman_description as wd

        limits = wd.joint_limits(variant)
        ctx.effort_limit = {
            n: float(e) for n, e in zip(limits.names, np.asarray(limits.effort), strict=True)
        }
        if kinematics:
            args = (variant,) if ctx.foot_size is None else (variant, ctx.foot_size)
            model = wd.load_pinocchio(*args)
            ctx.model = model
            ctx.mass = float(sum(inertia.mass for inertia in model.inertias))
    except Exception as exc:  # noqa: BLE001 - plotting must survive a broken description
        ctx.notes.append(
            f"walkman_description failed ({type(exc).__name__}: {exc}): limits / kinematics missing"
        )
    return ctx
