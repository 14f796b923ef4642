"""Replay a recorded run (MCAP, ROS 2 profile) on ROS 2 with its original timing.

Republishes the recorded CDR bytes as they are (no deserialization) on their recorded topics and
types, paced by the recording's log times relative to its first message, or by the recorded
/clock when there is one (then nodes with use_sim_time follow the replayed clock). Reads walkman
recordings and rosbag2 MCAP files alike. Example:

    walkman replay runs/stand/run.mcap --rate 0.5 --topics /joint_states /imu --start 2 --end 5
"""

from __future__ import annotations

import argparse
import itertools
import logging
import math
import os
import queue
import signal
import struct
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from walkman_locomotion.recording import mcap_io
from walkman_msgs_py import dds
from walkman_msgs_py import topics as contract

log = logging.getLogger(__name__)

CLOCK_TOPIC = "/clock"
TIMELINES = ("auto", "log", "clock")
READ_AHEAD = 20_000  # messages decoded ahead of the schedule (a 1 MB chunk holds ~3000)
_END = object()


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


def clock_ns(data: bytes) -> int:
    """The builtin_interfaces/Time that leads a CDR payload [ns] (no type support needed).

    That is the time of a rosgraph_msgs/Clock and the header stamp of a stamped message.
    """
    endian = "<" if data[1] == 1 else ">"  # CDR encapsulation: 0x0001 little, 0x0000 big endian
    sec, nanosec = struct.unpack_from(endian + "iI", data, 4)
    return sec * 1_000_000_000 + nanosec


def _clock_first(messages: Iterable[mcap_io.RawMessage]) -> Iterator[mcap_io.RawMessage]:
    """Messages with /clock moved first among those of equal log time.

    Walkman recordings log a message at its stamp, so /clock t_k and the sensors stamped t_k tie;
    the bridge publishes /clock first and so does the replay.
    """
    for _, group in itertools.groupby(messages, key=lambda raw: raw.log_time):
        batch = list(group)
        if len(batch) > 1:
            batch.sort(key=lambda raw: raw.topic != CLOCK_TOPIC)  # stable: the rest keep file order
        yield from batch


def schedule(
    messages: Iterable[mcap_io.RawMessage], use_clock: bool
) -> Iterator[tuple[float, mcap_io.RawMessage]]:
    """Due times of messages, relative to the first one [s].

    Args:
        messages: messages in log-time order.
        use_clock: pace by the recorded /clock: a message is due at the latest clock value at or
            before it (messages before the first clock go out at once); else by log times.

    Yields:
        (due time from the start [s], message), due times non-decreasing. With `use_clock`, /clock
        comes first among messages of equal log time.
    """
    first: int | None = None
    now = 0  # [ns] from `first`
    for raw in _clock_first(messages) if use_clock else messages:
        if use_clock:
            if raw.topic == CLOCK_TOPIC:
                t = clock_ns(raw.data)
                first = t if first is None else first
                now = max(now, t - first)  # a clock jumping back (reset) does not rewind the pacing
        else:
            first = raw.log_time if first is None else first
            now = raw.log_time - first
        yield now * 1e-9, raw


def read_ahead(items: Iterator[Any], depth: int = READ_AHEAD) -> Iterator[Any]:
    """`items`, read by a background thread up to `depth` ahead of the consumer.

    Opening an MCAP chunk (zstd + record parsing) takes ~10 ms per MB; done inline, it delays the
    messages due meanwhile. The thread keeps the file work off the pacing loop; it is filled
    before the first item is returned, and an exception of `items` is raised to the consumer.
    """
    buffer: queue.Queue[Any] = queue.Queue(maxsize=depth)
    stop = threading.Event()

    def fill() -> None:
        try:
            for item in items:
                while not stop.is_set():
                    try:
                        buffer.put(item, timeout=0.1)
                        break
                    except queue.Full:
                        continue
                if stop.is_set():
                    return
            buffer.put(_END)
        except BaseException as exc:  # noqa: BLE001 - handed to the consumer
            buffer.put(exc)

    thread = threading.Thread(target=fill, name="replay-read-ahead", daemon=True)
    thread.start()
    while thread.is_alive() and not buffer.full():
        time.sleep(0.005)  # pre-fill: the schedule starts with `depth` messages in hand
    try:
        while (item := buffer.get()) is not _END:
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        stop.set()


def _default_qos() -> Any:
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=10,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


def qos_for_topic(name: str) -> Any:
    """Writer QoS of a topic: the graph's own writers' when known (a deep history, so a lagging
    recorder misses nothing, e.g. of /clock's keep-last-1), else reliable, keep last 10, volatile.
    """
    from walkman_msgs_py.qos import publisher_qos_for

    return publisher_qos_for(contract.TOPICS[name]) if name in contract.TOPICS else _default_qos()


def _is_latched(name: str) -> bool:
    return name in contract.TOPICS and contract.TOPICS[name].qos == contract.Qos.LATCHED


def _make_publishers(node: Any, types: dict[str, str], skipped: dict[str, str]) -> dict[str, Any]:
    """Publishers of topic -> type; topics whose type is not importable go to `skipped`."""
    publishers: dict[str, Any] = {}
    for name, type_name in types.items():
        try:
            cls = contract.message_class(type_name)
        except (ImportError, AttributeError, ValueError) as exc:
            skipped[name] = f"type {type_name!r} not importable ({exc})"
            log.warning("not replaying %s: %s", name, skipped[name])
            continue
        publishers[name] = node.create_publisher(cls, name, qos_for_topic(name))
    return publishers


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
        publishers = _make_publishers(node, {t: recorded[t].type for t in wanted}, stats.skipped)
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
        latched = [t for t in self.publishers if _is_latched(t)]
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


def build_parser() -> argparse.ArgumentParser:
    """The `walkman replay` argument parser."""
    parser = argparse.ArgumentParser(
        prog="walkman replay",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add = parser.add_argument
    add(
        "mcap",
        type=Path,
        help="recording to replay: a .mcap file (walkman or rosbag2) or a rosbag2 bag directory",
    )
    add("--rate", type=float, default=1.0, help="speed factor (default 1)")
    add("--topics", nargs="+", metavar="TOPIC", help="only these topics (default: all)")
    add("--loop", action="store_true", help="start again at the end until Ctrl-C")
    add("--start", type=float, metavar="S", help="start S seconds after the first message")
    add("--end", type=float, metavar="E", help="stop E seconds after the first message")
    add(
        "--timeline",
        choices=TIMELINES,
        default="auto",
        help="pace by log times or by the recorded /clock (auto: clock when recorded)",
    )
    add("--no-clock", action="store_true", help="do not republish the recorded /clock")
    add("--delay", type=float, default=0.5, help="wait before the first message [s] (discovery)")
    add(
        "--wait-for",
        nargs="+",
        default=[],
        metavar="TOPIC",
        help="wait until these topics have subscribers before starting",
    )
    add(
        "--subscribers",
        type=int,
        default=1,
        metavar="N",
        help="with --wait-for: subscribers each topic needs (default 1)",
    )
    return parser


def options_from_args(args: argparse.Namespace) -> ReplayOptions:
    """ReplayOptions from parsed `walkman replay` arguments."""
    return ReplayOptions(
        rate=args.rate,
        topics=tuple(args.topics) if args.topics else None,
        loop=args.loop,
        start=args.start,
        end=args.end,
        timeline=args.timeline,
        clock=not args.no_clock,
        delay=args.delay,
        wait_for=tuple(args.wait_for),
        subscribers=args.subscribers,
    )


def _print_progress(offset: float, stats: ReplayStats) -> None:
    print(f"  t={offset:8.2f} s  {sum(stats.counts.values()):8d} messages", flush=True)


def recording_file(path: Path) -> Path:
    """The .mcap to replay: `path` itself, or the one .mcap of a rosbag2 bag directory (or run dir).

    Raises:
        ValueError: no such file, or a directory without exactly one .mcap file.
    """
    if path.is_dir():
        files = sorted(path.glob("*.mcap"))
        if len(files) != 1:
            raise ValueError(f"{path}: a bag directory with one .mcap expected, found {len(files)}")
        return files[0]
    if not path.is_file():
        raise ValueError(f"no such file: {path}")
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """Run `walkman replay` (argv without the program name; ROS arguments after --ros-args)."""
    import rclpy
    from rclpy.utilities import remove_ros_args

    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(remove_ros_args(["walkman-replay", *argv])[1:])
    try:
        options = options_from_args(args)
        args.mcap = recording_file(args.mcap)
    except ValueError as exc:
        print(f"walkman replay: error: {exc}", file=sys.stderr)
        return 2
    from rclpy.signals import SignalHandlerOptions

    # Ctrl-C / SIGTERM raise KeyboardInterrupt here, not rclpy's context shutdown (a publish on a
    # shut-down context raises RCLError); set explicitly: started as `cmd &` from a
    # non-interactive shell, the process inherits SIGINT ignored.
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.default_int_handler)
    os.environ.update(dds.environment())  # the graph's Fast DDS profile (before the participant)
    rclpy.init(args=["walkman-replay", *argv], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("walkman_replay")
    try:
        replayer = Replayer(node, args.mcap, options)
        for name, reason in replayer.stats.skipped.items():
            print(f"skipping {name}: {reason}", flush=True)
        looping = ", looping" if options.loop else ""
        print(
            f"replaying {args.mcap}: {len(replayer.publishers)} topics, rate {options.rate:g}"
            f"{looping} (Ctrl-C stops)",
            flush=True,
        )
        stats = replayer.run(_print_progress)
        time.sleep(0.2)  # let reliable writers deliver the last messages before the node goes away
        topic, at = stats.late_at
        print(
            f"done: {sum(stats.counts.values())} messages in {stats.duration:.2f} s "
            f"(latest {stats.max_lateness * 1e3:.1f} ms behind schedule, {topic} due at "
            f"{at:.3f} s; longest publish {stats.max_publish * 1e3:.1f} ms; CPU "
            f"{stats.cpu:.2f} s)",
            flush=True,
        )
        if options.paced and stats.cpu_bound():
            print(
                f"{CPU_BOUND_NOTICE}: {stats.cpu / stats.duration:.0%} of a core; this "
                f"machine cannot publish these topics at rate {options.rate:g} (try a lower "
                "--rate or fewer --topics)",
                flush=True,
            )
    except ValueError as exc:
        print(f"walkman replay: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("stopped", flush=True)
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
