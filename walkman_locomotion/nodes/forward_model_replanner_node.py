"""Forward-model replanner node (thesis ch. 4): a thin adapter of ForwardModelReplanner.

Subscribes /estimated_state, /footstep_plan/active and /wbc/reference (the planned CoM); at
`rate` Hz of (sim) time it asks the sagittal and lateral forward models whether the next
touchdown must move (event-triggered, §4.3.3; with `model.differential` the plan's foothold is
corrected by the measured-minus-nominal placement) and, when it moves beyond
`model.adjust_threshold`, publishes a correction of that step on /footstep_corrections (frame
odom: its index in the active plan, the plan's stamp, the moved touch-down), which the footstep
planner merges into the plan it walks (the velocity command or plan kept) and reports on
/footstep_status (ADJUSTED, or REJECTED with why).
Parameters: `rate` and the fields of `ForwardModelConfig` under `model.` (`model.sagittal.dt`, ...).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from walkman_locomotion.exceptions import WalkmanError
from walkman_locomotion.nodes.parameters import ForwardModelReplannerNodeConfig
from walkman_locomotion.nodes.runtime import TickStats, WalkmanNode, run_node
from walkman_locomotion.planning.forward_model.touchdown_correction import (
    ForwardModelReplanner,
)
from walkman_msgs_py import conversions as cv
from walkman_msgs_py import topics
from walkman_msgs_py.params import declare_config
from walkman_msgs_py.qos import make_subscription
from walkman_msgs_py.records import EstimatedStateRecord, FootstepPlanRecord
from walkman_msgs_py.validation import check_finite


class ForwardModelReplannerNode(WalkmanNode):
    """Estimate + active plan in, ForwardModelReplanner.step on a timer, corrections out.

    Attributes:
        replanner: the algorithm (injectable for in-process tests).
        tick_stats: per-tick compute time (TICKSTATS line at shutdown).
        published: how many corrections were published.
    """

    def __init__(self, replanner: ForwardModelReplanner | None = None, **node_kwargs: Any) -> None:
        """Declare the parameters, build (or take) the replanner, wire the topics.

        Args:
            replanner: an already built replanner (tests); default: built from the parameters.
            node_kwargs: passed to rclpy's Node (context, parameter_overrides, ...).
        """
        super().__init__("forward_model_replanner", **node_kwargs)
        config = declare_config(self, ForwardModelReplannerNodeConfig)
        self.replanner = replanner or ForwardModelReplanner(config.model)
        self.tick_stats = TickStats(self.get_name())
        self.published = 0
        self._estimate: EstimatedStateRecord | None = None
        self._plan: FootstepPlanRecord | None = None
        self._t_plan = 0.0
        self._reference: Any = None  # the latest /wbc/reference message, converted on tick
        self._publisher = self.publisher(topics.FOOTSTEP_CORRECTIONS)
        make_subscription(self, topics.ESTIMATED_STATE, self._on_estimate)
        make_subscription(self, topics.ACTIVE_PLAN, self._on_plan)
        make_subscription(self, topics.REFERENCE, self._on_reference)
        self._timer = self.create_timer(1.0 / config.rate, self.tick)

    def _on_estimate(self, msg: object) -> None:
        estimate = cv.estimated_state_from_ros(msg)
        try:
            for name in ("v_base", "omega_base", "p_com"):
                check_finite(name, getattr(estimate, name))
            check_finite("base", estimate.base.position)
        except WalkmanError as error:
            self.get_logger().warning(f"estimate rejected: {error}", throttle_duration_sec=1.0)
            return
        self._estimate = estimate

    def _on_plan(self, msg: object) -> None:
        plan = cv.footstep_plan_from_ros(msg)
        # t = 0 means "started when received": anchor it to the latest estimate's time.
        now = self._estimate.t if self._estimate is not None else self._now()
        self._plan, self._t_plan = plan, plan.t if plan.t > 0.0 else now

    def _on_reference(self, msg: object) -> None:
        self._reference = msg

    def _com_reference(self) -> tuple[np.ndarray, np.ndarray] | None:
        if self._reference is None:
            return None
        ref = cv.reference_from_ros(self._reference)
        return (ref.p_com, ref.v_com) if np.all(np.isfinite(ref.p_com + ref.v_com)) else None

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def tick(self) -> None:
        """Check the events and publish a correction when the forward models ask for it."""
        if self._estimate is None or self._plan is None or not self._plan.steps:
            return
        self.tick_stats.start()
        try:
            com_reference = self._com_reference()
            result = self.replanner.step(
                self._estimate, self._plan, self._t_plan, com_reference=com_reference
            )
        except WalkmanError as error:
            self.get_logger().warning(
                f"forward-model planning failed: {error}", throttle_duration_sec=1.0
            )
            result = None
        if result is not None and result.correction is not None:
            self._publisher.publish(cv.footstep_correction_to_ros(result.correction))
            self.published += 1
            self.get_logger().info(
                f"t={result.t:.3f} ({result.reason}): step {result.step_index} moved to "
                f"({result.p_odom_next[0]:.3f}, {result.p_odom_next[1]:.3f}) from "
                f"({result.p_odom_nominal[0]:.3f}, {result.p_odom_nominal[1]:.3f}); iterations "
                f"{result.sagittal.iterations}/{result.lateral.iterations}, "
                f"{1e3 * result.solve_time:.2f} ms"
            )
        self.tick_stats.stop()


def main(args: list[str] | None = None) -> None:
    """Run the forward-model replanner node."""
    run_node(ForwardModelReplannerNode, args)


if __name__ == "__main__":
    main()
