"""Assemble one tick's sensor messages, which arrive on separate topics, into SensorReadings.

Exact-stamp matching (like message_filters' ExactTime): the driver stamps every message of a tick
with the same time, so a tick is complete when joint states, IMU and both F/T wrenches (and ground
truth, if expected) of one stamp are in. Older incomplete ticks are dropped.
"""

from __future__ import annotations

from typing import Any

from walkman_msgs_py.records import (
    GroundTruthRecord,
    ImuRecord,
    JointStateRecord,
    SensorReadings,
    WrenchRecord,
)
from walkman_msgs_py.time import seconds_to_nanoseconds

_PARTS = ("joints", "imu", "ft_left", "ft_right")


class StateAssembler:
    """Collects per-stamp parts and returns SensorReadings when a stamp is complete."""

    def __init__(self, expect_ground_truth: bool = False, max_pending: int = 20) -> None:
        """Wait for ground truth too if asked; keep at most `max_pending` incomplete stamps."""
        self._parts = _PARTS + (("ground_truth",) if expect_ground_truth else ())
        self._pending: dict[int, dict[str, Any]] = {}  # stamp [ns] -> part name -> record
        self._max_pending = max_pending
        self._last_completed = -1

    @property
    def pending(self) -> bool:
        """Whether a tick newer than the last completed one has some of its parts."""
        return bool(self._pending)

    def _add(self, key: str, t: float, rec: Any) -> SensorReadings | None:
        stamp = seconds_to_nanoseconds(t)
        if stamp < self._last_completed:  # a repeat of the last stamp is answered again: a driver
            return None  # re-publishes its initial state until an answer reaches it (start-up)
        parts = self._pending.setdefault(stamp, {})
        parts[key] = rec
        if len(parts) < len(self._parts):
            if len(self._pending) > self._max_pending:
                del self._pending[min(self._pending)]
            return None
        for old in [s for s in self._pending if s <= stamp]:  # older ticks can no longer complete
            del self._pending[old]
        self._last_completed = stamp
        return SensorReadings(
            t=t, ground_truth=parts.get("ground_truth"), **{k: parts[k] for k in _PARTS}
        )

    def add_joint_state(self, rec: JointStateRecord) -> SensorReadings | None:
        """Add encoders; returns the tick's readings if now complete."""
        return self._add("joints", rec.t, rec)

    def add_imu(self, rec: ImuRecord) -> SensorReadings | None:
        """Add the IMU reading."""
        return self._add("imu", rec.t, rec)

    def add_wrench(self, side: int, rec: WrenchRecord) -> SensorReadings | None:
        """Add a foot F/T reading (side: records.LEFT or records.RIGHT)."""
        return self._add(("ft_left", "ft_right")[side], rec.t, rec)

    def add_ground_truth(self, rec: GroundTruthRecord) -> SensorReadings | None:
        """Add simulator ground truth (only when constructed with expect_ground_truth)."""
        return self._add("ground_truth", rec.t, rec) if "ground_truth" in self._parts else None
