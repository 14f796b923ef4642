"""Footstep planner node (thesis §3.2.1): a thin adapter of FootstepSequencer.

This node decides *what is walked and when* -- the rolling footsteps of /cmd_vel (eq. 3.6), the
validation of /footsteps plans, the merge of /footstep_corrections and the step timing -- and
publishes it as /footstep_plan/active (odom, header.stamp = the plan's start, explicit durations
per step), which the MPC planner node (mpc_planner_node.py) walks without generating footsteps.

Subscribes /cmd_vel (NaN / inf rejected, beyond the configured speeds clamped, both logged),
/footsteps (infeasible plans rejected with the reason), /footstep_corrections (a step not landed
moved within reach, the plan kept), /estimated_state (time, measured soles). Publishes the plan
whenever it changes and /footstep_status: STARTED, COMPLETED (commanded and measured sole),
REJECTED, ADJUSTED. Inputs are handled on the next estimate, corrections after the others; with
`decision_period` > 0 (the orchestrator sets it in lockstep runs) only at decision instants of
sim time, so that a run is the same whatever the input's delivery delay: standing, the estimates
crossing (n + 1/2) * decision_period; walking, touch-downs (what is not lifted off changes then)
and, for corrections (of the step in the air too), the instants half a period or more after the
plan's start (`planning.footsteps.decisions`, by which the MPC planner hands the plan over).
Parameters: `decision_period` and the fields of `FootstepSequencerConfig` (`footsteps.*`, ...).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np

from walkman_locomotion.nodes.parameters import FootstepPlannerNodeConfig
from walkman_locomotion.nodes.runtime import TickStats, WalkmanNode, run_node
from walkman_locomotion.planning.footsteps.contact_schedule import FootPose
from walkman_locomotion.planning.footsteps.decisions import CORRECTION, inputs_due
from walkman_locomotion.planning.footsteps.sequencer import (
    FootstepSequencer,
    FootstepSequencerConfig,
    SequencerUpdate,
)
from walkman_locomotion.planning.plan_messages import soles_from_estimate
from walkman_msgs_py import conversions as cv
from walkman_msgs_py import topics
from walkman_msgs_py.cdr import stamp_ns as cdr_stamp_ns
from walkman_msgs_py.params import declare_config
from walkman_msgs_py.qos import make_subscription
from walkman_msgs_py.records import ADJUSTED, COMPLETED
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
        self._pending: list[tuple[int, Input]] = []  # (kind, input) for the next estimate
        self._last_t = -math.inf  # [s] the last estimate's stamp
        self._estimate_wire = EstimatedStateWire()
        self._plan_pub = self.publisher(topics.ACTIVE_PLAN)
        self._status_pub = self.publisher(topics.FOOTSTEP_STATUS)
        self._queue(topics.CMD_VEL, "velocity", cv.velocity_command_from_ros)
        self._queue(topics.FOOTSTEPS, "footsteps", cv.footstep_plan_from_ros)
        self._queue(topics.FOOTSTEP_CORRECTIONS, "correction", cv.footstep_correction_from_ros)
        if subscribe_estimate:
            make_subscription(self, topics.ESTIMATED_STATE, self.on_estimate, raw=True)

    def _queue(self, topic: topics.Topic, method: str, convert: Any) -> None:
        """Subscribe `topic`: a message's record goes to sequencer.`method` at the next estimate."""
        later = CORRECTION if method == "correction" else 0  # applied after the other inputs

        def queue(msg: object) -> None:
            self._pending.append((later, partial(getattr(self.sequencer, method), convert(msg))))

        make_subscription(self, topic, queue)

    def on_estimate(self, data: bytes) -> None:
        """One serialized /estimated_state in."""
        # decoded only when an input or a step event is due (not every 1 kHz estimate)
        t, previous = cdr_stamp_ns(data) * 1e-9, self._last_t
        self._last_t = max(t, previous)
        seq, kinds = self.sequencer, {c for c, _ in self._pending}
        due = inputs_due(kinds, seq.walking, seq.t0, t, previous, self.node_config.decision_period)
        if not any(due) and t < seq.next_event:  # nothing can happen before it
            return
        estimate = self._estimate_wire.from_cdr(data)
        soles = np.array([[*sole.position, *sole.quat] for sole in estimate.soles])
        if not np.isfinite(soles).all():  # checked at the boundary
            self.get_logger().warning(
                f"estimate rejected: non-finite soles {soles.tolist()}", throttle_duration_sec=1.0
            )
            return
        self.tick_stats.start()
        now = (estimate.t, soles_from_estimate(estimate))
        updates = [seq.update(*now, estimate.contact)]
        if any(s.status == COMPLETED for s in updates[0].statuses):
            due = (True, True)  # at a touch-down: every input
        taken = sorted(((c, fn) for c, fn in self._pending if due[c]), key=lambda i: i[0])
        self._pending = [(c, fn) for c, fn in self._pending if not due[c]]
        updates += [fn(*now) for _, fn in taken]  # corrections last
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
            elif s.status == ADJUSTED:  # rejections are in the notes
                log.info(f"t={s.t:.3f} step {s.step_index} ADJUSTED: {s.reason}")


def main(args: list[str] | None = None) -> None:
    """Run the footstep planner node."""
    run_node(FootstepPlannerNode, args)


if __name__ == "__main__":
    main()
