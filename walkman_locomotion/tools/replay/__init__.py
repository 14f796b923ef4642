"""Replay a recorded run (MCAP, ROS 2 profile) on ROS 2 with its original timing (`walkman replay`).

- `options`: `ReplayOptions` (what to replay and how), `ReplayStats` (what was published).
- `stream`: due times of the recorded messages (`schedule`) and the read-ahead thread.
- `publishers`: writer QoS (`qos_for_topic`) and the publishers of the replayed topics.
- `replayer`: `Replayer`, the pacing loop publishing the recorded CDR bytes (also used by rerun).
- `cli`: the `walkman replay` command (`python -m walkman_locomotion.tools.replay`).
"""

from walkman_locomotion.tools.replay.cli import (
    build_parser,
    main,
    options_from_args,
    recording_file,
)
from walkman_locomotion.tools.replay.options import (
    CLOCK_TOPIC,
    CPU_BOUND_LATENESS,
    CPU_BOUND_NOTICE,
    CPU_BOUND_SHARE,
    TIMELINES,
    ReplayOptions,
    ReplayStats,
)
from walkman_locomotion.tools.replay.publishers import qos_for_topic
from walkman_locomotion.tools.replay.replayer import Replayer
from walkman_locomotion.tools.replay.stream import READ_AHEAD, read_ahead, schedule

__all__ = [
    "CLOCK_TOPIC",
    "CPU_BOUND_LATENESS",
    "CPU_BOUND_NOTICE",
    "CPU_BOUND_SHARE",
    "READ_AHEAD",
    "TIMELINES",
    "ReplayOptions",
    "ReplayStats",
    "Replayer",
    "build_parser",
    "main",
    "options_from_args",
    "qos_for_topic",
    "read_ahead",
    "recording_file",
    "schedule",
]
