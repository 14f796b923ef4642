"""Online re-planning of the CoM reference (thesis §3.2.4, eq. 3.10-3.11).

Two strategies feed the MPC its initial state:

- constant rate: every `replan_period`, the measured CoM position is reshaped towards the
  reference before re-planning (eq. 3.10-3.11): C_reshape = C_ref + S(ΔC) |ΔC|, S(x) = tanh(k x),
  ΔC = C_measure - C_ref, per axis. The same S with its own gain reshapes the velocity
  (an extension; gain 0 keeps the desired velocity as the thesis' position-only reshaping).
- event triggering: re-plan from the measured state as soon as the CoM position error leaves a
  deadband (2 cm in x and y for push recovery, §3.3.3); otherwise the horizon recedes every
  `replan_period` from the desired state (the deadband's zero output).

After a re-plan at t the reference on [t, t + T] is the quintic joining the MEASURED state at t to
the MPC's next knot ("connecting the desired state made the ZMP oscillate out of the polygon",
Fig. 3-7); the MPC's cubics follow. Without feedback (event strategy inside the deadband) the join
starts at the desired state and reproduces the MPC cubic exactly.
"""

from __future__ import annotations

import enum
import logging
import math
from dataclasses import dataclass

import numpy as np

from walkman_locomotion.exceptions import ConfigError, InfeasibleQP
from walkman_locomotion.failure_log import FailureLog
from walkman_locomotion.planning.footsteps.contact_schedule import ContactSchedule
from walkman_locomotion.planning.lipm.footstep_mpc import FootstepMpc
from walkman_locomotion.planning.lipm.model import integrate_jerk, knot_index
from walkman_locomotion.planning.lipm.mpc import HeightProfile, LipmMpc, MpcPlan
from walkman_locomotion.planning.polynomials import evaluate, quintic

LOGGER = logging.getLogger(__name__)


class Strategy(enum.StrEnum):
    """Re-planning strategies of §3.2.4."""

    CONSTANT_RATE = "constant_rate"
    EVENT = "event"


@dataclass(frozen=True)
class ReplanningConfig:
    """Re-planning parameters (§3.2.4, §3.3.3)."""

    strategy: str = "event"  # "event" or "constant_rate"
    replan_period: float = 0.1  # [s] one MPC knot
    tanh_gain: float = 60.0  # [1/m] k of eq. 3.11 (0.6 per cm, Fig. 3-6)
    tanh_gain_velocity: float = 0.0  # [s/m] S on the velocity error, 0: use the desired velocity
    threshold_x: float = 0.02  # [m] deadband on the CoM position error (push recovery, §3.3.3)
    threshold_y: float = 0.02  # [m]

    def __post_init__(self) -> None:
        """Reject inconsistent values."""
        if self.strategy not in (s.value for s in Strategy):
            raise ConfigError(
                f"strategy must be one of {[s.value for s in Strategy]}, got {self.strategy!r}"
            )
        if not self.replan_period > 0.0 or min(self.tanh_gain, self.tanh_gain_velocity) < 0.0:
            raise ConfigError(f"replan_period > 0 and gains >= 0 required, got {self}")
        if not (self.threshold_x > 0.0 and self.threshold_y > 0.0):
            raise ConfigError(f"thresholds must be > 0, got {self.threshold_x}, {self.threshold_y}")


def tanh_reshape(error: np.ndarray, k: float) -> np.ndarray:
    """S(ΔC) |ΔC| with S(x) = tanh(k x), element-wise (eq. 3.10-3.11)."""
    result: np.ndarray = np.tanh(k * error) * np.abs(error)
    return result


def deadband_triggered(position_error: np.ndarray, thresholds: tuple[float, float]) -> bool:
    """True when |ΔC_x| or |ΔC_y| exceeds its threshold (the event of §3.2.4)."""
    return bool(np.any(np.abs(position_error) > np.asarray(thresholds)))


@dataclass(frozen=True)
class CoMReference:
    """Horizontal CoM reference at one instant, in the plan's frame.

    Attributes:
        t: [s].
        position, velocity, acceleration: [m], [m/s], [m/s^2], (2,).
        zmp: p = c - K c̈ [m], (2,).
        replanned: whether the MPC ran at this call.
        triggered: whether the event (or the constant-rate feedback) used the measured state.
        status: "solved", or why the previous plan is kept.
        plan: the MPC plan in use.
    """

    t: float
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    zmp: np.ndarray
    replanned: bool
    triggered: bool
    status: str
    plan: MpcPlan


class Replanner:
    """CoM reference generator: calls the MPC when the strategy says so, joins with a quintic.

    Attributes:
        config: re-planning parameters.
        mpc: a LipmMpc (eq. 3.4) or FootstepMpc (eq. 3.7).
    """

    config: ReplanningConfig
    mpc: LipmMpc | FootstepMpc

    def __init__(self, config: ReplanningConfig, mpc: LipmMpc | FootstepMpc) -> None:
        """Start without a plan: the first `step` plans from the measured state."""
        self.config = config
        self.mpc = mpc
        self._plan: MpcPlan | None = None
        self._join: np.ndarray = np.zeros((6, 2))
        self._next_replan = -np.inf
        self._failure_log = FailureLog(LOGGER, "solves")  # <= 1 line a second

    @property
    def plan(self) -> MpcPlan | None:
        """The plan in use."""
        return self._plan

    def reset(self) -> None:
        """Forget the plan; the next `step` re-plans from the measured state."""
        self._plan = None
        self._next_replan = -np.inf

    def desired(self, t: float) -> np.ndarray:
        """Desired state at t, (3, 2): the join quintic on its knot period, then the MPC cubics.

        Past the plan's last knot (the MPC failed for a whole horizon) the reference holds the
        last knot's position at rest: the last jerk extrapolated is a cubic running away, and a
        robot tracking it falls.
        """
        plan = self._plan
        if plan is None:
            raise InfeasibleQP("Replanner has no plan yet: call step() first")
        t0 = float(plan.t[0])
        if t < plan.t[1]:
            return evaluate(self._join, t - t0)
        if t >= plan.t[-1]:
            return np.stack([plan.com_position[-1], np.zeros(2), np.zeros(2)])
        # sample_jerk_trajectory on the one knot it needs (not all knots: one is used)
        k = knot_index(t0, plan.period, len(plan.jerk), t)
        knot = np.array([plan.com_position[k], plan.com_velocity[k], plan.com_acceleration[k]])
        return integrate_jerk(knot, plan.jerk[k], t - (t0 + k * plan.period))

    def step(
        self,
        measured: np.ndarray,
        t: float,
        schedule: ContactSchedule,
        velocity_ref: np.ndarray | None = None,
        height_profile: HeightProfile | None = None,
        **mpc_options: np.ndarray,
    ) -> CoMReference:
        """CoM reference at t, re-planning first if the strategy says so.

        Args:
            measured: measured CoM [[c], [ċ], [c̈]], (3, 2) (pass the desired c̈ if not measured).
            t: [s].
            schedule: the contact schedule to plan on.
            velocity_ref: CoM velocity reference for the MPC's β term [m/s], (2,).
            height_profile: eq. (3.9) profile, None for constant height.
            **mpc_options: passed on to the MPC's step (e.g. FootstepMpc's `nominal`).

        Returns:
            The reference.

        Raises:
            InfeasibleQP: the very first MPC solve failed (later failures keep the previous plan).
        """
        cfg = self.config
        measured = np.asarray(measured, dtype=float)
        if self._plan is None:
            x0, join, triggered = measured, measured, True
        else:
            desired = self.desired(t)
            error = measured - desired
            due = t >= self._next_replan - 1e-9
            if cfg.strategy == Strategy.EVENT:
                triggered = deadband_triggered(error[0], (cfg.threshold_x, cfg.threshold_y))
                x0 = join = measured if triggered else desired
            else:
                triggered = due
                x0 = desired.copy()
                x0[0] += tanh_reshape(error[0], cfg.tanh_gain)
                x0[1] += tanh_reshape(error[1], cfg.tanh_gain_velocity)
                join = measured
            if not (triggered or due):
                return self._reference(t, False, False, "solved")
        try:
            plan = self.mpc.step(
                x0,
                t,
                schedule,
                velocity_ref=velocity_ref,
                height_profile=height_profile,
                **mpc_options,
            )
        except InfeasibleQP as error:
            if self._plan is None:
                raise
            self._failure_log.failed(t, f"MPC failed, keeping the previous plan: {error}")
            return self._reference(t, False, triggered, str(error))
        self._plan = plan
        self._join = quintic(join, plan.knot_state(1), plan.period)
        self._next_replan = t + cfg.replan_period
        return self._reference(t, True, triggered, plan.status)

    def _reference(self, t: float, replanned: bool, triggered: bool, status: str) -> CoMReference:
        plan = self._plan
        assert plan is not None
        x = self.desired(t)
        k = min(max(math.floor((t - float(plan.t[0])) / plan.period), 0), len(plan.t) - 1)
        return CoMReference(
            t, x[0], x[1], x[2], x[0] - plan.zmp_gain[k] * x[2], replanned, triggered, status, plan
        )


__all__ = [
    "CoMReference",
    "Replanner",
    "ReplanningConfig",
    "Strategy",
    "deadband_triggered",
    "tanh_reshape",
]
