"""The driver's side of the loop (DEVELOPERS.md, "The loop", 3-4): start-up and lockstep waits.

A driver (the simulator bridge) publishes the initial state once its publishers are matched,
again every `republish` s of wall time until (in lockstep) it is answered; in lockstep each
later state waits for its answer, published again when left unanswered `republish` s (a
best-effort reader lost it).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from walkman_locomotion.nodes.runtime.lockstep import StateAnswers
from walkman_locomotion.nodes.runtime.polling import take_leftovers


def publish_initial_state(
    executor: Any,
    matched: Callable[[], bool],
    answered: Callable[[], bool],
    publish: Callable[[], None],
    republish: float,
) -> None:
    """Spin until `matched()`, then `publish()` every `republish` [s] until `answered()`."""
    from rclpy.utilities import ok

    again = None
    while ok() and not (again and answered()):
        if again is None and matched():
            again = time.monotonic()
        if again and time.monotonic() >= again:
            publish()
            again = time.monotonic() + republish
        executor.spin_once(timeout_sec=0.005)


def wait_for_answer(
    node: Any,
    executor: Any,
    answers: StateAnswers,
    publish: Callable[[], None],
    republish: float,
    t: float,
) -> list[bytes] | None:
    """Spin until the state the next step applies is answered: its answers (None: shutdown).

    Args:
        node: the driver's node (its leftovers are taken when an event was missed).
        executor: spins it.
        answers: the commands received per state.
        publish: publishes the state again.
        republish: [s] wall time after which the state is published again (logged).
        t: [s] sim time, for the log.
    """
    from rclpy.utilities import ok

    since = time.monotonic()
    while not (msgs := answers.answered()):
        executor.spin_once(timeout_sec=0.1)
        if msgs := answers.answered():
            break
        if not ok():
            return None
        take_leftovers(node)  # an answer no event announced
        if not answers.answered() and time.monotonic() - since > republish:
            node.get_logger().warning(
                f"t={t:.3f}: no answer for {republish} s (wall): publishing the state again"
            )
            publish()
            since = time.monotonic()
    return msgs


def wait_until(executor: Any, deadline: float, period: float) -> float:
    """Realtime: spin until the wall `deadline` [s]; the next one, `period` [s] on (catch up <= 20).

    A late tick still reads its commands (one `spin_once` without waiting first).
    """
    executor.spin_once(timeout_sec=0.0)
    while (wait := deadline - time.monotonic()) > 0.0:
        executor.spin_once(timeout_sec=wait)
    return max(deadline + period, time.monotonic() - 20 * period)


def run_driver(make_node: Callable[[], Any], args: list[str] | None = None) -> None:
    """Run a driver node until its `run(executor)` returns (exit 0), Ctrl-C or SIGTERM.

    rclpy's signal handlers: they shut the context down and the driver's loop returns. Prints
    SIM_BRIDGE READY before running, the node's TICKSTATS line at exit.

    Args:
        make_node: builds the node (after rclpy.init); it has `run(executor)`, `tick_stats`
            and `executor_kind` ('events' or 'single': `main.make_executor`).
        args: command line (ROS arguments).
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.utilities import ok, try_shutdown

    from walkman_locomotion.nodes.runtime.main import make_executor
    from walkman_locomotion.nodes.runtime.stats import profiled

    rclpy.init(args=args)
    node = None
    try:
        node = make_node()
        executor = make_executor(node.executor_kind)
        executor.add_node(node)
        print("SIM_BRIDGE READY", flush=True)
        with profiled(node.get_name()):
            node.run(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        if ok():  # a real error, not a publish racing the Ctrl-C / SIGTERM shutdown
            raise
    finally:
        if node is not None:
            print(node.tick_stats.line(), flush=True)
            node.destroy_node()
        try_shutdown()
