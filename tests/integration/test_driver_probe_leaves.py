"""The driver contract's probe leaves the DDS domain when closed, garbage collector off or not.

A probe that lived on as a ghost participant made the next test module's driver (same domain id)
match the ghost's /joint_states subscription, start before the real probe was matched and damp at
start-up (CI, Python 3.12). Observed from another process, as a driver would see it.
"""

from __future__ import annotations

import gc
import os
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "contract" / "driver"))
from driver_harness import Probe  # noqa: E402

pytestmark = pytest.mark.integration

OBSERVER = """
import sys, time, rclpy
from rclpy.context import Context
from rclpy.node import Node
from sensor_msgs.msg import JointState
context = Context()
rclpy.init(context=context, domain_id=int(sys.argv[1]))
node = Node("observer", context=context)
publisher = node.create_publisher(JointState, "/joint_states", 10)
time.sleep(float(sys.argv[2]))
print(publisher.get_subscription_count())
"""


def subscriptions_seen(domain: int, after: float) -> int:
    """/joint_states subscriptions a new process on `domain` sees after `after` [s] of discovery."""
    out = subprocess.run(
        [sys.executable, "-c", OBSERVER, str(domain), str(after)],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    return int(out.stdout.split()[-1])


def test_a_closed_probe_is_no_subscriber_for_the_next_driver(monkeypatch) -> None:
    pytest.importorskip("walkman_msgs.msg", reason="walkman_msgs is not built")
    from walkman_locomotion.orchestrator.processes import allocate_domain_id

    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # as the suite's fixture
    monkeypatch.delenv("ROS_LOCALHOST_ONLY", raising=False)
    domain, lock_fd = allocate_domain_id(lo=101, hi=232)
    was_enabled = gc.isenabled()
    gc.disable()  # as in the contract suite
    try:
        probe = Probe(domain)
        assert subscriptions_seen(domain, 2.0) == 1  # the observer discovers a live probe
        probe.close()
        assert subscriptions_seen(domain, 2.0) == 0, "the closed probe still subscribes"
    finally:
        if was_enabled:
            gc.enable()
        os.close(lock_fd)
