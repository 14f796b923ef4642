"""Lockstep bookkeeping: which reference (wbc) or command (bridge) answers which state.

Stamps are integer nanoseconds (`walkman_msgs_py.time`), so matching is exact. DDS keeps the
order of one writer's samples: when the expected answer is missing, a later state's answer
stands in for it (that state or its answer was lost on a best-effort link).
"""

from __future__ import annotations

import time
from collections import OrderedDict, deque
from collections.abc import Callable
from typing import Any, Literal

from walkman_locomotion.planning.footsteps.decisions import plan_decided_at
from walkman_msgs_py import cdr
from walkman_msgs_py.records import LocomotionReferenceRecord, SensorReadings
from walkman_msgs_py.time import opens_period, seconds_to_nanoseconds


class ReferenceLockstep:
    """The wbc side: tick k uses the reference of its estimate of tick k - `lag`.

    With a `period` [ns] (the planner's `reference_period`) the planner answers only the first
    estimate of each window of sim time: tick k then uses the last estimate so answered by
    k - `lag` (DEVELOPERS.md, "The loop", 6).
    """

    def __init__(self, lag: int, period: int) -> None:
        """`lag` [ticks] >= 1; `period` [ns] (0: every estimate is answered)."""
        # [ns] stamps of the last `lag` estimates: the next tick needs the oldest's
        self._estimates: deque[int] = deque(maxlen=lag)
        # [ns] those of them the planner answers and the one before
        self._planned: deque[int] = deque(maxlen=lag + 1)
        self._period = period
        self._references: dict[int, LocomotionReferenceRecord] = {}  # by stamp [ns]

    @property
    def started(self) -> bool:
        """An estimate was published (the first tick waits for the planner instead)."""
        return bool(self._estimates)

    def ready(self, planner_ready: Callable[[], bool]) -> bool:
        """The next tick may go: its reference came (the first tick: `planner_ready()`)."""
        if not self._estimates:
            return planner_ready()
        return self.reference() is not None

    def add_reference(self, reference: LocomotionReferenceRecord) -> None:
        """Keep `reference` under its stamp."""
        self._references[seconds_to_nanoseconds(reference.t)] = reference

    def expected(self) -> int:
        """[ns] The estimate whose reference the next tick uses (call once `started`).

        That of k - `lag` or, with a `period`, the last the planner answered by then.
        """
        oldest = self._estimates[0]
        return max((s for s in self._planned if s <= oldest), default=oldest)

    def reference(self) -> LocomotionReferenceRecord | None:
        """The reference of the `expected` estimate if it came, else a later one's, else None."""
        expected = self.expected()
        if expected in self._references:
            return self._references[expected]
        later = [stamp for stamp in self._references if stamp > expected]
        return self._references[max(later)] if later else None

    def published(self, estimate_t: float) -> None:
        """Account for the estimate of stamp `estimate_t` [s]; forget references now too old."""
        stamp = seconds_to_nanoseconds(estimate_t)
        if opens_period(stamp, self._estimates[-1] if self._estimates else None, self._period):
            self._planned.append(stamp)
        self._estimates.append(stamp)
        expected = self.expected()
        for stamp in [s for s in self._references if s < expected]:
            del self._references[stamp]


class EstimatePeriods:
    """The planner side: which estimates are answered (the first of each `period` [ns]).

    A repeated estimate (a re-publication) is answered again if it was answered, else skipped.
    """

    def __init__(self, period: int) -> None:
        """`period` [ns] (0: every estimate)."""
        self.last_stamp: int | None = None  # [ns] of the last estimate
        self._answered: int | None = None  # [ns] of the last estimate answered
        self._period = period

    def classify(self, stamp: int) -> Literal["answer", "again", "skip"]:
        """What to do with the estimate of `stamp` [ns]: answer it, answer it again, skip it."""
        if self.last_stamp is not None and stamp <= self.last_stamp:
            return "again" if stamp == self._answered else "skip"
        opens = opens_period(stamp, self.last_stamp, self._period)
        self.last_stamp = stamp
        if not opens:
            return "skip"
        self._answered = stamp
        return "answer"


class StateAnswers:
    """The bridge side: the commands received for each of the last `delay` + 1 states.

    A step applies the answers to the state `delay` states back (`command_delay`).
    """

    def __init__(self, first_stamp: int, delay: int) -> None:
        """Start with the initial state of `first_stamp` [ns]."""
        self._answers: OrderedDict[int, list[bytes]] = OrderedDict({first_stamp: []})
        self._delay = delay

    def add(self, data: bytes) -> None:
        """Keep a serialized command if its stamp is one of the states kept."""
        if len(data) >= 12 and (answers := self._answers.get(cdr.stamp_ns(data))) is not None:
            answers.append(data)

    def published(self, stamp: int) -> None:
        """A new state of `stamp` [ns] was published: keep its answers, forget the oldest."""
        self._answers[stamp] = []
        while len(self._answers) > self._delay + 1:
            self._answers.popitem(last=False)

    def answered(self) -> list[bytes]:
        """The answers to the state the next step applies; if none, the latest answered state's."""
        answers = list(self._answers.values())
        if answers[0]:
            return answers[0]
        return next((a for a in reversed(answers) if a), answers[0])


class WaitingStates:
    """The wbc's states waiting for their reference, answered in order, none skipped.

    A re-publication of the newest replaces it. `expired` tells when the oldest waited longer
    than `timeout` [s] of wall time (sim time stops while the loop waits).
    """

    def __init__(self, timeout: float) -> None:
        """Nothing waiting; `timeout` [s] wall."""
        self._states: deque[SensorReadings] = deque()
        self._since = 0.0  # [s] monotonic: when the oldest started waiting
        self._timeout = timeout

    def __bool__(self) -> bool:
        """A state is waiting."""
        return bool(self._states)

    @property
    def oldest(self) -> SensorReadings:
        """The state to answer next."""
        return self._states[0]

    def add(self, readings: SensorReadings) -> None:
        """Queue `readings` (or replace the newest, of the same stamp)."""
        states = self._states
        if states and seconds_to_nanoseconds(states[-1].t) == seconds_to_nanoseconds(readings.t):
            states[-1] = readings  # a re-publication
            return
        if not states:
            self._since = time.monotonic()
        states.append(readings)  # each answered, in order (a driver with command_delay 1)

    def expired(self) -> bool:
        """The oldest has waited longer than the timeout."""
        return time.monotonic() - self._since > self._timeout

    def pop(self) -> SensorReadings:
        """Take the oldest; the next one's wait starts now."""
        readings = self._states.popleft()
        self._since = time.monotonic()
        return readings


class LastAnswer:
    """The last serialized answer, re-sent under another stamp: one answer per state, always."""

    def __init__(self) -> None:
        """No answer yet."""
        self.data: bytes | None = None

    def restamped(self, t: float) -> bytes | None:
        """The last answer stamped `t` [s] (None before the first)."""
        if self.data is None:
            return None
        data = bytearray(self.data)
        cdr.set_stamp(data, seconds_to_nanoseconds(t))
        return bytes(data)


class PlanHandover:
    """When the planner takes a new footstep plan: at the plan's start, or `delay` s after it.

    A plan starting in the future (from standing) is taken at its start; one already started
    `delay` [s] of sim time after it was made: the same tick in every run, whatever the delivery
    delay (< `delay`). Made at a touch-down, that is `delay` after its start (taken earlier, the
    generator's own re-anchoring at that touch-down would shift the steps twice); with a
    `period` (the footstep planner's `decision_period`), one that merged a correction while a
    step is walked was made at a decision instant, which `plan_decided_at` tells.
    """

    def __init__(self, delay: float, period: float = 0.0) -> None:
        """Nothing pending; `delay` [s] sim time; `period` [s] (0: no decision grid)."""
        self._delay = delay
        self._period = period
        self._pending: tuple[list[Any], float, float] | None = None  # steps, t0, hand-over [s]

    def offer(self, steps: list[Any], t0: float, now: float) -> None:
        """A plan of `steps` starting at `t0` [s] came at sim time `now` [s] (replaces any)."""
        if t0 > now + self._delay:  # from standing (t0 = decision + start_delay)
            self._pending = (steps, t0, t0)
            return
        made = plan_decided_at(t0, now, self._period)  # a touch-down, or mid-step
        self._pending = (steps, t0, made + self._delay)

    def due(self, t: float) -> tuple[list[Any], float] | None:
        """(steps, t0) of the pending plan if sim time `t` [s] reached its hand-over, else None."""
        if self._pending is None or t < self._pending[2] - 1e-9:
            return None
        (steps, t0, _), self._pending = self._pending, None
        return steps, t0
