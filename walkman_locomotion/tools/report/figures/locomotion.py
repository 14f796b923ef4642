"""Locomotion figures: CoM and feet (Figs. 3-9/3-11/3-13), CoM/ZMP (5-12), support polygon.

They need the planner reference, the estimate or the WBC diagnostics, so a stand run with the
standing controller skips them.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from walkman_locomotion.tools.report.context import PlotContext
from walkman_locomotion.tools.report.figures.common import (
    AXES,
    COM,
    DESIRED,
    LEFT,
    MEASURED,
    RIGHT,
    TRUTH,
    SkipFigure,
    figure,
    ground_truth_kinematics,
    need,
)
from walkman_locomotion.tools.report.series import RunSeries
from walkman_msgs_py import topics
from walkman_msgs_py.frames import quat_xyzw_to_matrix

# --- Fig. 3-9 / 3-11 / 3-13: CoM and feet, desired vs measured, x y z -----------------------


def tracking(run: RunSeries, ctx: PlotContext) -> Figure:
    """CoM, left and right sole positions over time in x, y, z: desired dashed, measured solid.

    Desired from /wbc/reference, measured from /estimated_state (both odom); with ground truth,
    the true positions in world (dotted) from the pelvis pose and the encoders.
    """
    ref, est = run.get(topics.REFERENCE.name), run.get(topics.ESTIMATED_STATE.name)
    gt = ground_truth_kinematics(run, ctx)
    if ref is None and est is None:
        raise SkipFigure(
            f"neither {topics.REFERENCE.name} nor {topics.ESTIMATED_STATE.name} recorded"
        )
    fig, axes = figure(3)
    curves = (
        ("p_com", "p_com", COM, "CoM"),
        ("p_left", "p_left", LEFT, "left foot"),
        ("p_right", "p_right", RIGHT, "right foot"),
    )
    for k, ax in enumerate(axes[:, 0]):
        for ref_key, est_key, color, label in curves:
            if ref is not None:
                ax.plot(
                    ref.t,
                    ref[ref_key][:, k],
                    DESIRED,
                    color=color,
                    lw=1.2,
                    label=f"{label} desired",
                )
            if est is not None:
                ax.plot(
                    est.t,
                    est[est_key][:, k],
                    MEASURED,
                    color=color,
                    lw=1.0,
                    label=f"{label} measured",
                )
            if gt is not None:
                ax.plot(
                    gt.t,
                    getattr(gt, est_key)[:, k],
                    TRUTH,
                    color=color,
                    lw=1.0,
                    label=f"{label} ground truth (world)",
                )
        ax.set_ylabel(f"{AXES[k]} [m]")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    axes[0, 0].legend(loc="upper left", fontsize=7, ncol=3)
    fig.suptitle("CoM and foot trajectories (cf. thesis Fig. 3-11): solid measured, dashed desired")
    return fig


def lateral(run: RunSeries, ctx: PlotContext) -> Figure:
    """Lateral (y) CoM and feet, desired vs measured (cf. Fig. 3-13, push recovery)."""
    ref, est = run.get(topics.REFERENCE.name), run.get(topics.ESTIMATED_STATE.name)
    if ref is None or est is None:
        raise SkipFigure(f"needs both {topics.REFERENCE.name} and {topics.ESTIMATED_STATE.name}")
    fig, axes = figure(1, height=3.2)
    ax = axes[0, 0]
    for key, color, label in (
        ("p_com", COM, "CoM"),
        ("p_left", LEFT, "left foot"),
        ("p_right", RIGHT, "right foot"),
    ):
        ax.plot(ref.t, ref[key][:, 1], DESIRED, color=color, lw=1.2, label=f"{label} desired")
        ax.plot(est.t, est[key][:, 1], MEASURED, color=color, lw=1.0, label=f"{label} measured")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3)
    fig.suptitle("Lateral CoM and foot trajectories (cf. thesis Fig. 3-13)")
    return fig


# --- Fig. 5-12: CoM and ZMP, measured vs desired -------------------------------------------


def com_zmp(run: RunSeries, ctx: PlotContext) -> Figure:
    """CoM and ZMP along x and y, CoM height (cf. Fig. 5-12): measured blue, desired red dash-dot.

    From /wbc/diagnostics (com_position/com_desired, zmp_measured/zmp_desired).
    """
    need(run, topics.DIAGNOSTICS.name)
    d = run.series[topics.DIAGNOSTICS.name]
    fig, axes = figure(3)
    panels = ((0, "x"), (1, "y"))
    for row, (k, name) in enumerate(panels):
        ax = axes[row, 0]
        ax.plot(d.t, d["com_position"][:, k], "-", color="tab:blue", lw=1.2, label="CoM measured")
        ax.plot(d.t, d["com_desired"][:, k], "-.", color="tab:red", lw=1.2, label="CoM desired")
        ax.plot(
            d.t,
            d["zmp_measured"][:, k],
            "-",
            color="tab:blue",
            lw=0.7,
            alpha=0.5,
            label="ZMP measured",
        )
        ax.plot(
            d.t,
            d["zmp_desired"][:, k],
            "-.",
            color="tab:red",
            lw=0.7,
            alpha=0.6,
            label="ZMP desired",
        )
        ax.set_ylabel(f"{name} [m]")
        ax.set_title(f"({'ab'[row]}) CoM and ZMP along {name.upper()}", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=4)
    ax = axes[2, 0]
    ax.plot(d.t, d["com_position"][:, 2], "-", color="tab:blue", lw=1.2, label="CoM measured")
    ax.plot(d.t, d["com_desired"][:, 2], "-.", color="tab:red", lw=1.2, label="CoM desired")
    ax.set_ylabel("z [m]")
    ax.set_title("(c) CoM height", fontsize=9)
    ax.set_xlabel("time [s]")
    ax.grid(alpha=0.3)
    fig.suptitle("CoM and ZMP trajectories (cf. thesis Fig. 5-12)")
    return fig


# --- ZMP / CoP against the support polygon -------------------------------------------------


def footholds(
    t: np.ndarray,
    position: np.ndarray,
    quat: np.ndarray,
    contact: np.ndarray,
    min_move: float = 0.01,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Distinct contact poses of one sole: the pose in the middle of each contact interval.

    Args:
        t: (N,) stamps [s].
        position: (N, 3) sole positions [m].
        quat: (N, 4) sole orientations, xyzw.
        contact: (N,) contact flags (0/1).
        min_move: a foothold closer than this to the previous one is the same [m].

    Returns:
        [(position (3,), quat (4,))] in time order.
    """
    held = np.asarray(contact) > 0.5
    edges = np.flatnonzero(np.diff(np.concatenate([[0], held.astype(int), [0]])))
    out: list[tuple[np.ndarray, np.ndarray]] = []
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        mid = (start + stop - 1) // 2
        p = position[mid]
        if out and np.linalg.norm(p[:2] - out[-1][0][:2]) < min_move:
            continue
        out.append((p, quat[mid]))
    return out


def _rectangle(p: np.ndarray, q: np.ndarray, rect: tuple[float, float, float, float]) -> np.ndarray:
    x0, x1, y0, y1 = rect
    corners = np.array([[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0]])
    xy: np.ndarray = (corners @ quat_xyzw_to_matrix(q).T + p)[:, :2]
    return xy


def support_polygon(run: RunSeries, ctx: PlotContext) -> Figure:
    """Top view: measured and desired ZMP, per-foot CoP (measured, the QP's), sole rectangles.

    ZMP/CoP from /wbc/diagnostics; footholds from the sole poses of /estimated_state (measured),
    else /wbc/reference (desired), with `walkman_description.sole_rectangle`.
    """
    need(run, topics.DIAGNOSTICS.name)
    d = run.series[topics.DIAGNOSTICS.name]
    poses = run.get(topics.ESTIMATED_STATE.name) or run.get(topics.REFERENCE.name)
    if poses is None:
        raise SkipFigure(
            f"no sole poses: neither {topics.ESTIMATED_STATE.name} nor "
            f"{topics.REFERENCE.name} recorded"
        )
    fig, axes = figure(1, height=6.0, sharex=False)
    ax = axes[0, 0]
    for side, color in (("left", LEFT), ("right", RIGHT)):
        rect = ctx.sole_rectangle(side)
        for p, q in footholds(
            poses.t, poses[f"p_{side}"], poses[f"q_{side}"], poses[f"contact_{side}"]
        ):
            ax.add_patch(
                Polygon(
                    _rectangle(p, q, rect),
                    closed=True,
                    fill=True,
                    alpha=0.12,
                    facecolor=color,
                    edgecolor=color,
                    lw=1.0,
                )
            )
        in_contact = d[f"contact_{side}"] > 0.5
        cop = d[f"cop_{side}"][in_contact]
        ax.plot(cop[:, 0], cop[:, 1], ".", ms=1.5, color=color, alpha=0.5, label=f"CoP {side}")
        if f"cop_{side}_desired" in d.columns:  # the QP's
            cop = d[f"cop_{side}_desired"][in_contact]
            ax.plot(
                cop[:, 0],
                cop[:, 1],
                "x",
                ms=2.0,
                mew=0.5,
                color=color,
                alpha=0.35,
                label=f"CoP {side} desired",
            )
    ax.plot(
        d["zmp_desired"][:, 0],
        d["zmp_desired"][:, 1],
        DESIRED,
        color="k",
        lw=1.2,
        label="ZMP desired",
    )
    ax.plot(
        d["zmp_measured"][:, 0],
        d["zmp_measured"][:, 1],
        MEASURED,
        color="tab:purple",
        lw=0.8,
        label="ZMP measured",
    )
    ax.plot(
        d["com_position"][:, 0], d["com_position"][:, 1], MEASURED, color=COM, lw=1.0, label="CoM"
    )
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("x (odom) [m]")
    ax.set_ylabel("y (odom) [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.suptitle("ZMP and CoP against the support polygon (sole rectangles at each foothold)")
    return fig
