"""Stamp <-> float seconds, the only place they convert (STYLE P4)."""

from __future__ import annotations

from builtin_interfaces.msg import Time

NS_PER_S = 1_000_000_000


def seconds_to_nanoseconds(t: float) -> int:
    """Float seconds -> integer nanoseconds, rounded to the nearest nanosecond."""
    return int(round(t * NS_PER_S))


def seconds_to_stamp(t: float) -> Time:
    """Float seconds -> builtin_interfaces/Time (exact for any whole number of nanoseconds)."""
    ns = seconds_to_nanoseconds(t)
    return Time(sec=ns // NS_PER_S, nanosec=ns % NS_PER_S)


def stamp_to_nanoseconds(stamp: Time) -> int:
    """builtin_interfaces/Time -> integer nanoseconds."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def stamp_to_seconds(stamp: Time) -> float:
    """builtin_interfaces/Time -> float seconds."""
    return stamp.sec + stamp.nanosec / NS_PER_S


def opens_period(stamp_ns: int, previous_ns: int | None, period_ns: int) -> bool:
    """Whether an estimate stamped `stamp_ns` opens its `period_ns` window of sim time.

    It does if the one before (`previous_ns`) was in an earlier window: a planner with that
    `reference_period` answers it (period <= 0: every estimate).
    """
    if period_ns <= 0 or previous_ns is None:
        return True
    return stamp_ns // period_ns != previous_ns // period_ns


def use_sim_time_overrides(use_sim_time: bool = True) -> list:
    """Parameter overrides that make a node follow /clock (for nodes built in tests)."""
    from rclpy.parameter import Parameter

    return [Parameter("use_sim_time", Parameter.Type.BOOL, use_sim_time)]
