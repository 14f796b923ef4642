"""Publication journals: what a node appends is what the recorder merges into run.mcap."""

from __future__ import annotations

import logging
import pathlib
from types import SimpleNamespace
from typing import Any

import pytest
from mcap.reader import make_reader
from rclpy.serialization import serialize_message
from std_msgs.msg import String
from test_recorder import clock, joint_state, odom

from walkman_locomotion.recording.journal import JournalWriter, journal_file, read_journal
from walkman_locomotion.recording.recorder import McapRecorder
from walkman_msgs_py.errors import ContractError

MS = 1_000_000


def write_journal(path: pathlib.Path, ticks: range) -> None:
    journal = JournalWriter(path)
    c_js = journal.channel("/joint_states", "sensor_msgs/msg/JointState")
    c_odom = journal.channel("/ground_truth/odom", "nav_msgs/msg/Odometry")
    for k in ticks:
        journal.write(c_js, joint_state(k * MS, 0.001 * k))
        journal.write(c_odom, odom(k * MS, 0.9))
    journal.close()


def test_a_journal_reads_back_what_was_written_at_its_stamps(tmp_path: pathlib.Path) -> None:
    path = journal_file(tmp_path, "sim_bridge")
    write_journal(path, range(5))
    messages = list(read_journal(path))
    assert [(m.topic, m.log_time) for m in messages[:2]] == [
        ("/joint_states", 0),
        ("/ground_truth/odom", 0),
    ]
    assert [m.log_time for m in messages[::2]] == [k * MS for k in range(5)]
    assert messages[2].data == joint_state(MS, 0.001)
    assert messages[3].type_name == "nav_msgs/msg/Odometry"


def test_a_record_cut_short_is_dropped_and_the_rest_kept(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "killed.journal"
    write_journal(path, range(10))
    data = path.read_bytes()
    path.write_bytes(data[:-7])  # killed while writing its last record
    assert len(list(read_journal(path))) == 19
    path.write_bytes(b"not a journal")
    with pytest.raises(ContractError, match="not a walkman journal"):
        list(read_journal(path))


def test_a_type_without_a_stamp_cannot_be_journaled(tmp_path: pathlib.Path) -> None:
    with pytest.raises(ContractError, match="must start with a stamp"):
        JournalWriter(tmp_path / "x.journal").channel("/cmd_vel", "geometry_msgs/msg/Twist")


def test_the_recorder_merges_journals_with_what_it_subscribed_in_log_time_order(
    tmp_path: pathlib.Path,
) -> None:
    journals = [journal_file(tmp_path, "sim_bridge"), journal_file(tmp_path, "other")]
    write_journal(journals[0], range(0, 50))
    other = JournalWriter(journals[1])
    c_clock = other.channel("/clock", "rosgraph_msgs/msg/Clock")
    for k in range(50):
        other.write(c_clock, clock(k * MS))
    other.close()
    out = tmp_path / "run.mcap"
    rec = McapRecorder(out, journals=journals, own_journal=journal_file(tmp_path, "recorder"))
    c_clock = rec.add_channel("/clock_copy", "rosgraph_msgs/msg/Clock")
    c_desc = rec.add_channel("/robot_description", "std_msgs/msg/String")
    rec.set_clock(clock(20 * MS))  # held: an unstamped message at the /clock of its arrival
    rec.append(c_desc, bytes(serialize_message(String(data="<robot/>"))))
    rec.append(c_clock, clock(30 * MS))
    rec.close()
    with out.open("rb") as f:
        rows = [
            (c.topic, m.log_time, m.sequence)
            for _, c, m in make_reader(f).iter_messages(log_time_order=False)
        ]
    assert [t for _, t, _ in rows] == sorted(t for _, t, _ in rows)  # file order = log time
    topics = [topic for topic, _, _ in rows]
    assert {t: topics.count(t) for t in set(topics)} == {
        "/joint_states": 50,
        "/ground_truth/odom": 50,
        "/clock": 50,
        "/robot_description": 1,
        "/clock_copy": 1,
    }
    assert ("/robot_description", 20 * MS, 0) in rows
    assert [s for topic, _, s in rows if topic == "/joint_states"] == list(range(50))
    assert rec.journaled == 150 and rec.received == 2
    assert not journals[0].parent.exists()  # merged whole: removed
    with pytest.raises(RuntimeError, match="own_journal"):
        McapRecorder(tmp_path / "x.mcap", journals=journals).append(c_desc, b"")


def test_a_broken_journal_is_kept_and_the_others_merged(
    tmp_path: pathlib.Path, caplog: pytest.LogCaptureFixture
) -> None:
    good, bad = journal_file(tmp_path, "sim_bridge"), journal_file(tmp_path, "wbc")
    write_journal(good, range(10))
    bad.write_bytes(b"garbage")
    out = tmp_path / "run.mcap"
    rec = McapRecorder(out, journals=[good, bad, tmp_path / "never_started.journal"])
    with caplog.at_level(logging.ERROR):
        rec.close()
    assert rec.journaled == 20 and bad.exists() and not good.exists()
    assert "not a walkman journal" in caplog.text and "never_started" in caplog.text


class FakeNode:
    """The parts of an rclpy node journal_publications uses (a unit-test stand-in)."""

    def __init__(self, **params: str) -> None:
        self.params = dict(params)
        self.sent: list[tuple[str, Any]] = []
        self.publishers = [self._publisher(t) for t in ("/joint_command", "/wbc/diagnostics")]

    def _publisher(self, topic: str) -> SimpleNamespace:
        return SimpleNamespace(
            topic_name=topic,
            get_subscription_count=lambda: 0,
            publish=lambda msg: self.sent.append((topic, msg)),
        )

    def has_parameter(self, name: str) -> bool:
        return name in self.params

    def declare_parameter(self, name: str, value: str) -> None:
        self.params[name] = value

    def get_parameter(self, name: str) -> SimpleNamespace:
        return SimpleNamespace(value=self.params[name])
