"""Lockstep: hold each replayed /clock tick until the re-run node answered the previous one."""

from __future__ import annotations

from collections.abc import Sequence

from walkman_locomotion.recording import mcap_io
from walkman_locomotion.tools.replay import CLOCK_TOPIC
from walkman_locomotion.tools.rerun.capture import Capture
from walkman_locomotion.tools.rerun.options import RerunOptions
from walkman_msgs_py import topics as contract
from walkman_msgs_py.cdr import stamp_ns


class LockstepGate:
    """Replayer gate: hold each /clock tick until the node answered the previous one.

    Attributes:
        topic: the output whose stamp answers a tick.
        ticks: ticks gated.  timeouts: ticks the node did not answer within the timeout.
    """

    def __init__(self, capture: Capture, topic: str, timeout: float) -> None:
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
        self._previous = stamp_ns(raw.data)


def make_gate(
    options: RerunOptions,
    capture: Capture,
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
