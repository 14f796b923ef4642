"""MPC planner node (thesis §3.2-3.3): a thin adapter of WalkingPatternGenerator.

The footstep planner node decides what is walked and when (/footstep_plan/active); this node walks
it: LIPM MPC (eq. 3.4-3.5; 3.7-3.8 with `walking.optimize_footsteps`), re-planning (§3.2.4,
`walking.replanning.strategy`), swing trajectories, re-anchoring at touch-downs (§3.3.1).

Publishes one /wbc/reference per /estimated_state (with `reference_period`, per period: for its
first estimate), stamped with it (the wbc's `reference_lockstep` waits for it; on a planning
failure the last one again), both read and written as CDR bytes
(`walkman_msgs_py.wire`); at `plot_rate` Hz /mpc/zmp_reference and /mpc/com_path. A plan starting in
the future is handed over at its start, one already started (re-made at a touch-down) `plan_delay`
s after it: the same tick in every run. Parameters: `plot_rate`, `plan_delay`, `walking.*`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from rclpy.node import Node

from walkman_locomotion.exceptions import ConfigError, WalkmanError
from walkman_locomotion.nodes.common import TickStats
from walkman_locomotion.nodes.events_executor import run_node_events
from walkman_locomotion.planning.footsteps.velocity import Footstep
from walkman_locomotion.planning.plan_messages import footstep_from_record, soles_from_estimate
from walkman_locomotion.planning.walking_pattern import WalkingPatternConfig as PatternConfig
from walkman_locomotion.planning.walking_pattern import WalkingPatternGenerator
from walkman_msgs_py import conversions as cv
from walkman_msgs_py import frames, topics
from walkman_msgs_py.cdr import set_stamp, stamp_ns
from walkman_msgs_py.params import declare_config
from walkman_msgs_py.qos import make_publisher, make_subscription
from walkman_msgs_py.time import opens_period, seconds_to_nanoseconds
from walkman_msgs_py.validation import check_finite
from walkman_msgs_py.wire import EstimatedStateWire, ReferenceWire


@dataclass(frozen=True)
class MpcPlannerConfig:
    """MPC planner node parameters: the plot topics' rate and the walking pattern generator."""

    plot_rate: float = 10.0  # [Hz] of sim time, /mpc/zmp_reference and /mpc/com_path
    plan_delay: float = 0.0  # [s] sim time from a started plan's start to its hand-over
    # [s] sim time: the first estimate of each period is answered (0: every estimate); the wbc's
    # `reference_period` must be the same in lockstep
    reference_period: float = 0.0
    walking: PatternConfig = field(default_factory=PatternConfig)

    def __post_init__(self) -> None:
        """Reject a non-positive rate, a delay outside [0, 1] s, a period outside [0, 0.1] s."""
        if not (
            self.plot_rate > 0.0
            and 0.0 <= self.plan_delay <= 1.0
            and 0.0 <= self.reference_period <= 0.1
        ):
            raise ConfigError(
                "plot_rate > 0 Hz, plan_delay in [0, 1] s and reference_period in "
                f"[0, 0.1] s expected: {self}"
            )


class MpcPlannerNode(Node):
    """Estimate + active plan in, WalkingPatternGenerator.step per estimate, wbc reference out.

    Attributes:
        config: the parameters.  generator: the algorithm (injectable for tests).
        tick_stats: per-estimate compute time (TICKSTATS line at shutdown).
    """

    def __init__(
        self,
        generator: WalkingPatternGenerator | None = None,
        subscribe_estimate: bool = True,
        **kwargs: Any,
    ) -> None:
        """Declare the parameters, take `generator` (tests) or build one at the first estimate.

        /estimated_state unless `subscribe_estimate` is False: the caller feeds `on_estimate`.
        """
        super().__init__("mpc_planner", **kwargs)
        self.config = declare_config(self, MpcPlannerConfig)
        self.generator = generator
        self.tick_stats = TickStats(self.get_name())
        self._pending: tuple[list[Footstep], float, float] | None = None  # steps, t0, hand-over
        self._last_stamp: int | None = None  # [ns] of the last estimate
        self._answered_stamp: int | None = None  # [ns] of the last estimate answered
        self._period = seconds_to_nanoseconds(self.config.reference_period)
        self._last_reference: bytes | None = None  # its /wbc/reference, serialized
        self._a_com = np.zeros(3)  # c̈ is not measured: the last desired one closes the state
        self._next_plot = -np.inf
        self._reference_pub = make_publisher(self, topics.REFERENCE)
        self._zmp_pub = make_publisher(self, topics.ZMP_REFERENCE)
        self._path_pub = make_publisher(self, topics.COM_PATH)
        make_subscription(self, topics.ACTIVE_PLAN, self._on_plan)
        if subscribe_estimate:
            make_subscription(self, topics.ESTIMATED_STATE, self.on_estimate, raw=True)
        self._estimate_wire, self._reference_wire = EstimatedStateWire(), ReferenceWire()

    @property
    def _last_t(self) -> float:
        """[s] Stamp of the last estimate (-inf before the first)."""
        return -np.inf if self._last_stamp is None else self._last_stamp * 1e-9

    def _on_plan(self, msg: object) -> None:
        plan = cv.footstep_plan_from_ros(msg)
        if plan.frame_id != frames.ODOM:
            self.get_logger().error(f"active plan in {plan.frame_id!r} dropped: expected odom")
            return
        fc = self.config.walking.footsteps
        # re-made at a touch-down (t0 <= now) or from standing (t0 = decision + start_delay)
        started = plan.t <= self._last_t + self.config.plan_delay
        handover = plan.t + (self.config.plan_delay if started else 0.0)
        self._pending = ([footstep_from_record(s, fc) for s in plan.steps], plan.t, handover)

    def _apply_plan(self) -> None:
        """Hand the pending plan to the generator (called once it has passed the plan's start)."""
        # Earlier, the generator's own re-anchoring at that touch-down would shift the steps twice.
        assert self.generator is not None and self._pending is not None
        (steps, t0, _), self._pending = self._pending, None
        problems = self.generator.set_footstep_plan(steps, t0)
        if problems:  # the footstep planner validated it: the two nodes disagree on the stance
            self.get_logger().error(f"plan of {len(steps)} steps at {t0:.3f} s dropped: {problems}")

    def _answer_again(self, t: float) -> None:
        """Re-send the last reference stamped t (one reference per estimate, even on failure)."""
        if self._last_reference is not None:
            data = bytearray(self._last_reference)
            set_stamp(data, seconds_to_nanoseconds(t))
            self._reference_pub.publish(bytes(data))

    def on_estimate(self, data: bytes) -> None:  # raw: walkman_msgs_py.wire
        """One serialized /estimated_state in, its /wbc/reference out."""
        stamp = stamp_ns(data)  # decoded only if answered (~40 us)
        t = stamp * 1e-9
        if self._last_stamp is not None and stamp <= self._last_stamp:  # a repeated estimate:
            if stamp == self._answered_stamp:  # same answer, the plan not advanced
                self._answer_again(t)
            return
        opens = opens_period(stamp, self._last_stamp, self._period)
        self._last_stamp = stamp
        if not opens:  # `reference_period`: the wbc carries the last reference forward
            return
        self._answered_stamp = stamp
        estimate = self._estimate_wire.from_cdr(data)
        sole_values = [a for s in estimate.soles for a in (s.position, s.quat)]
        try:
            check_finite(
                "estimated_state (c, ċ, soles)",
                np.concatenate([estimate.p_com, estimate.v_com, *sole_values]),
            )
        except WalkmanError as error:
            self.get_logger().warning(f"estimate rejected: {error}", throttle_duration_sec=1.0)
            self._answer_again(estimate.t)
            return
        self.tick_stats.start()
        soles = soles_from_estimate(estimate)
        if self.generator is None:
            self.generator = WalkingPatternGenerator(self.config.walking, estimate.t, *soles)
        try:
            com = np.stack([estimate.p_com, estimate.v_com, self._a_com])
            target = self.generator.step(com, estimate.t, soles, tuple(estimate.contact))
        except WalkmanError as error:  # the wbc keeps tracking the last reference
            self.get_logger().warning(f"t={estimate.t:.3f}: {error}", throttle_duration_sec=1.0)
            self._answer_again(estimate.t)
            self.tick_stats.stop()
            return
        self._a_com = target.com_acceleration
        self._last_reference = self._reference_wire.to_cdr(target.to_record())
        self._reference_pub.publish(self._last_reference)
        if self._pending is not None and estimate.t >= self._pending[2] - 1e-9:
            self._apply_plan()
        self.tick_stats.stop()
        if estimate.t >= self._next_plot:
            self._next_plot = estimate.t + 1.0 / self.config.plot_rate
            self._zmp_pub.publish(cv.point_stamped_to_ros(target.t, target.zmp))
            plan = target.com.plan  # its CoM knots, at the target's CoM height
            knots = np.c_[plan.com_position, np.full(len(plan.t), target.com_position[2])]
            self._path_pub.publish(cv.path_to_ros(target.t, plan.t, knots))


def main(args: list[str] | None = None) -> None:
    """Run the MPC planner node."""
    run_node_events(MpcPlannerNode, args)


if __name__ == "__main__":
    main()
