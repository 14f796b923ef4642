"""Remove the shared-memory files Fast DDS leaves behind when a process is killed.

Fast DDS' shared-memory transport keeps each segment and port in /dev/shm as `fastrtps_<name>`,
with a lock file `fastrtps_<name>_el` its owner holds an exclusive flock on while it lives (and
`sem.fastrtps_<port>_mutex` for ports). A SIGKILLed process cannot remove them; a later
participant that opens such a port waits for the dead listener, and delivery stalls until the
zombies are removed. A lock file nobody holds marks a zombie, which is what
Fast DDS' own `fastdds shm clean` removes too; this does the same without the fastdds CLI (not
in the wheels), and removes files left with no lock file at all (a port re-created by a writer
for a dead reader, a mutex of a removed port). Live processes' files are never touched: their
lock is held.

Only when no ROS 2 process is starting or running: `walkman shm-clean`, the test suite at its
start, and after each test when no participant is alive (`only_when_idle`: every lock file on the
machine unheld; the suite's kill tests make zombies mid-run). It is not run at every
process-group start or after every killed node: it would hold a zombie port's lock while a new
participant takes that port ("Failed init_port ... open_and_lock_file failed"), and a live
process keeps its mapping of a port removed under it, so a new participant that reuses the port
number would never hear from it.
"""

from __future__ import annotations

import argparse
import fcntl
import os
import sys
import time
from pathlib import Path

SHM = Path("/dev/shm")
PREFIX = "fastrtps_"
LOCK_SUFFIX = "_el"


def _held(lock_path: Path) -> bool:
    """Whether a live process holds the flock of this lock file (a vanished file: no)."""
    try:
        fd = os.open(lock_path, os.O_RDONLY)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return False
    except OSError:
        return True
    finally:
        os.close(fd)


def live_participant_exists(directory: Path = SHM, min_age: float = 0.5) -> bool:
    """Whether any Fast DDS process is alive (holds a lock) or may be starting (a young file)."""
    now = time.time()
    for path in directory.glob(f"{PREFIX}*"):
        try:
            if now - path.stat().st_mtime < min_age:
                return True
        except FileNotFoundError:
            continue
        if path.name.endswith(LOCK_SUFFIX) and _held(path):
            return True
    return False


def remove_zombie_segments(
    directory: Path = SHM, min_age: float = 0.5, only_when_idle: bool = False
) -> list[str]:
    """Remove Fast DDS shared-memory files whose owner is gone; returns their names.

    Args:
        directory: where the segments are (/dev/shm).
        min_age: [s] lock files younger than this are left (a participant starting right now
            may not have taken its lock yet).
        only_when_idle: remove nothing while any participant lives or is starting (see the
            module docstring: a live one keeps its mappings of the removed files).
    """
    if only_when_idle and live_participant_exists(directory, min_age):
        return []
    removed: list[str] = []
    now = time.time()
    for lock_path in sorted(directory.glob(f"{PREFIX}*{LOCK_SUFFIX}")):
        name = lock_path.name[: -len(LOCK_SUFFIX)]
        try:
            if now - lock_path.stat().st_mtime < min_age:
                continue
            fd = os.open(lock_path, os.O_RDONLY)
        except OSError:  # gone meanwhile, or not ours to open
            continue
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:  # held: its owner lives
                continue
            for path in (directory / name, directory / f"sem.{name}_mutex", lock_path):
                try:
                    path.unlink()
                    removed.append(path.name)
                except FileNotFoundError:
                    pass
        finally:
            os.close(fd)
    # No lock file at all: a port a writer re-created for a dead reader (Fast DDS opens a
    # reader's port to write to it, creating it if missing) or a mutex whose port was removed.
    unowned = [
        (p, p.name) for p in directory.glob(f"{PREFIX}*") if not p.name.endswith(LOCK_SUFFIX)
    ]
    unowned += [
        (p, p.name[len("sem.") : -len("_mutex")]) for p in directory.glob(f"sem.{PREFIX}*_mutex")
    ]
    for path, name in sorted(unowned):
        try:
            if (
                not (directory / f"{name}{LOCK_SUFFIX}").exists()
                and now - path.stat().st_mtime >= min_age
            ):
                path.unlink()
                removed.append(path.name)
        except FileNotFoundError:
            pass
    return removed


def main(argv: list[str] | None = None) -> int:
    """`walkman shm-clean [--dir /dev/shm]`: remove zombie Fast DDS files, print what went."""
    parser = argparse.ArgumentParser(
        prog="walkman shm-clean",
        description="Remove the Fast DDS shared-memory files of killed processes. Run it when no "
        "ROS 2 process is running: a live one keeps its mapping of a removed port.",
    )
    parser.add_argument("--dir", type=Path, default=SHM, help="where the segments are")
    args = parser.parse_args(argv)
    removed = remove_zombie_segments(args.dir)
    for name in removed:
        print(f"removed {args.dir / name}")
    print(f"{len(removed)} files of dead Fast DDS participants removed", file=sys.stderr)
    return 0


__all__ = ["live_participant_exists", "main", "remove_zombie_segments"]
