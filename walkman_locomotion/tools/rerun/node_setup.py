"""The node under re-run: which node, its parameters, its outputs, and when it is ready."""

from __future__ import annotations

import re
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from walkman_locomotion.tools.replay import CLOCK_TOPIC
from walkman_locomotion.tools.rerun.options import IGNORED, RerunOptions
from walkman_msgs_py import topics as contract

_WORD = r"(?<![A-Za-z0-9_]){}(?![A-Za-z0-9_])"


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


def write_params(key: str, entry: Any, path: Path, options: RerunOptions, work: Path) -> Path:
    """Write the node's params file (original run's + overrides) into `work`; return its path."""
    base = options.params_file or (path.parent / "params" / f"{key}.yaml")
    params = node_parameters(key, entry, base if base.is_file() else None, options.overrides)
    out = work / "params" / f"{key}.yaml"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(yaml.safe_dump({f"/{key}": {"ros__parameters": params}}, sort_keys=False))
    return out
