"""The re-run's output file: the original recording plus the new outputs, in log-time order."""

from __future__ import annotations

import heapq
from pathlib import Path

from walkman_locomotion.recording import mcap_io


def write_merged(original: Path, new: list[mcap_io.RawMessage], out: Path, prefix: str) -> int:
    """Write the original run plus `new` messages, in log-time order; returns the message count.

    Messages of `original` under `prefix` (an earlier re-run's outputs) are left out: the new
    ones replace them.
    """
    new_sorted = sorted(new, key=lambda m: m.log_time)  # stable: arrival order within a log time
    kept = (m for m in mcap_io.iter_raw(original) if not m.topic.startswith(prefix + "/"))
    with mcap_io.RawWriter(out) as writer:
        for raw in heapq.merge(kept, new_sorted, key=lambda m: m.log_time):
            writer.write(raw)
    return writer.count
