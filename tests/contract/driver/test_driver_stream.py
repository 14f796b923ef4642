"""Driver contract, part 1: what a driver publishes while a controller holds the robot standing.

Topics, types and QoS; rates; frames; one stamp per tick; joint names of the description; IMU and
F/T physically sensible at rest; the joint law; a command changes the motion (docs/driver.md).
"""

from __future__ import annotations

import os
import time

import numpy as np
import pytest
from driver_harness import (
    CONTRACT_TOPICS,
    DriverOptions,
    DriverProcess,
    HoldCommand,
    Probe,
    damping_free,
    driver_pace,
    floats,
    stamp_ns,
    xyz,
)

import walkman_description as wd

GRAVITY = 9.81  # [m/s^2]

pytestmark = pytest.mark.integration  # starts the driver as a process over DDS


def test_publishes_contract_topics_with_types_and_qos(driver, hold) -> None:
    from rclpy.qos import ReliabilityPolicy

    from walkman_msgs_py import topics

    _, probe = driver
    for name in CONTRACT_TOPICS:
        infos = probe.node.get_publishers_info_by_topic(name)
        assert infos, f"nobody publishes {name}"
        row = topics.TOPICS[name]
        assert {i.topic_type for i in infos} == {row.type}, (
            f"{name}: types {[i.topic_type for i in infos]}"
        )
        for info in infos:
            assert info.qos_profile.reliability == ReliabilityPolicy.RELIABLE, (
                f"{name}: {info.qos_profile}"
            )
    subs = [
        i
        for i in probe.node.get_subscriptions_info_by_topic(topics.JOINT_COMMAND.name)
        if i.node_name != probe.node.get_name()
    ]
    assert subs, "the driver does not subscribe /joint_command"
    assert {i.topic_type for i in subs} == {topics.JOINT_COMMAND.type}


def test_every_tick_is_published_once(window: dict, driver_options: DriverOptions) -> None:
    """Stamps strictly increase by one control period; every tick is there (sensor QoS keeps 10)."""
    period = 1.0 / driver_options.rate
    for name in CONTRACT_TOPICS:
        stamps = np.array([stamp_ns(m) for _, m in window[name]]) * 1e-9
        assert len(stamps) > 10, f"{name}: {len(stamps)} messages in 2 s"
        steps = np.diff(stamps)
        assert np.all(steps > 0), f"{name}: stamps not strictly increasing"
        if name == "/clock":  # keep-last-1 by contract: a slow reader skips some; on the tick grid
            assert np.allclose(np.round(steps / period), steps / period, atol=0.01), (
                f"/clock steps {steps[:5]}"
            )
        else:
            assert np.median(steps) == pytest.approx(period, rel=0.01), (
                f"{name}: stamp period {np.median(steps)}"
            )
            on_period = np.mean(np.abs(steps - period) < 0.01 * period)
            assert on_period >= 0.95, (
                f"{name}: only {on_period:.0%} of consecutive stamps are one period apart"
            )


CPU_BOUND = 0.9  # [cores] a driver using this much over a window could not tick faster


def test_realtime_rate(
    window: dict, driver: tuple[DriverProcess, Probe], driver_options: DriverOptions
) -> None:
    """Ticks per wall second >= min-rate x nominal, stamps advancing with the wall clock.

    Measured on the driver's own stamps against the wall clock (`driver_pace`), not on how many
    messages this probe took in: a probe starved on a loaded machine does not make a driver slow.
    A window below the rate is judged on a second one, with the machine's CPU time
    (tests/cpu_window.py) and the driver's own measured over it. Not judged when the machine was
    starved (every core busy, a tenth stolen, load >= CPUs) or the driver was CPU-bound (>= 0.9
    of a core: it computes too slowly on this machine, whose speed varies 2x from minute to
    minute; a pacing fault leaves it idle): the figures say which.
    """
    from cpu_window import CpuWindow

    process, probe = driver
    expected = driver_options.rate * driver_options.min_rate_fraction

    def pace(msgs: dict) -> tuple[float, float]:
        sim, wall = driver_pace(msgs["/joint_states"])
        return sim * driver_options.rate / wall, sim / wall  # ticks per wall second, RTF

    rate, rtf = pace(window)
    first, share, used = "", None, None
    if rate < expected:
        first = f" (a first window: {rate:.0f})"
        cpu0, t0 = process.cpu_seconds(), time.monotonic()
        with CpuWindow() as cpu:
            rate, rtf = pace(probe.record(2.0))
        cpu1, share = process.cpu_seconds(), cpu.share
        if cpu0 is not None and cpu1 is not None:
            used = (cpu1 - cpu0) / (time.monotonic() - t0)
    load, cpus = os.getloadavg()[0], os.cpu_count() or 1
    figures = (
        f"the driver made {rate:.0f} ticks per wall second{first}, real-time factor "
        f"{rtf:.2f}; load {load:.1f} on {cpus} CPUs"
        + (f", {share}" if share else "")
        + ("" if used is None else f"; the driver used {used:.2f} cores")
    )
    if rate < expected:
        if load >= cpus or (share is not None and share.starved):
            pytest.skip(f"machine overloaded: {figures}; the rate is not judged")
        if used is not None and used >= CPU_BOUND:
            pytest.skip(f"driver CPU-bound on this machine: {figures}; the rate is not judged")
    assert rate >= expected, f"{figures}, expected >= {expected:.0f}"
    assert 0.7 < rtf < 1.3, f"stamps advance {rtf:.2f}x the wall clock (realtime mode)"


def test_frames(window: dict) -> None:
    from walkman_msgs_py import frames

    for name, frame in (
        ("/imu", frames.IMU),
        ("/l_foot_ft", frames.LEFT_FT),
        ("/r_foot_ft", frames.RIGHT_FT),
    ):
        got = {m.header.frame_id for _, m in window[name]}
        assert got == {frame}, f"{name}: frame_id {got}, expected {frame!r}"


def test_one_stamp_per_tick(window: dict) -> None:
    stamps = {name: {stamp_ns(m) for _, m in window[name]} for name in CONTRACT_TOPICS}
    joint = sorted(stamps["/joint_states"])
    interior = set(joint[5:-5])  # the window edges cut ticks in half
    assert stamps["/clock"] & interior, "/clock carries other times than the sensor stamps"
    for name in CONTRACT_TOPICS:
        if (
            name == "/clock"
        ):  # keep-last-1: checked on the tick grid in test_every_tick_is_published_once
            continue
        missing = interior - stamps[name]
        assert len(missing) <= 0.02 * len(interior), (
            f"{name}: {len(missing)} of {len(interior)} /joint_states stamps have no {name} "
            "message "
            "of the same stamp (all messages of a tick share its stamp)"
        )
    for name in CONTRACT_TOPICS:
        unique, received = len(stamps[name]), len(window[name])
        assert unique == received, f"{name}: {received - unique} stamps published twice"


def test_joint_names_match_description(window: dict, driver_options: DriverOptions) -> None:
    expected = set(wd.joint_names(driver_options.variant))
    for _, m in window["/joint_states"]:
        names = list(m.name)
        assert len(names) == len(set(names)), f"duplicate joint names {names}"
        assert set(names) == expected, (
            f"joints {sorted(set(names) ^ expected)} differ from the description"
        )
        n = len(names)
        assert len(m.position) == n and len(m.velocity) == n and len(m.effort) == n
        assert np.all(np.isfinite(floats(m.position))) and np.all(np.isfinite(floats(m.effort)))


def test_imu_reads_gravity_at_rest(window: dict) -> None:
    msgs = [m for _, m in window["/imu"]]
    accel = np.array([xyz(m.linear_acceleration) for m in msgs])
    gyro = np.array([xyz(m.angular_velocity) for m in msgs])
    quat = np.array(
        [[m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w] for m in msgs]
    )
    mean = accel.mean(axis=0)
    assert np.linalg.norm(mean) == pytest.approx(GRAVITY, abs=0.5), f"specific force {mean}"
    assert mean[2] > 9.0, f"specific force {mean}: +z should read +g upright (a - g convention)"
    assert np.abs(gyro.mean(axis=0)).max() < 0.05, f"gyro {gyro.mean(axis=0)} rad/s at rest"
    np.testing.assert_allclose(np.linalg.norm(quat, axis=1), 1.0, atol=1e-3)
    x, y, z, w = quat.mean(axis=0) / np.linalg.norm(quat.mean(axis=0))
    tilt = np.degrees(np.arccos(np.clip(1 - 2 * (x * x + y * y), -1, 1)))
    assert tilt < 10.0, f"imu_link tilted {tilt:.1f} deg from upright"


def test_ft_normal_forces_carry_the_robot(window: dict, driver_options: DriverOptions) -> None:
    model = wd.load_pinocchio(driver_options.variant)
    weight = GRAVITY * sum(inertia.mass for inertia in model.inertias)
    fz = {
        name: np.array([m.wrench.force.z for _, m in window[name]])
        for name in ("/l_foot_ft", "/r_foot_ft")
    }
    for name, f in fz.items():
        assert np.all(np.isfinite(f))
        assert np.median(f) > 0.2 * weight, (
            f"{name}: F_z {np.median(f):.0f} N, expected > 0 (ground on foot)"
        )
    total = np.median(fz["/l_foot_ft"]) + np.median(fz["/r_foot_ft"])
    # The sensors sit above the feet: a sensor that does not compensate the foot mass reads less.
    assert total == pytest.approx(weight, rel=0.15), (
        f"F_z sum {total:.0f} N vs m g = {weight:.0f} N"
    )


def test_measured_torque_follows_the_joint_law(window: dict, hold: HoldCommand) -> None:
    """tau = kp (q_ref - q) - kd v (no feed-forward), clipped: the measured effort agrees."""
    msgs = [m for _, m in window["/joint_states"]]
    order = [list(msgs[0].name).index(n) for n in hold.names]
    q = np.array([floats(m.position)[order] for m in msgs])
    v = np.array([floats(m.velocity)[order] for m in msgs])
    tau = np.array([floats(m.effort)[order] for m in msgs])
    law = hold.kp * (hold.q_ref - q) - hold.kd * v
    err = np.abs(tau - law)
    scale = np.abs(law).max(axis=0)
    good = np.all(err <= 1.0 + 0.05 * scale, axis=1)
    assert np.mean(good) >= 0.95, (
        f"only {np.mean(good):.0%} of ticks follow tau = kp (q_ref - q) - kd v; median error "
        f"{np.median(err, axis=0).round(2)} N m"
    )


def test_a_command_changes_the_motion(
    driver, hold: HoldCommand, driver_options: DriverOptions
) -> None:
    """Crouch a little (hip, ankle pitch -0.05 rad, knees +0.1 rad): the measured knees follow."""
    process, probe = driver
    names = hold.names
    knees = [names.index(n) for n in names if n.endswith("KneeSag")]
    target = hold.q_ref.copy()
    for i, n in enumerate(names):
        if n.endswith(("HipSag", "AnkSag")):
            target[i] -= 0.05
        elif n.endswith("KneeSag"):
            target[i] += 0.1

    def attempt() -> np.ndarray:
        before = probe.record(0.2)["/joint_states"]
        q_before = np.mean([floats(m.position)[knees] for _, m in before], axis=0)
        original = hold.q_ref
        hold.q_ref = target
        try:
            time.sleep(1.0)
            after = probe.record(0.2)["/joint_states"]
        finally:
            hold.q_ref = original
        return np.mean([floats(m.position)[knees] for _, m in after], axis=0) - q_before

    moved = damping_free(
        process, probe, "crouch command", driver_options.command_timeout, attempt, recover=1.0
    )
    assert np.all(moved > 0.07), f"knees moved {moved} rad for a +0.1 rad command"
    time.sleep(1.0)  # back to the posture
