"""`walkman rerun`: re-run a node open loop on a recorded run with a changed parameter.

The node under test is this module itself, run as `python -m test_rerun` (tests/integration on the
PYTHONPATH): it republishes /joint_states on /scaled_joint_states with position, velocity and
effort multiplied by its double parameter `gain`. The original run is recorded with gain 1 (from
`RUN_DIR/params/test_rerun.yaml`, the orchestrator's layout); `--set gain=2` must give outputs of
exactly twice the recorded ones, matched by stamp.
"""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import yaml
from test_replay import (
    DURATION,
    PY,
    RATE,
    by_topic,
    private_group,
    publisher_spec,
    recorder_spec,
    wait_exit,
)

from walkman_locomotion.orchestrator.processes import NodeSpec, ProcessGroup
from walkman_locomotion.recording import mcap_io
from walkman_locomotion.tools import rerun
from walkman_msgs_py.time import message_stamp_nanoseconds

OUTPUT = "/scaled_joint_states"
KEY = "test_rerun"


# ------------------------------------------------------------ the node under test (-m test_rerun)


def gain_node_main() -> None:
    """Run the gain node: /joint_states x gain -> /scaled_joint_states (same header)."""
    import rclpy
    from rcl_interfaces.msg import ParameterDescriptor, ParameterType
    from rclpy.node import Node
    from sensor_msgs.msg import JointState

    from walkman_locomotion.nodes.runtime import run_node
    from walkman_msgs_py import topics
    from walkman_msgs_py.qos import make_subscription, qos_for

    class GainNode(Node):
        def __init__(self) -> None:
            super().__init__("gain_node")
            # typed like walkman's declare_config: an integer override would be rejected
            double = ParameterDescriptor(type=ParameterType.PARAMETER_DOUBLE)
            self.gain = self.declare_parameter("gain", 1.0, double).value
            self.publisher = self.create_publisher(JointState, OUTPUT, qos_for(topics.JOINT_STATES))
            make_subscription(self, topics.JOINT_STATES, self.on_state)
            self.get_logger().info(f"GAIN NODE READY gain={self.gain}")

        def on_state(self, msg: JointState) -> None:
            g = self.gain
            self.publisher.publish(
                JointState(
                    header=msg.header,
                    name=msg.name,
                    position=[g * x for x in msg.position],
                    velocity=[g * x for x in msg.velocity],
                    effort=[g * x for x in msg.effort],
                )
            )

    del rclpy
    run_node(GainNode)


@pytest.fixture
def group(tmp_path: Path) -> Iterator[ProcessGroup]:
    """The test's processes, on a private ROS domain; all stopped at the end."""
    with private_group(tmp_path) as processes:
        yield processes


# ---------------------------------------------------------------- fast tests (no processes)


def test_table_outputs_come_from_the_publisher_column() -> None:
    assert rerun.table_outputs("standing_controller") == ["/joint_command"]
    assert rerun.table_outputs("wbc") == ["/joint_command", "/wbc/diagnostics", "/estimated_state"]
    assert "/wbc/reference" in rerun.table_outputs("mpc_planner")
    assert rerun.table_outputs("standing") == []  # whole words only, not in standing_controller
    assert rerun.table_outputs("no_such_node") == []


def test_resolve_node_accepts_registry_keys_and_modules() -> None:
    key, entry = rerun.resolve_node("standing_controller")
    assert key == "standing_controller"
    assert entry.module == "walkman_locomotion.nodes.standing_controller_node"
    key, entry = rerun.resolve_node("pkg.nodes.my_node")
    assert (key, entry.module, entry.use_sim_time) == ("my_node", "pkg.nodes.my_node", True)
    with pytest.raises(ValueError, match="expected a module"):
        rerun.resolve_node("not a node")


def test_overrides_are_yaml_typed_and_ints_follow_float_originals(tmp_path: Path) -> None:
    parsed = rerun.parse_overrides(["gain=2", "name=abc", "flag=true", "v:=[1, 2.5]"])
    assert parsed == {"gain": 2, "name": "abc", "flag": True, "v": [1, 2.5]}
    with pytest.raises(ValueError, match="NAME=VALUE"):
        rerun.parse_overrides(["gain"])
    base = tmp_path / "test_rerun.yaml"
    original = {"gain": 1.0, "n": 3, "mpc": {"h": 0.1}}
    base.write_text(yaml.safe_dump({"/test_rerun": {"ros__parameters": original}}))
    _, entry = rerun.resolve_node("test_rerun")
    params = rerun.node_parameters(KEY, entry, base, {"gain": 2, "n": 4, "mpc.h": 1})
    assert params == {"gain": 2.0, "n": 4, "mpc.h": 1.0, "use_sim_time": True}
    assert isinstance(params["gain"], float) and isinstance(params["n"], int)


def test_a_rerun_wbc_does_not_wait_for_planners_or_a_recorder(tmp_path: Path) -> None:
    """The recorded /wbc/reference stands in for the planners: no planner lockstep in a rerun."""
    base = tmp_path / "wbc.yaml"
    original = {"reference_lockstep": True, "estimate_readers": 3, "startup_readers": 1}
    base.write_text(yaml.safe_dump({"/wbc": {"ros__parameters": original}}))
    _, entry = rerun.resolve_node("wbc")
    params = rerun.node_parameters("wbc", entry, base, {})
    assert params["reference_lockstep"] is False
    assert params["estimate_readers"] == 1 and params["startup_readers"] == 0


def test_compare_matches_unstamped_messages_by_order_and_nan_equals_nan(tmp_path: Path) -> None:
    from geometry_msgs.msg import Twist
    from rclpy.serialization import serialize_message

    from walkman_msgs_py import schemas

    schema = schemas.schema_text("geometry_msgs/msg/Twist").encode()
    path = tmp_path / "twists.mcap"
    with mcap_io.RawWriter(path) as writer:
        for k in range(4):
            for topic, dx in (("/cmd", 0.0), ("/rerun/cmd", 0.5 * k)):
                msg = Twist()
                msg.linear.x = k + dx
                msg.angular.z = float("nan")
                writer.write(
                    mcap_io.RawMessage(
                        topic, "geometry_msgs/msg/Twist", k, k, serialize_message(msg), schema
                    )
                )
    diff = rerun.compare(path, "/cmd", path, "/rerun/cmd")
    assert (diff.old, diff.new, diff.matched, diff.matched_by) == (4, 4, 4, "order")
    assert diff.max_abs == 1.5 and diff.worst == "linear.x"
    assert diff.rms == pytest.approx(np.sqrt((0 + 0.25 + 1 + 2.25) / 24))  # 6 fields x 4 messages
    assert diff.fields["linear.x"] == pytest.approx((np.sqrt(3.5 / 4), 1.5))
    assert diff.fields["angular.z"] == (0.0, 0.0)  # NaN in both: no difference
    table = rerun.format_diffs([diff])
    assert "/cmd" in table and "linear.x" in table and "angular.z" not in table


def test_walkman_cli_wires_replay_and_rerun() -> None:
    for command in ("replay", "rerun"):
        done = subprocess.run(
            [PY, "-m", "walkman_locomotion.orchestrator.cli", command, "--help"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert done.returncode == 0, done.stderr
        assert f"usage: walkman {command}" in done.stdout


# ---------------------------------------------------------------- the re-run over DDS


def record_gain_run(group: ProcessGroup, run_dir: Path) -> Path:
    """Record the synthetic run with the gain node at gain 1 (in the orchestrator's run layout)."""
    params = run_dir / "params" / f"{KEY}.yaml"
    params.parent.mkdir(parents=True)
    # startup_readers 1, as the orchestrator sets it: the gain node is READY only once the
    # recorder has matched its output (else its first answers are lost: CI saw 433 of 1000)
    params.write_text(
        yaml.safe_dump(
            {
                f"/{KEY}": {
                    "ros__parameters": {"gain": 1.0, "use_sim_time": True, "startup_readers": 1}
                }
            }
        )
    )
    out = run_dir / "run.mcap"
    recorder = group.start(recorder_spec("recorder", out))
    argv = [PY, "-m", KEY, "--ros-args", "-r", f"__node:={KEY}", "--params-file", str(params)]
    group.start(NodeSpec(KEY, argv, ready_line="WALKMAN NODE READY"))
    deadline = time.monotonic() + 20.0
    while f"recording discovered topic {OUTPUT}" not in recorder.tail(40):
        assert time.monotonic() < deadline, recorder.tail()
        time.sleep(0.1)
    publisher = group.start(
        publisher_spec("/joint_states:2", "/clock", "/cmd_vel", "/robot_description")
    )
    assert wait_exit(publisher, 60.0) == 0, publisher.tail()
    time.sleep(0.5)  # the gain node's last answers
    group.nodes[KEY].stop()
    assert recorder.stop() == 0, recorder.tail()
    return out


LOCKSTEP = ["--mode", "lockstep", "--lockstep-topic", OUTPUT]


@pytest.mark.integration
@pytest.mark.slow
@pytest.mark.parametrize("mode", [[], LOCKSTEP], ids=["timed", "lockstep"])
def test_rerun_with_double_gain_doubles_outputs(
    group: ProcessGroup, tmp_path: Path, mode: list[str]
) -> None:
    original = record_gain_run(group, tmp_path / "run")
    recorded = by_topic(original)
    n = int(round(RATE * DURATION))
    assert len(recorded["/joint_states"]) == n
    assert len(recorded[OUTPUT]) >= 0.5 * n  # the original gain node may drop some under load

    out = tmp_path / "rerun.mcap"
    argv = [
        PY,
        "-m",
        "walkman_locomotion.orchestrator.cli",
        "rerun",
        str(original),
        "--node",
        KEY,
        "--set",
        "gain=2",
        "--out",
        str(out),
        *mode,
    ]
    cli = group.start(NodeSpec("rerun", argv, sigint_timeout=10.0))
    assert wait_exit(cli, 120.0) == 0, cli.tail(40)
    printed = cli.tail(40)

    merged = by_topic(out)
    for topic, messages in recorded.items():  # the whole original run is kept, untouched
        assert [m.data for m in merged[topic]] == [m.data for m in messages], topic
    new_topic = "/rerun" + OUTPUT
    assert set(merged) == set(recorded) | {new_topic}  # nothing but the new outputs was added
    old = {message_stamp_nanoseconds(m): m for _, m in mcap_io.iter_decoded(original, [OUTPUT])}
    new = [m for _, m in mcap_io.iter_decoded(out, [new_topic])]
    if mode:
        assert len(new) == n  # lockstep: every tick answered
        assert f"mode: lockstep on {OUTPUT}" in printed
    else:
        assert len(new) >= 0.5 * n  # timed at rate 1: an overloaded machine drops some
    pairs = [
        (old[message_stamp_nanoseconds(m)], m) for m in new if message_stamp_nanoseconds(m) in old
    ]
    assert len(pairs) >= 0.5 * n
    for o, m in pairs:
        assert list(m.position) == [2.0 * x for x in o.position]
        assert list(m.velocity) == [2.0 * x for x in o.velocity]
        assert list(m.effort) == [2.0 * x for x in o.effort]

    # the printed difference: new - old = old, so its RMS is the RMS of the old values
    diff = rerun.compare(original, OUTPUT, out, new_topic)
    values = np.concatenate([np.r_[o.position, o.velocity, o.effort] for o, _ in pairs])
    assert diff.matched == len(pairs) and diff.matched_by == "stamp"
    assert diff.rms == pytest.approx(float(np.sqrt(np.mean(values**2))), rel=1e-9)
    assert diff.max_abs == pytest.approx(float(np.abs(values).max()))
    assert set(diff.fields) == {"position", "velocity", "effort"}
    row = next(line for line in printed.splitlines() if line.strip().startswith(OUTPUT))
    assert f"{diff.rms:.3g}" in row and str(len(pairs)) in row


if __name__ == "__main__":
    sys.exit(gain_node_main() or 0)
