"""Read and write ROS 2 MCAP files (profile `ros2`: CDR messages, `ros2msg` schemas) without rclpy.

The one MCAP reading path of the project (replay, rerun, plots, the run summary's
`run_reader.RunRecording`). It reads our recordings and standard rosbag2 MCAP files alike, and,
with `tolerant=True`, a file whose recorder was killed (no summary section) up to its last
complete chunk:

    from walkman_locomotion.recording import mcap_io

    mcap_io.topics("run.mcap")                      # {'/clock': TopicInfo(type=..., count=...)}
    for raw in mcap_io.iter_raw("run.mcap", ["/clock"]):
        raw.log_time, raw.data                      # [ns], CDR bytes
    for raw, msg in mcap_io.iter_decoded("run.mcap", ["/joint_states"]):
        msg.position                                # decoded by mcap_ros2 from the stored schema
    mcap_io.numeric_fields(msg)                     # {'position[0]': 0.1, ...}: plots, diffs
    with mcap_io.RawWriter("out.mcap") as writer:
        writer.write(raw, topic="/rerun" + raw.topic)

Times are integer nanoseconds as stored in the file. Log time: the walkman recorder logs a message
at its header stamp (else the latest /clock), rosbag2 at its receive time.
"""

from __future__ import annotations

import array
import logging
import numbers
import os
import struct
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from types import SimpleNamespace
from typing import IO, Any

from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import Writer
from mcap_ros2.decoder import DecoderFactory

log = logging.getLogger(__name__)

PathLike = str | os.PathLike[str]
_TRUNCATION_ERRORS = (McapError, EOFError, struct.error, ValueError)


@dataclass(frozen=True)
class RawMessage:
    """One stored message, still CDR-encoded.

    Attributes:
        topic: topic name.
        type: ROS type from the channel's schema name, normalised to 'pkg/msg/Name'.
        log_time: log (receive) time [ns].
        publish_time: publish time [ns] (the recorder's choice; often = log_time).
        data: the serialized message (CDR with its 4-byte encapsulation header).
        schema: the schema text (`ros2msg`, UTF-8 bytes; b'' when the file has none).
        schema_encoding: the schema encoding ('ros2msg' for the ROS 2 profile).
        message_encoding: the channel's message encoding ('cdr' for the ROS 2 profile).
    """

    topic: str
    type: str
    log_time: int
    publish_time: int
    data: bytes
    schema: bytes = b""
    schema_encoding: str = "ros2msg"
    message_encoding: str = "cdr"


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a file (from its summary, or from a scan when the file has none).

    Attributes:
        name: topic name.
        type: ROS type 'pkg/msg/Name'.
        count: number of messages.
        message_encoding: 'cdr' for the ROS 2 profile.
        schema: schema text (UTF-8 bytes).
        schema_encoding: 'ros2msg' for the ROS 2 profile.
    """

    name: str
    type: str
    count: int
    message_encoding: str
    schema: bytes
    schema_encoding: str


def normalize_type(name: str) -> str:
    """'pkg/Name' or 'pkg/msg/Name' -> 'pkg/msg/Name' (some older rosbag2 files omit 'msg')."""
    parts = name.split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else name


def _schema(schema: Schema | None) -> tuple[str, bytes, str]:
    """(type 'pkg/msg/Name', text, encoding) of a schema record ('', b'', '' without one)."""
    return (normalize_type(schema.name), schema.data, schema.encoding) if schema else ("", b"", "")


def _raw(schema: Schema | None, channel: Channel, message: Message) -> RawMessage:
    type_name, text, encoding = _schema(schema)
    return RawMessage(
        channel.topic,
        type_name,
        message.log_time,
        message.publish_time,
        message.data,
        text,
        encoding,
        channel.message_encoding,
    )


def _info(schema: Schema | None, channel: Channel, count: int) -> TopicInfo:
    type_name, text, encoding = _schema(schema)
    return TopicInfo(channel.topic, type_name, count, channel.message_encoding, text, encoding)


def topics(path: PathLike) -> dict[str, TopicInfo]:
    """The topics of a file with type, message count and schema, in channel order.

    Args:
        path: the MCAP file.

    Returns:
        topic name -> TopicInfo. Topics recorded on several channels are merged (counts added).
    """
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    if summary is None or summary.statistics is None:
        log.info("%s has no summary; scanning it", path)
        return _scan_topics(path)
    result: dict[str, TopicInfo] = {}
    for channel_id, channel in summary.channels.items():
        schema = summary.schemas.get(channel.schema_id)
        count = summary.statistics.channel_message_counts.get(channel_id, 0)
        if channel.topic in result:
            count += result[channel.topic].count
        result[channel.topic] = _info(schema, channel, count)
    return result


def _scan_topics(path: PathLike) -> dict[str, TopicInfo]:
    result: dict[str, TopicInfo] = {}
    with open(path, "rb") as f:
        for schema, channel, _ in make_reader(f).iter_messages(log_time_order=False):
            old = result.get(channel.topic)
            result[channel.topic] = _info(schema, channel, (old.count if old else 0) + 1)
    return result


def time_range(path: PathLike) -> tuple[int, int]:
    """First and last log time of a file [ns] ((0, 0) for an empty file)."""
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    if summary is not None and summary.statistics is not None and summary.statistics.message_count:
        return summary.statistics.message_start_time, summary.statistics.message_end_time
    times = [raw.log_time for raw in iter_raw(path)]
    return (min(times), max(times)) if times else (0, 0)


def is_complete(path: PathLike) -> bool:
    """True if the MCAP file has a readable summary (its writer called finish())."""
    try:
        with open(path, "rb") as f:
            return make_reader(f).get_summary() is not None
    except _TRUNCATION_ERRORS:
        return False
    except Exception as e:  # noqa: BLE001 - mcap raises internal errors (e.g. EndOfFile) on truncation
        log.debug("mcap summary unreadable: %r", e)
        return False


def iter_records_tolerant(path: PathLike) -> Iterator[Schema | Channel | Message]:
    """Schemas, channels and messages of a maybe truncated file, up to its last complete chunk."""
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f).records:
                if isinstance(record, Schema | Channel | Message):
                    yield record
        except Exception as e:  # noqa: BLE001 - any error past the last whole record = truncation
            log.info("%s: truncated after the last complete record (%s)", path, type(e).__name__)


def _scan_tolerant(
    path: PathLike, wanted: list[str] | None, start: int | None, end: int | None
) -> Iterator[tuple[Schema | None, Channel, Message]]:
    """The messages of a file without summary, in file order, as `make_reader` gives them."""
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    for r in iter_records_tolerant(path):
        if isinstance(r, Schema):
            schemas[r.id] = r
        elif isinstance(r, Channel):
            channels[r.id] = r
        elif r.channel_id in channels:
            ch = channels[r.channel_id]
            if (
                (wanted is None or ch.topic in wanted)
                and (start is None or r.log_time >= start)
                and (end is None or r.log_time < end)
            ):
                yield schemas.get(ch.schema_id), ch, r


def iter_raw(
    path: PathLike,
    topics: Iterable[str] | None = None,
    start: int | None = None,
    end: int | None = None,
    *,
    tolerant: bool = False,
) -> Iterator[RawMessage]:
    """Stored messages in log-time order, without decoding.

    Args:
        path: the MCAP file.
        topics: only these topics (None: all).
        start: first log time to include [ns] (None: from the beginning).
        end: log time to stop before [ns] (None: to the end).
        tolerant: read a file without summary (a killed recorder) record by record up to its
            last complete chunk, in file order, instead of failing.

    Yields:
        RawMessage, in increasing log time (ties in file order).
    """
    wanted = None if topics is None else list(topics)
    if tolerant and not is_complete(path):
        log.warning("%s has no summary (recorder killed?): reading it up to its last chunk", path)
        for schema, channel, message in _scan_tolerant(path, wanted, start, end):
            yield _raw(schema, channel, message)
        return
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(
            topics=wanted, starting_at=start, ending_before=end, log_time_order=True
        ):
            yield _raw(schema, channel, message)


class Decoders:
    """mcap_ros2 decoders of stored messages, one per (type, schema text), made on first use.

    One instance per reading: the factory caches its decoders by schema id.
    """

    def __init__(self) -> None:
        """No decoder yet."""
        self._factory = DecoderFactory()
        self._decoders: dict[tuple[str, bytes], Callable[[bytes], Any] | None] = {}

    def decoder(self, raw: RawMessage) -> Callable[[bytes], Any] | None:
        """The decoder of `raw`'s schema; None without a `ros2msg` schema or a CDR channel.

        Raises:
            mcap_ros2 errors: a schema its generator cannot parse.
        """
        key = (raw.type, raw.schema)
        if key not in self._decoders:
            schema = Schema(
                id=len(self._decoders) + 1,
                name=raw.type,
                encoding=raw.schema_encoding,
                data=raw.schema,
            )
            self._decoders[key] = (
                self._factory.decoder_for(raw.message_encoding, schema) if raw.schema else None
            )
        return self._decoders[key]


def iter_decoded(
    path: PathLike,
    topics: Iterable[str] | None = None,
    start: int | None = None,
    end: int | None = None,
    *,
    tolerant: bool = False,
) -> Iterator[tuple[RawMessage, Any]]:
    """Stored messages in log-time order, decoded from their `ros2msg` schemas by mcap_ros2.

    Decoding needs no installed message package. The decoded objects are `SimpleNamespace`s with
    the message's fields (sequences of numbers are lists or `array.array`s).

    Args:
        path: the MCAP file.
        topics: only these topics (None: all).
        start: first log time to include [ns].
        end: log time to stop before [ns].
        tolerant: as for `iter_raw`.

    Yields:
        (RawMessage, decoded message).

    Raises:
        mcap.exceptions.McapError: a channel has no usable `ros2msg` schema.
    """
    decoders = Decoders()
    for raw in iter_raw(path, topics, start, end, tolerant=tolerant):
        decode = decoders.decoder(raw)
        if decode is None:
            raise McapError(f"{raw.topic}: no ros2msg schema to decode {raw.type!r} with")
        yield raw, decode(raw.data)


def _fields(msg: Any) -> list[str] | None:
    if hasattr(msg, "get_fields_and_field_types"):  # rclpy message
        return list(msg.get_fields_and_field_types())
    slots = [s for cls in type(msg).__mro__ for s in getattr(cls, "__slots__", ())]
    if slots:
        return slots
    if isinstance(msg, SimpleNamespace):
        return list(vars(msg))
    return None


def numeric_fields(msg: Any, prefix: str = "") -> dict[str, float]:
    """Flatten the numeric fields of a message: {'position[0]': 0.1, 'header.stamp.sec': 3, ...}.

    Works on mcap_ros2-decoded and rclpy messages. Strings are skipped, bools become 0/1, sequences
    are indexed ('wrench.force.x', 'position[3]', 'poses[2].pose.position.z').

    Args:
        msg: the message (or a nested field).
        prefix: path of `msg` itself ('' at the top).

    Returns:
        field path -> value, in field order.
    """
    out: dict[str, float] = {}
    if isinstance(msg, numbers.Real):  # also numpy scalars (fixed-size arrays of rclpy messages)
        out[prefix] = float(msg)
    elif isinstance(msg, list | tuple | array.array) or type(msg).__name__ == "ndarray":
        for i, item in enumerate(msg):
            out.update(numeric_fields(item, f"{prefix}[{i}]"))
    elif not isinstance(msg, str | bytes):
        for name in _fields(msg) or ():
            out.update(numeric_fields(getattr(msg, name), f"{prefix}.{name}" if prefix else name))
    return out


class RawWriter:
    """Write CDR messages to a ROS 2 profile MCAP (schemas and channels registered on first use).

    Use as a context manager; `close()` writes the summary (counts, index) that readers use.
    """

    def __init__(self, path: PathLike) -> None:
        """Open `path` for writing (overwrites it)."""
        stream: IO[bytes] = open(path, "wb")  # noqa: SIM115 - closed in close()
        writer = Writer(stream)
        writer.start(profile="ros2", library="walkman mcap_io")
        self._stream = stream
        self._writer = writer
        self._schemas: dict[tuple[str, bytes], int] = {}
        self._channels: dict[tuple[str, int], int] = {}
        self.count = 0

    def write(self, raw: RawMessage, topic: str | None = None, log_time: int | None = None) -> None:
        """Write one message.

        Args:
            raw: the message (its type and schema name the channel's schema).
            topic: write under this topic instead of `raw.topic`.
            log_time: log time to write [ns] instead of `raw.log_time` (publish time keeps `raw`'s).
        """
        schema_key = (raw.type, raw.schema)
        schema_id = self._schemas.get(schema_key)
        if schema_id is None:
            encoding = raw.schema_encoding or "ros2msg"
            schema_id = self._writer.register_schema(raw.type, encoding, raw.schema)
            self._schemas[schema_key] = schema_id
        channel_key = (topic or raw.topic, schema_id)
        channel_id = self._channels.get(channel_key)
        if channel_id is None:
            channel_id = self._writer.register_channel(channel_key[0], "cdr", schema_id)
            self._channels[channel_key] = channel_id
        t = raw.log_time if log_time is None else log_time
        self._writer.add_message(channel_id, t, raw.data, raw.publish_time, sequence=self.count)
        self.count += 1

    def close(self) -> None:
        """Finish the file (summary, statistics) and close it."""
        self._writer.finish()  # type: ignore[no-untyped-call]  # mcap's Writer: unannotated
        self._stream.close()

    def __enter__(self) -> RawWriter:
        """Return self."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the file."""
        self.close()


def recover_mcap(src: PathLike, dst: PathLike) -> int:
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
        w.finish()  # type: ignore[no-untyped-call]  # mcap's Writer: unannotated
    return n
