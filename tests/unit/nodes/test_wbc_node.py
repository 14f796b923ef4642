"""The wbc node over real DDS, in-process: a lockstep loop with MujocoSimulator as the driver."""

from __future__ import annotations

import time

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from walkman_locomotion.nodes.wbc_node import WbcNode
from walkman_msgs_py import conversions as cv
from walkman_msgs_py import topics
from walkman_msgs_py.qos import make_publisher, make_subscription
from walkman_msgs_py.records import NO_REFERENCE
from walkman_sim_bridge.config import SimConfig
from walkman_sim_bridge.simulator import MujocoSimulator

pytestmark = pytest.mark.integration


def test_wbc_node_answers_every_state_with_its_stamp(context: rclpy.Context) -> None:
    sim = MujocoSimulator(SimConfig(variant="lower_body"))
    driver = Node("driver", context=context)
    pubs = {
        t.name: make_publisher(driver, t)
        for t in (topics.JOINT_STATES, topics.IMU, topics.LEFT_FT, topics.RIGHT_FT)
    }
    inbox: dict[str, list] = {"cmd": [], "diag": [], "est": []}
    make_subscription(
        driver, topics.JOINT_COMMAND, lambda m: inbox["cmd"].append(cv.joint_command_from_ros(m))
    )
    make_subscription(
        driver, topics.DIAGNOSTICS, lambda m: inbox["diag"].append(cv.diagnostics_from_ros(m))
    )
    make_subscription(
        driver,
        topics.ESTIMATED_STATE,
        lambda m: inbox["est"].append(cv.estimated_state_from_ros(m)),
    )
    node = WbcNode(context=context, parameter_overrides=[Parameter("joint.kp", value=25.0)])
    assert node.controller.config.joint.kp == 25.0  # nested parameters reach the config
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(driver)
    executor.add_node(node)
    deadline = time.monotonic() + 30
    while pubs[topics.JOINT_STATES.name].get_subscription_count() < 1 or not inbox["cmd"]:
        assert time.monotonic() < deadline, "wbc did not start answering"
        readings = sim.reset()
        _publish(pubs, readings)  # (re)publish the initial state until it answers (volatile QoS)
        executor.spin_once(timeout_sec=0.05)
    readings = sim.step(inbox["cmd"][-1])
    for _ in range(300):
        _publish(pubs, readings)
        deadline = time.monotonic() + 10
        while not inbox["cmd"] or abs(inbox["cmd"][-1].t - readings.t) > 1e-9:
            assert time.monotonic() < deadline, f"no answer to the state of t={readings.t}"
            executor.spin_once(timeout_sec=0.01)
        readings = sim.step(inbox["cmd"][-1])
    for _ in range(20):
        executor.spin_once(timeout_sec=0.01)
    assert inbox["diag"] and inbox["est"]
    assert inbox["diag"][-1].status == NO_REFERENCE
    assert abs(inbox["est"][-1].p_com[2] - inbox["est"][0].p_com[2]) < 0.01
    assert np.all(np.isfinite(inbox["cmd"][-1].tau_ref))
    assert "TICKSTATS node=wbc" in node.tick_stats.line()
    executor.shutdown()
    node.destroy_node()
    driver.destroy_node()


def test_wbc_node_answers_a_driver_that_publishes_the_joint_states_first(
    context: rclpy.Context,
) -> None:
    """The node wakes for /joint_states only (nodes.runtime.SensorInput); the IMU and F/T
    a driver sends after it (here once the node had /joint_states) are taken by the retry
    timer, and every state is answered."""
    from rclpy.experimental import EventsExecutor

    sim = MujocoSimulator(SimConfig(variant="lower_body"))
    driver = Node("driver", context=context)
    pubs = {
        t.name: make_publisher(driver, t)
        for t in (topics.JOINT_STATES, topics.IMU, topics.LEFT_FT, topics.RIGHT_FT)
    }
    answers: list = []
    make_subscription(
        driver, topics.JOINT_COMMAND, lambda m: answers.append(cv.joint_command_from_ros(m))
    )
    node = WbcNode(context=context)
    executor = EventsExecutor(context=context)
    executor.add_node(driver)
    executor.add_node(node)
    deadline = time.monotonic() + 30
    readings = sim.reset()
    while not answers:
        assert time.monotonic() < deadline, "wbc did not start answering"
        _publish(pubs, readings)
        executor.spin_once(timeout_sec=0.05)
    for _ in range(100):
        readings = sim.step(answers[-1])
        pubs[topics.JOINT_STATES.name].publish(cv.joint_state_to_ros(readings.joints))
        later = time.monotonic() + 0.003
        while time.monotonic() < later:  # the node takes /joint_states alone
            executor.spin_once(timeout_sec=0.001)
        _publish(pubs, readings, joints=False)
        sent = time.monotonic()
        while abs(answers[-1].t - readings.t) > 1e-9:
            assert time.monotonic() < sent + 10, f"no answer to the state of t={readings.t}"
            executor.spin_once(timeout_sec=0.01)
    assert len({round(a.t, 9) for a in answers}) == 101  # each state once
    executor.shutdown()
    node.destroy_node()
    driver.destroy_node()


def _publish(pubs: dict, readings, joints: bool = True) -> None:  # noqa: ANN001
    """The sensors of one tick, /joint_states last as the bridge (without it: `joints` False)."""
    pubs[topics.IMU.name].publish(cv.imu_to_ros(readings.imu))
    pubs[topics.LEFT_FT.name].publish(cv.wrench_to_ros(readings.ft_left))
    pubs[topics.RIGHT_FT.name].publish(cv.wrench_to_ros(readings.ft_right))
    if joints:
        pubs[topics.JOINT_STATES.name].publish(cv.joint_state_to_ros(readings.joints))


def test_wbc_node_in_reference_lockstep_waits_for_the_reference_of_its_last_estimate(
    context: rclpy.Context,
) -> None:
    """reference_lockstep: the state of tick k is answered once the reference stamped with the
    estimate of tick k-1 has arrived, not before; without it, after reference_timeout (wall)."""
    overrides = [
        Parameter("reference_lockstep", value=True),
        Parameter("reference_timeout", value=0.5),
    ]
    sim, driver, pubs, inbox, node, executor, spin = _lockstep_rig(context, overrides)

    readings = sim.reset()
    _answer_tick_0(pubs, readings, inbox, spin)
    readings = sim.step(inbox["cmd"][-1])
    _publish(pubs, readings)
    assert spin(0.3) >= 0.3 and len(inbox["cmd"]) == 1  # tick 1 waits for its reference
    _publish_reference_of(pubs, inbox["est"][-1])
    spin(5.0, lambda: len(inbox["cmd"]) == 2)
    assert inbox["cmd"][-1].t == pytest.approx(readings.t)  # answered with the reference of t0
    spin(0.5, lambda: len(inbox["est"]) == 2)
    readings = sim.step(inbox["cmd"][-1])
    _publish(pubs, readings)  # no reference this time: the wall-clock fallback answers
    waited = spin(5.0, lambda: len(inbox["cmd"]) == 3)
    assert len(inbox["cmd"]) == 3 and waited >= 0.45
    assert node._timeouts == 1
    executor.shutdown()
    node.destroy_node()
    driver.destroy_node()


def test_wbc_node_with_reference_lag_2_answers_queued_states_in_order(
    context: rclpy.Context,
) -> None:
    """reference_lag 2 (a simulator with command_delay 1 sends states 1 and 2 back to back): every
    state is answered, in order, tick k with the reference of the estimate of k-2; a reference
    that never comes (its estimate lost) is replaced by a later estimate's, without a timeout."""
    overrides = [
        Parameter("reference_lockstep", value=True),
        Parameter("reference_lag", value=2),
        Parameter("reference_timeout", value=5.0),
    ]
    sim, driver, pubs, inbox, node, executor, spin = _lockstep_rig(context, overrides)

    def publish_reference(k: int) -> None:  # the reference of the estimate of tick k
        _publish_reference_of(pubs, inbox["est"][k])

    readings = [sim.reset()]
    _answer_tick_0(pubs, readings[0], inbox, spin)
    readings += [sim.step(inbox["cmd"][0]), sim.step(inbox["cmd"][0])]
    _publish(pubs, readings[1])
    _publish(pubs, readings[2])
    assert spin(0.3) >= 0.3 and len(inbox["cmd"]) == 1  # both wait for the reference of tick 0
    publish_reference(0)
    spin(5.0, lambda: len(inbox["cmd"]) == 3 and len(inbox["est"]) == 3)
    assert [c.t for c in inbox["cmd"]] == pytest.approx([r.t for r in readings])
    readings.append(sim.step(inbox["cmd"][1]))
    _publish(pubs, readings[3])  # needs the reference of tick 1, which never comes ...
    assert spin(0.3) >= 0.3 and len(inbox["cmd"]) == 3
    publish_reference(2)  # ... tick 2's does: taken at once
    waited = spin(5.0, lambda: len(inbox["cmd"]) == 4)
    assert len(inbox["cmd"]) == 4 and waited < 2.0 and node._timeouts == 0
    assert inbox["cmd"][-1].t == pytest.approx(readings[3].t)
    executor.shutdown()
    node.destroy_node()
    driver.destroy_node()


def test_wbc_node_with_a_reference_period_waits_only_for_the_planned_estimates(
    context: rclpy.Context,
) -> None:
    """reference_period 3 ms, lag 2: tick k uses the reference of the last estimate the planner
    answers (the first of each 3 ms) by k-2: ticks 1-4 that of 0 ms, tick 5 waits for 3 ms's."""
    overrides = [
        Parameter("reference_lockstep", value=True),
        Parameter("reference_lag", value=2),
        Parameter("reference_period", value=0.003),
        Parameter("reference_timeout", value=5.0),
    ]
    sim, driver, pubs, inbox, node, executor, spin = _lockstep_rig(context, overrides)

    def publish_reference(k: int) -> None:  # the reference of the estimate of tick k
        _publish_reference_of(pubs, inbox["est"][k])

    readings = sim.reset()
    _answer_tick_0(pubs, readings, inbox, spin)
    for k in range(1, 6):
        readings = sim.step(inbox["cmd"][-1])
        _publish(pubs, readings)
        if k in (1, 5):  # waits for the reference of the estimate of 0 ms, then of 3 ms
            assert spin(0.3) >= 0.3 and len(inbox["cmd"]) == k, k
            publish_reference(0 if k == 1 else 3)
        spin(5.0, lambda k=k: len(inbox["cmd"]) == k + 1 and len(inbox["est"]) == k + 1)
        assert inbox["cmd"][-1].t == pytest.approx(readings.t), k
    assert node._timeouts == 0
    executor.shutdown()
    node.destroy_node()
    driver.destroy_node()


def _publish_reference_of(pubs: dict, est) -> None:  # noqa: ANN001
    """Publish a reference stamped with estimate `est`: hold its CoM and soles, both in contact."""
    from walkman_msgs_py.records import FootTarget, LocomotionReferenceRecord

    feet = (FootTarget(est.soles[0]), FootTarget(est.soles[1]))
    pubs[topics.REFERENCE.name].publish(
        cv.reference_to_ros(
            LocomotionReferenceRecord(
                est.t,
                est.p_com,
                np.zeros(3),
                np.zeros(3),
                est.p_com,
                est.base.quat,
                feet,
                (True, True),
            )
        )
    )


def _answer_tick_0(pubs: dict, readings, inbox: dict, spin) -> None:  # noqa: ANN001
    """Publish the initial state until the wbc answers it (once the planner side, the driver, is
    matched) and its estimate has come."""
    deadline = time.monotonic() + 30
    while not inbox["cmd"]:
        assert time.monotonic() < deadline, "wbc did not start answering"
        _publish(pubs, readings)
        spin(0.05, lambda: bool(inbox["cmd"]))
    spin(0.5, lambda: bool(inbox["est"]))


def _lockstep_rig(context: rclpy.Context, overrides: list):  # noqa: ANN202
    """(sim, driver node, publishers, inbox, wbc node, executor, spin) of a planner-lockstep test:
    the driver publishes the sensors and the reference, collects commands and estimates."""
    sim = MujocoSimulator(SimConfig(variant="lower_body"))
    driver = Node("driver", context=context)
    pubs = {
        t.name: make_publisher(driver, t)
        for t in (
            topics.JOINT_STATES,
            topics.IMU,
            topics.LEFT_FT,
            topics.RIGHT_FT,
            topics.REFERENCE,
        )
    }
    inbox: dict[str, list] = {"cmd": [], "est": []}
    make_subscription(
        driver, topics.JOINT_COMMAND, lambda m: inbox["cmd"].append(cv.joint_command_from_ros(m))
    )
    make_subscription(
        driver,
        topics.ESTIMATED_STATE,
        lambda m: inbox["est"].append(cv.estimated_state_from_ros(m)),
    )
    node = WbcNode(context=context, parameter_overrides=overrides)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(driver)
    executor.add_node(node)

    def spin(seconds: float, until=lambda: False) -> float:  # noqa: ANN001
        start = time.monotonic()
        while time.monotonic() - start < seconds and not until():
            executor.spin_once(timeout_sec=0.01)
        return time.monotonic() - start

    return sim, driver, pubs, inbox, node, executor, spin
