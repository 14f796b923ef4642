"""The graph's Fast DDS profile: what it sets, and that the orchestrator's nodes get it."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from walkman_msgs_py import dds

NS = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}


def test_the_profile_is_shipped_and_sets_timing_only() -> None:
    root = ET.parse(dds.PROFILE).getroot()
    heartbeat = root.find(".//f:data_writer/f:times/f:heartbeatPeriod/f:nanosec", NS)
    lease = root.find(".//f:discovery_config/f:leaseAnnouncement/f:nanosec", NS)
    assert heartbeat is not None and int(heartbeat.text) == 100_000_000
    assert lease is not None and int(lease.text) == 250_000_000
    # QoS stay the topic table's: no reliability, history, durability in the file
    for policy in ("reliability", "historyQos", "durability"):
        assert root.find(f".//f:{policy}", NS) is None, policy


def test_nodes_get_it_unless_the_user_named_a_profile(tmp_path) -> None:
    from walkman_locomotion.orchestrator.processes import node_environment

    assert dds.environment({}) == {"FASTRTPS_DEFAULT_PROFILES_FILE": str(dds.PROFILE)}
    assert dds.environment({"FASTDDS_DEFAULT_PROFILES_FILE": "/my.xml"}) == {}
    env = node_environment(7, tmp_path)
    assert env.get("FASTRTPS_DEFAULT_PROFILES_FILE") or env.get("FASTDDS_DEFAULT_PROFILES_FILE")
