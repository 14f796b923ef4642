"""What to replay and how (`ReplayOptions`), and what a replay published (`ReplayStats`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

CLOCK_TOPIC = "/clock"
TIMELINES = ("auto", "log", "clock")


@dataclass(frozen=True)
class ReplayOptions:
    """What to replay and how.

    Attributes:
        rate: speed factor (2 = twice as fast) [-], > 0.
        topics: topics to republish (None: all recorded); /clock is added when `clock` is set.
        loop: start again at the end, until interrupted.
        start: replay from this time after the first message [s] (None: from the beginning).
        end: stop at this time after the first message [s] (None: to the end).
        timeline: 'log' paces by log times, 'clock' by the recorded /clock, 'auto' = 'clock' when
            /clock is recorded.
        clock: republish /clock when recorded, even if `topics` does not list it.
        delay: wait before the first message, for discovery [s].
        wait_for: republished topics whose publishers must be matched with `subscribers`
            subscriptions before starting (waits up to `wait_timeout`).
        subscribers: how many matched subscriptions each `wait_for` topic needs.
        wait_timeout: how long to wait for `wait_for` [s].
        paced: keep the recorded timing; False publishes as fast as the Replayer's `gate` lets it
            (rerun's lockstep mode).
    """

    rate: float = 1.0
    topics: tuple[str, ...] | None = None
    loop: bool = False
    start: float | None = None
    end: float | None = None
    timeline: str = "auto"
    clock: bool = True
    delay: float = 0.5
    wait_for: tuple[str, ...] = ()
    subscribers: int = 1
    wait_timeout: float = 20.0
    paced: bool = True

    def __post_init__(self) -> None:
        """Validate the options."""
        if not (self.rate > 0 and math.isfinite(self.rate)):
            raise ValueError(f"rate must be a finite number > 0, got {self.rate}")
        if self.timeline not in TIMELINES:
            raise ValueError(f"timeline must be one of {TIMELINES}, got {self.timeline!r}")
        if self.start is not None and self.end is not None and self.end <= self.start:
            raise ValueError(f"end ({self.end} s) must be after start ({self.start} s)")


CPU_BOUND_SHARE = 0.8  # [-] of a core: a replay using this much could not go faster
CPU_BOUND_LATENESS = 5e-3  # [s] behind schedule by more than this: worth saying why
CPU_BOUND_NOTICE = "behind schedule, CPU-bound"  # leads the line that says so (tests read it)


@dataclass
class ReplayStats:
    """What a replay published.

    Attributes:
        counts: topic -> messages published.
        duration: wall time of the replay, without the start-up delay [s].
        max_lateness: the latest a message went out after its due time [s].
        late_at: (topic, due time from the start [s]) of that message.
        max_publish: the longest a single publish call took [s] (the middleware's share).
        skipped: topic -> reason, for recorded topics that could not be republished.
        cpu: CPU time of the process over `duration` [s] (every thread: reading ahead,
            publishing, the middleware's).
    """

    counts: dict[str, int] = field(default_factory=dict)
    duration: float = 0.0
    max_lateness: float = 0.0
    late_at: tuple[str, float] = ("", 0.0)
    max_publish: float = 0.0
    skipped: dict[str, str] = field(default_factory=dict)
    cpu: float = 0.0

    def cpu_bound(self) -> bool:
        """Behind schedule by more than CPU_BOUND_LATENESS, using CPU_BOUND_SHARE of a core or more.

        The machine could not publish that much that fast: a matter of rate or topics, not pacing.
        """
        busy = self.cpu >= CPU_BOUND_SHARE * self.duration > 0.0
        return self.max_lateness > CPU_BOUND_LATENESS and busy
