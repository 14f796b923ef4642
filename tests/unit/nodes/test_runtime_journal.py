"""The node side of the publication journals (nodes/runtime/journal.py): DDS, then the journal."""

from __future__ import annotations

import pathlib
from types import SimpleNamespace
from typing import Any

import numpy as np

from walkman_locomotion.nodes.runtime import unmatched_publishers
from walkman_locomotion.nodes.runtime.journal import JournaledPublisher, open_journal
from walkman_locomotion.recording.journal import read_journal
from walkman_msgs_py import conversions as cv
from walkman_msgs_py.records import JointStateRecord

MS = 1_000_000


class FakeNode:
    """What open_journal reads of a node: its parameters."""

    def __init__(self, **params: str) -> None:
        self.params = dict(params)

    def has_parameter(self, name: str) -> bool:
        return name in self.params

    def declare_parameter(self, name: str, value: str) -> None:
        self.params[name] = value

    def get_parameter(self, name: str) -> SimpleNamespace:
        return SimpleNamespace(value=self.params[name])


def _stamped(t_ns: int) -> bytes:
    from rclpy.serialization import serialize_message

    joints = JointStateRecord(
        t=t_ns * 1e-9, names=("a",), q=np.array([0.1]), v=np.zeros(1), tau=np.zeros(1)
    )
    return bytes(serialize_message(cv.joint_state_to_ros(joints)))


def _rclpy_publisher(topic: str, sent: list[tuple[str, Any]]) -> SimpleNamespace:
    return SimpleNamespace(
        topic_name=topic,
        get_subscription_count=lambda: 0,
        publish=lambda msg: sent.append((topic, msg)),
    )


def test_a_journaled_publisher_publishes_over_dds_then_journals(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "wbc.journal"
    journal, topics = open_journal(FakeNode(journal=str(path), journal_topics="/joint_command"))
    assert journal is not None and topics == {"/joint_command"}
    sent: list[tuple[str, Any]] = []
    rclpy_pubs = [_rclpy_publisher(t, sent) for t in ("/joint_command", "/wbc/diagnostics")]
    pubs = [JournaledPublisher(p, journal, topics) for p in rclpy_pubs]
    assert [p.journaled for p in pubs] == [True, False]
    stamped = _stamped(7 * MS)
    for pub in pubs:
        pub.publish(stamped)
    journal.close()
    assert sent == [("/joint_command", stamped), ("/wbc/diagnostics", stamped)]
    assert [(m.topic, m.log_time, m.data) for m in read_journal(path)] == [
        ("/joint_command", 7 * MS, stamped)
    ]
    node = SimpleNamespace(publishers=rclpy_pubs)
    assert unmatched_publishers(node, 1, topics) == ["/wbc/diagnostics"]  # the journaled: not


def test_without_a_journal_parameter_nothing_is_journaled() -> None:
    node = FakeNode()
    assert open_journal(node) == (None, frozenset())
    assert node.params == {"journal": "", "journal_topics": ""}
    sent: list[tuple[str, Any]] = []
    pub = JournaledPublisher(_rclpy_publisher("/joint_command", sent), None, frozenset())
    pub.publish(b"x")
    assert not pub.journaled and sent == [("/joint_command", b"x")]
