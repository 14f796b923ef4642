"""A replay says when it fell behind because it used the whole core (`ReplayStats.cpu_bound`)."""

from __future__ import annotations

from walkman_locomotion.tools.replay import CPU_BOUND_SHARE, ReplayStats


def test_late_on_a_busy_core_is_cpu_bound() -> None:
    assert ReplayStats(duration=1.0, cpu=0.95, max_lateness=0.02).cpu_bound()


def test_late_with_cpu_to_spare_is_not_cpu_bound() -> None:
    # a pacing fault (sleeping past due times) leaves the core idle: not excused by the machine
    assert not ReplayStats(duration=1.0, cpu=CPU_BOUND_SHARE - 0.1, max_lateness=0.02).cpu_bound()


def test_on_time_is_not_cpu_bound_however_busy() -> None:
    assert not ReplayStats(duration=1.0, cpu=1.0, max_lateness=0.001).cpu_bound()


def test_nothing_replayed_is_not_cpu_bound() -> None:
    assert not ReplayStats().cpu_bound()
