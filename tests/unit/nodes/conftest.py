"""Nodes built in-process: each test on its own ROS domain (processes.allocate_domain_id)."""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest
import rclpy

from walkman_locomotion.orchestrator.processes import allocate_domain_id


@pytest.fixture()
def context(monkeypatch: pytest.MonkeyPatch) -> Iterator[rclpy.Context]:
    """An rclpy context on a private domain, localhost discovery; shut down after the test."""
    domain_id, fd = allocate_domain_id()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain_id))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    yield ctx
    ctx.try_shutdown()
    os.close(fd)
