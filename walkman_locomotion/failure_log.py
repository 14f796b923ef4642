"""Warnings of a failure that repeats every tick: at most one line a period of the caller's time."""

from __future__ import annotations

import logging
import math


class FailureLog:
    """Logs the first failure, then at most one per `period` [s] with the count of those between.

    Time is the caller's (sim time in a run); a time going back (a new run) logs at once.
    """

    def __init__(self, logger: logging.Logger, what: str, period: float = 1.0) -> None:
        """`what` names the failures counted ("ticks", "solves")."""
        self._logger, self._what, self._period = logger, what, period
        self._last = -math.inf  # [s] time of the last line
        self._count = 0  # failures since (and including) the last line

    def failed(self, t: float, message: str) -> None:
        """One failure at t: logged if the period has passed since the last line."""
        self._count += 1
        if t - self._last >= self._period or t < self._last:
            self._logger.warning(
                "t=%.3f: %s (%d failed %s since the last report)",
                t,
                message,
                self._count,
                self._what,
            )
            self._last, self._count = t, 0


__all__ = ["FailureLog"]
