"""Options and fixtures of the driver contract suite (docs/driver.md).

    pytest tests/contract/driver \
        --driver-cmd "python -m walkman_sim_bridge.node --ros-args -p mode:=realtime"

The driver runs as a child process on a private ROS_DOMAIN_ID with localhost discovery; a probe node
in the test process watches it. Each test module gets a fresh driver (`driver` fixture).
"""

from __future__ import annotations

import gc
import os
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from driver_harness import (
    DEFAULT_DRIVER_CMD,
    DriverOptions,
    DriverProcess,
    HoldCommand,
    Probe,
    damping_free,
    damping_lines,
    require_no_damping,
    robot_weight,
)


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("driver contract")
    group.addoption(
        "--driver-cmd",
        default=DEFAULT_DRIVER_CMD,
        help="command that starts the driver under test (a leading 'python' = this interpreter); "
        f"default: {DEFAULT_DRIVER_CMD!r}",
    )
    group.addoption("--driver-variant", default="lower_body", help="robot variant the driver runs")
    group.addoption("--driver-rate", type=float, default=1000.0, help="nominal control rate [Hz]")
    group.addoption(
        "--driver-min-rate",
        type=float,
        default=0.8,
        help="accepted fraction of the nominal rate in wall time (loaded CI machines)",
    )
    group.addoption(
        "--driver-command-timeout",
        type=float,
        default=0.1,
        help="the driver's command timeout [s] (damping after it)",
    )
    group.addoption(
        "--driver-startup-timeout",
        type=float,
        default=60.0,
        help="wait this long for the first /joint_states [s]",
    )


def _option(config: pytest.Config, name: str, default: object) -> object:
    # The option exists only when this conftest is an initial one (the suite named on the command
    # line); when collected from a plain `pytest`, the defaults apply.
    try:
        return config.getoption(name)
    except ValueError:
        return default


@pytest.fixture(scope="session")
def driver_options(pytestconfig: pytest.Config) -> DriverOptions:
    return DriverOptions(
        cmd=str(_option(pytestconfig, "--driver-cmd", DEFAULT_DRIVER_CMD)),
        variant=str(_option(pytestconfig, "--driver-variant", "lower_body")),
        rate=float(_option(pytestconfig, "--driver-rate", 1000.0)),  # type: ignore[arg-type]
        min_rate_fraction=float(_option(pytestconfig, "--driver-min-rate", 0.8)),  # type: ignore[arg-type]
        command_timeout=float(_option(pytestconfig, "--driver-command-timeout", 0.1)),  # type: ignore[arg-type]
        startup_timeout=float(_option(pytestconfig, "--driver-startup-timeout", 60.0)),  # type: ignore[arg-type]
    )


@pytest.fixture(scope="module")
def driver(
    driver_options: DriverOptions, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[tuple[DriverProcess, Probe]]:
    """(the driver process, a probe on its domain); the probe already receives /joint_states."""
    pytest.importorskip(
        "walkman_msgs.msg", reason="the interface package walkman_msgs is not installed"
    )
    from walkman_locomotion.orchestrator.processes import allocate_domain_id, node_environment

    tmp = tmp_path_factory.mktemp("driver")
    domain, lock_fd = allocate_domain_id(lo=101, hi=232)
    env = node_environment(domain, tmp / "ros_log")
    names = (
        "ROS_AUTOMATIC_DISCOVERY_RANGE",
        "ROS_LOCALHOST_ONLY",
        "FASTRTPS_DEFAULT_PROFILES_FILE",
    )
    saved = {k: os.environ.get(k) for k in names}
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"  # the probe discovers like the driver
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    if os.environ.get("WALKMAN_TEST_DDS") == "udp_loopback":  # see tests/fastdds_udp_profile.xml
        profile = str(Path(__file__).resolve().parents[2] / "fastdds_udp_profile.xml")
        env.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
        os.environ.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] = (
            profile
        )
    # The probe answers the driver from a thread of this process: a full garbage collection over
    # the recorded messages would stall it past the command timeout (and the driver would damp).
    gc_was_enabled = gc.isenabled()
    gc.disable()
    probe = Probe(domain)
    process = DriverProcess(driver_options.cmd, env, tmp / "driver.log")
    try:
        if not probe.wait_for("/joint_states", driver_options.startup_timeout, process.alive):
            pytest.fail(
                f"no /joint_states from `{driver_options.cmd}` within "
                f"{driver_options.startup_timeout} s; output:\n{process.output()[-3000:]}"
            )
        yield process, probe
    finally:
        probe.close()
        process.stop()
        if gc_was_enabled:
            gc.enable()
        os.close(lock_fd)
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


FT_TOPICS = ("/l_foot_ft", "/r_foot_ft")


START_TRIES = 3  # driver starts tried when the robot sank at start-up on a starved machine


@pytest.fixture(scope="module")
def hold(driver: tuple[DriverProcess, Probe], driver_options: DriverOptions) -> HoldCommand:
    """The probe's stiff PD to the first posture (answering from the first state): robot standing.

    When the driver damped at start-up (a starved machine delayed the first answers past its
    timeout: the robot sags, maybe falls), the driver is started again, up to START_TRIES times;
    the last start is used if the robot stands, else skipped on a starved machine (the probe's own
    answers late, or load >= CPUs: `require_no_damping`). Failed if the robot does not stand
    without any damping.
    """
    process, probe = driver
    weight = robot_weight(driver_options.variant)
    before = 0  # damping lines of the earlier starts
    for start in range(1, START_TRIES + 1):
        deadline = time.monotonic() + 5.0
        while probe.hold is None and time.monotonic() < deadline:
            time.sleep(0.01)
        assert probe.hold is not None, "the probe never answered a state"
        time.sleep(1.0)
        check = probe.record(0.3)
        fz = [
            np.median([m.wrench.force.z for _, m in check[n]] or [0.0])
            for n in ("/l_foot_ft", "/r_foot_ft")
        ]
        time.sleep(0.2)  # a damping episode at the end of the check reaches the log
        damped = damping_lines(process) > before
        standing = abs(sum(fz) - weight) <= 0.25 * weight
        if standing and (not damped or start == START_TRIES):
            return probe.hold
        what = f"start-up (F_z {sum(fz):.0f} N for m g = {weight:.0f} N, start {start})"
        if start == START_TRIES or not damped:
            # judged on the probe's own answers since its first of this start: late answers
            # skip, answers on time fail
            require_no_damping(
                process,
                before,
                what,
                probe,
                probe.sent[0] if probe.sent else None,
                driver_options.command_timeout,
            )
            pytest.fail(
                f"the robot does not stand under the hold command: F_z {fz} N, "
                f"m g = {weight:.0f} N (start {start}, damped {damped}); driver output:\n"
                + process.output()[-2000:]
            )
        before = damping_lines(process)
        process.restart(between=probe.forget)
        for name in ("/joint_states", *FT_TOPICS):
            if not probe.wait_for(name, driver_options.startup_timeout, process.alive):
                pytest.fail(f"no {name} after a restart:\n{process.output()[-3000:]}")
    raise AssertionError("unreachable")


@pytest.fixture(scope="module")
def window(
    driver: tuple[DriverProcess, Probe], hold: HoldCommand, driver_options: DriverOptions
) -> dict:
    """2 s of every topic while holding, without damping (tried again if commands came late)."""
    process, probe = driver
    timeout = driver_options.command_timeout
    return damping_free(process, probe, "holding window", timeout, lambda: probe.record(2.0))


# --- the suite judges the driver or fails -----------------------------------------------------
# A driver is only shown to pass when the suite actually ran: skipped checks are not passes. When
# the whole suite was collected, the session fails unless at least
# MIN_PASSED of its tests passed and every skip is one of the documented load-dependent ones
# (docs/driver.md §6): `test_realtime_rate` on an overloaded machine, or a holding window in which
# the driver damped because the commands were late ("not judged"). A run of part of the suite (-k,
# one file) is not held to it.

SUITE_DIR = os.path.dirname(os.path.abspath(__file__))
SUITE_SIZE = 14  # tests in this directory (docs/driver.md §6)
MIN_PASSED = 12  # at most two load-dependent skips
LOAD_SKIP = "not judged"
_suite: set[str] = set()  # node ids of this suite's tests in the session
_outcomes: dict[str, tuple[str, str]] = {}


def pytest_collection_finish(session: pytest.Session) -> None:
    _suite.update(i.nodeid for i in session.items if str(i.path).startswith(SUITE_DIR + os.sep))


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    if report.nodeid not in _suite:
        return
    if report.skipped:
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        _outcomes[report.nodeid] = ("skipped", reason)
    elif report.failed:
        _outcomes[report.nodeid] = ("failed", "")
    elif report.when == "call":
        _outcomes[report.nodeid] = ("passed", "")


def judged(outcomes: dict[str, tuple[str, str]]) -> list[str]:
    """Why a complete run of the suite does not show the driver passing ([] if it does)."""
    problems = []
    passed = [n for n, (o, _) in outcomes.items() if o == "passed"]
    skipped = {n: why for n, (o, why) in outcomes.items() if o == "skipped"}
    if len(outcomes) < SUITE_SIZE:
        problems.append(f"{len(outcomes)} of the suite's {SUITE_SIZE} tests ran")
    for name, why in skipped.items():
        if LOAD_SKIP not in why:
            problems.append(f"{name.split('::')[-1]} skipped, not for load: {why[:200]}")
    if len(passed) < MIN_PASSED:
        problems.append(
            f"only {len(passed)} tests passed (at least {MIN_PASSED} must); skipped: "
            + ", ".join(n.split("::")[-1] for n in skipped)
        )
    return problems


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    if len(_suite) < SUITE_SIZE or exitstatus != pytest.ExitCode.OK:
        return  # only part of the suite selected, or already failed
    problems = judged(_outcomes)
    if problems:
        reporter = session.config.pluginmanager.get_plugin("terminalreporter")
        if reporter is not None:
            reporter.write_line("driver contract: the driver was not judged:", red=True)
            for line in problems:
                reporter.write_line(f"  {line}", red=True)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
