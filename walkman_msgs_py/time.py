"""Stamps <-> nanoseconds and float seconds, the only place they convert (STYLE P4).

Message stamps (rclpy messages, or messages decoded from a recording by mcap_ros2) convert here;
stamps inside serialized (CDR) bytes convert in `walkman_msgs_py.cdr` through the same
`NS_PER_S`. Integer nanoseconds are exact; float seconds are `sec + nanosec / NS_PER_S`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from builtin_interfaces.msg import Time

if TYPE_CHECKING:
    from rclpy.parameter import Parameter

NS_PER_S = 1_000_000_000


def seconds_to_nanoseconds(t: float) -> int:
    """Float seconds -> integer nanoseconds, rounded to the nearest nanosecond."""
    return int(round(t * NS_PER_S))


def nanoseconds_to_sec_nanosec(ns: int) -> tuple[int, int]:
    """Integer nanoseconds -> (sec, nanosec) of a builtin_interfaces/Time (nanosec in [0, 1e9))."""
    return divmod(int(ns), NS_PER_S)


def nanoseconds_to_stamp_fields(ns: int) -> dict[str, int]:
    """Integer nanoseconds -> {"sec", "nanosec"}: a Time for mcap_ros2's dictionary encoder."""
    sec, nanosec = nanoseconds_to_sec_nanosec(ns)
    return {"sec": sec, "nanosec": nanosec}


def seconds_to_stamp(t: float) -> Time:
    """Float seconds -> builtin_interfaces/Time (exact for any whole number of nanoseconds)."""
    sec, nanosec = nanoseconds_to_sec_nanosec(seconds_to_nanoseconds(t))
    return Time(sec=sec, nanosec=nanosec)


def stamp_to_nanoseconds(stamp: Any) -> int:
    """builtin_interfaces/Time (an rclpy or a decoded message: `sec`, `nanosec`) -> nanoseconds."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def stamp_to_seconds(stamp: Any) -> float:
    """builtin_interfaces/Time (an rclpy or a decoded message: `sec`, `nanosec`) -> seconds."""
    seconds: float = stamp.sec + stamp.nanosec / NS_PER_S
    return seconds


def message_stamp_nanoseconds(msg: Any) -> int | None:
    """`header.stamp` of a message (rclpy or decoded) [ns], else a rosgraph_msgs/Clock's `clock`.

    None when it has neither.
    """
    stamp = getattr(getattr(msg, "header", None), "stamp", None)
    if stamp is None:
        stamp = getattr(msg, "clock", None)
    if stamp is None or not hasattr(stamp, "sec"):
        return None
    return stamp_to_nanoseconds(stamp)


def opens_period(stamp_ns: int, previous_ns: int | None, period_ns: int) -> bool:
    """Whether an estimate stamped `stamp_ns` opens its `period_ns` window of sim time.

    It does if the one before (`previous_ns`) was in an earlier window: a planner with that
    `reference_period` answers it (period <= 0: every estimate).
    """
    if period_ns <= 0 or previous_ns is None:
        return True
    return stamp_ns // period_ns != previous_ns // period_ns


def use_sim_time_overrides(use_sim_time: bool = True) -> list[Parameter]:
    """Parameter overrides that make a node follow /clock (for nodes built in tests)."""
    from rclpy.parameter import Parameter

    # rclpy's Parameter constructor is unannotated
    return [Parameter("use_sim_time", Parameter.Type.BOOL, use_sim_time)]  # type: ignore[no-untyped-call]
