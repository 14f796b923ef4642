"""`walkman replay` of a real `walkman run` recording, re-recorded by the project's recorder.

A 1 s lockstep stand (scenarios/stand.yaml cut to 1 s: bridge, standing controller, scenario,
recorder over DDS) is replayed by the CLI while the project's recorder (no /tf tap of its own: the
replayed /tf is recorded as it comes) and a wall-clock recorder of /clock listen. The second file
holds every topic of the first with the same message count and the same bytes, in the same order
per topic; the replayed /clock is paced as recorded (each message within 5 ms of its schedule, p95,
the constant transport latency removed; see test_replay.check_timing; after one middleware stall
judged on a second replay). The replay and its recorders talk over UDP loopback, without shared
memory (test_replay.loopback_group): the suite's killed and stopped nodes leave shared-memory
listeners that stall a writer ~334 ms, a middleware matter the timing would report as the
replay's.
"""

from __future__ import annotations

import dataclasses
import io
from pathlib import Path

import numpy as np
import pytest
from test_replay import (  # noqa: F401 - loopback_group: the fixture (private ROS domain, UDP)
    PY,
    by_topic,
    check_timing,
    judged_after_one_stall,
    loopback_group,
    recorder_spec,
    timing_errors,
    timing_passes,
    wait_exit,
    wallrec_spec,
)

from walkman_locomotion.orchestrator.processes import NodeSpec
from walkman_locomotion.recording import mcap_io
from walkman_msgs_py.time import message_stamp_nanoseconds

pytestmark = [pytest.mark.integration, pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def stand_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from walkman_locomotion.orchestrator.progress import Console
    from walkman_locomotion.orchestrator.run import run_scenario
    from walkman_locomotion.scenario.loader import load_scenario

    scenario = dataclasses.replace(load_scenario(ROOT / "scenarios" / "stand.yaml"), duration=1.0)
    out = tmp_path_factory.mktemp("stand_1s_replay")
    summary = run_scenario(scenario, out, console=Console(stream=io.StringIO()))
    assert summary["status"] == "ok", summary
    return out / "run.mcap"


def test_a_walkman_run_replays_into_the_same_recording(
    stand_run: Path,
    loopback_group,  # noqa: F811 - the pytest fixture imported from test_replay
    tmp_path: Path,
) -> None:
    group = loopback_group
    original = by_topic(stand_run)
    topics = sorted(original)
    sent_clock = np.array(
        [message_stamp_nanoseconds(m) for _, m in mcap_io.iter_decoded(stand_run, ["/clock"])]
    )

    def replay_once(attempt: int) -> tuple[np.ndarray, str]:
        again, wall = tmp_path / f"again{attempt}.mcap", tmp_path / f"wall{attempt}.mcap"
        spec = recorder_spec(f"recorder{attempt}", again)
        recorder = group.start(dataclasses.replace(spec, argv=[*spec.argv, "-p", "tf.rate:=0.0"]))
        wallrec = group.start(wallrec_spec(wall, ["/clock"]))
        replay = group.start(
            NodeSpec(
                f"replay{attempt}",
                [
                    PY,
                    "-m",
                    "walkman_locomotion.orchestrator.cli",
                    "replay",
                    str(stand_run),
                    "--wait-for",
                    "/clock",
                    "--subscribers",
                    "2",
                    "--delay",
                    "1.0",
                ],
            )
        )
        assert wait_exit(replay, 120.0) == 0, replay.tail()
        assert recorder.stop() == 0, recorder.tail()
        assert wallrec.stop() == 0, wallrec.tail()

        # /tf and /tf_static are tf2_msgs/TFMessage, which has no Python package here: the
        # replayer says it skips them (the recorder writes them from the schema text, see
        # docs/foxglove.md).
        unreplayable = {"/tf", "/tf_static"}
        for topic in unreplayable & set(topics):
            assert f"skipping {topic}" in replay.tail(200), replay.tail(200)
        replayable = [t for t in topics if t not in unreplayable]
        replayed = by_topic(again)
        assert sorted(replayed) == replayable, (sorted(replayed), replayable)
        for topic in replayable:  # every attempt: all of it, the same bytes
            sent = [m.data for m in original[topic]]
            got = [m.data for m in replayed[topic]]
            assert len(got) == len(sent), f"{topic}: {len(got)} of {len(sent)} replayed"
            assert got == sent, f"{topic}: payloads differ"  # both came through DDS: same bytes
            assert [m.schema for m in replayed[topic]][:1] == [m.schema for m in original[topic]][
                :1
            ]
        assert len(original["/joint_command"]) >= 1000  # a real 1 kHz run, every tick answered

        clock = np.array(
            [message_stamp_nanoseconds(m) for _, m in mcap_io.iter_decoded(wall, ["/clock"])]
        )
        np.testing.assert_array_equal(clock, sent_clock)
        arrival = np.array([m.log_time for m in by_topic(wall)["/clock"]]) * 1e-9
        errors = timing_errors((clock - clock[0]) * 1e-9, arrival - arrival[0])
        return errors, replay.tail(3)

    errors, attempt = judged_after_one_stall(replay_once, timing_passes)
    check_timing(errors, "/clock of a replayed walkman run", attempt=attempt)
