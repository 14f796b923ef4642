"""The replayer's read-ahead thread: order, pre-fill, errors and early close."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator

import pytest

from walkman_locomotion.tools.replay import read_ahead


def test_items_come_in_order_and_all_of_them() -> None:
    assert list(read_ahead(iter(range(10_000)), depth=64)) == list(range(10_000))


def test_the_buffer_is_filled_before_the_first_item_is_returned() -> None:
    produced: list[int] = []

    def source() -> Iterator[int]:
        for i in range(100):
            produced.append(i)
            yield i

    items = read_ahead(source(), depth=10)
    assert next(items) == 0
    assert len(produced) >= 10  # the first item came from a full buffer, not straight through


def test_an_error_of_the_source_reaches_the_consumer_after_the_items_before_it() -> None:
    def broken() -> Iterator[int]:
        yield 1
        yield 2
        raise ValueError("truncated chunk")

    items = read_ahead(broken(), depth=4)
    assert [next(items), next(items)] == [1, 2]
    with pytest.raises(ValueError, match="truncated chunk"):
        next(items)


def test_closing_early_stops_the_thread() -> None:
    def endless() -> Iterator[int]:
        i = 0
        while True:
            yield i
            i += 1

    before = threading.active_count()
    items = read_ahead(endless(), depth=8)
    assert next(items) == 0
    items.close()
    deadline = time.monotonic() + 2.0
    while threading.active_count() > before and time.monotonic() < deadline:
        time.sleep(0.01)
    assert threading.active_count() == before
