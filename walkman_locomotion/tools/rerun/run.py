"""`rerun`: start the node on a private ROS domain, feed it the recording, capture and compare."""

from __future__ import annotations

import contextlib
import logging
import os
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from walkman_locomotion.recording import mcap_io
from walkman_locomotion.tools.replay import CLOCK_TOPIC, Replayer, ReplayOptions
from walkman_locomotion.tools.rerun.capture import Capture, output_info
from walkman_locomotion.tools.rerun.comparison import compare
from walkman_locomotion.tools.rerun.lockstep import LockstepGate, make_gate
from walkman_locomotion.tools.rerun.merge import write_merged
from walkman_locomotion.tools.rerun.node_setup import (
    resolve_node,
    table_outputs,
    wait_node_ready,
    write_params,
)
from walkman_locomotion.tools.rerun.options import IGNORED, RerunOptions, RerunResult
from walkman_msgs_py import dds

log = logging.getLogger(__name__)


@contextlib.contextmanager
def _ros_session(domain: int) -> Iterator[Any]:
    """An rclpy node on its own context and ROS domain, spun in a background thread."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    os.environ.pop("ROS_LOCALHOST_ONLY", None)  # deprecated in Jazzy; conflicts with the range
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"  # as the node's (node_environment)
    os.environ.update(dds.environment())  # the graph's Fast DDS profile, as the node's
    context = Context()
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
        node.destroy_node()  # type: ignore[no-untyped-call]  # rclpy's Node: unannotated
        context.try_shutdown()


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
    params_file = write_params(key, entry, path, options, work)
    expected = list(options.outputs) if options.outputs is not None else table_outputs(key)
    domain, lock_fd = pr.allocate_domain_id()
    try:
        env = pr.node_environment(domain, work / "ros_log")
        with _ros_session(domain) as node, pr.ProcessGroup(work, env) as group:
            process, pubs, subs = _start_node(
                node, group, key, entry, params_file, domain, work, expected, options, progress
            )
            outputs, infos, inputs, fed = _outputs_and_inputs(
                node, key, options, recorded, expected, pubs, subs, progress
            )
            capture = Capture(node, infos, options.prefix)
            gate = make_gate(options, capture, outputs, recorded)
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


def _start_node(
    node: Any,
    group: Any,
    key: str,
    entry: Any,
    params_file: Path,
    domain: int,
    work: Path,
    expected: list[str],
    options: RerunOptions,
    progress: Callable[[str], None],
) -> tuple[Any, set[str], set[str]]:
    """Start node `key` in `group` with `params_file`; wait until it is ready.

    Returns:
        (its process, the topics it publishes, the topics it subscribes to).
    """
    from walkman_locomotion.orchestrator import processes as pr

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
    progress(f"starting {key} ({entry.module}) on ROS domain {domain}; log {work / key}.log")
    process = group.start(pr.NodeSpec(key, argv))
    pubs, subs = wait_node_ready(node, key, process, expected, options.ready_timeout)
    return process, pubs, subs


def _outputs_and_inputs(
    node: Any,
    key: str,
    options: RerunOptions,
    recorded: dict[str, mcap_io.TopicInfo],
    expected: list[str],
    pubs: set[str],
    subs: set[str],
    progress: Callable[[str], None],
) -> tuple[list[str], dict[str, mcap_io.TopicInfo], list[str], list[str]]:
    """The node's outputs and the recorded topics fed to it.

    Returns:
        (outputs compared, their type and schema, recorded topics replayed into the node, those
        of them the node subscribes to).

    Raises:
        ValueError: the node advertises no topic and `options.outputs` names none.
    """
    outputs = sorted(options.outputs if options.outputs is not None else pubs)
    if not outputs:
        raise ValueError(f"node {key} advertises no topic; name its outputs with --outputs")
    graph = dict(node.get_topic_names_and_types())
    infos = {n: output_info(recorded, n, (graph.get(n) or [None])[0]) for n in outputs}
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
    return outputs, infos, inputs, fed


def _feed(
    node: Any,
    path: Path,
    options: RerunOptions,
    inputs: list[str],
    fed: list[str],
    capture: Capture,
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
