"""The orchestrator's progress display (walkman_locomotion/orchestrator/progress.py).

The bridge's own PROGRESS lines (walkman_sim_bridge.pacing.ProgressMeter) drive it: sim time of the
duration, real-time factor and wall time, redrawn in place on a terminal, every few seconds into a
log; node lines are shown prefixed by their node, and the progress line never hides one.
"""

from __future__ import annotations

import io

import pytest

from walkman_locomotion.orchestrator import progress
from walkman_locomotion.orchestrator.progress import Console, parse_progress
from walkman_sim_bridge.pacing import ProgressMeter


class Clock:
    def __init__(self, t: float = 1000.0) -> None:
        self.t = t

    def __call__(self) -> float:
        return self.t


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.fixture
def clock(monkeypatch: pytest.MonkeyPatch) -> Clock:
    c = Clock()
    monkeypatch.setattr(progress.time, "monotonic", c)
    return c


def bridge_lines() -> list[str]:
    """What the bridge prints over 3 s of wall time at a real-time factor of 0.25."""
    meter = ProgressMeter(now=0.0, sim_time=0.0)
    lines = [meter.update(now=0.5 * k, sim_time=0.125 * k) for k in range(1, 7)]
    return [line for line in lines if line]


def test_parses_the_bridge_progress_lines() -> None:
    lines = bridge_lines()
    assert lines == [
        "PROGRESS sim_time=0.250 rtf=0.250",
        "PROGRESS sim_time=0.500 rtf=0.250",
        "PROGRESS sim_time=0.750 rtf=0.250",
    ]
    assert [parse_progress(line) for line in lines] == [(0.25, 0.25), (0.5, 0.25), (0.75, 0.25)]
    # as the orchestrator reads it: after the ROS log prefix
    assert parse_progress("[INFO] [1.2] [sim_bridge]: PROGRESS sim_time=2.5e1 rtf=1.5") == (
        25.0,
        1.5,
    )
    nan = parse_progress("PROGRESS sim_time=0.000 rtf=nan")
    assert nan is not None and nan[1] != nan[1]
    assert parse_progress("PROGRESS rtf=1") is None and parse_progress("hello") is None


def test_status_shows_sim_time_of_duration_rtf_and_wall(clock: Clock) -> None:
    console = Console(stream=io.StringIO(), duration=5.0)
    clock.t += 2.5
    assert console.status() == "wall    2.5 s"  # before the first PROGRESS line
    console.line("sim_bridge", "PROGRESS sim_time=1.250 rtf=0.500")
    clock.t += 1.0
    assert console.status() == "sim   1.250/5.00 s  rtf  0.50  wall    3.5 s"
    assert Console(stream=io.StringIO()).status().startswith("wall")
    no_duration = Console(stream=io.StringIO())
    no_duration.line("sim_bridge", "PROGRESS sim_time=1.250 rtf=0.500")
    assert no_duration.status().startswith("sim   1.250 s  rtf  0.50")


def test_log_output_gets_progress_every_period_and_every_node_line(clock: Clock) -> None:
    out = io.StringIO()
    console = Console(stream=out, duration=0.75, plain_period=5.0)
    console.message("[walkman] run stand (lockstep)")
    clock.t += 6.0  # > plain_period: the next draw prints
    for line in bridge_lines():
        console.line("sim_bridge", line)
        clock.t += 1.0  # the first one draws, the next two are within the period
    console.line("standing_controller", "[INFO] ready")
    clock.t += 5.0
    console.tick()
    console.close()
    assert out.getvalue().splitlines() == [
        "[walkman] run stand (lockstep)",
        "[walkman] wall    0.0 s",  # the first draw, with the first message
        "[walkman] sim   0.250/0.75 s  rtf  0.25  wall    6.0 s",
        "[standing_controller] [INFO] ready",
        "[walkman] sim   0.750/0.75 s  rtf  0.25  wall   14.0 s",
    ]
    assert "PROGRESS" not in out.getvalue()


def test_terminal_redraws_one_line_in_place(clock: Clock) -> None:
    out = Terminal()
    console = Console(stream=out, duration=0.75)
    for line in bridge_lines():
        console.line("sim_bridge", line)
    text = out.getvalue()
    assert text.count("\r\033[K") == 3 and "\n" not in text  # each update redraws the line
    assert text.endswith("sim   0.750/0.75 s  rtf  0.25  wall    0.0 s")
    console.line("wbc", "[WARN] late reference")
    # the node line replaces the progress line, then the progress line comes back below it
    assert out.getvalue()[len(text) :] == (
        "\r\033[K[wbc] [WARN] late reference\n\r\033[Ksim   0.750/0.75 s  rtf  0.25  wall    0.0 s"
    )
    console.close()
    assert out.getvalue().endswith("rtf  0.25  wall    0.0 s\n")


def test_quiet_shows_only_warnings_errors_and_tracebacks(clock: Clock) -> None:
    out = io.StringIO()
    console = Console(stream=out, quiet=True, plain_period=1e9)
    clock.t = 0.0  # no periodic progress line
    for text in (
        "[INFO] ready",
        "[WARN] late",
        "[ERROR] bad",
        "Traceback (most recent call last):",
        "[FATAL] gone",
        "PROGRESS sim_time=1.000 rtf=1.000",
    ):
        console.line("node", text)
    assert out.getvalue().splitlines() == [
        "[node] [WARN] late",
        "[node] [ERROR] bad",
        "[node] Traceback (most recent call last):",
        "[node] [FATAL] gone",
    ]
