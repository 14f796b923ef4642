"""Re-run one node open loop on a recorded run, with changed parameters, and compare its outputs.

Starts the node as its own process (`python -m MODULE --ros-args -r __node:=KEY --params-file F`,
use_sim_time on) on a private ROS domain, replays every recorded topic except the node's outputs
into it (with the recorded /clock), records what it publishes, and writes an MCAP holding the
whole original run plus the new outputs under a prefix (`/rerun/joint_command` beside
`/joint_command`). Prints, per output topic, the difference new - old of the numeric fields of
messages matched by stamp. The node's parameters are the original run's (`RUN_DIR/params/KEY.yaml`
when present) with `--set` on top. Example:

    walkman rerun runs/stand/run.mcap --node standing_controller --set kp=300
"""

from __future__ import annotations

import argparse
import contextlib
import heapq
import logging
import os
import re
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from walkman_locomotion.recording import mcap_io
from walkman_locomotion.tools.replay import (
    CLOCK_TOPIC,
    Replayer,
    ReplayOptions,
    clock_ns,
    qos_for_topic,
)
from walkman_msgs_py import dds
from walkman_msgs_py import topics as contract
from walkman_msgs_py.errors import WalkmanError

log = logging.getLogger(__name__)

IGNORED = ("/rosout", "/parameter_events")  # every node has them; never inputs nor outputs
MODES = ("auto", "lockstep", "timed")
_WORD = r"(?<![A-Za-z0-9_]){}(?![A-Za-z0-9_])"


@dataclass(frozen=True)
class RerunOptions:
    """What to re-run and how.

    Attributes:
        node: registry key (`walkman_locomotion.orchestrator.registry.NODE_MODULES`) or a module
            with a `main()` runnable by `python -m` (its last name component is the node name).
        overrides: parameters set on top of the original ones (values as YAML would parse them).
        outputs: the node's output topics (None: the topic table's rows it publishes, plus whatever
            it advertises once started).
        out: output MCAP (None: `rerun_KEY.mcap` beside the recording).
        params_file: parameters of the original run (None: `RUN_DIR/params/KEY.yaml` if it exists).
        mode: 'lockstep' publishes the next /clock tick only once the node answered the previous
            one on `lockstep_topic` (stamp >= tick; the bridge's protocol, for controllers), as fast
            as the node goes; 'timed' replays with the recorded timing scaled by `rate` (planners);
            'auto' = lockstep when the node outputs /joint_command.
        lockstep_topic: output whose stamp answers a tick (None: /joint_command, else the first
            stamped output).
        lockstep_timeout: wall time to wait for an answer before going on (counted) [s].
        rate: replay speed factor in 'timed' mode [-] (< 1 gives a slow node more time per tick).
        prefix: topic prefix of the new outputs.
        ready_timeout: how long the node may take to start [s].
        settle: wall time without new outputs after the last input before the node is stopped [s].
    """

    node: str
    overrides: dict[str, Any] = field(default_factory=dict)
    outputs: tuple[str, ...] | None = None
    out: Path | None = None
    params_file: Path | None = None
    mode: str = "auto"
    lockstep_topic: str | None = None
    lockstep_timeout: float = 1.0
    rate: float = 1.0
    prefix: str = "/rerun"
    ready_timeout: float = 60.0
    settle: float = 1.0

    def __post_init__(self) -> None:
        """Validate the options."""
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")


@dataclass(frozen=True)
class TopicDiff:
    """New - old outputs of one topic.

    Attributes:
        topic: the original topic (the new one is prefixed).
        old: messages recorded.  new: messages the re-run published.  matched: pairs compared.
        rms: root mean square of the differences of all numeric fields of matched pairs.
        max_abs: largest absolute difference.  worst: field path where it occurs ('' if none).
        matched_by: 'stamp' (header stamps) or 'order' (messages without stamps).
        fields: field name without indices ('kp' for 'kp[3]') -> (rms, max_abs), in field order.
    """

    topic: str
    old: int
    new: int
    matched: int
    rms: float
    max_abs: float
    worst: str
    matched_by: str
    fields: dict[str, tuple[float, float]] = field(default_factory=dict)


@dataclass(frozen=True)
class RerunResult:
    """What a re-run did: output file, topics fed and compared, the differences, the node's log."""

    out: Path
    inputs: list[str]
    outputs: list[str]
    diffs: list[TopicDiff]
    node_log: Path


def table_outputs(key: str) -> list[str]:
    """Topics whose `publisher` column of the topic table names node `key` (as a whole word)."""
    word = _WORD.format(re.escape(key))
    return [t.name for t in contract.TOPICS.values() if re.search(word, t.publisher)]


def resolve_node(name: str) -> tuple[str, Any]:
    """(node key, registry entry) of a registry key or a module name (then a default entry)."""
    from walkman_locomotion.orchestrator.registry import NODE_MODULES, NodeEntry

    if name in NODE_MODULES:
        return name, NODE_MODULES[name]
    if "." not in name and not name.isidentifier():
        raise ValueError(f"node {name!r}: expected a module or one of {sorted(NODE_MODULES)}")
    return name.rsplit(".", 1)[-1], NodeEntry(name)


def parse_overrides(items: Sequence[str]) -> dict[str, Any]:
    """['gain=2', 'mpc.horizon=16'] -> {'gain': 2, 'mpc.horizon': 16} (values parsed as YAML)."""
    out: dict[str, Any] = {}
    for item in items:
        name, sep, value = item.replace(":=", "=", 1).partition("=")
        if not sep or not name:
            raise ValueError(f"--set {item!r}: expected NAME=VALUE")
        out[name] = yaml.safe_load(value)
    return out


def node_parameters(
    key: str, entry: Any, base_file: Path | None, overrides: dict[str, Any]
) -> dict[str, Any]:
    """The node's parameters: the original run's, `overrides` on top, use_sim_time as registered.

    `startup_readers` is 0: no recorder runs (the capture node is the outputs' only reader). The
    wbc's planner lockstep is off (`reference_lockstep`, `estimate_readers`): the recorded
    /wbc/reference stands in for the planners, which do not run.

    An int override becomes a float where the original value or the node's registered config says
    float (ROS rejects an integer for a double parameter).
    """
    from walkman_locomotion.orchestrator.launch import check_parameters, flatten

    base: dict[str, Any] = {}
    if base_file is not None:
        doc = yaml.safe_load(base_file.read_text()) or {}
        only = next(iter(doc.values())) if len(doc) == 1 else {}
        section = doc.get(f"/{key}") or doc.get(key) or only
        base = flatten(section.get("ros__parameters", {}))
    coerced = check_parameters("--set", key, entry, overrides)
    for name, value in coerced.items():
        if isinstance(base.get(name), float) and type(value) is int:
            coerced[name] = float(value)
    for name, off in (
        ("startup_readers", 0),
        ("reference_lockstep", False),
        ("estimate_readers", 1),
    ):
        if name in base:
            base[name] = off
    return {**base, **coerced, "use_sim_time": bool(entry.use_sim_time)}


def _endpoints(node: Any, key: str) -> tuple[set[str], set[str]] | None:
    """(published, subscribed) topics of node `key` in the graph (None while it is not there)."""
    try:
        pubs = {n for n, _ in node.get_publisher_names_and_types_by_node(key, "/")}
        subs = {n for n, _ in node.get_subscriber_names_and_types_by_node(key, "/")}
    except Exception:  # rclpy raises NodeNameNonExistentError (not exported everywhere)
        return None
    return pubs - set(IGNORED), subs - set(IGNORED)


def wait_node_ready(
    node: Any, key: str, process: Any, expected: Sequence[str], timeout: float
) -> tuple[set[str], set[str]]:
    """Wait until node `key` has started: endpoints stable for 1 s.

    Started means: it subscribes to a topic besides /clock, advertises one of `expected` (if any
    is given), and its endpoints did not change for 1 s (constructors create them in a burst).

    Returns:
        (published, subscribed) topics of the node, without /rosout and /parameter_events.

    Raises:
        RuntimeError: the node exited or was not ready in `timeout` s (with its last output).
    """
    deadline = time.monotonic() + timeout
    last, stable_since = None, time.monotonic()
    while time.monotonic() < deadline:
        if process.exit_code() is not None:
            code = process.exit_code()
            raise RuntimeError(f"node {key} exited with code {code}:\n{process.tail()}")
        now = _endpoints(node, key)
        if now != last:
            last, stable_since = now, time.monotonic()
        elif now and now[1] - {CLOCK_TOPIC} and (not expected or set(expected) & now[0]):
            if time.monotonic() - stable_since > 1.0:
                return now
        time.sleep(0.1)
    raise RuntimeError(
        f"node {key} not ready after {timeout:.0f} s (endpoints {last}):\n{process.tail()}"
    )


class _Capture:
    """Raw subscriptions to the node's outputs; a message is logged at the latest replayed log time.

    Attributes:
        topics: the output topics (original names).
        stamped: those whose type starts with a header or a time (their stamps are tracked).
        messages: the outputs received, under their prefixed topics.
        stamps: original topic -> latest leading stamp received [ns] (stamped outputs only).
        replayer: the replay feeding the node (None before it exists).
        last_arrival: wall time of the latest output (time.monotonic) [s].
        subscriptions: the rclpy subscriptions.
    """

    def __init__(self, node: Any, outputs: dict[str, mcap_io.TopicInfo], prefix: str) -> None:
        from rclpy.qos import DurabilityPolicy, QoSProfile

        from walkman_msgs_py import schemas

        self.topics = set(outputs)
        self.messages: list[mcap_io.RawMessage] = []
        self.stamps: dict[str, int] = {}
        self.replayer: Replayer | None = None
        self.last_arrival = time.monotonic()
        self.subscriptions: list[Any] = []
        self.stamped = {n for n, info in outputs.items() if _has_leading_stamp(schemas, info.type)}
        self._answered = threading.Condition()
        for name, info in outputs.items():
            profile = qos_for_topic(name)
            depth = 1 if profile.durability == DurabilityPolicy.TRANSIENT_LOCAL else 1000
            qos = QoSProfile(
                depth=depth, reliability=profile.reliability, durability=profile.durability
            )
            callback = self._callback(name, prefix + name, info)
            self.subscriptions.append(
                node.create_subscription(
                    contract.message_class(info.type), name, callback, qos, raw=True
                )
            )

    def _callback(self, name: str, topic: str, info: mcap_io.TopicInfo) -> Callable[[bytes], None]:
        stamped = name in self.stamped

        def on_message(data: bytes) -> None:
            t = self.replayer.last_log_time if self.replayer is not None else 0
            self.messages.append(mcap_io.RawMessage(topic, info.type, t, t, data, info.schema))
            self.last_arrival = time.monotonic()
            if stamped:
                with self._answered:
                    self.stamps[name] = max(self.stamps.get(name, 0), clock_ns(data))
                    self._answered.notify_all()

        return on_message

    def wait_stamp(self, name: str, stamp: int, timeout: float) -> bool:
        """Wait until output `name` was received with a stamp >= `stamp` [ns]; False on timeout."""
        with self._answered:
            return self._answered.wait_for(lambda: self.stamps.get(name, -1) >= stamp, timeout)


def _has_leading_stamp(schemas: Any, type_name: str) -> bool:
    try:
        return bool(schemas.has_leading_stamp(type_name))
    except WalkmanError:  # .msg files not installed: treat as unstamped
        return False


class LockstepGate:
    """Replayer gate: hold each /clock tick until the node answered the previous one.

    Attributes:
        topic: the output whose stamp answers a tick.
        ticks: ticks gated.  timeouts: ticks the node did not answer within the timeout.
    """

    def __init__(self, capture: _Capture, topic: str, timeout: float) -> None:
        """Gate on output `topic` of `capture`, waiting at most `timeout` [s] per tick."""
        self.topic = topic
        self.ticks = 0
        self.timeouts = 0
        self._capture = capture
        self._timeout = timeout
        self._previous: int | None = None

    def __call__(self, raw: mcap_io.RawMessage) -> None:
        """Block before a /clock message until the previous tick is answered."""
        if raw.topic != CLOCK_TOPIC:
            return
        if self._previous is not None:
            self.ticks += 1
            if not self._capture.wait_stamp(self.topic, self._previous, self._timeout):
                self.timeouts += 1
        self._previous = clock_ns(raw.data)


def _output_info(
    recorded: dict[str, mcap_io.TopicInfo], name: str, graph_type: str | None
) -> mcap_io.TopicInfo:
    """Type and schema of an output: as recorded, else from the topic table / graph + .msg files."""
    if name in recorded:
        return recorded[name]
    from walkman_msgs_py import schemas

    type_name = contract.TOPICS[name].type if name in contract.TOPICS else graph_type
    if type_name is None:
        raise ValueError(f"output {name}: not recorded, not in the topic table, not advertised")
    schema = schemas.schema_text(type_name).encode()
    return mcap_io.TopicInfo(name, type_name, 0, "cdr", schema, "ros2msg")


def _make_gate(
    options: RerunOptions,
    capture: _Capture,
    outputs: Sequence[str],
    recorded: dict[str, mcap_io.TopicInfo],
) -> LockstepGate | None:
    """The lockstep gate of the options (None in timed mode).

    Raises:
        ValueError: lockstep asked but no stamped output to gate on, or no /clock recorded.
    """
    controller = contract.JOINT_COMMAND.name in outputs
    if options.mode == "timed" or (options.mode == "auto" and not controller):
        return None
    first_stamped = next((t for t in outputs if t in capture.stamped), None)
    topic = options.lockstep_topic or (contract.JOINT_COMMAND.name if controller else first_stamped)
    if topic is None or topic not in capture.stamped:
        raise ValueError(f"lockstep needs a stamped output; got {topic!r} among {list(outputs)}")
    if CLOCK_TOPIC not in recorded or CLOCK_TOPIC in outputs:
        raise ValueError(
            "lockstep needs a recorded /clock that the node does not publish; use --mode timed"
        )
    return LockstepGate(capture, topic, options.lockstep_timeout)


def write_merged(original: Path, new: list[mcap_io.RawMessage], out: Path, prefix: str) -> int:
    """Write the original run plus `new` messages, in log-time order; returns the message count.

    Messages of `original` under `prefix` (an earlier re-run's outputs) are left out: the new
    ones replace them.
    """
    new_sorted = sorted(new, key=lambda m: m.log_time)  # stable: arrival order within a log time
    kept = (m for m in mcap_io.iter_raw(original) if not m.topic.startswith(prefix + "/"))
    with mcap_io.RawWriter(out) as writer:
        for raw in heapq.merge(kept, new_sorted, key=lambda m: m.log_time):
            writer.write(raw)
    return writer.count


def compare(old_path: Path, topic: str, new_path: Path, new_topic: str) -> TopicDiff:
    """New - old numeric fields of one topic; messages matched by header stamp (else by order)."""
    old = [msg for _, msg in mcap_io.iter_decoded(old_path, [topic])]
    new = [msg for _, msg in mcap_io.iter_decoded(new_path, [new_topic])]
    stamped = bool(old) and all(mcap_io.stamp_ns(m) is not None for m in old + new)
    if stamped:
        by_stamp = {mcap_io.stamp_ns(m): m for m in reversed(old)}  # the first of a stamp wins
        pairs = [(by_stamp[s], m) for m in new if (s := mcap_io.stamp_ns(m)) in by_stamp]
    else:
        pairs = list(zip(old, new, strict=False))
    worst, max_abs = "", 0.0
    groups: dict[str, list[float]] = {}  # name -> [sum of squares, count, max abs]
    for a, b in pairs:
        fa, fb = mcap_io.numeric_fields(a), mcap_io.numeric_fields(b)
        for name in fa:
            if name not in fb or name.startswith("header.stamp"):
                continue
            d = fb[name] - fa[name]
            if d != d:  # NaN: equal only if both are NaN
                d = 0.0 if fa[name] != fa[name] and fb[name] != fb[name] else float("inf")
            g = groups.setdefault(re.sub(r"\[\d+\]", "", name), [0.0, 0, 0.0])
            g[0] += d * d
            g[1] += 1
            g[2] = max(g[2], abs(d))
            if abs(d) > max_abs:
                worst, max_abs = name, abs(d)
    n = sum(g[1] for g in groups.values())
    rms = float(np.sqrt(sum(g[0] for g in groups.values()) / n)) if n else float("nan")
    fields = {k: (float(np.sqrt(g[0] / g[1])), g[2]) for k, g in groups.items()}
    return TopicDiff(
        topic,
        len(old),
        len(new),
        len(pairs),
        rms,
        max_abs if n else float("nan"),
        worst,
        "stamp" if stamped else "order",
        fields,
    )


def format_diffs(diffs: Sequence[TopicDiff]) -> str:
    """The differences as an aligned table, the fields that differ indented below each topic."""
    names = [d.topic for d in diffs] + ["    " + k for d in diffs for k in d.fields]
    width = max(len(n) for n in [*names, "topic / field"])
    lines = [
        f"  {'topic / field':<{width}} {'old':>7} {'new':>7} {'matched':>8} {'rms':>10} "
        f"{'max|d|':>10}  worst field"
    ]
    for d in diffs:
        lines.append(
            f"  {d.topic:<{width}} {d.old:>7} {d.new:>7} {d.matched:>8} {d.rms:>10.3g} "
            f"{d.max_abs:>10.3g}  {d.worst or '-'} (by {d.matched_by})"
        )
        blank = " " * 25
        lines += [
            f"  {'    ' + name:<{width}} {blank} {rms:>10.3g} {max_abs:>10.3g}"
            for name, (rms, max_abs) in d.fields.items()
            if max_abs > 0
        ]
    return "\n".join(lines)


@contextlib.contextmanager
def _ros_session(domain: int) -> Iterator[Any]:
    """An rclpy node on its own context and ROS domain, spun in a background thread."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    os.environ.pop("ROS_LOCALHOST_ONLY", None)  # deprecated in Jazzy; conflicts with the range
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"  # as the node's (node_environment)
    os.environ.update(dds.environment())  # the graph's Fast DDS profile, as the node's
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain, signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("walkman_rerun", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, name="rerun-spin", daemon=True)
    spinner.start()
    try:
        yield node
    finally:
        executor.shutdown()
        spinner.join(timeout=5.0)
        node.destroy_node()
        context.try_shutdown()


def _write_params(key: str, entry: Any, path: Path, options: RerunOptions, work: Path) -> Path:
    """Write the node's params file (original run's + overrides) into `work`; return its path."""
    base = options.params_file or (path.parent / "params" / f"{key}.yaml")
    params = node_parameters(key, entry, base if base.is_file() else None, options.overrides)
    out = work / "params" / f"{key}.yaml"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(yaml.safe_dump({f"/{key}": {"ros__parameters": params}}, sort_keys=False))
    return out


def rerun(
    path: Path, options: RerunOptions, progress: Callable[[str], None] = log.info
) -> RerunResult:
    """Re-run `options.node` on the recording `path`; write the merged MCAP and compare outputs.

    Runs on a private ROS domain (locked, see `processes.allocate_domain_id`), localhost discovery,
    so neither a live system nor a concurrent run sees the replayed inputs.

    Args:
        path: the recorded run (walkman run.mcap or rosbag2 MCAP).
        options: node, parameter overrides, outputs, output file.
        progress: receives one line per step (the CLI prints them).

    Returns:
        The output file, the topics fed and compared, and the differences per output topic.

    Raises:
        ValueError: bad options (unknown node or topic, no outputs).
        RuntimeError: the node failed to start.
    """
    from walkman_locomotion.orchestrator import processes as pr

    key, entry = resolve_node(options.node)
    recorded = {n: t for n, t in mcap_io.topics(path).items() if n not in IGNORED}
    out = options.out or path.parent / f"rerun_{key}.mcap"
    if out.resolve() == path.resolve():
        raise ValueError(f"--out {out} is the recording itself; choose another file")
    work = out.parent / f"{out.stem}_logs"
    params_file = _write_params(key, entry, path, options, work)
    expected = list(options.outputs) if options.outputs is not None else table_outputs(key)
    domain, lock_fd = pr.allocate_domain_id()
    try:
        env = pr.node_environment(domain, work / "ros_log")
        with _ros_session(domain) as node, pr.ProcessGroup(work, env) as group:
            argv = [
                sys.executable,
                "-m",
                entry.module,
                "--ros-args",
                "-r",
                f"__node:={key}",
                "--params-file",
                str(params_file),
            ]
            progress(
                f"starting {key} ({entry.module}) on ROS domain {domain}; log {work / key}.log"
            )
            process = group.start(pr.NodeSpec(key, argv))
            pubs, subs = wait_node_ready(node, key, process, expected, options.ready_timeout)
            outputs = sorted(options.outputs if options.outputs is not None else pubs)
            if not outputs:
                raise ValueError(f"node {key} advertises no topic; name its outputs with --outputs")
            graph = dict(node.get_topic_names_and_types())
            infos = {n: _output_info(recorded, n, (graph.get(n) or [None])[0]) for n in outputs}
            produced = set(outputs) | pubs | set(expected)  # never fed back, even if not compared
            inputs = [
                n
                for n, t in recorded.items()
                if t.count and n not in produced and not n.startswith(options.prefix + "/")
            ]
            fed = sorted(set(inputs) & subs)
            progress(
                f"outputs {outputs}; feeding {len(inputs)} recorded topics "
                f"({', '.join(fed) or 'none'} subscribed by {key})"
            )
            capture = _Capture(node, infos, options.prefix)
            gate = _make_gate(options, capture, outputs, recorded)
            mode = f"lockstep on {gate.topic}" if gate else f"timed, rate {options.rate:g}"
            progress(f"mode: {mode}")
            _feed(node, path, options, inputs, fed, capture, gate, progress)
            if process.exit_code() is not None:
                progress(f"WARNING: {key} exited during the re-run (code {process.exit_code()})")
            code = process.stop()
            progress(f"{key} stopped (exit code {code}); {len(capture.messages)} new outputs")
    finally:
        os.close(lock_fd)
    count = write_merged(path, capture.messages, out, options.prefix)
    progress(f"wrote {out} ({count} messages)")
    diffs = [compare(path, name, out, options.prefix + name) for name in outputs]
    return RerunResult(out, inputs, outputs, diffs, work / f"{key}.log")


def _feed(
    node: Any,
    path: Path,
    options: RerunOptions,
    inputs: list[str],
    fed: list[str],
    capture: _Capture,
    gate: LockstepGate | None,
    progress: Callable[[str], None],
) -> None:
    """Replay `inputs` into the node (after its subscriptions matched); let its outputs settle."""
    replay_options = ReplayOptions(
        rate=options.rate,
        topics=tuple(inputs),
        clock=CLOCK_TOPIC not in capture.topics,
        timeline="log" if CLOCK_TOPIC in capture.topics else "auto",
        wait_for=tuple(fed),
        delay=0.5,
        paced=gate is None,
    )
    replayer = Replayer(node, path, replay_options, gate=gate)
    capture.replayer = replayer
    deadline = time.monotonic() + 10.0
    while any(s.get_publisher_count() == 0 for s in capture.subscriptions):
        if time.monotonic() > deadline:
            log.warning("some outputs' publishers not matched; their first messages may be lost")
            break
        time.sleep(0.02)
    replayer.run(lambda t, _: progress(f"  replayed t={t:.1f} s, {len(capture.messages)} outputs"))
    while time.monotonic() - capture.last_arrival < options.settle:
        time.sleep(0.05)
    if gate is not None and gate.timeouts:
        progress(
            f"WARNING: {gate.timeouts} of {gate.ticks} ticks not answered within "
            f"{options.lockstep_timeout:g} s"
        )


def build_parser() -> argparse.ArgumentParser:
    """The `walkman rerun` argument parser."""
    parser = argparse.ArgumentParser(
        prog="walkman rerun",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add = parser.add_argument
    add("mcap", type=Path, help="recorded run (walkman run.mcap or rosbag2 .mcap)")
    add("--node", required=True, help="registry key (standing_controller, wbc, ...) or module")
    add(
        "--set",
        action="extend",
        nargs="+",
        default=[],
        metavar="NAME=VALUE",
        help="parameter overrides (values parsed as YAML), e.g. --set kp=300 mpc.horizon=16",
    )
    add("--out", type=Path, help="output MCAP (default RUN_DIR/rerun_KEY.mcap)")
    add(
        "--outputs",
        nargs="+",
        metavar="TOPIC",
        help="the node's output topics (default: topic table + what it advertises)",
    )
    add("--params-file", type=Path, help="original parameters (default RUN_DIR/params/KEY.yaml)")
    add(
        "--mode",
        choices=MODES,
        default="auto",
        help="lockstep: next tick once the node answered (controllers); timed: recorded timing "
        "x --rate (planners); auto: lockstep if it outputs /joint_command",
    )
    add(
        "--lockstep-topic",
        metavar="TOPIC",
        help="output answering each tick (default /joint_command, else the first stamped one)",
    )
    add("--rate", type=float, default=1.0, help="timed mode: replay speed factor (default 1)")
    add("--prefix", default="/rerun", help="topic prefix of the new outputs (default /rerun)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run `walkman rerun` (argv without the program name): exit 0, 2 bad usage, 3 node failure."""
    args = build_parser().parse_args(list(sys.argv[1:] if argv is None else argv))
    try:
        if not args.mcap.is_file():
            raise ValueError(f"no such file: {args.mcap}")
        options = RerunOptions(
            node=args.node,
            overrides=parse_overrides(args.set),
            out=args.out,
            outputs=tuple(args.outputs) if args.outputs else None,
            params_file=args.params_file,
            mode=args.mode,
            lockstep_topic=args.lockstep_topic,
            rate=args.rate,
            prefix=args.prefix,
        )
        result = rerun(args.mcap, options, progress=lambda line: print(line, flush=True))
    except (ValueError, WalkmanError) as exc:
        print(f"walkman rerun: error: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:
        print(f"walkman rerun: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 3
    print(f"output differences, new ({options.prefix}/...) - old:")
    print(format_diffs(result.diffs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
