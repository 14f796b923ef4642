"""tests/cpu_window.py: the machine's CPU time over a window, from /proc/stat."""

from __future__ import annotations

import time
from pathlib import Path

import cpu_window
import pytest


def stat(user: int, idle: int, steal: int) -> str:
    # cpu user nice system idle iowait irq softirq steal guest guest_nice
    return f"cpu  {user} 0 0 {idle} 0 0 0 {steal} 0 0\ncpu0 0 0 0 0 0 0 0 0 0 0\n"


def window(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, before: str, after: str):
    path = tmp_path / "stat"
    monkeypatch.setattr(cpu_window, "STAT", path)
    path.write_text(before)
    with cpu_window.CpuWindow() as w:
        path.write_text(after)
    return w.share


def test_fractions_of_the_window(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    share = window(tmp_path, monkeypatch, stat(100, 100, 0), stat(160, 130, 10))
    assert share.idle == pytest.approx(0.3) and share.steal == pytest.approx(0.1)
    assert not share.starved  # 30 % idle, 10 % stolen: at the bound, not over it


def test_every_core_busy_is_starved(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert window(tmp_path, monkeypatch, stat(0, 0, 0), stat(98, 2, 0)).starved


def test_stolen_cpu_is_starved(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert window(tmp_path, monkeypatch, stat(0, 0, 0), stat(40, 40, 20)).starved


def test_no_proc_stat_gives_no_share(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(cpu_window, "STAT", tmp_path / "missing")
    with cpu_window.CpuWindow() as w:
        pass
    assert w.share is None


def test_this_machine_has_a_share() -> None:
    with cpu_window.CpuWindow() as w:
        time.sleep(0.1)  # /proc/stat counts in jiffies (10 ms): a window of several
    assert w.share is not None and 0.0 <= w.share.idle <= 1.0
