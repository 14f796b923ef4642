"""The bridge's wall-clock bookkeeping: realtime command watchdog and the PROGRESS line."""

from __future__ import annotations

import re

from walkman_sim_bridge.pacing import CommandWatchdog, ProgressMeter


def test_watchdog_enters_damping_once_after_the_timeout_and_leaves_on_a_command() -> None:
    dog = CommandWatchdog(timeout=0.1, now=0.0)
    assert dog.update(False, 0.05) is None and not dog.damping
    line = dog.update(False, 0.11)
    assert dog.damping and "damping mode" in line and "0.1 s" in line
    assert dog.update(False, 0.5) is None  # logged once per transition
    assert "resumed" in dog.update(True, 0.6) and not dog.damping
    assert dog.update(True, 0.65) is None
    dog.restart(10.0)
    assert dog.update(False, 10.05) is None


def test_progress_line_once_per_period_with_the_real_time_factor() -> None:
    meter = ProgressMeter(now=100.0, sim_time=0.0)
    assert meter.update(100.5, 0.5) is None
    line = meter.update(101.0, 0.5)
    assert re.fullmatch(r"PROGRESS sim_time=0\.500 rtf=0\.500", line)
    assert meter.update(101.5, 1.0) is None
    assert meter.update(102.0, 2.5) == "PROGRESS sim_time=2.500 rtf=2.000"


def test_simstats_covers_the_loop_from_the_restart_to_the_last_tick() -> None:
    meter = ProgressMeter(now=0.0, sim_time=0.0)
    meter.restart(now=3.0, sim_time=0.0)  # after 3 s of start-up handshake: not counted
    for k in range(1, 2001):  # 2 s of sim in 4 s of wall
        meter.update(3.0 + 0.002 * k, 0.001 * k)
    assert meter.summary() == "SIMSTATS sim_s=2.0000 wall_s=4.0000 rtf=0.500"


def test_the_orchestrator_reads_the_loop_durations(tmp_path) -> None:
    from walkman_locomotion.orchestrator.progress import loop_durations

    log = tmp_path / "sim_bridge.log"
    assert loop_durations(log) == {}  # no log (a bridge that failed to start)
    log.write_text(
        "PROGRESS sim_time=1.000 rtf=0.9\nSIMSTATS sim_s=5.0000 wall_s=4.0000 rtf=1.250\n"
        "TICKSTATS node=sim_bridge median_us=1 p99_us=2 n=3\n"
    )
    assert loop_durations(log) == {"loop_sim_duration": 5.0, "loop_wall_duration": 4.0}
