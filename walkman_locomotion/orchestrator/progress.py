"""The orchestrator's terminal output: node lines prefixed by node name, progress on one line.

The sim bridge logs `PROGRESS sim_time=<s> rtf=<x>`; those lines update the progress line (sim
time, real-time factor, wall time) instead of being shown; its final `SIMSTATS` line gives the
loop's real-time factor (`loop_durations`). Without them the wall time is shown.
On a terminal the progress line is redrawn in place; otherwise it is printed every few seconds.
"""

from __future__ import annotations

import re
import sys
import threading
import time
from pathlib import Path
from typing import IO

PROGRESS = re.compile(r"PROGRESS sim_time=([-+0-9.eE]+) rtf=([-+0-9.eEnaif]+)")
TICKSTATS = re.compile(r"TICKSTATS node=(\S+) median_us=(\S+) p99_us=(\S+) n=(\d+)")
SIMSTATS = re.compile(r"SIMSTATS sim_s=([-+0-9.eE]+) wall_s=([-+0-9.eE]+)")


def loop_durations(log: Path) -> dict[str, float]:
    """{'loop_sim_duration', 'loop_wall_duration'} [s] from the sim bridge's SIMSTATS log line.

    The simulation loop alone, from the first answered state to the last tick: the real-time
    factor of the run without its start-up and exit. Empty when the log has no such line.
    """
    text = log.read_text(errors="replace") if log.is_file() else ""
    found = SIMSTATS.findall(text)
    if not found:
        return {}
    sim, wall = found[-1]
    return {"loop_sim_duration": float(sim), "loop_wall_duration": float(wall)}


def parse_progress(line: str) -> tuple[float, float] | None:
    """(sim_time [s], real-time factor) of a PROGRESS line, else None."""
    m = PROGRESS.search(line)
    return (float(m.group(1)), float(m.group(2))) if m else None


class Console:
    """Thread-safe sink for node output lines (called from the log reader threads)."""

    def __init__(
        self,
        stream: IO[str] | None = None,
        duration: float | None = None,
        quiet: bool = False,
        plain_period: float = 5.0,
    ) -> None:
        """Build it (see the class docstring)."""
        out = stream if stream is not None else sys.stderr
        self._stream = out
        self._tty = hasattr(out, "isatty") and out.isatty()
        self._duration = duration
        self._quiet = quiet
        self._plain_period = plain_period
        self._lock = threading.Lock()
        self._t0 = time.monotonic()
        self._last_plain = 0.0
        self._progress: tuple[float, float] | None = None
        self._drawn = False

    def line(self, node: str, text: str) -> None:
        """Show one output line of `node` (PROGRESS lines update the progress line instead)."""
        progress = parse_progress(text)
        with self._lock:
            if progress is not None:
                self._progress = progress
                self._draw()
                return
            if self._quiet and not any(
                w in text for w in ("[ERROR]", "[FATAL]", "[WARN", "Traceback")
            ):
                return
            self._clear()
            self._stream.write(f"[{node}] {text}\n")
            self._draw()

    @property
    def sim_time(self) -> float | None:
        """The last sim time the bridge reported (PROGRESS) [s], None before the first."""
        with self._lock:
            return None if self._progress is None else self._progress[0]

    def status(self) -> str:
        """The progress text: sim time / duration, real-time factor, wall time."""
        wall = time.monotonic() - self._t0
        if self._progress is None:
            return f"wall {wall:6.1f} s"
        sim, rtf = self._progress
        total = f"/{self._duration:.2f}" if self._duration else ""
        return f"sim {sim:7.3f}{total} s  rtf {rtf:5.2f}  wall {wall:6.1f} s"

    def tick(self) -> None:
        """Refresh the progress line (call periodically)."""
        with self._lock:
            self._draw()

    def message(self, text: str) -> None:
        """An orchestrator message (on its own line)."""
        with self._lock:
            self._clear()
            self._stream.write(text + "\n")
            self._draw()

    def close(self) -> None:
        """End the progress line."""
        with self._lock:
            if self._tty and self._drawn:
                self._stream.write("\r\033[K" + self.status() + "\n")
            self._drawn = False
            self._stream.flush()

    def _clear(self) -> None:
        if self._tty and self._drawn:
            self._stream.write("\r\033[K")
            self._drawn = False

    def _draw(self) -> None:
        if self._tty:
            self._stream.write("\r\033[K" + self.status())
            self._drawn = True
            self._stream.flush()
        elif time.monotonic() - self._last_plain >= self._plain_period:
            self._last_plain = time.monotonic()
            self._stream.write(f"[walkman] {self.status()}\n")
            self._stream.flush()
