"""The forward-model replanner node over DDS, in-process: estimate + plan in, corrections out."""

from __future__ import annotations

import time

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from walkman_locomotion.nodes.forward_model_replanner_node import ForwardModelReplannerNode
from walkman_msgs_py import conversions as cv
from walkman_msgs_py import topics
from walkman_msgs_py.qos import make_publisher, make_subscription
from walkman_msgs_py.records import (
    LEFT,
    RIGHT,
    EstimatedStateRecord,
    FootstepCorrectionRecord,
    FootstepPlanRecord,
    FootstepRecord,
    FootTarget,
    LocomotionReferenceRecord,
    Pose,
)

pytestmark = pytest.mark.integration

HALF, HIP_Z = 0.181, 0.2179 + 0.866


def _plan(t0: float) -> FootstepPlanRecord:
    steps = tuple(
        FootstepRecord(
            side, Pose(np.array([x, HALF if side == LEFT else -HALF, 0.0])), 0.05, 0.6, 0.2
        )
        for side, x in [(RIGHT, 0.3), (LEFT, 0.6), (RIGHT, 0.9)]
    )
    return FootstepPlanRecord(t0, "odom", steps)


def _estimate(t: float, vx: float) -> EstimatedStateRecord:
    base = np.array([0.02, 0.05, HIP_Z])
    v = np.array([vx, 0.0, 0.0])
    soles = (Pose(np.array([0.0, HALF, 0.0])), Pose(np.array([-0.1, -HALF, 0.04])))
    return EstimatedStateRecord(t, Pose(base), v, np.zeros(3), base, v, soles, (True, False))


def test_node_publishes_the_moved_touchdown(context: rclpy.Context) -> None:
    driver = Node("driver", context=context)
    estimate_pub = make_publisher(driver, topics.ESTIMATED_STATE)
    plan_pub = make_publisher(driver, topics.ACTIVE_PLAN)
    inbox: list[FootstepCorrectionRecord] = []
    make_subscription(
        driver,
        topics.FOOTSTEP_CORRECTIONS,
        lambda m: inbox.append(cv.footstep_correction_from_ros(m)),
    )
    plans: list[FootstepPlanRecord] = []  # nothing on /footsteps any more
    make_subscription(driver, topics.FOOTSTEPS, lambda m: plans.append(m))
    node = ForwardModelReplannerNode(
        context=context,
        parameter_overrides=[
            Parameter("rate", value=200.0),
            Parameter("model.lateral_search.max_iterations", value=4),
        ],
    )
    assert node.replanner.lateral.config.max_iterations == 4  # nested parameters reach the config
    assert node.replanner.lateral.config.tolerance == 0.02  # nested defaults: the lateral ones
    assert node.replanner.sagittal.config.max_iterations == 10
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(driver)
    executor.add_node(node)
    plan_pub.publish(cv.footstep_plan_to_ros(_plan(1.0)))  # latched
    deadline = time.monotonic() + 30
    t = 1.5
    while not inbox:
        assert time.monotonic() < deadline, "no correction on /footstep_corrections"
        estimate_pub.publish(cv.estimated_state_to_ros(_estimate(t, 0.9)))  # fast: a longer step
        t = min(t + 0.005, 1.9)
        executor.spin_once(timeout_sec=0.02)
    fix = inbox[0]
    assert fix.plan_t == pytest.approx(1.0) and fix.step_index == 0 and fix.side == RIGHT
    assert fix.pose.position[0] > 0.3 + 0.03 and fix.pose.position[2] == 0.0
    assert fix.reason.startswith("forward_model: ") and not plans
    assert node.published >= 1
    assert "TICKSTATS node=forward_model_replanner" in node.tick_stats.line()
    executor.shutdown()
    node.destroy_node()
    driver.destroy_node()


def _reference(t: float, vx: float) -> LocomotionReferenceRecord:
    z3, feet = np.zeros(3), (FootTarget(), FootTarget())
    c, v = np.array([0.02, 0.05, HIP_Z]), np.array([vx, 0.0, 0.0])
    return LocomotionReferenceRecord(t, c, v, z3, z3, np.array([0.0, 0.0, 0.0, 1.0]), feet, (1, 0))


def test_node_corrects_by_the_deviation_from_the_planned_com(context: rclpy.Context) -> None:
    driver = Node("driver", context=context)
    estimate_pub = make_publisher(driver, topics.ESTIMATED_STATE)
    plan_pub = make_publisher(driver, topics.ACTIVE_PLAN)
    reference_pub = make_publisher(driver, topics.REFERENCE)
    inbox: list[FootstepCorrectionRecord] = []
    make_subscription(
        driver,
        topics.FOOTSTEP_CORRECTIONS,
        lambda m: inbox.append(cv.footstep_correction_from_ros(m)),
    )
    node = ForwardModelReplannerNode(
        context=context, parameter_overrides=[Parameter("rate", value=200.0)]
    )
    assert node.replanner.config.differential  # the default
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(driver)
    executor.add_node(node)
    deadline = time.monotonic() + 30
    while node._reference is None:  # the planned CoM first: no absolute placement meanwhile
        assert time.monotonic() < deadline, "no /wbc/reference at the node"
        reference_pub.publish(cv.reference_to_ros(_reference(1.5, 0.5)))
        executor.spin_once(timeout_sec=0.02)
    plan_pub.publish(cv.footstep_plan_to_ros(_plan(1.0)))  # latched
    t, quiet_until = 1.5, time.monotonic() + 1.0
    while time.monotonic() < quiet_until:  # on the plan (estimate = reference): nothing moves
        estimate_pub.publish(cv.estimated_state_to_ros(_estimate(t, 0.5)))
        reference_pub.publish(cv.reference_to_ros(_reference(t, 0.5)))
        t = min(t + 0.001, 1.55)  # mid-swing of step 0 (touch-down at 1.8 s)
        executor.spin_once(timeout_sec=0.02)
    assert not inbox and node.published == 0
    while not inbox:  # a push from behind: faster than planned (a rate event)
        assert time.monotonic() < deadline, "no correction on /footstep_corrections"
        estimate_pub.publish(cv.estimated_state_to_ros(_estimate(t, 1.7)))
        reference_pub.publish(cv.reference_to_ros(_reference(t, 0.5)))
        t = min(t + 0.001, 1.7)
        executor.spin_once(timeout_sec=0.02)
    assert inbox[0].step_index == 0 and inbox[0].pose.position[0] > 0.3 + 0.03  # forward
    executor.shutdown()
    node.destroy_node()
    driver.destroy_node()
