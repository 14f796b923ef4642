"""Zombie Fast DDS shared-memory files (and orphan port mutexes) are removed; live and just-created
ones are left."""

from __future__ import annotations

import fcntl
import os
import time
from pathlib import Path

from walkman_locomotion.tools.shm_cleanup import remove_zombie_segments


def _segment(directory: Path, name: str, age: float, mutex: bool = False) -> Path:
    """fastrtps_<name>, its lock file (and a port mutex), all `age` seconds old."""
    paths = [directory / f"fastrtps_{name}", directory / f"fastrtps_{name}_el"]
    if mutex:
        paths.append(directory / f"sem.fastrtps_{name}_mutex")
    for path in paths:
        path.write_bytes(b"")
        os.utime(path, (time.time() - age,) * 2)
    return paths[1]


def test_removes_unlocked_and_keeps_held_and_young(tmp_path: Path) -> None:
    _segment(tmp_path, "port7000", age=60.0, mutex=True)  # its owner was killed
    _segment(tmp_path, "0123abcd", age=60.0)
    live = _segment(tmp_path, "port7411", age=60.0, mutex=True)
    _segment(tmp_path, "feedbeef", age=0.0)  # a participant starting now: no lock taken yet
    (tmp_path / "unrelated_el").write_bytes(b"")
    for orphan in ("sem.fastrtps_port7005_mutex", "fastrtps_port7007"):  # no lock file at all
        (tmp_path / orphan).write_bytes(b"")
        os.utime(tmp_path / orphan, (time.time() - 60.0,) * 2)
    fd = os.open(live, os.O_RDONLY)
    fcntl.flock(fd, fcntl.LOCK_SH)  # what a live listener holds
    try:
        removed = remove_zombie_segments(tmp_path, min_age=0.5)
    finally:
        os.close(fd)
    assert sorted(removed) == sorted(
        [
            "fastrtps_port7000",
            "sem.fastrtps_port7000_mutex",
            "fastrtps_port7000_el",
            "fastrtps_0123abcd",
            "fastrtps_0123abcd_el",
            "sem.fastrtps_port7005_mutex",
            "fastrtps_port7007",
        ]
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [
            "fastrtps_port7411",
            "fastrtps_port7411_el",
            "sem.fastrtps_port7411_mutex",
            "fastrtps_feedbeef",
            "fastrtps_feedbeef_el",
            "unrelated_el",
        ]
    )
    assert remove_zombie_segments(tmp_path, min_age=0.0) == [
        "fastrtps_feedbeef",
        "fastrtps_feedbeef_el",
        "fastrtps_port7411",
        "sem.fastrtps_port7411_mutex",
        "fastrtps_port7411_el",
    ]  # the lock released


def test_walkman_shm_clean_prints_what_it_removed(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    from walkman_locomotion.orchestrator.cli import main

    _segment(tmp_path, "port7000", age=60.0)
    assert main(["shm-clean", "--dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert f"removed {tmp_path / 'fastrtps_port7000'}" in out and not list(tmp_path.iterdir())


def test_only_when_idle_removes_nothing_while_a_participant_lives(tmp_path: Path) -> None:
    _segment(tmp_path, "port7000", age=60.0, mutex=True)  # a zombie
    live = _segment(tmp_path, "port7411", age=60.0)
    fd = os.open(live, os.O_RDONLY)
    fcntl.flock(fd, fcntl.LOCK_SH)
    try:
        assert remove_zombie_segments(tmp_path, only_when_idle=True) == []
    finally:
        os.close(fd)
    young = _segment(tmp_path, "feedbeef", age=0.0)  # starting now
    assert remove_zombie_segments(tmp_path, only_when_idle=True) == []
    os.utime(young, (time.time() - 60.0,) * 2)
    os.utime(tmp_path / "fastrtps_feedbeef", (time.time() - 60.0,) * 2)
    assert len(remove_zombie_segments(tmp_path, only_when_idle=True)) == 7  # all dead now
    assert not list(tmp_path.iterdir())
