"""Footstep planner node (thesis §3.2.1): a thin adapter of FootstepSequencer.

The split with the MPC planner node: this node decides *what is walked and when* -- it owns the
rolling footstep generation from /cmd_vel (eq. 3.6), the validation of /footsteps plans and the
step timing -- and publishes it as /footstep_plan/active (odom, header.stamp = the plan's start,
explicit transfer and swing durations per step). The MPC planner node (mpc_planner_node.py)
walks that plan: CoM MPC, re-planning and swing trajectories, without generating footsteps.

Subscribes /cmd_vel (NaN / inf rejected, beyond the configured speeds clamped, both logged),
/footsteps (infeasible plans rejected: logged and a REJECTED /footstep_status with the reason),
/estimated_state (time, measured soles). Publishes /footstep_plan/active whenever the plan
changes and /footstep_status: STARTED at lift-off, COMPLETED at touch-down with the commanded and
the measured sole pose. A zero command stops with the feet side by side in double support.
Inputs are handled on the next estimate; with `decision_period` > 0 (the orchestrator sets it in
lockstep runs) only at decision instants of sim time, so that a run is the same whatever the
input's delivery delay: standing, the estimates crossing (n + 1/2) * decision_period; walking,
touch-downs (the step in the air is kept anyway; what is not lifted off changes at the landing).
Parameters: `decision_period` and the fields of `FootstepSequencerConfig` (`footsteps.*`, ...).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from walkman_locomotion.exceptions import WalkmanError
from walkman_locomotion.nodes.parameters import FootstepPlannerNodeConfig
from walkman_locomotion.nodes.runtime import TickStats, WalkmanNode, run_node
from walkman_locomotion.planning.footsteps.contact_schedule import FootPose
from walkman_locomotion.planning.footsteps.sequencer import (
    FootstepSequencer,
    FootstepSequencerConfig,
    SequencerUpdate,
    decision_instant,
)
from walkman_locomotion.planning.plan_messages import soles_from_estimate
from walkman_msgs_py import conversions as cv
from walkman_msgs_py import topics
from walkman_msgs_py.cdr import stamp_ns as cdr_stamp_ns
from walkman_msgs_py.params import declare_config
from walkman_msgs_py.qos import make_subscription
from walkman_msgs_py.records import COMPLETED, REJECTED
from walkman_msgs_py.validation import check_finite
from walkman_msgs_py.wire import EstimatedStateWire

Input = Callable[[float, tuple[FootPose, FootPose]], SequencerUpdate]


class FootstepPlannerNode(WalkmanNode):
    """Commands + estimate in, FootstepSequencer, active plan + footstep statuses out.

    Attributes:
        sequencer: the algorithm (injectable for in-process tests).
        tick_stats: per-estimate compute time (TICKSTATS line at shutdown).
    """

    def __init__(
        self,
        sequencer: FootstepSequencer | None = None,
        subscribe_estimate: bool = True,
        **node_kwargs: Any,
    ) -> None:
        """Declare the parameters, build (or take: tests) the sequencer, wire the topics.

        /estimated_state unless `subscribe_estimate` is False: the caller feeds `on_estimate`.
        """
        super().__init__("footstep_planner", **node_kwargs)
        self.node_config = declare_config(self, FootstepPlannerNodeConfig)
        config = declare_config(self, FootstepSequencerConfig)
        self.sequencer = sequencer or FootstepSequencer(config)
        self.tick_stats = TickStats(self.get_name())
        self._pending: list[Input] = []  # inputs waiting for the next estimate
        self._last_t = -math.inf  # [s] the last estimate's stamp
        self._estimate_wire = EstimatedStateWire()
        self._plan_pub = self.publisher(topics.ACTIVE_PLAN)
        self._status_pub = self.publisher(topics.FOOTSTEP_STATUS)
        make_subscription(self, topics.CMD_VEL, self._on_cmd_vel)
        make_subscription(self, topics.FOOTSTEPS, self._on_footsteps)
        if subscribe_estimate:
            make_subscription(self, topics.ESTIMATED_STATE, self.on_estimate, raw=True)

    def _on_cmd_vel(self, msg: object) -> None:
        command = cv.velocity_command_from_ros(msg)
        self._pending.append(lambda t, soles: self.sequencer.velocity(command, t, soles))

    def _on_footsteps(self, msg: object) -> None:
        plan = cv.footstep_plan_from_ros(msg)
        self._pending.append(lambda t, soles: self.sequencer.footsteps(plan, t, soles))

    def on_estimate(self, data: bytes) -> None:
        """One serialized /estimated_state in."""
        # decoded only when an input or a step event is due (not every 1 kHz estimate)
        t, previous = cdr_stamp_ns(data) * 1e-9, self._last_t
        self._last_t = max(t, previous)
        walking = self.sequencer.walking
        period = self.node_config.decision_period
        inputs_due = bool(self._pending) and (walking or decision_instant(t, previous, period))
        applies_now = inputs_due and not (walking and period > 0.0)  # walking: at the touch-down
        if not applies_now and t < self.sequencer.next_event:  # nothing can happen before it
            return
        estimate = self._estimate_wire.from_cdr(data)
        try:
            for i, sole in enumerate(estimate.soles):
                check_finite(f"estimated_state.soles[{i}]", np.array([*sole.position, *sole.quat]))
        except WalkmanError as error:
            self.get_logger().warning(f"estimate rejected: {error}", throttle_duration_sec=1.0)
            return
        self.tick_stats.start()
        now = (estimate.t, soles_from_estimate(estimate))
        updates = [self.sequencer.update(*now, estimate.contact)]
        landed = any(s.status == COMPLETED for s in updates[0].statuses)
        if inputs_due and (not walking or landed or self.node_config.decision_period <= 0.0):
            pending, self._pending = self._pending, []
            updates += [fn(*now) for fn in pending]
        self._publish(updates)
        self.tick_stats.stop()

    def _publish(self, updates: list[SequencerUpdate]) -> None:
        """Log the notes, publish the last new plan (one per estimate) and every status."""
        log = self.get_logger()
        for note in (n for u in updates for n in u.notes):
            log.warning(note)
        plans = [u.plan for u in updates if u.plan is not None]
        if plans:
            self._plan_pub.publish(cv.footstep_plan_to_ros(plans[-1]))
            log.info(f"active plan: {len(plans[-1].steps)} steps from t={plans[-1].t:.3f} s")
        for s in (s for u in updates for s in u.statuses):
            self._status_pub.publish(cv.footstep_status_to_ros(s))
            if s.status == COMPLETED:
                error = s.measured.position[:2] - s.commanded.position[:2]
                log.info(
                    f"t={s.t:.3f} step {s.step_index} (side {s.side}) landed "
                    f"{1e3 * float((error @ error) ** 0.5):.1f} mm from its command"
                )
            elif s.status == REJECTED:
                log.warning(f"t={s.t:.3f} footstep plan REJECTED at step {s.step_index}")


def main(args: list[str] | None = None) -> None:
    """Run the footstep planner node."""
    run_node(FootstepPlannerNode, args)


if __name__ == "__main__":
    main()
