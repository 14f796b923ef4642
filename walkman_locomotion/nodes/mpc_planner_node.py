"""MPC planner node (thesis §3.2-3.3): a thin adapter of WalkingPatternGenerator.

The footstep planner node decides what is walked and when (/footstep_plan/active); this node walks
it: LIPM MPC (eq. 3.4-3.5; 3.7-3.8 with `walking.optimize_footsteps`), re-planning (§3.2.4),
swing trajectories, re-anchoring at touch-downs (§3.3.1). Publishes one /wbc/reference per
answered /estimated_state (`runtime.lockstep.EstimatePeriods`), stamped with it (on a planning
failure the last one again), both as CDR bytes; at `plot_rate` Hz /mpc/zmp_reference and
/mpc/com_path. A plan starting in the future is handed over at its start, one already started
`plan_delay` s after it was made (its start, or the `decision_period` instant of a correction
merged mid-step): the same tick in every run. Parameters: `MpcPlannerConfig`'s.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from walkman_locomotion.exceptions import WalkmanError
from walkman_locomotion.nodes.parameters import MpcPlannerConfig
from walkman_locomotion.nodes.runtime import TickStats, WalkmanNode, run_node
from walkman_locomotion.nodes.runtime.lockstep import EstimatePeriods, LastAnswer, PlanHandover
from walkman_locomotion.planning.footsteps.velocity import Footstep
from walkman_locomotion.planning.plan_messages import footstep_from_record, soles_from_estimate
from walkman_locomotion.planning.walking_pattern import WalkingPatternGenerator
from walkman_msgs_py import conversions as cv
from walkman_msgs_py import frames, topics
from walkman_msgs_py.cdr import stamp_ns
from walkman_msgs_py.params import declare_config
from walkman_msgs_py.qos import make_subscription
from walkman_msgs_py.time import seconds_to_nanoseconds
from walkman_msgs_py.validation import check_finite
from walkman_msgs_py.wire import EstimatedStateWire, ReferenceWire


class MpcPlannerNode(WalkmanNode):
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
        self._handover = PlanHandover(self.config.plan_delay, self.config.decision_period)
        self._periods = EstimatePeriods(seconds_to_nanoseconds(self.config.reference_period))
        self._last_reference = LastAnswer()  # its /wbc/reference, serialized
        self._a_com = np.zeros(3)  # c̈ is not measured: the last desired one closes the state
        self._next_plot = -np.inf
        self._reference_pub = self.publisher(topics.REFERENCE)
        self._zmp_pub = self.publisher(topics.ZMP_REFERENCE)
        self._path_pub = self.publisher(topics.COM_PATH)
        make_subscription(self, topics.ACTIVE_PLAN, self._on_plan)
        if subscribe_estimate:
            make_subscription(self, topics.ESTIMATED_STATE, self.on_estimate, raw=True)
        self._estimate_wire, self._reference_wire = EstimatedStateWire(), ReferenceWire()

    @property
    def _last_t(self) -> float:
        """[s] Stamp of the last estimate (-inf before the first)."""
        last = self._periods.last_stamp
        return -np.inf if last is None else last * 1e-9

    def _on_plan(self, msg: object) -> None:
        plan = cv.footstep_plan_from_ros(msg)
        if plan.frame_id != frames.ODOM:
            self.get_logger().error(f"active plan in {plan.frame_id!r} dropped: expected odom")
            return
        steps = [footstep_from_record(s, self.config.walking.footsteps) for s in plan.steps]
        self._handover.offer(steps, plan.t, self._last_t)

    def _apply_plan(self, steps: list[Footstep], t0: float) -> None:
        """Hand a plan to the generator (once its hand-over time came: `PlanHandover`)."""
        assert self.generator is not None
        problems = self.generator.set_footstep_plan(steps, t0)
        if problems:  # the footstep planner validated it: the two nodes disagree on the stance
            self.get_logger().error(f"plan of {len(steps)} steps at {t0:.3f} s dropped: {problems}")

    def _answer_again(self, t: float) -> None:
        """Re-send the last reference stamped t (one reference per estimate, even on failure)."""
        if (data := self._last_reference.restamped(t)) is not None:
            self._reference_pub.publish(data)

    def on_estimate(self, data: bytes) -> None:  # raw: walkman_msgs_py.wire
        """One serialized /estimated_state in, its /wbc/reference out."""
        stamp = stamp_ns(data)  # the estimate is decoded only if answered
        action = self._periods.classify(stamp)
        if action == "again":  # a repeated estimate: same answer, the plan not advanced
            self._answer_again(stamp * 1e-9)
        if action != "answer":  # skipped: the wbc carries the last reference forward
            return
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
            target = self.generator.step(com, estimate.t, soles, estimate.contact)
        except WalkmanError as error:  # the wbc keeps tracking the last reference
            self.get_logger().warning(f"t={estimate.t:.3f}: {error}", throttle_duration_sec=1.0)
            self._answer_again(estimate.t)
            self.tick_stats.stop()
            return
        self._a_com = target.com_acceleration
        self._last_reference.data = reference = self._reference_wire.to_cdr(target.to_record())
        self._reference_pub.publish(reference)
        if (handed := self._handover.due(estimate.t)) is not None:
            self._apply_plan(*handed)
        self.tick_stats.stop()
        if estimate.t >= self._next_plot:
            self._next_plot = estimate.t + 1.0 / self.config.plot_rate
            self._zmp_pub.publish(cv.point_stamped_to_ros(target.t, target.zmp))
            plan = target.com.plan  # its CoM knots, at the target's CoM height
            knots = np.c_[plan.com_position, np.full(len(plan.t), target.com_position[2])]
            self._path_pub.publish(cv.path_to_ros(target.t, plan.t, knots))


def main(args: list[str] | None = None) -> None:
    """Run the MPC planner node."""
    run_node(MpcPlannerNode, args)


if __name__ == "__main__":
    main()
