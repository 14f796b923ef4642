"""Robot figures: joint torques against limits, WBC solve times, pelvis height, F/T, IMU.

All but the solve times come from what every driver (or ground truth) gives, so a stand run has
them.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from walkman_locomotion.tools.report.context import PlotContext
from walkman_locomotion.tools.report.figures.common import (
    AXES,
    COM,
    DESIRED,
    GRAVITY,
    LEFT,
    MEASURED,
    RIGHT,
    SkipFigure,
    figure,
    ground_truth_kinematics,
    need,
)
from walkman_locomotion.tools.report.series import RunSeries
from walkman_msgs_py import topics
from walkman_msgs_py.records import INPUT_REJECTED, NO_REFERENCE, QP_FAILED

# --- joints and solver ---------------------------------------------------------------------


def joint_torques(run: RunSeries, ctx: PlotContext) -> Figure:
    """Measured joint torques (/joint_states effort) per joint, with the ±torque limits."""
    need(run, topics.JOINT_STATES.name)
    js = run.series[topics.JOINT_STATES.name]
    tau = js["tau"]
    if tau.ndim != 2 or tau.shape[1] != len(js.names) or not np.any(np.isfinite(tau)):
        raise SkipFigure(f"{topics.JOINT_STATES.name} carries no effort")
    n = len(js.names)
    cols = 3 if n <= 12 else 6
    rows = int(np.ceil(n / cols))
    fig, axes = figure(rows, cols, height=1.7, width=3.2 * cols)
    for i, name in enumerate(js.names):
        ax = axes.flat[i]
        ax.plot(js.t, tau[:, i], "-", color="tab:blue", lw=0.8)
        limit = ctx.effort_limit.get(name)
        title = name
        if limit:
            ax.axhline(limit, ls="--", color="tab:red", lw=0.8)
            ax.axhline(-limit, ls="--", color="tab:red", lw=0.8)
            title += f" ({np.nanmax(np.abs(tau[:, i])) / limit:.0%} of ±{limit:g})"
        ax.set_title(title, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel("τ [N m]", fontsize=8)
    suffix = "" if ctx.effort_limit else " (limits unknown)"
    fig.suptitle(f"Measured joint torques, dashed: torque limits{suffix}")
    return fig


def solve_times(run: RunSeries, ctx: PlotContext) -> Figure:
    """WBC timing per tick (/wbc/diagnostics): dynamics, assembly, solve [ms], and a histogram."""
    need(run, topics.DIAGNOSTICS.name)
    d = run.series[topics.DIAGNOSTICS.name]
    fig, axes = figure(2, sharex=False)
    ax = axes[0, 0]
    total = d["dynamics_time"] + d["assembly_time"] + d["solve_time"]
    for key, color in (
        ("dynamics_time", "tab:orange"),
        ("assembly_time", "tab:green"),
        ("solve_time", "tab:blue"),
    ):
        ax.plot(d.t, 1e3 * d[key], lw=0.6, color=color, label=key.replace("_", " "))
    # status NO_REFERENCE (holding the stance) is not a fault; QP_FAILED and INPUT_REJECTED are
    failed = (d["status"] == QP_FAILED) | (d["status"] == INPUT_REJECTED)
    if np.any(failed):
        ax.plot(
            d.t[failed],
            1e3 * total[failed],
            "x",
            color="tab:red",
            ms=4,
            label="QP failed / input rejected",
        )
    ax.set_xlabel("time [s]")
    ax.set_ylabel("[ms]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=4)
    ax = axes[1, 0]
    ax.hist(1e3 * total, bins=60, color="tab:blue", alpha=0.8)
    ax.axvline(1.0, color="tab:red", ls="--", lw=1.0, label="1 ms control period")
    ax.set_xlabel("dynamics + assembly + solve [ms]")
    ax.set_ylabel("ticks")
    ax.legend(fontsize=7)
    ax.set_title(
        f"median {1e3 * np.median(total):.3f} ms, p99 {1e3 * np.percentile(total, 99):.3f} ms, "
        f"max {1e3 * np.max(total):.3f} ms; {int(np.sum(d['status'] == QP_FAILED))} QP failures, "
        f"{int(np.sum(d['status'] == INPUT_REJECTED))} rejected inputs, "
        f"{int(np.sum(d['status'] == NO_REFERENCE))} ticks without reference",
        fontsize=9,
    )
    fig.suptitle("Whole-body controller compute time")
    return fig


# --- what a stand run has: pelvis height, foot forces, IMU ---------------------------------


def pelvis_height(run: RunSeries, ctx: PlotContext) -> Figure:
    """Pelvis height (ground truth, estimate) above, CoM height (estimate, true) below."""
    gt, est = run.get(topics.GROUND_TRUTH.name), run.get(topics.ESTIMATED_STATE.name)
    if gt is None and est is None:
        raise SkipFigure(
            f"neither {topics.GROUND_TRUTH.name} nor {topics.ESTIMATED_STATE.name} recorded"
        )
    kin = ground_truth_kinematics(run, ctx)
    fig, axes = figure(2, height=2.4)
    pelvis, com = axes[0, 0], axes[1, 0]
    if gt is not None:
        pelvis.plot(
            gt.t, gt["p_base"][:, 2], MEASURED, color="k", lw=1.2, label="ground truth (world)"
        )
    if est is not None:
        pelvis.plot(
            est.t, est["p_base"][:, 2], DESIRED, color="tab:gray", lw=1.0, label="estimate (odom)"
        )
        com.plot(est.t, est["p_com"][:, 2], DESIRED, color=COM, lw=1.0, label="estimate (odom)")
    if kin is not None:
        com.plot(kin.t, kin.p_com[:, 2], MEASURED, color=COM, lw=1.0, label="ground truth (world)")
    if not com.lines:
        com.set_visible(False)
    pelvis.set_ylabel("pelvis z [m]")
    com.set_ylabel("CoM z [m]")
    axes[-1, 0].set_xlabel("time [s]")
    for ax in (pelvis, com):
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=7)
    fig.suptitle("Pelvis and CoM height")
    return fig


def foot_forces(run: RunSeries, ctx: PlotContext) -> Figure:
    """Normal force of both foot F/T sensors and their sum, against the robot weight m g."""
    need(run, topics.LEFT_FT.name, topics.RIGHT_FT.name)
    left, right = run.series[topics.LEFT_FT.name], run.series[topics.RIGHT_FT.name]
    fig, axes = figure(1, height=3.4)
    ax = axes[0, 0]
    ax.plot(left.t, left["force"][:, 2], color=LEFT, lw=0.9, label="left F_z")
    ax.plot(right.t, right["force"][:, 2], "--", color=RIGHT, lw=0.9, label="right F_z")
    n = min(len(left), len(right))
    if n and np.allclose(left.t[:n], right.t[:n]):
        ax.plot(
            left.t[:n], left["force"][:n, 2] + right["force"][:n, 2], color="k", lw=1.0, label="sum"
        )
    if ctx.mass:
        ax.axhline(
            ctx.mass * GRAVITY,
            ls="--",
            color="tab:gray",
            lw=1.0,
            label=f"m g = {ctx.mass * GRAVITY:.0f} N",
        )
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force z, sensor frame [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=4)
    fig.suptitle("Foot F/T normal forces (ground on foot)")
    return fig


def imu(run: RunSeries, ctx: PlotContext) -> Figure:
    """IMU: tilt (roll, pitch) from the orientation, and the specific force."""
    need(run, topics.IMU.name)
    s = run.series[topics.IMU.name]
    q = s["quat"] / np.linalg.norm(s["quat"], axis=1, keepdims=True)
    x, y, z, w = q.T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    fig, axes = figure(2)
    axes[0, 0].plot(s.t, np.degrees(roll), lw=0.9, label="roll")
    axes[0, 0].plot(s.t, np.degrees(pitch), lw=0.9, label="pitch")
    axes[0, 0].set_ylabel("[deg]")
    axes[0, 0].legend(fontsize=7)
    for k, name in enumerate(AXES):
        axes[1, 0].plot(s.t, s["accel"][:, k], lw=0.8, label=f"a_{name}")
    axes[1, 0].set_ylabel("specific force [m/s²]")
    axes[1, 0].set_xlabel("time [s]")
    axes[1, 0].legend(fontsize=7, ncol=3)
    for ax in axes[:, 0]:
        ax.grid(alpha=0.3)
    fig.suptitle("Pelvis IMU (imu_link)")
    return fig
