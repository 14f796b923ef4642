"""The graph's Fast DDS profile (walkman_msgs_py/fastdds_profile.xml) is in effect in the nodes
the orchestrator starts: Fast DDS parses it without an error, and a reliable writer's wait for
its reader's acknowledgements (the sim bridge's at exit) follows the 0.1 s heartbeat: without
the profile it waits for the default 3 s heartbeat, 0-3 s (measured 1.1-3.0 s)."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest
from test_replay import group, wait_exit  # noqa: F401 - group: the fixture (private ROS domain)

from walkman_locomotion.orchestrator.processes import NodeSpec

pytestmark = [pytest.mark.integration]

NODE = Path(__file__).parent / "nodes" / "walkman_test_acked.py"


def test_reliable_writers_are_acknowledged_within_a_heartbeat(group) -> None:  # noqa: F811
    group.start(NodeSpec("listen", [sys.executable, str(NODE), "listen"], ready_line="LISTENING"))
    publisher = group.start(NodeSpec("publish", [sys.executable, str(NODE), "publish", "4"]))
    assert wait_exit(publisher, 60.0) == 0, publisher.tail()
    log = publisher.tail(100)
    waits = [float(w) for ok, w in re.findall(r"ACKED (\w+) ([0-9.]+)", log) if ok == "True"]
    assert len(waits) == 4, log
    assert max(waits) < 0.5, f"acknowledgement waits {waits} s (heartbeat 0.1 s expected)"
    assert "XMLPARSER" not in log and "XMLPARSER" not in group.nodes["listen"].tail(100)
