"""Compare two recorded runs message for message: are their payloads bit-identical?

Lockstep runs are deterministic, so a restructuring that changes no behaviour gives the same
`/joint_states` bytes as the code before it. Record a scenario at the reference commit (for
instance in a `git worktree`) and at HEAD, then:

    python bench/compare_runs.py OLD/run.mcap NEW/run.mcap [--topic /joint_states ...]

Prints, per topic, the message counts, whether every decoded field is identical (floats compared
exactly: the bit-level criterion) and, where not, the first differing message and the largest
difference of any numeric field over the run. Raw payload bytes are not compared: the CDR padding
bytes of an rclpy serialization are uninitialised memory and differ from run to run. Exit status
0 when every topic is identical.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator
from typing import Any

from walkman_locomotion.recording import mcap_io


def decoded(path: str, topic: str) -> Iterator[Any]:
    """The decoded messages of one topic, in log-time order."""
    for _raw, msg in mcap_io.iter_decoded(path, [topic]):
        yield msg


def compare(old: str, new: str, topic: str) -> bool:
    """Print one topic's verdict; True when every decoded message is identical."""
    first: int | None = None
    worst, where = 0.0, ""
    for i, (a, b) in enumerate(zip(decoded(old, topic), decoded(new, topic), strict=False)):
        fa, fb = mcap_io.numeric_fields(a), mcap_io.numeric_fields(b)
        if fa == fb and repr(a) == repr(b):  # repr: the strings too
            continue
        first = i if first is None else first
        for key, value in fa.items():
            d = abs(value - fb.get(key, float("nan")))
            if not d <= worst:
                worst, where = d, f"message {i}, {key}"
    counts = [mcap_io.topics(path).get(topic) for path in (old, new)]
    count_old, count_new = (c.count if c else 0 for c in counts)
    line = f"{topic}: {count_old} / {count_new} messages, "
    if first is None and count_old == count_new:
        print(line + "bit-identical")
        return True
    print(line + f"first difference at message {first}, largest {worst:.3e} ({where})")
    return False


def main(argv: list[str] | None = None) -> int:
    """Compare the given topics of two MCAP files."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--topic", action="append", help="topic (repeatable; /joint_states)")
    args = parser.parse_args(argv)
    topics = args.topic or ["/joint_states"]
    results = [compare(args.old, args.new, topic) for topic in topics]
    return 0 if all(results) else 1


if __name__ == "__main__":
    sys.exit(main())
