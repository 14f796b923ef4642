"""What the machine's CPUs did over a window, from /proc/stat: was there CPU left to give?

Wall-clock checks (a driver's tick rate, a replay's pace) judge the process under test only when the
machine had CPU time to spare. On a VM the hypervisor can take it (steal), and other work can fill
every core; the load average sees neither soon enough (a 1-minute mean). A slow process leaves a
core idle on a 2-core machine; a starved one does not.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

STAT = Path("/proc/stat")
MIN_IDLE = 0.05  # below: every core busy, the process under test had to wait for one
MAX_STEAL = 0.10  # above: the hypervisor took a tenth of the machine


def cpu_times() -> tuple[float, ...] | None:
    """The aggregate `cpu` line of /proc/stat (jiffies), None where there is none."""
    try:
        fields = STAT.read_text().split("\n", 1)[0].split()
    except OSError:
        return None
    return tuple(float(f) for f in fields[1:]) if fields and fields[0] == "cpu" else None


@dataclasses.dataclass(frozen=True)
class CpuShare:
    """Fractions of all CPUs' time over a window."""

    idle: float  # idle + iowait
    steal: float  # taken by the hypervisor
    seconds: float

    @property
    def starved(self) -> bool:
        return self.idle < MIN_IDLE or self.steal > MAX_STEAL

    def __str__(self) -> str:
        return (
            f"CPUs {100 * (1 - self.idle):.0f} % busy, {100 * self.steal:.0f} % stolen "
            f"over {self.seconds:.1f} s"
        )


class CpuWindow:
    """`with CpuWindow() as w: ...` then `w.share` (None where /proc/stat is not readable)."""

    def __init__(self) -> None:
        self.share: CpuShare | None = None
        self._start: tuple[float, ...] | None = None
        self._t0 = 0.0

    def __enter__(self) -> CpuWindow:
        self._start, self._t0 = cpu_times(), time.monotonic()
        return self

    def __exit__(self, *exc: object) -> None:
        end = cpu_times()
        if self._start is None or end is None:
            return
        delta = [b - a for a, b in zip(self._start, end, strict=True)]
        total = sum(delta[:8])  # user nice system idle iowait irq softirq steal (guest is in user)
        if total <= 0:
            return
        steal = delta[7] if len(delta) > 7 else 0.0
        self.share = CpuShare(
            (delta[3] + delta[4]) / total, steal / total, time.monotonic() - self._t0
        )
