"""Driver contract, part 3: a controller that sends only invalid (NaN) commands (docs/driver.md).

No valid command for `command_timeout` means damping mode, exactly as if the commands had stopped;
the driver keeps running and its sensors stay finite.
"""

from __future__ import annotations

import re
import time

import pytest
from driver_harness import (
    DriverOptions,
    HoldCommand,
    damping_fit,
    effort_limits,
    finite_sensors,
    malformed_commands,
)

pytestmark = pytest.mark.integration  # starts the driver as a process over DDS


def test_no_valid_command_means_damping(
    driver, hold: HoldCommand, driver_options: DriverOptions
) -> None:
    process, probe = driver
    bad = malformed_commands(hold.names, hold.q_ref)
    nan_only = bad[0][1]
    probe.responder = lambda stamp: nan_only  # only NaN commands from now on: none is valid
    time.sleep(max(3 * driver_options.command_timeout, 0.2))
    window = probe.record(0.5)
    assert process.alive(), f"the driver died on NaN commands:\n{process.output()[-3000:]}"
    finite_sensors(window)
    k, r2 = damping_fit(window, hold.names, effort_limits(driver_options.variant))
    assert k > 1.0 and r2 > 0.9, (
        f"measured torques are not a joint damping: tau = -{k:.1f} v, R^2 = {r2:.2f}"
    )
    assert re.search(r"damping", process.output(), re.IGNORECASE), (
        "entering damping mode is not logged"
    )
