"""The process around the nodes: init, READY, the spin loop, and the clean-up at exit.

Nodes spin rclpy's EventsExecutor one `spin_once` at a time (its `spin()` dispatches nothing with
these wheels). SIGINT and SIGTERM set a stop flag rather than rclpy's handlers, which would shut
the context down before the acknowledgements are waited for.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from walkman_locomotion.nodes.runtime.node import journaled_topics
from walkman_locomotion.nodes.runtime.polling import take_leftovers
from walkman_locomotion.nodes.runtime.startup import (
    READY,
    declare_startup_readers,
    wait_for_acks,
    wait_for_readers,
)
from walkman_locomotion.nodes.runtime.stats import profiled

SWEEP_PERIOD = 0.1  # [s] wall: how often the loop takes messages no event announced


def make_executor(kind: str) -> Any:
    """'events' (rclpy.experimental.EventsExecutor, less CPU per message) or 'single'."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.experimental.events_executor import EventsExecutor

    return EventsExecutor() if kind == "events" else SingleThreadedExecutor()


def init_with_stop_flag(args: list[str] | None) -> list[int]:
    """`rclpy.init` without its signal handlers; SIGINT and SIGTERM append to the list returned."""
    import signal

    import rclpy
    from rclpy.signals import SignalHandlerOptions

    stop: list[int] = []
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop.append(signum))
    return stop


def run_node(
    make_node: Callable[[], Any], args: list[str] | None = None, executor: str = "events"
) -> None:
    """Spin one node: `run_nodes` with a single node."""
    run_nodes(lambda: [make_node()], args, executor)


def run_nodes(
    make_nodes: Callable[[], list[Any]], args: list[str] | None = None, executor: str = "events"
) -> None:
    """Spin the nodes of one process until SIGINT, SIGTERM or shutdown; then clean up.

    Before spinning, waits until each node's publishers have matched its `startup_readers`
    parameter's number of readers (set by the orchestrator: the recorder), then prints READY per
    node. At the end prints each node's TICKSTATS line (if it has `tick_stats`) and CPUSTATS
    (the process's, under the first node's name), and waits (<= 3 s) until their messages are
    acknowledged (`wait_for_acks`).

    Args:
        make_nodes: builds the nodes (after rclpy.init).
        args: command line (ROS arguments).
        executor: 'events' or 'single' (`make_executor`).
    """
    from rclpy.executors import ExternalShutdownException
    from rclpy.utilities import ok, try_shutdown

    stop = init_with_stop_flag(args)
    nodes: list[Any] = []
    cpu0 = None
    try:
        nodes = make_nodes()
        spinner = make_executor(executor)
        for node in nodes:
            spinner.add_node(node)
        for node in nodes:
            readers = declare_startup_readers(node)
            journaled = journaled_topics(node)
            wait_for_readers(node, spinner, readers, journaled, stopped=lambda: bool(stop))
        for node in nodes:
            print(f"{READY} {node.get_name()}", flush=True)
        cpu0 = time.process_time()
        with profiled(nodes[0].get_name()):
            spin_until_stopped(nodes, spinner, stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        print_stats(nodes, cpu0)
        for node in nodes:
            if ok():
                wait_for_acks(node)
            node.destroy_node()
        try_shutdown()


def spin_until_stopped(nodes: list[Any], spinner: Any, stop: list[int]) -> None:
    """`spin_once` until `stop` or shutdown; every `SWEEP_PERIOD` take the leftovers."""
    from rclpy.utilities import ok

    sweep = time.monotonic() + SWEEP_PERIOD
    while not stop:  # not spin(): EventsExecutor.spin() dispatches nothing
        spinner.spin_once(timeout_sec=0.1)
        if time.monotonic() >= sweep:  # a message no event announced: take it now
            if not ok():  # here, not at every event: the call is not free
                break
            for node in nodes:
                take_leftovers(node)
            sweep = time.monotonic() + SWEEP_PERIOD


def print_stats(nodes: list[Any], cpu0: float | None) -> None:
    """Each node's TICKSTATS line, then the process's CPUSTATS line (from `cpu0` on)."""
    for node in nodes:
        stats = getattr(node, "tick_stats", None)
        if stats is not None:
            print(stats.line(), flush=True)
    if nodes and cpu0 is not None:
        print(
            f"CPUSTATS node={nodes[0].get_name()} cpu_s={time.process_time() - cpu0:.3f}",
            flush=True,
        )
