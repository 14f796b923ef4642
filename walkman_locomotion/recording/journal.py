"""Publication journals: a node appends its own 1 kHz publications to a file; the recorder merges.

Why: over DDS every recorded message costs CPU time (the writer's send to one more reader and the
recorder's take), for each of the ten 1 kHz topics of a walking graph every tick, on the machine
that also runs the loop; a journal append is one `os.writev`, far cheaper. The orchestrator gives
each of its own nodes a `journal` file and the list of its topics to journal (`journal_topics`), and
the recorder the files to merge into run.mcap at its close (`RecorderConfig.journals`) and those
topics not to subscribe. Topics from other publishers (a robot's driver, a user's tools) still
reach the recorder over DDS. The bytes are the CDR bytes the node handed to DDS.

Format: MAGIC, then records `<B kind, H channel, q log time [ns], I length>` + payload; a CHANNEL
record's payload is the topic and the type on two lines, a MESSAGE record's the CDR bytes, logged
at the message's header stamp (journaled types must start with one). One write per record: a killed
node keeps every record it wrote; a record cut short at the end of a file is dropped on reading.
"""

from __future__ import annotations

import os
import struct
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from walkman_msgs_py import schemas
from walkman_msgs_py.cdr import stamp_ns
from walkman_msgs_py.errors import ContractError

MAGIC = b"WALKMAN JOURNAL 1\n"
JOURNALS_DIR = "journals"  # in the run directory, removed once merged
CHANNEL, MESSAGE = 1, 2
_HEAD = struct.Struct("<BHqI")


def journal_file(run_dir: Path, key: str) -> Path:
    """Where node `key` of a run writes its journal."""
    return Path(run_dir) / JOURNALS_DIR / f"{key}.journal"


@dataclass(frozen=True)
class JournalMessage:
    """One journaled publication: topic, ROS type, log time [ns] and CDR bytes."""

    topic: str
    type_name: str
    log_time: int
    data: bytes


class JournalWriter:
    """Appends CDR messages of registered channels to a journal file, one write per record."""

    def __init__(self, path: Path | str) -> None:
        """Create (truncate) the file at `path` and write the magic."""
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fd: int | None = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.write(self._fd, MAGIC)
        self._channels = 0
        self.written = 0

    def channel(self, topic: str, type_name: str, stamped: bool = True) -> int:
        """Register a topic; returns its channel id.

        `stamped`: its messages are logged at their header stamp (else `write` gets the time).

        Raises:
            ContractError: the type does not start with a header stamp (no log time).
        """
        if stamped and not schemas.has_leading_stamp(type_name):
            raise ContractError(f"{topic} ({type_name}): journaled types must start with a stamp")
        self._channels += 1
        self._write(CHANNEL, self._channels, 0, f"{topic}\n{type_name}".encode())
        return self._channels

    def write(
        self, channel: int, data: bytes | bytearray | memoryview, log_time: int | None = None
    ) -> None:
        """Append one serialized message of `channel`, logged at `log_time` [ns] (None: stamp)."""
        if self._fd is not None:  # closed: a publication racing the shutdown is not journaled
            t = stamp_ns(data) if log_time is None else log_time
            self._write(MESSAGE, channel, t, data)
            self.written += 1

    def _write(
        self, kind: int, channel: int, t: int, payload: bytes | bytearray | memoryview
    ) -> None:
        assert self._fd is not None
        os.writev(self._fd, [_HEAD.pack(kind, channel, t, len(payload)), payload])

    def close(self) -> None:
        """Close the file (idempotent)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def read_journal(path: Path | str) -> Iterator[JournalMessage]:
    """The messages of a journal in file order, up to its last whole record.

    Raises:
        ContractError: not a journal (wrong magic).
    """
    data = Path(path).read_bytes()
    if not data.startswith(MAGIC):
        raise ContractError(f"{path}: not a walkman journal")
    channels: dict[int, tuple[str, str]] = {}
    offset, end = len(MAGIC), len(data)
    head = _HEAD.size
    while offset + head <= end:
        kind, channel, t, length = _HEAD.unpack_from(data, offset)
        start = offset + head
        if start + length > end:
            break  # the node was killed while writing it
        payload = data[start : start + length]
        offset = start + length
        if kind == CHANNEL:
            topic, _, type_name = payload.decode().partition("\n")
            channels[channel] = (topic, type_name)
        elif kind == MESSAGE:
            topic, type_name = channels[channel]
            yield JournalMessage(topic, type_name, t, payload)
