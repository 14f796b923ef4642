"""`DriverProcess.cpu_seconds` (tests/contract/driver): the CPU time of the driver's session.

`test_realtime_rate` reads it to tell a driver that computes too slowly for the machine (busy)
from one whose pacing is wrong (idle).
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(
    0,
    str(
        next(p for p in Path(__file__).resolve().parents if p.name == "tests")
        / "contract"
        / "driver"
    ),
)
from driver_harness import DriverProcess  # noqa: E402

BUSY = "import time\nt = time.monotonic()\nwhile time.monotonic() - t < 3.0: pass"


def cores_used(process: DriverProcess, seconds: float = 1.0) -> float:
    time.sleep(0.5)  # past the interpreter's start-up
    c0, t0 = process.cpu_seconds(), time.monotonic()
    time.sleep(seconds)
    c1 = process.cpu_seconds()
    assert c0 is not None and c1 is not None
    return (c1 - c0) / (time.monotonic() - t0)


@pytest.mark.parametrize("wrapped", [False, True], ids=["direct", "in_a_shell"])
def test_a_busy_driver_uses_a_core(tmp_path: Path, wrapped: bool) -> None:
    cmd = f"python -c '{BUSY}'"
    if wrapped:  # the session's processes count, not only the one started
        cmd = f"sh -c \"{sys.executable} -c '{BUSY}'; true\""
    process = DriverProcess(cmd, dict(os.environ), tmp_path / "busy.log")
    try:
        assert cores_used(process) > 0.5  # ~1 on a 2-core machine running nothing else
    finally:
        process.stop()


def test_an_idle_driver_uses_none(tmp_path: Path) -> None:
    process = DriverProcess(
        "python -c 'import time; time.sleep(3)'", dict(os.environ), tmp_path / "idle.log"
    )
    try:
        assert cores_used(process) < 0.1
    finally:
        process.stop()


def test_a_finished_driver_has_no_cpu_time(tmp_path: Path) -> None:
    process = DriverProcess("python -c 'pass'", dict(os.environ), tmp_path / "done.log")
    process.proc.wait(30)
    assert process.cpu_seconds() is None
    process.stop()
