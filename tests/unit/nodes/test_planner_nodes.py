"""The footstep planner and MPC planner nodes over real DDS, in-process, with injected algorithms.

A driver node plays the whole-body controller: it publishes /estimated_state (a robot that tracks
the reference perfectly: soles and CoM where /wbc/reference puts them) and the user's /cmd_vel
and /footsteps, and listens to what the planners publish.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from walkman_locomotion.nodes.footstep_planner_node import FootstepPlannerNode
from walkman_locomotion.nodes.mpc_planner_node import MpcPlannerNode
from walkman_locomotion.planning.footsteps.contact_schedule import FootPose
from walkman_locomotion.planning.footsteps.sequencer import (
    FootstepSequencer,
    FootstepSequencerConfig,
)
from walkman_locomotion.planning.footsteps.velocity import Footstep, FootstepConfig
from walkman_locomotion.planning.plan_messages import plan_record
from walkman_locomotion.planning.walking_pattern import (
    WalkingPatternConfig,
    WalkingPatternGenerator,
)
from walkman_msgs_py import conversions as cv
from walkman_msgs_py import topics
from walkman_msgs_py.qos import make_publisher, make_subscription
from walkman_msgs_py.records import (
    ADJUSTED,
    COMPLETED,
    LEFT,
    REJECTED,
    RIGHT,
    STARTED,
    EstimatedStateRecord,
    FootstepCorrectionRecord,
    FootstepPlanRecord,
    FootstepRecord,
    LocomotionReferenceRecord,
    Pose,
    VelocityCommandRecord,
)

pytestmark = pytest.mark.integration

FC = FootstepConfig(half_foot_distance=0.181)
_NODES: list[Node] = []


def keep(node: Node) -> Node:
    """Register a node for destruction at the end of the test."""
    _NODES.append(node)
    return node


L = FC.half_foot_distance
COM_Z = 0.92


@pytest.fixture()
def context(context: rclpy.Context) -> Iterator[rclpy.Context]:
    """conftest's context; the nodes `keep` made are destroyed before it shuts down."""
    yield context
    for node in list(_NODES):  # also when the test failed: no node outlives its test
        node.destroy_node()
    _NODES.clear()


class Driver:
    """The rest of the graph: publishes estimates and commands, records what the planners say."""

    def __init__(self, context: rclpy.Context, *nodes: Node) -> None:
        self.node = keep(Node("driver", context=context))
        self.pub = {
            t.name: make_publisher(self.node, t)
            for t in (
                topics.ESTIMATED_STATE,
                topics.CMD_VEL,
                topics.FOOTSTEPS,
                topics.ACTIVE_PLAN,
                topics.FOOTSTEP_CORRECTIONS,
            )
        }
        self.plans: list[FootstepPlanRecord] = []
        self.statuses: list = []
        self.references: list[LocomotionReferenceRecord] = []
        self.paths: list = []
        self.zmps: list = []
        make_subscription(
            self.node, topics.ACTIVE_PLAN, lambda m: self.plans.append(cv.footstep_plan_from_ros(m))
        )
        make_subscription(
            self.node,
            topics.FOOTSTEP_STATUS,
            lambda m: self.statuses.append(cv.footstep_status_from_ros(m)),
        )
        make_subscription(
            self.node, topics.REFERENCE, lambda m: self.references.append(cv.reference_from_ros(m))
        )
        make_subscription(self.node, topics.COM_PATH, self.paths.append)
        make_subscription(self.node, topics.ZMP_REFERENCE, self.zmps.append)
        self.executor = SingleThreadedExecutor(context=context)
        for n in (self.node, *nodes):
            self.executor.add_node(n)
        self.soles = [Pose(np.array([0.0, L, 0.0])), Pose(np.array([0.0, -L, 0.0]))]
        self.com = np.array([0.0, 0.0, COM_Z])
        self.t = 0.0  # [s] stamp of the latest estimate sent by `tick`

    def spin_until(
        self, condition: Callable[[], bool], timeout: float = 10.0, what: str = ""
    ) -> None:
        deadline = time.monotonic() + timeout
        while not condition():
            assert time.monotonic() < deadline, f"timed out waiting for {what}"
            self.executor.spin_once(timeout_sec=0.01)

    def matched(self, *subscribed: str) -> None:
        self.spin_until(
            lambda: all(self.pub[n].get_subscription_count() >= 1 for n in subscribed),
            what=f"subscribers of {subscribed}",
        )

    def estimate(self, t: float) -> None:
        rec = EstimatedStateRecord(
            t,
            Pose(np.r_[self.com[:2], 1.08]),
            np.zeros(3),
            np.zeros(3),
            self.com.copy(),
            np.zeros(3),
            (self.soles[0], self.soles[1]),
            (True, True),
        )
        self.pub[topics.ESTIMATED_STATE.name].publish(cv.estimated_state_to_ros(rec))

    def tick(self, n: int = 1) -> None:
        """`n` control ticks: the next estimate (1 ms later), then a few spins to deliver it."""
        for _ in range(n):
            self.t = round(self.t + 0.001, 9)
            self.estimate(self.t)
            for _ in range(3):
                self.executor.spin_once(timeout_sec=0.001)

    def track(self, reference: LocomotionReferenceRecord) -> None:
        """A perfect robot: the soles and the CoM go where the reference says."""
        self.soles = [Pose(f.pose.position.copy(), f.pose.quat.copy()) for f in reference.feet]
        self.com = reference.p_com.copy()

    def close(self) -> None:
        self.executor.shutdown()


def test_footstep_planner_plans_times_and_rejects(context: rclpy.Context) -> None:
    sequencer = FootstepSequencer(FootstepSequencerConfig(footsteps=FC))
    planner = keep(FootstepPlannerNode(sequencer, context=context))
    d = Driver(context, planner)
    d.matched(topics.ESTIMATED_STATE.name, topics.CMD_VEL.name, topics.FOOTSTEPS.name)
    tick = d.tick

    tick(100)  # standing: the estimates are not even decoded
    assert not planner.tick_stats._samples
    vx = VelocityCommandRecord(0.3, 0.0, 0.0)
    d.pub[topics.CMD_VEL.name].publish(cv.velocity_command_to_ros(vx))
    while not d.plans:  # a command is handled with the next estimate
        tick()
    plan = d.plans[-1]
    delay = sequencer.config.start_delay  # after the estimate that carried the command
    assert plan.frame_id == "odom" and d.t - 0.01 + delay <= plan.t <= d.t + delay + 1e-9
    assert len(plan.steps) == FC.n_steps and plan.steps[0].side == RIGHT
    assert all(s.swing_duration > 0 and s.transfer_duration > 0 for s in plan.steps)

    nan = VelocityCommandRecord(math.nan, 0.0, 0.0)
    d.pub[topics.CMD_VEL.name].publish(cv.velocity_command_to_ros(nan))
    far = FootstepPlanRecord(0.0, "odom", (FootstepRecord(RIGHT, Pose(np.array([1.5, -L, 0.0]))),))
    d.pub[topics.FOOTSTEPS.name].publish(cv.footstep_plan_to_ros(far))
    while not any(s.status == REJECTED for s in d.statuses):
        tick()
    rejected = [s for s in d.statuses if s.status == REJECTED][0]
    assert "out of reach" in rejected.reason

    step = plan.steps[0]
    lift_off = plan.t + step.transfer_duration
    touch_down = lift_off + step.swing_duration
    landed = Pose(step.pose.position + np.array([0.004, 0.0, 0.0]), step.pose.quat)
    while d.t < touch_down - 0.001 - 1e-9:
        tick()
    d.soles[RIGHT] = landed  # in the estimate of the touch-down tick
    while len(d.plans) < 2:
        tick()
    started = [s for s in d.statuses if s.status == STARTED]
    done = [s for s in d.statuses if s.status == COMPLETED]
    assert started[0].t == pytest.approx(lift_off) and done[0].t == pytest.approx(touch_down)
    np.testing.assert_allclose(done[0].measured.position, landed.position)
    np.testing.assert_allclose(done[0].commanded.position, step.pose.position)
    assert sequencer.command == vx  # the NaN was rejected
    assert d.plans[1].t == pytest.approx(touch_down)  # the plan rolls on from the landing
    assert d.plans[1].steps[0].side == LEFT
    stride = landed.position[0] + 0.3 * FC.step_duration
    assert d.plans[1].steps[0].pose.position[0] == pytest.approx(stride)
    d.close()


def _land_on_schedule(d: Driver) -> None:
    """Put a sole on its foothold in the estimate of its touch-down tick (the latest plan's)."""
    plan, t = d.plans[-1], d.plans[-1].t
    for step in plan.steps:
        t += step.transfer_duration + step.swing_duration
        if d.t + 1e-9 < t <= d.t + 0.001 + 1e-9:
            d.soles[step.side] = Pose(step.pose.position.copy(), step.pose.quat.copy())


def _correction(d: Driver, plan: FootstepPlanRecord, index: int, position: np.ndarray) -> None:
    fix = FootstepCorrectionRecord(
        d.t, plan.t, index, plan.steps[index].side, Pose(position.copy()), 0.0, "test"
    )
    d.pub[topics.FOOTSTEP_CORRECTIONS.name].publish(cv.footstep_correction_to_ros(fix))


def test_footstep_planner_merges_a_correction_and_keeps_walking(context: rclpy.Context) -> None:
    """On /cmd_vel, lockstep rules (decision_period): corrections received mid-step, of the step
    in the air and of the next one, are merged at the next decision instant into the plan from
    the last touch-down, reported ADJUSTED and walked (the rolled plan keeps the next one's),
    and the walk goes on; one of the step in the air within the lock time is REJECTED."""
    sequencer = FootstepSequencer(FootstepSequencerConfig(footsteps=FC))
    overrides = [Parameter("decision_period", value=0.1)]
    planner = keep(FootstepPlannerNode(sequencer, context=context, parameter_overrides=overrides))
    d = Driver(context, planner)
    d.matched(topics.ESTIMATED_STATE.name, topics.CMD_VEL.name, topics.FOOTSTEP_CORRECTIONS.name)
    vx = VelocityCommandRecord(0.3)
    d.tick(10)
    d.pub[topics.CMD_VEL.name].publish(cv.velocity_command_to_ros(vx))
    while len(d.plans) < 2:  # P0 from standing, P1 rolled at its first touch-down
        if d.plans:
            _land_on_schedule(d)
        d.tick()
    p1 = d.plans[1]
    lift_off = p1.t + p1.steps[0].transfer_duration
    touch_down = lift_off + p1.steps[0].swing_duration
    while d.t < lift_off + 0.1:
        d.tick()
    asked = [p1.steps[i].pose.position + np.array([0.03, 0.0, 0.0]) for i in (0, 1)]
    for index in (0, 1):
        _correction(d, p1, index, asked[index])
    decided = round(lift_off + 0.2, 9)  # the next decision instant: (n + 1/2) x 0.1 s
    while d.t < touch_down - 0.14:  # the step in the air lands within the lock time
        _land_on_schedule(d)
        d.tick()
    _correction(d, p1, 0, asked[0] + np.array([0.02, 0.0, 0.0]))
    while d.t < touch_down + 0.005:
        _land_on_schedule(d)
        d.tick()
    adjusted = [s for s in d.statuses if s.status == ADJUSTED]
    assert [s.step_index for s in adjusted] == [0, 1]
    assert [s.t for s in adjusted] == pytest.approx([decided] * 2, abs=1e-9)
    assert all(s.reason == "moved 0.030 m; test" for s in adjusted)
    merged = next(p for p in d.plans if p.steps[0].pose.position[0] == asked[0][0])
    assert merged.t == p1.t  # the plan from the last touch-down, one plan for both
    np.testing.assert_allclose(merged.steps[1].pose.position, asked[1])
    (rejected,) = [s for s in d.statuses if s.status == REJECTED]
    assert "within the lock time 0.15 s" in rejected.reason
    assert rejected.t == pytest.approx(round(touch_down - 0.1, 9), abs=1e-9)
    done = [s for s in d.statuses if s.status == COMPLETED]
    np.testing.assert_allclose(done[-1].commanded.position, asked[0])  # landed where moved
    assert d.plans[-1].t == pytest.approx(touch_down)  # rolled at the landing: the pin kept
    np.testing.assert_allclose(d.plans[-1].steps[0].pose.position, asked[1])
    assert sequencer.command == vx and not sequencer.explicit  # the velocity command is kept
    landed = len(done)
    while d.t < touch_down + 2 * FC.step_duration + 0.01:
        _land_on_schedule(d)
        d.tick()
    done = [s for s in d.statuses if s.status == COMPLETED]
    assert len(done) == landed + 2  # it keeps walking
    np.testing.assert_allclose(done[landed].commanded.position, asked[1])
    assert d.plans[-1].steps[0].pose.position[0] > asked[1][0]  # rolling on from the moved step
    d.close()


def _walk(d: Driver, t_end: float, on_tick: Callable[[float], None] | None = None) -> None:
    """Lockstep with the MPC planner: estimate at t, wait for its reference, track it."""
    t = 0.0
    while t < t_end:
        t = round(t + 0.001, 9)
        if on_tick is not None:
            on_tick(t)
        d.estimate(t)
        d.spin_until(
            lambda t=t: d.references and d.references[-1].t >= t - 1e-9, what=f"reference at t={t}"
        )
        d.track(d.references[-1])


def test_mpc_planner_walks_the_active_plan(context: rclpy.Context) -> None:
    stance = (FootPose(np.array([0.0, L, 0.0])), FootPose(np.array([0.0, -L, 0.0])))
    generator = WalkingPatternGenerator(WalkingPatternConfig(footsteps=FC), 0.0, *stance)
    mpc = keep(MpcPlannerNode(generator, context=context))
    d = Driver(context, mpc)
    d.matched(topics.ESTIMATED_STATE.name, topics.ACTIVE_PLAN.name)
    steps = [
        Footstep(RIGHT, np.array([0.2, -L, 0.0]), 0.0, 0.06, 0.6, 0.4),
        Footstep(LEFT, np.array([0.2, L, 0.0]), 0.0, 0.06, 0.6, 0.2),
    ]
    d.pub[topics.ACTIVE_PLAN.name].publish(cv.footstep_plan_to_ros(plan_record(0.1, steps)))
    _walk(d, 2.6)
    by_t = {round(r.t, 3): r for r in d.references}
    assert by_t[0.3].contact == (True, True)
    assert by_t[0.8].contact == (True, False)  # right swing 0.5 .. 1.1 s
    assert by_t[0.8].feet[RIGHT].pose.position[2] > 0.03  # the swing foot is in the air
    assert by_t[1.6].contact == (False, True)  # left swing 1.3 .. 1.9 s
    final = d.references[-1]
    np.testing.assert_allclose(final.feet[RIGHT].pose.position, steps[0].position, atol=1e-6)
    np.testing.assert_allclose(final.feet[LEFT].pose.position, steps[1].position, atol=1e-6)
    assert final.contact == (True, True)
    zmp_y = np.array([r.p_zmp[1] for r in d.references])
    assert zmp_y.max() > 0.1 and zmp_y.min() < -0.1  # the ZMP went over each stance sole
    assert len(d.references) >= 2500  # one per estimate
    assert d.paths and len(d.paths[-1].poses) == generator.config.mpc.n_knots + 1
    assert d.paths[-1].header.frame_id == "odom" and d.zmps
    d.close()


@pytest.mark.parametrize("strategy", ["event", "constant_rate"])
def test_both_nodes_walk_a_velocity_command_together(context: rclpy.Context, strategy: str) -> None:
    sequencer = FootstepSequencer(FootstepSequencerConfig(footsteps=FC))
    footsteps = keep(FootstepPlannerNode(sequencer, context=context))
    overrides = [
        Parameter("walking.replanning.strategy", value=strategy),
        Parameter("walking.footsteps.half_foot_distance", value=L),
    ]
    mpc = keep(MpcPlannerNode(context=context, parameter_overrides=overrides))
    assert mpc.config.walking.replanning.strategy == strategy
    d = Driver(context, footsteps, mpc)
    d.matched(topics.ESTIMATED_STATE.name, topics.CMD_VEL.name)
    d.spin_until(
        lambda: d.pub[topics.ESTIMATED_STATE.name].get_subscription_count() >= 2, what="both"
    )

    def command(t: float) -> None:
        if t in (0.05, 2.0):
            vx = 0.3 if t < 1.0 else 0.0
            d.pub[topics.CMD_VEL.name].publish(
                cv.velocity_command_to_ros(VelocityCommandRecord(vx, 0.0, 0.0))
            )

    _walk(d, 4.5, command)
    d.spin_until(lambda: sum(s.status == COMPLETED for s in d.statuses) >= 3, what="touch-downs")
    done = [s for s in d.statuses if s.status == COMPLETED]
    for s in done:  # the perfect robot lands where the footstep planner commanded: same timeline
        np.testing.assert_allclose(s.measured.position, s.commanded.position, atol=2e-3)
    left, right = d.soles
    assert left.position[0] == pytest.approx(right.position[0], abs=1e-6)  # stopped side by side
    assert left.position[0] == pytest.approx(
        2 * 0.3 * FC.step_duration, abs=1e-3
    )  # two steps, then stop
    assert not footsteps.sequencer.walking
    d.close()


def test_both_nodes_move_the_step_in_the_air_at_fixed_instants(context: rclpy.Context) -> None:
    """Lockstep parameters on both nodes: a correction of the swinging step is merged at the
    next decision instant d, the MPC planner takes the merged plan at d + plan_delay (the tick
    after the reference of that estimate), the swing lands on the moved foothold and the walk
    goes on on the velocity command."""
    sequencer = FootstepSequencer(FootstepSequencerConfig(footsteps=FC))
    grid = [Parameter("decision_period", value=0.1)]
    footsteps = keep(FootstepPlannerNode(sequencer, context=context, parameter_overrides=grid))
    overrides = [
        *grid,
        Parameter("plan_delay", value=0.02),
        Parameter("walking.footsteps.half_foot_distance", value=L),
    ]
    mpc = keep(MpcPlannerNode(context=context, parameter_overrides=overrides))
    d = Driver(context, footsteps, mpc)
    d.matched(topics.ESTIMATED_STATE.name, topics.CMD_VEL.name, topics.FOOTSTEP_CORRECTIONS.name)
    d.spin_until(
        lambda: d.pub[topics.ESTIMATED_STATE.name].get_subscription_count() >= 2, what="both"
    )
    asked: list[np.ndarray] = []
    taken: list[float] = []  # when the MPC planner's step 0 became the moved one

    def on_tick(t: float) -> None:
        if t == 0.02:
            d.pub[topics.CMD_VEL.name].publish(
                cv.velocity_command_to_ros(VelocityCommandRecord(0.3))
            )
        if d.plans and not asked:
            p0 = d.plans[0]
            if t >= p0.t + p0.steps[0].transfer_duration + 0.1:  # in the air
                asked.append(p0.steps[0].pose.position + np.array([0.03, -0.02, 0.0]))
                _correction(d, p0, 0, asked[0])
        steps = mpc.generator.schedule.steps if mpc.generator is not None else ()
        if asked and not taken and steps and np.allclose(steps[0].position, asked[0]):
            taken.append(t)

    _walk(d, 1.6, on_tick)
    (adjusted,) = [s for s in d.statuses if s.status == ADJUSTED]
    decided = adjusted.t
    assert round(decided / 0.1 - 0.5, 6) % 1.0 == 0.0  # a decision instant
    assert taken == pytest.approx([decided + 0.02 + 0.001], abs=1e-9)
    (done, *_) = [s for s in d.statuses if s.status == COMPLETED]
    np.testing.assert_allclose(done.commanded.position, asked[0])
    np.testing.assert_allclose(done.measured.position, asked[0], atol=2e-3)  # the swing got there
    assert footsteps.sequencer.command == VelocityCommandRecord(0.3) and footsteps.sequencer.walking
    d.close()


def test_footstep_planner_takes_inputs_at_decision_instants(context: rclpy.Context) -> None:
    """decision_period (lockstep): standing, a command is applied at the estimate crossing
    (n + 1/2) x period, whenever it arrived before; walking, at the next touch-down."""
    sequencer = FootstepSequencer(FootstepSequencerConfig(footsteps=FC))
    overrides = [Parameter("decision_period", value=0.1)]
    planner = keep(FootstepPlannerNode(sequencer, context=context, parameter_overrides=overrides))
    d = Driver(context, planner)
    d.matched(topics.ESTIMATED_STATE.name, topics.CMD_VEL.name)
    tick = d.tick

    tick(10)
    d.pub[topics.CMD_VEL.name].publish(cv.velocity_command_to_ros(VelocityCommandRecord(0.3)))
    tick(60)  # the command arrived at ~0.01 s; the decision instant is 0.05 s
    assert len(d.plans) == 1
    plan = d.plans[0]
    assert plan.t == pytest.approx(0.05 + sequencer.config.start_delay, abs=1e-9)
    step = plan.steps[0]
    touch_down = plan.t + step.transfer_duration + step.swing_duration
    while d.t < plan.t + step.transfer_duration + 0.1:  # in the air
        tick()
    d.pub[topics.CMD_VEL.name].publish(cv.velocity_command_to_ros(VelocityCommandRecord()))
    while d.t < touch_down - 0.002:
        tick()
    assert len(d.plans) == 1  # the stop waits for the landing
    tick(5)
    assert len(d.plans) == 2 and d.plans[1].t == pytest.approx(touch_down, abs=1e-9)
    assert sequencer.command == VelocityCommandRecord()
    d.close()


def test_mpc_planner_answers_every_estimate_once(context: rclpy.Context) -> None:
    """One /wbc/reference per estimate, stamped with it: repeated and rejected estimates too."""
    stance = (FootPose(np.array([0.0, L, 0.0])), FootPose(np.array([0.0, -L, 0.0])))
    generator = WalkingPatternGenerator(WalkingPatternConfig(footsteps=FC), 0.0, *stance)
    mpc = keep(MpcPlannerNode(generator, context=context))
    d = Driver(context, mpc)
    d.matched(topics.ESTIMATED_STATE.name)
    stamps = [0.001, 0.002, 0.002, 0.003]
    for i, t in enumerate(stamps):
        if i == 3:
            d.com = np.array([math.nan, 0.0, COM_Z])  # rejected: the last reference, restamped
        d.estimate(t)
        d.spin_until(lambda n=i + 1: len(d.references) >= n, what=f"reference {i}")
    d.executor.spin_once(timeout_sec=0.05)
    assert [r.t for r in d.references] == pytest.approx(stamps)
    np.testing.assert_array_equal(d.references[3].p_com, d.references[2].p_com)
    d.close()


def test_mpc_planner_with_a_reference_period_answers_its_first_estimate_only(
    context: rclpy.Context,
) -> None:
    """reference_period 3 ms: the estimates of 0, 3 and 6 ms are answered (a repeated one again),
    the others not: the wbc carries the last reference forward."""
    stance = (FootPose(np.array([0.0, L, 0.0])), FootPose(np.array([0.0, -L, 0.0])))
    generator = WalkingPatternGenerator(WalkingPatternConfig(footsteps=FC), 0.0, *stance)
    mpc = keep(
        MpcPlannerNode(
            generator,
            context=context,
            parameter_overrides=[Parameter("reference_period", value=0.003)],
        )
    )
    d = Driver(context, mpc)
    d.matched(topics.ESTIMATED_STATE.name)
    # (stamp, references by then): a repeat is answered again if it was answered; 2 ms late: not
    sent = [
        (0.0, 1),
        (0.001, 1),
        (0.002, 1),
        (0.003, 2),
        (0.003, 3),
        (0.004, 3),
        (0.005, 3),
        (0.006, 4),
        (0.002, 4),
    ]
    for t, n in sent:
        d.estimate(t)
        d.spin_until(lambda n=n: len(d.references) >= n, what=f"reference {n} at {t}")
    d.executor.spin_once(timeout_sec=0.2)
    assert [r.t for r in d.references] == pytest.approx([0.0, 0.003, 0.003, 0.006])
    d.close()
