"""StateAssembler: exact-stamp assembly of one tick's sensor messages."""

from __future__ import annotations

import numpy as np

from walkman_msgs_py.records import LEFT, RIGHT, ImuRecord, JointStateRecord, WrenchRecord
from walkman_msgs_py.sync import StateAssembler


def _parts(t: float) -> list:
    js = JointStateRecord(t, ("a",), np.zeros(1), np.zeros(1), np.zeros(1))
    return [
        ("joint", js),
        ("imu", ImuRecord(t)),
        ("ft", (LEFT, WrenchRecord(t, "l"))),
        ("ft", (RIGHT, WrenchRecord(t, "r"))),
    ]


def _feed(a: StateAssembler, parts: list):
    out = None
    for kind, rec in parts:
        if kind == "joint":
            out = a.add_joint_state(rec) or out
        elif kind == "imu":
            out = a.add_imu(rec) or out
        else:
            out = a.add_wrench(*rec) or out
    return out


def test_complete_tick_in_any_order() -> None:
    a = StateAssembler()
    parts = _parts(0.001)
    assert _feed(a, parts[::-1]).t == 0.001


def test_incomplete_older_tick_dropped_when_newer_completes() -> None:
    a = StateAssembler()
    _feed(a, _parts(0.001)[:2])
    assert _feed(a, _parts(0.002)).t == 0.002
    assert _feed(a, _parts(0.001)[2:]) is None


def test_repeated_start_up_state_is_answered_again() -> None:
    """A driver re-publishes its initial state until an answer reaches it: each repeat completes."""
    a = StateAssembler()
    assert _feed(a, _parts(0.0)) is not None
    assert _feed(a, _parts(0.0)) is not None
