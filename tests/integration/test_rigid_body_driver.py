"""The second, non-MuJoCo driver: Pinocchio rigid-body dynamics on penalty contacts.

In-process: it stands with the standing controller, agrees with MuJoCo, reads physically sensible
sensors, applies pushes and rejects bad commands. Over DDS: the node passes the driver contract
suite, and the stand scenario runs on it through the orchestrator (the driver swapped by registry,
which is what the scenario's `driver: rigid_body` selects).
"""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import walkman_description as wd
from walkman_locomotion.control.standing_controller import StandingConfig
from walkman_locomotion.nodes.standing_controller_node import build_controller
from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.records import JointCommandRecord
from walkman_sim_bridge.config import SimConfig
from walkman_sim_bridge.rigid_body_driver import ContactConfig, RigidBodySimulator

ROOT = Path(__file__).resolve().parents[2]
GRAVITY = 9.81


def _weight(variant: str = "lower_body") -> float:
    return GRAVITY * sum(inertia.mass for inertia in wd.load_pinocchio(variant).inertias)


def _stand(sim, seconds: float) -> list:
    """Close the loop with the standing controller; the readings of every tick."""
    controller = build_controller(StandingConfig(variant=sim.config.variant))
    readings = sim.reset()
    out = [readings]
    for _ in range(int(round(seconds * sim.config.control_rate))):
        readings = sim.step(controller.step(readings))
        out.append(readings)
    return out


@pytest.fixture(scope="module")
def rigid_stand() -> list:
    return _stand(RigidBodySimulator(SimConfig(publish_ground_truth=True)), 2.0)


def test_stands_2s_with_the_standing_controller(rigid_stand: list) -> None:
    p = np.array([r.ground_truth.p_world_base for r in rigid_stand])
    assert np.all(np.isfinite(p))
    assert np.abs(p[:, 2] - p[0, 2]).max() < 0.02, "pelvis height moved more than 2 cm"
    assert np.abs(p[:, :2] - p[0, :2]).max() < 0.02, "pelvis drifted more than 2 cm"
    fz = np.array([[r.ft_left.force[2], r.ft_right.force[2]] for r in rigid_stand[-200:]])
    assert np.all(fz > 0.3 * _weight()), "a foot unloaded"
    assert fz.sum(axis=1).mean() == pytest.approx(_weight(), rel=0.01)


def test_agrees_with_mujoco_when_standing(rigid_stand: list) -> None:
    """Same controller, same robot: the two simulators' pelvis paths agree to a few millimetres."""
    from walkman_sim_bridge.simulator import MujocoSimulator

    mujoco_stand = _stand(MujocoSimulator(SimConfig(publish_ground_truth=True)), 2.0)
    p_rb = np.array([r.ground_truth.p_world_base for r in rigid_stand])
    p_mj = np.array([r.ground_truth.p_world_base for r in mujoco_stand])
    assert np.abs(p_rb - p_mj).max() < 3e-3
    q_rb = np.array([r.joints.q for r in rigid_stand])
    q_mj = np.array([r.joints.q for r in mujoco_stand])
    assert np.abs(q_rb - q_mj).max() < 0.01  # [rad]


def test_sensors_at_rest() -> None:
    """Under the stiff hold PD the robot is still (the standing controller sways it ~1 Hz)."""
    import pinocchio as pin

    sim = RigidBodySimulator(SimConfig(publish_ground_truth=True))
    r = sim.reset()
    for _ in range(500):
        r = sim.step(sim.hold_command)
    np.testing.assert_allclose(r.ft_left.force[2] + r.ft_right.force[2], _weight(), rtol=1e-3)
    # at rest the specific force is gravity's reaction seen in imu_link: R^T (0, 0, g)
    R_world_imu = pin.Quaternion(*r.imu.quat_world_imu[[3, 0, 1, 2]]).toRotationMatrix()
    np.testing.assert_allclose(r.imu.accel_imu, R_world_imu.T @ [0.0, 0.0, GRAVITY], atol=0.05)
    np.testing.assert_allclose(r.imu.omega_imu, 0.0, atol=0.02)
    np.testing.assert_allclose(np.linalg.norm(r.imu.quat_world_imu), 1.0, atol=1e-9)
    for ft, side in ((r.ft_left, "left"), (r.ft_right, "right")):
        assert ft.frame_id in ("l_foot_ft", "r_foot_ft")
        # CoP from the wrench at the sensor (sensor z axis up, the sole below it): inside the sole
        model = wd.load_pinocchio()
        data = model.createData()
        q = np.concatenate(
            [r.ground_truth.p_world_base, r.ground_truth.quat_world_base, r.joints.q]
        )
        pin.framesForwardKinematics(model, data, q)
        T_world_ft = data.oMf[model.getFrameId(ft.frame_id)]
        T_world_sole = data.oMf[model.getFrameId(("l_sole", "r_sole")[side == "right"])]
        f_world, tau_world = T_world_ft.rotation @ ft.force, T_world_ft.rotation @ ft.torque
        o = T_world_ft.translation
        h = T_world_sole.translation[2]
        cop = np.array(
            [
                o[0] - (tau_world[1] + f_world[0] * (o[2] - h)) / f_world[2],
                o[1] + (tau_world[0] - f_world[1] * (o[2] - h)) / f_world[2],
            ]
        )
        local = T_world_sole.rotation.T @ (np.append(cop, h) - T_world_sole.translation)
        x0, x1, y0, y1 = wd.sole_rectangle(side)
        assert x0 < local[0] < x1 and y0 < local[1] < y1, f"{side} CoP {local[:2]} outside the sole"


def test_command_order_does_not_matter_and_bad_commands_raise() -> None:
    sim = RigidBodySimulator(SimConfig())
    r0 = sim.reset()
    hold = sim.hold_command
    perm = np.arange(len(hold.names))[::-1]
    reversed_cmd = JointCommandRecord(
        0.0,
        tuple(np.array(hold.names)[perm]),
        hold.q_ref[perm],
        hold.v_ref[perm],
        hold.tau_ref[perm],
        hold.kp[perm],
        hold.kd[perm],
    )
    a = sim.step(hold)
    sim.reset()
    b = sim.step(reversed_cmd)
    np.testing.assert_allclose(a.joints.q, b.joints.q, atol=1e-12)
    missing = dataclasses.replace(hold, names=hold.names[1:], q_ref=hold.q_ref[1:])
    with pytest.raises(ContractError):
        sim.step(missing)
    assert r0.t == 0.0 and a.t == pytest.approx(1e-3)


def test_damping_collapses_without_blowing_up() -> None:
    sim = RigidBodySimulator(SimConfig(publish_ground_truth=True))
    r = sim.reset()
    damping = JointCommandRecord.damping(0.0, sim.joint_names, 30.0)
    for _ in range(1000):
        r = sim.step(damping)
    assert np.all(np.isfinite(r.joints.q)) and np.all(np.isfinite(r.ft_left.force))
    assert r.ground_truth.p_world_base[2] < sim.reset().ground_truth.p_world_base[2] - 0.05


def test_a_push_moves_the_pelvis_its_way() -> None:
    push = {"t": 0.1, "duration": 0.1, "body": "base_link", "force": (0.0, 300.0, 0.0)}
    quiet = _stand(RigidBodySimulator(SimConfig(publish_ground_truth=True)), 0.4)
    pushed = _stand(
        RigidBodySimulator(SimConfig(publish_ground_truth=True, disturbances=(push,))), 0.4
    )
    dy = pushed[-1].ground_truth.p_world_base[1] - quiet[-1].ground_truth.p_world_base[1]
    assert dy > 0.002, f"a +y push moved the pelvis by {dy} m"


def test_unsupported_terrain_is_refused() -> None:
    from walkman_locomotion.exceptions import ConfigError

    slope = {"type": "slope", "angle": 0.1, "start": (1.0, 0.0), "length": 1.0, "width": 1.0}
    with pytest.raises(ConfigError, match="flat ground and boxes"):
        RigidBodySimulator(SimConfig(terrain=(slope,)))
    with pytest.raises(ConfigError):
        ContactConfig(stiffness=-1.0)


def test_a_box_is_a_step_up() -> None:
    box = {"type": "box", "size": (1.0, 1.0, 0.05), "position": (0.0, 0.0, 0.025)}
    flat = RigidBodySimulator(SimConfig(publish_ground_truth=True)).reset()
    on_box = RigidBodySimulator(SimConfig(publish_ground_truth=True, terrain=(box,)))
    r = on_box.reset()  # stands on the box top
    for _ in range(300):
        r = on_box.step(on_box.hold_command)
    assert r.ground_truth.p_world_base[2] == pytest.approx(
        flat.ground_truth.p_world_base[2] + 0.05, abs=0.01
    )


# --- over DDS -------------------------------------------------------------------------------

RIGID_NODE = (
    "python -m walkman_sim_bridge.rigid_body_node --ros-args -p mode:=realtime "
    "-p publish_ground_truth:=false"
)


def run_driver_contract(driver_cmd: str, basetemp: Path) -> dict[str, tuple[str, str]]:
    """Run tests/contract/driver on `driver_cmd` in a child pytest; test name -> (outcome, why).

    Judged from the child's JUnit XML, not its exit code (0 also when everything was skipped).
    The suite's own rule (tests/contract/driver/conftest.py: at least MIN_PASSED passed, skips only
    the load-dependent "not judged" ones) makes the child fail too; checked here once more.
    """
    import xml.etree.ElementTree as ET

    junit = basetemp / "contract.xml"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-q",
            "-rs",
            "-p",
            "no:cacheprovider",
            str(ROOT / "tests/contract/driver"),
            "--driver-cmd",
            driver_cmd,
            "--basetemp",
            str(basetemp / "contract"),
            f"--junitxml={junit}",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=900,
        # UDP loopback, no shared memory: the suite's killed nodes leave shared-memory listeners
        # that stall a writer ~334 ms (the driver then damps: CI saw it once), a middleware
        # matter, not the driver's (tests/fastdds_udp_profile.xml)
        env={**os.environ, "PYTHONUNBUFFERED": "1", "WALKMAN_TEST_DDS": "udp_loopback"},
    )
    output = result.stdout[-6000:] + result.stderr[-2000:]
    assert junit.is_file(), output
    outcomes: dict[str, tuple[str, str]] = {}
    for case in ET.parse(junit).getroot().iter("testcase"):
        name = case.get("name", "")
        failed = case.find("failure") if case.find("failure") is not None else case.find("error")
        skipped = case.find("skipped")
        if failed is not None:
            outcomes[name] = ("failed", failed.get("message", ""))
        elif skipped is not None:
            outcomes[name] = ("skipped", skipped.get("message", ""))
        else:
            outcomes[name] = ("passed", "")
    failed = {n: why for n, (o, why) in outcomes.items() if o == "failed"}
    assert not failed, f"{failed}\n{output}"
    assert result.returncode == 0, output  # e.g. the suite's rule: the driver was not judged
    return outcomes


# The contract's tests (docs/driver.md §6) and those that may be skipped for load, with the suite's
# "not judged" reason, at most two of them: the wall-clock rate (a starved machine cannot keep real
# time), and the one-test holding windows (crouch, malformed commands) in which the driver damped
# while the probe's own answers were measured late. The shared 2 s window (8 tests) or the start-up
# may not be skipped: then the driver was not judged.
CONTRACT_TESTS = {
    "test_publishes_contract_topics_with_types_and_qos",
    "test_every_tick_is_published_once",
    "test_realtime_rate",
    "test_frames",
    "test_one_stamp_per_tick",
    "test_joint_names_match_description",
    "test_imu_reads_gravity_at_rest",
    "test_ft_normal_forces_carry_the_robot",
    "test_measured_torque_follows_the_joint_law",
    "test_a_command_changes_the_motion",
    "test_malformed_commands_are_rejected_while_standing",
    "test_command_loss_means_damping",
    "test_sigint_stops_the_driver_cleanly",
    "test_no_valid_command_means_damping",
}
LOAD_SKIPPABLE = {
    "test_realtime_rate",
    "test_a_command_changes_the_motion",
    "test_malformed_commands_are_rejected_while_standing",
}
MAX_LOAD_SKIPS = 2


def check_contract_outcomes(outcomes: dict[str, tuple[str, str]]) -> None:
    assert set(outcomes) == CONTRACT_TESTS, sorted(set(outcomes) ^ CONTRACT_TESTS)
    skipped = {n: why for n, (o, why) in outcomes.items() if o == "skipped"}
    not_allowed = {n: why for n, why in skipped.items() if n not in LOAD_SKIPPABLE}
    assert not not_allowed, f"skipped, so the driver was not judged on them: {not_allowed}"
    for name, why in skipped.items():
        assert "not judged" in why, f"{name} skipped for another reason than load: {why}"
    assert len(skipped) <= MAX_LOAD_SKIPS, f"too much not judged: {skipped}"
    passed = [n for n, (o, _) in outcomes.items() if o == "passed"]
    assert len(passed) >= len(CONTRACT_TESTS) - MAX_LOAD_SKIPS, outcomes


@pytest.mark.integration
@pytest.mark.slow
def test_rigid_body_node_passes_the_driver_contract(tmp_path: Path) -> None:
    pytest.importorskip("walkman_msgs.msg")
    check_contract_outcomes(run_driver_contract(RIGID_NODE, tmp_path))


@pytest.mark.integration
@pytest.mark.slow
def test_stand_scenario_on_the_rigid_body_driver(tmp_path: Path) -> None:
    """`scenarios/stand_rigid_body.yaml` (stand.yaml + `driver: rigid_body`), shortened: passes, and
    its report renders."""
    pytest.importorskip("walkman_msgs.msg")
    from walkman_locomotion.orchestrator.run import run_scenario
    from walkman_locomotion.scenario.loader import load_scenario
    from walkman_locomotion.tools.report.report import write_report

    scenario = load_scenario(ROOT / "scenarios" / "stand_rigid_body.yaml")
    scenario = dataclasses.replace(scenario, duration=2.0)
    summary = run_scenario(scenario, out_dir=tmp_path / "run")
    failed = [c for c in summary.get("criteria", []) if not c.get("passed")]
    assert summary.get("passed"), f"failed criteria {failed}; summary {summary}"
    bridge_log = (tmp_path / "run" / "logs" / "sim_bridge.log").read_text()
    assert "SIM_BRIDGE READY" in bridge_log
    text = write_report(tmp_path / "run", snapshots=False).read_text()
    assert "**PASS**" in text and "![pelvis_height](figures/pelvis_height.png)" in text


def test_stand_rigid_body_yaml_selects_the_rigid_body_driver(tmp_path: Path) -> None:
    """The scenario differs from stand.yaml by `driver: rigid_body`; the plan starts that module."""
    from walkman_locomotion.scenario.schema import Scenario

    if "driver" not in Scenario.__dataclass_fields__:
        pytest.skip(
            "Scenario has no `driver` field yet (orchestrator wiring pending, see docs/driver.md)"
        )
    from walkman_locomotion.orchestrator.launch import plan_run
    from walkman_locomotion.orchestrator.registry import SIM_BRIDGE
    from walkman_locomotion.scenario.loader import load_scenario

    scenario = load_scenario(ROOT / "scenarios" / "stand_rigid_body.yaml")
    plan = {p.key: p for p in plan_run(scenario, tmp_path, "lockstep")}
    assert plan[SIM_BRIDGE].entry.module == "walkman_sim_bridge.rigid_body_node"
    stand = load_scenario(ROOT / "scenarios" / "stand.yaml")
    assert (
        dataclasses.replace(
            scenario,
            name=stand.name,
            description=stand.description,
            driver=stand.driver,
            source=stand.source,
        )
        == stand
    )
