"""The recorder's MCAP side: serialized CDR messages in, a chunked ROS 2 MCAP file out (no rclpy).

Timestamps (a deliberate choice, so that replay is sim-time true): an MCAP message's `log_time`
and `publish_time` are the message's own header stamp when its type starts with a
std_msgs/Header (or is a builtin_interfaces/Time, like /clock), read straight from the CDR bytes;
otherwise the latest /clock time seen when it was received. Receive wall time is not stored.
An unstamped message received before the first /clock (DDS orders no two topics: the first /clock
may still be in repair when a topic published after it arrives) takes that /clock's time, not 0:
the writer waits for it (a graph with no /clock: at 0, after `PRE_CLOCK_HOLD` messages).

`append` only enqueues (it runs in the subscription callback of every 1 kHz topic); a writer
thread drains the queue into the file. Chunks (`chunk_size`, zstd) make a killed run readable up to
its last chunk; `close` finalizes (summary, index) and must run on every exit path.

With `journals` (recording/journal.py: what the graph's own nodes published at 1 kHz, written
by them), the received messages go to the recorder's own journal instead (the rest of the graph:
events, latched and 10 Hz topics) and `close` writes all journals merged in log-time order, the
tap fed in that order too. A recorder killed before has left the journals: `merge_journals`.

A `tap` (the `TfWriter`: /tf, /tf_static, /markers for Foxglove) sees, in the writer thread, the
messages of its input topics as they are written and returns messages to write into the same file,
with their own log times. The subscription callbacks never run it; a failing tap is logged and
the recording goes on.
"""

from __future__ import annotations

import collections
import contextlib
import heapq
import logging
import struct
import threading
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Protocol

from mcap.writer import CompressionType, Writer

from walkman_locomotion.recording.journal import JournalWriter, read_journal
from walkman_locomotion.recording.tf_writer import TfWriterConfig
from walkman_msgs_py import schemas
from walkman_msgs_py.cdr import stamp_ns
from walkman_msgs_py.errors import ContractError

log = logging.getLogger(__name__)
PRE_CLOCK_HOLD = 1000  # messages queued before a first /clock when the graph has none
_BEFORE_CLOCK = -1  # the queued clock time of a message received before the first /clock

_COMPRESSION = {
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
    "none": CompressionType.NONE,
}


@dataclass(frozen=True)
class RecorderConfig:
    """Recorder node parameters.

    Attributes:
        output: path of the MCAP file.
        chunk_size: [bytes] uncompressed chunk size; a killed run loses at most the open chunk.
        compression: 'zstd', 'lz4' or 'none'.
        discovery_period: [s] (wall) how often to look for topics not in the topic table.
        depth: subscription queue depth: 10 s at 1 kHz, so a recorder starved of CPU for a while
            (a loaded 2-core machine) loses nothing once the writer's samples are acknowledged.
        exclude: comma-separated topics never subscribed (never recorded, or journaled).
        journals: comma-separated journal files merged into the output at the end (journal.py).
        journal: with `journals`, the recorder's own journal: what it receives waits there.
        tf: what is computed for Foxglove (/tf, /tf_static, /markers; `tf.rate` 0 = nothing).
    """

    output: str = "run.mcap"
    chunk_size: int = 1024 * 1024
    compression: str = "zstd"
    discovery_period: float = 0.5
    depth: int = 10000
    exclude: str = ""
    journals: str = ""
    journal: str = ""
    tf: TfWriterConfig = field(default_factory=TfWriterConfig)

    def __post_init__(self) -> None:
        """Validate the fields."""
        if self.compression not in _COMPRESSION:
            raise ValueError(
                f"compression {self.compression!r}: expected one of {sorted(_COMPRESSION)}"
            )
        if self.chunk_size <= 0 or self.depth <= 0 or self.discovery_period <= 0:
            raise ValueError("chunk_size, depth and discovery_period must be > 0")


class Tap(Protocol):
    """Computes messages from recorded ones, in the writer thread (see the module docstring).

    Attributes:
        inputs: topics it reads.  outputs: topic -> ROS type of what it writes.
    """

    inputs: frozenset[str]
    outputs: dict[str, str]

    def feed(
        self, topic: str, log_ns: int, clock_ns: int, data: bytes
    ) -> Iterable[tuple[str, int, bytes]]:
        """One written message in (log time and latest /clock [ns]); (topic, log time, CDR) out."""
        ...


class McapRecorder:
    """Thread-safe MCAP writer for serialized messages.

    Attributes:
        path: output file.  counts: messages written per topic.  received: messages appended.
        journaled: messages merged from the journals.
        tap: computes more messages from the written ones (None: none).
    """

    def __init__(
        self,
        path: Path | str,
        chunk_size: int = 1024 * 1024,
        compression: str = "zstd",
        flush_period: float = 0.02,
        tap: Tap | None = None,
        journals: Sequence[Path | str] = (),
        own_journal: Path | str | None = None,
    ) -> None:
        """Build it (see the class docstring).

        `own_journal`: where appended messages wait for the merge when there are `journals`.
        """
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        stream: IO[bytes] = open(p, "wb")  # noqa: SIM115 - closed in close()
        writer = Writer(stream, chunk_size=chunk_size, compression=_COMPRESSION[compression])
        writer.start(profile="ros2", library="walkman recorder")
        self.path = p
        self.counts: dict[str, int] = {}
        self._stream = stream
        self._writer = writer
        self._lock = threading.Lock()
        self._queue: collections.deque[tuple[int, bytes, int]] = collections.deque()
        self._channels: dict[int, tuple[str, str, bool]] = {}  # id -> (topic, type, stamped)
        self._by_topic: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._clock_ns = 0
        self._clocked = False  # a /clock was seen (or none will be)
        self._first_clock_ns = 0
        self._held = 0  # messages queued before the first /clock
        self.received = 0
        self.journaled = 0
        self._journals = [Path(j) for j in journals]
        # with journals, what is appended is journaled too until `close` merges them all
        self._own = JournalWriter(own_journal) if journals and own_journal else None
        self._own_channels: dict[int, int] = {}  # recorder channel id -> own journal channel
        if self._own is not None:
            self._journals.insert(0, self._own.path)
        self.cpu_at_first: float | None = None  # process CPU time [s] at the first /clock
        self.writer_cpu = 0.0  # CPU time [s] of the writer thread
        self._closed = False
        self._stop = threading.Event()
        self._flush_period = flush_period
        self.tap = tap
        self._tap_inputs = tap.inputs if tap is not None else frozenset()
        self._tap_channels: dict[str, int] = {}
        self._tap_errors = 0
        self._thread = threading.Thread(target=self._run, name="mcap-writer", daemon=True)
        self._thread.start()

    def add_channel(self, topic: str, type_name: str) -> int:
        """Register `topic` of type `type_name` (schema from the installed .msg); returns its id.

        Raises:
            ContractError: the type's .msg files are not installed.
        """
        with self._lock:
            return self._register(topic, type_name)

    def _register(self, topic: str, type_name: str) -> int:
        """add_channel with the lock held."""
        text = schemas.schema_text(type_name)
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(
                type_name, "ros2msg", text.encode()
            )
        cid = self._writer.register_channel(topic, "cdr", self._schemas[type_name])
        self._channels[cid] = (topic, type_name, schemas.has_leading_stamp(type_name))
        self._by_topic[topic] = cid
        self.counts.setdefault(topic, 0)
        return cid

    def set_clock(self, data: bytes) -> None:
        """Note the time of a serialized rosgraph_msgs/Clock (used for unstamped messages)."""
        self._clock_ns = stamp_ns(data)
        if self.cpu_at_first is None:
            self.cpu_at_first = time.process_time()
        if not self._clocked:
            self._first_clock_ns = self._clock_ns
            self._clocked = True  # after the time: the writer thread reads them in this order

    def append(self, channel_id: int, data: bytes) -> None:
        """Queue one serialized message (cheap: safe at kHz rates in a subscription callback)."""
        if self._journals and self._own is None:
            raise RuntimeError("a recorder merging journals needs its own_journal to append")
        self.received += 1
        if not self._clocked:  # its time, if unstamped, is the first /clock's: the writer waits
            self._queue.append((channel_id, data, _BEFORE_CLOCK))
            self._held += 1
            if self._held >= PRE_CLOCK_HOLD:  # this graph has no /clock
                self._clocked = True
            return
        self._queue.append((channel_id, data, self._clock_ns))

    def _drain(self) -> None:
        with self._lock:
            while self._queue:
                cid, data, clock_ns = self._queue[0]
                if clock_ns == _BEFORE_CLOCK:
                    if not self._clocked:
                        break  # in order: what came after waits too
                    clock_ns = self._first_clock_ns
                self._queue.popleft()
                topic, type_name, stamped = self._channels[cid]
                try:
                    t = stamp_ns(data) if stamped else clock_ns
                except struct.error:
                    t = clock_ns
                if self._journals:
                    self._journal_own(cid, topic, type_name, t, data)
                    continue
                self._add(cid, topic, t, data)
                if topic in self._tap_inputs:
                    self._feed_tap(topic, t, clock_ns, data)
            self._stream.flush()  # a finished chunk reaches the OS at once: a SIGKILL keeps it

    def _add(self, cid: int, topic: str, t: int, data: bytes) -> None:
        n = self.counts[topic]
        self._writer.add_message(cid, log_time=t, data=data, publish_time=t, sequence=n)
        self.counts[topic] = n + 1

    def _journal_own(self, cid: int, topic: str, type_name: str, t: int, data: bytes) -> None:
        """Journal one received message for the merge (the lock is held)."""
        assert self._own is not None  # append checked
        own = self._own_channels.get(cid)
        if own is None:
            own = self._own_channels[cid] = self._own.channel(topic, type_name, stamped=False)
        self._own.write(own, data, log_time=t)

    def _journal_rows(self, path: Path) -> Iterator[tuple[int, int, bytes]]:
        """A journal's messages as (log time, channel, data), channels registered by topic."""
        try:
            for m in read_journal(path):
                cid = self._by_topic.get(m.topic)
                if cid is None:
                    cid = self._register(m.topic, m.type_name)
                yield m.log_time, cid, m.data
        except (OSError, ContractError, UnicodeDecodeError, KeyError) as e:
            log.error("journal %s: %s (merged up to here, kept)", path, e)
            return
        path.unlink()  # merged: run.mcap holds all of it

    def _merge(self) -> None:
        """Write the journals' messages in log-time order (the lock is held).

        The journals merged whole are removed.
        """
        if self._own is not None:
            self._own.close()
        clock_ns = 0
        sources = [self._journal_rows(p) for p in self._journals]
        if self._own is not None:  # in arrival order; small (the graph's events and plots)
            sources[0] = iter(sorted(sources[0], key=lambda r: r[0]))
        rows = heapq.merge(*sources, key=lambda r: r[0])
        for t, cid, data in rows:
            topic = self._channels[cid][0]
            if topic == "/clock":
                clock_ns = t
            self._add(cid, topic, t, data)
            self.journaled += 1
            if topic in self._tap_inputs:
                self._feed_tap(topic, t, clock_ns, data)
        self.journaled -= self._own.written if self._own is not None else 0  # the nodes' only
        for folder in {p.parent for p in self._journals}:
            with contextlib.suppress(OSError):  # not empty: a journal kept
                folder.rmdir()

    def _feed_tap(self, topic: str, t: int, clock_ns: int, data: bytes) -> None:
        """Write what the tap computes from one message (the lock is held)."""
        assert self.tap is not None
        try:
            for out_topic, out_t, out_data in self.tap.feed(topic, t, clock_ns, data):
                cid = self._tap_channels.get(out_topic)
                if cid is None:  # opened at its first message: no empty /markers channel
                    type_name = self.tap.outputs[out_topic]
                    if type_name not in self._schemas:
                        self._schemas[type_name] = self._writer.register_schema(
                            type_name, "ros2msg", schemas.schema_text(type_name).encode()
                        )
                    cid = self._writer.register_channel(out_topic, "cdr", self._schemas[type_name])
                    self._tap_channels[out_topic] = cid
                    self.counts.setdefault(out_topic, 0)
                self._add(cid, out_topic, out_t, out_data)
        except Exception:  # noqa: BLE001 - a visualization bug must never cost the recording
            self._tap_errors += 1
            if self._tap_errors == 1 or self._tap_errors % 1000 == 0:
                log.exception("tap failed on %s (%d failures so far)", topic, self._tap_errors)

    def _run(self) -> None:
        while not self._stop.is_set():
            self._drain()
            self.writer_cpu = time.thread_time()
            self._stop.wait(self._flush_period)

    def pending(self) -> int:
        """Messages queued but not yet written."""
        return len(self._queue)

    def close(self) -> None:
        """Write what is queued, finalize the file (summary, indexes) and close it. Idempotent."""
        if self._closed:
            return
        self._stop.set()
        self._thread.join()
        self._clocked = True  # no /clock came: at 0
        self._drain()
        with self._lock:
            if self._journals:
                self._merge()
            self._writer.finish()  # type: ignore[no-untyped-call]  # mcap's Writer: unannotated
            self._stream.close()
            self._closed = True
        log.info("wrote %s: %s", self.path, self.counts)


def merge_journals(path: Path | str, journals: Sequence[Path | str], tap: Tap | None = None) -> int:
    """Write the journals of a run whose recorder was killed into a finalized MCAP at `path`.

    Returns the number of messages written (the tap's included).
    """
    recorder = McapRecorder(path, tap=tap, journals=journals)
    recorder.close()
    return sum(recorder.counts.values())
