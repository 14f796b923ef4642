"""Read a run's MCAP (ROS 2 profile) without rclpy: topic times, counts and decoded messages.

Messages decode from the schemas embedded in the file (`mcap_ros2`). A file whose recorder was
killed has no summary section; it is read record by record up to the last complete chunk
(`complete` is False then) and `recover_mcap` rewrites it into a finalized file.
"""

from __future__ import annotations

import logging
import struct
from collections.abc import Iterator
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import Writer
from mcap_ros2.decoder import DecoderFactory

log = logging.getLogger(__name__)

NS = 1e-9
_TRUNCATION_ERRORS = (McapError, EOFError, struct.error, ValueError)


def is_complete(path: Path) -> bool:
    """True if the MCAP file has a readable summary (the writer called finish())."""
    try:
        with open(path, "rb") as f:
            return make_reader(f).get_summary() is not None
    except _TRUNCATION_ERRORS:
        return False
    except Exception as e:  # noqa: BLE001 - mcap raises internal errors (e.g. EndOfFile) on truncation
        log.debug("mcap summary unreadable: %r", e)
        return False


def iter_records_tolerant(path: Path) -> Iterator[Schema | Channel | Message]:
    """Schemas, channels and messages of a maybe truncated file, up to its last complete chunk."""
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f).records:
                if isinstance(record, (Schema, Channel, Message)):
                    yield record
        except Exception as e:  # noqa: BLE001 - any error past the last whole record = truncation
            log.info("%s: truncated after the last complete record (%s)", path, type(e).__name__)


class RunRecording:
    """Lazy, cached access to one `run.mcap`.

    Attributes:
        path: the file.
        complete: False when the file lacks its summary (killed recorder): read tolerantly.
    """

    path: Path
    complete: bool

    def __init__(self, path: Path | str) -> None:
        """Build it (see the class docstring)."""
        p = Path(path)
        if not p.is_file():
            raise FileNotFoundError(f"no recording at {p}")
        self.path = p
        self.complete = is_complete(p)
        self._decoded: dict[str, list[tuple[float, Any]]] = {}

    def _iter(
        self, topics: list[str] | None = None
    ) -> Iterator[tuple[Schema | None, Channel, Message]]:
        if self.complete:
            with open(self.path, "rb") as f:
                yield from make_reader(f).iter_messages(topics=topics, log_time_order=True)
            return
        schemas: dict[int, Schema] = {}
        channels: dict[int, Channel] = {}
        for r in iter_records_tolerant(self.path):
            if isinstance(r, Schema):
                schemas[r.id] = r
            elif isinstance(r, Channel):
                channels[r.id] = r
            elif r.channel_id in channels:
                ch = channels[r.channel_id]
                if topics is None or ch.topic in topics:
                    yield schemas.get(ch.schema_id), ch, r

    @cached_property
    def _index(self) -> tuple[dict[str, str], dict[str, np.ndarray]]:
        """One pass without decoding: topic -> type, topic -> sorted log times [s]."""
        types: dict[str, str] = {}
        times: dict[str, list[int]] = {}
        for schema, ch, msg in self._iter():
            types.setdefault(ch.topic, schema.name if schema else "")
            times.setdefault(ch.topic, []).append(msg.log_time)
        return types, {k: np.sort(np.asarray(v, dtype=np.int64)) * NS for k, v in times.items()}

    @property
    def topics(self) -> dict[str, str]:
        """Topic -> ROS type ('pkg/msg/Name') of every topic with at least one message."""
        return dict(self._index[0])

    def counts(self) -> dict[str, int]:
        """Topic -> number of messages."""
        return {k: int(v.size) for k, v in self._index[1].items()}

    def times(self, topic: str) -> np.ndarray:
        """Sorted log times [s] of `topic` ((0,) if absent)."""
        return self._index[1].get(topic, np.zeros(0))

    def sim_span(self) -> tuple[float, float]:
        """(first, last) sim time [s] of /clock, else of all messages; (0, 0) for an empty file."""
        t = self.times("/clock")
        if t.size == 0:
            all_t = [v for v in self._index[1].values() if v.size]
            if not all_t:
                return 0.0, 0.0
            t = np.concatenate(all_t)
        return float(t.min()), float(t.max())

    def messages(self, topic: str) -> list[tuple[float, Any]]:
        """(log time [s], decoded message) of `topic` in time order (cached)."""
        if topic not in self._decoded:
            factory = DecoderFactory()
            decoders: dict[int, Any] = {}
            out: list[tuple[float, Any]] = []
            for schema, ch, msg in self._iter([topic]):
                if schema is None:
                    continue
                if schema.id not in decoders:
                    decoders[schema.id] = factory.decoder_for(ch.message_encoding, schema)
                out.append((msg.log_time * NS, decoders[schema.id](msg.data)))
            out.sort(key=lambda x: x[0])
            self._decoded[topic] = out
        return self._decoded[topic]


def recover_mcap(src: Path, dst: Path) -> int:
    """Rewrite the readable part of a (truncated) MCAP into a finalized file; returns its count."""
    n = 0
    with open(dst, "wb") as f:
        w = Writer(f)
        w.start(profile="ros2", library="walkman recover_mcap")
        schema_ids: dict[int, int] = {}
        channel_ids: dict[int, int] = {}
        for r in iter_records_tolerant(src):
            if isinstance(r, Schema):
                schema_ids[r.id] = w.register_schema(r.name, r.encoding, r.data)
            elif isinstance(r, Channel):
                channel_ids[r.id] = w.register_channel(
                    r.topic, r.message_encoding, schema_ids.get(r.schema_id, 0), dict(r.metadata)
                )
            elif r.channel_id in channel_ids:
                w.add_message(
                    channel_ids[r.channel_id], r.log_time, r.data, r.publish_time, r.sequence
                )
                n += 1
        w.finish()
    return n
