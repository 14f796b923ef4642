"""`Replayer`: publishes one MCAP file's messages from an rclpy node on their recorded schedule."""

from __future__ import annotations

import itertools
import logging
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from walkman_locomotion.recording import mcap_io
from walkman_locomotion.tools.replay.options import CLOCK_TOPIC, ReplayOptions, ReplayStats
from walkman_locomotion.tools.replay.publishers import is_latched, make_publishers
from walkman_locomotion.tools.replay.stream import read_ahead, schedule

log = logging.getLogger(__name__)


class Replayer:
    """Publishes the messages of one MCAP file from an rclpy node, on their recorded schedule.

    Attributes:
        path: the file.
        options: the replay options.
        publishers: topic -> rclpy publisher of the topics that are republished.
        last_log_time: recorded log time of the latest published message [ns] (read by rerun).
        stats: counts and timing of the replay so far.
        gate: called with each message just before it is published (may block: lockstep).
    """

    def __init__(
        self,
        node: Any,
        path: str | Path,
        options: ReplayOptions,
        gate: Callable[[mcap_io.RawMessage], None] | None = None,
    ) -> None:
        """Create one publisher per republished topic (types from the file's schemas).

        Raises:
            ValueError: a requested topic is not in the file, or the options do not fit it.
        """
        recorded = mcap_io.topics(path)
        wanted = (
            [t for t, info in recorded.items() if info.count]
            if options.topics is None
            else list(options.topics)
        )
        missing = [t for t in wanted if t not in recorded]
        if missing:
            raise ValueError(f"topics {missing} are not in {path}; recorded: {sorted(recorded)}")
        if options.clock and recorded.get(CLOCK_TOPIC) and CLOCK_TOPIC not in wanted:
            wanted.append(CLOCK_TOPIC)
        unknown = [t for t in options.wait_for if t not in wanted]
        if unknown:
            raise ValueError(f"--wait-for topics {unknown} are not replayed; replayed: {wanted}")
        auto_clock = options.timeline == "auto" and CLOCK_TOPIC in recorded
        use_clock = options.timeline == "clock" or auto_clock
        if use_clock and CLOCK_TOPIC not in recorded:
            raise ValueError(f"timeline 'clock' asked but {path} has no {CLOCK_TOPIC}")
        stats = ReplayStats()
        publishers = make_publishers(node, {t: recorded[t].type for t in wanted}, stats.skipped)
        first, _ = mcap_io.time_range(path)
        self.path = Path(path)
        self.options = options
        self.publishers = publishers
        self.last_log_time = first
        self.stats = stats
        self.gate = gate
        self._node = node
        self._first = first
        self._use_clock = use_clock

    def _window(self) -> tuple[int | None, int | None]:
        o = self.options
        start = None if o.start is None else self._first + int(o.start * 1e9)
        end = None if o.end is None else self._first + int(o.end * 1e9)
        return start, end

    def _latched_before(self, start: int | None) -> list[mcap_io.RawMessage]:
        """The last message before `start` of each latched topic (late joiners expect it)."""
        latched = [t for t in self.publishers if is_latched(t)]
        if start is None or not latched:
            return []
        last = {raw.topic: raw for raw in mcap_io.iter_raw(self.path, latched, end=start)}
        return list(last.values())

    def wait_for_subscribers(self) -> bool:
        """Wait until the `options.wait_for` publishers have matched enough subscriptions.

        Counts matched subscriptions of our own publishers (not graph entries): discovery of a
        remote reader can take seconds, and messages sent before it are lost to it.

        Returns:
            False on timeout (logged), else True.
        """
        deadline = time.monotonic() + self.options.wait_timeout
        waited = [self.publishers[t] for t in self.options.wait_for if t in self.publishers]
        while time.monotonic() < deadline:
            if all(p.get_subscription_count() >= self.options.subscribers for p in waited):
                return True
            time.sleep(0.02)
        log.warning(
            "timed out after %.0f s waiting for %d subscriber(s) on %s",
            self.options.wait_timeout,
            self.options.subscribers,
            list(self.options.wait_for),
        )
        return False

    def _one_pass(self, progress: Callable[[float, ReplayStats], None] | None) -> None:
        start, end = self._window()
        read = set(self.publishers) | ({CLOCK_TOPIC} if self._use_clock else set())
        prelude = ((0.0, raw) for raw in self._latched_before(start))
        timed = schedule(mcap_io.iter_raw(self.path, sorted(read), start, end), self._use_clock)
        # streamed (long runs do not fit in memory), read ahead by a thread
        items = read_ahead(itertools.chain(prelude, timed))
        head = next(items, None)
        if head is None:
            return
        t0, cpu0 = time.monotonic(), time.process_time()
        next_progress = t0 + 1.0
        for offset, raw in itertools.chain([head], items):
            due = t0 + offset / self.options.rate
            while (now := time.monotonic()) < due and self.options.paced:
                time.sleep(min(due - now, 0.1))
            publisher = self.publishers.get(raw.topic)
            if publisher is None:
                continue  # /clock read for pacing only
            if self.gate is not None:
                self.gate(raw)
            before = time.monotonic()
            publisher.publish(raw.data)
            stats = self.stats
            stats.max_publish = max(stats.max_publish, time.monotonic() - before)
            self.last_log_time = raw.log_time
            stats.counts[raw.topic] = stats.counts.get(raw.topic, 0) + 1
            if self.options.paced and now - due > stats.max_lateness:
                stats.max_lateness, stats.late_at = now - due, (raw.topic, offset)
            if progress is not None and now >= next_progress:
                next_progress = now + 1.0
                progress(offset, self.stats)
        self.stats.duration += time.monotonic() - t0
        self.stats.cpu += time.process_time() - cpu0

    def run(self, progress: Callable[[float, ReplayStats], None] | None = None) -> ReplayStats:
        """Replay the file (again and again with `loop`, until KeyboardInterrupt).

        Args:
            progress: called about once per second with (recorded time reached [s], stats).

        Returns:
            The replay statistics.
        """
        if self.options.wait_for:
            self.wait_for_subscribers()
        time.sleep(self.options.delay)
        pacing = f"rate {self.options.rate:g}" if self.options.paced else "unpaced, gated"
        timeline = "clock" if self._use_clock else "log"
        log.info("replaying %s (%s timeline, %s)", self.path, timeline, pacing)
        switch = sys.getswitchinterval()
        sys.setswitchinterval(2e-4)  # the read-ahead thread yields the GIL to the pacing loop soon
        try:
            self._one_pass(progress)
            while self.options.loop:
                self._one_pass(progress)
        finally:
            sys.setswitchinterval(switch)
        return self.stats
