"""Time series of a recorded run: the MCAP's messages decoded into numpy arrays for plotting.

The recording is read with the `mcap` reader and decoded with `mcap_ros2`'s schema-driven decoder,
so neither rclpy nor the built interface package is needed (the schemas travel in the file).
High-rate topics are decimated *before* decoding (by log time) to keep plotting a long run fast;
stamps come from the message headers (sim time).

Each topic becomes a `Series`: a stamp vector `t` (N,) [s] and named columns, (N,) or (N, k).
Field names say what and where: `p_com` (odom), `p_left`/`q_left` (sole position / xyzw), etc.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from walkman_locomotion.recording import mcap_io
from walkman_msgs_py import topics
from walkman_msgs_py.time import stamp_to_seconds

log = logging.getLogger(__name__)

DEFAULT_MAX_RATE = 250.0  # [Hz] plotting resolution of the 1 kHz topics


@dataclass(frozen=True)
class Series:
    """One topic as arrays.

    Attributes:
        t: header stamps [s], (N,), increasing.
        columns: column name -> (N,) or (N, k) float array.
        names: per-column labels for vector columns (e.g. joint names of `q`), may be empty.
    """

    t: np.ndarray
    columns: dict[str, np.ndarray]
    names: tuple[str, ...] = ()

    def __len__(self) -> int:
        """Number of samples."""
        return int(self.t.shape[0])

    def __getitem__(self, key: str) -> np.ndarray:
        """A column by name."""
        return self.columns[key]


@dataclass(frozen=True)
class RunSeries:
    """All plotted topics of one run.

    Attributes:
        path: the MCAP file.
        series: topic name -> Series (only topics present with at least one message).
        counts: topic name -> number of messages recorded (before decimation), every topic.
        texts: latched string topics (e.g. /robot_description) -> last value.
    """

    path: Path
    series: dict[str, Series] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)
    texts: dict[str, str] = field(default_factory=dict)

    def has(self, *names: str) -> bool:
        """True if every named topic has samples."""
        return all(n in self.series and len(self.series[n]) > 0 for n in names)

    def get(self, name: str) -> Series | None:
        """The topic's series, or None if absent."""
        return self.series.get(name)


def _stamp(m: Any) -> float:
    return stamp_to_seconds(m.header.stamp)


def _xyz(m: Any) -> list[float]:
    return [float(m.x), float(m.y), float(m.z)]


def _xyzw(m: Any) -> list[float]:
    return [float(m.x), float(m.y), float(m.z), float(m.w)]


def _joint_states(m: Any) -> dict[str, Any]:
    return {
        "names": tuple(m.name),
        "q": list(m.position),
        "v": list(m.velocity),
        "tau": list(m.effort),
    }


def _imu(m: Any) -> dict[str, Any]:
    return {
        "quat": _xyzw(m.orientation),
        "omega": _xyz(m.angular_velocity),
        "accel": _xyz(m.linear_acceleration),
    }


def _wrench(m: Any) -> dict[str, Any]:
    return {"force": _xyz(m.wrench.force), "torque": _xyz(m.wrench.torque)}


def _odometry(m: Any) -> dict[str, Any]:
    return {
        "p_base": _xyz(m.pose.pose.position),
        "q_base": _xyzw(m.pose.pose.orientation),
        "v_base": _xyz(m.twist.twist.linear),
    }


def _estimated_state(m: Any) -> dict[str, Any]:
    return {
        "p_base": _xyz(m.base_pose.position),
        "q_base": _xyzw(m.base_pose.orientation),
        "p_com": _xyz(m.com_position),
        "v_com": _xyz(m.com_velocity),
        "p_left": _xyz(m.left_sole_pose.position),
        "q_left": _xyzw(m.left_sole_pose.orientation),
        "p_right": _xyz(m.right_sole_pose.position),
        "q_right": _xyzw(m.right_sole_pose.orientation),
        "contact_left": float(m.left_contact),
        "contact_right": float(m.right_contact),
    }


def _reference(m: Any) -> dict[str, Any]:
    return {
        "p_com": _xyz(m.com_position),
        "p_zmp": _xyz(m.zmp),
        "p_left": _xyz(m.left_foot_pose.position),
        "q_left": _xyzw(m.left_foot_pose.orientation),
        "p_right": _xyz(m.right_foot_pose.position),
        "q_right": _xyzw(m.right_foot_pose.orientation),
        "contact_left": float(m.left_contact),
        "contact_right": float(m.right_contact),
    }


def _diagnostics(m: Any) -> dict[str, Any]:
    desired = {  # recordings before the desired CoP was in the message lack it
        f"cop_{side}_desired": _xyz(getattr(m, f"cop_{side}_desired"))
        for side in ("left", "right")
        if hasattr(m, f"cop_{side}_desired")
    }
    return desired | {
        "status": float(m.status),
        "dynamics_time": float(m.dynamics_time),
        "assembly_time": float(m.assembly_time),
        "solve_time": float(m.solve_time),
        "qp_iterations": float(m.qp_iterations),
        "com_position": _xyz(m.com_position),
        "com_desired": _xyz(m.com_desired),
        "cop_left": _xyz(m.cop_left),
        "cop_right": _xyz(m.cop_right),
        "zmp_measured": _xyz(m.zmp_measured),
        "zmp_desired": _xyz(m.zmp_desired),
        "force_left": _xyz(m.wrench_left.force),
        "force_right": _xyz(m.wrench_right.force),
        "contact_left": float(m.left_contact),
        "contact_right": float(m.right_contact),
    }


def _point(m: Any) -> dict[str, Any]:
    return {"p": _xyz(m.point)}


def _joint_command(m: Any) -> dict[str, Any]:
    return {"names": tuple(m.name), "q_ref": list(m.position), "tau_ref": list(m.effort)}


EXTRACTORS: dict[str, Callable[[Any], dict[str, Any]]] = {
    topics.JOINT_STATES.name: _joint_states,
    topics.IMU.name: _imu,
    topics.LEFT_FT.name: _wrench,
    topics.RIGHT_FT.name: _wrench,
    topics.GROUND_TRUTH.name: _odometry,
    topics.ESTIMATED_STATE.name: _estimated_state,
    topics.REFERENCE.name: _reference,
    topics.DIAGNOSTICS.name: _diagnostics,
    topics.ZMP_REFERENCE.name: _point,
    topics.JOINT_COMMAND.name: _joint_command,
}
"""What the report plots, per topic: decoded message -> {column: value}."""

FULL_RATE = frozenset({topics.DIAGNOSTICS.name})
"""Topics kept at full rate (solve-time spikes must not be decimated away)."""

TEXT_TOPICS = frozenset({topics.ROBOT_DESCRIPTION.name})


def _stack(rows: list[dict[str, Any]], stamps: list[float]) -> Series:
    """Rows of one topic -> Series; rows with a 'names' entry are reordered to the first's order."""
    names: tuple[str, ...] = rows[0].get("names", ())
    columns: dict[str, np.ndarray] = {}
    keys = [k for k in rows[0] if k != "names"]
    for row in rows if names else ():
        if row["names"] != names and set(row["names"]) == set(names):
            order = [row["names"].index(n) for n in names]
            for k in keys:
                if len(row[k]) == len(order):
                    row[k] = [row[k][i] for i in order]
    for k in keys:
        width = {len(r[k]) if isinstance(r[k], list) else -1 for r in rows}
        if len(width) != 1:
            # ragged (e.g. effort empty in some messages): pad with NaN to the widest row
            w = max(width)
            columns[k] = np.array([r[k] + [np.nan] * (w - len(r[k])) for r in rows], dtype=float)
        else:
            columns[k] = np.array([r[k] for r in rows], dtype=float)
    t = np.array(stamps, dtype=float)
    by_time = np.argsort(t, kind="stable")
    return Series(t[by_time], {k: v[by_time] for k, v in columns.items()}, names)


def load_run(
    path: str | Path, max_rate: float = DEFAULT_MAX_RATE, topic_names: Iterable[str] | None = None
) -> RunSeries:
    """Decode the plotted topics of a run.

    Args:
        path: the run's MCAP file.
        max_rate: keep at most this many messages per second per topic [Hz] (by log time),
            except the `FULL_RATE` topics; 0 keeps everything.
        topic_names: restrict to these topics (default: every topic in `EXTRACTORS`).

    Returns:
        The run's series; a topic that was not recorded is simply missing.

    Raises:
        FileNotFoundError: no such file.
    """
    path = Path(path)
    wanted = set(topic_names) if topic_names is not None else set(EXTRACTORS)
    min_gap_ns = int(1e9 / max_rate) if max_rate > 0 else 0
    rows: dict[str, list[dict[str, Any]]] = {}
    stamps: dict[str, list[float]] = {}
    counts: dict[str, int] = {}
    texts: dict[str, str] = {}
    last_kept: dict[str, int] = {}
    decoders = mcap_io.Decoders()
    undecodable: set[tuple[str, bytes]] = set()
    for raw in mcap_io.iter_raw(path, tolerant=True):
        topic, log_time = raw.topic, raw.log_time
        counts[topic] = counts.get(topic, 0) + 1
        if topic not in wanted and topic not in TEXT_TOPICS:
            continue
        if topic in EXTRACTORS and topic not in FULL_RATE and min_gap_ns:
            previous = last_kept.get(topic)
            if previous is not None and log_time - previous < min_gap_ns:
                continue
        decoder: Callable[[bytes], Any] | None = None
        if (raw.type, raw.schema) not in undecodable:
            try:
                decoder = decoders.decoder(raw)
            except Exception as exc:  # noqa: BLE001 - a foreign schema must not stop the plots
                log.warning("topic %s: undecodable schema %s (%s)", topic, raw.type, exc)
        if decoder is None:
            undecodable.add((raw.type, raw.schema))
            wanted.discard(topic)
            continue
        msg = decoder(raw.data)
        if topic in TEXT_TOPICS:
            texts[topic] = str(msg.data)
            continue
        try:
            row = EXTRACTORS[topic](msg)
            stamp = _stamp(msg)
        except AttributeError as exc:
            log.warning("topic %s: unexpected message layout (%s); skipped", topic, exc)
            wanted.discard(topic)
            continue
        last_kept[topic] = log_time
        rows.setdefault(topic, []).append(row)
        stamps.setdefault(topic, []).append(stamp)
    series = {name: _stack(rows[name], stamps[name]) for name in rows if rows[name]}
    return RunSeries(path, series, counts, texts)
