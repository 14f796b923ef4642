"""The driver contract suite's load-robust measurements (tests/contract/driver/driver_harness.py).

`driver_pace`: the driver's pace from its own stamps, unaffected by a reader's delivery stalls and
drops (which the old count-over-receive-span rate took for a slow driver). `Probe.command_gap`:
the probe's own answer gaps, which decide whether a damping episode is the machine's or the
driver's.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

sys.path.insert(
    0,
    str(
        next(p for p in Path(__file__).resolve().parents if p.name == "tests")
        / "contract"
        / "driver"
    ),
)
from driver_harness import Probe, driver_pace  # noqa: E402

RATE = 1000.0


def stamped(t: float) -> SimpleNamespace:
    ns = round(t * 1e9)
    return SimpleNamespace(
        header=SimpleNamespace(stamp=SimpleNamespace(sec=ns // 10**9, nanosec=ns % 10**9))
    )


def window(rtf: float, seconds: float = 2.0, t0: float = 50.0) -> tuple[np.ndarray, np.ndarray]:
    """(stamps, publish wall times) of a driver at `rtf` over `seconds` of wall time."""
    stamps = t0 + np.arange(int(seconds * rtf * RATE)) / RATE
    return stamps, 1000.0 + (stamps - t0) / rtf


def starved_reader(stamps: np.ndarray, wall: np.ndarray) -> list[tuple[float, SimpleNamespace]]:
    """What a starved reader takes in: 1-3 ms latency, two stalls (one at the very end) delivering
    late in bursts, and 15 % of the messages lost (a writer's keep-last history overrun)."""
    rng = np.random.default_rng(3)
    recv = wall + 1e-3 + rng.uniform(0.0, 2e-3, len(wall))
    n = len(wall)
    for a, b, late in ((n // 2, n // 2 + 300, 0.3), (n - 120, n, 0.25)):
        recv[a:b] = np.maximum(recv[a:b], wall[b - 1] + late)  # held, then all at once
    keep = rng.uniform(size=n) > 0.15
    return [(r, stamped(s)) for r, s, k in zip(recv, stamps, keep, strict=True) if k]


def test_pace_of_a_realtime_driver_survives_a_starved_reader() -> None:
    msgs = starved_reader(*window(rtf=1.0))
    sim, wall = driver_pace(msgs)
    assert sim / wall == pytest.approx(1.0, abs=0.01)
    assert sim * RATE / wall >= 0.8 * RATE  # test_realtime_rate passes
    recv = [t for t, _ in msgs]
    assert (len(msgs) - 1) / (recv[-1] - recv[0]) < 0.8 * RATE  # the old measure failed here


@pytest.mark.parametrize("rtf", [0.5, 0.75, 1.5])
def test_pace_of_a_slow_or_fast_driver_is_measured_as_such(rtf: float) -> None:
    sim, wall = driver_pace(starved_reader(*window(rtf=rtf)))
    assert sim / wall == pytest.approx(rtf, rel=0.02)  # still failed by test_realtime_rate


def test_command_gap_is_the_longest_silence_of_the_probe() -> None:
    now = time.monotonic()
    sent = list(now - 2.0 + np.arange(0, 1.0, 1e-3)) + list(now - 0.8 + np.arange(0, 0.8, 1e-3))
    probe = SimpleNamespace(sent=sent)
    assert Probe.command_gap(probe, now - 2.0) == pytest.approx(0.2, abs=2e-3)  # the hole
    assert Probe.command_gap(probe, now - 0.7) < 0.01  # after it: answering every millisecond
    assert Probe.command_gap(SimpleNamespace(sent=[]), now - 0.5) >= 0.5  # never answered
