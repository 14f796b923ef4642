"""Pass/fail metrics and fall rules, computed from a run's recording (no rclpy).

A metric is a function `(run: RunRecording, scenario: Scenario, *, <args>) -> float` registered by
name with `@metric(...)`; its keyword-only parameters are the scenario's criterion arguments and
their annotations (str, float, int, bool) are checked when the scenario loads. A fall rule is
`(run, scenario, *, <args>) -> float | None` returning the sim time of the fall, or None.
To add a metric (CoP inside sole, friction use, torque limits, distance walked...) write one
decorated function here, or in a module imported by this one.
"""

from __future__ import annotations

import inspect
import math
import typing
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from walkman_locomotion.exceptions import WalkmanError
from walkman_locomotion.recording.run_reader import RunRecording
from walkman_locomotion.scenario.schema import Criterion, Scenario

GROUND_TRUTH = "/ground_truth/odom"


class MetricError(WalkmanError):
    """A metric cannot be computed from this recording (a topic is missing or empty)."""


@dataclass(frozen=True)
class MetricInfo:
    """A registered metric.

    Attributes:
        name: registry key.  fn: the function.  unit: of the value, for summaries.
        boolean: value is 1.0 (true) / 0.0; a criterion without bounds then means `min: 1`.
        doc: first docstring line.
    """

    name: str
    fn: Callable[..., float]
    unit: str
    boolean: bool
    doc: str


METRICS: dict[str, MetricInfo] = {}
FALL_RULES: dict[str, Callable[..., float | None]] = {}


def metric(
    name: str, unit: str = "", boolean: bool = False
) -> Callable[[Callable[..., float]], Callable[..., float]]:
    """Decorator registering a metric function under `name`."""

    def register(fn: Callable[..., float]) -> Callable[..., float]:
        METRICS[name] = MetricInfo(
            name, fn, unit, boolean, (fn.__doc__ or "").strip().splitlines()[0]
        )
        return fn

    return register


def fall_rule(name: str) -> Callable[[Callable[..., float | None]], Callable[..., float | None]]:
    """Decorator registering a fall rule under `name`."""

    def register(fn: Callable[..., float | None]) -> Callable[..., float | None]:
        FALL_RULES[name] = fn
        return fn

    return register


def arg_problems(fn: Callable[..., Any], args: dict[str, Any]) -> list[str]:
    """What is wrong with `args` for the keyword-only parameters of `fn` ([] if nothing)."""
    hints = typing.get_type_hints(fn)
    params = {n: p for n, p in inspect.signature(fn).parameters.items() if p.kind is p.KEYWORD_ONLY}
    problems = [
        f"unknown argument '{k}' (expected one of {sorted(params) or 'none'})"
        for k in args
        if k not in params
    ]
    problems += [
        f"missing argument '{n}'"
        for n, p in params.items()
        if p.default is p.empty and n not in args
    ]
    for k, v in args.items():
        if k not in params:
            continue
        want = hints.get(k, Any)
        ok = {
            str: isinstance(v, str),
            bool: isinstance(v, bool),
            int: isinstance(v, int) and not isinstance(v, bool),
            float: isinstance(v, (int, float)) and not isinstance(v, bool),
        }.get(want, True)
        if not ok:
            problems.append(f"argument '{k}': expected {want.__name__}, got {v!r}")
    return problems


# --- helpers -----------------------------------------------------------------------------------


def _require(run: RunRecording, topic: str) -> list[tuple[float, Any]]:
    msgs = run.messages(topic)
    if not msgs:
        raise MetricError(f"no messages on {topic} in {run.path} (recorded: {sorted(run.topics)})")
    return msgs


def _positions(
    msgs: list[tuple[float, Any]], get: Callable[[Any], Any]
) -> tuple[np.ndarray, np.ndarray]:
    t = np.array([m[0] for m in msgs])
    p = np.array([[get(m[1]).x, get(m[1]).y, get(m[1]).z] for m in msgs])
    return t, p


# --- metrics -----------------------------------------------------------------------------------


@metric("pelvis_height_deviation", unit="m")
def pelvis_height_deviation(run: RunRecording, scenario: Scenario, *, after: float = 0.0) -> float:
    """Max |z(t) - z(t0)| of the pelvis on /ground_truth/odom, t0 = first sample >= after [s]."""
    t, p = _positions(_require(run, GROUND_TRUTH), lambda m: m.pose.pose.position)
    z = p[t >= after, 2]
    if z.size == 0:
        raise MetricError(f"no {GROUND_TRUTH} sample after t = {after} s")
    return float(np.max(np.abs(z - z[0])))


@metric("topic_rate", unit="Hz")
def topic_rate(run: RunRecording, scenario: Scenario, *, topic: str) -> float:
    """Mean rate of `topic` in sim time over the recorded sim span (/clock): (n - 1) / span."""
    n = run.times(topic).size
    t0, t1 = run.sim_span()
    if n < 2 or t1 <= t0:
        return 0.0
    return (n - 1) / (t1 - t0)


@metric("message_count", unit="")
def message_count(run: RunRecording, scenario: Scenario, *, topic: str) -> float:
    """Number of messages recorded on `topic`."""
    return float(run.times(topic).size)


@metric("duration_reached", boolean=True)
def duration_reached(run: RunRecording, scenario: Scenario) -> float:
    """1 if the recorded sim time reached the scenario duration (within half a control tick)."""
    _, t1 = run.sim_span()
    return float(t1 >= scenario.duration - 0.5 / scenario.physics.control_rate)


# --- fall rules --------------------------------------------------------------------------------


@fall_rule("pelvis_height_below")
def pelvis_height_below(run: RunRecording, scenario: Scenario, *, threshold: float) -> float | None:
    """First sim time the ground-truth pelvis height is below `threshold` [m], else None."""
    t, p = _positions(_require(run, GROUND_TRUTH), lambda m: m.pose.pose.position)
    below = np.flatnonzero(p[:, 2] < threshold)
    return float(t[below[0]]) if below.size else None


@fall_rule("none")
def no_fall_rule(run: RunRecording, scenario: Scenario) -> float | None:
    """Never a fall (scenarios without a robot, e.g. orchestrator tests)."""
    return None


# --- evaluation --------------------------------------------------------------------------------


def evaluate_criterion(run: RunRecording, scenario: Scenario, c: Criterion) -> dict[str, Any]:
    """{metric, args, value, unit, min, max, passed[, error]} of one criterion."""
    info = METRICS[c.metric]
    lo = 1.0 if info.boolean and c.min is None and c.max is None else c.min
    out: dict[str, Any] = {
        "metric": c.metric,
        "args": dict(c.args),
        "unit": info.unit,
        "min": lo,
        "max": c.max,
    }
    try:
        value = float(info.fn(run, scenario, **c.args))
    except MetricError as e:
        return {**out, "value": None, "passed": False, "error": str(e)}
    ok = math.isfinite(value) and (lo is None or value >= lo) and (c.max is None or value <= c.max)
    return {**out, "value": value, "passed": bool(ok)}


def evaluate_fall(run: RunRecording, scenario: Scenario) -> dict[str, Any]:
    """{value: fell?, rule, args, t (fall time or None)[, error]}; value None if not evaluable."""
    out: dict[str, Any] = {"rule": scenario.fall.rule, "args": dict(scenario.fall.args)}
    try:
        t = FALL_RULES[scenario.fall.rule](run, scenario, **scenario.fall.args)
    except MetricError as e:
        return {**out, "value": None, "t": None, "error": str(e)}
    return {**out, "value": t is not None, "t": t}


# Metrics in other modules register on import (they use the helpers above).
from walkman_locomotion.scenario import (  # noqa: E402,F401
    contact_metrics,
    estimator_metrics,
    walking_metrics,
)
