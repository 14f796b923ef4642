"""Bookkeeping of the bridge loop: the command to apply, the realtime watchdog, the progress line.

Pure Python (no rclpy), so the node stays a thin adapter and this logic is unit-tested alone.
Times are wall seconds from `time.monotonic()`, passed in by the caller.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from walkman_msgs_py.records import JointCommandRecord
from walkman_msgs_py.validation import JointCommandValidator
from walkman_sim_bridge.ros_messages import newest_valid_command


class CommandWatchdog:
    """Realtime safety: damping mode when no good command came for `timeout` wall seconds.

    Attributes:
        timeout: [s].
        damping: True while in damping mode.
    """

    timeout: float
    damping: bool

    def __init__(self, timeout: float, now: float) -> None:
        """Start the timer at `now` [s], not in damping mode."""
        self._last_good = now
        self.timeout = timeout
        self.damping = False

    def restart(self, now: float) -> None:
        """Restart the timer (e.g. when the loop starts after the start-up handshake)."""
        self._last_good = now

    def update(self, good_command: bool, now: float) -> str | None:
        """Account for one tick; on a damping-mode transition, the line to log (else None).

        Args:
            good_command: a valid command arrived since the last tick.
            now: wall time [s].
        """
        if good_command:
            self._last_good = now
        late = now - self._last_good > self.timeout
        if self.damping and not late:
            self.damping = False
            return "commands resumed: leaving damping mode"
        if not self.damping and late:
            self.damping = True
            return f"no valid /joint_command for {self.timeout} s: damping mode"
        return None


class ProgressMeter:
    """`PROGRESS sim_time=<s> rtf=<x>` once per wall `period` (the orchestrator parses it)."""

    def __init__(self, now: float, sim_time: float, period: float = 1.0) -> None:
        """Start measuring at wall time `now` [s] and simulation time `sim_time` [s]."""
        self._wall, self._sim, self._period = now, sim_time, period
        self._start = self._last = (now, sim_time)

    def restart(self, now: float, sim_time: float) -> None:
        """Measure from here (after the start-up handshake)."""
        self._wall, self._sim = now, sim_time
        self._start = self._last = (now, sim_time)

    def summary(self) -> str:
        """`SIMSTATS sim_s=<s> wall_s=<s> rtf=<x>`: the loop from the restart to the last update.

        The real-time factor of the simulation loop, start-up and exit (the readers' acks) left
        out; the orchestrator puts it in the run's summary.
        """
        (w0, s0), (w1, s1) = self._start, self._last
        rtf = (s1 - s0) / (w1 - w0) if w1 > w0 else float("nan")
        return f"SIMSTATS sim_s={s1 - s0:.4f} wall_s={w1 - w0:.4f} rtf={rtf:.3f}"

    def update(self, now: float, sim_time: float) -> str | None:
        """The progress line if a period passed (rtf = sim time / wall time over it), else None."""
        self._last = (now, sim_time)
        elapsed = now - self._wall
        if elapsed < self._period:
            return None
        rtf = (sim_time - self._sim) / elapsed
        self._wall, self._sim = now, sim_time
        return f"PROGRESS sim_time={sim_time:.3f} rtf={rtf:.3f}"


class CommandSelector:
    """Which command a tick applies: the newest valid of those received, else hold, else damping.

    Holding (None: the simulator keeps the last command) once a valid command came; damping
    while none ever did. Pure bookkeeping: the caller logs the rejections.
    """

    def __init__(
        self,
        validate: JointCommandValidator,
        damping: Callable[[], JointCommandRecord],
    ) -> None:
        """`validate`: the driver's validator; `damping()`: the damping command of now."""
        self._validate, self.damping = validate, damping
        self._good: JointCommandRecord | None = None

    def select(self, msgs: list[Any]) -> tuple[JointCommandRecord | None, bool, list[str]]:
        """(command to apply, any valid, rejection messages) of the commands `msgs` received."""
        good, errors = newest_valid_command(msgs, self._validate)
        if good is not None:
            self._good = good
            return good, True, errors
        return (self.damping() if msgs and self._good is None else None), False, errors
