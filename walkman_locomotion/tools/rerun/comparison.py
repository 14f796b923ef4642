"""New - old outputs of a re-run, per topic and field (`compare`), and their table."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from walkman_locomotion.recording import mcap_io
from walkman_msgs_py.time import message_stamp_nanoseconds


@dataclass(frozen=True)
class TopicDiff:
    """New - old outputs of one topic.

    Attributes:
        topic: the original topic (the new one is prefixed).
        old: messages recorded.  new: messages the re-run published.  matched: pairs compared.
        rms: root mean square of the differences of all numeric fields of matched pairs.
        max_abs: largest absolute difference.  worst: field path where it occurs ('' if none).
        matched_by: 'stamp' (header stamps) or 'order' (messages without stamps).
        fields: field name without indices ('kp' for 'kp[3]') -> (rms, max_abs), in field order.
    """

    topic: str
    old: int
    new: int
    matched: int
    rms: float
    max_abs: float
    worst: str
    matched_by: str
    fields: dict[str, tuple[float, float]] = field(default_factory=dict)


def compare(old_path: Path, topic: str, new_path: Path, new_topic: str) -> TopicDiff:
    """New - old numeric fields of one topic; messages matched by header stamp (else by order)."""
    old = [msg for _, msg in mcap_io.iter_decoded(old_path, [topic])]
    new = [msg for _, msg in mcap_io.iter_decoded(new_path, [new_topic])]
    stamped = bool(old) and all(message_stamp_nanoseconds(m) is not None for m in old + new)
    if stamped:
        by_stamp = {
            message_stamp_nanoseconds(m): m for m in reversed(old)
        }  # the first of a stamp wins
        pairs = [(by_stamp[s], m) for m in new if (s := message_stamp_nanoseconds(m)) in by_stamp]
    else:
        pairs = list(zip(old, new, strict=False))
    worst, max_abs = "", 0.0
    groups: dict[str, list[float]] = {}  # name -> [sum of squares, count, max abs]
    for a, b in pairs:
        fa, fb = mcap_io.numeric_fields(a), mcap_io.numeric_fields(b)
        for name in fa:
            if name not in fb or name.startswith("header.stamp"):
                continue
            d = fb[name] - fa[name]
            if d != d:  # NaN: equal only if both are NaN
                d = 0.0 if fa[name] != fa[name] and fb[name] != fb[name] else float("inf")
            g = groups.setdefault(re.sub(r"\[\d+\]", "", name), [0.0, 0, 0.0])
            g[0] += d * d
            g[1] += 1
            g[2] = max(g[2], abs(d))
            if abs(d) > max_abs:
                worst, max_abs = name, abs(d)
    n = sum(g[1] for g in groups.values())
    rms = float(np.sqrt(sum(g[0] for g in groups.values()) / n)) if n else float("nan")
    fields = {k: (float(np.sqrt(g[0] / g[1])), g[2]) for k, g in groups.items()}
    return TopicDiff(
        topic,
        len(old),
        len(new),
        len(pairs),
        rms,
        max_abs if n else float("nan"),
        worst,
        "stamp" if stamped else "order",
        fields,
    )


def format_diffs(diffs: Sequence[TopicDiff]) -> str:
    """The differences as an aligned table, the fields that differ indented below each topic."""
    names = [d.topic for d in diffs] + ["    " + k for d in diffs for k in d.fields]
    width = max(len(n) for n in [*names, "topic / field"])
    lines = [
        f"  {'topic / field':<{width}} {'old':>7} {'new':>7} {'matched':>8} {'rms':>10} "
        f"{'max|d|':>10}  worst field"
    ]
    for d in diffs:
        lines.append(
            f"  {d.topic:<{width}} {d.old:>7} {d.new:>7} {d.matched:>8} {d.rms:>10.3g} "
            f"{d.max_abs:>10.3g}  {d.worst or '-'} (by {d.matched_by})"
        )
        blank = " " * 25
        lines += [
            f"  {'    ' + name:<{width}} {blank} {rms:>10.3g} {max_abs:>10.3g}"
            for name, (rms, max_abs) in d.fields.items()
            if max_abs > 0
        ]
    return "\n".join(lines)
