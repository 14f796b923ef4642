"""Taking messages outside the executor: polled subscriptions and leftovers.

A wake-up of the executor per message costs a process CPU; a subscription no executor spins is
taken when its owner asks (`take_raw`). rclpy's EventsExecutor handles as many messages as the
middleware's event said, so a message an event missed stays untaken: `take_leftovers` takes it.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from typing import Any


def take_waiting(subscription: Any) -> list[tuple[Any, dict[str, Any]]]:
    """Every (message, info) waiting in `subscription` (oldest first; bytes if it is raw)."""
    taken = []
    with subscription.handle:
        handle, msg_type, raw = subscription.handle, subscription.msg_type, subscription.raw
        while (msg_info := handle.take_message(msg_type, raw)) is not None:
            taken.append(msg_info)
    return taken


def take_raw(subscription: Any) -> list[bytes]:
    """Every message waiting in a raw `subscription` (oldest first)."""
    return [data for data, _ in take_waiting(subscription)]


def take_leftovers(node: Any) -> int:
    """Take and handle, outside the executor, every message waiting in `node`'s subscriptions.

    In lockstep one message an event missed stalls the loop, so the spin loops call this when
    they have been idle for a while. Returns how many were taken.
    """
    from rclpy.subscription import Subscription

    taken = 0
    for sub in list(node.subscriptions):
        for msg_info in take_waiting(sub):
            if sub._callback_type is Subscription.CallbackType.MessageOnly:
                sub.callback(msg_info[0])
            else:
                sub.callback(*msg_info)
            taken += 1
    return taken


def untaken(data: bytes) -> None:
    """The callback of a polled subscription (never called: its messages are taken)."""


def take_in_arrival_order(subscriptions: Iterable[Any]) -> int:
    """Take every message waiting in raw `subscriptions`, call back in arrival order; count them.

    Arrival order across topics: an unstamped message is then logged at the /clock of its
    arrival. Taking what is there, whatever events said, also takes what an event missed.
    """
    batch: list[tuple[int, int, Any, bytes]] = []
    for sub in subscriptions:
        with sub.handle:
            while (msg_info := sub.handle.take_message(sub.msg_type, True)) is not None:
                received = msg_info[1].get("received_timestamp", 0)
                batch.append((received, len(batch), sub.callback, msg_info[0]))
    batch.sort(key=lambda m: m[:2])
    for _, _, callback, data in batch:
        callback(data)
    return len(batch)


def take_batch(take: Callable[[], int], period: float = 0.005) -> int:
    """Sleep `period` s, then `take()` what arrived meanwhile; returns how many."""
    time.sleep(period)
    return take()


def drain(take: Callable[[], int], idle: float = 0.3, limit: float = 5.0) -> None:
    """`take()` what DDS already delivered before closing: stopping must not drop samples.

    Takes until `idle` s pass without a message (the queues can hold seconds of data), at most
    `limit` s.
    """
    end, last = time.monotonic() + limit, time.monotonic()
    while time.monotonic() < end and time.monotonic() - last < idle:
        if take_batch(take, 0.02):
            last = time.monotonic()
