"""The scenario node in-process: latched description, commands at their sim times."""

from __future__ import annotations

import json
import os
import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from walkman_locomotion.nodes.scenario_node import ScenarioNode
from walkman_locomotion.orchestrator.processes import allocate_domain_id
from walkman_msgs_py import topics
from walkman_msgs_py.qos import make_publisher, make_subscription

COMMANDS = [
    {"kind": "VelocityCommand", "t": 0.5, "vx": 0.2, "vy": 0.0, "wz": 0.1},
    {
        "kind": "FootstepCommand",
        "t": 1.0,
        "frame_id": "l_sole",
        "steps": [
            {
                "side": "right",
                "position": [0.2, -0.2, 0.0],
                "yaw": 0.0,
                "swing_height": 0.05,
                "swing_duration": 0.0,
                "transfer_duration": 0.0,
            }
        ],
    },
]


@pytest.fixture()
def context(monkeypatch: pytest.MonkeyPatch):
    domain, fd = allocate_domain_id()
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    yield ctx
    ctx.try_shutdown()
    os.close(fd)


def test_description_and_schedule(context) -> None:
    pytest.importorskip("walkman_msgs.msg")
    node = ScenarioNode(
        urdf="<robot name='walkman'/>",
        context=context,
        parameter_overrides=[
            Parameter("commands", value=json.dumps(COMMANDS)),
            Parameter("cmd_vel_period", value=0.1),
        ],
    )
    probe = Node("probe", context=context)
    got: dict[str, list] = {"desc": [], "cmd_vel": [], "footsteps": []}
    now = [0.0]
    make_subscription(probe, topics.ROBOT_DESCRIPTION, lambda m: got["desc"].append(m.data))
    make_subscription(
        probe, topics.CMD_VEL, lambda m: got["cmd_vel"].append((now[0], m.linear.x, m.angular.z))
    )
    make_subscription(probe, topics.FOOTSTEPS, lambda m: got["footsteps"].append((now[0], m)))
    clock = make_publisher(probe, topics.CLOCK)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    executor.add_node(probe)
    deadline = time.monotonic() + 20
    while (
        clock.get_subscription_count() < 1
        or node._cmd_vel.get_subscription_count() < 1
        or node._footsteps.get_subscription_count() < 1
        or not got["desc"]
    ) and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
    for k in range(0, 151):  # sim time 0 .. 1.5 s in 10 ms steps
        now[0] = k * 0.01
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(k * 10_000_000, 1_000_000_000)
        clock.publish(msg)
        end = time.monotonic() + 0.01
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.002)
    end = time.monotonic() + 1.0
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.01)
    assert got["desc"] == ["<robot name='walkman'/>"]
    sent = got["cmd_vel"]
    assert sent and all(t >= 0.5 - 1e-9 for t, _, _ in sent) and sent[0][1:] == (0.2, 0.1)
    assert 8 <= len(sent) <= 12  # re-sent every 0.1 s of sim time over 0.5 .. 1.5 s
    assert len(got["footsteps"]) == 1
    t, plan = got["footsteps"][0]
    assert t >= 1.0 - 1e-9 and plan.header.frame_id == "l_sole" and plan.steps[0].side == 1
    assert plan.steps[0].swing_height == 0.05 and plan.steps[0].pose.position.y == -0.2
    executor.shutdown()
    node.destroy_node()
    probe.destroy_node()
