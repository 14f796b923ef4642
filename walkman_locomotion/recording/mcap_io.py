"""Read and write ROS 2 MCAP files (profile `ros2`: CDR messages, `ros2msg` schemas) without rclpy.

The shared MCAP helpers of the orchestrator (replay, rerun, plots). They read our recordings and
standard rosbag2 MCAP files alike:

    from walkman_locomotion.recording import mcap_io

    mcap_io.topics("run.mcap")                      # {'/clock': TopicInfo(type=..., count=...)}
    for raw in mcap_io.iter_raw("run.mcap", ["/clock"]):
        raw.log_time, raw.data                      # [ns], CDR bytes
    for raw, msg in mcap_io.iter_decoded("run.mcap", ["/joint_states"]):
        msg.position, mcap_io.stamp_ns(msg)         # decoded by mcap_ros2 from the stored schema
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
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from types import SimpleNamespace
from typing import IO, Any

from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.writer import Writer
from mcap_ros2.decoder import DecoderFactory

log = logging.getLogger(__name__)

PathLike = str | os.PathLike[str]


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
    """

    topic: str
    type: str
    log_time: int
    publish_time: int
    data: bytes
    schema: bytes = b""
    schema_encoding: str = "ros2msg"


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


def iter_raw(
    path: PathLike,
    topics: Iterable[str] | None = None,
    start: int | None = None,
    end: int | None = None,
) -> Iterator[RawMessage]:
    """Stored messages in log-time order, without decoding.

    Args:
        path: the MCAP file.
        topics: only these topics (None: all).
        start: first log time to include [ns] (None: from the beginning).
        end: log time to stop before [ns] (None: to the end).

    Yields:
        RawMessage, in increasing log time (ties in file order).
    """
    wanted = None if topics is None else list(topics)
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(
            topics=wanted, starting_at=start, ending_before=end, log_time_order=True
        ):
            yield _raw(schema, channel, message)


def iter_decoded(
    path: PathLike,
    topics: Iterable[str] | None = None,
    start: int | None = None,
    end: int | None = None,
) -> Iterator[tuple[RawMessage, Any]]:
    """Stored messages in log-time order, decoded from their `ros2msg` schemas by mcap_ros2.

    Decoding needs no installed message package. The decoded objects are `SimpleNamespace`s with
    the message's fields (sequences of numbers are lists or `array.array`s).

    Args:
        path: the MCAP file.
        topics: only these topics (None: all).
        start: first log time to include [ns].
        end: log time to stop before [ns].

    Yields:
        (RawMessage, decoded message).

    Raises:
        mcap.exceptions.McapError: a channel has no usable `ros2msg` schema.
    """
    wanted = None if topics is None else list(topics)
    with open(path, "rb") as f:
        reader = make_reader(
            f, decoder_factories=[DecoderFactory()]
        )  # one factory per file: ids differ
        for schema, channel, message, decoded in reader.iter_decoded_messages(
            topics=wanted, starting_at=start, ending_before=end, log_time_order=True
        ):
            yield _raw(schema, channel, message), decoded


def stamp_ns(msg: Any) -> int | None:
    """`header.stamp` of a decoded (or rclpy) message [ns], None when it has no header."""
    stamp = getattr(getattr(msg, "header", None), "stamp", None)
    if stamp is None:
        stamp = getattr(msg, "clock", None)  # rosgraph_msgs/Clock
    if stamp is None or not hasattr(stamp, "sec"):
        return None
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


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
        self._writer.finish()
        self._stream.close()

    def __enter__(self) -> RawWriter:
        """Return self."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the file."""
        self.close()
