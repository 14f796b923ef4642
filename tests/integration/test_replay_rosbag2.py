"""`walkman replay` of a bag written by an independent writer, and `--loop`, over real DDS.

The bag is written by `rosbags` (PyPI; its rosbag2 writer with MCAP storage: a bag directory with
metadata.yaml and `<name>_0.mcap`, CDR from rosbags' own serializer, log times a little after the
stamps like `ros2 bag record`). It is replayed while the project's recorder and a wall-clock
recorder listen; what arrives is compared with what rosbags wrote: topics, counts, bytes, the
fields as rclpy decodes them, and the pacing. `--loop` replays a short file again and again until
SIGINT: every pass arrives whole, in order, paced from its start.
"""

from __future__ import annotations

import signal
import time
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from test_replay import (  # noqa: F401 - group: the fixture (private ROS domain)
    PY,
    REPLAY,
    TYPES,
    by_topic,
    group,
    judged_after_one_stall,
    pace,
    recorder_spec,
    wait_exit,
    wallrec_spec,
)

from walkman_locomotion.orchestrator.processes import NodeSpec
from walkman_locomotion.recording import mcap_io
from walkman_msgs_py.time import message_stamp_nanoseconds

pytestmark = [pytest.mark.integration, pytest.mark.slow]

TS = get_typestore(Stores.ROS2_JAZZY)
RATE = 200.0  # [Hz] /clock and /joint_states
JOINTS = ["LHipLat", "LHipSag", "LKneeSag"]
T0 = 42.0  # [s] sim time of the first tick


def _stamp(t: float) -> object:
    sec = int(t)
    return TS.types["builtin_interfaces/msg/Time"](sec=sec, nanosec=int(round((t - sec) * 1e9)))


def write_bag(bag: Path, seconds: float) -> dict[str, list[tuple[int, object]]]:
    """A rosbag2 MCAP bag written by rosbags; returns topic -> [(log time ns, message object)]."""
    ty = TS.types
    Header, JointState = ty["std_msgs/msg/Header"], ty["sensor_msgs/msg/JointState"]  # noqa: N806
    Clock, Twist = ty["rosgraph_msgs/msg/Clock"], ty["geometry_msgs/msg/Twist"]  # noqa: N806
    Vector3, String = ty["geometry_msgs/msg/Vector3"], ty["std_msgs/msg/String"]  # noqa: N806
    written: dict[str, list[tuple[int, object]]] = {t: [] for t in TYPES}
    wall0 = 1_700_000_000_000_000_000  # [ns] rosbag2 log times are the recorder's wall clock
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = {t: writer.add_connection(t, TYPES[t], typestore=TS) for t in TYPES}

        def put(topic: str, log_time: int, msg: object) -> None:
            writer.write(conns[topic], log_time, TS.serialize_cdr(msg, TYPES[topic]))
            written[topic].append((log_time, msg))

        put("/robot_description", wall0, String(data="<robot name='from_rosbags'/>"))
        n = int(round(seconds * RATE))
        for k in range(n):
            t = T0 + k / RATE
            log_time = wall0 + 1_000_000 + int(k * 1e9 / RATE)  # received ~1 ms after the tick
            put("/clock", log_time, Clock(clock=_stamp(t)))
            put(
                "/joint_states",
                log_time + 20_000,
                JointState(
                    header=Header(stamp=_stamp(t), frame_id=""),
                    name=JOINTS,
                    position=np.array([np.sin(0.1 * k + i) for i in range(3)]),
                    velocity=np.full(3, 0.01 * k),
                    effort=np.array([k, -k, 0.5 * k], dtype=np.float64),
                ),
            )
            if k % 10 == 0:
                put(
                    "/cmd_vel",
                    log_time + 40_000,
                    Twist(
                        linear=Vector3(x=0.001 * k, y=0.0, z=0.0),
                        angular=Vector3(x=0.0, y=0.0, z=-0.002 * k),
                    ),
                )
    return written


def same_payload(received: bytes, sent: bytes) -> bool:
    """The bytes sent, as DDS delivers them: zero-padded to a multiple of 4 (rosbags' CDR of a
    string message is not; rclpy's and rosbag2's recordings hold the padded payload)."""
    pad = -len(sent) % 4
    return received == sent + b"\0" * pad or received == sent


def same_payloads(received: list[bytes], sent: list[bytes]) -> bool:
    return len(received) == len(sent) and all(map(same_payload, received, sent))


def _mcap_of(bag: Path) -> Path:
    assert (bag / "metadata.yaml").is_file()
    (path,) = bag.glob("*.mcap")
    return path


def test_replays_a_bag_written_by_rosbags(
    group,  # noqa: F811 - the pytest fixture imported from test_replay
    tmp_path: Path,
) -> None:
    seconds = 1.5
    written = write_bag(tmp_path / "bag", seconds)
    path = _mcap_of(tmp_path / "bag")
    n = int(round(seconds * RATE))

    def replay_once(attempt: int) -> tuple[tuple[Path, Path, bool], str]:
        again, wall = (
            tmp_path / f"replayed{attempt}.mcap",
            tmp_path / f"replayed_wall{attempt}.mcap",
        )
        recorder = group.start(recorder_spec(f"recorder{attempt}", again))
        wallrec = group.start(wallrec_spec(wall, list(TYPES)))
        replay = group.start(
            NodeSpec(
                f"replay{attempt}", [*REPLAY, str(path), "--wait-for", *TYPES, "--subscribers", "2"]
            )
        )
        assert wait_exit(replay, 60.0) == 0, replay.tail()
        assert f"done: {2 * n + n // 10 + 1} messages" in replay.tail(), replay.tail()
        assert recorder.stop() == 0 and wallrec.stop() == 0
        # Delivery now and then stalls ~334 ms on this VM (a sample repaired late; the replay's
        # own publish calls were quick): the pacing is judged on a second replay then.
        clocks = [message_stamp_nanoseconds(m) for _, m in mcap_io.iter_decoded(again, ["/clock"])]
        expected = (np.array(clocks) - clocks[0]) * 1e-9
        measured = np.array([m.log_time for m in by_topic(wall)["/clock"]]) * 1e-9
        on_pace = len(measured) == len(expected) and abs(pace(expected, measured) - 1.0) <= 0.05
        return (again, wall, on_pace), replay.tail(3)

    (again, wall, _), _ = judged_after_one_stall(replay_once, lambda result: result[2])

    original = by_topic(path)
    for name, recorded in (("project recorder", by_topic(again)), ("wall", by_topic(wall))):
        assert {t: len(v) for t, v in recorded.items()} == {t: len(v) for t, v in written.items()}
        for topic, messages in original.items():  # the bytes rosbags wrote, untouched
            assert same_payloads([m.data for m in recorded[topic]], [m.data for m in messages]), (
                name,
                topic,
            )

    # rclpy decodes what rosbags serialized into the same values
    decoded: dict[str, list] = {}
    for raw, msg in mcap_io.iter_decoded(again):
        decoded.setdefault(raw.topic, []).append(msg)
    assert decoded["/robot_description"][0].data == "<robot name='from_rosbags'/>"
    for (_, sent), got in zip(written["/joint_states"], decoded["/joint_states"], strict=True):
        assert list(got.name) == JOINTS
        assert (got.header.stamp.sec, got.header.stamp.nanosec) == (
            sent.header.stamp.sec,
            sent.header.stamp.nanosec,
        )
        np.testing.assert_array_equal(np.asarray(got.position), sent.position)
        np.testing.assert_array_equal(np.asarray(got.effort), sent.effort)
    for (_, sent), got in zip(written["/cmd_vel"], decoded["/cmd_vel"], strict=True):
        assert (got.linear.x, got.angular.z) == (sent.linear.x, sent.angular.z)
    clocks = [message_stamp_nanoseconds(m) for m in decoded["/clock"]]
    assert clocks == [round((T0 + k / RATE) * 1e9) for k in range(n)]
    # the project's recorder stamps by the replayed clock: its log times are the sim times
    assert [m.log_time for m in by_topic(again)["/joint_states"]] == clocks

    # paced by the bag's /clock: receive times follow the sim times (median long-baseline slope)
    expected = (np.array(clocks) - clocks[0]) * 1e-9
    measured = np.array([m.log_time for m in by_topic(wall)["/clock"]]) * 1e-9
    slope = pace(expected, measured)
    assert slope == pytest.approx(1.0, abs=0.05), f"replayed at {1 / slope:.2f}x the bag's pace"


def test_loop_replays_the_whole_file_again_until_interrupted(
    group,  # noqa: F811 - the pytest fixture imported from test_replay
    tmp_path: Path,
) -> None:
    seconds = 0.5
    written = write_bag(tmp_path / "bag", seconds)
    path = _mcap_of(tmp_path / "bag")
    wall = tmp_path / "looped_wall.mcap"
    wallrec = group.start(wallrec_spec(wall, list(TYPES)))
    walkman_replay = [PY, "-m", "walkman_locomotion.orchestrator.cli", "replay"]  # the CLI
    replay = group.start(
        NodeSpec(
            "replay",
            [*walkman_replay, str(path), "--loop", "--wait-for", *TYPES],
            sigint_timeout=10.0,
        )
    )
    deadline = time.monotonic() + 60.0
    while "(clock timeline, rate 1)" not in replay.tail(40):  # the CLI logs it once matched
        assert replay.exit_code() is None, replay.tail()
        assert time.monotonic() < deadline, replay.tail()
        time.sleep(0.05)
    time.sleep(0.5 + 5 * seconds)  # the discovery delay, then about five passes
    assert replay.exit_code() is None, "--loop ended by itself:\n" + replay.tail()
    replay.proc.send_signal(signal.SIGINT)
    assert wait_exit(replay, 20.0) == 0, replay.tail()
    assert "stopped" in replay.tail(), replay.tail()
    assert wallrec.stop() == 0

    original = by_topic(path)
    received = by_topic(wall)
    one_pass = [m.data for m in original["/joint_states"]]
    got = [m.data for m in received["/joint_states"]]
    passes = len(got) // len(one_pass)
    assert passes >= 3, f"{len(got)} /joint_states, one pass has {len(one_pass)}"
    # pass after pass, the same messages in the same order (the last pass cut by the SIGINT)
    assert same_payloads(got, (one_pass * (passes + 1))[: len(got)])
    for topic in ("/cmd_vel", "/robot_description"):
        per_pass = [m.data for m in original[topic]]
        got = [m.data for m in received[topic]][: passes * len(per_pass)]
        assert same_payloads(got, per_pass * passes), topic
    # /clock starts over at each pass; each pass is paced like the bag (not published at once)
    clock = np.array(
        [message_stamp_nanoseconds(m) for _, m in mcap_io.iter_decoded(wall, ["/clock"])]
    )
    starts = np.flatnonzero(np.diff(clock) < 0) + 1
    assert len(starts) >= passes - 1 and np.all(clock[starts] == clock[0])
    arrival = np.array([m.log_time for m in received["/clock"]]) * 1e-9
    # Passes between two restarts; the first pass's arrival times show discovery, not pacing (its
    # reliable samples reach a late-matched reader in one burst).
    assert len(starts) >= 2, f"{len(starts) + 1} passes seen: too few whole ones to judge pacing"
    spans = np.array(
        [arrival[b - 1] - arrival[a] for a, b in zip(starts[:-1], starts[1:], strict=True)]
    )
    # each pass paced; one may meet a middleware stall (~0.33 s on this VM, see test_replay)
    off = np.abs(spans - (seconds - 1 / RATE)) > 0.1
    assert off.sum() <= (1 if len(spans) >= 3 else 0), f"passes took {np.round(spans, 3)} s"
    assert len(written["/joint_states"]) == len(one_pass)
