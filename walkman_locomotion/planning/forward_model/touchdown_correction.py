"""Chapter 4 on the robot: next-touchdown correction from the sagittal and lateral forward models.

`ForwardModelReplanner.step(estimate, plan, t_plan, t)` maps the estimated state to both planar
models about the stance foot (eq. 4.6), decides by event (§4.3.3) whether to re-plan, runs the
two planners (Algorithm 1 or multiple shooting, `forward_model_search`) and, when the next
touch-down must move by more than a threshold, returns a correction of that step (the step's
index in the active plan and the plan's stamp, the moved touch-down in odom) for the footstep
planner to merge into the plan it walks (/footstep_corrections).

Frames: the planar models live in the stance sole's yaw frame (x forward, y left, z up, origin at
the sole); the plan and the estimate are in `odom`. The desired end-of-next-step rates come from the
plan: the LIP periodic gait with the plan's next step length and width (`lipm_*_rate`).

This module re-exports the public API of the forward-model family.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace

import numpy as np
import pinocchio as pin

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.footsteps.velocity import FootstepConfig
from walkman_locomotion.planning.forward_model.base import (
    GRAVITY,
    PlanarModel,
    hip_to_model,
    lipm_lateral_rate,
    lipm_sagittal_rate,
    touchdown_rate,
)
from walkman_locomotion.planning.forward_model.lateral import LateralModel, LateralModelConfig
from walkman_locomotion.planning.forward_model.sagittal import SagittalModel, SagittalModelConfig
from walkman_locomotion.planning.forward_model.search import (
    LATERAL_SEARCH,
    MULTIPLE_SHOOTING,
    SECANT,
    ForwardModelPlanner,
    LateralSearchConfig,
    MultipleShooting,
    PlanarPlan,
    ReplanTrigger,
    SearchConfig,
    SecantResult,
    secant_search,
)
from walkman_msgs_py.records import (
    LEFT,
    RIGHT,
    EstimatedStateRecord,
    FootstepCorrectionRecord,
    FootstepPlanRecord,
    Pose,
)

LOGGER = logging.getLogger(__name__)


@dataclass(frozen=True)
class ForwardModelConfig:
    """The two-plane replanner: models, searches, the robot's hip geometry, when to publish.

    Attributes:
        differential: correct the plan's own foothold by the difference between Algorithm 1 run
            from the measured state and run from the nominal state the plan expects at the same
            time (the measured state shifted by the planned-minus-measured CoM position and
            velocity): p = p_plan + (p_measured - p_nominal). The planar models do not reproduce
            the gait the MPC + WBC walk (rolled out from lift-off they end each step far from
            the measured state), so the absolute placement asks for 0.1-0.4 m at every
            undisturbed step; the difference keeps only the model's sensitivity to the
            deviation from the plan (none undisturbed, a push moves the foothold). Used when a
            planned CoM is given to `ForwardModelReplanner.step`; False: the absolute placement.
    """

    sagittal: SagittalModelConfig = field(default_factory=SagittalModelConfig)
    lateral: LateralModelConfig = field(default_factory=LateralModelConfig)
    sagittal_search: SearchConfig = field(default_factory=SearchConfig)
    lateral_search: LateralSearchConfig = field(default_factory=LateralSearchConfig)
    hip_drop: float = 0.2179  # [m] base_link origin to the hip pitch joints, along -z of the pelvis
    hip_half_width: float = 0.1810  # [m] base_link origin to each hip pitch joint, along y
    adjust_threshold: float = 0.03  # [m] move the next touchdown only beyond this (xy)
    min_time_to_touchdown: float = 0.05  # [s] no re-planning closer to the planned touchdown
    differential: bool = True  # correct the plan by measured-minus-nominal placements

    def __post_init__(self) -> None:
        """Reject inconsistent values."""
        for name in ("hip_drop", "adjust_threshold", "min_time_to_touchdown"):
            if not getattr(self, name) > 0.0:
                raise ConfigError(
                    f"ForwardModelConfig.{name} must be > 0, got {getattr(self, name)}"
                )
        if self.hip_half_width < 0.0:
            raise ConfigError(f"hip_half_width must be >= 0, got {self.hip_half_width}")


@dataclass(frozen=True)
class UpcomingStep:
    """The step being swung, from the plan's timing and the contact state.

    Attributes:
        index: its index in the plan.
        t_start: start of its transfer (double support) [s]; t_liftoff, t_touchdown [s].
        next_duration: transfer + swing of the step after it [s] (0 when it is the last).
    """

    index: int
    t_start: float
    t_liftoff: float
    t_touchdown: float
    next_duration: float


@dataclass(frozen=True)
class ForwardModelPlacement:
    """The replanner's answer at one event.

    Attributes:
        t: estimate time [s].
        reason: what triggered it ('none', 'expired', 'angle', 'rate', 'step').
        stance_side: LEFT / RIGHT.
        step_index: the moved step's index in the plan.
        p_stance_next: next touchdown relative to the stance sole, its yaw frame, (x, y) [m], (2,).
        p_odom_next: the same in odom [m], (3,) (z of the plan).
        p_odom_nominal: the plan's touchdown [m], (3,).
        sagittal, lateral: the planar plans (predicted end-of-step states, iterations, times).
        solve_time: both planes [s].
        correction: the correction to publish (the moved touch-down, no timing change); None
            within the threshold.
        nominal: the (sagittal, lateral) plans from the nominal state (differential), else None.
    """

    t: float
    reason: str
    stance_side: int
    step_index: int
    p_stance_next: np.ndarray
    p_odom_next: np.ndarray
    p_odom_nominal: np.ndarray
    sagittal: PlanarPlan
    lateral: PlanarPlan
    solve_time: float
    correction: FootstepCorrectionRecord | None
    nominal: tuple[PlanarPlan, PlanarPlan] | None = None


def _rotation(quat: np.ndarray) -> np.ndarray:
    result: np.ndarray = (
        pin.Quaternion(np.asarray(quat, dtype=float)).normalized().toRotationMatrix()
    )
    return result


def _yaw(quat: np.ndarray) -> float:
    R = _rotation(quat)
    return float(np.arctan2(R[1, 0], R[0, 0]))


def _rot_z(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def step_windows(
    plan: FootstepPlanRecord, t_start: float, defaults: FootstepConfig
) -> list[tuple[float, float, float]]:
    """(start, lift-off, touch-down) [s] of each step; zero durations take the footstep defaults."""
    windows, t = [], t_start
    for i, step in enumerate(plan.steps):
        transfer = step.transfer_duration or (
            defaults.first_transfer_duration if i == 0 else defaults.transfer_duration
        )
        swing = step.swing_duration or defaults.swing_duration
        windows.append((t, t + transfer, t + transfer + swing))
        t += transfer + swing
    return windows


def upcoming_step(
    plan: FootstepPlanRecord, t_start: float, t: float, swing_side: int, defaults: FootstepConfig
) -> UpcomingStep | None:
    """The first plan step not yet touched down at t, when it is a step of `swing_side`.

    The forward models predict the current step about the current stance foot up to the moved
    touch-down, so only the step that ends the current stance can be planned: when the first step
    still to touch down is of the other side (the contact estimate lags the plan's touch-down, or
    the plan starts with the stance foot), there is none, never a later step of `swing_side`
    (which lands after the stance foot has moved: planned about the wrong foot, over more than a
    step).

    Args:
        plan: the active plan.
        t_start: its start [s].
        t: now [s].
        swing_side: LEFT / RIGHT, the side in the air.
        defaults: durations where the plan gives 0.

    Returns:
        The step and its windows, or None.
    """
    windows = step_windows(plan, t_start, defaults)
    pending = [i for i, w in enumerate(windows) if w[2] > t]
    if not pending or plan.steps[pending[0]].side != swing_side:
        return None
    i = pending[0]
    nxt = windows[i + 1][2] - windows[i + 1][0] if i + 1 < len(windows) else 0.0
    return UpcomingStep(i, *windows[i], nxt)


def nominal_estimate(
    estimate: EstimatedStateRecord, com_reference: tuple[np.ndarray, np.ndarray]
) -> EstimatedStateRecord:
    """The state the plan expects now: the estimate shifted by planned-minus-measured CoM.

    The base (so both hips) moves by c_ref - c and its velocity by ċ_ref - ċ (odom), the
    orientation, angular velocity and soles are kept.

    Args:
        estimate: the measured state (odom).
        com_reference: the planned CoM (position [m], velocity [m/s]), (3,) each, odom.

    Returns:
        The shifted estimate (its CoM the planned one).
    """
    c_ref, v_ref = (np.asarray(v, dtype=float) for v in com_reference)
    base = Pose(estimate.base.position + (c_ref - estimate.p_com), estimate.base.quat)
    v_base = estimate.v_base + (v_ref - estimate.v_com)
    return replace(estimate, base=base, v_base=v_base, p_com=c_ref, v_com=v_ref)


class ForwardModelReplanner:
    """Sagittal + lateral forward-model planners behind an event trigger, on estimates and plans.

    Attributes:
        config: the replanner parameters.
        sagittal, lateral: the planar planners.
        footstep_defaults: durations used where the plan gives 0.
    """

    config: ForwardModelConfig
    sagittal: ForwardModelPlanner
    lateral: ForwardModelPlanner
    footstep_defaults: FootstepConfig
    _triggers: tuple[ReplanTrigger, ReplanTrigger]
    _last: ForwardModelPlacement | None
    _published: tuple[tuple[int, int], np.ndarray] | None  # ((stance, index), p_odom) last moved to
    _swing_memory: tuple[float, int, float] | None  # (t, step index, θ_sw) for θ̇_sw

    def __init__(
        self,
        config: ForwardModelConfig | None = None,
        sagittal: ForwardModelPlanner | None = None,
        lateral: ForwardModelPlanner | None = None,
        footstep_defaults: FootstepConfig | None = None,
    ) -> None:
        """Build both planners from the config (or take them, e.g. shared between tests).

        Args:
            config: the parameters (default: WALK-MAN, thesis searches).
            sagittal: an already built sagittal planner (its config wins over `config`'s).
            lateral: an already built lateral planner (likewise).
            footstep_defaults: durations for plan steps that give 0 (default: FootstepConfig()).
        """
        cfg = config or ForwardModelConfig()
        sag = sagittal or ForwardModelPlanner(cfg.sagittal_search, SagittalModel(cfg.sagittal))
        lat = lateral or ForwardModelPlanner(cfg.lateral_search, LateralModel(cfg.lateral))
        self.config, self.sagittal, self.lateral = cfg, sag, lat
        self.footstep_defaults = footstep_defaults or FootstepConfig()
        self._triggers = (ReplanTrigger(cfg.sagittal_search), ReplanTrigger(cfg.lateral_search))
        self._last, self._swing_memory, self._published = None, None, None

    def model_states(
        self,
        estimate: EstimatedStateRecord,
        stance_side: int,
        swing_index: int = -1,
        swing_rate: float | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Both planar states from the estimate, eq. (4.6), in the stance sole's yaw frame.

        Args:
            estimate: the state in odom.
            stance_side: LEFT / RIGHT.
            swing_index: the swinging step's index (θ̇_sw by finite difference within one step).
            swing_rate: θ̇_sw [rad/s] to use instead of the finite difference (which then is not
                updated: a nominal state shares the measured one's).

        Returns:
            (x_sagittal (8,), x_lateral (2,), p_odom_sole (3,), yaw of the stance sole [rad]).
        """
        cfg = self.config
        sole: Pose = estimate.soles[stance_side]
        yaw = _yaw(sole.quat)
        Rz = _rot_z(yaw)
        R_base = _rotation(estimate.base.quat)
        sign = 1.0 if stance_side == LEFT else -1.0

        def hip(side_sign: float) -> tuple[np.ndarray, np.ndarray]:
            r = R_base @ np.array([0.0, side_sign * cfg.hip_half_width, -cfg.hip_drop])
            return estimate.base.position + r, estimate.v_base + np.cross(estimate.omega_base, r)

        p_hip, v_hip = hip(sign)
        d, dv = Rz.T @ (p_hip - sole.position), Rz.T @ v_hip
        theta, rate, length = hip_to_model(d[0], d[2], dv[0], dv[2])
        dlength = (d[0] * dv[0] + d[2] * dv[2]) / length
        R_sole_base = Rz.T @ R_base
        psi = float(np.arctan2(R_sole_base[0, 2], R_sole_base[2, 2]))
        dpsi = float((Rz.T @ estimate.omega_base)[1])
        p_sw, _ = hip(-sign)
        d_sw = Rz.T @ (p_sw - estimate.soles[1 - stance_side].position)
        theta_sw = float(np.arctan2(d_sw[0], d_sw[2]))
        rate_sw = 0.0 if swing_rate is None else swing_rate
        memory = self._swing_memory
        if swing_rate is None:
            if memory is not None and memory[1] == swing_index and estimate.t > memory[0]:
                rate_sw = (theta_sw - memory[2]) / (estimate.t - memory[0])
            self._swing_memory = (estimate.t, swing_index, theta_sw)
        x_sag = np.array([theta, length, psi, theta_sw, rate, dlength, dpsi, rate_sw])
        theta_lat, rate_lat, _ = hip_to_model(d[1], d[2], dv[1], dv[2])
        return x_sag, np.array([theta_lat, rate_lat]), np.asarray(sole.position, dtype=float), yaw

    def step(
        self,
        estimate: EstimatedStateRecord,
        plan: FootstepPlanRecord,
        t_plan: float,
        t: float | None = None,
        com_reference: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> ForwardModelPlacement | None:
        """Re-plan the next touchdown if an event says so.

        Args:
            estimate: the latest estimate (odom).
            plan: the active footstep plan (odom).
            t_plan: the plan's start time [s] (plan.t, or its reception time when plan.t == 0).
            t: now [s] (default: the estimate's stamp).
            com_reference: the planned CoM now (position [m], velocity [m/s]), (3,) each, odom;
                with `config.differential`, the plan's foothold is corrected by the measured
                minus the nominal placement, else (or when None) the absolute placement is used.

        Returns:
            The placement when re-planned (its `correction` None within the threshold), else None
            (double support or flight, no step of the swing side left, too close to touch-down,
            no event).
        """
        t = estimate.t if t is None else t
        left, right = estimate.contact
        if left == right or plan.frame_id != "odom":
            return None
        stance = LEFT if left else RIGHT
        step = upcoming_step(plan, t_plan, t, 1 - stance, self.footstep_defaults)
        if step is None or step.t_touchdown - t < self.config.min_time_to_touchdown:
            return None
        x_sag, x_lat, p_sole, yaw = self.model_states(estimate, stance, step.index)
        last = self._last
        if last is not None and (last.step_index, last.stance_side) != (step.index, stance):
            last = None  # a new step: plan it afresh
        reason = (
            "step"
            if last is None
            else (
                self._triggers[0].reason(last.sagittal, t, x_sag[0], x_sag[4])
                or self._triggers[1].reason(last.lateral, t, x_lat[0], x_lat[1])
            )
        )
        if not reason:
            return None
        nominal = None
        if self.config.differential and com_reference is not None:
            x_nom = nominal_estimate(estimate, com_reference)
            x_sag_nom, x_lat_nom, _, _ = self.model_states(x_nom, stance, step.index, x_sag[7])
            nominal = (x_sag_nom, x_lat_nom)
        result = self._plan(
            plan, step, stance, (x_sag, x_lat), nominal, p_sole, yaw, reason, t, last
        )
        self._last = result
        return result

    def _plan(
        self,
        plan: FootstepPlanRecord,
        step: UpcomingStep,
        stance: int,
        measured: tuple[np.ndarray, np.ndarray],
        nominal: tuple[np.ndarray, np.ndarray] | None,
        p_sole: np.ndarray,
        yaw: float,
        reason: str,
        t: float,
        last: ForwardModelPlacement | None,
    ) -> ForwardModelPlacement:
        cfg, start = self.config, time.perf_counter()
        Rz = _rot_z(yaw)
        target = plan.steps[step.index]
        p_nominal = np.asarray(target.pose.position, dtype=float)
        d_nominal = Rz.T @ (p_nominal - p_sole)
        sag, lat = self._solve(plan, step, stance, measured, p_sole, yaw, t, last)
        p_stance = np.array([sag.placement, lat.placement])
        planes_nominal = None
        if nominal is not None:  # p = p_plan + (p_measured - p_nominal), stance-sole frame
            planes_nominal = self._solve(plan, step, stance, nominal, p_sole, yaw, t, last)
            p_from_nominal = np.array([planes_nominal[0].placement, planes_nominal[1].placement])
            p_stance = d_nominal[:2] + (p_stance - p_from_nominal)
        p_odom = p_sole + Rz @ np.array([p_stance[0], p_stance[1], 0.0])
        p_odom[2] = p_nominal[2]
        # Compare with what was last published for this step (until adopted), else with the plan.
        published = self._published
        key = (stance, step.index)
        reference = published[1] if published is not None and published[0] == key else p_nominal
        correction = None
        if np.linalg.norm(p_odom[:2] - reference[:2]) > cfg.adjust_threshold:
            pose = Pose(p_odom, np.asarray(target.pose.quat, dtype=float))  # z and yaw kept
            correction = FootstepCorrectionRecord(
                t, plan.t, step.index, target.side, pose, 0.0, f"forward_model: {reason}"
            )
            self._published = (key, p_odom)
        return ForwardModelPlacement(
            t=t,
            reason=reason,
            stance_side=stance,
            step_index=step.index,
            p_stance_next=p_stance,
            p_odom_next=p_odom,
            p_odom_nominal=p_nominal,
            sagittal=sag,
            lateral=lat,
            solve_time=time.perf_counter() - start,
            correction=correction,
            nominal=planes_nominal,
        )

    def _solve(
        self,
        plan: FootstepPlanRecord,
        step: UpcomingStep,
        stance: int,
        states: tuple[np.ndarray, np.ndarray],
        p_sole: np.ndarray,
        yaw: float,
        t: float,
        last: ForwardModelPlacement | None,
    ) -> tuple[PlanarPlan, PlanarPlan]:
        """Algorithm 1 in both planes from (x_sagittal, x_lateral), the rates from the plan."""
        cfg = self.config
        target = plan.steps[step.index]
        p_nominal = np.asarray(target.pose.position, dtype=float)
        d_nominal = _rot_z(yaw).T @ (p_nominal - p_sole)
        # The step after: its offset from this touchdown (the stance foot stays if none) sets θ̇_des.
        after = (
            np.asarray(plan.steps[step.index + 1].pose.position, dtype=float)
            if step.index + 1 < len(plan.steps)
            else p_sole
        )
        d_after = _rot_z(_yaw(target.pose.quat)).T @ (after - p_nominal)
        t_next = step.next_duration or cfg.sagittal.step_time
        t_remaining = step.t_touchdown - t
        sag_cfg, lat_cfg = cfg.sagittal, cfg.lateral
        rate_sag = lipm_sagittal_rate(d_after[0], t_next, sag_cfg.support_length, sag_cfg.gravity)
        rate_lat = lipm_lateral_rate(d_after[1], t_next, lat_cfg.leg_length, lat_cfg.gravity)
        swing_target = (
            last.sagittal.touchdown_angle
            if last is not None
            else -float(np.arctan2(0.5 * d_nominal[0], cfg.sagittal.support_length))
        )
        sigma = 1.0 if stance == RIGHT else -1.0  # the midline is towards +y of the right hip
        x_sag, x_lat = states
        sag = self.sagittal.plan(x_sag, swing_target, t, t_remaining, t_next, rate_sag)
        lat = self.lateral.plan(x_lat, sigma, t, t_remaining, t_next, rate_lat)
        return sag, lat


__all__ = [
    "GRAVITY",
    "LATERAL_SEARCH",
    "MULTIPLE_SHOOTING",
    "SECANT",
    "ForwardModelConfig",
    "ForwardModelPlacement",
    "ForwardModelPlanner",
    "ForwardModelReplanner",
    "LateralModel",
    "LateralModelConfig",
    "LateralSearchConfig",
    "MultipleShooting",
    "PlanarModel",
    "PlanarPlan",
    "ReplanTrigger",
    "SagittalModel",
    "SagittalModelConfig",
    "SearchConfig",
    "SecantResult",
    "UpcomingStep",
    "hip_to_model",
    "nominal_estimate",
    "lipm_lateral_rate",
    "lipm_sagittal_rate",
    "secant_search",
    "step_windows",
    "touchdown_rate",
    "upcoming_step",
]
