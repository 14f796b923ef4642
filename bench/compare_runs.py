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

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def payloads(path: str, topic: str) -> Iterator[bytes]:
    """The CDR payloads of one topic, in log-time order."""
    with open(path, "rb") as f:
        for _schema, _channel, message in make_reader(f).iter_messages(topics=[topic]):
            yield message.data


def decoded(path: str, topic: str) -> Iterator[object]:
    """The decoded messages of one topic, in log-time order."""
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _schema, _channel, _message, msg in reader.iter_decoded_messages(topics=[topic]):
            yield msg


def numeric(msg: object, prefix: str = "") -> dict[str, float]:
    """Every numeric field of a decoded message, flattened to 'a.b[i]' names."""
    out: dict[str, float] = {}
    if isinstance(msg, bool):
        return out
    if isinstance(msg, int | float):
        return {prefix: float(msg)}
    if isinstance(msg, list | tuple):
        for i, item in enumerate(msg):
            out.update(numeric(item, f"{prefix}[{i}]"))
        return out
    for name in getattr(msg, "__slots__", ()) or vars(msg) if hasattr(msg, "__dict__") else ():
        out.update(numeric(getattr(msg, name), f"{prefix}.{name}" if prefix else name))
    return out


def compare(old: str, new: str, topic: str) -> bool:
    """Print one topic's verdict; True when every decoded message is identical."""
    count_old = count_new = 0
    first: int | None = None
    worst, where = 0.0, ""
    for i, (a, b) in enumerate(zip(decoded(old, topic), decoded(new, topic), strict=False)):
        fa, fb = numeric(a), numeric(b)
        if fa == fb and repr(a) == repr(b):
            continue
        first = i if first is None else first
        for key, value in fa.items():
            d = abs(value - fb.get(key, float("nan")))
            if not d <= worst:
                worst, where = d, f"message {i}, {key}"
    count_old = sum(1 for _ in payloads(old, topic))
    count_new = sum(1 for _ in payloads(new, topic))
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
