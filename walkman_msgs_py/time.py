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


def use_sim_time_overrides(use_sim_time: bool = True) -> list:
    """Parameter overrides that make a node follow /clock (for nodes built in tests)."""
    from rclpy.parameter import Parameter

    return [Parameter("use_sim_time", Parameter.Type.BOOL, use_sim_time)]
