"""Driver contract, part 2: malformed commands, command loss, shutdown (docs/driver.md).

In order on one driver: malformed commands interleaved with good ones are rejected (logged) and
the robot keeps standing; then the controller goes silent: after `command_timeout` the driver is
in damping mode (tau = -K_d qdot), logged, sensors finite; SIGINT ends it with exit code 0.
`test_driver_invalid_only.py`: only invalid commands also mean damping, without a crash.
"""

from __future__ import annotations

import re
import time

import numpy as np
import pytest
from driver_harness import (
    DriverOptions,
    HoldCommand,
    damping_fit,
    damping_free,
    effort_limits,
    finite_sensors,
    floats,
    malformed_commands,
)

import walkman_description as wd

GRAVITY = 9.81  # [m/s^2]

pytestmark = pytest.mark.integration  # starts the driver as a process over DDS


def test_malformed_commands_are_rejected_while_standing(
    driver, hold: HoldCommand, driver_options: DriverOptions
) -> None:
    process, probe = driver
    bad = malformed_commands(hold.names, hold.q_ref)

    def attempt() -> dict:
        hold.bad = lambda tick, stamp: bad[tick % len(bad)][1]  # a malformed after each good one
        try:
            window = probe.record(1.5)
        finally:
            hold.bad = None
        assert process.alive(), (
            f"the driver died on malformed commands:\n{process.output()[-3000:]}"
        )
        finite_sensors(window)
        return window

    what = "good commands interleaved with malformed ones"
    window = damping_free(process, probe, what, driver_options.command_timeout, attempt)
    ticks = len(window["/joint_states"])
    assert ticks > 50, (
        f"the driver stalled: {ticks} states in 1.5 s"
    )  # the rate is judged elsewhere
    model = wd.load_pinocchio(driver_options.variant)
    weight = GRAVITY * sum(inertia.mass for inertia in model.inertias)
    total = np.median([m.wrench.force.z for _, m in window["/l_foot_ft"]]) + np.median(
        [m.wrench.force.z for _, m in window["/r_foot_ft"]]
    )
    assert total == pytest.approx(weight, rel=0.2), (
        "the robot did not keep standing on the good commands"
    )
    q = np.array(
        [
            floats(m.position)[[list(m.name).index(n) for n in hold.names]]
            for _, m in window["/joint_states"]
        ]
    )
    assert np.abs(q - hold.q_ref).max() < 0.05, "a malformed command moved the joints"
    assert re.search(r"reject", process.output(), re.IGNORECASE), "rejected commands are not logged"


def test_command_loss_means_damping(
    driver, hold: HoldCommand, driver_options: DriverOptions
) -> None:
    """The controller goes silent: after `command_timeout` the driver damps the joints (logged)."""
    process, probe = driver
    probe.responder = None
    time.sleep(max(3 * driver_options.command_timeout, 0.2))
    window = probe.record(0.5)
    assert process.alive()
    finite_sensors(window)
    k, r2 = damping_fit(window, hold.names, effort_limits(driver_options.variant))
    assert k > 1.0 and r2 > 0.9, f"after the commands stopped: tau = -{k:.1f} v, R^2 = {r2:.2f}"
    assert re.search(r"damping", process.output(), re.IGNORECASE), (
        "entering damping mode is not logged"
    )


def test_sigint_stops_the_driver_cleanly(driver) -> None:
    process, _ = driver
    code = process.interrupt(timeout=10.0)
    assert code is not None, "the driver ignored SIGINT for 10 s"
    assert code == 0, f"exit code {code} on SIGINT:\n{process.output()[-3000:]}"
