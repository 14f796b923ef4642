"""The replay's pure parts: due times on the log and clock timelines, /clock parsing, options."""

from __future__ import annotations

import struct

import pytest
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from walkman_locomotion.recording.mcap_io import RawMessage
from walkman_locomotion.tools.replay import ReplayOptions, schedule
from walkman_msgs_py.cdr import stamp_ns
from walkman_msgs_py.time import seconds_to_stamp


def clock(t: float, log_time: int) -> RawMessage:
    return RawMessage(
        "/clock",
        "rosgraph_msgs/msg/Clock",
        log_time,
        log_time,
        serialize_message(Clock(clock=seconds_to_stamp(t))),
    )


def other(topic: str, log_time: int) -> RawMessage:
    return RawMessage(topic, "std_msgs/msg/String", log_time, log_time, b"\x00\x01\x00\x00")


def test_stamp_ns_reads_both_cdr_endiannesses() -> None:
    assert (
        stamp_ns(serialize_message(Clock(clock=seconds_to_stamp(12.345678901)))) == 12_345_678_901
    )
    big_endian = b"\x00\x00\x00\x00" + struct.pack(">iI", 7, 250)
    assert stamp_ns(big_endian) == 7_000_000_250


def test_log_timeline_is_relative_to_the_first_message() -> None:
    messages = [other("/a", 5_000_000_000), other("/b", 5_000_000_000), other("/a", 5_250_000_000)]
    assert [t for t, _ in schedule(messages, use_clock=False)] == pytest.approx([0.0, 0.0, 0.25])


def test_clock_timeline_follows_the_recorded_clock_not_log_times() -> None:
    # recorded 3x slower than sim time (a heavy lockstep run, rosbag2 receive times)
    messages = [
        other("/robot_description", 0),
        clock(100.0, 1_000_000_000),
        other("/joint_states", 1_000_100_000),
        clock(100.1, 1_300_000_000),
        other("/joint_states", 1_300_100_000),
        other("/imu", 1_300_200_000),
        clock(100.2, 1_600_000_000),
    ]
    due = [(round(t, 9), m.topic) for t, m in schedule(messages, use_clock=True)]
    assert due == [
        (0.0, "/robot_description"),
        (0.0, "/clock"),
        (0.0, "/joint_states"),
        (0.1, "/clock"),
        (0.1, "/joint_states"),
        (0.1, "/imu"),
        (0.2, "/clock"),
    ]


def test_clock_goes_first_among_equal_log_times_and_never_rewinds() -> None:
    # walkman recordings log messages at their stamps: /clock t_k ties with the sensors of t_k
    messages = [
        clock(0.0, 0),
        other("/imu", 1_000_000),
        clock(0.001, 1_000_000),
        other("/joint_states", 1_000_000),
        clock(0.0005, 2_000_000),
        other("/imu", 2_000_000),
    ]
    due = [(round(t, 9), m.topic) for t, m in schedule(messages, use_clock=True)]
    assert due == [
        (0.0, "/clock"),
        (0.001, "/clock"),
        (0.001, "/imu"),
        (0.001, "/joint_states"),
        (0.001, "/clock"),
        (0.001, "/imu"),
    ]


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"rate": 0.0}, "rate"),
        ({"rate": float("inf")}, "rate"),
        ({"timeline": "wall"}, "timeline"),
        ({"start": 2.0, "end": 1.0}, "after start"),
    ],
)
def test_bad_options_are_rejected(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        ReplayOptions(**kwargs)
