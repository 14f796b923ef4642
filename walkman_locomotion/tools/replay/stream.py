"""The message stream of a replay: due times (`schedule`) and the read-ahead thread."""

from __future__ import annotations

import itertools
import queue
import threading
import time
from collections.abc import Iterable, Iterator
from typing import Any

from walkman_locomotion.recording import mcap_io
from walkman_locomotion.tools.replay.options import CLOCK_TOPIC
from walkman_msgs_py.cdr import stamp_ns

READ_AHEAD = 20_000  # messages decoded ahead of the schedule (several 1 MB chunks' worth)
_END = object()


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
                t = stamp_ns(raw.data)
                first = t if first is None else first
                now = max(now, t - first)  # a clock jumping back (reset) does not rewind the pacing
        else:
            first = raw.log_time if first is None else first
            now = raw.log_time - first
        yield now * 1e-9, raw


def read_ahead(items: Iterator[Any], depth: int = READ_AHEAD) -> Iterator[Any]:
    """`items`, read by a background thread up to `depth` ahead of the consumer.

    Opening an MCAP chunk (zstd + record parsing) takes several control periods; done inline, it
    delays the messages due meanwhile. The thread keeps the file work off the pacing loop; it is
    filled before the first item is returned, and an exception of `items` is raised to the
    consumer.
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
