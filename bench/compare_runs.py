"""Compare two recorded runs message for message: are their payloads bit-identical?

Lockstep runs are deterministic, so a restructuring that changes no behaviour gives the same
`/joint_states` bytes as the code before it. Record a scenario at the reference commit (for
instance in a `git worktree`) and at HEAD, then:

    python bench/compare_runs.py OLD/run.mcap NEW/run.mcap [--topic /joint_states ...]

Prints, per topic, the message counts, whether every payload is byte-identical and, where not,
the first differing message and the largest difference of any numeric field over the run.
Exit status 0 when every topic is identical.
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


def largest_difference(old: str, new: str, topic: str) -> tuple[float, str]:
    """The largest absolute difference of a numeric field over the paired messages."""
    worst, where = 0.0, ""
    for i, (a, b) in enumerate(zip(decoded(old, topic), decoded(new, topic), strict=False)):
        fa, fb = numeric(a), numeric(b)
        for key, value in fa.items():
            d = abs(value - fb.get(key, float("nan")))
            if not d <= worst:
                worst, where = d, f"message {i}, {key}"
    return worst, where


def compare(old: str, new: str, topic: str) -> bool:
    """Print one topic's verdict; True when every payload is identical."""
    a, b = list(payloads(old, topic)), list(payloads(new, topic))
    first = next((i for i, (x, y) in enumerate(zip(a, b, strict=False)) if x != y), None)
    same = first is None and len(a) == len(b)
    line = f"{topic}: {len(a)} / {len(b)} messages, "
    if same:
        print(line + "bit-identical")
        return True
    worst, where = largest_difference(old, new, topic)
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
